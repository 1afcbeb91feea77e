# SAC and TD3 specialists on each env's default instance (the chapter's example), the settings of
# baselines/hyperparams/<algo>.yml + ftgym.yml, their n_timesteps (300k) or 15 min, whichever
# ends first, one seed each:
#   python -m baselines.sweep sweeps/specialists_offpolicy.yaml --out runs/specialists_offpolicy --cpus 2
# The best model of each run on its task is shipped as baselines/trained/<env>__<algo>.
name: specialists_offpolicy
env: [ftgym/SlidingMass-v0, ftgym/Brachistochrone-v0, ftgym/TwoLinkLine-v0]
algo: [sac, td3]
seeds: [0]
timesteps: 300000
time_budget: 900
env_kwargs: {}
evaluation: {eval_freq: 10000, eval_episodes: 1, random_instances: 0, validation: 0, checkpoint_freq: 50000}
cpus_per_trial: 1
