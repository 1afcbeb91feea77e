# The arm's chapter generalist, a second round after sweeps/generalists_arm_gamma.yaml (gamma 0.99:
# 55 of 100 held-out instances at 1.77 x t_opt, shipped): the mass's workspace lesson (a shorter
# horizon, gamma 0.98, lifted it from 75 to 82 %) and log features of the goal errors (the tip
# must land within 1 mm on lines of about 2 m), 30 min each, one after the other on one core:
#   python -m baselines.sweep sweeps/generalists_arm_ch2.yaml --out runs/generalists_arm_ch2 --cpus 1
# Result (2026-12-15): without log features 45 of 100 held-out instances at 1.74 x t_opt; with them
# 98 at 1.166 (shipped; the target is >= 95 % and <= 1.10).
name: generalists_arm_ch2
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp:
  gamma: 0.98
  log_features: {grid: [false, true]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
