# The arm's workspace generalist observing, in torque mode, the path accelerations along the
# line that the torque limits admit at its current pose and along-line speed (observe_bounds:
# how hard it can brake and push now, computed from the model like the line-frame features).
# When to switch to braking depends on the braking the limits allow, which varies with the
# pose, the masses, the lengths and the limits of every instance; the shipped agent (ws18, 78
# of 100 held-out instances at 1.55 x t_opt) coasts and brakes late and gently, as if unsure of
# it.  ws18's recipe otherwise, on seeds 1 and 2 (ws18 itself: seed 1; ws19, seed 2: 68 at 1.60;
# its control in this session: sweeps/generalists_arm_ws26.yaml).  30 min per trial, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ws27.yaml --out runs/generalists_arm_ws27 --cpus 2
# Result (2026-12-22, on the machine that trained at half ws18's rate): seed 1: 62 of 100 held-out
# instances at 1.590 x t_opt (14.9M env steps); seed 2: 67 at 1.678 (15.4M); against the control
# of that machine (ws26, ws18's recipe, seed 1: 69 at 1.786).  Faster where both arrive (on the
# 53 and 57 instances in common: 1.59 and 1.64 against the control's 1.77 and 1.74), arriving a
# little less: closer to the target than the control on time, not on arrivals.  Not shipped (the
# shipped ws18 agent had twice the steps: 78 at 1.55).
name: generalists_arm_ws27
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1, 2]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
  observe_bounds: true
hp:
  gamma: 0.98
  log_features: true
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
  lr_anneal: [0.3, 0.1]
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
