"""Steps per second of each ftgym env, side by side with Gymnasium's Pendulum-v1 and
Acrobot-v1 in the same run (unwrapped envs, a fixed random action, resets included),
and of the native vector envs at 1, 64 and 1024 sub-envs (env-steps per second, and
that rate per env over the single env's).  Rounds interleave all envs so that machine
noise hits them alike; the best round counts.

    .venv/bin/python -m benchmarks env_speed [--steps 20000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import os
import time

from benchmarks._common import RESULTS, command, machine

import gymnasium as gym
import numpy as np

import envs  # noqa: F401
from ftsolver.io import write_json_atomic, write_text_atomic

IDS = ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0", "Pendulum-v1", "Acrobot-v1"]


def rate(env, steps):
    env.reset(seed=0)
    env.action_space.seed(0)
    a = env.action_space.sample()
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, te, tr, _ = env.step(a)
        if te or tr:
            env.reset()
    return steps / (time.perf_counter() - t0)


def vec_rate(venv, steps):
    venv.reset(seed=0)
    a = np.stack([venv.single_action_space.sample() for _ in range(venv.num_envs)])
    n = max(1, steps // venv.num_envs)
    t0 = time.perf_counter()
    for _ in range(n):
        venv.step(a)
    return n * venv.num_envs / (time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    made = {i: gym.make(i).unwrapped for i in IDS}
    for e in made.values():  # warm-up (numba loads its cache)
        rate(e, 200)
    best = {i: 0.0 for i in IDS}
    for _ in range(args.rounds):
        for i, e in made.items():
            best[i] = max(best[i], rate(e, args.steps))
    ref = {"ftgym/SlidingMass-v0": "Pendulum-v1", "ftgym/Brachistochrone-v0": "Pendulum-v1",
           "ftgym/TwoLinkLine-v0": "Acrobot-v1"}
    lines = ["# Environment speed (single env, steps per second)", "", f"Command: `{command()}`", "",
             "| env | steps/s | peer | peer steps/s | ratio | goal (>= 1) |", "|---|---|---|---|---|---|"]
    rows = []
    for i in IDS[:3]:
        p = ref[i]
        r = best[i] / best[p]
        rows.append({"env": i, "steps_per_s": best[i], "peer": p, "peer_steps_per_s": best[p], "ratio": r})
        lines.append(f"| {i} | {best[i]:,.0f} | {p} | {best[p]:,.0f} | {r:.2f} | {'met' if r >= 1 else 'missed'} |")
        print(lines[-1], flush=True)
    vec = {(i, n): gym.make_vec(i, num_envs=n, vectorization_mode="vector_entry_point")
           for i in IDS[:3] for n in (1, 64, 1024)}
    for v in vec.values():
        vec_rate(v, 2000)
    vbest = {k: 0.0 for k in vec}
    for _ in range(args.rounds):
        for k, v in vec.items():
            vbest[k] = max(vbest[k], vec_rate(v, 4 * args.steps))
    import envs.vector as vector

    serial = {}  # the arm's vector env at 1024 on its serial transition, alongside
    keep, vector.PARALLEL_ROWS = vector.PARALLEL_ROWS, 10**9
    v_serial = gym.make_vec(IDS[1], num_envs=1024, vectorization_mode="vector_entry_point")
    serial[IDS[1]] = max(vec_rate(v_serial, 4 * args.steps) for _ in range(args.rounds))
    vector.PARALLEL_ROWS = keep
    lines += ["", "Native vector envs (`gym.make_vec(..., vectorization_mode=\"vector_entry_point\")`), env-steps per second; "
              "'x single' is the rate per env over the single env's (goal at 1024: >= 20).  From "
              f"`envs.vector.PARALLEL_ROWS` = {vector.PARALLEL_ROWS} sub-envs the arm's steps its rows' RK4 over the "
              f"machine's {os.cpu_count()} cores (numba's `prange`, each row's numbers the same to the bit; serially "
              f"in a forked child or without a thread-safe threading layer: here {vector.parallel_ok()}); its serial "
              f"rate at 1024 alongside: {serial[IDS[1]]:,.0f} env-steps/s, "
              f"{serial[IDS[1]] / best[IDS[1]]:.1f}x single.", "",
              "| env | 1 | 64 | 1024 | x single at 1024 | goal |", "|---|---|---|---|---|---|"]
    for i in IDS[:3]:
        r = vbest[i, 1024] / best[i]
        rows.append({"env": i, "vector_steps_per_s": {str(n): vbest[i, n] for n in (1, 64, 1024)},
                     "speedup_1024": r, **({"serial_1024": serial[i], "serial_speedup_1024": serial[i] / best[i]}
                                            if i in serial else {})})
        lines.append(f"| {i} | {vbest[i, 1]:,.0f} | {vbest[i, 64]:,.0f} | {vbest[i, 1024]:,.0f} | {r:.1f} | "
                     f"{'met' if r >= 20 else 'missed'} |")
        print(lines[-1], flush=True)
    # the cost of drawing an instance: reset plus its optimum (what the oracle and every
    # evaluation need), per task preset
    lines += ["", "A randomized reset including the instance's optimum (`reset(seed)` then `optimal()`), "
              "median over the draws, per task preset (`task_distribution`):", "",
              "| env | preset | draws | median reset + optimum [ms] | of which reset [ms] |", "|---|---|---:|---:|---:|"]
    for i in IDS[:3]:
        for preset in ("chapter", "workspace"):
            e = gym.make(i, task_distribution=preset).unwrapped
            n = 30
            tot, res = [], []
            for seed in range(n):
                t0 = time.perf_counter()
                e.reset(seed=seed)
                t1 = time.perf_counter()
                e.optimal()
                tot.append(time.perf_counter() - t0)
                res.append(t1 - t0)
            row = {"env": i, "preset": preset, "draws": n, "median_reset_and_optimum_s": float(np.median(tot)),
                   "median_reset_s": float(np.median(res))}
            rows.append(row)
            lines.append(f"| {i} | {preset} | {n} | {1e3 * row['median_reset_and_optimum_s']:.1f} | "
                         f"{1e3 * row['median_reset_s']:.1f} |")
            print(lines[-1], flush=True)
    lines += ["", "No reset solves the optimum itself (`optimal()` solves when asked).  The workspace presets "
              "reject infeasible draws by a static test (can every pose be held at rest within the limits? "
              "then a slow motion exists) and the draws whose optimum would not fit in half the time limit, "
              "judged by an upper bound: a 24-segment solve for the arm and the mass (for the arm about a third of its "
              "workspace reset, timed apart), the straight chute for the bead.  The bead with drag is the slow optimum (its drag "
              "pass and optimizer)."]
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "env_speed.json"), {"command": command(), "machine": machine(), "rows": rows})
    write_text_atomic(os.path.join(args.out, "env_speed.md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
