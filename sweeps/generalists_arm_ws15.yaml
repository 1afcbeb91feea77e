# The arm's workspace generalist in torque control with a longer horizon: the shipped recipe and
# seed (sweeps/generalists_arm_ws13.yaml: 128 envs, the minibatch 2048, 3 epochs per update, seed
# 1; 30.6M env steps in 30 min, 76 of 100 held-out instances at 1.56 x t_opt) with gamma 0.99
# instead of 0.98.  Why: at dt = 0.005 the held-out optima take 32-190 steps, and gamma 0.98's
# horizon (50 steps) is shorter than most episodes; the shipped agent loses its time in the second
# half of the line (on reset seed 10002 it reaches 90 % of the line at step 97, the optimum at 60),
# where the end is beyond what it discounts.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws15.yaml --out runs/generalists_arm_ws15 --cpus 1
# Result (2026-12-18): 70 of 100 held-out instances at 1.69 x t_opt (24.1M env steps, a second sweep
# and tests on the other core; the best model at 22.1M), against ws13's 76 at 1.56: not shipped.
name: generalists_arm_ws15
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
  gamma: 0.99
  log_features: true
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
