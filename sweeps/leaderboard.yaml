# The leaderboard's runs (python -m benchmarks leaderboard runs this sweep, then the statistics):
# the generalists of every env on both task presets, PPO, SAC and TD3, 5 training seeds each.
# Budgets are equal wall time per algorithm (time_budget seconds of training per run, the
# curriculum's stages sharing it), not equal env steps: PPO makes several times more env
# steps per second than SAC and TD3 on this machine, and the question a user has is which
# algorithm gets furthest on a fixed machine budget.  90 runs of 90 s, 2 at a time, plus their
# evaluation: about 1.7 h on 2 cores (102 min measured).
name: leaderboard
env: [ftgym/SlidingMass-v0, ftgym/TwoLinkLine-v0, ftgym/Brachistochrone-v0]
algo: [ppo, sac, td3]
seeds: [0, 1, 2, 3, 4]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 90
env_kwargs:
  task_distribution: {grid: [chapter, workspace]}
  observe_params: true
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 5, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
