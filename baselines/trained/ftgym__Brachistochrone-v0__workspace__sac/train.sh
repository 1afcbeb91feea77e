#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): SAC with the
# settings of baselines/hyperparams/sac.yml + ftgym.yml, on the 'workspace' task preset (a new
# instance every episode, its parameters observed), 45 s of training; the best
# of the leaderboard's 5 seeds on its own model-selection instances.  Its held-out
# numbers are in evaluation.json and results/leaderboard.md.
set -euo pipefail
.venv/bin/python train.py --env ftgym/Brachistochrone-v0 --algo sac --seed 0 --env-kwargs task_distribution=workspace observe_params=True \
  --timesteps 100000000 --time-budget 45 --eval-freq 20000 --eval-episodes 5 --random-instances 5 \
  --checkpoint-freq 50000 --no-progress --out "${1:-runs/ftgym__Brachistochrone-v0__workspace__sac}"
