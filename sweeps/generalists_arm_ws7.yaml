# The arm's workspace generalist, seventh round: sweeps/generalists_arm_ws6.yaml's recipe (the tube in
# the curriculum; 9 of 100 held-out instances, the best on this preset) on another seed (ws6 made
# 3.2M steps while the test suite shared the cores).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws7.yaml --out runs/generalists_arm_ws7 --cpus 1
# Result (2026-12-17): 4.8M steps; the stages of goal scale 10 and 5 reached (ws6: only 2);
# 2 of 100 held-out instances at 1.762 x t_opt (ws6's seed 0: 9 at 2.54): the seed spread is as
# large as the recipe's effect (not shipped).
name: generalists_arm_ws7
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
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
