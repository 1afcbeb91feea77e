"""Convergence of ftsolver with the number of segments, for both formulations.

For every example the error is taken against an independent reference: the closed
form (mass without velocity-dependent forces, brachistochrone cycloid), a solve_ivp
shooting solution (damping, spring), or toppra converged (2R arm: its fastest
configuration at 10000 and 20000 gridpoints, Richardson; also the Richardson
extrapolation of ftsolver's two finest grids is shown).  The mass runs on its default
path (graded towards the rests) with the default formulation, on the chapter's uniform
grid with ``stencil="chapter"``; so do the arm's lines (graded nodes: denser where the
joints move fast).  The observed order
is log2(e_N / e_2N).

    .venv/bin/python -m benchmarks solver_convergence [--quick]
"""

from __future__ import annotations

import argparse
import math
import os

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from benchmarks._common import RESULTS, command, machine, mass_closed_form

from ftsolver import SlidingMass, TwoLinkArm, solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.brachistochrone import cycloid, solve_brachistochrone


def mass_shooting(m):
    lo, hi = m.force_limits

    def rhs(f):
        return lambda t, y: [y[1], (f - m.damping * y[1] - m.stiffness * y[0]
                                    - m.mu * m.mass * m.g * np.sign(y[1])) / m.mass]

    stop = lambda t, y: y[1]
    stop.terminal, stop.direction = True, -1

    def run(ts):
        a = solve_ivp(rhs(hi), (0, ts), [0.0, 0.0], rtol=1e-12, atol=1e-12)
        b = solve_ivp(rhs(lo), (ts, ts + 50), a.y[:, -1], rtol=1e-12, atol=1e-12, events=stop)
        return b.y_events[0][0][0], b.t_events[0][0]

    ts = brentq(lambda ts: run(ts)[0] - m.distance, 1e-3, 10.0, xtol=1e-14)
    return run(ts)[1]


def _grid(stencil):
    """The arm's nodes: graded by the default formulation, equally spaced for the chapter's."""
    return "uniform" if stencil == "chapter" else "graded"


def order(errs):
    out = [None]
    for a, b in zip(errs[:-1], errs[1:]):
        out.append(math.log2(abs(a) / abs(b)) if a and b and a * b > 0 else None)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer grids (for a smoke run)")
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    Ns = [25, 50, 100, 200] if args.quick else [25, 50, 100, 200, 400, 800, 1600, 3200]
    arm = TwoLinkArm()
    cases = {}
    masses = {
        "mass mu=0 (Ex. 380)": (SlidingMass(), "closed form"),
        "mass mu=0.3 (Ex. 380)": (SlidingMass(mu=0.3), "closed form"),
        "mass f in [-8,10] (Ex. 7b)": (SlidingMass(force_limits=(-8.0, 10.0)), "closed form"),
        "mass c=0.1, mu=0.2 (Ex. 9b)": (SlidingMass(mass=2.0, force_limits=(-20, 20), damping=0.1, mu=0.2), "solve_ivp shooting"),
        "mass k=5, mu=0.5 (Ex. 10b)": (SlidingMass(force_limits=(-100, 100), stiffness=5.0, mu=0.5), "solve_ivp shooting"),
    }
    for name, (m, how) in masses.items():
        ref = mass_closed_form(m) if how == "closed form" else mass_shooting(m)
        cases[name] = dict(reference=ref, reference_kind=how,
                           run=lambda N, st, m=m: solve(m, segments=N, stencil=st).t_f)
    from ftsolver.toppra_ref import converged_time, geometry_path

    for name, (a, b) in {"2R Y=1.5 (Ex. 385)": ((1, 1.5), (-1, 1.5)), "2R Y=0 (Ex. 386)": ((1.9, 0), (0.5, 0))}.items():
        G = (1000, 2000) if args.quick else (10000, 20000)
        ref = converged_time(arm, geometry_path(arm.line(a, b, "up", 10).geometry, 2), G)
        cases[name] = dict(reference=ref, reference_kind=f"toppra converged ({G[0]} and {G[1]} gridpoints, "
                           "Richardson)",
                           run=lambda N, st, a=a, b=b: solve(arm, arm.line(a, b, "up", N, grid=_grid(st)), stencil=st).t_f)
    rows = {}
    for name, c in cases.items():
        rows[name] = {"reference": c["reference"], "reference_kind": c["reference_kind"], "stencils": {}}
        for st in ("segment", "chapter"):
            ts = [c["run"](N, st) for N in Ns]
            errs = [(t - c["reference"]) / c["reference"] for t in ts]
            rows[name]["stencils"][st] = {"t_f": ts, "rel_error": errs, "order": order(errs)}
            print(f"{name:30s} {st:10s} " + " ".join(f"{e:+.2e}" for e in errs), flush=True)
        t = rows[name]["stencils"]["segment"]["t_f"]
        rows[name]["richardson"] = (4 * t[-1] - t[-2]) / 3  # second order assumed
    bN = [25, 50, 100, 200] if args.quick else [25, 50, 100, 200, 400]
    for xb in (1.0, 2.0):
        name = f"brachistochrone B({xb:g},0) (Ex. 384)"
        ref = cycloid((0, 1), (xb, 0), 10.0)[0]
        rows[name] = {"reference": ref, "reference_kind": "cycloid (closed form)", "stencils": {}}
        for grid in ("graded", "uniform"):
            ts = [solve_brachistochrone(end=(xb, 0.0), segments=N, grid=grid).t_f for N in bN]
            errs = [(t - ref) / ref for t in ts]
            rows[name]["stencils"][f"{grid} grid"] = {"t_f": ts, "rel_error": errs, "order": order(errs), "N": bN}
            print(f"{name:30s} {grid:10s} " + " ".join(f"{e:+.2e}" for e in errs), flush=True)

    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "convergence.json"),
                      {"command": command(), "machine": machine(), "segments": Ns, "cases": rows})
    lines = ["# ftsolver convergence", "", f"Command: `{command()}`", "",
             "Relative error of `t_f` against an independent reference (sign: + above it); "
             "`p` = observed order log2(e_N/e_2N).", ""]
    for name, r in rows.items():
        lines.append(f"## {name}")
        lines.append("")
        lines.append(f"Reference: {r['reference']:.10g} s ({r['reference_kind']})"
                     + (f"; Richardson extrapolation of ftsolver 1600/3200: {r['richardson']:.10g} s"
                        if "richardson" in r and not args.quick else ""))
        lines.append("")
        for st, d in r["stencils"].items():
            n_list = d.get("N", Ns)
            lines.append(f"| {st} | " + " | ".join(str(n) for n in n_list) + " |")
            lines.append("|---" * (len(n_list) + 1) + "|")
            lines.append("| rel. error | " + " | ".join(f"{e:+.2e}" for e in d["rel_error"]) + " |")
            lines.append("| p | " + " | ".join("" if p is None else f"{p:.2f}" for p in d["order"]) + " |")
            lines.append("")
    write_text_atomic(os.path.join(args.out, "convergence.md"), "\n".join(lines) + "\n")
    print(f"wrote {args.out}/convergence.md and convergence.json")


if __name__ == "__main__":
    main()
