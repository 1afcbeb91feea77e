# The arm's workspace generalist, third round.  sweeps/generalists_arm_ws2.yaml (the chapter's
# recipe: gamma 0.98, log features) was stopped after 1.1M steps (17 min): 0 of 55 evaluation
# episodes arrived, every one ended leaving the line (tip > line_tol off it) or at the time limit.
# On lines of any direction the distance to the line is a bilinear function of what the agent
# sees (tip error, line ends); here the env observes it (observe_line=True: the tip's along and
# across errors and rates in the line's frame, the across ones over line_tol).  50 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws3.yaml --out runs/generalists_arm_ws3 --cpus 1
# Result (2026-12-17): 4.8M steps, 0 of 100 held-out instances arrive (not shipped).  The agent
# learned to stay on the line and not to move along it: at the 2 s limit the tip is 0.08-0.9 m
# from the end (staying costs -2 in all, the same as failing at once).
name: generalists_arm_ws3
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 3000
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
hp:
  gamma: 0.98
  log_features: true
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
