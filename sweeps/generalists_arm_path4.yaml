# The arm's workspace generalist in path control, observing its action range.  With the path
# specialist's recipe and larger batches (sweeps/generalists_arm_path3.yaml) the chapter preset
# reached every curriculum stage within 0.7M steps, the workspace preset not even the first
# (goal scale 10) in 1.35M: over the workspace's masses, lengths and torque limits the admissible
# path accelerations at a state range over orders of magnitude, and the policy sees them only
# through the 13 parameters.  Here it also observes them (observe_bounds: the lowest and highest
# admissible path acceleration at the current state, log-scaled: the action's own range);
# path3's recipe otherwise.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_path4.yaml --out runs/generalists_arm_path4 --cpus 1
# Result (2026-12-18): 14 of 100 held-out instances at 3.79 x t_opt (path3's workspace trial: 1 at
# 5.07); still no curriculum stage reached (the first, goal scale 10, given up at 0.7M steps);
# shipped as workspace_path (the earlier one: 8 at 6.61).  Far from the target (>= 90 %, <= 1.15).
name: generalists_arm_path4
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  control: path
  observe_bounds: true
hp:
  n_envs: 64
  batch_size: 1024
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
