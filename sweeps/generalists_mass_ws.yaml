# The mass's workspace generalist (springs, damping, asymmetric limits), without gSDE, with the
# arm's finer curriculum of goal scales, at two discounts; 30 min each, the parameters observed:
#   python -m baselines.sweep sweeps/generalists_mass_ws.yaml --out runs/generalists_mass_ws --cpus 1
# With ftgym.yml's curriculum [10, 3, 1] and gamma 0.995 (sweeps/generalists_nosde.yaml) it
# arrives on 45 of 100 held-out instances, at 2.25 x t_opt; the failures end 10 s near the goal.
name: generalists_mass_ws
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
  gamma: {grid: [0.995, 0.99]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
