# The arm's chapter generalist: sweeps/generalists_arm_ch6.yaml (the shipped recipe with 64 envs:
# 99 of 100 held-out instances at 1.116 x t_opt, shipped; the target is <= 1.10) with
# the same 64 envs on seed 1.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ch8.yaml --out runs/generalists_arm_ch8 --cpus 1
# Result (2026-12-18): 0 of 100 held-out instances: seed 1 of this recipe does not learn to arrive.
name: generalists_arm_ch8
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp:
  gamma: 0.98
  log_features: true
  shaping: 0.3
  n_envs: 64
  batch_size: 1024
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
