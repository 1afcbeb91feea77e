# The arm's chapter generalist, sixth round: the shipped recipe (sweeps/generalists_arm_ch4.yaml:
# gamma 0.98, log features, shaping 0.3; 100 of 100 held-out instances at 1.177 x t_opt, the
# target is <= 1.10) with larger batches: 64 envs x 128 steps (8192 per update, the minibatch
# 1024, an eighth as on the mass, where 128 envs took the workspace generalist from 82 to 95 of
# 100, and as in sweeps/generalists_arm_path3.yaml, where 64 envs trained the arm's chapter
# preset in path control).  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ch6.yaml --out runs/generalists_arm_ch6 --cpus 1
# Result (2026-12-18): 99 of 100 held-out instances at 1.116 x t_opt (13.7M steps; every
# curriculum stage by 0.7M; the last model), against the shipped 100 at 1.177: shipped, as the
# ship stage now ranks the time first where both meet the success target.  The ratio target
# (<= 1.10) is still missed.
name: generalists_arm_ch6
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
  n_envs: 64
  batch_size: 1024
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
