# The mass's workspace generalist with the shaping's discount matched to PPO's.  The shipped
# agent (ws14: 95 of 100 held-out instances at 1.202 x t_opt) brakes with a partial force for
# 0.5 s where the optimum switches at once, and an action gain does not change it (ws16: the
# same ramp, 88 at 1.204).  Its shaping adds Phi(s') - Phi(s) (gamma_s = 1) while PPO discounts
# at 0.98: then the shaped discounted return carries (1/0.98 - 1) sum 0.98^t Phi_t, a per-step
# cost on the goal errors, the velocity among them, about as large as the time cost -dt: a
# premium on moving slowly.  Here shaping_gamma: matched (gamma_s = 0.98: the shaping
# telescopes and leaves the optimal policy alone); ws14's recipe and seed otherwise.
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws17.yaml --out runs/generalists_mass_ws17 --cpus 1
# Result (2026-12-18): 72 of 100 held-out instances at 2.04 x t_opt: worse on both counts.  Matched,
# the shaping telescopes and what pulls the mass to the goal is the discounted time cost alone
# (as on the arm, sweeps/generalists_arm_ch5.yaml); the historical gamma_s = 1 distorts the
# objective towards slowness, and it is also what makes the task learnable at gamma 0.98.
name: generalists_mass_ws17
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
  shaping_gamma: matched
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
