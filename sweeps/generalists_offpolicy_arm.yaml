# SAC and TD3 generalists of the arm (torque control) on both task presets at issue 10's
# per-agent budget (30 min each, one core per trial, two trials side by side), the parameters and
# the line's frame observed (the shipped PPO workspace agent's observations).  The shipped SAC and
# TD3 arm generalists were the leaderboard's 45 s runs (0.8 min, 0 of 100); the bead's and the
# mass's off-policy generalists had their 30 minutes (sweeps/generalists_offpolicy_*.yaml), the
# arm's had not.  PPO's best: chapter 99 of 100 at 1.098, workspace 78 at 1.552.
#   python -m baselines.sweep sweeps/generalists_offpolicy_arm.yaml --out runs/generalists_offpolicy_arm --cpus 2
# Result (2026-12-22), 100 held-out instances each: chapter SAC 166k steps, TD3 252k; workspace SAC
# 305k, TD3 498k; none arrives anywhere (0 of 100 for all four, and 0 of 20 in every model
# selection); on the chapter preset SAC is still moving at the time limit on all 100, TD3 on 80 (20
# leave the tube); on the workspace SAC leaves the tube on 53 and moves at the limit on 47, TD3 on 86
# and 14 (results/failure_modes.md).  Shipped (the 45 s runs they replace had 0 as well) with
#   benchmarks/leaderboard.py --out runs/generalists_offpolicy_arm --spec sweeps/generalists_offpolicy_arm.yaml --stage ship
name: generalists_offpolicy_arm
env: ftgym/TwoLinkLine-v0
algo: [sac, td3]
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: {grid: [chapter, workspace]}
  observe_params: true
  observe_line: true
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
