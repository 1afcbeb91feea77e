"""Cost and accuracy of the brachistochrone path planning against the number of segments.

Example 384 (A(0, 1) -> B(1, 0), g = 10, no friction) against the cycloid's closed form,
and with friction and drag (mu = 0.1, c1 = 0.2, c2 = 0.1) where no closed form exists.
The gradient of the travel time is an adjoint sweep over per-segment complex-step
derivatives (O(N) per evaluation; it was O(N^2) by complex steps of the whole path); L-BFGS
runs preconditioned by the drag-free tridiagonal Hessian (7-8 iterations on the finest grid,
where plain L-BFGS took 500-1900); grids finer than 160 segments start from the optimum of a
grid 4x coarser; with drag each segment's motion is in closed form (a Riccati equation).

    .venv/bin/python -m benchmarks brachistochrone_cost
"""

from __future__ import annotations

import os
import time

from benchmarks._common import RESULTS, command, machine

from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.brachistochrone import cycloid, solve_brachistochrone


def main():
    T = cycloid((0.0, 1.0), (1.0, 0.0), 10.0)[0]
    solve_brachistochrone(end=(1.0, 0.0), segments=20, mu=0.1, drag_linear=0.2, drag_quadratic=0.1)  # compile
    rows = []
    for N in (100, 200, 400, 800, 1000):
        t0 = time.perf_counter()
        r = solve_brachistochrone(end=(1.0, 0.0), segments=N)
        dt = time.perf_counter() - t0
        t0 = time.perf_counter()
        d = solve_brachistochrone(end=(1.0, 0.0), segments=N, mu=0.1, drag_linear=0.2, drag_quadratic=0.1)
        dd = time.perf_counter() - t0
        rows.append({"N": N, "t_f": r.t_f, "rel_error_vs_cycloid": (r.t_f - T) / T, "seconds": dt,
                     "iterations": r.iterations, "success": r.success, "drag_t_f": d.t_f, "drag_seconds": dd,
                     "drag_success": d.success})
        print(rows[-1], flush=True)
    write_json_atomic(os.path.join(RESULTS, "brachistochrone_cost.json"),
                      {"command": command(), "machine": machine(), "cycloid_t_f": T, "rows": rows})
    lines = ["# Brachistochrone: cost and accuracy against the number of segments", "",
             f"Command: `{command()}`", "",
             f"Example 384, A(0, 1) -> B(1, 0), g = 10: the cycloid takes {T:.10f} s.  With friction and drag: "
             "mu = 0.1, c1 = 0.2 1/s, c2 = 0.1 1/m (no closed form for the path).  Time: the whole solve, "
             "its coarser warm starts included; iterations: L-BFGS's on the finest grid (preconditioned by "
             "the drag-free Hessian; where that Hessian is not positive definite at the start, plain).", "",
             "| segments | t_f [s] | error vs cycloid | time [s] | L-BFGS iterations | with friction + drag: t_f [s] | time [s] |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['N']} | {r['t_f']:.9f} | {r['rel_error_vs_cycloid']:+.2e} | {r['seconds']:.2f} | "
                     f"{r['iterations']} | {r['drag_t_f']:.9f} | {r['drag_seconds']:.2f} |")
    write_text_atomic(os.path.join(RESULTS, "brachistochrone_cost.md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
