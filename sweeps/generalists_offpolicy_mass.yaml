# SAC and TD3 generalists of the mass's chapter preset with issue 10's per-agent budget (30 min
# each, side by side on two cores), the parameters observed.  The leaderboard's 45 s runs
# (20-30k env steps) reach 0 to 4 % of the held-out instances; this asks what the full budget
# buys on the env where PPO's generalist arrives on 99 %:
#   python -m baselines.sweep sweeps/generalists_offpolicy_mass.yaml --out runs/generalists_offpolicy_mass --cpus 2
# Result (2026-12-17), 100 held-out instances: SAC 285k steps, 98 % at 1.162 x t_opt; TD3 457k steps,
# 78 % at 1.179 (both shipped: the leaderboard's 45 s runs reached 0 %; the target is >= 95 %,
# <= 1.10).  Shipped with benchmarks/leaderboard.py --out runs/generalists_offpolicy_mass
# --spec sweeps/generalists_offpolicy_mass.yaml --stage ship.
name: generalists_offpolicy_mass
env: ftgym/SlidingMass-v0
algo: [sac, td3]
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
