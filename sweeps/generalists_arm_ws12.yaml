# The arm's workspace generalist in torque control: the shipped recipe and seed
# (sweeps/generalists_arm_ws11.yaml: 128 envs, the minibatch 2048, seed 1; 57 of 100 held-out
# instances at 1.77 x t_opt, 6.9M steps in 30 min, the evaluation still rising when time ran out)
# with 5 epochs per update instead of 10.  Measured on one core: a 16384-step rollout costs about
# 1.7 s in the env (random actions) and 1.4 s in the 10 epochs of updates, so 5 epochs buy about a quarter more env
# steps in the same 30 min, each sample used half as often.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ws12.yaml --out runs/generalists_arm_ws12 --cpus 1
# Result (2026-12-18): 76 of 100 held-out instances at 1.62 x t_opt (ws11: 57 at 1.77): 16.3M env
# steps in the 30 min (ws11: 6.9M), every curriculum stage reached by 3.6M; shipped.  The workspace
# target (>= 0.90, <= 1.15) still missed.
name: generalists_arm_ws12
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
hp:
  gamma: 0.98
  log_features: true
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 5
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
