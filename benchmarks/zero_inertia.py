"""Nodes at zero-inertia points: does putting one where ``a_k = (M q')_k`` changes sign help?

The one problem of the seed-20261222 draw of ``oracle_truth.py`` that was more than 1e-3 slow
at 400 segments before the halving (a wide 2R arc, ``results/oracle_truth_seed20261222``) has a zero-inertia point
of joint 1 at s = 0.99939, inside its last segment: there joint 1's torque does not depend on
the path acceleration, its bound caps the speed (x <= (tau_max - c) / b), and just past it the
arm can brake almost at once.  The exact motion rides that cap up to the point and brakes in
the last 6e-4 of the path; a segment of 2.4e-3 across it cannot.  The experiment here: the same
solves with a node added at every zero-inertia point (a sign change of ``a_k`` between 9 points
per segment, located by linear interpolation), against the plain nodes.

For every problem ftsolver's time at ``--segments`` (default 400) with the plain nodes and with
the zero-inertia nodes, against ftsolver's own converged time (3200 segments, plain; the
``ref agreement`` column: the same with zero-inertia nodes).  toppra is not the reference:
on the wide problems its first-order scheme is still 2e-3 off at 4000 gridpoints.  Only public
API: ``system.mass_matrix``, ``path.geometry``, ``Path``, ``solve`` with ``halve_bulges=False``: the
experiment predates the halving of the segments where a bound bulges (``bulge_refine.py``,
which mends that arc) and runs with it off, to compare the node placement alone.

    .venv/bin/python -m benchmarks zero_inertia [--n 40] [--seed 5]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from benchmarks._common import RESULTS, command, machine

from ftsolver import Path
from ftsolver import solve as _solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.problems import (build, random_articulated, random_polar, random_two_link,
                               random_two_link_wide)

FAMILIES = (("2R", random_two_link), ("2R wide", random_two_link_wide), ("polar RP", random_polar),
            ("RRR", random_articulated))
REPRO = os.path.join(RESULTS, "oracle_truth_seed20261222", "oracle_truth.json")


def solve(system, path):
    """The solver before the halving (module docstring): ``halve_bulges=False``."""
    return _solve(system, path, halve_bulges=False)


def zero_inertia_points(system, path, per_segment: int = 9) -> np.ndarray:
    """Path parameters where some ``a_k = (M(q) q')_k`` changes sign: between ``per_segment``
    points of every segment, by linear interpolation (more than 1e-3 of a segment from its
    nodes)."""
    s = np.asarray(path.s, float)
    th = np.linspace(0.0, 1.0, per_segment)
    pts = (s[:-1, None] + np.diff(s)[:, None] * th[None, :]).ravel()
    q, qs, _ = path.geometry(pts)
    a = np.einsum("pij,pj->pi", np.asarray(system.mass_matrix(q), float), qs).reshape(len(s) - 1, per_segment, -1)
    pts = pts.reshape(len(s) - 1, per_segment)
    out = []
    for i, j, k in zip(*np.nonzero(a[:, :-1] * a[:, 1:] < 0.0)):
        v0, v1 = a[i, j, k], a[i, j + 1, k]
        r = pts[i, j] + (pts[i, j + 1] - pts[i, j]) * v0 / (v0 - v1)
        if min(r - s[i], s[i + 1] - r) > 1e-3 * (s[i + 1] - s[i]):
            out.append(r)
    return np.unique(np.array(out, float))


def with_zero_inertia_nodes(system, path):
    z = zero_inertia_points(system, path)
    if not z.size:
        return path, z
    s = np.unique(np.concatenate([path.s, z]))
    return Path(path.geometry(s)[0], s, (), None, path.geometry), z


def one(spec, segments):
    sysm, ref_path = build(spec, 3200)
    ref = solve(sysm, ref_path)
    ref_z = solve(sysm, with_zero_inertia_nodes(sysm, ref_path)[0])
    if not (ref.success and ref_z.success):
        return None
    sysm, path = build(spec, segments)
    plain = solve(sysm, path)
    zpath, z = with_zero_inertia_nodes(sysm, path)
    zres = solve(sysm, zpath)
    row = {"spec": spec, "t_ref": ref.t_f, "ref_agreement": ref_z.t_f / ref.t_f - 1.0, "zero_inertia_points": z.tolist(),
           "plain": plain.t_f / ref.t_f - 1.0 if plain.success else None,
           "zero_inertia_nodes": zres.t_f / ref.t_f - 1.0 if zres.success else None}
    if zres.success and z.size:
        # the speed next to the zero-inertia node where the two motions differ most
        d = np.abs(np.interp(zres.s, plain.s, plain.sd) - zres.sd)
        k = int(np.argmax(d))
        row["largest_speed_change"] = {"s": float(zres.s[k]), "plain_sd": float(np.interp(zres.s[k], plain.s, plain.sd)),
                                       "zero_inertia_sd": float(zres.sd[k]),
                                       "nearest_zero_inertia_point": float(z[np.argmin(np.abs(z - zres.s[k]))])}
    return row


def _stats(vals):
    v = np.abs(np.array([x for x in vals if x is not None], float))
    return (f"{np.median(v):.1e}", f"{v.max():.1e}", int(np.sum(v > 1e-3))) if v.size else ("-", "-", 0)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=40, help="problems per family")
    p.add_argument("--seed", type=int, default=5)
    p.add_argument("--segments", type=int, default=400)
    p.add_argument("--out", default=RESULTS)
    args = p.parse_args(argv)
    t0 = time.time()
    rows = {}
    if os.path.exists(REPRO):
        d = json.load(open(REPRO))
        spec = max(d["wide_rows"], key=lambda r: r["rel_error"] or 0.0)["spec"]
        rows["reproducer (oracle_truth seed 20261222)"] = [one(spec, args.segments)]
    rng = np.random.default_rng(args.seed)
    for name, draw in FAMILIES:
        rows[name] = [r for r in (one(draw(rng), args.segments) for _ in range(args.n)) if r is not None]
        print(name, len(rows[name]), flush=True)
    wall = time.time() - t0
    lines = ["# Nodes at zero-inertia points", "", f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             __doc__.split("\n\n")[1].replace("\n", " "), "",
             f"|error| = |t_f({args.segments}) / t_f(3200, plain) - 1|.", "",
             "| family | problems | with a zero-inertia point | zero-inertia points per problem | ref agreement (worst) "
             "| plain: median | plain: worst | plain: above 1e-3 | zero-inertia nodes: median | worst | above 1e-3 |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, rs in rows.items():
        pm, pw, pa = _stats([r["plain"] for r in rs])
        zm, zw, za = _stats([r["zero_inertia_nodes"] for r in rs])
        lines.append(f"| {name} | {len(rs)} | {sum(1 for r in rs if r['zero_inertia_points'])} | "
                     f"{np.mean([len(r['zero_inertia_points']) for r in rs]):.2f} | "
                     f"{max(abs(r['ref_agreement']) for r in rs):.1e} | {pm} | {pw} | {pa} | {zm} | {zw} | {za} |")
    worst = [(name, r) for name, rs in rows.items() for r in rs
             if r["zero_inertia_nodes"] is not None and r["plain"] is not None
             and abs(r["zero_inertia_nodes"]) > max(3.0 * abs(r["plain"]), 3e-4)]
    lines += ["", f"Where the zero-inertia nodes make the time worse (3x and above 3e-4): {len(worst)} problems."]
    for name, r in worst:
        c = r.get("largest_speed_change", {})
        lines.append(f"- {name}: plain {r['plain']:+.1e}, zero-inertia nodes {r['zero_inertia_nodes']:+.1e}; "
                     f"at s = {c.get('s', float('nan')):.5f} (zero-inertia point {c.get('nearest_zero_inertia_point', float('nan')):.5f}) "
                     f"the speed {c.get('plain_sd', float('nan')):.3f} -> {c.get('zero_inertia_sd', float('nan')):.3f}")
    lines += ["", f"Wall time: {wall:.0f} s."]
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "zero_inertia.json"),
                      {"command": command(), "machine": machine(), "segments": args.segments, "rows": rows})
    write_text_atomic(os.path.join(args.out, "zero_inertia.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
