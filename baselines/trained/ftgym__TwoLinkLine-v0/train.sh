#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env (torque control, 1.5M steps, l1 potential
# shaping, observation normalization, curriculum of goal scales 10, 5, 3, 2, 1.5, 1); the shipped
# model is the run's best on the task, found after 650k steps (report.json: "model",
# "model_found_after_s").  About 4 minutes on one core.
# Evaluation (evaluation.json, episode.png): .venv/bin/python -m baselines.evaluate --env ftgym/TwoLinkLine-v0
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --out "${1:-runs/TwoLinkLine}" \
  --no-progress --eval-freq 50000 --checkpoint-freq 200000
