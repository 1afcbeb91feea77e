"""Command line: ``python -m ftsolver mass|arm|polar|brachistochrone|demo ...``.

Prints ``t_f`` and the switching points; ``--json`` prints the whole result as JSON,
``--plot FILE.png`` draws the chapter-style figure.
"""

from __future__ import annotations

import argparse
from .io import dumps_strict
import math
import sys
import time


def _add_common(p):
    p.add_argument("--segments", type=int, default=200, help="number of intervals s+1")
    p.add_argument("--stencil", default="segment", choices=["segment", "chapter"],
                   help="formulation (chapter = the printed node stencil of eq. 14.76-14.77)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="write the figure to FILE.png")


def _parser():
    ap = argparse.ArgumentParser(prog="python -m ftsolver", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("mass", help="sliding mass, rest to rest (Example 380, Exercises 7-10)")
    p.add_argument("--mass", type=float, default=1.0, help="m [kg]")
    p.add_argument("--force", type=float, nargs=2, default=(-10.0, 10.0), metavar=("LOW", "HIGH"),
                   help="force limits [N]")
    p.add_argument("--distance", type=float, default=10.0, help="l [m]")
    p.add_argument("--mu", type=float, default=0.0, help="Coulomb friction coefficient")
    p.add_argument("--damping", type=float, default=0.0, help="viscous c [N s/m]")
    p.add_argument("--stiffness", type=float, default=0.0, help="spring k [N/m]")
    p.add_argument("--g", type=float, default=9.81, help="gravity [m/s^2]")
    p.add_argument("--waypoints", type=float, nargs="+",
                   help="rest-to-rest through these positions (Exercise 8), instead of --distance")
    _add_common(p)
    p = sub.add_parser("arm", help="2R arm on a straight line (Examples 385, 386)")
    p.add_argument("--start", type=float, nargs=2, default=(1.0, 1.5), metavar=("X", "Y"))
    p.add_argument("--end", type=float, nargs=2, default=(-1.0, 1.5), metavar=("X", "Y"))
    p.add_argument("--elbow", choices=["up", "down"], default="up")
    p.add_argument("--torque", type=float, nargs=4, default=(-100, 100, -100, 100),
                   metavar=("PLOW", "PHIGH", "QLOW", "QHIGH"), help="torque limits [N m]")
    p.add_argument("--masses", type=float, nargs=2, default=(1.0, 1.0), metavar=("M1", "M2"))
    p.add_argument("--lengths", type=float, nargs=2, default=(1.0, 1.0), metavar=("L1", "L2"))
    p.add_argument("--g", type=float, default=9.81)
    _add_common(p)
    p = sub.add_parser("polar", help="polar RP manipulator (Exercise 13), generic entry")
    p.add_argument("--start", type=float, nargs=2, default=(1.5, 1.0), metavar=("X", "Y"))
    p.add_argument("--end", type=float, nargs=2, default=(-1.0, 0.5), metavar=("X", "Y"))
    _add_common(p)
    p = sub.add_parser("brachistochrone", help="path planning (Example 384)")
    p.add_argument("--start", type=float, nargs=2, default=(0.0, 1.0), metavar=("X", "Y"))
    p.add_argument("--end", type=float, nargs=2, default=(1.0, 0.0), metavar=("X", "Y"))
    p.add_argument("--g", type=float, default=10.0)
    p.add_argument("--mu", type=float, default=0.0)
    p.add_argument("--drag-linear", type=float, default=0.0, help="c1 [1/s]")
    p.add_argument("--drag-quadratic", type=float, default=0.0, help="c2 [1/m]")
    p.add_argument("--grid", choices=["graded", "uniform"], default="graded")
    p.add_argument("--segments", type=int, default=100)
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE.png")
    p = sub.add_parser("demo", help="solve the chapter's examples, write figures and a table")
    p.add_argument("--out", default="results/demo", help="folder for the figures and demo.json")
    return ap


def _report(res, args, labels=None):
    if args.json:
        print(dumps_strict(res.to_dict()))  # null where a number is not finite (an infeasible t_f)
    else:
        print(res.summary())
    if args.plot:
        if hasattr(res, "switches"):
            from .plotting import plot_result

            plot_result(res, path=args.plot, labels=labels)
        else:
            res.plot(path=args.plot)
        if not args.json:
            print(f"figure written to {args.plot}")
    return 0 if res.success else 1


def demo(out: str) -> int:
    """The chapter's examples, with figures; prints a table."""
    from . import SlidingMass, TwoLinkArm, polar_line, polar_manipulator, solve
    from .io import write_json_atomic
    from .brachistochrone import cycloid, solve_brachistochrone
    from .plotting import plot_brachistochrone, plot_mass_family, plot_result

    rows, t0 = [], time.perf_counter()
    fam = {}
    for mu in (0.0, 0.1, 0.3, 0.5):
        r = solve(SlidingMass(mu=mu))
        fam[f"mu={mu}"] = r
        rows.append((f"Example 380 mass, mu={mu}", r))
    plot_mass_family(fam, path=f"{out}/mass_friction.png",
                     title="Example 380: m=1 kg, |f|<=10 N, l=10 m, 200 segments")
    for lim in ((-10, 10), (-8, 10), (-10, 8)):
        rows.append((f"Exercise 7 mass, f in {lim}", solve(SlidingMass(force_limits=lim))))
    m8 = SlidingMass(mass=2.0, force_limits=(-20.0, 20.0), mu=0.2)
    rows.append(("Exercise 8 mass 0->10->5 m, mu=0.2", solve(m8, m8.waypoint_path([0, 10, 5], 200))))
    rows.append(("Exercise 9 mass, c=0.1, mu=0.2",
                 solve(SlidingMass(mass=2.0, force_limits=(-20, 20), damping=0.1, mu=0.2))))
    rows.append(("Exercise 10 mass, k=5, mu=0.5",
                 solve(SlidingMass(force_limits=(-100, 100), stiffness=5.0, mu=0.5))))
    arm = TwoLinkArm()
    r = solve(arm, arm.line((1, 1.5), (-1, 1.5), "up", 200))
    plot_result(r, path=f"{out}/arm_line_y1.5.png", labels=["P (base)", "Q (elbow)"],
                title=f"Example 385 (Fig. 14.14): Y=1.5, t_f={r.t_f:.5f} s")
    rows.append(("Example 385 2R, Y=1.5, elbow up", r))
    r = solve(arm, arm.line((1.9, 0), (0.5, 0), "up", 200))
    plot_result(r, path=f"{out}/arm_line_y0.png", labels=["P (base)", "Q (elbow)"],
                title=f"Example 386 (Fig. 14.16): Y=0, t_f={r.t_f:.5f} s, {len(r.switches)} switches")
    rows.append(("Example 386 2R, Y=0, elbow up", r))
    arm12 = TwoLinkArm(torque_limits=((-100, 100), (-80, 80)))
    rows.append(("Exercise 12a 2R line (1.5,.5)->(0,.5)", solve(arm12, arm12.line((1.5, .5), (0, .5), "up"))))
    rows.append(("Exercise 12b 2R semicircle c=(.75,.5)",
                 solve(arm12, arm12.arc((0.75, 0.5), 0.75, 0.0, math.pi, "up"))))
    pol = polar_manipulator()
    rows.append(("Exercise 13 polar RP manipulator", solve(pol, polar_line())))
    from .articulated import ArticulatedArm

    art = ArticulatedArm()
    # the exercise's |Q2| <= 100 N m cannot hold links 2 and 3 against gravity at P2:
    # reported as the solver finds it (infeasible, with the reason)
    expected_infeasible = {"Exercise 14 articulated RRR, the exercise's limits"}
    rows.append(("Exercise 14 articulated RRR, the exercise's limits", solve(art)))
    art2 = ArticulatedArm(torque_limits=((-180, 180), (-300, 300), (-150, 150)))
    rows.append(("Exercise 14 RRR, Q2 and Q3 bounds raised to 300, 150 N m", solve(art2)))
    for xb in (1.0, 2.0):
        b = solve_brachistochrone(end=(xb, 0.0), segments=100)
        ref = cycloid((0, 1), (xb, 0), 10.0)
        plot_brachistochrone(b, path=f"{out}/brachistochrone_B{int(xb)}.png", reference=ref,
                             title=f"Example 384: A(0,1) -> B({xb:g},0), g=10")
        rows.append((f"Example 384 brachistochrone B({xb:g},0)", b))
    print(f"{'problem':52s} {'t_f [s]':>12s} {'switches':>8s}  ok")
    for name, r in rows:
        nsw = len(getattr(r, "switches", ())) if hasattr(r, "switches") else "-"
        print(f"{name:52s} {r.t_f:12.6f} {nsw!s:>8s}  {r.success}")
        if not r.success:
            print(f"    {r.message}")
    write_json_atomic(f"{out}/demo.json", {
        "solver": {name: {"t_f": r.t_f, "success": r.success, "message": r.message} for name, r in rows},
    })
    print(f"figures and demo.json in {out}/ ({time.perf_counter() - t0:.1f} s)")
    return 0 if all(r.success for name, r in rows if name not in expected_infeasible) else 1


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    from . import SlidingMass, TwoLinkArm, polar_line, polar_manipulator, solve

    try:
        if args.cmd == "demo":
            return demo(args.out)
        if args.cmd == "mass":
            m = SlidingMass(mass=args.mass, force_limits=tuple(args.force),
                            distance=args.distance if not args.waypoints else
                            args.waypoints[-1] - args.waypoints[0] or 1.0,
                            mu=args.mu, damping=args.damping, stiffness=args.stiffness, g=args.g)
            path = m.waypoint_path(args.waypoints, args.segments) if args.waypoints else None
            return _report(solve(m, path, args.segments, args.stencil), args)
        if args.cmd == "arm":
            t = args.torque
            arm = TwoLinkArm(*args.masses, *args.lengths, ((t[0], t[1]), (t[2], t[3])), args.g)
            grid = "uniform" if args.stencil == "chapter" else "graded"  # the chapter's equal spacing
            res = solve(arm, arm.line(args.start, args.end, args.elbow, args.segments, grid), stencil=args.stencil)
            return _report(res, args, labels=["P (base)", "Q (elbow)"])
        if args.cmd == "polar":
            res = solve(polar_manipulator(), polar_line(args.start, args.end, args.segments),
                        stencil=args.stencil)
            return _report(res, args, labels=["Q (rotation)", "P (slider)"])
        if args.cmd == "brachistochrone":
            from .brachistochrone import solve_brachistochrone

            res = solve_brachistochrone(args.start, args.end, args.g, args.segments, args.mu,
                                        args.drag_linear, args.drag_quadratic, args.grid)
            return _report(res, args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 2  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
