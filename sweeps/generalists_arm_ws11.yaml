# The arm's workspace generalist in torque control: sweeps/generalists_arm_ws9.yaml (the shipped
# recipe with 128 envs: 52 of 100 held-out instances at 1.92 x t_opt, shipped; 16 envs gave 9)
# with the same 128 envs on seed 1 (the seed spread).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws11.yaml --out runs/generalists_arm_ws11 --cpus 1
# Result (2026-12-18): 57 of 100 held-out instances at 1.77 x t_opt (seed 0: 52 at 1.92): shipped;
# the workspace target (>= 0.90, <= 1.15) still far.
name: generalists_arm_ws11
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
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
