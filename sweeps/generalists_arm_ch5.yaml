# The arm's chapter generalist (torque control), fifth round: the shipped recipe
# (sweeps/generalists_arm_ch4.yaml: gamma 0.98, log features, shaping 0.3; 100 of 100 held-out
# instances at 1.177 x t_opt, the target is <= 1.10) with exploration annealed in the second half
# of the run (explore_anneal: PPO's log std capped on a line from -1 to the final value), so that
# the bang-bang sharpens where the shipped agent switches early and creeps into the goal.
# 30 min each, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ch5.yaml --out runs/generalists_arm_ch5 --cpus 2
name: generalists_arm_ch5
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp:
  gamma: 0.98
  log_features: true
  shaping: 0.3
  explore_anneal: {grid: [[0.5, -5.0], [0.6, -7.0]]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, heldout: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
