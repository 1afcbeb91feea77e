# Longer single-seed PPO generalists (issue 10's per-agent budget: at most 30 min of training on
# this machine), one per env on the 'chapter' preset, the parameters observed:
#   python -m baselines.sweep sweeps/generalists.yaml --out runs/generalists --cpus 1
# Scored on the same 100 held-out instances as the leaderboard (reset seeds 10000 and up).
name: generalists
env: [ftgym/Brachistochrone-v0, ftgym/TwoLinkLine-v0, ftgym/SlidingMass-v0]
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
