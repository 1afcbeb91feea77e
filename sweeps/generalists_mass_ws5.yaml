# The mass's workspace generalist, the shipped recipe (gamma 0.98, no gSDE, the finer curriculum;
# sweeps/generalists_mass_ws2.yaml seed 1: 82 of 100 held-out instances at 1.275 x t_opt in 25 min)
# on a fourth seed with the issue's whole 30 minutes: over seeds 0-2 it arrived on 59-82 %.
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws5.yaml --out runs/generalists_mass_ws5 --cpus 1
# Result (2026-12-17, 8.5M steps, best model at 2.5M): 59 of 100 held-out instances at 1.568 x t_opt
# (not shipped).  Over the four seeds of this recipe: 59, 82, 70, 59 %.
name: generalists_mass_ws5
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [3]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
