#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): TD3 with the
# settings of baselines/hyperparams/td3.yml + ftgym.yml, on the 'chapter' task preset (a new
# instance every episode, its parameters observed), 1800 s of training; the best
# of the generalists_offpolicy_arm sweep's 1 run(s) on its own model-selection instances.
# Its held-out numbers are in evaluation.json.
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --algo td3 --seed 0 --env-kwargs task_distribution=chapter observe_params=True observe_line=True \
  --timesteps 100000000 --time-budget 1800 --eval-freq 20000 --eval-episodes 5 --random-instances 20 \
  --checkpoint-freq 50000 --no-progress --out "${1:-runs/ftgym__TwoLinkLine-v0__chapter__td3}"
