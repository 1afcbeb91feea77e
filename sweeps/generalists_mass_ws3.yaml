# The mass's workspace generalist, a third round after sweeps/generalists_mass_ws2.yaml (its
# winner gamma 0.98 on seed 1: 82 of 100 held-out instances at 1.275 x t_opt, shipped): the
# same recipe on seeds 0 and 2, to see the seed spread at gamma 0.98 and keep the best.
# 25 min each, one after the other on one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws3.yaml --out runs/generalists_mass_ws3 --cpus 1
# Result (2026-12-15): seed 0 arrives on 59 of 100 held-out instances at 1.247 x t_opt, seed 2 on
# 70 at 1.508; the shipped seed 1 (82 at 1.275) stays.  Over the three seeds of this recipe: 59-82 %.
name: generalists_mass_ws3
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [0, 2]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1500
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
