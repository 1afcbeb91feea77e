#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): SAC with the
# settings of baselines/hyperparams/sac.yml + ftgym.yml on the default instance, 300000 steps or
# 900 s of training, whichever ended first (299368 steps here, on one core
# while another training shared the machine); the shipped model is the run's last
# (sweep specialists_offpolicy).  Evaluation (evaluation.json, episode.png): .venv/bin/python -m baselines.evaluate --env ftgym/Brachistochrone-v0 --algo sac
set -euo pipefail
.venv/bin/python train.py --env ftgym/Brachistochrone-v0 --algo sac --seed 0 --timesteps 300000 --time-budget 900 \
  --eval-freq 10000 --eval-episodes 1 --checkpoint-freq 50000 --no-progress --out "${1:-runs/ftgym__Brachistochrone-v0__sac}"
