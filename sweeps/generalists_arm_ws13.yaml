# The arm's workspace generalist in torque control with fewer epochs still: the shipped recipe
# and seed (sweeps/generalists_arm_ws12.yaml: 128 envs, the minibatch 2048, 5 epochs per update,
# seed 1; 16.3M env steps in 30 min, 76 of 100 held-out instances at 1.62 x t_opt, against 57 at
# 1.77 with 10 epochs and 6.9M steps) with 3 epochs per update: more env steps again, each sample
# used less.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws13.yaml --out runs/generalists_arm_ws13 --cpus 1
# Result (2026-12-18): 76 of 100 held-out instances at 1.56 x t_opt (30.6M env steps, the best
# model at 27.0M), against ws12's 76 at 1.62 with 5 epochs and 16.3M steps: shipped (the same
# success, faster).  The workspace target (>= 0.90, <= 1.15) still missed.
name: generalists_arm_ws13
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1]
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
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
