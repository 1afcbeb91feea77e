#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env on randomized instances (line height and
# end abscissae drawn per episode; the observation carries them), 3M steps; the shipped model is
# the run's best on seeded random instances (report.json: "model").  About 8 minutes on one core.
# It reaches 2/3 of the random instances and NOT the default one (see evaluation.json).
# Evaluation: .venv/bin/python -m baselines.evaluate --env ftgym/TwoLinkLine-v0 --variant random
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --env-kwargs randomize=True --out "${1:-runs/TwoLinkLine_random}" \
  --no-progress --eval-freq 50000 --eval-episodes 10 --random-instances 100 --checkpoint-freq 200000 --timesteps 3000000
