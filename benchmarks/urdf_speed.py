"""ftsolver against toppra on real arms from URDF files: time per solve, side by side in one
process, and the agreement of the two optima.

    .venv/bin/python -m benchmarks urdf_speed [--problems 8] [--load "what else ran"]

UR5, Panda (its 7 arm joints; the fingers locked), Kinova j2s6s200 and xArm7, from the URDF
files vendored under ``tests/data/urdf`` (example-robot-data 6.0.0's): random joint-space
lines and cubic splines through four random configurations (``Path.from_spline``: nodes at
the knots), each solved by ``ftsolver.solve`` at 200 segments and by toppra at 200
gridpoints (its fastest configuration: seidel, the torque constraint's parameters for all
gridpoints at once from Pinocchio's CRBA and RNEA, ``ftsolver.toppra_ref``), interleaved,
best of 5 each.  Two families: the torques alone, and the torques with the URDF's joint
velocity limits and joint acceleration limits (random, 2-20 rad/s^2 per joint; toppra's own
``JointVelocityConstraint`` and ``JointAccelerationConstraint``).  Problems that either finds
infeasible are skipped (counted).  The optima are compared with toppra converged (1000 and
2000 gridpoints, Richardson).  Writes ``results/urdf_speed.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from benchmarks._common import RESULTS, ROOT, command, machine
from ftsolver.io import write_json_atomic, write_text_atomic

DATA = os.path.join(ROOT, "tests", "data", "urdf")
ARMS = {"UR5": ("ur5.urdf", None),
        "Panda": ("panda.urdf", [f"panda_joint{i}" for i in range(1, 8)]),
        "Kinova j2s6s200": ("kinova_j2s6s200.urdf", None),
        "xArm7": ("xarm7.urdf", None)}
FAMILIES = ("torque", "torque + velocity + acceleration")
REPS = 5


def best(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=8, help="problems per arm, path kind and family")
    ap.add_argument("--load", default="", help="what else ran on the machine meanwhile (said in the table)")
    args = ap.parse_args(argv)
    from scipy.interpolate import CubicSpline

    from ftsolver import from_urdf, solve
    from ftsolver.systems import Path
    from ftsolver.toppra_ref import converged_time, geometry_path, toppra_fast_time

    rng = np.random.default_rng(20261225)
    rows = []
    for arm, (rel, joints) in ARMS.items():
        robot = from_urdf(os.path.join(DATA, rel), joints=joints)
        n = robot.n_dof
        solve(robot, Path(np.linspace(np.zeros(n), 0.1 * np.ones(n), 21)), acceleration_limits=1.0)  # compile
        for family in FAMILIES:
            for kind in ("line", "spline"):
                done = skipped = 0
                while done < args.problems and skipped < 5 * args.problems:
                    if kind == "line":
                        a, b = rng.uniform(-1.2, 1.2, n), rng.uniform(-1.2, 1.2, n)
                        geo = lambda s, a=a, b=b: (a + (b - a) * s[:, None], np.broadcast_to(b - a, (s.size, n)),  # noqa: E731
                                                   np.zeros((s.size, n)))
                        path = Path(np.linspace(a, b, 201), np.linspace(0, 1, 201), geometry=geo)
                    else:
                        cs = CubicSpline([0, 1 / 3, 2 / 3, 1], rng.uniform(-1.2, 1.2, (4, n)), bc_type="clamped")
                        path = Path.from_spline(cs, 200)
                        geo = path.geometry
                    vel = robot.velocity_limits if family != "torque" else None
                    acc = rng.uniform(2.0, 20.0, n) if family != "torque" else None
                    tpath = geometry_path(geo, n)
                    res = solve(robot, path, velocity_limits=vel, acceleration_limits=acc)
                    ref = toppra_fast_time(robot, tpath, 200, velocity_limits=vel, acceleration_limits=acc)
                    if not res.success or not np.isfinite(ref):
                        skipped += 1
                        continue
                    t_ft = t_tp = np.inf
                    for _ in range(REPS):  # interleaved: each solver's run follows the other's
                        t_ft = min(t_ft, best(lambda: solve(robot, path, velocity_limits=vel,
                                                            acceleration_limits=acc))[1])
                        t_tp = min(t_tp, best(lambda: toppra_fast_time(robot, tpath, 200, velocity_limits=vel,
                                                                       acceleration_limits=acc))[1])
                    conv = converged_time(robot, tpath, velocity_limits=vel, acceleration_limits=acc)
                    rows.append({"arm": arm, "dof": n, "family": family, "kind": kind, "t_f": res.t_f,
                                 "segments_solved": res.segments, "toppra_200": ref, "toppra_converged": conv,
                                 "rel_error": (res.t_f - conv) / conv, "ftsolver_s": t_ft, "toppra_s": t_tp,
                                 "ratio": t_tp / t_ft})
                    done += 1
                rows.append({"arm": arm, "family": family, "kind": kind, "skipped": skipped})
                print(arm, family, kind, done, "solved,", skipped, "skipped", flush=True)
    load = f"  Meanwhile on the machine: {args.load}." if args.load else ""
    lines = ["# ftsolver against toppra on real URDF arms", "", f"Command: `{command()}`  ",
             f"Machine: {machine()['cpus']} CPUs, {machine()['cpu']}.{load}  Each problem solved by both, interleaved, "
             f"best of {REPS}; `toppra / ftsolver`: toppra's time per solve over ftsolver's (> 1: ftsolver faster).  "
             "ftsolver at 200 segments with its certificate (`segments`: after its own refinement); toppra at 200 "
             "gridpoints, seidel, the torque constraint's parameters computed for all gridpoints at once (the "
             "fastest configuration found), its own joint velocity and acceleration constraints in the second "
             "family.  `error`: ftsolver's t_f against toppra converged (1000 and 2000 gridpoints, Richardson).", ""]
    for family in FAMILIES:
        lines += [f"## {family}", "",
                  "| arm | joints | path | problems | skipped (infeasible for either) | segments (median) | "
                  "ftsolver [ms] (median) | toppra [ms] (median) | toppra / ftsolver (min, median, max) | "
                  "error (median, max abs) |", "|---|---|---|---|---|---|---|---|---|---|"]
        for arm in ARMS:
            for kind in ("line", "spline"):
                rs = [r for r in rows if r["arm"] == arm and r["kind"] == kind and r["family"] == family
                      and "ratio" in r]
                sk = next(r["skipped"] for r in rows if r["arm"] == arm and r["kind"] == kind
                          and r["family"] == family and "skipped" in r)
                if not rs:
                    lines.append(f"| {arm} | - | {kind} | 0 | {sk} | - | - | - | - | - |")
                    continue
                ratio = np.array([r["ratio"] for r in rs])
                err = np.array([r["rel_error"] for r in rs])
                lines.append(f"| {arm} | {rs[0]['dof']} | {kind} | {len(rs)} | {sk} | "
                             f"{int(np.median([r['segments_solved'] for r in rs]))} | "
                             f"{1e3 * np.median([r['ftsolver_s'] for r in rs]):.1f} | "
                             f"{1e3 * np.median([r['toppra_s'] for r in rs]):.1f} | "
                             f"{ratio.min():.2f}, {np.median(ratio):.2f}, {ratio.max():.2f} | "
                             f"{np.median(err):+.1e}, {np.abs(err).max():.1e} |")
        lines.append("")
    write_text_atomic(os.path.join(RESULTS, "urdf_speed.md"), "\n".join(lines))
    write_json_atomic(os.path.join(RESULTS, "urdf_speed.json"), {"command": command(), "machine": machine(),
                                                                 "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
