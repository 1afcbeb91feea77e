# The mass's workspace generalist with 5 epochs per update: the shipped recipe and seed
# (sweeps/generalists_mass_ws14.yaml: 128 envs, the minibatch 2048, 10 epochs, seed 1; 95 of 100
# held-out instances at 1.202 x t_opt, the target is <= 1.15).  On the arm's workspace preset
# halving the epochs bought 16.3M env steps in 30 min instead of 6.9M and took it from 57 to 76
# of 100 (sweeps/generalists_arm_ws12.yaml); the mass's env is cheaper still, so its updates
# weigh more.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws23.yaml --out runs/generalists_mass_ws23 --cpus 1
name: generalists_mass_ws23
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
  n_epochs: 5
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, heldout: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
