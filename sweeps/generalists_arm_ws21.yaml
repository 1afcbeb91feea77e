# ws18's recipe (sweeps/generalists_arm_ws18.yaml: 128 envs, the minibatch 2048, 3 epochs per
# update, the learning rate annealed to a tenth; seed 1: 78 of 100 held-out instances at 1.5515,
# shipped) with 2 epochs per update: the epochs set this preset's throughput (10 -> 5 -> 3 took
# ws11 -> ws12 -> ws13 from 6.9M to 16.3M to 30.6M env steps in the 30 min and from 57 to 76 of
# 100); do fewer still buy more?  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws21.yaml --out runs/generalists_arm_ws21 --cpus 1
# Result (2026-12-18): 72 of 100 held-out instances at 1.63 x t_opt (31.4M env steps, the last model;
# ws18 with 3 epochs: 29.6M, 78 at 1.5515): the steps no longer buy more; not shipped.
name: generalists_arm_ws21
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
  n_epochs: 2
  lr_anneal: [0.3, 0.1]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
