# VOID (2026-12-18): these results were scored on path control before its fix, where a tip that
# ran past the end of the line was shown at the goal; the agents had learned to overshoot and
# stop.  On the fixed env the shipped ones arrived on 7 (chapter) and 8 (workspace) of 100.  See
# sweeps/generalists_arm_path3.yaml and _path4.yaml for runs on the fixed env.
# The arm's generalists in path-control mode (the action is the path acceleration along the line,
# between the admissible bounds at the current path state), on both task presets, the parameters
# observed; the path specialist's recipe (baselines/trained/ftgym__TwoLinkLine-v0__path: 1.007 x
# t_opt in 1M steps).  30 min per run, the two runs side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_path.yaml --out runs/generalists_arm_path --cpus 2
# Scored on the leaderboard's 100 held-out instances of each preset (reset seeds 10000 and up).
# Result (2026-12-17, 3.1M steps each): the chapter preset 98 of 100 at 1.063 x t_opt (the issue's
# chapter target, >= 95 % and <= 1.10, met in path control; torque control: 100 at 1.177), the
# workspace preset 43 of 100 at 4.29 (its best model at 1.2M steps); both shipped as the variants
# chapter_path and workspace_path.
name: generalists_arm_path
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: {grid: [chapter, workspace]}
  observe_params: true
  control: path
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
