# The mass's chapter generalist: the shipped recipe (sweeps/generalists_nosde.yaml: no gSDE,
# curriculum [10, 3, 1], gamma 0.995; seed 0: 97 of 100 held-out instances at 1.137 x t_opt) on
# seeds 1 and 2, to see its seed spread against the target (>= 95 %, <= 1.10), 30 min each, one
# after the other on one core:
#   python -m baselines.sweep sweeps/generalists_mass_chapter2.yaml --out runs/generalists_mass_chapter2 --cpus 1
# Result (2026-12-15): seed 1 arrives on 99 of 100 held-out instances at 1.0995 x t_opt (shipped: the
# chapter target met, with no room), seed 2 on 89 at 1.100.
name: generalists_mass_chapter2
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1, 2]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp: {use_sde: false}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
