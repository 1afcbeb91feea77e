#!/usr/bin/env bash
# The commands that produced this agent (run from the repository root): PPO with the
# hyperparameters of baselines/hyperparams/ppo.yml in seven stages of 300k steps whose goal
# tolerance shrinks from 0.2 m to the env's 5 mm; each stage resumes from the previous one.
# 2.1M steps, about 5 minutes on one core.  report.json is the last stage's train.py report;
# evaluation.json and episode.png: .venv/bin/python -m baselines.evaluate --env ftgym/Brachistochrone-v0
set -euo pipefail
OUT=${1:-runs/Brachistochrone_curriculum}
T=0
for p in 0.2 0.1 0.05 0.03 0.02 0.01 0.005; do
  T=$((T + 300000))
  .venv/bin/python train.py --env ftgym/Brachistochrone-v0 --timesteps $T --out "$OUT" --no-progress --resume \
    --checkpoint-freq 50000 --eval-freq 50000 --train-env-kwargs pos_tol=$p
done
