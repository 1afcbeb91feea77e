#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env on randomized instances (distance, mu and
# damping drawn per episode from the env's documented ranges; the observation carries them), 3M
# steps; the shipped model is the run's best on seeded random instances (report.json: "model").
# About 10 minutes on one core.  It reaches 19 of 100 random instances (see evaluation.json).
# Evaluation: .venv/bin/python -m baselines.evaluate --env ftgym/SlidingMass-v0 --variant random
set -euo pipefail
.venv/bin/python train.py --env ftgym/SlidingMass-v0 --env-kwargs randomize=True --out "${1:-runs/SlidingMass_random}" \
  --no-progress --eval-freq 50000 --eval-episodes 10 --random-instances 100 --checkpoint-freq 200000 --timesteps 3000000
