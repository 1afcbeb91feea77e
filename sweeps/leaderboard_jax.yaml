# The leaderboard at budgets that tell the algorithms apart (python -m benchmarks leaderboard
# --spec sweeps/leaderboard_jax.yaml --out runs/leaderboard_jax; interrupted, the same command
# goes on from Ray Tune's state and the runs' checkpoints): every env on both task presets, PPO,
# SAC and TD3, 5 training seeds each, on the JAX backend (train.py --backend jax), budgeted in env
# steps: 10M for PPO, 600k for SAC and TD3 (at the YAML's 0.25 gradient steps per env step).
# Each algorithm trains with its recipe per env (sweeps/leaderboard_recipes/: the shipped
# generalists'), the arm observing its line as its generalists do.
# Why these budgets: the 90 s runs of sweeps/leaderboard.yaml (PPO ~250k env steps, SAC/TD3 ~30k)
# scored 0 % on both arm cells; with these recipes 5M JAX PPO steps (about 70 s of one core)
# already arrive on 55-60 % of the workspace instances of the mass and the arm (probe runs, seed
# 0, 20 validation instances), and the shipped generalists that meet their targets took 3-30M.
# SAC and TD3 run at 2.6-3.7k env steps/s on JAX (results/jax_speed.md): 600k steps are 3-4
# minutes each, and the 90 runs take about 2.5 h on this 2-core machine.
name: leaderboard_jax
backend: jax
env: [ftgym/SlidingMass-v0, ftgym/TwoLinkLine-v0, ftgym/Brachistochrone-v0]
algo: [ppo, sac, td3]
seeds: [0, 1, 2, 3, 4]
timesteps: {ppo: 10000000, sac: 600000, td3: 600000}
time_budget: null
hyperparams: sweeps/leaderboard_recipes
env_kwargs:
  task_distribution: {grid: [chapter, workspace]}
  observe_params: true
env_kwargs_per_env:
  ftgym/TwoLinkLine-v0: {observe_line: true}
evaluation: {eval_freq: 100000, eval_episodes: 20, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
