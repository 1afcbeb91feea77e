# The mass's workspace generalist at a shorter horizon still: on seed 1 of the shipped recipe (no
# gSDE, the finer curriculum, 25-30 min) gamma 0.99 arrived on 9 of 100 held-out instances and
# gamma 0.98 on 82 (sweeps/generalists_mass_ws2.yaml, shipped).  Here gamma 0.97 (a horizon of
# about 33 decisions, 0.67 s), the same seed, 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws11.yaml --out runs/generalists_mass_ws11 --cpus 1
# Result (2026-12-18): 0 of 100 held-out instances; no curriculum stage's goal set reached.  A horizon
# shorter than gamma 0.98's is too short to learn the approach; not shipped.
name: generalists_mass_ws11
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
  gamma: 0.97
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
