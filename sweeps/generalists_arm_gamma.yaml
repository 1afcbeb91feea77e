# The arm's chapter generalist with the arm specialist's best discount (gamma 0.99: 1.053 x t_opt
# against 1.10 with ppo.yml's 0.995, results/ppo_study.md), 30 min, the parameters observed:
#   python -m baselines.sweep sweeps/generalists_arm_gamma.yaml --out runs/generalists_arm_gamma --cpus 1
# With 0.995 (sweeps/generalists.yaml) it arrives on 49 of 100 held-out instances, at 1.50 x t_opt.
name: generalists_arm_gamma
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp: {gamma: 0.99}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
