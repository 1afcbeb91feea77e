"""How the shipped generalists fail: every test episode that does not arrive, classified.

Each shipped agent trained on a task preset (``baselines/trained/<env>__<preset>[_path][__<algo>]``)
is played deterministically on the test instances of its ``evaluation.json`` (the test split
of :mod:`baselines.protocol`), and every episode that does not arrive is put in one class:

* ``at rest``: the state has not changed over the last ``--rest-steps`` steps (to 1e-12 of its
  size): the deterministic policy sits at a fixed point, its action unable to move the system
  (a mass held by static friction, an arm holding still).  The final errors are in units of
  the goal's tolerances (``pos_tol``, ``vel_tol``; absolute values): below a few, it stopped
  just short.
* ``moving``: still moving when the time limit ends the episode.
* ``failed``: the env ended the episode as a failure before the time limit (off the arm's
  tube, a torque the path could not take, the bead stuck or past its goal).

    .venv/bin/python -m benchmarks failure_modes [--rest-steps 20]
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from benchmarks._common import RESULTS, command, machine

PRESETS = ("chapter", "workspace", "chapter_path", "workspace_path")


def classify(ep, u, rest_steps):
    """The class of an episode that did not arrive (see the module docstring) and its final
    errors in tolerance units."""
    states = np.asarray(ep["trace"]["state"], float)
    vel_tol = getattr(u, "vel_tol", None)  # the bead has none: its goal is a place it passes
    err = {"position": abs(ep["position_error"]) / u.pos_tol,  # the mass's is signed
           "velocity": None if vel_tol is None else abs(ep.get("velocity_error", float("nan"))) / vel_tol}
    if ep["time"] < ep["max_time"] - 0.5 * ep["dt"]:
        return "failed", err
    tail = states[-(rest_steps + 1):]
    scale = max(float(np.abs(tail).max()), 1e-300)
    if len(tail) > rest_steps and float(np.abs(np.diff(tail, axis=0)).max()) <= 1e-12 * scale:
        return "at rest", err
    return "moving", err


def agent_failures(ag, rest_steps):
    import gymnasium as gym

    from baselines.evaluate import run_episode
    from baselines.policies import load_trained

    pol = load_trained(ag["env"], variant=ag["variant"], algo=ag["algo"])
    with open(os.path.join(ag["folder"], "evaluation.json")) as fh:
        held = [e for e in json.load(fh)["episodes"] if e.get("instance") == "random"]
    env = gym.make(ag["env"], **pol.env_kwargs)
    rows = []
    for e in sorted(held, key=lambda e: e["seed"]):
        ep = run_episode(env, pol, seed=e["seed"], record=True, t_opt=e["t_opt"])
        if ep["is_success"]:
            continue
        kind, err = classify(ep, env.unwrapped, rest_steps)
        rows.append({"seed": e["seed"], "class": kind, "position_error_tol": err["position"],
                     "velocity_error_tol": err["velocity"], "time": ep["time"]})
    env.close()
    return {"env": ag["env"], "variant": ag["variant"], "algo": ag["algo"], "episodes": len(held),
            "failures": rows}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rest-steps", type=int, default=20, help="unchanged steps at the end that count as at rest")
    ap.add_argument("--out", default=RESULTS)
    args = ap.parse_args(argv)
    if args.rest_steps < 1:
        raise SystemExit(f"--rest-steps {args.rest_steps}: need at least 1.")
    from baselines.policies import shipped_agents
    from ftsolver.io import write_json_atomic, write_text_atomic

    agents = [a for a in shipped_agents() if a["variant"] in PRESETS
              and os.path.exists(os.path.join(a["folder"], "evaluation.json"))]
    out = []
    for ag in agents:
        r = agent_failures(ag, args.rest_steps)
        out.append(r)
        n = {k: sum(f["class"] == k for f in r["failures"]) for k in ("at rest", "moving", "failed")}
        print(f"{ag['env']} {ag['variant']} {ag['algo']}: {len(r['failures'])} of {r['episodes']} do not arrive {n}",
              flush=True)
    write_json_atomic(os.path.join(args.out, "failure_modes.json"),
                      {"command": command(), "machine": machine(), "rest_steps": args.rest_steps, "agents": out})
    L = ["# How the shipped generalists fail", "", f"Command: `{command()}`  ",
         f"Machine: {machine()['cpu']}, {machine()['cpus']} CPUs", "",
         "Every test episode (the agent's `evaluation.json`, the test split of `baselines.protocol`, played "
         "deterministically) that does not arrive, in one class: **at rest** (the state unchanged over the last "
         f"{args.rest_steps} steps: the policy sits at a fixed point it cannot leave), **moving** (at the time "
         "limit), **failed** (ended by the env before it).  Errors in units of the goal's tolerances "
         "(median, and the largest in brackets).", "",
         "| env | variant | algorithm | episodes | not arriving | at rest | its position error / pos_tol | "
         "moving | its position error / pos_tol | failed |",
         "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]

    def err(rows):
        if not rows:
            return "-"
        v = np.array([f["position_error_tol"] for f in rows])
        return f"{np.median(v):.3g} [{v.max():.3g}]"

    for r in out:
        by = {k: [f for f in r["failures"] if f["class"] == k] for k in ("at rest", "moving", "failed")}
        L.append(f"| {r['env'].split('/')[-1]} | {r['variant']} | {r['algo'].upper()} | {r['episodes']} | "
                 f"{len(r['failures'])} | {len(by['at rest'])} | {err(by['at rest'])} | {len(by['moving'])} | "
                 f"{err(by['moving'])} | {len(by['failed'])} |")
    write_text_atomic(os.path.join(args.out, "failure_modes.md"), "\n".join(L) + "\n")
    print("\n".join(L))
    return 0


if __name__ == "__main__":
    sys.exit(main())
