"""Does a motion keep its bounds between the points where the solver checks it?

``solve`` imposes the bounds at 3 collocation points per segment, checks the forces at 5
(and at 17 on the segments next to a switch), estimates them between those checks (a local
quartic through them, the parabola through its values), and certifies the motion at the
same 5 / 17 points through the system's inverse dynamics.  Here every motion is played
again at ``--points`` points per segment (4x as many next to a switch, as the certificate
does), independently of that estimate, on random problems of :mod:`ftsolver.problems`
(the 2R arm's lines and arcs, the polar RP, the RRR arm; and the mass's workspace family)
at 50, 100 and 200 segments, where coarse grids bend the forces most between two points.

    .venv/bin/python -m benchmarks certificate_density [--n 400] [--points 65]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from benchmarks._common import RESULTS, command, machine

from ftsolver import SlidingMass, solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.problems import (build, random_articulated, random_polar, random_sliding_mass,
                               random_two_link)
from ftsolver.solver import VERIFY_TOL

SEGMENTS = (50, 100, 200)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=400, help="random path problems (each at 50, 100, 200 segments)")
    ap.add_argument("--mass", type=int, default=20, help="random mass problems (each at 50, 100, 200 segments)")
    ap.add_argument("--points", type=int, default=65)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    rows, infeasible, t0 = [], 0, time.time()
    for seed in range(args.n):
        rng = np.random.default_rng(11000 + seed)
        kind = ("polar", "articulated", "line", "arc")[seed % 4]
        spec = {"polar": lambda: random_polar(rng), "articulated": lambda: random_articulated(rng),
                "line": lambda: random_two_link(rng, "line"), "arc": lambda: random_two_link(rng, "arc")}[kind]()
        for N in SEGMENTS:
            try:
                system, path = build(spec, N)
            except ValueError:  # an RRR line through a singular pose
                continue
            res = solve(system, path)
            if not res.success:
                if res.status == 10:
                    raise SystemExit(f"certificate failed: seed {seed}, {N} segments: {res.message}")
                infeasible += 1
                continue
            v = res.verify(args.points)
            rows.append({"kind": kind, "seed": seed, "segments": N, "violation": v.max_violation,
                         "switch_segments": v.switch_segments})
    for seed in range(args.mass):
        kw = random_sliding_mass(np.random.default_rng(500 + seed))
        for N in SEGMENTS:
            res = solve(SlidingMass(**kw), segments=N)
            v = res.verify(args.points)
            rows.append({"kind": "mass", "seed": seed, "segments": N, "violation": v.max_violation,
                         "switch_segments": v.switch_segments})
    viol = np.array([r["violation"] for r in rows])
    worst = sorted(rows, key=lambda r: -r["violation"])[:5]
    edges = [-np.inf, 0.0, 1e-8, 1e-7, 1e-6, np.inf]
    names = ["inside (<= 0)", "0 .. 1e-8", "1e-8 .. 1e-7", "1e-7 .. 1e-6", "above 1e-6"]
    counts = [int(((viol > lo) & (viol <= hi)).sum()) for lo, hi in zip(edges[:-1], edges[1:])]
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "certificate_density.json"),
                      {"command": command(), "machine": machine(), "points": args.points, "tol": VERIFY_TOL,
                       "infeasible": infeasible, "rows": rows})
    lines = ["# The certified motions between the certificate's points", "",
             f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             f"{len(rows)} feasible solves ({infeasible} infeasible for the limits, none with a failed "
             f"certificate) of random problems at {', '.join(map(str, SEGMENTS))} segments, each motion "
             f"played at {args.points} points per segment ({4 * (args.points - 1) + 1} on the segments next "
             "to a switch) through the system's inverse dynamics.  The solver itself checks 5 points per "
             "segment (17 next to a switch) and bounds the forces between them by a local quartic; its "
             f"certificate's tolerance is {VERIFY_TOL:g} of a range, its passes tighten a bound where the "
             "estimate exceeds a tenth of that.  Largest excess over a bound, in fractions of the "
             "actuator's range:", "",
             "| excess | solves |", "|---|---:|"]
    lines += [f"| {n} | {c} |" for n, c in zip(names, counts)]
    lines += ["", f"Worst: {viol.max():.2e}; median {np.median(viol):.2e}.  The five largest:", "",
              "| problem | seed | segments | excess | segments next to a switch |", "|---|---:|---:|---:|---:|"]
    lines += [f"| {r['kind']} | {r['seed']} | {r['segments']} | {r['violation']:.2e} | {r['switch_segments']} |"
              for r in worst]
    lines += ["", f"({time.time() - t0:.0f} s.)"]
    write_text_atomic(os.path.join(args.out, "certificate_density.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
