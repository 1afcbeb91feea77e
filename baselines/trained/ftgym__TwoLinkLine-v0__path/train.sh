#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env in path-control mode (the action is the
# path acceleration along the line; no native vector env, so a DummyVecEnv of 16 single envs),
# 1M steps.  About 6 minutes on one core.  Retrained 2026-12-18 on path control with the line ending
# where it ends (the earlier agent overshot the goal by 3.4 cm, which the env then showed at the goal).
# Evaluation: .venv/bin/python -m baselines.evaluate --env ftgym/TwoLinkLine-v0 --variant path
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --env-kwargs control=path --timesteps 1000000 \
  --out "${1:-runs/TwoLinkLine_path}" --no-progress --eval-freq 50000 --checkpoint-freq 200000
