"""The sliding mass under action noise: the clairvoyant lower bound beside the oracle.

For each seeded instance of each preset, ``baselines.noise_bound.ClairvoyantMass`` gives the
fewest steps to the goal set of a policy that knows the whole noise path in advance: no
policy does better on that path, so its mean over paths bounds every policy's expected time
from below.  Side by side in the same run, the oracle (``OraclePolicy``, ``margin="auto"``)
under ``envs.wrappers.ActionNoise`` on the episode's own noise path (the one the wrapper draws
after ``reset(seed=seed)``), and clean.

Columns: ``N0`` the clean minimum number of steps (the clairvoyant count without noise,
which is also the deterministic optimum of the discrete-time env); the bound's loss,
``E[N] / N0 - 1`` over ``--paths`` noise paths per instance (the episode's own and
``--paths - 1`` more), its 95 % bootstrap interval over instances; the oracle's loss
over its clean run and over ``N0``; the oracle's steps over the bound on the same path; and
the check that the oracle never beats the bound on its own path (``below``: must be 0).

    .venv/bin/python -m benchmarks noise_bound [--instances 100] [--paths 20] [--sigma 0.05] [--goal-scale 1]

``--goal-scale 10``: the same with the env's goal tolerances ten times wider, to measure how much
of the oracle's excess over the bound is the lottery of the default tolerances.
"""

from __future__ import annotations

import argparse
import os
from multiprocessing import get_context

import numpy as np

from benchmarks._common import RESULTS, command, machine

ENV = "ftgym/SlidingMass-v0"
TARGET = 0.03  # the target for the mean loss under 5 % action noise


def _job(spec):
    preset, seed, paths, sigma, goal_scale = spec
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from baselines.noise_bound import ClairvoyantMass, noise_path
    from envs.wrappers import ActionNoise

    env = gym.make(ENV, task_distribution=preset, goal_scale=goal_scale)
    env.reset(seed=seed)
    u = env.unwrapped
    cv = ClairvoyantMass(env)
    # no count below 0.985 t_opt / dt is feasible (the continuous optimum; the tolerance saves
    # at most 0.76 %): the upward search from there finds the fewest (checked: `start_feasible`)
    lowest = max(2, int(0.985 * u.optimal().t_f / u.dt))
    zero = np.zeros(cv.max_steps)
    start_feasible = cv.feasible(lowest, *cv.force_bounds(zero)) is not None
    N0, _ = cv.steps(zero, start=lowest)
    own = noise_path(seed, sigma, cv.max_steps)
    bounds = [cv.steps(own, start=N0)[0]]
    for j in range(1, paths):
        rng = np.random.default_rng([seed, j, 0xB0])
        bounds.append(cv.steps(rng.normal(0.0, 2.0 * sigma, cv.max_steps), start=N0)[0])
    clean = run_episode(env, OraclePolicy(env), seed=seed)
    noisy_env = ActionNoise(gym.make(ENV, task_distribution=preset, goal_scale=goal_scale), sigma)
    noisy = run_episode(noisy_env, OraclePolicy(noisy_env), seed=seed)
    steps = lambda ep: int(round(ep["time"] / u.dt))  # noqa: E731
    return {"preset": preset, "seed": seed, "t_opt_steps": float(u.optimal().t_f / u.dt), "N0": N0,
            "start_feasible": start_feasible,
            "bounds": bounds, "oracle_clean": steps(clean), "oracle_clean_success": bool(clean["is_success"]),
            "oracle_noisy": steps(noisy), "oracle_noisy_success": bool(noisy["is_success"])}


def _boot(x, rng, n=2000):
    x = np.asarray(x, float)
    means = x[rng.integers(0, x.size, (n, x.size))].mean(axis=1)
    return float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def main(argv=None):
    from ftsolver.io import write_json_atomic, write_text_atomic

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=100)
    ap.add_argument("--paths", type=int, default=20)
    ap.add_argument("--sigma", type=float, default=0.05)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--goal-scale", type=float, default=1.0,
                    help="the env's goal_scale (its tolerances times this); results go to noise_bound_goalK.md for K != 1")
    args = ap.parse_args(argv)
    jobs = [(p, 2000 + i, args.paths, args.sigma, args.goal_scale) for p in ("chapter", "workspace")
            for i in range(args.instances)]
    name = "noise_bound" if args.goal_scale == 1.0 else f"noise_bound_goal{args.goal_scale:g}"
    from tqdm import tqdm

    with get_context("spawn").Pool(args.workers) as pool:
        res = list(tqdm(pool.imap(_job, jobs, chunksize=2), total=len(jobs), desc="clairvoyant bound", unit="instance"))
    rng = np.random.default_rng(0)
    lines = ["# The sliding mass under action noise: a lower bound for every policy, beside the oracle", "",
             f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             f"Gaussian action noise of {args.sigma:g} of the range (`envs.wrappers.ActionNoise`), goal tolerances "
             f"{args.goal_scale:g} x the default (`goal_scale`), seeded instances "
             f"2000-{1999 + args.instances} of each preset (the seeds of `results/oracle_noise.md`).  The bound: "
             "the fewest steps of a policy that knows the whole noise path in advance "
             "(`baselines.noise_bound.ClairvoyantMass`, a linear programme per step count), its mean over "
             f"{args.paths} paths per instance (the episode's own first); no policy's expected time is below "
             "it.  N0: the clean minimum number of steps.  Losses are means over instances of each instance's "
             "E[steps] / reference - 1, with 95 % bootstrap intervals over instances.  The oracle: "
             "`OraclePolicy(env)` on the episode's own noise path, and clean.  'oracle - bound': its steps over "
             "the bound on that same path; 'below': episodes where it beat the bound, noisy on its path or clean below N0 (must be 0).", "",
             "| preset | instances | N0 = clean oracle | mean N0 - t_opt/dt | bound loss over N0 | "
             "bound loss > 3 % (instances) | oracle noisy loss over its clean | oracle noisy loss over N0 | "
             "oracle - bound, same path: mean / max steps | equal | below | oracle noisy success |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    summary = {}
    for preset in ("chapter", "workspace"):
        rows = [r for r in res if r["preset"] == preset]
        N0 = np.array([r["N0"] for r in rows], float)
        bl = np.array([np.mean(r["bounds"]) for r in rows]) / N0 - 1.0
        ok = [r for r in rows if r["oracle_noisy_success"] and r["oracle_clean_success"]]
        ol = np.array([r["oracle_noisy"] / r["oracle_clean"] - 1.0 for r in ok])
        o0 = np.array([r["oracle_noisy"] / r["N0"] - 1.0 for r in ok])
        gap = np.array([r["oracle_noisy"] - r["bounds"][0] for r in ok])
        below = int(np.sum(gap < 0)) + sum(r["oracle_clean"] < r["N0"] for r in rows if r["oracle_clean_success"])
        same = np.mean([r["N0"] == r["oracle_clean"] for r in rows])
        lo, hi = _boot(bl, rng)
        olo, ohi = _boot(ol, rng)
        o0lo, o0hi = _boot(o0, rng)
        summary[preset] = {"bound_loss": float(bl.mean()), "bound_ci": [lo, hi], "oracle_loss": float(ol.mean()),
                           "oracle_ci": [olo, ohi], "oracle_loss_over_N0": float(o0.mean()),
                           "gap_mean": float(gap.mean()), "gap_max": int(gap.max()), "below": below,
                           "target_infeasible": bool(lo > TARGET),
                           "clean_start_feasible": int(sum(r["start_feasible"] for r in rows))}
        lines.append(f"| {preset} | {len(rows)} | {same:.2f} | {np.mean(N0 - [r['t_opt_steps'] for r in rows]):.2f} | "
                     f"{100 * bl.mean():+.2f} % [{100 * lo:+.2f}, {100 * hi:+.2f}] | {int(np.sum(bl > TARGET))} | "
                     f"{100 * ol.mean():+.2f} % [{100 * olo:+.2f}, {100 * ohi:+.2f}] | "
                     f"{100 * o0.mean():+.2f} % [{100 * o0lo:+.2f}, {100 * o0hi:+.2f}] | "
                     f"{gap.mean():.2f} / {int(gap.max())} | {np.mean(gap == 0):.2f} | {below} | "
                     f"{np.mean([r['oracle_noisy_success'] for r in rows]):.2f} |")
    lines += ["", "Reading: where the bound's interval lies above 3 %, the issue's target (a mean loss of at most "
              "3 % under 5 % action noise) is out of reach of every policy on that preset, the oracle's included "
              "(of every policy whose motions move towards the goal between steps, the programme's premise; the "
              "oracle's overshooting episodes never beat it either: 'below').  "
              "The bound carries what clipping takes off a saturated action; it knows the last steps' noise "
              "in advance, so the lottery of landing inside the goal tolerances (`results/noise_floor.md`) is "
              "the part of the oracle's excess that a real policy can only shrink, not remove."]
    for preset, s in summary.items():
        verdict = ("out of reach of every policy" if s["target_infeasible"] else
                   "not excluded by the bound")
        lines.append(f"- {preset}: bound {100 * s['bound_loss']:+.2f} % (95 % interval "
                     f"{100 * s['bound_ci'][0]:+.2f} to {100 * s['bound_ci'][1]:+.2f} %), the oracle "
                     f"{100 * s['oracle_loss']:+.2f} %: the 3 % target is {verdict}.  (The clean search's start, "
                     f"0.985 t_opt / dt, feasible on {s['clean_start_feasible']} instances: must be 0, the continuous "
                     "optimum rules it out.)")
    write_json_atomic(os.path.join(RESULTS, name + ".json"),
                      {"command": command(), "machine": machine(), "sigma": args.sigma, "paths": args.paths,
                       "goal_scale": args.goal_scale,
                       "summary": summary, "instances": res})
    write_text_atomic(os.path.join(RESULTS, name + ".md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
