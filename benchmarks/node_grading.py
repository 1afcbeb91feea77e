"""Where to put the nodes of an arm's path: equal spacing against the graded rules, near
singular poses and away from them.

For every problem ftsolver's time at 200 and 400 segments with the nodes
- ``uniform``: equally spaced in ``s`` (the chapter's, ``grid="uniform"``);
- ``previous``: :func:`ftsolver.systems.joint_graded_s` without the curvature term,
  ``w = 1/2 + |q'| / (2 mean|q'|)`` (the rule of version 0.3);
- ``graded``: the default (``grid="graded"``), ``w = 1/3 + |q'| / (3 mean|q'|) +
  sqrt|q''| / (3 mean sqrt|q''|)``;
against ftsolver's own converged time (6400 segments, graded; its second-order convergence is
checked against 3200: the ``conv`` column).  toppra is not the reference here: within 0.1 % of
the reach of a singular pose its first-order scheme is still 1e-3 off at 8000 gridpoints.

Families (``--n`` problems each, drawn here, not by ``ftsolver.problems``):
- ``2R near singular``: 2R lines and arcs (masses 0.3-3 kg, lengths 0.3-1.7 m, limits 20-200 N m
  each side) that pass within 0.04-0.2 % of the reach of the stretched-out or the folded pose;
- ``2R general``: the same draws kept 10-20 % of the reach away from both;
- ``RRR near singular``: Exercise 14's arm on lines whose elbow comes within
  ``|sin q3|`` in [0.003, 0.03] of stretched out or folded (``previous`` not built: the rule is
  reached through ``grid`` only).

    .venv/bin/python -m benchmarks node_grading [--n 40] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from benchmarks._common import RESULTS, command, machine

from ftsolver import ArticulatedArm, Path, TwoLinkArm, solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.systems import joint_graded_s

RULES = ("uniform", "previous", "graded")
NS = (200, 400)


class _Curve:
    """A line or arc of the plane with its derivatives, and the 2R geometry along it
    (public API only: ``TwoLinkArm.cartesian_geometry``)."""

    def __init__(self, arm, elbow, kind, *p):
        self.arm, self.elbow, self.kind, self.p = arm, elbow, kind, p

    def xy(self, s):
        s = np.asarray(s, float)
        if self.kind == "line":
            a, b = self.p
            return a + (b - a) * s[:, None], np.broadcast_to(b - a, (s.size, 2)), np.zeros((s.size, 2))
        c, r, a0, a1 = self.p
        ang, d = a0 + (a1 - a0) * s, a1 - a0
        u = np.stack([np.cos(ang), np.sin(ang)], -1)
        return c + r * u, r * d * np.stack([-u[:, 1], u[:, 0]], -1), -r * d * d * u

    def __call__(self, s, q_near=None):
        return self.arm.cartesian_geometry(*self.xy(s), self.elbow, q_near)

    def public(self, N, grid):
        if self.kind == "line":
            return self.arm.line(*self.p, self.elbow, N, grid=grid)
        return self.arm.arc(*self.p, self.elbow, N, grid=grid)

    def previous(self, N):
        """The nodes of the rule without the curvature term; between them the exact geometry
        (theta's branch from the nodes)."""
        s = np.linspace(0.0, 1.0, N + 1)
        q0, qs, _ = self(s)
        sg = joint_graded_s(s, qs)
        q = self(sg, np.interp(sg, s, q0[:, 0])[:, None])[0]
        return Path.from_nodes(q, sg, geometry=lambda t: self(t, np.interp(t, sg, q[:, 0])[:, None]))


def draw_2r(rng, near):
    while True:
        m1, m2 = rng.uniform(0.3, 3.0, 2)
        l1, l2 = rng.uniform(0.3, 1.7, 2)
        lim = tuple((-rng.uniform(20, 200), rng.uniform(20, 200)) for _ in range(2))
        elbow = "up" if rng.random() < 0.5 else "down"
        R, rin = l1 + l2, abs(l1 - l2)
        arm = TwoLinkArm(m1=m1, m2=m2, l1=l1, l2=l2, torque_limits=lim)
        if rng.random() < 0.5:
            a, b = rng.uniform(-R, R, (2, 2))
            c = _Curve(arm, elbow, "line", a, b)
        else:
            ctr = rng.uniform(-0.5 * R, 0.5 * R, 2)
            a0 = rng.uniform(-math.pi, math.pi)
            c = _Curve(arm, elbow, "arc", ctr, rng.uniform(0.05, 0.9) * R, a0,
                       a0 + rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 4.0))
        xy = c.xy(np.linspace(0.0, 1.0, 801))[0]
        r = np.hypot(*xy.T)
        mg = 0.002 * rng.uniform(0.2, 1.0) if near else rng.uniform(0.1, 0.2)
        if r.max() > (1 - mg) * R or r.min() < rin + mg * R or np.linalg.norm(xy[-1] - xy[0]) < 0.05 * R:
            continue
        if near and not (r.max() > (1 - 3 * mg) * R or r.min() < rin + 3 * mg * R):
            continue
        try:
            c.public(400, "uniform")
        except ValueError:
            continue
        return c, {"m1": m1, "m2": m2, "l1": l1, "l2": l2, "torque_limits": lim, "elbow": elbow,
                   "kind": c.kind, "params": [np.asarray(v).tolist() for v in c.p]}


class _RRRLine:
    def __init__(self, arm, a, b, elbow):
        self.arm, self.a, self.b, self.elbow, self.kind = arm, a, b, elbow, "line"

    def public(self, N, grid):
        return self.arm.line(self.a, self.b, self.elbow, N, grid=grid)


def draw_rrr(rng):
    while True:
        l2, l3 = rng.uniform(0.6, 1.4, 2)
        lim = tuple((-rng.uniform(lo, hi), rng.uniform(lo, hi)) for lo, hi in ((150, 400), (250, 600), (100, 300)))
        arm = ArticulatedArm(l2=l2, l3=l3, m2=rng.uniform(4, 16), m3=rng.uniform(4, 16), torque_limits=lim)
        elbow = "up" if rng.random() < 0.5 else "down"
        R = l2 + l3
        a, b = rng.uniform(-R, R, (2, 3)) + np.array([0.0, 0.0, 1.0])
        if np.linalg.norm(b - a) < 0.2 * R:
            continue
        try:
            p = arm.line(a, b, elbow, 400, grid="uniform")
        except ValueError:
            continue
        sn = np.abs(np.sin(p.nodes[:, 2])).min()
        if not 0.003 <= sn <= 0.03 or np.linalg.norm(arm.forward_kinematics(p.nodes)[:, :2], axis=1).min() < 0.3:
            continue
        return _RRRLine(arm, a, b, elbow), {"l2": l2, "l3": l3, "torque_limits": lim, "elbow": elbow,
                                             "start": a.tolist(), "end": b.tolist(), "min_sin_q3": float(sn)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="problems per family")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    t0 = time.time()
    families = {"2R near singular": lambda r: draw_2r(r, True), "2R general": lambda r: draw_2r(r, False),
                "RRR near singular": draw_rrr}
    rows = []
    for fi, (fam, draw) in enumerate(families.items()):
        rng = np.random.default_rng([args.seed, fi])
        k = 0
        while k < args.n:
            c, spec = draw(rng)
            r64, r32 = solve(c.arm, c.public(6400, "graded")), solve(c.arm, c.public(3200, "graded"))
            if not (r64.success and r32.success):
                continue  # infeasible: nothing to converge to
            k += 1
            row = {"family": fam, "spec": spec, "reference": r64.t_f, "conv": r32.t_f / r64.t_f - 1.0}
            for N in NS:
                for rule in RULES:
                    if rule == "previous" and not isinstance(c, _Curve):
                        continue
                    res = solve(c.arm, c.previous(N) if rule == "previous" else c.public(N, rule))
                    row[f"{rule}_{N}"] = res.t_f / r64.t_f - 1.0 if res.success else None
            rows.append(row)
        print(f"{fam}: {k} problems, {time.time() - t0:.0f} s", flush=True)

    def stats(fam, key):
        e = [r[key] for r in rows if r["family"] == fam and key in r]
        bad = sum(v is None for v in e)
        a = np.abs([v for v in e if v is not None])
        if not a.size:
            return None
        return {"n": len(e), "failed": bad, "median": float(np.median(a)), "p90": float(np.quantile(a, 0.9)),
                "worst": float(a.max()), "above_1e-3": int(np.sum(a > 1e-3))}

    summary = {fam: {f"{rule}_{N}": stats(fam, f"{rule}_{N}") for N in NS for rule in RULES} for fam in families}
    conv = float(np.max(np.abs([r["conv"] for r in rows])))
    out = {"command": command(), "machine": machine(), "summary": summary, "max_conv": conv, "rows": rows,
           "wall_s": time.time() - t0}
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "node_grading.json"), out)
    lines = ["# Node grading: where the arm's path nodes go", "", f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             "|error| = |t_f(N) / t_f(6400, graded) - 1| of ftsolver's own converged time (the 3200-segment time is "
             f"within {conv:.1e} of it on every problem).  `uniform`: equal spacing in s (the chapter's); `previous`: "
             "w = 1/2 + |q'| / (2 mean|q'|) (version 0.3); `graded`: the default, w = 1/3 + |q'| / (3 mean|q'|) + "
             "sqrt|q''| / (3 mean sqrt|q''|).  Near singular: the path comes within 0.04-0.2 % of the reach of the "
             "stretched-out or folded pose (2R), |sin q3| down to 0.003-0.03 (RRR).", "",
             "| family | N | nodes | problems | median | 90 % | worst | above 1e-3 |", "|---|---:|---|---:|---:|---:|---:|---:|"]
    for fam in families:
        for N in NS:
            for rule in RULES:
                s = summary[fam][f"{rule}_{N}"]
                if s is None:
                    continue
                lines.append(f"| {fam} | {N} | {rule} | {s['n']}{' (' + str(s['failed']) + ' failed)' if s['failed'] else ''} | "
                             f"{s['median']:.1e} | {s['p90']:.1e} | {s['worst']:.1e} | {s['above_1e-3']} |")
    lines += ["", f"Wall time: {time.time() - t0:.0f} s."]
    write_text_atomic(os.path.join(args.out, "node_grading.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
