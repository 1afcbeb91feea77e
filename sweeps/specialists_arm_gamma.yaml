# The arm's PPO specialist (torque control, default instance) at shorter horizons than the shipped
# agent's gamma 0.99 (baselines/trained/ftgym__TwoLinkLine-v0: 1.053 x t_opt; results/ppo_study.md:
# 0.995 -> 0.99 took it from 1.099 to 1.053; on the mass's workspace generalist 0.98 beat 0.99),
# 3M steps each, both at once on the two cores:
#   python -m baselines.sweep sweeps/specialists_arm_gamma.yaml --out runs/specialists_arm_gamma --cpus 2
#   python benchmarks/ship_specialists.py --out runs/specialists_arm_gamma --spec sweeps/specialists_arm_gamma.yaml
name: specialists_arm_gamma
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 3000000
env_kwargs: {}
hp: {gamma: {grid: [0.98, 0.985]}}
evaluation: {eval_freq: 50000, eval_episodes: 1, random_instances: 0, heldout: 0, checkpoint_freq: 200000}
cpus_per_trial: 1
