# Longer single-seed PPO generalists on the 'workspace' preset of the bead and the arm (issue 10's
# per-agent budget, 30 min each), the parameters observed:
#   python -m baselines.sweep sweeps/generalists_workspace.yaml --out runs/generalists_ws --cpus 1
# Scored on the leaderboard's 100 held-out workspace instances (reset seeds 10000 and up).
name: generalists_workspace
env: [ftgym/Brachistochrone-v0, ftgym/TwoLinkLine-v0]
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
