# A paired check of observe_bounds (sweeps/generalists_arm_ws27.yaml) on a new seed: the
# control (ws18's recipe) and observe_bounds side by side on seed 3, in one run on the same
# machine, so that both see the same training rate.  30 min per trial, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ws28.yaml --out runs/generalists_arm_ws28 --cpus 2
# Result (2026-12-22, 7-8k env steps/s per trial): the control 57 of 100 held-out instances at
# 1.661 x t_opt (14.8M env steps), observe_bounds 58 at 1.545 (14.1M).  On the 45 instances both
# finish: 1.542 against 1.632, observe_bounds faster on 31.  With ws27 (seeds 1, 2) and ws26's
# control: observe_bounds is faster where both arrive on all three seeds and arrives about as
# often; far from the target (>= 90 at <= 1.15), not shipped (ws18: 78 at 1.55, twice the steps).
name: generalists_arm_ws28
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [3]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
  observe_bounds: {grid: [false, true]}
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
