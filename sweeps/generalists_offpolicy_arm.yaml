# SAC and TD3 generalists of the arm (torque control) on both task presets at issue 10's
# per-agent budget (30 min each, one core per trial, two trials side by side), the parameters and
# the line's frame observed (the shipped PPO workspace agent's observations).  The shipped SAC and
# TD3 arm generalists were the leaderboard's 45 s runs (0.8 min, 0 of 100); the bead's and the
# mass's off-policy generalists had their 30 minutes (sweeps/generalists_offpolicy_*.yaml), the
# arm's had not.  PPO's best: chapter 99 of 100 at 1.098, workspace 78 at 1.552.
#   python -m baselines.sweep sweeps/generalists_offpolicy_arm.yaml --out runs/generalists_offpolicy_arm --cpus 2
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
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, heldout: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
