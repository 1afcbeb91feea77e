#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the
# settings of baselines/hyperparams/ppo.yml + ftgym.yml but use_sde=False, curriculum=[10, 5, 3, 2, 1.5, 1], gamma=0.98, n_envs=128, batch_size=2048, shaping_kind=log, n_epochs=5, on the 'workspace' task preset (a new
# instance every episode, its parameters observed), 1800 s of training; the best
# of the generalists_mass_ws24 sweep's 1 run(s) on its own model-selection instances.
# Its held-out numbers are in evaluation.json.
set -euo pipefail
.venv/bin/python train.py --env ftgym/SlidingMass-v0 --algo ppo --seed 1 --env-kwargs task_distribution=workspace observe_params=True --hp use_sde=False 'curriculum=[10, 5, 3, 2, 1.5, 1]' gamma=0.98 n_envs=128 batch_size=2048 'shaping_kind='"'"'log'"'"'' n_epochs=5 \
  --timesteps 100000000 --time-budget 1800 --eval-freq 100000 --eval-episodes 5 --random-instances 20 \
  --checkpoint-freq 200000 --no-progress --out "${1:-runs/ftgym__SlidingMass-v0__workspace}"
