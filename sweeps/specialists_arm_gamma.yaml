# The arm's PPO specialist (torque control, default instance) with what lifted the arm's chapter
# generalist from 55 to 98 % (sweeps/generalists_arm_ch2.yaml: gamma 0.98 and log features of the
# goal errors), against the shipped agent's gamma 0.99 (baselines/trained/ftgym__TwoLinkLine-v0:
# 1.053 x t_opt), 3M steps each, both at once on the two cores:
#   python -m baselines.sweep sweeps/specialists_arm_gamma.yaml --out runs/specialists_arm_gamma --cpus 2
#   python -m benchmarks ship_specialists --out runs/specialists_arm_gamma --spec sweeps/specialists_arm_gamma.yaml
# Result (2026-12-15): with log features 1.019 x t_opt (shipped: the 1.03 target met, was 1.053);
# without them 1.248.
name: specialists_arm_gamma
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 3000000
env_kwargs: {}
hp: {gamma: 0.98, log_features: {grid: [false, true]}}
evaluation: {eval_freq: 50000, eval_episodes: 1, random_instances: 0, validation: 0, checkpoint_freq: 200000}
cpus_per_trial: 1
