# VOID (2026-12-18): these results were scored on path control before its fix, where a tip that
# ran past the end of the line was shown at the goal; the agents had learned to overshoot and
# stop.  On the fixed env the shipped ones arrived on 7 (chapter) and 8 (workspace) of 100.  See
# sweeps/generalists_arm_path3.yaml and _path4.yaml for runs on the fixed env.
# The arm's chapter-preset generalist in path control on a second seed: sweeps/generalists_arm_path.yaml
# (seed 0) arrived on 98 of 100 held-out instances at 1.063 x t_opt, meeting the chapter target in
# that action space; is that the recipe or the seed?  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_path_ch2.yaml --out runs/generalists_arm_path_ch2 --cpus 1
# Result (2026-12-17, 5.0M steps, best model at 3.2M): 99 of 100 held-out instances at 1.093 x t_opt:
# the chapter target met on this seed too (seed 0: 98 at 1.063); shipped as chapter_path (the ship
# rule ranks by success first).
name: generalists_arm_path_ch2
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
  control: path
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
