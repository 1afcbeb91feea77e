# ftgym's training extras per env, read by train.py on top of ppo.yml (same env keys):
#   shaping       scale of the potential-based shaping of baselines.shaping (0: the env's -dt reward)
#   shaping_kind  l1 | log
#   shaping_gamma the shaping's discount: 1 (default; every recipe here) or "matched" (the algorithm's gamma,
#                 the one that leaves the optimal policy unchanged; with 1 and gamma < 1 the shaping
#                 charges the goal errors, the rates among them, per step: a premium on slowness)
#   log_features  append sign(o) log(1 + |o| / tol) of the goal-relative observations
#   action_repeat decide every K env steps, hold the action
#   action_gain   G >= 1: the env gets clip(G a, -1, 1) of the policy's action a (sharper bang-bang
#                 switches from a smooth Gaussian mean; lower log_std_init by log G to keep the noise)
#   action_levels discrete actions: n evenly spaced levels per actuator (2 = bang-bang)
#   curriculum    goal scales (tolerance multipliers, 1 = the task) trained in turn, each until the
#                 deterministic policy reaches its goal set or its share of the budget is spent
#   curriculum_success  success rate that ends a stage (0.8)
#   curriculum_kwargs   env arguments scaled with the goal scale in each stage (e.g. [line_tol]: the
#                 arm's tube around the line, loose while the goal is; the task's value in the last)
#   explore_anneal      [start, final]: from that fraction of the run on, exploration goes down
#                 linearly to final at its end (PPO: a cap on the log std; TD3/SAC with noise_type:
#                 the action noise's standard deviation), so that training meets what the
#                 deterministic evaluation does (off by default)
#   lr_anneal     [start, final]: from that fraction of the run on, the learning rate goes down
#                 linearly to final times itself at its end (wall time under --time-budget; off by
#                 default), so that the last model settles
#   stall_end     K: a training episode whose observation stays exactly the same for K decisions
#                 (the mass held at rest by static friction) ends as a failure with the cost of
#                 waiting for the time limit, -(max_time - time) (native vector envs; 0 = off)
#   failure_cost  lump (default): a failure costs the env's -(max_time - time) | discounted: what waiting
#                 for the time limit costs under the algorithm's gamma, -D (1 - gamma^n) / (1 - gamma)
#                 for the n decisions of D s left | a number g in (0, 1]: that cost under the discount g.
#                 With the lump and gamma < 1 a failure costs far more than never arriving (the arm
#                 at 0.98: up to 2 against 0.25)
#   exploring_starts  p in [0, 1]: that share of the training resets starts at a random state of the
#                 instance's optimal motion (a uniform time, its speed scaled by a uniform factor in
#                 [0, 1]; the arm only); evaluation starts at rest (0 = off)
# The defaults are the winners of benchmarks/ppo_study.py (results/ppo_study.md).
ftgym/SlidingMass-v0:
  shaping: 1.0
  log_features: True
  curriculum: [10, 3, 1]

ftgym/TwoLinkLine-v0:
  shaping: 1.0
  curriculum: [10, 5, 3, 2, 1.5, 1]

ftgym/Brachistochrone-v0:
  shaping: 1.0
  curriculum: [10, 3, 1]

ftgym/RobotPath-v0:
  shaping: 1.0
  curriculum: [10, 3, 1]
