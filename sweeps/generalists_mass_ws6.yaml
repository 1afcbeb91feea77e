# The mass's workspace generalist against its stalls.  results/failure_modes.md: 12 of the shipped
# agent's 18 failures are stalls at rest 1-8 position tolerances short of the goal, where static
# friction holds the mass and the deterministic policy's action lies inside the friction band.  In
# training the stochastic policy's noise breaks such a stall sooner or later, so training never
# has to avoid it.  Two ways to make a stall last in training as in the evaluation, on the shipped
# recipe (gamma 0.98, the finer curriculum, seed 1):
#   * less action noise: log_std_init -2 (sd 0.14 of the action range's half, was 0.37);
#   * gSDE with one noise matrix per rollout (sde_sample_freq -1): the exploration is a fixed
#     function of the state for 128 steps, so a state it holds still it keeps holding still.
# 30 min each, the two side by side, one core each:
#   python -m baselines.sweep sweeps/generalists_mass_ws6.yaml --out runs/generalists_mass_ws6 --cpus 1
#   python -m baselines.sweep sweeps/generalists_mass_ws7.yaml --out runs/generalists_mass_ws7 --cpus 1
# (this file: less noise; generalists_mass_ws7.yaml: gSDE per rollout)
# Result (2026-12-17, seed 1, 30 min each): less noise (this file) 5 of 100 held-out instances at
# 1.78 x t_opt, 7.7M steps; gSDE per rollout (generalists_mass_ws7.yaml) 2 of 100 at 1.81, 7.5M
# steps; neither reached the goal set of any curriculum stage (each ended by its share of the
# time), where the shipped run (82 of 100) reached four of them within 2.2M steps.
# With less exploration the agent no longer learns to arrive; neither shipped.
name: generalists_mass_ws6
env: ftgym/SlidingMass-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
hp:
  curriculum: [10, 5, 3, 2, 1.5, 1]
  gamma: 0.98
  use_sde: false
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.0)"
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
