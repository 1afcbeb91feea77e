# The arm's workspace generalist, eighth round: sweeps/generalists_arm_ws6.yaml's recipe (the tube in
# the curriculum; 9 of 100 held-out instances) with the shaping at 0.3, as on the chapter preset
# (sweeps/generalists_arm_ch4.yaml: 100 of 100 at 1.177, against 98 at 1.166 with shaping 1).
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws8.yaml --out runs/generalists_arm_ws8 --cpus 1
# Result (2026-12-17): 4.8M steps, the first curriculum stage never reached; 0 of 100
# held-out instances (not shipped): on this preset the shaping at 1 is needed to learn to move.
name: generalists_arm_ws8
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
  shaping: 0.3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
