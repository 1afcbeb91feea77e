"""Every env x every policy against the optimum: ``python -m baselines.benchmark``.

Policies: the oracle (the solver's control with feedback; in the arm's torque mode it
re-plans from the current state every step), ``oracle-open`` (the arm's torque mode: the
plan's torques by the clock, open loop), the switching-curve law (mass only) and the
shipped PPO agents (``baselines/trained/``, where present: ``ppo``
trained on the default instance, ``ppo-<variant>`` the others: ``ppo-random`` trained on
randomized instances, ``ppo-mu0.3`` on the mass with mu = 0.3).  Each is
played on the env's default instance and on ``--instances`` seeded random instances of
each task preset (``task_distribution="chapter"`` = ``randomize=True``, and
``"workspace"``), each against its own optimum; both cores work (a process pool
over the instances).  Writes ``results/benchmark.md``, ``results/benchmark.json`` and one
figure per env (``results/benchmark_<env>.png``: the oracle's control over the optimal
bang-bang).

    .venv/bin/python -m baselines.benchmark [--instances 100] [--workers 2]
"""

from __future__ import annotations

import argparse
import functools
import os
import shlex
import sys
import time
from multiprocessing import get_context

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "results")

CASES = [  # (env id, kwargs, also on random instances?)  mu is itself randomized
    ("ftgym/SlidingMass-v0", {}, True),
    ("ftgym/SlidingMass-v0", {"mu": 0.3}, False),
    ("ftgym/TwoLinkLine-v0", {}, True),
    ("ftgym/TwoLinkLine-v0", {"control": "path"}, True),
    ("ftgym/Brachistochrone-v0", {}, True),
    ("ftgym/RobotPath-v0", {}, True),
    ("ftgym/RobotPath-v0", {"control": "path"}, True),
]


def _policy(name, env, env_id):
    from baselines import OraclePolicy, SwitchingCurvePolicy
    from baselines.policies import load_trained

    if name == "oracle":
        return OraclePolicy(env)
    if name == "oracle-open":
        return OraclePolicy(env, replan=False)
    if name == "switching-curve":
        return SwitchingCurvePolicy(env)
    return load_trained(env_id, variant=name[4:] if name.startswith("ppo-") else None)


PRESET_VARIANTS = ("chapter", "workspace")  # the leaderboard's generalists: scored there, on test instances


def _policies(env_id):
    """The oracles and the shipped PPO agents of ``env_id`` (``ppo``, ``ppo-<variant>``); the
    task-preset generalists and the SAC/TD3 agents are the leaderboard's, scored there; the random
    instances here are the test split's (:mod:`baselines.protocol`)."""
    from baselines.policies import shipped_agents

    names = ["oracle"]
    if env_id == "ftgym/TwoLinkLine-v0":
        names.append("oracle-open")
    if env_id == "ftgym/SlidingMass-v0":
        names.append("switching-curve")
    for ag in shipped_agents():
        if ag["env"] == env_id and ag["algo"] == "ppo" and ag["variant"] not in PRESET_VARIANTS:
            names.append("ppo" if ag["variant"] is None else "ppo-" + ag["variant"])
    return names


@functools.lru_cache(maxsize=None)
def _trained_kwargs(env_id, pname="ppo") -> dict:
    """The env arguments a shipped agent was trained with (read once per process; not to be mutated)."""
    import json

    from baselines.policies import trained_folder

    path = os.path.join(trained_folder(env_id, pname[4:] if pname.startswith("ppo-") else None), "env_kwargs.json")
    return json.load(open(path)) if os.path.exists(path) else {}


def _trained_randomized(env_id, pname="ppo"):
    from baselines.evaluate import is_randomized

    return is_randomized(_trained_kwargs(env_id, pname))


def _job(spec):
    env_id, kw, pname, seed, preset = spec
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines.evaluate import run_episode

    case = repr(kw)
    kw = dict(kw)
    if pname.startswith("ppo") and _trained_randomized(env_id, pname):
        kw["observe_params"] = True  # the agent sees the instance's parameters
        dist = _trained_kwargs(env_id, pname).get("task_distribution")
        if preset and dist:  # its random instances come from the distribution it was trained on
            kw["task_distribution"] = dist
    if preset and "task_distribution" not in kw:
        kw["task_distribution"] = preset
    env = gym.make(env_id, **kw)
    pol = _policy(pname, env, env_id)
    ep = run_episode(env, pol, seed=seed)
    return (env_id, case, pname, preset or "default", ep)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=100, help="seeded random instances per env and policy")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    from baselines.evaluate import instance_kwargs, plot_episode, run_episode
    from ftsolver.io import write_json_atomic, write_text_atomic

    t0 = time.time()
    from baselines.protocol import seeds

    test_seeds = seeds("test", args.instances)  # a report: the test split (baselines.protocol)
    jobs = []
    for env_id, kw, rand in CASES:
        for p in _policies(env_id):
            own = instance_kwargs(_trained_kwargs(env_id, p))
            if p.startswith("ppo-") and own != kw:
                continue  # a variant agent plays the case it was trained for
            if p == "ppo" and kw.get("control") == "path":
                continue  # the default agent controls the torques
            if p == "oracle-open" and kw.get("control") == "path":
                continue  # path control has no clock-driven variant
            jobs.append((env_id, kw, p, 0, None))
            if p.startswith("ppo") and not _trained_randomized(env_id, p):
                continue  # an agent trained on the default instance sees no instance parameters
            if rand:
                presets = ("chapter",) if p.startswith("ppo") or p == "switching-curve" else ("chapter", "workspace")
                jobs += [(env_id, kw, p, sd, pr) for pr in presets for sd in test_seeds]
    with get_context("spawn").Pool(args.workers) as pool:
        out = pool.map(_job, jobs, chunksize=8)
    rows = {}
    for env_id, kw, p, kind, ep in out:
        if p.startswith("ppo") and kind != "default" and _trained_kwargs(env_id, p).get("task_distribution"):
            kind = f"random in {_trained_kwargs(env_id, p)['task_distribution']}"
        rows.setdefault((env_id, kw, p, kind), []).append(ep)
    table = ["# Benchmark: time / t_opt of every policy in every env", "",
             f"Command: `{' '.join(['.venv/bin/python -m baselines.benchmark', *map(shlex.quote, sys.argv[1:])])}`", "",
             "Each episode against the optimum of its own instance; `chapter` / `workspace`: the first "
             f"{args.instances} instances of the test split (baselines.protocol) of that task preset "
             "(`task_distribution=...`; `chapter` is `randomize=True`).  "
             "`<= t_opt + 2 dt`: the fraction of the episodes that arrive within two steps of the optimum "
             "(the oracle's target).  A ratio may dip below 1 by "
             "what the goal tolerance saves (< 1 %, see the env docstrings) and, for the bead, by the "
             "solver's discretization (its 100-segment optimum lies 2e-5 to 3e-5 above the cycloid).", "",
             "| env | kwargs | policy | instances | episodes | success rate | mean time/t_opt | worst time/t_opt | "
             "<= t_opt + 2 dt | most steps over t_opt |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    summary = []
    for (env_id, kw, p, kind), eps in rows.items():
        ratios = [e["ratio"] for e in eps if e["ratio"] is not None]
        s = {"env": env_id, "kwargs": kw, "policy": p, "instances": kind, "episodes": len(eps),
             "success_rate": float(np.mean([e["is_success"] for e in eps])),
             "mean_ratio": float(np.mean(ratios)) if ratios else None,
             "worst_ratio": float(np.max(ratios)) if ratios else None}
        over = [(e["time"] - e["t_opt"]) / e["dt"] for e in eps if e["is_success"]]
        s["within_2dt"] = float(np.mean([o <= 2.0 + 1e-9 for o in over] + [False] * (len(eps) - len(over))))
        s["max_steps_over"] = float(np.max(over)) if over else None
        summary.append(s)
        fmt = lambda v, d=4: "-" if v is None else f"{v:.{d}f}"
        table.append(f"| {env_id} | {kw} | {p} | {kind} | {s['episodes']} | {s['success_rate']:.2f} | "
                     f"{fmt(s['mean_ratio'])} | {fmt(s['worst_ratio'])} | {s['within_2dt']:.2f} | "
                     f"{fmt(s['max_steps_over'], 2)} |")
        print(table[-1], flush=True)
    import gymnasium as gym

    import envs  # noqa: F401

    figures = {}
    for env_id, kw, _ in CASES:
        if kw:
            continue
        env = gym.make(env_id)
        ep = run_episode(env, _policy("oracle", env, env_id), seed=0, record=True)
        path = os.path.join(args.out, f"benchmark_{env_id.split('/')[1].split('-')[0]}.png")
        plot_episode(env, ep, path, title=f"oracle on {env_id}: {ep['time']:.4f} s vs optimal {ep['t_opt']:.4f} s")
        figures[env_id] = os.path.relpath(path, ROOT)
    table += ["", f"{len(jobs)} episodes in {time.time() - t0:.0f} s on {args.workers} workers."]
    write_text_atomic(os.path.join(args.out, "benchmark.md"), "\n".join(table) + "\n")
    write_json_atomic(os.path.join(args.out, "benchmark.json"), {"rows": summary, "figures": figures})
    print(f"wrote {args.out}/benchmark.md")


if __name__ == "__main__":
    main()
