# A control for sweeps/generalists_arm_ws25.yaml: ws18's recipe itself (exploring_starts 0, the
# shipped workspace agent's: 78 of 100 held-out instances at 1.55 x t_opt with 29.6M env steps in
# its session) beside exploring_starts 0.7 (ws25: 60 at 1.63 with 16.2M steps), side by side on this
# machine in the same run, seed 1 both.  30 min per trial, one core each:
#   python -m baselines.sweep sweeps/generalists_arm_ws26.yaml --out runs/generalists_arm_ws26 --cpus 2
# Result (2026-12-22): ws18's recipe 69 of 100 held-out instances at 1.786 x t_opt (14.5M env steps);
# exploring_starts 0.7: 60 at 1.710 (15.4M).  This machine trains at half ws18's rate (7-8k env
# steps/s per trial, where ws18 and ws24 had 16-18k), so the same recipe falls from 78 at 1.55 to
# 69 at 1.79.  Against its control, exploring starts give fewer arrivals for a little speed, the
# trade-off the failure's cost gave (ws23, ws24): not what limits the agent.  Not shipped.
name: generalists_arm_ws26
env: ftgym/TwoLinkLine-v0
algo: ppo
seeds: [1]
timesteps: 100000000          # never reached: the time budget ends each run
time_budget: 1800
env_kwargs:
  task_distribution: workspace
  observe_params: true
  observe_line: true
hp:
  gamma: 0.98
  log_features: true
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), log_std_init=-1.0)"
  curriculum_kwargs: [line_tol]
  n_envs: 128
  batch_size: 2048
  n_epochs: 3
  lr_anneal: [0.3, 0.1]
  exploring_starts: {grid: [0.0, 0.7]}
evaluation: {eval_freq: 100000, eval_episodes: 5, random_instances: 20, validation: 100, checkpoint_freq: 200000}
cpus_per_trial: 1
