# The mass's workspace generalist with a larger batch, after sweeps/generalists_mass_ws10.yaml (32 envs
# x 128 steps, minibatch 512, seed 1: 83 of 100 held-out instances at 1.207 x t_opt, against the
# shipped 16-env recipe's 82 at 1.275 on that seed).  Here 32 envs x 128 steps (4096 per update,
# the minibatch 512) on seed 0 (the seed spread; the 16-env recipe: 59 % there); 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws13.yaml --out runs/generalists_mass_ws13 --cpus 1
# Result (2026-12-18): 74 of 100 held-out instances at 1.406 x t_opt (the 16-env recipe on this seed: 59 at
# 1.247): the larger batch lifts this seed too; not shipped (ws12 has 84).
name: generalists_mass_ws13
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
  n_envs: 32
  batch_size: 512
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
