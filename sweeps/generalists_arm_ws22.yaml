# The arm's workspace generalist deciding every 2 or 4 env steps (action_repeat; the policy is
# played on the unmodified env, dt 0.005 s, each action held for K steps).  The shipped ws18 (78
# of 100 held-out instances at 1.55 x t_opt) is slow along the whole line (seed 10002 reaches
# 90 % of the line at step 97, the optimum at 60) and 10 of its 22 misses hover at the goal:
# with gamma 0.98 its discount looks 50 decisions (0.25 s) ahead, where t_opt is 0.2-1 s.  With
# the action held for K steps the same gamma looks K times further in time, each update sees K
# times more of each episode, and the bang-bang optimum (a few switches) loses at most K dt per
# switch.  ws18's recipe and seed otherwise; 30 min per trial, the two side by side, one core
# each:
#   python -m baselines.sweep sweeps/generalists_arm_ws22.yaml --out runs/generalists_arm_ws22 --cpus 2
# Result (2026-12-18): action_repeat 2: 74 of 100 held-out instances at 1.86 x t_opt (32.4M env
# steps); 4: 42 at 2.23 (49.3M); against ws18's 78 at 1.55: holding the action makes the agent
# slower, not faster; not shipped.
name: generalists_arm_ws22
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
  action_repeat: {grid: [2, 4]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
