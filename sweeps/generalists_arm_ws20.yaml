# ws18's recipe (sweeps/generalists_arm_ws18.yaml: ws13's with the learning rate annealed to a
# tenth over the last 70 % of the run; seed 1: 78 of 100 held-out instances at 1.5515, shipped)
# with the log potential, which on ws13 (sweeps/generalists_arm_ws14.yaml) gave the fastest
# arrivals on this preset (1.39 x t_opt) but fewer of them (53): does a settling rate keep its
# speed and bring the arrivals back?  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws20.yaml --out runs/generalists_arm_ws20 --cpus 1
# Result (2026-12-18): 45 of 100 held-out instances at 1.41 x t_opt (24.0M env steps, the best model
# at 14.0M): faster where it arrives and arriving less, as ws14 did; not shipped.
name: generalists_arm_ws20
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
  shaping_kind: log
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
  lr_anneal: [0.3, 0.1]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
