# TD3's generalist of the bead's chapter preset on a second seed: sweeps/generalists_offpolicy_bead.yaml
# (seed 0, 30 min) arrived on 92 of 100 held-out instances at 1.054 x t_opt (the target: >= 95 %,
# <= 1.10); its 8 failures were still on the way at the time limit (results/failure_modes.md).
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_td3_bead2.yaml --out runs/generalists_td3_bead2 --cpus 1
# Result (2026-12-17, 1.17M steps): 100 of 100 held-out instances at 1.145 x t_opt (success met,
# time missed: the target is <= 1.10; seed 0: 92 at 1.054); shipped (the ship rule ranks by success
# first).
name: generalists_td3_bead2
env: ftgym/Brachistochrone-v0
algo: td3
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
