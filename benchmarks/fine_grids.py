"""Fine grids: does ftsolver converge as the segments grow far past what anyone needs?

A reference solve is the first use of a fine grid (``oracle_truth.py`` checks at 4x the
segments, ``bulge_refine.py`` and ``node_grading.py`` against 3200-6400), so it has to stay
exact there.  Three families, every solve with its certificate: the sliding mass against its
closed form (bang-bang with one switch), 10^3 to 10^6 segments; Example 385's and 386's 2R
lines against their own 3200-segment time, 10^3 to 10^5; random problems of
``ftsolver.problems`` (2R lines and arcs, the polar RP, the RRR arm) at 1600 to 102400
segments, the change from one grid to the next four times finer, which a second-order scheme
shrinks 16-fold until rounding.  (Before the forward pass took the least violating ``kappa``
where rounding leaves none, the mass was 1.5e-4 slow at 10^5 segments and reported infeasible at
3 10^5 and 10^6, and Example 385's line failed its certificate at 10^5.)

    .venv/bin/python -m benchmarks fine_grids [--random 8] [--seed 11]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from benchmarks._common import RESULTS, command, machine, mass_closed_form

from ftsolver import SlidingMass, TwoLinkArm, solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.problems import build, random_articulated, random_polar, random_two_link


def _timed(fn):
    t0 = time.perf_counter()
    r = fn()
    return r, time.perf_counter() - t0


def _entry(r, wall, ref):
    return {"success": bool(r.success), "t_f": float(r.t_f), "rel_error": float(r.t_f / ref - 1.0) if r.success else None,
            "max_violation": float(r.verification.max_violation) if r.verification is not None else None,
            "nodes_added": int(r.segments - (r.node_index.size - 1)) if r.node_index is not None else 0,
            "wall_s": wall, "message": r.message}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=8, help="random problems")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    t_start = time.time()
    solve(SlidingMass(), segments=50)  # compile / load the kernels once
    out = {"command": command(), "machine": machine(), "mass": {}, "arm": {}, "random": []}
    mass_N = [1000, 10000, 100000, 1000000]
    for name, m in {"mass mu=0": SlidingMass(), "mass mu=0.3": SlidingMass(mu=0.3),
                    "mass f in [-8, 10]": SlidingMass(force_limits=(-8.0, 10.0))}.items():
        ref = mass_closed_form(m)
        out["mass"][name] = {"reference": ref, "N": mass_N,
                             "runs": [_entry(*_timed(lambda N=N: solve(m, segments=N)), ref) for N in mass_N]}
        print(name, [e["rel_error"] for e in out["mass"][name]["runs"]], flush=True)
    arm = TwoLinkArm()
    arm_N = [1000, 10000, 30000, 100000]
    for name, (a, b) in {"2R Y=1.5 (Ex. 385)": ((1, 1.5), (-1, 1.5)), "2R Y=0 (Ex. 386)": ((1.9, 0), (0.5, 0))}.items():
        ref = solve(arm, arm.line(a, b, "up", 3200)).t_f
        out["arm"][name] = {"reference": ref, "N": arm_N, "runs": [
            _entry(*_timed(lambda N=N: solve(arm, arm.line(a, b, "up", N))), ref) for N in arm_N]}
        print(name, [e["rel_error"] for e in out["arm"][name]["runs"]], flush=True)
    rng = np.random.default_rng(args.seed)
    draws = (("2R", random_two_link), ("polar RP", random_polar), ("RRR", random_articulated))
    rand_N = [1600, 6400, 25600, 102400]
    for k in range(args.random):
        fam, draw = draws[k % len(draws)]
        spec = draw(rng)
        runs = []
        for N in rand_N:
            system, path = build(spec, N)
            r, wall = _timed(lambda: solve(system, path))
            runs.append(_entry(r, wall, 1.0))
        out["random"].append({"family": fam, "spec": spec, "N": rand_N, "runs": runs})
        print(fam, [e["t_f"] for e in runs], flush=True)
    out["wall_s"] = time.time() - t_start
    write_json_atomic(os.path.join(args.out, "fine_grids.json"), out)

    def err(e):
        return f"{e['rel_error']:+.1e}" if e["success"] else f"fails: {e['message'][:60]}"

    lines = ["# Fine grids: convergence far past the usual segment counts", "", f"Command: `{command()}`  ",
             f"Machine: {machine()}", "", __doc__.split("\n\n")[1].replace("\n", " "), "",
             "## The sliding mass against its closed form", "",
             "| problem | " + " | ".join(f"{N:,}" for N in mass_N) + " | largest certificate excess | wall at 10^6 [s] |",
             "|---|" + "---:|" * (len(mass_N) + 2)]
    for name, d in out["mass"].items():
        viol = max(e["max_violation"] or 0.0 for e in d["runs"])
        lines.append(f"| {name} | " + " | ".join(err(e) for e in d["runs"]) + f" | {viol:.1e} | {d['runs'][-1]['wall_s']:.1f} |")
    lines += ["", "## Example 385's and 386's lines against their own 3200-segment time", "",
              "| line | " + " | ".join(f"{N:,}" for N in arm_N) + " | largest certificate excess |",
              "|---|" + "---:|" * (len(arm_N) + 1)]
    for name, d in out["arm"].items():
        viol = max(e["max_violation"] or 0.0 for e in d["runs"])
        lines.append(f"| {name} | " + " | ".join(err(e) for e in d["runs"]) + f" | {viol:.1e} |")
    lines += ["", f"## Random problems (rng seed {args.seed})", "",
              "Change of t_f from each grid to the next, 4x finer (a second-order scheme: 16x smaller each time, "
              "until rounding); every solve certified unless the cell says otherwise.", "",
              "| problem | " + " | ".join(f"{a:,} -> {b:,}" for a, b in zip(rand_N[:-1], rand_N[1:]))
              + " | certified | largest certificate excess | nodes added at 102,400 |",
              "|---|" + "---:|" * (len(rand_N) + 2)]
    for d in out["random"]:
        rs = d["runs"]
        cells = [f"{b['t_f'] / a['t_f'] - 1.0:+.1e}" if a["success"] and b["success"] else "-" for a, b in zip(rs[:-1], rs[1:])]
        ok = sum(e["success"] for e in rs)
        viol = max(e["max_violation"] or 0.0 for e in rs)
        lines.append(f"| {d['family']} | " + " | ".join(cells) + f" | {ok} of {len(rs)} | {viol:.1e} | {rs[-1]['nodes_added']} |")
    lines += ["", f"Wall time: {out['wall_s']:.0f} s."]
    write_text_atomic(os.path.join(args.out, "fine_grids.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
