# PPO hyperparameters per env, in the rl-baselines3-zoo format
# (python -m rl_zoo3.train --algo ppo --env ftgym/SlidingMass-v0 --gym-packages envs
#  --conf-file baselines/hyperparams/ppo.yml).  train.py reads the same file.
# `shaping` is ftgym's own key (ignored by the zoo): the scale of the potential-based
# shaping of baselines.shaping (0 = the env's plain -dt reward).
ftgym/SlidingMass-v0:
  n_envs: 16
  n_timesteps: !!float 3e5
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
  shaping: 1.0

ftgym/TwoLinkLine-v0:
  n_envs: 16
  n_timesteps: !!float 5e5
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
  shaping: 1.0

ftgym/Brachistochrone-v0:
  n_envs: 16
  n_timesteps: !!float 3e5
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
  shaping: 1.0
