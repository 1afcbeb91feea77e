# The arm's workspace generalist in torque control with the learning rate annealed: the shipped
# recipe and seed (sweeps/generalists_arm_ws13.yaml: 128 envs, the minibatch 2048, 3 epochs per
# update, seed 1; 76 of 100 held-out instances at 1.56 x t_opt) with lr_anneal: [0.3, 0.1], the
# rate constant over the first 30 % of the 30 minutes (the curriculum's stages take the first
# ~3M steps) and then on a line down to a tenth of it.  Why: over ws13's last 15M steps its
# periodic evaluations (20 instances) swung between 0.4 and 1.0 success: the policy keeps moving
# at a constant rate, and the model kept is the luckiest of those swings.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws18.yaml --out runs/generalists_arm_ws18 --cpus 1
# Result (2026-12-18): 78 of 100 held-out instances at 1.5515 x t_opt (29.6M env steps, the last
# model, where ws13 kept its best at 27.0M), against ws13's 76 at 1.5646: shipped (better on both
# counts on the same instances, by about a seed's spread).  The workspace target still missed.
name: generalists_arm_ws18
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
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
