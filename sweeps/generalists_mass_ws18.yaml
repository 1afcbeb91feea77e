# The mass's workspace generalist at gamma 0.99.  The shipped recipe (ws14, gamma 0.98) arrives on
# 95 of 100 held-out instances at 1.202 x t_opt, its force ramping from +1 to -0.5 over 0.5 s
# where the optimum switches at once.  With ftgym's shaping (gamma_s = 1) the discounted shaped
# return charges (1/gamma - 1) |goal errors| per step, the speed among them: at 0.98 about the time
# cost itself.  Matched (ws17) the pull to the goal went with it (72 at 2.04); at 0.99 the charge
# halves and the pull stays.  ws14's recipe and seed otherwise; 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws18.yaml --out runs/generalists_mass_ws18 --cpus 1
# Result (2026-12-18): 94 of 100 held-out instances at 1.239 x t_opt (every curriculum stage by 2.6M
# steps): not better than ws14's 95 at 1.202; not shipped.
name: generalists_mass_ws18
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
  gamma: 0.99
  n_envs: 128
  batch_size: 2048
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
