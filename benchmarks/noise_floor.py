"""How much of the oracle's loss under action noise the goal tolerances force on any policy.

The issue's target for the oracle under 5 % Gaussian action noise (``envs.wrappers.ActionNoise``)
is 100 % success within 3 % of the clean time.  This measures what the last step alone allows.
For seeded instances of each env and preset, the clean closed-loop oracle is played to the step
before it arrives; then only that final action gets the wrapper's noise (``--draws`` draws, the
same model: ``a + N(0, (2 sigma)^2)``, clipped to [-1, 1]).  ``p_last`` is the fraction of draws
that still end inside the goal set: even a motion that is perfect up to its last step arrives
on time only that often, and every miss costs at least one more step.  Where the final action is
not on a bound, the noise is an unclipped Gaussian, and for a goal set that is symmetric about
the planned arrival (the mass and the arm: a box in position and velocity) no other final state
does better (Anderson's inequality for the nearly linear one-step map), so ``p_last`` is then
an upper bound for every policy.

    .venv/bin/python -m benchmarks noise_floor [--instances 50] [--draws 200] [--sigma 0.05]
"""

from __future__ import annotations

import argparse
import copy
import os

import numpy as np

from benchmarks._common import RESULTS, command, machine

CASES = [("ftgym/SlidingMass-v0", {}), ("ftgym/TwoLinkLine-v0", {}), ("ftgym/TwoLinkLine-v0", {"control": "path"}),
         ("ftgym/Brachistochrone-v0", {})]


def last_step(env_id, kw, preset, seed, draws, sigma):
    """``(p_last, interior)`` of one instance: the fraction of noisy final actions that still
    arrive, and whether the clean final action was off every bound."""
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy

    env = gym.make(env_id, task_distribution=preset, **kw)
    u = env.unwrapped
    pol = OraclePolicy(env)
    obs, _ = env.reset(seed=seed)
    snaps = []
    for _ in range(100_000):
        a = np.asarray(pol.predict(obs, deterministic=True)[0], float)
        snaps.append((copy.deepcopy(u), a))
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    if not info.get("is_success"):
        return None  # the clean oracle did not arrive: no last step to perturb
    before, a = snaps[-1]
    rng = np.random.default_rng([seed, 7])
    ok = 0
    for _ in range(draws):
        e = copy.deepcopy(before)
        noisy = np.clip(a + rng.normal(0.0, 2.0 * sigma, a.shape), -1.0, 1.0)
        *_, inf = e.step(noisy.astype(np.float32))
        ok += bool(inf.get("is_success"))
    return ok / draws, bool(np.all(np.abs(a) < 1.0 - 1e-9))


def main(argv=None):
    from ftsolver.io import write_json_atomic, write_text_atomic

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=50)
    ap.add_argument("--draws", type=int, default=200)
    ap.add_argument("--sigma", type=float, default=0.05)
    args = ap.parse_args(argv)
    rows = []
    lines = ["# The last step under action noise: what the goal tolerances allow", "",
             f"Command: `{command()}`  ", f"Machine: {machine()}", "",
             f"The clean closed-loop oracle to the step before it arrives, then only its final action with "
             f"the noise of `envs.wrappers.ActionNoise` (sigma = {args.sigma:g} of the range), {args.draws} draws "
             f"per instance, {args.instances} seeded instances per preset (the bead's workspace: a fifth).  "
             "p_last: the fraction of draws that still arrive.  'interior': the instances whose final action is "
             "off every bound, where p_last bounds every policy (see the script's docstring).", "",
             "| env | kwargs | preset | instances | mean p_last | min | max | interior final action |",
             "|---|---|---|---:|---:|---:|---:|---:|"]
    for env_id, kw in CASES:
        for preset in ("chapter", "workspace"):
            n = args.instances if not (env_id.endswith("Brachistochrone-v0") and preset == "workspace") \
                else max(1, args.instances // 5)
            res = [r for r in (last_step(env_id, kw, preset, 3000 + i, args.draws, args.sigma) for i in range(n))
                   if r is not None]
            p = np.array([r[0] for r in res])
            interior = float(np.mean([r[1] for r in res]))
            row = {"env": env_id, "kwargs": kw, "preset": preset, "instances": len(res),
                   "p_last_mean": float(p.mean()), "p_last_min": float(p.min()), "p_last_max": float(p.max()),
                   "interior": interior}
            rows.append(row)
            lines.append(f"| {env_id} | {kw} | {preset} | {len(res)} | {p.mean():.3f} | {p.min():.3f} | "
                         f"{p.max():.3f} | {interior:.2f} |")
            print(lines[-1], flush=True)
    write_json_atomic(os.path.join(RESULTS, "noise_floor.json"),
                      {"command": command(), "machine": machine(), "sigma": args.sigma, "draws": args.draws,
                       "rows": rows})
    write_text_atomic(os.path.join(RESULTS, "noise_floor.md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
