# The arm's workspace generalist in path control with a failure charged its discounted cost.
# Played, the shipped workspace_path agent (sweeps/generalists_arm_path4.yaml: 14 of 100
# held-out instances at 3.79 x t_opt, 12 on the fixed env) ramps its path acceleration down
# from the upper bound at step 10 to -0.44 of the range at step 60 where the optimum stays on it
# until step 38 and then brakes at the lower bound, and then creeps towards the end of the line
# (0.5 % of it left after 200 steps, the optimum done at 70): overrunning the end, or the
# speed the path can brake from, is a failure that costs the lump -(max_time - time), up to
# 2, where never arriving costs at most dt / (1 - gamma) (1.0 at PPO's 0.995, 0.25 at 0.98).
# Here failure_cost: discounted (baselines.vec_env.DiscountedFailure), at the default gamma and
# at 0.98; path4's recipe otherwise.  30 min per trial, the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_path5.yaml --out runs/generalists_arm_path5 --cpus 2
# Result (2026-12-18): gamma 0.995: 7 of 100 held-out instances at 3.16 x t_opt (11.8M env steps);
# gamma 0.98: diverged at 3.6M steps (the policy's mean NaN, as path_ws2 at that gamma), its best
# model 13 of 100 at 2.32.  path4 (the lump, gamma 0.995): 14 at 3.79.  No curriculum stage
# reached in either: the failure's cost is not what holds path control back on this preset.  The
# gamma 0.98 model shipped as workspace_path (13 of 100 beats the 12 at 3.87 that path4's agent
# reaches on the fixed env; benchmarks/leaderboard.py --stage ship).
name: generalists_arm_path5
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  control: path
  observe_bounds: true
hp:
  n_envs: 64
  batch_size: 1024
  failure_cost: discounted
  gamma: {grid: [0.995, 0.98]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
