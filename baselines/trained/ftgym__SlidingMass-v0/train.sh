#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env (mu = 0, 3M steps, gSDE, log features of
# the goal errors, l1 potential shaping, observation normalization, curriculum of goal scales
# 10, 3, 1); the shipped model is the run's best on the task (report.json: "model",
# "model_found_after_s").  About 8 minutes on one core.
# Evaluation (evaluation.json with the mu = 0.3 case, episode.png):
#   .venv/bin/python -m baselines.evaluate --env ftgym/SlidingMass-v0
set -euo pipefail
.venv/bin/python train.py --env ftgym/SlidingMass-v0 --out "${1:-runs/SlidingMass}" \
  --no-progress --eval-freq 20000 --checkpoint-freq 200000
