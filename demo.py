"""The main job, across all layers: the chapter's examples solved (ftsolver), then every
environment's default instance played by the oracle policy (envs, baselines).

    python demo.py [--out results/demo]

Writes the figures and ``demo.json`` (the solver's table and the oracle's) into ``--out``.
``make demo`` runs this, then a short PPO training.
"""

from __future__ import annotations

import argparse
import json
import os


def play_oracle():
    """Each env's default instance played by the oracle policy: time over the optimum."""
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy

    rows = []
    for env_id, kw in (("ftgym/SlidingMass-v0", {}), ("ftgym/SlidingMass-v0", {"mu": 0.3}),
                       ("ftgym/TwoLinkLine-v0", {}), ("ftgym/TwoLinkLine-v0", {"control": "path"}),
                       ("ftgym/Brachistochrone-v0", {})):
        env = gym.make(env_id, **kw)
        pol = OraclePolicy(env)
        obs, _ = env.reset(seed=0)
        while True:
            obs, _, te, tr, info = env.step(pol.predict(obs)[0])
            if te or tr:
                break
        label = env_id + (" " + ",".join(f"{k}={v}" for k, v in kw.items()) if kw else "")
        rows.append((label, info["time"] if info["is_success"] else float("inf"), env.unwrapped.optimal().t_f))
    return rows


def main(argv=None) -> int:
    from ftsolver.__main__ import demo
    from ftsolver.io import write_json_atomic

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join("results", "demo"))
    args = ap.parse_args(argv)
    status = demo(args.out)
    rows = play_oracle()
    print(f"\n{'environment (oracle policy)':44s} {'time [s]':>12s} {'t_opt [s]':>10s} {'ratio':>7s}")
    for name, t, t_opt in rows:
        print(f"{name:44s} {t:12.4f} {t_opt:10.4f} {t / t_opt:7.4f}")
    path = os.path.join(args.out, "demo.json")
    with open(path) as fh:
        out = json.load(fh)
    out["oracle_envs"] = {name: {"time": t, "t_opt": t_opt, "ratio": t / t_opt} for name, t, t_opt in rows}
    write_json_atomic(path, out)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
