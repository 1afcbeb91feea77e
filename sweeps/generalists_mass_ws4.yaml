# The mass's workspace generalist, fourth round: the shipped recipe (sweeps/generalists_mass_ws2.yaml,
# seed 1 at gamma 0.98: no gSDE, the finer curriculum; 82 of 100 held-out instances at 1.275 x t_opt,
# the target is >= 90 %, <= 1.15) with PPO's initial exploration at 0.14 of the force range
# (log_std_init -2, was -1: 0.37), as for the arm (sweeps/generalists_arm_ch3.yaml), on the same
# seed, 30 min (ws2 had 25), one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws4.yaml --out runs/generalists_mass_ws4 --cpus 1
name: generalists_mass_ws4
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  use_sde: false
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.0)"
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, heldout: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
