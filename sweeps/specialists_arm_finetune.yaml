# The arm's PPO specialist (torque control, default instance) fine-tuned from the shipped agent
# (baselines/trained/ftgym__TwoLinkLine-v0: 1.053 x t_opt, gamma 0.99, 3M steps): the task's own
# goal scale only, a smaller learning rate, 1.5M more steps, one trial at a time on one core:
#   python -m baselines.sweep sweeps/specialists_arm_finetune.yaml --out runs/specialists_arm_finetune --cpus 1
# (more seeds of the recipe from scratch spread wider than the gap to 1.03:
# sweeps/specialists_arm_seeds.yaml).
# Result (2026-12-15): learning rate 1e-4: 1.076 x t_opt, 3e-5: 1.065 (the runs' chosen models); the
# fine-tuning moves the policy off its 1.053 and does not find better: the shipped agent stays.
name: specialists_arm_finetune
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 1500000
init: baselines/trained/ftgym__TwoLinkLine-v0
env_kwargs: {}
hp:
  gamma: 0.99
  curriculum: [1]
  learning_rate: {grid: [1.0e-4, 3.0e-5]}
evaluation: {eval_freq: 50000, eval_episodes: 1, random_instances: 0, validation: 0, checkpoint_freq: 200000}
cpus_per_trial: 1
