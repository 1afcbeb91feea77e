# The mass's workspace generalist against its stalls, second try: the shipped run's recipe, seed
# and budget (sweeps/generalists_mass_ws2.yaml, seed 1, gamma 0.98, 25 min: 82 of 100 held-out
# instances at 1.275; 12 of its 18 failures at rest 1-8 tolerances short of the goal,
# results/failure_modes.md) with stall_end: a training episode whose state has not changed for
# K decisions ends as a failure with the cost of waiting for the time limit, paid at once.  With
# gamma 0.98 that cost, spread over the time left, weighed next to nothing (the annealing of
# sweeps/generalists_mass_ws8.yaml, which made training stall as evaluation does, lost success).
# K = 10 and 25 decisions (0.2 and 0.5 s), 25 min each, one core each:
#   python -m baselines.sweep sweeps/generalists_mass_ws9.yaml --out runs/generalists_mass_ws9 --cpus 2
# Result (2026-12-18): no better.  K = 25: 74 of 100 held-out instances at 1.33 x t_opt (6.8M steps,
# best model at 5.1M; every curriculum stage after the first reached by 2.1M steps), against the
# shipped run's 82 at 1.275 on the same seed and budget.  K = 10: 0 of 100, no curriculum stage
# reached and no evaluation episode arriving in 6.6M steps: with a stall that short ending the
# episode, the policy learned never to be at rest, and arriving means coming to rest.  Not shipped.
name: generalists_mass_ws9
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1500
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
  stall_end: {grid: [10, 25]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
