# The mass's workspace generalist, a second round after sweeps/generalists_mass_ws.yaml (its
# winner gamma 0.99 on seed 0: 75 of 100 held-out instances at 1.42 x t_opt): seed 1 at gamma
# 0.99 (the seed spread) and at 0.98 (a shorter horizon still), 25 min each, both cores:
#   python -m baselines.sweep sweeps/generalists_mass_ws2.yaml --out runs/generalists_mass_ws2 --cpus 2
# Result (2026-12-15): gamma 0.98 arrives on 82 of 100 held-out instances at 1.275 (shipped);
# gamma 0.99 on this seed on 9 at 1.57: the recipe's seed spread is large.
name: generalists_mass_ws2
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1500
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: {grid: [0.99, 0.98]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
