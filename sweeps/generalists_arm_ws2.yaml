# The arm's workspace generalist, a second round after sweeps/generalists_workspace.yaml (gamma
# 0.99, no log features: 0 of 100 held-out instances arrive).  The chapter preset's recipe
# (sweeps/generalists_arm_ch2.yaml: gamma 0.98 and log features of the goal errors lifted it from
# 45 to 98 %), one seed, 50 min on one core (the other stays free for the benchmarks):
#   python -m baselines.sweep sweeps/generalists_arm_ws2.yaml --out runs/generalists_arm_ws2 --cpus 1
# Result (2026-12-17): stopped at 1.1M steps (17 min): 0 of 55 evaluation episodes arrived, each
# ended off the line or at the time limit; the next round observes the line's frame
# (sweeps/generalists_arm_ws3.yaml).
name: generalists_arm_ws2
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 3000
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  gamma: 0.98
  log_features: true
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
