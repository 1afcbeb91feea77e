# ws18's recipe (sweeps/generalists_arm_ws18.yaml: ws13's with the learning rate annealed to a
# tenth over the last 70 % of the run; seed 1: 78 of 100 held-out instances at 1.5515, shipped)
# on seed 2: is its gain over ws13 (76 at 1.5646) the recipe or the seed?  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws19.yaml --out runs/generalists_arm_ws19 --cpus 1
# Result (2026-12-18): 68 of 100 held-out instances at 1.60 x t_opt (27.4M env steps, the best model
# at 23.9M): ws18's 78 on seed 1 is within the seeds' spread, not the recipe's gain; not shipped.
name: generalists_arm_ws19
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [2]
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
  lr_anneal: [0.3, 0.1]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
