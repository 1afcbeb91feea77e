"""Speed and accuracy of ftsolver side by side with toppra's fastest configuration.

Same problem for both: the 2R arm of Example 385 (m1 = m2 = 1 kg, l1 = l2 = 1 m,
|P|, |Q| <= 100 N m) on the line Y = 1.5 from X = 1 to X = -1, elbow up, rest to rest,
the same exact path geometry.  toppra in its fastest configuration: constraint
parameters for all gridpoints at once in numpy (a ``LinearConstraint`` subclass,
:func:`ftsolver.toppra_ref.fast_torque_constraint`), seidel solver, interpolation scheme,
N+1 gridpoints.  ftsolver with N segments.  Timed: everything from the problem to the
optimal time (ftsolver: the path by IK + solve + its certificate; toppra: path, constraint,
instance, parameterization), best of ``--repeat`` runs, interleaved one by one (each run
after the other solver's, whose work leaves the caches cold) and in alternating blocks of
``BLOCK`` runs (each after its own, as in a loop of solves).  Accuracy: relative
error of t_f against the converged value (toppra at 10000 and 20000 gridpoints,
Richardson; beyond ~40000 gridpoints toppra's estimate drifts up, by 8e-6 at 160000:
the reference is uncertain at the 2e-6 level).  Equal accuracy: the toppra gridpoints whose error matches ftsolver's at N
(toppra's error is first order: N_toppra = N_0 e_0 / e, measured there).

    .venv/bin/python -m benchmarks solver_speed [--repeat 15]
"""

from __future__ import annotations

import argparse
import os
import time

from benchmarks._common import RESULTS, command, machine

from ftsolver import TwoLinkArm, solve
from ftsolver.io import write_json_atomic, write_text_atomic
from ftsolver.toppra_ref import converged_time, geometry_path, toppra_fast_time


BLOCK = 5  # runs in a row per solver in the warm mode


def _best(fn, repeat):
    best, val = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        val = fn()
        best = min(best, time.perf_counter() - t0)
    return best, val


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    arm = TwoLinkArm()
    a, b = (1.0, 1.5), (-1.0, 1.5)
    tpath = geometry_path(arm.line(a, b, "up", 10).geometry, 2)
    ref = converged_time(arm, tpath, (10000, 20000))  # beyond ~40000 gridpoints toppra loses precision
    solve(arm, arm.line(a, b, "up", 50))  # compile / load the kernels once
    toppra_fast_time(arm, tpath, 51)

    def ft(N):
        return solve(arm, arm.line(a, b, "up", N)).t_f

    def tp(N):
        return toppra_fast_time(arm, geometry_path(arm.line(a, b, "up", 10).geometry, 2), N + 1)

    rows = []
    for N in (100, 200, 400, 1000):
        ts, tb = {}, {}
        for _ in range(args.repeat):  # interleaved: noise hits both alike
            for name, fn in (("ftsolver", ft), ("toppra", tp)):
                t, v = _best(lambda: fn(N), 1)
                old = ts.get(name, (float("inf"), v))
                ts[name] = (min(old[0], t), v)
        for _ in range(max(1, args.repeat // BLOCK)):  # in blocks: each after itself, caches warm
            for name, fn in (("ftsolver", ft), ("toppra", tp)):
                t, v = _best(lambda: fn(N), BLOCK)
                tb[name] = min(tb.get(name, float("inf")), t)
        e_ft = (ts["ftsolver"][1] - ref) / ref
        e_tp = (ts["toppra"][1] - ref) / ref
        # toppra at the gridpoints that give ftsolver's accuracy (first order: N e = const)
        N_eq = int(round(N * abs(e_tp) / max(abs(e_ft), 1e-12)))
        t_eq, v_eq = _best(lambda: tp(N_eq), max(1, args.repeat // 5)) if N_eq <= 200_000 else (None, None)
        row = {"N": N, "ftsolver_s": ts["ftsolver"][0], "toppra_s": ts["toppra"][0],
               "speedup_equal_N": ts["toppra"][0] / ts["ftsolver"][0],
               "ftsolver_block_s": tb["ftsolver"], "toppra_block_s": tb["toppra"],
               "speedup_equal_N_block": tb["toppra"] / tb["ftsolver"],
               "ftsolver_rel_error": e_ft, "toppra_rel_error": e_tp,
               "toppra_N_equal_accuracy": N_eq, "toppra_equal_accuracy_s": t_eq,
               "toppra_equal_accuracy_rel_error": None if v_eq is None else (v_eq - ref) / ref,
               "speedup_equal_accuracy": None if t_eq is None else t_eq / ts["ftsolver"][0]}
        rows.append(row)
        print(f"N={N:5d}  in blocks of {BLOCK}: ftsolver {tb['ftsolver'] * 1e3:.3f} ms, toppra "
              f"{tb['toppra'] * 1e3:.3f} ms ({row['speedup_equal_N_block']:.2f}x)")
        print(f"N={N:5d}  ftsolver {row['ftsolver_s'] * 1e3:7.2f} ms  err {e_ft:+.2e}   "
              f"toppra {row['toppra_s'] * 1e3:7.2f} ms  err {e_tp:+.2e}   equal N {row['speedup_equal_N']:.2f}x   "
              f"equal accuracy: toppra N={N_eq} {1e3 * (t_eq or float('nan')):.1f} ms "
              f"({row['speedup_equal_accuracy'] or float('nan'):.0f}x)", flush=True)
    os.makedirs(args.out, exist_ok=True)
    write_json_atomic(os.path.join(args.out, "speed.json"),
                      {"command": command(), "machine": machine(), "reference_t_f": ref, "rows": rows})
    lines = ["# ftsolver vs toppra's fastest configuration: speed and accuracy (2R arm, Example 385)", "",
             f"Command: `{command()}`  ", f"Machine: {machine()['cpu']}, {machine()['cpus']} CPUs (the ratios to toppra "
             "move with the CPU)", "",
             f"Converged t_f = {ref:.10g} s (toppra at 10000 and 20000 gridpoints, Richardson; uncertain at the "
             "2e-6 level: beyond 40000 gridpoints toppra's own estimate drifts up).  toppra: "
             "vectorized `LinearConstraint` (all gridpoints at once in numpy), seidel, interpolation scheme.  "
             f"Times include building the path (ftsolver: also its certificate).  Each solver timed two ways "
             f"in the same run: one by one, alternating with the other (best of {args.repeat}: each run follows "
             f"the other solver's, whose work leaves the caches cold), and in blocks of {BLOCK} runs, the blocks "
             f"alternating (best of {BLOCK * max(1, args.repeat // BLOCK)}: each run follows its own, as in a loop of "
             "solves).  Equal accuracy: one by one.", "",
             "| N | ftsolver [ms] | toppra [ms] | toppra / ftsolver (equal N) | in blocks: ftsolver [ms] | "
             "toppra [ms] | toppra / ftsolver | ftsolver rel. error | "
             "toppra rel. error | toppra N for ftsolver's error | its time [ms] | toppra / ftsolver (equal accuracy) |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        eq = (f"{r['toppra_N_equal_accuracy']} | {r['toppra_equal_accuracy_s'] * 1e3:.1f} | "
              f"{r['speedup_equal_accuracy']:.0f}x" if r["toppra_equal_accuracy_s"] else
              f"{r['toppra_N_equal_accuracy']} | - | -")
        lines.append(f"| {r['N']} | {r['ftsolver_s'] * 1e3:.3f} | {r['toppra_s'] * 1e3:.2f} | "
                     f"{r['speedup_equal_N']:.2f}x | {r['ftsolver_block_s'] * 1e3:.3f} | {r['toppra_block_s'] * 1e3:.2f} | "
                     f"{r['speedup_equal_N_block']:.2f}x | {r['ftsolver_rel_error']:+.2e} | "
                     f"{r['toppra_rel_error']:+.2e} | {eq} |")
    write_text_atomic(os.path.join(args.out, "speed.md"), "\n".join(lines) + "\n")
    print(f"wrote {args.out}/speed.md and speed.json")


if __name__ == "__main__":
    main()
