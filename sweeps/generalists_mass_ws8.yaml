# The mass's workspace generalist against its stalls: the shipped recipe and seed
# (sweeps/generalists_mass_ws2.yaml, seed 1, gamma 0.98: 82 of 100 held-out instances at 1.275;
# 12 of its 18 failures at rest 1-8 tolerances short of the goal, results/failure_modes.md) with
# exploration annealed in the second half of the run (explore_anneal: PPO's log std capped on a
# line from -1 at that fraction of the run to the final value at its end), so that late training
# plays what the deterministic evaluation plays and pays for a stall.  Less noise from the start
# (ws6, log_std_init=-2) never learned to arrive; here the noise goes only once it has.
# 30 min each, one core each:
#   python -m baselines.sweep sweeps/generalists_mass_ws8.yaml --out runs/generalists_mass_ws8 --cpus 2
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
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, heldout: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
