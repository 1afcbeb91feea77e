# The arm's PPO specialist (torque control, default instance) with the shipped agent's settings
# (gamma 0.99, 3M steps; baselines/trained/ftgym__TwoLinkLine-v0/train.sh: 1.053 x t_opt) on
# three more training seeds, one at a time on one core:
#   python -m baselines.sweep sweeps/specialists_arm_seeds.yaml --out runs/specialists_arm_seeds --cpus 1
#   python -m benchmarks ship_specialists --out runs/specialists_arm_seeds --spec sweeps/specialists_arm_seeds.yaml
# (ships a run only where it beats the shipped agent on its instance).
# Result (2026-12-15, 3M steps, 9-21 min each): seed 1 never arrives, seeds 2 and 3 reach
# 1.099 x t_opt; the shipped seed-0 agent (1.053) stays.  The seed spread of this recipe is
# wider than the gap to the 1.03 target: more seeds of it are not the way there.
name: specialists_arm_seeds
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1, 2, 3]
timesteps: 3000000
env_kwargs: {}
hp: {gamma: 0.99}
evaluation: {eval_freq: 50000, eval_episodes: 1, random_instances: 0, validation: 0, checkpoint_freq: 200000}
cpus_per_trial: 1
