#!/usr/bin/env bash
# The commands that produced this agent (run from the repository root): PPO with the
# hyperparameters of baselines/hyperparams/ppo.yml, trained in eight stages of 450k steps
# whose goal tolerances shrink from 10x to 1x the env's defaults (1 mm, 0.05 rad/s);
# every stage resumes from the previous one's last checkpoint.  About 10 minutes on 2 cores
# (3.6M steps).  report.json is the final stage's train.py report; evaluation.json and
# episode.png come from: .venv/bin/python -m baselines.evaluate --env ftgym/TwoLinkLine-v0
set -euo pipefail
OUT=${1:-runs/TwoLinkLine_curriculum}
T=0
for f in 10 6 4 3 2 1.5 1.2 1; do
  T=$((T + 450000))
  P=$(python3 -c "print(1e-3*$f)"); V=$(python3 -c "print(0.05*$f)")
  .venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --timesteps $T --out "$OUT" --no-progress --resume \
    --checkpoint-freq 50000 --eval-freq 50000 --train-env-kwargs pos_tol=$P vel_tol=$V
done
