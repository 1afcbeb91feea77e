# The mass's workspace generalist: the shipped recipe and seed (sweeps/generalists_mass_ws14.yaml:
# 128 envs, the minibatch 2048, seed 1; 95 of 100 held-out instances at 1.202 x t_opt, the target
# is <= 1.15) with the log potential, -log(1 + sum |o_k| / tol_k) (shaping_kind: log): steep at
# the scale of the goal tolerances, flat far from the goal.  The l1 potential's gradient is the
# same everywhere, so the per-step charge on the speed (gamma_s = 1 under PPO's 0.98) is as large
# mid-motion as near the goal; the log potential's is small where the mass is far and fast.  The
# position-only l1 potential (ws21) arrived less often (89 at 1.240).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws22.yaml --out runs/generalists_mass_ws22 --cpus 1
# Result (2026-12-18): 97 of 100 held-out instances at 1.153 x t_opt (25.4M env steps, every
# curriculum stage reached; the last model), against ws14's 95 at 1.202: shipped.  The time target
# (<= 1.15) missed by 0.003.
name: generalists_mass_ws22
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
  shaping_kind: log
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
