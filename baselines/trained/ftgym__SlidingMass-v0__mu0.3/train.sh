#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env (the mass's recipe: gSDE, log features,
# l1 potential shaping, curriculum 10, 3, 1) on the instance with Coulomb friction mu = 0.3, 3M
# steps; the shipped model is the run's best on the task, found after 640k steps (report.json).
# Evaluation: .venv/bin/python -m baselines.evaluate --env ftgym/SlidingMass-v0 --variant mu0.3
set -euo pipefail
.venv/bin/python train.py --env ftgym/SlidingMass-v0 --env-kwargs mu=0.3 --out "${1:-runs/SlidingMass_mu0.3}" \
  --no-progress --eval-freq 20000 --checkpoint-freq 200000
