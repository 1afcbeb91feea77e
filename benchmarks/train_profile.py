"""Training throughput and where the time goes: env vs network.

PPO with each env's YAML hyperparameters on the same wrapper stack as train.py, for a
fixed number of env steps; the wall time is split into

* **env**: inside the VecEnv ``step`` (physics, autoreset, monitor, shaping, normalization),
* **policy (rollout)**: the rest of the rollout collection (network forward pass for the
  actions and values, buffer writes),
* **update**: ``PPO.train`` (the epochs of minibatch gradient steps).

Gymnasium's Pendulum-v1 (a DummyVecEnv of the same number of envs, no shaping, no gSDE,
the mass's network and PPO settings) is run the same way in the same process as the peer.  One training at a time, torch on one
thread.  Also writes a cProfile of an extra run of the first env (top functions by own time).

    .venv/bin/python -m benchmarks train_profile [--steps 100000]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import time

from benchmarks._common import RESULTS, ROOT, command, machine

ENVS = ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0", "Pendulum-v1"]


def _timed_training(env_id: str, steps: int, profile: bool = False):
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

    from baselines import training as train

    torch.set_num_threads(1)
    key = env_id if env_id.startswith("ftgym/") else "ftgym/SlidingMass-v0"  # Pendulum: the mass's PPO settings
    setup, hp = train.split_hyperparams(
        train.load_hyperparams(os.path.join(ROOT, "baselines", "hyperparams", "ppo.yml"), key))
    n_envs, policy = setup.n_envs, setup.policy
    if env_id.startswith("ftgym/"):  # the shipped settings: shaping, log features, gSDE, normalization
        venv = train.make_env(env_id, n_envs, 0, {}, setup.shaping, hp["gamma"], setup.normalize,
                              shaping_kind=setup.shaping_kind, log_feats=setup.log_features)
    else:  # the peer with plain PPO (no gSDE) and observation normalization
        for k in ("use_sde", "sde_sample_freq"):
            hp.pop(k, None)
        venv = VecNormalize(VecMonitor(DummyVecEnv([lambda: gym.make(env_id)] * n_envs)), gamma=hp["gamma"],
                            norm_obs=True, norm_reward=False)
    clock = {"env": 0.0, "update": 0.0}
    step_wait = venv.step_wait

    def timed_step_wait():
        t = time.perf_counter()
        out = step_wait()
        clock["env"] += time.perf_counter() - t
        return out

    venv.step_wait = timed_step_wait
    model = PPO(policy, venv, seed=0, device="cpu", verbose=0, **hp)
    train_fn = model.train

    def timed_train():
        t = time.perf_counter()
        train_fn()
        clock["update"] += time.perf_counter() - t

    model.train = timed_train
    prof = cProfile.Profile() if profile else None
    t0 = time.perf_counter()
    if prof:
        prof.enable()
    model.learn(steps)
    if prof:
        prof.disable()
    wall = time.perf_counter() - t0
    rollout_other = wall - clock["env"] - clock["update"]
    row = {"env": env_id, "n_envs": n_envs, "steps": int(model.num_timesteps), "wall_s": wall,
           "steps_per_s": model.num_timesteps / wall, "env_s": clock["env"], "policy_rollout_s": rollout_other,
           "update_s": clock["update"]}
    text = None
    if prof:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(20)
        text = s.getvalue()
    return row, text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--envs", nargs="+", default=ENVS)
    ap.add_argument("--out", default=os.path.join(RESULTS, "train_profile"))
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from ftsolver.io import write_json_atomic, write_text_atomic

    for e in args.envs:  # warm-up: numba compilation and first imports stay out of the timings
        _timed_training(e, 2048)
    rows = [_timed_training(e, args.steps)[0] for e in tqdm(args.envs, desc="profile", unit="env")]
    _, prof_text = _timed_training(args.envs[0], args.steps, profile=True)  # separate run: cProfile slows it
    peer = next((r for r in rows if r["env"] == "Pendulum-v1"), None)
    lines = ["# PPO training throughput and where the time goes", "",
             f"Command: `{command()}`  ", f"{args.steps} env steps per env, one training at a time, torch on one "
             "thread, each env's shipped PPO settings (Pendulum-v1 with the mass's, without gSDE).  `env` = inside VecEnv.step "
             "(physics + wrappers), `policy` = the rest of the rollout (network forward, buffer), `update` = "
             "PPO.train (gradient epochs).", "",
             "| env | n_envs | env steps/s | vs Pendulum-v1 | env | policy (rollout) | update |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        w = r["wall_s"]
        ratio = f"{r['steps_per_s'] / peer['steps_per_s']:.2f}x" if peer else "-"
        lines.append(f"| {r['env']} | {r['n_envs']} | {r['steps_per_s']:.0f} | {ratio} | "
                     f"{100 * r['env_s'] / w:.0f} % | {100 * r['policy_rollout_s'] / w:.0f} % | "
                     f"{100 * r['update_s'] / w:.0f} % |")
    write_text_atomic(args.out + ".md", "\n".join(lines) + "\n")
    write_json_atomic(args.out + ".json", {"command": command(), "machine": machine(), "rows": rows})
    if prof_text:
        write_text_atomic(args.out + "_cprofile.txt", f"# {command()}\n# cProfile of {args.envs[0]}\n" + prof_text)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
