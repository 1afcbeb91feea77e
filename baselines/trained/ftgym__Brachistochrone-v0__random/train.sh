#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env on randomized instances (B drawn per
# episode from the env's documented ranges; the observation carries B), 2M steps; the shipped model
# is the run's best on seeded random instances (report.json: "model").  About 7 minutes on one core.
# Evaluation: .venv/bin/python -m baselines.evaluate --env ftgym/Brachistochrone-v0 --variant random
set -euo pipefail
.venv/bin/python train.py --env ftgym/Brachistochrone-v0 --env-kwargs randomize=True --out "${1:-runs/Brachistochrone_random}" \
  --no-progress --eval-freq 50000 --eval-episodes 10 --random-instances 100 --checkpoint-freq 200000 --timesteps 2000000
