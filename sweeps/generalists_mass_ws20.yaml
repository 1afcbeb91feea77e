# The mass's workspace generalist: the shipped recipe and seed (sweeps/generalists_mass_ws14.yaml:
# 128 envs, the minibatch 2048, seed 1; 95 of 100 held-out instances at 1.202 x t_opt, the target
# is <= 1.15) with the shaping at 0.3 (was 1), as on the arm's chapter preset.  With gamma_s = 1
# and PPO's 0.98 the shaping charges the goal errors, the speed among them, per step about as
# much as the time itself (baselines.training.Setup.shaping_gamma); at 0.3 that premium on
# slowness is a third, and the guidance towards the goal stays.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws20.yaml --out runs/generalists_mass_ws20 --cpus 1
# Result (2026-12-18): 59 of 100 held-out instances at 1.43 x t_opt, against the shipped 95 at
# 1.202: with the shaping at 0.3 the mass learns less, as with the matched discount (ws17).  Not shipped.
name: generalists_mass_ws20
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
  shaping: 0.3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
