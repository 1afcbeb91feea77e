#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env (1M steps, no observation normalization,
# l1 potential shaping, curriculum of goal scales 10, 3, 1); the shipped model is the run's best
# on the task (report.json: "model").  About 4 minutes on one core.
# Evaluation (evaluation.json, episode.png): .venv/bin/python -m baselines.evaluate --env ftgym/Brachistochrone-v0
set -euo pipefail
.venv/bin/python train.py --env ftgym/Brachistochrone-v0 --out "${1:-runs/Brachistochrone}" \
  --no-progress --eval-freq 20000 --checkpoint-freq 100000
