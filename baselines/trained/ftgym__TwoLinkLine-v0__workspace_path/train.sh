#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the
# settings of baselines/hyperparams/ppo.yml + ftgym.yml but n_envs=64, batch_size=1024, failure_cost=discounted, gamma=0.98, on the 'workspace' task preset (a new
# instance every episode, its parameters observed), 1800 s of training; the best
# of the generalists_arm_path5 sweep's 2 run(s) on its own model-selection instances.
# Its held-out numbers are in evaluation.json.
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --algo ppo --seed 0 --env-kwargs task_distribution=workspace observe_params=True control=path observe_bounds=True --hp n_envs=64 batch_size=1024 'failure_cost='"'"'discounted'"'"'' gamma=0.98 \
  --timesteps 100000000 --time-budget 1800 --eval-freq 100000 --eval-episodes 5 --random-instances 20 \
  --checkpoint-freq 200000 --no-progress --out "${1:-runs/ftgym__TwoLinkLine-v0__workspace_path}"
