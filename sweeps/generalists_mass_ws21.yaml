# The mass's workspace generalist: the shipped recipe and seed (sweeps/generalists_mass_ws14.yaml:
# 128 envs, the minibatch 2048, seed 1; 95 of 100 held-out instances at 1.202 x t_opt, the target
# is <= 1.15) with the potential on the position error alone (shaping_kind: position).  With the
# velocity in the potential and gamma_s = 1 under PPO's 0.98, the shaping charges the speed per
# step about as much as the time itself (a premium on slowness, sweeps/generalists_mass_ws17.yaml);
# the position-only potential keeps the pull to the goal and drops that charge on the speed.
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws21.yaml --out runs/generalists_mass_ws21 --cpus 1
# Result (2026-12-18): 89 of 100 held-out instances at 1.240 x t_opt, against the shipped 95 at
# 1.202: without the speed in the potential the mass is no faster and arrives less often.  Not shipped.
name: generalists_mass_ws21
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
  shaping_kind: position
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
