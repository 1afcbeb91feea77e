"""The closed-loop oracle on instances nobody tuned it on: how often it misses t_opt + 2 dt.

``baselines.benchmark`` plays the oracle on reset seeds 1000-1099 of each preset, the seeds
its fixes were checked on.  This plays it, clean, on ``--instances`` seeds from ``--seed``
(default 90000, a range nothing was tuned on) of every env,
control and preset, and lists every episode that fails or arrives more than two steps after
the optimum (the oracle's target: ``time <= t_opt + 2 dt``).

    .venv/bin/python -m benchmarks oracle_unseen [--instances 200] [--seed 90000] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
from multiprocessing import get_context

from benchmarks._common import RESULTS, command, machine

CASES = [("ftgym/SlidingMass-v0", {}), ("ftgym/TwoLinkLine-v0", {}), ("ftgym/TwoLinkLine-v0", {"control": "path"}),
         ("ftgym/Brachistochrone-v0", {})]


def _job(spec):
    env_id, kw, preset, seed = spec
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make(env_id, task_distribution=preset, **kw)
    ep = run_episode(env, OraclePolicy(env), seed=seed)
    return env_id, repr(kw), preset, seed, bool(ep["is_success"]), float(ep["time"]), float(ep["t_opt"]), float(ep["dt"])


def main(argv=None):
    from ftsolver.io import write_json_atomic, write_text_atomic

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=200)
    ap.add_argument("--seed", type=int, default=90000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    from tqdm import tqdm

    jobs = [(e, kw, p, args.seed + i) for e, kw in CASES for p in ("chapter", "workspace") for i in range(args.instances)]
    with get_context("spawn").Pool(args.workers) as pool:
        res = list(tqdm(pool.imap(_job, jobs, chunksize=4), total=len(jobs), desc="oracle on unseen seeds",
                        unit="episode"))
    rows = {}
    for env_id, kw, preset, seed, ok, time, t_opt, dt in res:
        rows.setdefault((env_id, kw, preset), []).append((seed, ok, (time - t_opt) / dt))
    table, out_rows = [], []
    for (env_id, kw, preset), eps in rows.items():
        late = [(s, ok, over) for s, ok, over in eps if not ok or over > 2.0 + 1e-9]
        over = [o for _, ok, o in eps if ok]
        row = {"env": env_id, "kwargs": kw, "preset": preset, "episodes": len(eps),
               "success": sum(ok for _, ok, _ in eps) / len(eps), "worst_steps_over": max(over) if over else None,
               "late": [{"seed": s, "success": ok, "steps_over": o} for s, ok, o in late]}
        out_rows.append(row)
        listed = ", ".join(f"{s}{'' if ok else ' (failed)'}: {o:.2f}" for s, ok, o in late[:8])
        table.append(f"| {env_id} | {kw} | {preset} | {len(eps)} | {row['success']:.2f} | "
                     f"{row['worst_steps_over']:.2f} | {len(late)} | {listed or '-'} |")
    write_json_atomic(os.path.join(args.out, "oracle_unseen.json"),
                      {"command": command(), "machine": machine(), "seeds": [args.seed, args.seed + args.instances - 1],
                       "rows": out_rows})
    lines = ["# The closed-loop oracle on unseen instances", "", f"Command: `{command()}`  ",
             f"Machine: {machine()}", "", __doc__.split("\n\n")[1].replace("\n", " "), "",
             f"Reset seeds {args.seed}-{args.seed + args.instances - 1}.  Steps over: (time - t_opt) / dt; "
             "negative where the goal tolerance (or, in torque mode, the tube around the line) saves time.", "",
             "| env | kwargs | preset | episodes | success | worst steps over | late or failed | those (seed: steps over) |",
             "|---|---|---|---:|---:|---:|---:|---|", *table]
    write_text_atomic(os.path.join(args.out, "oracle_unseen.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
