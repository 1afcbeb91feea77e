# The arm's generalists in path control on the fixed env.  The earlier path agents
# (sweeps/generalists_arm_path.yaml, _ch2) had learned to overshoot the goal, which path control
# then showed at the goal (the geometry clamped to the end of the line): on the fixed env they
# arrive on 7 (chapter) and 8 (workspace) of 100 held-out instances.  The path specialist's
# recipe retrained on the fixed env reaches 1.042 x t_opt in 1M steps.  Here that recipe with the
# mass generalist's lesson, larger batches (64 envs x 128 steps, the minibatch 1024), on both
# presets; 30 min per trial, the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_path3.yaml --out runs/generalists_arm_path3 --cpus 2
# Result (2026-12-18): the chapter preset 93 of 100 held-out instances at 1.226 x t_opt (every
# curriculum stage by 0.7M steps), shipped as chapter_path; the workspace preset 1 of 100 at 5.07
# (the first curriculum stage, goal scale 10, never reached), not shipped.
name: generalists_arm_path3
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: {grid: [chapter, workspace]}
  observe_params: true
  control: path
hp:
  n_envs: 64
  batch_size: 1024
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
