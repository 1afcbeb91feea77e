"""How fast ftsolver's minimum time converges with the segments on real URDF arms.

    .venv/bin/python -m benchmarks urdf_convergence [--problems 3]

UR5, Panda (arm joints), Kinova j2s6s200 and xArm7 from ``tests/data/urdf``; random joint-space
lines and clamped cubic splines through four random configurations, torques alone; each solved
at 100, 200, 400, 800, 1600 and 3200 segments.  The error at N segments is measured against
the solve at 3200 extrapolated (Richardson at the observed order of the last two halvings);
the order from N to 2N is ``log2(|t(N) - t(2N)| / |t(2N) - t(4N)|)``.  Also the 3200-segment
time against toppra converged (4000 and 8000 gridpoints, Richardson).  Writes
``results/urdf_convergence.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import math
import os

import numpy as np

from benchmarks._common import RESULTS, command, machine
from ftsolver.io import write_json_atomic, write_text_atomic
from benchmarks.urdf_speed import ARMS, DATA

SEGMENTS = (100, 200, 400, 800, 1600, 3200)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=3, help="problems per arm and path kind")
    args = ap.parse_args(argv)
    from scipy.interpolate import CubicSpline

    from ftsolver import from_urdf, solve
    from ftsolver.systems import Path
    from ftsolver.toppra_ref import converged_time, geometry_path

    rng = np.random.default_rng(20261226)
    rows = []
    for arm, (rel, joints) in ARMS.items():
        robot = from_urdf(os.path.join(DATA, rel), joints=joints, velocity_limits=None)
        n = robot.n_dof
        for kind in ("line", "spline"):
            done = tries = 0
            while done < args.problems and tries < 5 * args.problems:
                tries += 1
                if kind == "line":
                    a, b = rng.uniform(-1.2, 1.2, (2, n))
                    geo = lambda s, a=a, b=b: (a + (b - a) * s[:, None], np.broadcast_to(b - a, (s.size, n)),  # noqa: E731
                                               np.zeros((s.size, n)))
                    make = lambda N, geo=geo, a=a, b=b: Path(np.linspace(a, b, N + 1), np.linspace(0, 1, N + 1),  # noqa: E731
                                                             geometry=geo)
                else:
                    cs = CubicSpline([0, 1 / 3, 2 / 3, 1], rng.uniform(-1.2, 1.2, (4, n)), bc_type="clamped")
                    make = lambda N, cs=cs: Path.from_spline(cs, N)  # noqa: E731
                    geo = make(100).geometry
                res = [solve(robot, make(N)) for N in SEGMENTS]
                if not all(r.success for r in res):
                    continue
                t = np.array([r.t_f for r in res])
                d = np.abs(np.diff(t))
                orders = [math.log2(d[i] / d[i + 1]) if d[i + 1] > 0 and d[i] > 0 else math.nan
                          for i in range(len(d) - 1)]
                p = orders[-1] if math.isfinite(orders[-1]) and orders[-1] > 0.5 else 2.0
                t_inf = t[-1] + (t[-1] - t[-2]) / (2**p - 1)
                conv = converged_time(robot, geometry_path(geo, n), gridpoints=(4000, 8000))
                rows.append({"arm": arm, "kind": kind, "t_f": t.tolist(), "extrapolated": t_inf,
                             "rel_error": ((t - t_inf) / t_inf).tolist(), "orders": orders,
                             "toppra_converged": conv, "vs_toppra_3200": (t[-1] - conv) / conv,
                             "segments_solved": [r.segments for r in res]})
                done += 1
                print(arm, kind, ["%+.1e" % e for e in rows[-1]["rel_error"]], ["%.2f" % o for o in orders], flush=True)
    head = ", ".join(f"{N}" for N in SEGMENTS[:-1])
    lines = ["# ftsolver's convergence on real URDF arms", "", f"Command: `{command()}`  ",
             f"Machine: {machine()['cpus']} CPUs.  Torques alone (no velocity limits).  Relative error of t_f against "
             "the 3200-segment solve extrapolated at the observed order; `order N->2N`: "
             "log2(|t(N) - t(2N)| / |t(2N) - t(4N)|), median over the problems (min, max).  `vs toppra`: the "
             "3200-segment time against toppra converged (4000 and 8000 gridpoints, Richardson), largest |.|.", "",
             f"| arm | path | problems | median rel. error at {head} segments | order 100->200 | 200->400 | "
             "400->800 | 800->1600 | vs toppra |",
             "|---|---|---|---|---|---|---|---|---|"]
    for arm in ARMS:
        for kind in ("line", "spline"):
            rs = [r for r in rows if r["arm"] == arm and r["kind"] == kind]
            if not rs:
                lines.append(f"| {arm} | {kind} | 0 | - | - | - | - | - | - |")
                continue
            err = np.median(np.array([r["rel_error"] for r in rs]), axis=0)
            o = np.array([r["orders"] for r in rs])
            cells = [f"{np.nanmedian(o[:, i]):.2f} ({np.nanmin(o[:, i]):.2f}, {np.nanmax(o[:, i]):.2f})"
                     for i in range(o.shape[1])]
            lines.append(f"| {arm} | {kind} | {len(rs)} | " + ", ".join(f"{e:+.1e}" for e in err[:-1]) +
                         " | " + " | ".join(cells) + f" | {max(abs(r['vs_toppra_3200']) for r in rs):.1e} |")
    write_text_atomic(os.path.join(RESULTS, "urdf_convergence.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(RESULTS, "urdf_convergence.json"), {"command": command(), "machine": machine(),
                                                                       "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
