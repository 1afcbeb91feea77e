#!/usr/bin/env bash
# The command that produced this agent (run from the repository root): PPO with the settings of
# baselines/hyperparams/ppo.yml + ftgym.yml for this env (torque control, l1 potential shaping,
# observation normalization, curriculum of goal scales 10, 5, 3, 2, 1.5, 1) but gamma 0.99 (the
# study's best variant for the arm, results/ppo_study.md) and 3M steps; the shipped model is the
# run's best on the task, found after 1.7M steps (report.json: "model").  About 10 minutes on one
# core while another training shared the machine.  Was 1.099 x t_opt (gamma 0.995, 1.5M steps).
# Evaluation (evaluation.json, episode.png): .venv/bin/python -m baselines.evaluate --env ftgym/TwoLinkLine-v0
set -euo pipefail
.venv/bin/python train.py --env ftgym/TwoLinkLine-v0 --hp gamma=0.99 --timesteps 3000000 --out "${1:-runs/TwoLinkLine}" \
  --no-progress --eval-freq 50000 --checkpoint-freq 200000
