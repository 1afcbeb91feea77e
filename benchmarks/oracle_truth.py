"""Is the oracle exact beyond the chapter?  ftsolver against toppra on random problems.

Problems: ``--n`` random draws of :mod:`ftsolver.problems` (2R lines and arcs anywhere in
the annulus, both elbows, random masses, lengths and asymmetric torque limits; one in
five the polar RP of Exercise 13 on a random line, one in five Exercise 14's RRR arm on a random
line in space), plus the four reproducers of the
issue where version 0.1 was 0.2-2.5 % slow.  For each: ftsolver at ``--segments``
segments (default 400) and toppra's converged time (its fastest configuration, first-
order interpolation scheme at 1000 and 2000 gridpoints, Richardson-extrapolated).  Both
see the same exact path geometry and the same limits.  The error is
``t_ftsolver / t_toppra - 1``: positive = ftsolver slower.

Then every feasible random problem once more from a moving start (a start path speed drawn up
to 1.3 x its optimum's peak, toppra with ``sd_start``; ``--no-moving`` skips it).  And ``--wide``
2R problems over far wider ranges (:func:`ftsolver.problems.random_two_link_wide`: tiny to heavy
masses, no or strong gravity, short moves, long arcs, closer to the singular poses), the same
way, reported apart.

    .venv/bin/python -m benchmarks oracle_truth [--n 300] [--wide 100] [--segments 400] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from benchmarks._common import RESULTS, command, machine

from ftsolver import TwoLinkArm, solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.problems import (build, random_articulated, random_polar, random_two_link,
                               random_two_link_wide)
from ftsolver.toppra_ref import converged_time, geometry_path

REPRODUCERS = [((-0.965, -0.281), (0.6, -0.197), "down", ((-106, 128), (-35, 77))),
               ((-0.847, 0.967), (1.175, -1.188), "up", ((-102, 85), (-36, 93))),
               ((-0.36, -1.437), (0.173, 0.397), "up", ((-127, 146), (-55, 76))),
               ((1.5, 0.5), (0.0, 0.5), "down", ((-100, 100), (-80, 80)))]


def problems(n, seed, segments, wide=0):
    for a, b, elbow, lim in REPRODUCERS:
        arm = TwoLinkArm(torque_limits=lim)
        yield {"system": "two_link (issue reproducer)", "path": {"kind": "line", "start": a, "end": b}}, \
            arm, arm.line(a, b, elbow, segments)
    rng = np.random.default_rng(seed)
    for k in range(n):
        spec = random_polar(rng) if k % 5 == 4 else random_articulated(rng) if k % 5 == 2 else random_two_link(rng)
        yield (spec, *build(spec, segments))
    wrng = np.random.default_rng([seed, 2])
    for _ in range(wide):
        spec = {**random_two_link_wide(wrng), "family": "wide"}
        yield (spec, *build(spec, segments))


def _checked(r):
    """The error against the best reference computed: toppra at 4000/8000 where rechecked."""
    return r.get("rel_error_4000_8000", r["rel_error"])


def _within_rechecked(rs) -> int:
    """How many of the compared results are within 1e-3 of their best reference."""
    return sum(1 for r in rs if r["rel_error"] is not None and abs(_checked(r)) < 1e-3)


def _recheck(r, segments):
    """``r`` against toppra at 4000/8000 gridpoints (from its start speed): fills
    ``toppra_4000_8000`` and ``rel_error_4000_8000``; returns ``(system, path)``."""
    system, path = build(r["spec"], segments)
    fine = converged_time(system, geometry_path(path.geometry, system.n_dof), (4000, 8000),
                          sd_start=r.get("start_speed", 0.0))
    r["toppra_4000_8000"] = fine
    r["rel_error_4000_8000"] = r["ftsolver"] / fine - 1.0
    return system, path


def _family_summary(rows, moving):
    """Counts and errors of one family of problems (and of its moving starts)."""
    def one(rs):
        e = np.array([r["rel_error"] for r in rs if r["rel_error"] is not None])
        return {"problems": len(rs), "compared": int(e.size),
                "both_infeasible": sum(1 for r in rs if not r["success"] and r["toppra"] is None),
                "disagree_on_feasibility": sum(1 for r in rs if r["success"] != (r["toppra"] is not None)),
                "within_1e-3": int(np.sum(np.abs(e) < 1e-3)),
                "within_1e-3_rechecked": _within_rechecked(rs),
                "median_abs": float(np.median(np.abs(e))) if e.size else None,
                "worst": float(e[np.argmax(np.abs(e))]) if e.size else None}
    out = one(rows)
    if moving:
        out["moving"] = one(moving)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--segments", type=int, default=400)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--wide", type=int, default=100,
                    help="problems of ftsolver.problems.random_two_link_wide (far wider ranges), reported apart")
    ap.add_argument("--out", default=RESULTS)
    ap.add_argument("--no-moving", dest="moving", action="store_false",
                    help="skip the moving-start solve of every problem")
    args = ap.parse_args(argv)
    rows, moving = [], []
    mrng = np.random.default_rng([args.seed, 1])
    t0 = time.time()
    for k, (spec, system, path) in enumerate(problems(args.n, args.seed, args.segments, args.wide)):
        t1 = time.perf_counter()
        res = solve(system, path)
        dt = time.perf_counter() - t1
        ref = converged_time(system, geometry_path(path.geometry, system.n_dof))
        err = res.t_f / ref - 1.0 if res.success and np.isfinite(ref) else None
        rows.append({"spec": spec, "ftsolver": res.t_f if res.success else None, "toppra": ref
                     if np.isfinite(ref) else None, "rel_error": err, "success": res.success,
                     "message": res.message, "switches": len(res.switches), "solve_ms": 1e3 * dt,
                     "max_violation": None if res.verification is None else res.verification.max_violation})
        if args.moving and k >= len(REPRODUCERS) and res.success:
            # from a moving start: a start speed drawn up to 1.3 x the rest-to-rest peak path speed
            # (where ftsolver says "too fast to stop", toppra must find no motion either)
            v0 = float(mrng.uniform(0.1, 1.3) * np.max(res.sd))
            mres = solve(system, path, start_speed=v0)
            tpath = geometry_path(path.geometry, system.n_dof)
            mref = converged_time(system, tpath, sd_start=v0)
            moving.append({"spec": spec, "start_speed": v0, "ftsolver": mres.t_f if mres.success else None,
                           "toppra": mref if np.isfinite(mref) else None, "success": mres.success,
                           "message": mres.message,
                           "rel_error": mres.t_f / mref - 1.0 if mres.success and np.isfinite(mref) else None})
        if (k + 1) % 50 == 0:
            print(f"{k + 1} problems, {time.time() - t0:.0f} s", flush=True)
    # where ftsolver is below toppra's extrapolation, refine toppra (4000 and 8000 gridpoints):
    # the extrapolation from 1000/2000 keeps a second-order remainder of that size
    for r in rows:
        if r["rel_error"] is not None and r["rel_error"] < -1e-5:
            _recheck(r, args.segments)
    # where ftsolver is more than 1e-3 above it (outside the target), check the reference before
    # reporting: toppra at 4000/8000 gridpoints (on wide problems 1000 gridpoints can be short of
    # toppra's first-order regime, and the extrapolation then lands low), and ftsolver at 4x segments
    slow = [r for r in rows + moving if r["rel_error"] is not None and r["rel_error"] > 1e-3]
    for r in slow:
        _recheck(r, args.segments)
        system4, path4 = build(r["spec"], 4 * args.segments)
        res4 = solve(system4, path4, start_speed=r.get("start_speed", 0.0))
        r["rel_error_4x_segments"] = res4.t_f / r["toppra_4000_8000"] - 1.0 if res4.success else None
    wide_rows = [r for r in rows if r["spec"].get("family") == "wide"]
    wide_moving = [r for r in moving if r["spec"].get("family") == "wide"]
    rows = [r for r in rows if r["spec"].get("family") != "wide"]
    moving = [r for r in moving if r["spec"].get("family") != "wide"]
    errs = np.array([r["rel_error"] for r in rows if r["rel_error"] is not None])
    both_infeasible = sum(1 for r in rows if not r["success"] and r["toppra"] is None)
    disagree = [r for r in rows if r["success"] != (r["toppra"] is not None)]
    a = np.abs(errs)
    bins = [(0, 1e-6), (1e-6, 1e-5), (1e-5, 1e-4), (1e-4, 1e-3), (1e-3, np.inf)]
    hist = [{"from": lo, "to": hi, "count": int(np.sum((a >= lo) & (a < hi)))} for lo, hi in bins]
    summary = {"problems": len(rows), "compared": int(errs.size), "both_infeasible": both_infeasible,
               "disagree_on_feasibility": len(disagree), "worst": float(errs[np.argmax(a)]),
               "median_abs": float(np.median(a)), "max_abs": float(a.max()),
               "ftsolver_faster_than_toppra_by_more_than_1e-5": int(np.sum(errs < -1e-5)),
               "within_1e-3": int(np.sum(a < 1e-3)), "histogram_abs": hist,
               "within_1e-3_rechecked": _within_rechecked(rows),
               "segments": args.segments, "median_solve_ms": float(np.median([r["solve_ms"] for r in rows])),
               "wall_s": time.time() - t0}
    if moving:
        summary["moving"] = _family_summary(moving, [])
    if wide_rows:
        summary["wide"] = _family_summary(wide_rows, wide_moving)
    out = {"command": command(), "machine": machine(), "summary": summary, "rows": rows, "moving": moving,
           "wide_rows": wide_rows, "wide_moving": wide_moving}
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "oracle_truth.json"), out)
    s = summary
    lines = [
        "# Oracle truth: ftsolver against toppra on random problems", "",
        f"Command: `{command()}`  ", f"Machine: {machine()}", "",
        f"{s['problems']} problems ({len(REPRODUCERS)} issue reproducers, the rest drawn by "
        "`ftsolver.problems`: 2R lines and arcs anywhere in the annulus, both elbows, random masses, "
        "lengths and asymmetric limits; one in five the polar RP, one in five the RRR arm of Exercise 14 "
        "on a random line in space).  ftsolver at "
        f"{s['segments']} segments; toppra's fastest configuration at 1000 and 2000 gridpoints, "
        "Richardson-extrapolated (its scheme is first order).  Error = t_ftsolver / t_toppra - 1 "
        "(positive: ftsolver slower).  `rechecked`: against toppra at 4000/8000 gridpoints where the "
        "error against 1000/2000 was above 1e-3 or below -1e-5 (the rows at the end).", "",
        "| problems | compared | both infeasible | disagree on feasibility | within 1e-3 | rechecked: within 1e-3 | median abs error | worst error | median solve |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        f"| {s['problems']} | {s['compared']} | {s['both_infeasible']} | {s['disagree_on_feasibility']} | "
        f"{s['within_1e-3']} | {s['within_1e-3_rechecked']} | {s['median_abs']:.1e} | {s['worst']:+.1e} | {s['median_solve_ms']:.1f} ms |", "",
        "Distribution of |error|:", "", "| from | to | problems |", "|---:|---:|---:|",
        *[f"| {h['from']:.0e} | {h['to']:.0e} | {h['count']} |" for h in hist], "",
        f"ftsolver faster than toppra's extrapolation by more than 1e-5: "
        f"{s['ftsolver_faster_than_toppra_by_more_than_1e-5']} problems; toppra refined to 4000 and 8000 "
        "gridpoints there gives: " + (", ".join(f"{r['rel_error']:+.1e} -> {r['rel_error_4000_8000']:+.1e}"
                                               for r in rows if "rel_error_4000_8000" in r and r["rel_error"] < -1e-5)
                                     or "-") +
        " (the extrapolation from 1000/2000 keeps a remainder of that order).  Where ftsolver stays "
        "faster, its certificate plays its motion at 5 points per segment through the inverse dynamics: "
        "largest bound violation " + (", ".join(f"{r['max_violation']:.1e}" for r in rows if "rel_error_4000_8000" in r
                                                and r["rel_error_4000_8000"] < -1e-5 and r["max_violation"] is not None)
                                      or "-") +
        " of a range (the tolerance of its certificate is 1e-6), so that motion keeps the limits and toppra's estimate is the high one.", "",
        "The issue's reproducers (0.1 was 0.2-2.5 % slow):", "",
        "| start -> end | ftsolver | toppra | error |", "|---|---:|---:|---:|",
        *[f"| {r['spec']['path']['start']} -> {r['spec']['path']['end']} | {r['ftsolver']:.6f} | "
          f"{r['toppra']:.6f} | {r['rel_error']:+.1e} |" for r in rows[:len(REPRODUCERS)]],
    ]
    if moving:
        m = summary["moving"]
        lines += ["", "From a moving start (every feasible random problem again, the start path speed drawn "
                  "uniformly in 0.1-1.3 x its rest-to-rest optimum's peak; toppra with `sd_start`; \"both "
                  "infeasible\": too fast to stop for both):", "",
                  "| problems | compared | both infeasible | disagree on feasibility | within 1e-3 | rechecked: within 1e-3 "
                  "| median abs error | worst error |",
                  "|---:|---:|---:|---:|---:|---:|---:|---:|",
                  f"| {m['problems']} | {m['compared']} | {m['both_infeasible']} | {m['disagree_on_feasibility']} | "
                  f"{m['within_1e-3']} | {m['within_1e-3_rechecked']} | " + (f"{m['median_abs']:.1e} | {m['worst']:+.1e} |" if m["compared"] else "- | - |")]
        bad = [r for r in moving if r["success"] != (r["toppra"] is not None)]
        if bad:
            lines += ["", "Moving-start disagreements on feasibility:", ""] + [
                f"- {r['spec']} from {r['start_speed']:.4g}: ftsolver {'ok' if r['success'] else r['message']}, "
                f"toppra {r['toppra']}" for r in bad]
    if wide_rows:
        w = summary["wide"]
        lines += ["", f"Wider ranges ({w['problems']} 2R problems of `ftsolver.problems.random_two_link_wide`: "
                  "masses 0.05-20 kg, lengths 0.2-3 m, gravity 0-20 m/s^2, limits 0.1-60 times the arm's "
                  "weight-times-reach, three in ten lines short (1e-3 to 1e-1 of the reach), arcs over up to 6 rad, "
                  "within 2-10 % of the reach of the singular poses; the same comparison, and from a moving start):",
                  "", "| start | problems | compared | both infeasible | disagree on feasibility | within 1e-3 | "
                  "rechecked: within 1e-3 | median abs error | worst error |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for name, f in (("rest", w), ("moving", w.get("moving"))):
            if f:
                lines.append(f"| {name} | {f['problems']} | {f['compared']} | {f['both_infeasible']} | "
                             f"{f['disagree_on_feasibility']} | {f['within_1e-3']} | {f['within_1e-3_rechecked']} | "
                             + (f"{f['median_abs']:.1e} | {f['worst']:+.1e} |" if f["compared"] else "- | - |"))
        bad = [r for r in wide_rows + wide_moving if r["success"] != (r["toppra"] is not None)]
        lines += [f"- disagreement: {r['spec']}: ftsolver {'ok' if r['success'] else r['message']}, "
                  f"toppra {r['toppra']}" for r in bad]
    if slow:
        lines += ["", f"More than 1e-3 above toppra's 1000/2000 extrapolation: {len(slow)} of all the comparisons "
                  "above, checked again against toppra at 4000 and 8000 gridpoints (Richardson), with ftsolver "
                  f"also at {4 * args.segments} segments:", "",
                  "| family | start | error (1000/2000) | error (4000/8000) | "
                  f"ftsolver at {4 * args.segments} segments (4000/8000) |", "|---|---|---:|---:|---:|"]
        lines += [f"| {r['spec'].get('family', 'random')} {r['spec']['system']} {r['spec']['path'].get('kind', 'line')} | "
                  f"{'moving' if 'start_speed' in r else 'rest'} | {r['rel_error']:+.1e} | "
                  f"{r['rel_error_4000_8000']:+.1e} | "
                  + (f"{r['rel_error_4x_segments']:+.1e} |" if r["rel_error_4x_segments"] is not None else "failed |")
                  for r in slow]
    if disagree:
        lines += ["", "Disagreements on feasibility:", ""] + [
            f"- {r['spec']}: ftsolver {'ok' if r['success'] else r['message']}, toppra {r['toppra']}"
            for r in disagree]
    write_text_atomic(os.path.join(args.out, "oracle_truth.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
