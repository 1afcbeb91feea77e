# The arm's chapter generalist, third round: the shipped recipe (sweeps/generalists_arm_ch2.yaml:
# gamma 0.98, log features; 98 of 100 held-out instances at 1.166 x t_opt, the target is <= 1.10)
# with PPO's initial exploration at 0.14 of the torque range (log_std_init -2, was -1: 0.37).  The
# shipped agent switches early and creeps into the goal: the motion that is fastest under its
# own exploration noise, as the oracle's is under action noise (results/oracle_noise.md).
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ch3.yaml --out runs/generalists_arm_ch3 --cpus 1
# Result (2026-12-17): stopped after 6 min (1.0M steps): the deterministic policy had not reached
# the first stage's goal set (scale 10) once, where the shipped recipe (log_std_init -1) reaches
# it within 100k steps.  Less initial exploration is not how to get the arm's chapter generalist
# faster: it does not find the goal.
name: generalists_arm_ch3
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
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.0)"
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
