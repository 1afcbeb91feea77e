# The arm's workspace generalist with a failure charged its discounted cost.  Played against the
# closed-loop oracle, the shipped ws18 (78 of 100 held-out instances at 1.55 x t_opt) follows the
# optimum for the first 25 steps of seed 10002 (joint 1 at its bound), then cuts its torque to
# ~0 and coasts at a constant speed for 50 steps before braking gently: 127 steps where the
# optimum takes 70.  It loses about 0.2 s on every instance, whatever its t_opt (ratio 1.87 where
# t_opt < 0.3 s, 1.29 where 0.5-0.8 s).  A reason in the returns: a failure (the tip out of its
# tube) costs the lump -(max_time - time), up to 2, while at gamma 0.98 never arriving costs at
# most dt / (1 - gamma) = 0.25 and 40 steps late ~0.04: a faster motion pays only if it fails in
# under ~5 % of the tries, so the agent cruises, and where it cannot finish, hovers (10 of its
# 22 misses).  failure_cost: discounted charges a failure what waiting for the time limit costs
# under the same discount (baselines.vec_env.SB3VecEnv, failure_gamma).  ws18's recipe, on its
# seed and on seed 2 (ws19: 68 at 1.60); 30 min per trial, the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ws23.yaml --out runs/generalists_arm_ws23 --cpus 2
# Result (2026-12-18): seed 1 61 of 100 held-out instances at 1.456 x t_opt (28.0M env steps),
# seed 2 50 at 1.52 (29.6M), against ws18's 78 at 1.55 and ws19's 68 at 1.60.  Faster (on the 57
# instances that ws23 and ws18 both finish, 1.45 against 1.63 x t_opt) and arriving less: 35 of
# seed 1's 39 misses leave the tube at 0.28-0.66 s, 4 hover.  The lump made the agent crawl, the
# discounted cost makes it gamble; not shipped (sweeps/generalists_arm_ws24.yaml: in between).
name: generalists_arm_ws23
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1, 2]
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
  failure_cost: discounted
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
