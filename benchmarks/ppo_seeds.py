"""How much the shipped recipes depend on the training seed.

Runs ``train.py --env ID --seed S`` with the env's shipped settings (ppo.yml + ftgym.yml:
budget, curriculum, shaping, ...) for several seeds, two runs at a time, and tabulates
each run's deterministic ``time / t_opt`` on the default instance with the training
steps and seconds after which its best model was found.  Writes ``results/ppo_seeds.md``
and ``results/ppo_seeds.json``.

    .venv/bin/python -m benchmarks ppo_seeds [--seeds 0 1 2] [--envs ...]
"""

from __future__ import annotations

import argparse
import os
import time
from multiprocessing import get_context

from benchmarks._common import RESULTS, ROOT, command, machine

ENVS = ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0"]


def _run(job):
    env_id, seed, folder = job
    import shutil

    from baselines import training as train

    shutil.rmtree(folder, ignore_errors=True)  # scratch: a rerun trains afresh

    rep = train.main(train.Args(env=env_id, seed=seed, out=folder, progress=False, tensorboard=False,
                                eval_freq=20_000 if env_id != "ftgym/TwoLinkLine-v0" else 50_000,
                                checkpoint_freq=200_000))
    s = rep["summary"]["default"]
    return {"env": env_id, "seed": seed, "success_rate": s["success_rate"], "ratio": s["mean_ratio"],
            "model": rep["model"], "found_after_s": rep.get("model_found_after_s"),
            "steps": rep["training_steps"], "wall_s": rep["wall_time_s"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--envs", nargs="+", default=ENVS)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "seeds"))
    ap.add_argument("--out", default=os.path.join(RESULTS, "ppo_seeds"))
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from ftsolver.io import write_json_atomic, write_text_atomic

    jobs = [(e, s, os.path.join(args.runs, e.split("/")[1], str(s))) for e in args.envs for s in args.seeds]
    t0 = time.time()
    with get_context("spawn").Pool(args.workers, maxtasksperchild=1) as pool:
        rows = list(tqdm(pool.imap(_run, jobs), total=len(jobs), desc="seeds", unit="run"))
    lines = ["# The shipped recipes over training seeds", "", f"Command: `{command()}`  ",
             f"{len(jobs)} runs, {args.workers} at a time, {time.time() - t0:.0f} s in all.  Each run: "
             "`train.py --env ID --seed S` with the env's shipped settings; the ratio is the deterministic "
             "policy's `time / t_opt` on the default instance (`fail`: it does not arrive).", "",
             "| env | seed | time / t_opt | model | found after [s] | steps | wall [s] |",
             "|---|---:|---:|---|---:|---:|---:|"]
    for r in rows:
        ratio = f"{r['ratio']:.4f}" if r["success_rate"] == 1.0 else "fail"
        fa = "-" if r["found_after_s"] is None else f"{r['found_after_s']:.0f}"
        lines.append(f"| {r['env']} | {r['seed']} | {ratio} | {r['model']} | {fa} | {r['steps']} | {r['wall_s']:.0f} |")
    write_text_atomic(args.out + ".md", "\n".join(lines) + "\n")
    write_json_atomic(args.out + ".json", {"command": command(), "machine": machine(), "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
