# PPO hyperparameters per env, in the rl-baselines3-zoo format
# (python -m rl_zoo3.train --algo ppo --env ftgym/SlidingMass-v0 --gym-packages envs
#  --conf-file baselines/hyperparams/ppo.yml).  train.py reads the same file.
# Only keys the zoo understands live here; ftgym's training extras (shaping, curriculum,
# action parameterization) are in ftgym.yml next to this file, which the zoo does not read.
# The defaults are the winners of benchmarks/ppo_study.py (results/ppo_study.md).
ftgym/SlidingMass-v0:
  n_envs: 16
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 128
  batch_size: 256
  gamma: 0.995
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
  use_sde: True
  sde_sample_freq: 4

ftgym/TwoLinkLine-v0:
  n_envs: 16
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 128
  batch_size: 256
  gamma: 0.995
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"

ftgym/Brachistochrone-v0:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: False
  n_steps: 128
  batch_size: 256
  gamma: 0.995
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"

ftgym/RobotPath-v0:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 128
  batch_size: 256
  gamma: 0.995
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
