# Two short PPO trials on the mass (two seeds), to see that a sweep runs end to end:
#   python -m baselines.sweep sweeps/smoke.yaml --out runs/sweeps/smoke
name: smoke
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [0, 1]
timesteps: 3000
hp:
  n_steps: 64
  batch_size: 128
evaluation: {eval_freq: 2000, eval_episodes: 1, random_instances: 0, checkpoint_freq: 2048}
cpus_per_trial: 1
