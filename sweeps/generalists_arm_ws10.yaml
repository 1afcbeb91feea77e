# The arm's workspace generalist in torque control: sweeps/generalists_arm_ws9.yaml (the shipped
# recipe with 128 envs: 52 of 100 held-out instances at 1.92 x t_opt, shipped; 16 envs gave 9)
# with 256 envs x 128 steps (32768 per update, the minibatch 4096).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws10.yaml --out runs/generalists_arm_ws10 --cpus 1
# Result (2026-12-18): 54 of 100 held-out instances at 1.74 x t_opt (ws9: 52 at 1.92); not shipped
# (ws11 arrives more often).
name: generalists_arm_ws10
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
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
  n_envs: 256
  batch_size: 4096
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
