# SAC and TD3 generalists of the bead's chapter preset with issue 10's per-agent budget (30 min
# each, one after the other on one core), the parameters observed.  The leaderboard's 45 s runs
# (20-30k env steps) reach 0 to 4 % of the held-out instances; this asks what the full budget
# buys on the env where PPO's generalist arrives on 100 %:
#   python -m baselines.sweep sweeps/generalists_offpolicy_bead.yaml --out runs/generalists_offpolicy_bead --cpus 1
# Result (2026-12-17), 100 held-out instances: SAC 186k steps, 60 % at 1.98 x t_opt; TD3 483k steps,
# 92 % at 1.054 (both shipped: the leaderboard's 45 s runs reached 0 % and 2 %; the target is >= 95 %,
# <= 1.10).  Shipped with benchmarks/leaderboard.py --out runs/generalists_offpolicy_bead
# --spec sweeps/generalists_offpolicy_bead.yaml --stage ship.
name: generalists_offpolicy_bead
env: ftgym/Brachistochrone-v0
algo: [sac, td3]
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
