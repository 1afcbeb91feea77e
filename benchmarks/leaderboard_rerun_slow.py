"""Train again the leaderboard runs that a shared machine slowed down.

The leaderboard's budgets are equal wall time, so a run whose training shared the cores with
other work bought fewer env steps than its peers.  This finds, in every (env, preset,
algorithm) cell, the runs whose env steps per second fell below ``--fraction`` of the cell's
median, moves them to ``DIR/compromised/``, trains each again from its trial's own
configuration (``baselines.sweep.run_trial``, two at a time) and sets ``DIR/summary.json``
aside, so that ``python -m benchmarks leaderboard --stage stats`` reads the runs' folders afresh, and
records what it did in ``DIR/history.json``, which the statistics cite.

    .venv/bin/python -m benchmarks leaderboard_rerun_slow [--out runs/leaderboard] [--fraction 0.75] [--dry]
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import sys
import time
from multiprocessing import get_context

import numpy as np

from benchmarks._common import ROOT, log_command


def trial_configs(out):
    from baselines.sweep import trial_key

    cfg = {}
    for p in glob.glob(os.path.join(out, "ray", "*", "_tune_trial*", "params.json")):
        with open(p) as fh:
            c = json.load(fh)
        cfg[os.path.join(out, "runs", trial_key(c))] = c
    return cfg


def slow_runs(cfg, fraction):
    groups = {}
    for run, c in cfg.items():
        rp = os.path.join(run, "report.json")
        if os.path.exists(rp):
            with open(rp) as fh:
                sps = json.load(fh)["steps_per_s"]
            if sps is None:  # the report has no rate (no steps trained): nothing to compare
                continue
            groups.setdefault((c["env"], c["env_kwargs"].get("task_distribution"), c["algo"]), []).append((run, sps))
    out = []
    for _, runs in sorted(groups.items()):
        med = float(np.median([s for _, s in runs]))
        out += [(run, s, med) for run, s in runs if s < fraction * med]
    return out


def _job(c):
    from baselines.sweep import run_trial

    return run_trial(c)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "leaderboard"))
    ap.add_argument("--fraction", type=float, default=0.75)
    ap.add_argument("--dry", action="store_true", help="only list them")
    args = ap.parse_args(argv)
    cfg = trial_configs(args.out)
    slow = slow_runs(cfg, args.fraction)
    for run, s, med in slow:
        print(f"{os.path.basename(run)}: {s:.0f} env steps/s, its cell's median {med:.0f}")
    print(f"{len(slow)} to train again")
    if args.dry or not slow:
        return 0
    t0 = time.time()
    os.makedirs(os.path.join(args.out, "compromised"), exist_ok=True)
    for run, _, _ in slow:
        shutil.move(run, os.path.join(args.out, "compromised", os.path.basename(run)))
    with get_context("spawn").Pool(2) as pool:
        for m in pool.imap_unordered(_job, [cfg[r] for r, _, _ in slow]):
            print(os.path.basename(m["run"]), m["training_steps"], "env steps, success", m["success_rate"], flush=True)
    summary = os.path.join(args.out, "summary.json")
    if os.path.exists(summary):
        os.replace(summary, os.path.join(args.out, "summary.before_rerun.json"))
    log_command(args.out, "rerun_slow", time.time() - t0, fraction=args.fraction, runs_total=len(cfg),
                retrained=[{"run": os.path.basename(r), "steps_per_s": s, "cell_median": med} for r, s, med in slow])
    return 0


if __name__ == "__main__":
    sys.exit(main())
