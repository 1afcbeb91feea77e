"""The oracle under action noise: does its feedback keep it at the optimum?

Every env (the arm in both control modes), both task presets, the oracle with its default
reserve (``margin="auto"``) and the exact one (``margin=0``; in torque mode also a fixed 5 %
reserve, ``margin=0.05``), ``--instances`` seeded
instances each, the oracle (re-planning) with and without ``envs.wrappers.ActionNoise``
(Gaussian, ``--sigma`` of the action range, 5 % by default).  Reports the success rate,
the mean time / t_opt, and the mean loss of the noisy run over the clean one.

    .venv/bin/python -m benchmarks oracle_noise [--instances 100] [--sigma 0.05]
"""

from __future__ import annotations

import argparse
import os
from multiprocessing import get_context

import numpy as np

from benchmarks._common import RESULTS, command, machine

CASES = [("ftgym/SlidingMass-v0", {}, {}), ("ftgym/SlidingMass-v0", {}, {"margin": 0.0}),
         ("ftgym/TwoLinkLine-v0", {}, {}), ("ftgym/TwoLinkLine-v0", {}, {"margin": 0.0}),
         ("ftgym/TwoLinkLine-v0", {}, {"margin": 0.05}),
         ("ftgym/TwoLinkLine-v0", {"control": "path"}, {}), ("ftgym/TwoLinkLine-v0", {"control": "path"}, {"margin": 0.0}),
         ("ftgym/Brachistochrone-v0", {}, {}), ("ftgym/Brachistochrone-v0", {}, {"margin": 0.0})]
# (env id, env kwargs, OraclePolicy kwargs): margin = the actuator reserve for feedback (noisy
# actuators); the default "auto" sizes it from the noise the policy sees, 0 is the exact optimum


def _floor(u, sigma):
    """The clipped-mean optimum over t_opt: the optimum with every limit pulled in by the mean
    that clipping takes off a saturated action, 2 sigma / sqrt(2 pi) of the half-range (sigma /
    sqrt(2 pi) of the range), the part of the loss that no policy gets back where the optimum
    saturates (the mean applied action is at most that far inside); None for the bead (its
    action is a heading, not an effort)."""
    from dataclasses import replace

    from baselines.oracle import pulled_in
    from ftsolver import solve

    f = sigma / np.sqrt(2.0 * np.pi)
    if hasattr(u, "arm"):
        res = solve(pulled_in(u.arm, f), u.arm.line(u.start, u.end, u.elbow, 400))
    elif hasattr(getattr(u, "system", None), "force_limits"):
        lo, hi = u.system.force_limits
        res = solve(replace(u.system, force_limits=(lo + f * (hi - lo), hi - f * (hi - lo))), segments=400)
    else:
        return None
    return float(res.t_f / u.optimal().t_f) if res.success else None


def _job(spec):
    env_id, kw, pol_kw, preset, seed, sigma = spec
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    out = []
    for s in (None, sigma):
        env = gym.make(env_id, task_distribution=preset, **kw)
        if s:
            env = ActionNoise(env, s)
        ep = run_episode(env, OraclePolicy(env, **pol_kw), seed=seed)
        if s:
            ep["floor"] = _floor(env.unwrapped, s)
        out.append(ep)
    return env_id, repr(kw), repr(pol_kw), preset, seed, out


def main(argv=None):
    from ftsolver.io import write_json_atomic, write_text_atomic

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=100)
    ap.add_argument("--sigma", type=float, default=0.05)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", default=None,
                    help="run only the cases whose 'env id kwargs' contains this (e.g. SlidingMass, or "
                         "path for path control); the other rows are kept from the previous "
                         "results/oracle_noise.json, and the file says so")
    args = ap.parse_args(argv)
    label = lambda env_id, kw: f"{env_id} {kw}"  # noqa: E731 (kw: a dict or its repr)
    cases = [c for c in CASES if args.only is None or args.only in label(c[0], repr(c[1]))]
    if not cases:
        raise ValueError(f"--only {args.only!r}: no case's 'env id kwargs' contains it; use a part of one of "
                         f"{sorted({label(c[0], repr(c[1])) for c in CASES})}.")
    jobs = [(e, kw, pk, p, 2000 + i, args.sigma) for e, kw, pk in cases for p in ("chapter", "workspace")
            for i in range(args.instances)]
    from tqdm import tqdm

    with get_context("spawn").Pool(args.workers) as pool:
        res = list(tqdm(pool.imap(_job, jobs, chunksize=4), total=len(jobs), desc="oracle under noise", unit="instance"))
    rows = {}
    for env_id, kw, pk, preset, seed, (clean, noisy) in res:
        rows.setdefault((env_id, kw, pk, preset), []).append((clean, noisy, seed))
    lines = ["# The oracle under action noise", "", f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             f"Gaussian action noise, standard deviation {args.sigma:g} of the action range "
             "(`envs.wrappers.ActionNoise`), on seeded instances of each preset; the same instances "
             "without noise alongside.  Loss: mean of time_noisy / time_clean - 1 over the episodes "
             "that arrive both ways.  Floor: the mean of the clipped-mean optimum over t_opt, the optimum "
             "with every limit pulled in by what clipping takes off a saturated action on average "
             f"({args.sigma:g} / sqrt(2 pi) of the range): the loss that no policy gets back where the "
             "optimum saturates (the bead steers, its noise is on the heading: none).  The oracle's "
             "default reserve is `margin='auto'` (sized from the noise it sees, 0 clean); `margin=0` is "
             "the exact optimum under noise (for the bead: its direct final approach, without the "
             "noise-aware landing).  Median and worst loss: the mean's tail (the worst's reset seed in "
             "brackets): where one step's noise is several times the goal's tolerances, every step near "
             "the goal is a lottery (`results/noise_floor.md`).", "",
             "| env | kwargs | oracle | preset | episodes | success clean | success noisy | mean time/t_opt clean | "
             "mean time/t_opt noisy | mean loss | median loss | worst loss | floor |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    summary, kept = [], []
    if args.only is not None:  # the other envs' rows as the previous run left them
        import json

        with open(os.path.join(RESULTS, "oracle_noise.json")) as f:
            prev = json.load(f)
        kept = [{"command": prev["command"], "date": prev["machine"]["date"], **r}  # each row keeps its own
                for r in prev["rows"] if args.only not in label(r["env"], r["kwargs"])]
    order = [(e, repr(kw), repr(pk)) for e, kw, pk in CASES]
    for (env_id, kw, pk, preset), eps in rows.items():
        sc = np.mean([c["is_success"] for c, _, _ in eps])
        sn = np.mean([n["is_success"] for _, n, _ in eps])
        both = [(c, n, sd) for c, n, sd in eps if c["is_success"] and n["is_success"]]
        rc = np.mean([c["ratio"] for c, _, _ in both]) if both else float("nan")
        rn = np.mean([n["ratio"] for _, n, _ in both]) if both else float("nan")
        losses = np.array([n["time"] / c["time"] - 1.0 for c, n, _ in both])
        loss = float(losses.mean()) if both else float("nan")
        med = float(np.median(losses)) if both else float("nan")
        k = int(np.argmax(losses)) if both else -1
        worst, worst_seed = (float(losses[k]), int(both[k][2])) if both else (float("nan"), None)
        floors = [n["floor"] for _, n, _ in eps if n.get("floor") is not None]
        floor = float(np.mean(floors)) - 1.0 if floors else None
        summary.append({"env": env_id, "kwargs": kw, "oracle": pk, "preset": preset, "episodes": len(eps),
                        "success_clean": float(sc), "success_noisy": float(sn), "ratio_clean": float(rc),
                        "ratio_noisy": float(rn), "mean_loss": float(loss), "median_loss": med, "worst_loss": worst,
                        "worst_seed": worst_seed, "floor": floor, "command": command(), "date": machine()["date"]})
    summary = sorted(summary + kept, key=lambda r: (order.index((r["env"], r["kwargs"], r["oracle"])), r["preset"]))
    made = {}  # which command made which rows
    for r in summary:
        made.setdefault((r["command"], r["date"]), []).append(f"{r['env'].split('/')[-1]} {r['kwargs']} {r['oracle']}")
    if len(made) > 1:
        lines[2] = "Commands, each with the rows it made:  \n" + "  \n".join(
            f"- `{c}` ({d}): " + ", ".join(dict.fromkeys(rows)) for (c, d), rows in made.items()) + "  "
    for r in summary:
        floor = r["floor"]
        lines.append(f"| {r['env']} | {r['kwargs']} | {r['oracle']} | {r['preset']} | {r['episodes']} | "
                     f"{r['success_clean']:.2f} | {r['success_noisy']:.2f} | {r['ratio_clean']:.4f} | "
                     f"{r['ratio_noisy']:.4f} | {100 * r['mean_loss']:+.2f} % | {100 * r['median_loss']:+.2f} % | "
                     f"{100 * r['worst_loss']:+.1f} % ({r['worst_seed']}) | "
                     + ("-" if floor is None else f"{100 * floor:+.2f} %") + " |")
        print(lines[-1], flush=True)
    write_json_atomic(os.path.join(RESULTS, "oracle_noise.json"),
                      {"command": command(), "machine": machine(), "sigma": args.sigma, "rows": summary})
    write_text_atomic(os.path.join(RESULTS, "oracle_noise.md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
