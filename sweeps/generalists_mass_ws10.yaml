# The mass's workspace generalist with a larger batch: the shipped recipe (gamma 0.98, no gSDE, the
# finer curriculum; sweeps/generalists_mass_ws2.yaml, seed 1: 82 of 100 held-out instances at 1.275
# x t_opt; over four seeds 59-82 %) collects 16 x 128 = 2048 steps per update.  The workspace's seven
# observed parameters make every rollout a small sample of the task family; here 32 envs x 128 steps
# (4096 per update, the minibatch 512: the same 8 minibatches per epoch).  Seed 1, 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws10.yaml --out runs/generalists_mass_ws10 --cpus 1
# Result (2026-12-18): 83 of 100 held-out instances at 1.207 x t_opt (every curriculum stage after the
# first reached by 2.9M steps, best model at 6.7M), against 82 at 1.275 for the 16-env recipe on the
# same seed: shipped (the workspace target, >= 90 % and <= 1.15, still missed).
name: generalists_mass_ws10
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
  n_envs: 32
  batch_size: 512
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
