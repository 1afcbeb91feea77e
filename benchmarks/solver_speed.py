"""Speed and accuracy of ftsolver side by side with toppra, in one run.

Same problem for both: the 2R arm of Example 385 (m1 = m2 = 1 kg, l1 = l2 = 1 m,
|P|, |Q| <= 100 N m) on the line Y = 1.5 from X = 1 to X = -1, elbow up, rest to rest.
ftsolver with N segments (N+1 nodes), toppra (TOPP-RA, seidel solver, interpolation
discretization, its JointTorqueConstraint) with N+1 gridpoints on the exact inverse-
kinematics path.  Timed: everything from the problem to the optimal time (ftsolver:
path nodes by IK + solve; toppra: constraint + instance + parameterization), best of
``--repeat`` runs, the two tools interleaved so that machine noise hits both alike.
Accuracy: relative error of t_f against the converged value (toppra extrapolated, see
convergence.md).

    .venv/bin/python benchmarks/solver_speed.py [--repeat 15]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, command, machine  # noqa: E402

from ftsolver import TwoLinkArm, solve  # noqa: E402
from ftsolver._io import write_json_atomic, write_text_atomic  # noqa: E402
from ftsolver.toppra_ref import arm_line_path, toppra_time  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    arm = TwoLinkArm()
    a, b = (1.0, 1.5), (-1.0, 1.5)
    path = arm_line_path(arm, a, b, "up")
    t20k, t2k = toppra_time(arm, path, 20001), toppra_time(arm, path, 2001)
    ref = (10 * t20k - t2k) / 9
    solve(arm, arm.line(a, b, "up", 50))  # compile / load the kernel once

    def ft(N):
        return solve(arm, arm.line(a, b, "up", N)).t_f

    def tp(N):
        return toppra_time(arm, path, N + 1)

    rows = []
    for N in (100, 200, 1000):
        best = {"ftsolver": float("inf"), "toppra": float("inf")}
        val = {}
        for _ in range(args.repeat):
            for name, fn in (("ftsolver", ft), ("toppra", tp)):
                t0 = time.perf_counter()
                val[name] = fn(N)
                best[name] = min(best[name], time.perf_counter() - t0)
        row = {"N": N, "ftsolver_s": best["ftsolver"], "toppra_s": best["toppra"],
               "speedup": best["toppra"] / best["ftsolver"],
               "ftsolver_t_f": val["ftsolver"], "toppra_t_f": val["toppra"],
               "ftsolver_rel_error": (val["ftsolver"] - ref) / ref,
               "toppra_rel_error": (val["toppra"] - ref) / ref}
        rows.append(row)
        print(f"N={N:5d}  ftsolver {row['ftsolver_s'] * 1e3:7.2f} ms  err {row['ftsolver_rel_error']:+.2e}   "
              f"toppra {row['toppra_s'] * 1e3:7.2f} ms  err {row['toppra_rel_error']:+.2e}   "
              f"toppra/ftsolver time {row['speedup']:.1f}x", flush=True)
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "speed.json"),
                      {"command": command(), "machine": machine(), "reference_t_f": ref, "rows": rows})
    lines = ["# ftsolver vs toppra: speed and accuracy (2R arm, Example 385)", "",
             f"Command: `{command()}`", "",
             f"Converged t_f = {ref:.10g} s (toppra extrapolated from 20001 and 2001 gridpoints). "
             f"Best of {args.repeat} interleaved runs; times include building the path.", "",
             "| N | ftsolver [ms] | toppra [ms] | toppra / ftsolver | ftsolver rel. error | toppra rel. error |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['N']} | {r['ftsolver_s'] * 1e3:.2f} | {r['toppra_s'] * 1e3:.2f} | {r['speedup']:.1f}x "
                     f"| {r['ftsolver_rel_error']:+.2e} | {r['toppra_rel_error']:+.2e} |")
    write_text_atomic(os.path.join(args.out, "speed.md"), "\n".join(lines) + "\n")
    print(f"wrote {args.out}/speed.md and speed.json")


if __name__ == "__main__":
    main()
