# The arm's workspace generalist, fourth round.  sweeps/generalists_arm_ws3.yaml (gamma 0.98, log
# features, observe_line) learned to stay on the line and not to move along it: with PPO's initial
# exploration (log_std_init -1: a standard deviation of 0.37 of the torque range) every move leaves
# the 5 cm tube within a few steps, and staying costs what failing costs.  Here the exploration
# starts at 0.14 of the range (log_std_init -2) and the networks are 128 wide (the torques that
# hold the tip on a line now depend on the arm's masses, lengths, limits and elbow).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws4.yaml --out runs/generalists_arm_ws4 --cpus 1
# Result (2026-12-17): 4.6M steps; 1 of 100 held-out instances arrives (the first on this preset;
# mean time / t_opt 5.67 counting failures at the time limit).  The policy now moves along the
# line (ws3's did not): at 2M and 3.6M steps it brings the tip within 5 cm of the end on a third
# of the instances, then overshoots out of the tube or creeps until the time limit; no curriculum
# stage reached its goal set, each ended on its share of the time.  Not shipped (see ws5).
name: generalists_arm_ws4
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
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
