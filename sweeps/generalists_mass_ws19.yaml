# The mass's workspace generalist: the shipped recipe and seed (sweeps/generalists_mass_ws14.yaml:
# 128 envs, the minibatch 2048, seed 1; 95 of 100 held-out instances at 1.202 x t_opt, the target
# is <= 1.15) with its exploration annealed over the last 30 % of the run (explore_anneal: PPO's
# log std capped on a line from -1 to -2.5, a standard deviation from 0.37 to 0.08 of the half
# range).  Played, the shipped agent ramps its force from +1 to -0.5 over 0.5 s where the optimum
# switches at once: the approach that is fastest under its own exploration noise.  With 16 envs
# (sweeps/generalists_mass_ws8.yaml, annealed to -5 and -7 from half the run) PPO's updates lost
# the approach as the noise went; here the batches are 8x larger and the final noise 0.08, not
# 0.007.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws19.yaml --out runs/generalists_mass_ws19 --cpus 1
# Result (2026-12-18): 95 of 100 held-out instances at 1.272 x t_opt (14.6M steps, the last
# model), against the shipped 95 at 1.202: the annealing made it slower, not faster.  Not shipped.
name: generalists_mass_ws19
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
  explore_anneal: [0.7, -2.5]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
