"""ftgym/RobotPath-v0's speed: steps per second of the single env, side by side with
Gymnasium's MuJoCo Reacher-v5 in the same run, and the cost of a reset with its optimum.

    .venv/bin/python -m benchmarks robot_env_speed [--steps 5000] [--rounds 5] [--load "..."]

Steps: unwrapped envs, uniform random actions (seeded), resets included where an episode
ends; rounds interleave the envs so that machine noise hits them alike; the best round
counts.  RobotPath-v0 on Exercise 14's arm (3 joints) and on UR5 (6 joints, the vendored
URDF) in torque control with the analytic and the MuJoCo physics, and in path control.
The native vector env (``gym.make_vec``, 64 sub-envs on the same line as the single envs) is
timed the same way, in env steps per second over all sub-envs.
Resets: a reset of the chapter preset (a draw and its optimum at 400 segments, until one is
kept), the median over 20 seeds.  Writes ``results/robot_env_speed.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import os
import time

from benchmarks._common import RESULTS, ROOT, command, machine

import gymnasium as gym
import numpy as np

import envs  # noqa: F401
from ftsolver.io import write_json_atomic, write_text_atomic

UR5 = {"urdf": os.path.join(ROOT, "tests", "data", "urdf", "ur5.urdf"), "start": [0.0] * 6, "end": [0.6] * 6}
CASES = {
    "Reacher-v5 (MuJoCo, 2 joints)": ("Reacher-v5", {}),
    "RobotPath-v0, Exercise 14's arm, torque, analytic": ("ftgym/RobotPath-v0", {}),
    "RobotPath-v0, Exercise 14's arm, torque, MuJoCo": ("ftgym/RobotPath-v0", {"physics": "mujoco"}),
    "RobotPath-v0, Exercise 14's arm, path": ("ftgym/RobotPath-v0", {"control": "path"}),
    "RobotPath-v0, UR5, torque, analytic": ("ftgym/RobotPath-v0", UR5),
    "RobotPath-v0, UR5, torque, MuJoCo": ("ftgym/RobotPath-v0", {**UR5, "physics": "mujoco"}),
}


VECTOR = {  # the single envs' instance (a preset's resets would add a solve each: see the reset line)
    "RobotPath-v0 vector (64 sub-envs), Exercise 14's arm, torque, analytic": {},
    "RobotPath-v0 vector (64 sub-envs), Exercise 14's arm, path": {"control": "path"},
}
NUM_ENVS = 64


def vector_rate(venv, steps, rng):
    """Env steps per second of a vector env (its calls times its sub-envs), autoresets included."""
    venv.reset(seed=0)
    calls = max(1, steps // venv.num_envs)
    acts = rng.uniform(-1, 1, (calls,) + venv.action_space.shape)
    t = time.perf_counter()
    for a in acts:
        venv.step(a)
    return calls * venv.num_envs / (time.perf_counter() - t)


def rate(env, steps, rng):
    env.reset(seed=0)
    acts = rng.uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
    t = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--load", default="", help="what else ran on the machine meanwhile (said in the table)")
    args = ap.parse_args(argv)
    made = {name: gym.make(i, **kw).unwrapped for name, (i, kw) in CASES.items()}
    vec = {name: gym.make_vec("ftgym/RobotPath-v0", num_envs=NUM_ENVS, vectorization_mode="vector_entry_point", **kw)
           for name, kw in VECTOR.items()}
    for env in made.values():  # compile and warm up
        rate(env, 200, np.random.default_rng(0))
    for venv in vec.values():
        vector_rate(venv, 10 * NUM_ENVS, np.random.default_rng(0))
    best = {name: 0.0 for name in [*made, *vec]}
    for r in range(args.rounds):
        for name, env in made.items():
            best[name] = max(best[name], rate(env, args.steps, np.random.default_rng(r)))
        for name, venv in vec.items():
            best[name] = max(best[name], vector_rate(venv, 10 * args.steps, np.random.default_rng(r)))
        print("round", r, {k: round(v) for k, v in best.items()}, flush=True)
    reacher = best["Reacher-v5 (MuJoCo, 2 joints)"]
    chapter = gym.make("ftgym/RobotPath-v0", task_distribution="chapter").unwrapped
    chapter.reset(seed=0)
    resets = []
    for seed in range(1, 21):
        t = time.perf_counter()
        chapter.reset(seed=seed)
        chapter.optimal()
        resets.append(time.perf_counter() - t)
    load = f"  Meanwhile on the machine: {args.load}." if args.load else ""
    lines = ["# ftgym/RobotPath-v0's speed", "", f"Command: `{command()}`  ",
             f"Machine: {machine()['cpus']} CPUs, {machine()['cpu']}.{load}  Single unwrapped envs, random actions, "
             f"resets included; {args.rounds} interleaved rounds of {args.steps} steps, the best counts.  RobotPath-v0 "
             "at its defaults (dt 0.005 s, 4 RK4 sub-steps: 16 evaluations of the forward dynamics a step).", "",
             "| env | steps/s | over Reacher-v5 |", "|---|---:|---:|"]
    lines += [f"| {name} | {v:,.0f} | {v / reacher:.2f}x |" for name, v in best.items()]
    lines += ["", f"A reset of the chapter preset with its optimum (a draw, rejected until kept; the solve at 400 "
              f"segments): median {1e3 * np.median(resets):.1f} ms, max {1e3 * max(resets):.1f} ms over 20 seeds.", ""]
    write_text_atomic(os.path.join(RESULTS, "robot_env_speed.md"), "\n".join(lines))
    write_json_atomic(os.path.join(RESULTS, "robot_env_speed.json"),
                      {"command": command(), "machine": machine(), "steps_per_s": best,
                       "chapter_reset_s": resets})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
