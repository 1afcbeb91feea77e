# The mass's chapter generalist with the settings that lifted its workspace generalist
# (sweeps/generalists_mass_ws.yaml: no gSDE, the finer curriculum, gamma 0.99), 30 min, the
# parameters observed:
#   python -m baselines.sweep sweeps/generalists_mass_chapter.yaml --out runs/generalists_mass_chapter --cpus 1
# Shipped before: sweeps/generalists_nosde.yaml (curriculum [10, 3, 1], gamma 0.995), 97 of 100
# held-out instances at 1.137 x t_opt.
# Result (2026-12-15): 88 of 100 at 1.168: worse on the chapter preset (the shipped agent stays);
# gamma 0.99 is the workspace preset's winner, not the chapter's.
name: generalists_mass_chapter
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.99
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
