#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the
# settings of baselines/hyperparams/ppo.yml + ftgym.yml on the default instance, 3000000 steps (3000112 steps here, on one core
# while another training shared the machine); the shipped model is the run's best at 1250000 steps
# (sweep specialists_arm_gamma).  Evaluation (evaluation.json, episode.png): .venv/bin/python -m baselines.evaluate --env ftgym/TwoLinkLine-v0 --algo ppo
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --algo ppo --seed 0 --timesteps 3000000 --hp gamma=0.98 log_features=True \
  --eval-freq 50000 --eval-episodes 1 --checkpoint-freq 200000 --no-progress --out "${1:-runs/ftgym__TwoLinkLine-v0}"
