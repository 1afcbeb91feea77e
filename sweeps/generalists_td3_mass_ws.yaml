# TD3 on the mass's workspace preset, which no TD3 run has tried at issue 10's budget (the
# leaderboard's TD3 cells are short equal-budget runs: 0 %).  PPO's best arrives on 82 of 100
# held-out instances at 1.275 x t_opt (sweeps/generalists_mass_ws2.yaml), SAC's on 51 at 1.50
# (sweeps/generalists_offpolicy_mass_ws.yaml); TD3 met the bead's chapter target where PPO and SAC
# did not.  Its failures being stalls in the friction band, a deterministic actor trained with
# its noise off-policy may hold still less.  The PPO recipe's horizon and curriculum (gamma 0.98,
# the finer stages), seed 1, 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_td3_mass_ws.yaml --out runs/generalists_td3_mass_ws --cpus 1
# Result (2026-12-18): 9 of 100 held-out instances at 2.11 x t_opt; no curriculum stage's goal set reached
# (each stage ended by its share of the time, about 0.95M steps in all).  TD3 does not learn the mass's
# workspace in this budget; not shipped.
name: generalists_td3_mass_ws
env: ftgym/SlidingMass-v0
algo: td3
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
evaluation: {eval_freq: 20000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 50000}
cpus_per_trial: 1
