# The arm's workspace generalist in torque control with the log potential: the shipped recipe and
# seed (sweeps/generalists_arm_ws13.yaml: 128 envs, the minibatch 2048, 3 epochs per update, seed 1;
# 76 of 100 held-out instances at 1.56 x t_opt) with shaping_kind: log, which took the mass's
# workspace generalist from 95 at 1.202 to 97 at 1.153 (sweeps/generalists_mass_ws22.yaml).
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws14.yaml --out runs/generalists_arm_ws14 --cpus 1
# Result (2026-12-18): 53 of 100 held-out instances at 1.39 x t_opt (24.1M env steps, every
# curriculum stage reached; the last model), against ws13's 76 at 1.56: faster where it arrives,
# arriving less often; not shipped.
name: generalists_arm_ws14
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
hp:
  gamma: 0.98
  log_features: true
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
  shaping_kind: log
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
