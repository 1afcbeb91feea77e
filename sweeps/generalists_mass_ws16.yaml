# The mass's workspace generalist with an action gain.  The shipped agent (ws14: 128 envs x 128
# steps, seed 1) arrives on 95 of 100 held-out instances at 1.202 x t_opt; played, its force
# ramps smoothly from +1 to -0.5 over 25 steps (0.5 s) where the optimum switches at once: a
# Gaussian policy's mean is a smooth function of the state.  Here the env gets
# clip(4 a, -1, 1) of the policy's action a (baselines.actions, action_gain), so that the same
# smooth mean saturates four times sooner; with the exploration noise kept (log_std_init
# -1 - log 4 = -2.39) and with it four times larger (-1).  ws14's recipe and seed otherwise;
# 30 min per trial, the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_mass_ws16.yaml --out runs/generalists_mass_ws16 --cpus 2
# Result (2026-12-18, 23.4M and 20.8M steps): log_std_init -2.39 88 of 100 held-out instances at
# 1.204 x t_opt, -1.0 72 at 2.28; neither shipped.  Played, the gain's agent ramps its force as the
# shipped one does (from +1 through 0 to -0.4 over 20 steps, then -1): the ramp is what the policy
# learned, not a limit of its smoothness (see ws17).
name: generalists_mass_ws16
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
  action_gain: 4
  policy_kwargs:
    grid:
      - "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.39)"
      - "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
