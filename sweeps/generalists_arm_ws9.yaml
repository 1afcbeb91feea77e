# The arm's workspace generalist in torque control: the shipped recipe (sweeps/generalists_arm_ws6.yaml:
# observe_line, gamma 0.98, log features, 128-unit networks, the tube around the line in the
# curriculum; 9 of 100 held-out instances at 2.54 x t_opt) with the batches that took the
# chapter preset to its target (sweeps/generalists_arm_ch7.yaml: 128 envs x 128 steps, the
# minibatch 2048; 99 of 100 at 1.0985).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws9.yaml --out runs/generalists_arm_ws9 --cpus 1
# Result (2026-12-18): 52 of 100 held-out instances at 1.92 x t_opt (the shipped ws6: 9 at 2.54;
# path control's best: 14 at 3.79): shipped; the workspace target (>= 0.90, <= 1.15) still far.
name: generalists_arm_ws9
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
  n_envs: 128
  batch_size: 2048
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
