# The arm's workspace generalist with a failure charged what waiting costs under a discount
# between PPO's and 1.  With the lump (ws18, gamma 0.98: up to 2 where never arriving costs 0.25)
# the agent crawls and hovers: 78 of 100 held-out instances at 1.55 x t_opt; charged under PPO's
# own gamma (ws23) it gambles: 61 at 1.46, most misses out of the tube.  Here failure_cost 0.99
# (a failure up to 0.5) and 0.995 (up to 1.0); ws18's recipe and seed otherwise.  30 min per
# trial, the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ws24.yaml --out runs/generalists_arm_ws24 --cpus 2
# Result (2026-12-18): failure_cost 0.995: 71 of 100 held-out instances at 1.546 x t_opt (33.4M env
# steps); 0.99: 67 at 1.501 (32.7M); against ws18's 78 at 1.55 (the lump) and ws23's 61 at 1.46
# (0.98): the failure's cost trades arrivals for speed along one curve, and none of the four
# leaves it towards the target; not shipped.
name: generalists_arm_ws24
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
  lr_anneal: [0.3, 0.1]
  failure_cost: {grid: [0.99, 0.995]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
