# The arm's workspace generalist in torque control with the potential on the position errors
# alone: the shipped recipe and seed (sweeps/generalists_arm_ws13.yaml: 128 envs, the minibatch
# 2048, 3 epochs per update, seed 1; 76 of 100 held-out instances at 1.56 x t_opt) with
# shaping_kind: position.  Why: with the shaping's discount 1 and gamma 0.98 the l1 potential on
# the goal errors adds about 0.02 |errors| per step to the cost (baselines.training.Setup's
# shaping_gamma), four times the time cost of a step (dt = 0.005) at an error of 1, and the joint
# rates are among those errors: a premium on moving slowly.  The shipped agent is slow throughout
# (it saturates an actuator on 0-49 % of its steps, the optimum on all of them).  On the position
# errors alone the premium pays for closing the distance, not for creeping.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws17.yaml --out runs/generalists_arm_ws17 --cpus 1
# Result (2026-12-18): 69 of 100 held-out instances at 1.61 x t_opt (28.9M env steps, the last model),
# against ws13's 76 at 1.56: the premium on the rates is not what keeps it slow; not shipped.
name: generalists_arm_ws17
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
  shaping_kind: position
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
