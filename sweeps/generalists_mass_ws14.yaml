# The mass's workspace generalist with larger batches still.  On seed 1: 16 envs x 128 steps 82 of
# 100 held-out instances at 1.275 x t_opt (sweeps/generalists_mass_ws2.yaml), 32 envs 83 at 1.207
# (ws10), 64 envs 84 at 1.262 (ws12); on seed 0: 16 envs 59 at 1.247 (ws3), 32 envs 74 at 1.406
# (ws13).  Here 128 envs x 128 steps (16384 per update, the minibatch 2048), seed 1;
# 30 min, one core:
#   python -m baselines.sweep sweeps/generalists_mass_ws14.yaml --out runs/generalists_mass_ws14 --cpus 1
# Result (2026-12-18): 95 of 100 held-out instances at 1.202 x t_opt (best model at its
# last evaluations; every curriculum stage after the first reached by 3.2M steps): the success target
# (>= 90 %) met, the time (<= 1.15) not; shipped.
name: generalists_mass_ws14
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
  n_envs: 128
  batch_size: 2048
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
