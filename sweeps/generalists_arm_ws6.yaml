# The arm's workspace generalist, sixth round: sweeps/generalists_arm_ws5.yaml (the tube in the
# curriculum, 128-wide networks) with PPO's default initial exploration (log_std_init -1): with -2
# the arm's chapter generalist reached no curriculum stage in 1M steps (sweeps/generalists_arm_ch3.yaml)
# where -1 reaches the first in 100k.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws6.yaml --out runs/generalists_arm_ws6 --cpus 1
# Result (2026-12-17): 3.2M steps (tests and benchmarks shared the cores), the goal scale 2 stage
# reached (the first stage reached on this preset), best model at 2.1M steps: 9 of 100 held-out
# instances at 2.54 x t_opt (ws5, the same with log_std_init -2: 1).  Shipped as the workspace PPO
# agent with benchmarks/leaderboard.py --out runs/generalists_arm_ws6
# --spec sweeps/generalists_arm_ws6.yaml --stage ship.  The target (>= 90 %, <= 1.15) stays far.
name: generalists_arm_ws6
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
hp:
  gamma: 0.98
  log_features: true
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
