#!/usr/bin/env bash
# The commands that produced this agent (run from the repository root): PPO with the
# hyperparameters of baselines/hyperparams/ppo.yml in stages of 400k steps whose goal
# tolerances shrink from 20x to 1.5x the env's defaults (5e-4 m, 0.01 m/s); each stage
# resumes from the previous one.  The shipped model is the checkpoint at 2.8M steps (the
# end of the 1.5x stage: later stages at 1.2x and 1x lost the strict-tolerance success).
# Evaluation: .venv/bin/python -m baselines.evaluate --env ftgym/SlidingMass-v0
set -euo pipefail
OUT=${1:-runs/SlidingMass_curriculum}
T=0
for f in 20 10 6 4 3 2 1.5; do
  T=$((T + 400000))
  P=$(python3 -c "print(5e-4*$f)"); V=$(python3 -c "print(0.01*$f)")
  .venv/bin/python train.py --env ftgym/SlidingMass-v0 --timesteps $T --out "$OUT" --no-progress --resume \
    --checkpoint-freq 50000 --eval-freq 50000 --train-env-kwargs pos_tol=$P vel_tol=$V
done
cp "$OUT/checkpoints/ppo_2800000_steps.zip" baselines/trained/ftgym__SlidingMass-v0/model.zip
cp "$OUT/checkpoints/ppo_vecnormalize_2800000_steps.pkl" baselines/trained/ftgym__SlidingMass-v0/vecnormalize.pkl
