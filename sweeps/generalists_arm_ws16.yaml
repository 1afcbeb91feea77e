# The arm's workspace generalist in torque control with wider networks: the shipped recipe and
# seed (sweeps/generalists_arm_ws13.yaml: 128 envs, the minibatch 2048, 3 epochs per update, seed
# 1, [128, 128] for the policy and the value; 76 of 100 held-out instances at 1.56 x t_opt) with
# [256, 256] for both.  Why: of ws13's 24 misses, 15 hover next to the goal (at a median of 1.12
# pos_tol, results/failure_modes.md), and where it arrives it brakes early on every instance
# (36 steps over the optimum at the median): the braking distance is a function of the state and
# of seven instance parameters, which a wider network may fit more finely.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws16.yaml --out runs/generalists_arm_ws16 --cpus 1
# Result (2026-12-18): 63 of 100 held-out instances at 1.64 x t_opt (14.4M env steps, a second
# sweep and tests on the other core; last), against ws13's 76 at 1.56: not shipped.
#   python -m baselines.sweep sweeps/generalists_arm_ws16.yaml --out runs/generalists_arm_ws16 --cpus 1
# Result (2026-12-18): 63 of 100 held-out instances at 1.64 x t_opt (14.4M env steps, a second
# sweep and tests on the other core; last), against ws13's 76 at 1.56: not shipped.
name: generalists_arm_ws16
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
  policy_kwargs: "dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
