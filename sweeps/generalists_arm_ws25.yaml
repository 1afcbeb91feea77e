# The arm's workspace generalist with exploring starts: a share of the training resets starts at
# a random state of the instance's optimal motion (a uniform time along it, its speed scaled by a
# uniform factor in [0, 1]); evaluation always starts at rest.  Diagnosis behind it (session 19):
# the shipped agent (ws18, 78 of 100 held-out instances at 1.55 x t_opt) follows the optimum for
# 25 steps, then coasts and brakes gently: a cautious policy never visits the fast states near the
# goal, so it never learns to brake from them, and going fast stays a risk in its value.  Here
# exploring_starts 0.3 and 0.7; ws18's recipe and seed otherwise (the lump).  30 min per trial,
# the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ws25.yaml --out runs/generalists_arm_ws25 --cpus 2
# Result (2026-12-22): exploring_starts 0.3: 57 of 100 held-out instances at 1.639 x t_opt (15.5M env
# steps); 0.7: 60 at 1.628 (16.2M); against ws18's 78 at 1.55 (29.6M steps, run alone in its
# session).  Half ws18's steps in the same 30 min: sweeps/generalists_arm_ws26.yaml runs ws18's
# recipe itself beside 0.7, to tell the method from the machine: 69 at 1.79 for ws18's recipe and
# 60 at 1.71 for 0.7 there.  Not shipped.
name: generalists_arm_ws25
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
  exploring_starts: {grid: [0.3, 0.7]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
