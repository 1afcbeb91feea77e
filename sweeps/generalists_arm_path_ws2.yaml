# VOID (2026-12-18): these results were scored on path control before its fix, where a tip that
# ran past the end of the line was shown at the goal; the agents had learned to overshoot and
# stop.  On the fixed env the shipped ones arrived on 7 (chapter) and 8 (workspace) of 100.  See
# sweeps/generalists_arm_path3.yaml and _path4.yaml for runs on the fixed env.
# The arm's workspace generalist in path control, second round.  sweeps/generalists_arm_path.yaml
# (the path specialist's recipe) arrived on 43 of 100 held-out instances at 4.29 x t_opt, its
# best model at 1.2M of 3.1M steps; here with the two changes that made the torque-mode arm
# learn (gamma 0.98 and log-scaled goal errors as inputs, sweeps/specialists_arm_gamma.yaml).
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_path_ws2.yaml --out runs/generalists_arm_path_ws2 --cpus 1
# Result (2026-12-17): diverged at about 1.4M steps (the policy's parameters NaN; its periodic
# evaluation had never done better than 4 of 5 curriculum-stage episodes); the trial ended in an
# error, which is why baselines/training.py now ends a diverged run with its best model.
name: generalists_arm_path_ws2
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  control: path
hp:
  gamma: 0.98
  log_features: true
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
