# The mass's workspace generalist, fourth round: the shipped recipe (sweeps/generalists_mass_ws2.yaml,
# seed 1 at gamma 0.98: no gSDE, the finer curriculum; 82 of 100 held-out instances at 1.275 x t_opt,
# the target is >= 90 %, <= 1.15) with networks of 128 units (was 64): the chapter preset's three
# observed parameters reach 1.0995, the workspace's seven 1.275, and the failures spread over every
# parameter (the short moves fail most: 6 of 10 arrive).  Same seed, 30 min (ws2 had 25), one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws4.yaml --out runs/generalists_mass_ws4 --cpus 1
# Result (2026-12-17): 3.6M steps; 49 of 100 held-out instances at 1.617 x t_opt, against
# 82 at 1.275 with 64 units on the same seed: capacity is not what the mass's workspace generalist
# lacks in this budget (not shipped).
name: generalists_mass_ws4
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
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
