"""The closed-loop oracle on ftgym/RobotPath-v0 against each instance's optimum.

    .venv/bin/python -m benchmarks robot_oracle [--instances 100]

``OraclePolicy`` in path control and in torque control (the analytic physics and MuJoCo's)
on the default line and on the first ``--instances`` instances of the test split
(``baselines.protocol``) of each preset: the chapter preset (Exercise 14's arm) and the
workspace preset on Exercise 14's arm and on UR5 (the vendored URDF; lines across its joint
limits, payloads of 0-2 kg), with lines and with splines through 4 drawn configurations.  Writes ``results/robot_oracle.md``
and ``.json``.
"""

from __future__ import annotations

import argparse
import os

from benchmarks._common import RESULTS, ROOT, command, machine

import numpy as np

UR5 = {"urdf": os.path.join(ROOT, "tests", "data", "urdf", "ur5.urdf"), "start": [0.0] * 6, "end": [0.6] * 6}
SPLINE = "splines through 4 configurations"
CASES = [(arm, kw, preset, control, physics)
         for control, physics in (("path", "analytic"), ("torque", "analytic"), ("torque", "mujoco"))
         for arm, kw, preset in (("Exercise 14's arm", {}, None), ("Exercise 14's arm", {}, "chapter"),
                                 ("Exercise 14's arm", {}, "workspace"), ("UR5", UR5, "workspace"),
                                 (f"Exercise 14's arm, {SPLINE}", {"waypoints": 4}, "chapter"),
                                 (f"UR5, {SPLINE}", {**UR5, "waypoints": 4}, "workspace"))]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=100)
    args = ap.parse_args(argv)
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from baselines.protocol import seeds
    from ftsolver.io import write_json_atomic, write_text_atomic

    rows = []
    for arm, kw, preset, control, physics in CASES:
        env = gym.make("ftgym/RobotPath-v0", control=control, physics=physics, task_distribution=preset, **kw)
        policy = OraclePolicy(env)
        for seed in ([0] if preset is None else seeds("test", args.instances)):
            ep = run_episode(env, policy, seed=seed)
            u = env.unwrapped
            rows.append({"arm": arm, "preset": preset or "default", "control": control, "physics": physics,
                         "seed": seed, "success": bool(ep["is_success"]), "time": float(ep["time"]),
                         "t_opt": float(ep["t_opt"]), "steps_over": (ep["time"] - ep["t_opt"]) / u.dt,
                         "payload": u.payload})
        done = [r for r in rows if (r["arm"], r["preset"], r["control"], r["physics"]) == (arm, preset or "default",
                                                                                           control, physics)]
        print(arm, preset, control, physics, sum(r["success"] for r in done), "of", len(done), flush=True)
    lines = ["# The oracle on ftgym/RobotPath-v0", "", f"Command: `{command()}`  ",
             f"Machine: {machine()['cpus']} CPUs.  `OraclePolicy` (dt 0.005 s), each episode against its "
             "own instance's optimum (the solver at 400 segments); the presets' instances are the first ones of the "
             "test split.  `steps over t_opt`: (time - t_opt) / dt; below 0 by what the goal tolerance saves (less "
             "than 1 % of t_opt, tested).", "",
             "| control | physics | arm | instances | episodes | success | mean time/t_opt | worst time/t_opt | "
             "<= t_opt + 2 dt | steps over t_opt (min, max) |", "|---|---|---|---|---:|---:|---:|---:|---:|---|"]
    for arm, _, preset, control, physics in CASES:
        rs = [r for r in rows if (r["arm"], r["preset"], r["control"], r["physics"]) == (arm, preset or "default",
                                                                                         control, physics)]
        ok = [r for r in rs if r["success"]]
        ratio = np.array([r["time"] / r["t_opt"] for r in ok]) if ok else np.array([np.nan])
        over = np.array([r["steps_over"] for r in ok]) if ok else np.array([np.nan])
        lines.append(f"| {control} | {physics} | {arm} | {preset or 'default'} | {len(rs)} | {len(ok) / len(rs):.2f} | {ratio.mean():.4f} | "
                     f"{ratio.max():.4f} | {np.mean([r['success'] and r['steps_over'] <= 2 for r in rs]):.2f} | "
                     f"{over.min():+.2f}, {over.max():+.2f} |")
    write_text_atomic(os.path.join(RESULTS, "robot_oracle.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(RESULTS, "robot_oracle.json"), {"command": command(), "machine": machine(),
                                                                   "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
