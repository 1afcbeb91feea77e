# The arm's chapter generalist, fourth round: the shipped recipe (sweeps/generalists_arm_ch2.yaml:
# gamma 0.98, log features; 98 of 100 held-out instances at 1.166 x t_opt, the target is <= 1.10)
# with the shaping scaled to 0.3 (was 1).  The shipped agent switches early and creeps into the
# goal; a step saved near the end is worth dt = 0.005 against shaping terms of order one (the
# potential is the goal errors, 1.5 at the start), so the time carries little weight in what the
# critic fits.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ch4.yaml --out runs/generalists_arm_ch4 --cpus 1
# Result (2026-12-17): every curriculum stage reached by 700k steps; 100 of 100 held-out instances
# at 1.177 x t_opt (worst 1.352; 5.3M steps, best model at 2.7M), against the shipped 98 at 1.166: shipped (the ship
# stage ranks success first) with benchmarks/leaderboard.py --out runs/generalists_arm_ch4
# --spec sweeps/generalists_arm_ch4.yaml --stage ship.  The ratio target (<= 1.10) is still missed.
name: generalists_arm_ch4
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp:
  gamma: 0.98
  log_features: true
  shaping: 0.3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
