# The mass's workspace generalist with both changes that helped: the log potential
# (sweeps/generalists_mass_ws22.yaml, seed 1: 97 of 100 held-out instances at 1.153 x t_opt, the
# target is <= 1.15) and 5 epochs per update (on the arm's workspace preset 57 -> 76 of 100 with
# 2.4x the env steps, sweeps/generalists_arm_ws12.yaml).  ws22's recipe and seed otherwise;
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws24.yaml --out runs/generalists_mass_ws24 --cpus 1
# Result (2026-12-18): 96 of 100 held-out instances at 1.133 x t_opt (31.6M env steps, every
# curriculum stage reached; the last model): the workspace target (>= 0.90, <= 1.15) met; shipped.
name: generalists_mass_ws24
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
  n_envs: 128
  batch_size: 2048
  shaping_kind: log
  n_epochs: 5
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
