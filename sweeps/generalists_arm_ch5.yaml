# The arm's chapter generalist (torque control) with the shaping's discount matched to PPO's.
# The shipped one (sweeps/generalists_arm_ch4.yaml: gamma 0.98, log features, shaping 0.3,
# seed 0) arrives on 100 of 100 held-out instances at 1.177 x t_opt.  With gamma_s = 1 and
# PPO's 0.98 its shaping charges (1/0.98 - 1) 0.3 |goal errors| per step against a time cost of
# dt = 0.005: larger than the time cost wherever the errors (rates included) exceed ~0.8.
# Here shaping_gamma: matched; ch4's recipe and seed otherwise.  30 min, one core:
#   python -m baselines.sweep sweeps/generalists_arm_ch5.yaml --out runs/generalists_arm_ch5 --cpus 1
# Result (2026-12-18): stopped by hand at 4.7M steps (18 min): the curriculum's third stage (goal
# scale 3) never reached, in 1.8M steps at it, where ch4 had reached every stage by 0.7M; its
# periodic evaluations on the task timed out throughout.  Matched, the shaping telescopes, and
# what is left to pull the arm to the goal is the discounted time cost: at gamma 0.98 never
# arriving costs dt / (1 - gamma) = 0.25, arriving after 90 steps 0.21.  The historical gamma_s = 1
# is a distortion, but it is what pulls.
name: generalists_arm_ch5
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [0]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: chapter
  observe_params: true
hp:
  gamma: 0.98
  log_features: true
  shaping: 0.3
  shaping_gamma: matched
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
