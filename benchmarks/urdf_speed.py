"""ftsolver against toppra on real arms from URDF files (``example-robot-data``): time per
solve, side by side in one process, and the agreement of the two optima.

    .venv/bin/pip install example-robot-data     # 414 MB of robots and meshes: not a dependency
    .venv/bin/python benchmarks/urdf_speed.py [--problems 10]

For UR5, Panda (its 7 arm joints; the fingers locked), Kinova j2s6s200 and xArm7: random
joint-space lines and cubic splines through four random configurations (``Path.from_spline``:
nodes at the knots), each solved by ``ftsolver.solve`` at 200 segments and by toppra at 200
gridpoints (its fastest configuration: seidel, the torque constraint's parameters for all
gridpoints at once from Pinocchio's CRBA and RNEA, ``ftsolver.toppra_ref``), interleaved,
best of 5 each.  Problems that either finds infeasible are skipped (counted).  The optima are
compared with toppra converged (1000 and 2000 gridpoints, Richardson).  Writes
``results/urdf_speed.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, command, machine  # noqa: E402
from ftsolver.io import write_json_atomic, write_text_atomic  # noqa: E402
from urdf_files import robots_folder  # noqa: E402

ARMS = {"UR5": ("ur_description/urdf/ur5_robot.urdf", None),
        "Panda": ("panda_description/urdf/panda.urdf", [f"panda_joint{i}" for i in range(1, 8)]),
        "Kinova j2s6s200": ("kinova_description/robots/kinova.urdf", None),
        "xArm7": ("xarm_description/urdf/xarm7.urdf", None)}
REPS = 5


def best(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=10, help="problems per arm and kind")
    args = ap.parse_args(argv)
    from scipy.interpolate import CubicSpline

    from ftsolver import from_urdf, solve
    from ftsolver.systems import Path
    from ftsolver.toppra_ref import converged_time, geometry_path, toppra_fast_time

    root = robots_folder()
    rng = np.random.default_rng(20261225)
    rows = []
    for arm, (rel, joints) in ARMS.items():
        robot = from_urdf(os.path.join(root, rel), joints=joints)
        n = robot.n_dof
        solve(robot, Path(np.linspace(np.zeros(n), 0.1 * np.ones(n), 21)))  # compile and warm up
        for kind in ("line", "spline"):
            done = skipped = 0
            while done < args.problems and skipped < 5 * args.problems:
                if kind == "line":
                    a, b = rng.uniform(-1.2, 1.2, n), rng.uniform(-1.2, 1.2, n)
                    path = Path(np.linspace(a, b, 201))
                    geo = lambda s, a=a, b=b: (a + (b - a) * s[:, None], np.broadcast_to(b - a, (s.size, n)),  # noqa: E731
                                               np.zeros((s.size, n)))
                    path = Path(path.nodes, path.s, geometry=geo)
                else:
                    cs = CubicSpline([0, 1 / 3, 2 / 3, 1], rng.uniform(-1.2, 1.2, (4, n)), bc_type="clamped")
                    path = Path.from_spline(cs, 200)
                    geo = path.geometry
                tpath = geometry_path(geo, n)
                res = solve(robot, path)
                ref = toppra_fast_time(robot, tpath, 200)
                if not res.success or not np.isfinite(ref):
                    skipped += 1
                    continue
                t_ft = t_tp = np.inf
                for _ in range(REPS):  # interleaved: each solver's run follows the other's
                    t_ft = min(t_ft, best(lambda: solve(robot, path))[1])
                    t_tp = min(t_tp, best(lambda: toppra_fast_time(robot, tpath, 200))[1])
                conv = converged_time(robot, tpath)
                rows.append({"arm": arm, "dof": n, "kind": kind, "t_f": res.t_f, "toppra_200": ref,
                             "toppra_converged": conv, "rel_error": (res.t_f - conv) / conv,
                             "ftsolver_s": t_ft, "toppra_s": t_tp, "ratio": t_tp / t_ft})
                done += 1
            rows.append({"arm": arm, "kind": kind, "skipped": skipped})
            print(arm, kind, done, "solved,", skipped, "skipped", flush=True)
    lines = ["# ftsolver against toppra on real URDF arms", "", f"Command: `{command()}`  ",
             f"Machine: {machine()['cpus']} CPUs.  Each problem solved by both, interleaved, best of {REPS}; "
             "`toppra / ftsolver`: toppra's time per solve over ftsolver's (> 1: ftsolver faster).  ftsolver at 200 "
             "segments with its certificate; toppra at 200 gridpoints, seidel, the torque constraint's parameters "
             "computed for all gridpoints at once (the fastest configuration found).  `error`: ftsolver's t_f "
             "against toppra converged (1000 and 2000 gridpoints, Richardson).", "",
             "| arm | joints | path | problems | skipped (infeasible for either) | ftsolver [ms] (median) | "
             "toppra [ms] (median) | toppra / ftsolver (min, median, max) | error (median, max abs) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for arm in ARMS:
        for kind in ("line", "spline"):
            rs = [r for r in rows if r["arm"] == arm and r["kind"] == kind and "ratio" in r]
            sk = next(r["skipped"] for r in rows if r["arm"] == arm and r["kind"] == kind and "skipped" in r)
            if not rs:
                lines.append(f"| {arm} | - | {kind} | 0 | {sk} | - | - | - | - |")
                continue
            ratio = np.array([r["ratio"] for r in rs])
            err = np.array([r["rel_error"] for r in rs])
            lines.append(f"| {arm} | {rs[0]['dof']} | {kind} | {len(rs)} | {sk} | "
                         f"{1e3 * np.median([r['ftsolver_s'] for r in rs]):.1f} | "
                         f"{1e3 * np.median([r['toppra_s'] for r in rs]):.1f} | "
                         f"{ratio.min():.2f}, {np.median(ratio):.2f}, {ratio.max():.2f} | "
                         f"{np.median(err):+.1e}, {np.abs(err).max():.1e} |")
    write_text_atomic(os.path.join(RESULTS, "urdf_speed.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(RESULTS, "urdf_speed.json"), {"command": command(), "machine": machine(),
                                                                 "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
