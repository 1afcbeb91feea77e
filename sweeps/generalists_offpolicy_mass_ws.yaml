# SAC generalist of the mass's workspace preset at issue 10's per-agent budget (30 min, one core),
# the parameters observed.  On the chapter preset SAC's 30 minutes reached 98 % of the held-out
# instances at 1.162 x t_opt (sweeps/generalists_offpolicy_mass.yaml); PPO's best workspace agent
# arrives on 82 % at 1.275 (the target is >= 90 %, <= 1.15):
#   python -m baselines.sweep sweeps/generalists_offpolicy_mass_ws.yaml --out runs/generalists_offpolicy_mass_ws --cpus 1
# Result (2026-12-17): 451k steps, best model at 400k; 51 of 100 held-out instances at 1.499 x
# t_opt (worst 11.4): below PPO's 82 % at 1.275.  Shipped as the workspace SAC agent (it was the
# leaderboard's 45 s run, 0 %) with benchmarks/leaderboard.py --out runs/generalists_offpolicy_mass_ws
# --spec sweeps/generalists_offpolicy_mass_ws.yaml --stage ship.
name: generalists_offpolicy_mass_ws
env: ftgym/SlidingMass-v0
algo: sac
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
