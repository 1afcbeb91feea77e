"""ftsolver on random general 1-DOF systems against the phase plane (an independent truth).

Systems ``tau = I(q) qdd + b qd + k qd^2 + G cos q (+ Coulomb)`` drawn by
:func:`ftsolver.phase_plane_ref.draw` (inertia varying up to 19x along the path, damping
``b`` on half of them, quadratic drag, gravity and Coulomb friction on about half each,
asymmetric bounds, curved monotone paths), solved as :class:`ftsolver.InverseDynamicsSystem`
on equally spaced paths (not graded towards the rests), from rest and, for a third, from a
moving start below the speed that can still stop.  The truth:
:func:`ftsolver.phase_plane_ref.phase_plane_time` (the max-acceleration and
max-deceleration curves integrated by ``solve_ivp``; draws where the end is unreachable
or the curves cross more than once are skipped and counted).

    .venv/bin/python -m benchmarks phase_plane_truth [--problems 200] [--seed 0]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from benchmarks._common import RESULTS, command, machine

from ftsolver import solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.phase_plane_ref import draw, path, phase_plane_time, stoppable_speed, system

SEGMENTS = (100, 200, 400)


def _start_speed(p, rng):
    """A moving start below the speed from which the end can still be reached at rest."""
    fast = stoppable_speed(p)
    return 0.0 if fast is None else float(rng.uniform(0.1, 0.9) * fast)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    from tqdm import tqdm

    rng = np.random.default_rng(args.seed)
    rows, skipped = [], 0
    with tqdm(total=args.problems, desc="phase-plane truth", unit="problem") as bar:
        while len(rows) < args.problems:
            p = draw(rng)
            v0 = _start_speed(p, rng) if rng.random() < 1 / 3 else 0.0
            t_true = phase_plane_time(p, v0)
            if t_true is None:
                skipped += 1
                continue
            row = {"problem": {k: float(v) for k, v in p.items()}, "start_speed": v0, "t_true": t_true}
            for N in SEGMENTS:
                r = solve(system(p), path(p, N), start_speed=v0)
                row[f"success_{N}"] = bool(r.success)
                row[f"rel_error_{N}"] = (r.t_f - t_true) / t_true if r.success else None
                row[f"segments_{N}"] = r.segments
                if not r.success:
                    row[f"message_{N}"] = r.message
            rows.append(row)
            bar.update()

    def stats(sel, N):
        e = np.array([r[f"rel_error_{N}"] for r in sel if r[f"rel_error_{N}"] is not None])
        fails = sum(not r[f"success_{N}"] for r in sel)
        added = np.mean([r[f"segments_{N}"] / N - 1 for r in sel])
        return {"problems": len(sel), "failures": fails,
                "median_abs": float(np.median(np.abs(e))) if e.size else None,
                "worst_abs": float(np.max(np.abs(e))) if e.size else None,
                "worst": float(e[np.argmax(np.abs(e))]) if e.size else None,
                "above_1e-3": int(np.sum(np.abs(e) > 1e-3)), "above_1e-4": int(np.sum(np.abs(e) > 1e-4)),
                "mean_added_segments": float(added)}

    groups = {"damped, from rest": [r for r in rows if r["problem"]["b"] > 0 and r["start_speed"] == 0],
              "damped, moving start": [r for r in rows if r["problem"]["b"] > 0 and r["start_speed"] > 0],
              "undamped, from rest": [r for r in rows if r["problem"]["b"] == 0 and r["start_speed"] == 0],
              "undamped, moving start": [r for r in rows if r["problem"]["b"] == 0 and r["start_speed"] > 0],
              "all": rows}
    summary = {g: {N: stats(sel, N) for N in SEGMENTS} for g, sel in groups.items() if sel}
    out = {"command": command(), "machine": machine(), "seed": args.seed, "skipped_draws": skipped,
           "summary": summary, "rows": rows}
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "phase_plane_truth.json"), out)
    lines = ["# ftsolver on random general 1-DOF systems against the phase plane", "",
             f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             __doc__.split("\n\n")[1].replace("\n", " "), "",
             f"{len(rows)} problems ({skipped} draws skipped: the end unreachable from rest, or the curves "
             "crossing more than once).  Relative error of `t_f`; a failure is `success=False` on a problem "
             "the phase plane solves.  Added segments: the nodes `solve` adds next to a rest where a damped "
             "system's path is not graded there (`ftsolver.systems.refine_near_rest`), as a fraction of N.", "",
             "| problems | N | count | failures | median abs error | worst error | above 1e-4 | above 1e-3 | added segments |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for g, by_n in summary.items():
        for N, s in by_n.items():
            lines.append(f"| {g} | {N} | {s['problems']} | {s['failures']} | {s['median_abs']:.1e} | {s['worst']:+.1e} | "
                         f"{s['above_1e-4']} | {s['above_1e-3']} | {100 * s['mean_added_segments']:.0f} % |")
    write_text_atomic(os.path.join(args.out, "phase_plane_truth.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
