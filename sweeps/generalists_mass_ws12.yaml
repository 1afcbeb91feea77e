# The mass's workspace generalist with a larger batch, after sweeps/generalists_mass_ws10.yaml (32 envs
# x 128 steps, minibatch 512, seed 1: 83 of 100 held-out instances at 1.207 x t_opt, against the
# shipped 16-env recipe's 82 at 1.275 on that seed).  Here 64 envs x 128 steps (8192 per update,
# the minibatch 1024), seed 1; 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws12.yaml --out runs/generalists_mass_ws12 --cpus 1
# Result (2026-12-18): 84 of 100 held-out instances at 1.262 x t_opt (32 envs: 83 at 1.207): shipped by the
# ship rule (success first, then time).
name: generalists_mass_ws12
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
  n_envs: 64
  batch_size: 1024
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
