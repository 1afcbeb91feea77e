# The arm's workspace generalist, fifth round: sweeps/generalists_arm_ws4.yaml (less initial
# exploration, 128-wide networks) with the tube around the line in the curriculum as well
# (curriculum_kwargs [line_tol]: a stage of goal scale k trains with a tube k times 5 cm; the last
# stage is the task).  ws4's policy at 2M steps moves along the line (ws3's stayed), gets within
# 5 cm of the end on several instances and overshoots out of the tube there: the loose stages let
# it learn the braking before the tube is tight.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws5.yaml --out runs/generalists_arm_ws5 --cpus 1
# Result (2026-12-17): 3.3M steps (the test suite shared the cores for 15 of the 30 minutes), no
# curriculum stage reached its goal set; 1 of 100 held-out instances arrives (at 3.02 x t_opt; ws4's
# one at 5.67).  Shipped as the workspace PPO agent (the best found; the leaderboard's 45 s run
# arrived on none) with benchmarks/leaderboard.py --out runs/generalists_arm_ws5
# --spec sweeps/generalists_arm_ws5.yaml --stage ship.
name: generalists_arm_ws5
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
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-2.0)"
  curriculum_kwargs: [line_tol]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
