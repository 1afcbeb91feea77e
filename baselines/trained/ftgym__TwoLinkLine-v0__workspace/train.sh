#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the
# settings of baselines/hyperparams/ppo.yml + ftgym.yml but gamma=0.98, log_features=True, policy_kwargs=dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0), curriculum_kwargs=['line_tol'], n_envs=128, batch_size=2048, n_epochs=3, lr_anneal=[0.3, 0.1], on the 'workspace' task preset (a new
# instance every episode, its parameters observed), 1800 s of training; the best
# of the generalists_arm_ws18 sweep's 1 run(s) on its own model-selection instances.
# Its held-out numbers are in evaluation.json.
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --algo ppo --seed 1 --env-kwargs task_distribution=workspace observe_params=True observe_line=True --hp gamma=0.98 log_features=True 'policy_kwargs='"'"'dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)'"'"'' 'curriculum_kwargs=['"'"'line_tol'"'"']' n_envs=128 batch_size=2048 n_epochs=3 'lr_anneal=[0.3, 0.1]' \
  --timesteps 100000000 --time-budget 1800 --eval-freq 100000 --eval-episodes 5 --random-instances 20 \
  --checkpoint-freq 200000 --no-progress --out "${1:-runs/ftgym__TwoLinkLine-v0__workspace}"
