"""Halving the segments whose bound the passes tightened by more than ``BULGE_REFINE``.

Where the forces bulge past a bound between the collocation points, the passes tighten that
segment's bound by twice the bulge and run again.  That keeps the time second-order accurate
while the bulge is O(h^2); next to a zero-inertia point it is not.  On the one problem of the
seed-20261222 draw of ``oracle_truth.py`` outside 1e-3, a wide 2R arc, the last segment's bound
was held 8.8 % of its range low.  Since this change, ``solve`` halves every segment tightened
by more than ``ftsolver.solver.BULGE_REFINE`` (1e-3 of the range) and solves again, up to 6 rounds.

For every problem ftsolver's time at 200 and 400 segments with the halving off
(``halve_bulges=False``, the solver before) and on (the default), against ftsolver's own converged
time (3200 segments, halving on; ``ref agreement``: the same with it off).  Also: how many
problems get nodes, how many, and the solve time with and without (best of 3, same process,
interleaved).  toppra is not the reference: on the wide problems its first-order scheme is
still 2e-3 off at 4000 gridpoints.  The reproducer is also compared with toppra at
4000/8000 gridpoints (Richardson).

    .venv/bin/python -m benchmarks bulge_refine [--n 200] [--seed 5]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np

from benchmarks._common import RESULTS, command, machine
from benchmarks.zero_inertia import FAMILIES, REPRO

from ftsolver import solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.problems import build

NS = (200, 400)
COARSE = (5, 10, 20, 50, 100, 200)


def coarse_line(repeat: int = 50):
    """The 2R line Y = 1.5 of Example 385 (``solver_speed.py``'s) on coarse grids: nodes added,
    the error against 6400 segments, and the best of ``repeat`` interleaved warm solves with the
    halving off and on."""
    from ftsolver import TwoLinkArm

    arm, a, b = TwoLinkArm(), (1.0, 1.5), (-1.0, 1.5)
    t_ref = solve(arm, arm.line(a, b, "up", 6400)).t_f
    out = []
    for n in COARSE:
        solve(arm, arm.line(a, b, "up", n))
        best, res = {True: math.inf, False: math.inf}, {}
        for _ in range(repeat):
            for on in (False, True):
                t0 = time.perf_counter()
                res[on] = solve(arm, arm.line(a, b, "up", n), halve_bulges=on)
                best[on] = min(best[on], time.perf_counter() - t0)
        out.append({"segments": n, "nodes_added": len(res[True].s) - n - 1, "error_off": res[False].t_f / t_ref - 1.0,
                    "error_on": res[True].t_f / t_ref - 1.0, "ms_off": 1e3 * best[False], "ms_on": 1e3 * best[True]})
    return t_ref, out


def _solve(system, path, on: bool):
    t0 = time.perf_counter()
    r = solve(system, path, halve_bulges=on)
    return r, time.perf_counter() - t0


def one(spec):
    system, ref_path = build(spec, 3200)
    ref, _ = _solve(system, ref_path, True)
    ref_off, _ = _solve(system, ref_path, False)
    if not (ref.success and ref_off.success):
        return None
    row = {"spec": spec, "t_ref": ref.t_f, "ref_agreement": ref_off.t_f / ref.t_f - 1.0}
    for n in NS:
        system, path = build(spec, n)
        best = {True: math.inf, False: math.inf}
        res = {}
        for _ in range(3):
            for on in (False, True):
                r, dt = _solve(system, path, on)
                best[on] = min(best[on], dt)
                res[on] = r
        row[str(n)] = {
            "off": res[False].t_f / ref.t_f - 1.0 if res[False].success else None,
            "on": res[True].t_f / ref.t_f - 1.0 if res[True].success else None,
            "nodes_added": 0 if res[True].node_index is None else len(res[True].s) - len(path.s),
            "ms_off": 1e3 * best[False], "ms_on": 1e3 * best[True]}
    return row


def _abs(vals):
    return np.abs(np.array([v for v in vals if v is not None], float))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=200, help="problems per family")
    p.add_argument("--seed", type=int, default=5)
    p.add_argument("--out", default=RESULTS)
    args = p.parse_args(argv)
    t0 = time.time()
    rows = {}
    toppra_line = None
    if os.path.exists(REPRO):
        d = json.load(open(REPRO))
        spec = max(d["wide_rows"], key=lambda r: r["rel_error"] or 0.0)["spec"]
        rows["reproducer (oracle_truth seed 20261222)"] = [one(spec)]
        try:
            from ftsolver.toppra_ref import converged_time, geometry_path

            system, path = build(spec, 400)
            t_top = converged_time(system, geometry_path(path.geometry, 2), gridpoints=(4000, 8000))
            off, _ = _solve(system, path, False)
            on, _ = _solve(system, path, True)
            toppra_line = (f"The reproducer against toppra at 4000/8000 gridpoints ({t_top:.6f} s), 400 segments: "
                           f"halving off {off.t_f / t_top - 1:+.1e}, on {on.t_f / t_top - 1:+.1e}.")
        except ImportError:  # pragma: no cover - toppra is a bench extra
            toppra_line = "toppra not installed: no toppra comparison."
    rng = np.random.default_rng(args.seed)
    for name, draw in FAMILIES:
        rows[name] = [r for r in (one(draw(rng)) for _ in range(args.n)) if r is not None]
        print(name, len(rows[name]), flush=True)
    t_line, coarse = coarse_line()
    wall = time.time() - t0
    lines = ["# Halving the segments where a bound bulged (`BULGE_REFINE`)", "", f"Command: `{command()}`  ",
             f"Machine: {machine()}", "", " ".join(__doc__.split("\n\n")[1:3]).replace("\n", " "), "",
             "|error| = |t_f(N) / t_f(3200, halving on) - 1|; time: the median over the family of the best of 3 "
             "solves.", "",
             "| family | N | problems | ref agreement (worst) | off: median | off: worst | off: above 1e-3 "
             "| on: median | on: worst | on: above 1e-3 | problems with nodes added | nodes added (mean, max) "
             "| time off [ms] | time on [ms] |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, rs in rows.items():
        for n in NS:
            off, on = _abs([r[str(n)]["off"] for r in rs]), _abs([r[str(n)]["on"] for r in rs])
            added = [r[str(n)]["nodes_added"] for r in rs]
            lines.append(
                f"| {name} | {n} | {len(rs)} | {max(abs(r['ref_agreement']) for r in rs):.1e} | "
                f"{np.median(off):.1e} | {off.max():.1e} | {int(np.sum(off > 1e-3))} | "
                f"{np.median(on):.1e} | {on.max():.1e} | {int(np.sum(on > 1e-3))} | "
                f"{sum(1 for a in added if a)} | {np.mean(added):.2f}, {max(added)} | "
                f"{np.median([r[str(n)]['ms_off'] for r in rs]):.2f} | {np.median([r[str(n)]['ms_on'] for r in rs]):.2f} |")
    worse = [(name, n, r[str(n)]) for name, rs in rows.items() for r in rs for n in NS
             if r[str(n)]["on"] is not None and r[str(n)]["off"] is not None
             and abs(r[str(n)]["on"]) > max(2.0 * abs(r[str(n)]["off"]), 1e-4)]
    lines += ["", f"Where the halving makes the time worse (2x and above 1e-4): {len(worse)}."]
    lines += [f"- {name}, {n} segments: off {c['off']:+.1e}, on {c['on']:+.1e} ({c['nodes_added']} nodes)"
              for name, n, c in worse]
    if toppra_line:
        lines += ["", toppra_line]
    lines += ["", f"Coarse grids, the 2R line Y = 1.5 (Example 385; error against 6400 segments, {t_line:.9f} s; "
              "best of 50 interleaved warm solves):", "",
              "| segments | nodes added | error off | error on | time off [ms] | time on [ms] |",
              "|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {c['segments']} | {c['nodes_added']} | {c['error_off']:+.2e} | {c['error_on']:+.2e} | "
              f"{c['ms_off']:.3f} | {c['ms_on']:.3f} |" for c in coarse]
    lines += ["", f"Wall time: {wall:.0f} s."]
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "bulge_refine.json"),
                      {"command": command(), "machine": machine(), "rows": rows, "coarse_line": coarse})
    write_text_atomic(os.path.join(args.out, "bulge_refine.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
