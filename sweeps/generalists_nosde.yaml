# PPO generalists of the mass without gSDE (use_sde: false), both presets, 30 min
# each, the parameters observed:
#   python -m baselines.sweep sweeps/generalists_nosde.yaml --out runs/generalists_nosde --cpus 2
# With gSDE (ppo.yml's default, the winner of the specialist study) the mass generalist of
# sweeps/generalists.yaml never arrived in 30 min (0 of 20 instances; the deterministic policy
# hovered 0.1-1 m off the goal); without it the same run arrives on 97 of 100 held-out instances.
# Scored on the leaderboard's 100 held-out instances (reset seeds 10000 and up).
name: generalists_nosde
env: [ftgym/SlidingMass-v0]            # the only env whose ppo.yml section uses gSDE
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: {grid: [chapter, workspace]}
  observe_params: true
hp: {use_sde: false}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
