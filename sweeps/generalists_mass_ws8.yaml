# The mass's workspace generalist against its stalls: the shipped recipe and seed
# (sweeps/generalists_mass_ws2.yaml, seed 1, gamma 0.98: 82 of 100 held-out instances at 1.275;
# 12 of its 18 failures at rest 1-8 tolerances short of the goal, results/failure_modes.md) with
# exploration annealed in the second half of the run (explore_anneal: PPO's log std capped on a
# line from -1 at that fraction of the run to the final value at its end), so that late training
# plays what the deterministic evaluation plays and pays for a stall.  Less noise from the start
# (ws6, log_std_init=-2) never learned to arrive; here the noise goes only once it has.
# 30 min each, one core each:
#   python -m baselines.sweep sweeps/generalists_mass_ws8.yaml --out runs/generalists_mass_ws8 --cpus 2
# Result (2026-12-18, 8.2M and 8.0M steps): worse, not better.  [0.5, -5]: 60 of 100 held-out
# instances at 1.57 x t_opt (best model at 5.2M steps, 1.1M into the annealing); [0.6, -7]: 52 at
# 1.28 (best model at 3.7M, before the annealing began).  The evaluation reward fell as the noise
# went (-3.8 to -8.4 and -2.1 to -10 over the last 3M steps): with little noise PPO's updates lost
# the approach instead of learning to leave the stall.  Not shipped (the shipped run: 82 at 1.275).
name: generalists_mass_ws8
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
  explore_anneal: {grid: [[0.5, -5.0], [0.6, -7.0]]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
