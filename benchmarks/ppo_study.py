"""What makes PPO good on these tasks: one change at a time against a fixed base.

Every variant is one change to ``BASE`` (Box actions, l1 potential shaping, observation
normalization, no gSDE; the rest from baselines/hyperparams/ppo.yml) and trains with
train.py (same budget, seeds, curriculum of goal scales); it
is then played deterministically on the default instance at goal scales 10, 3 and 1
(1 = the task's tolerances): the goal scale at which it arrives tells how far the
terminal precision got, the ratio ``time / t_opt`` how good the motion is.  Two runs
at a time (one per core).  Writes ``results/ppo_study.md`` and ``results/ppo_study.json``.

    .venv/bin/python -m benchmarks ppo_study [--steps 500000] [--seeds 0] [--envs ...] [--variants ...]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from multiprocessing import get_context

from benchmarks._common import RESULTS, ROOT, command, machine

BASE = {  # the study's fixed starting point (the YAML's PPO settings otherwise), whatever the shipped defaults
    "shaping": 1.0, "shaping_kind": "l1", "log_features": False, "normalize": "{'norm_obs': True, 'norm_reward': False}",
    "use_sde": False, "action_repeat": 1, "action_levels": None,
}
VARIANTS = {  # name -> one change to BASE (the last rows: combinations)
    "base": {},
    "no shaping": {"shaping": 0.0},
    "log shaping": {"shaping_kind": "log"},
    "position-only shaping": {"shaping_kind": "position"},
    "no obs normalization": {"normalize": False},
    "gSDE": {"use_sde": True, "sde_sample_freq": 4},
    "action repeat 2": {"action_repeat": 2},
    "bang-bang (2 levels)": {"action_levels": 2},
    "9 levels": {"action_levels": 9},
    "log features": {"log_features": True},
    "gSDE + log features": {"use_sde": True, "sde_sample_freq": 4, "log_features": True},
    "gamma 0.99": {"gamma": 0.99},
}
LEGACY_NAMES = {"defaults": "base"}  # names of the first runs
ENVS = ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0"]
SCALES = (10.0, 3.0, 1.0)


def _run(job):
    env_id, variant, seed, steps, curriculum, folder = job
    from baselines import training as train
    from baselines.evaluate import run_episode
    from baselines.policies import TrainedPolicy

    import gymnasium as gym

    import shutil

    shutil.rmtree(folder, ignore_errors=True)  # scratch: a rerun trains afresh
    hp = {**BASE, **VARIANTS[variant]}
    hp["curriculum"] = curriculum
    t0 = time.time()
    rep = train.main(train.Args(env=env_id, timesteps=steps, seed=seed, out=folder, hp=hp, progress=False,
                                tensorboard=False, eval_freq=20_000, eval_episodes=1, checkpoint_freq=10**9))
    wall = time.time() - t0
    pol = TrainedPolicy.load(folder)
    at = {}
    for s in SCALES:
        ep = run_episode(gym.make(env_id, goal_scale=s), pol, seed=0)
        at[f"{s:g}"] = {"is_success": ep["is_success"], "ratio": ep["ratio"]}
    return {"env": env_id, "variant": variant, "seed": seed, "steps": rep["training_steps"], "wall_s": wall,
            "steps_per_s": rep["steps_per_s"], "model": rep["model"], "at_scale": at}


def _fmt(r):
    cells = []
    for s in SCALES:
        a = r["at_scale"][f"{s:g}"]
        cells.append(f"{a['ratio']:.3f}" if a["is_success"] else "fail")
    return cells


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=500_000, help="env steps per run")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--envs", nargs="+", default=ENVS)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--curriculum", type=float, nargs="+", default=[10.0, 3.0, 1.0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "study"))
    ap.add_argument("--out", default=os.path.join(RESULTS, "ppo_study"))
    ap.add_argument("--merge", action="store_true", help="add these runs to the existing table")
    ap.add_argument("--render", action="store_true", help="only rewrite the table from the existing JSON")
    args = ap.parse_args(argv)
    if args.render:
        args.merge, args.variants = True, []
    from tqdm import tqdm

    from ftsolver.io import write_json_atomic, write_text_atomic

    jobs = [(e, v, s, args.steps, args.curriculum,
             os.path.join(args.runs, e.split("/")[1], v.replace(" ", "_").replace("(", "").replace(")", ""), str(s)))
            for e in args.envs for v in args.variants for s in args.seeds]
    t0 = time.time()
    rows = []
    with get_context("spawn").Pool(args.workers, maxtasksperchild=1) as pool:
        for r in tqdm(pool.imap_unordered(_run, jobs), total=len(jobs), desc="PPO study", unit="run"):
            rows.append(r)
    wall = time.time() - t0
    if args.merge and os.path.exists(args.out + ".json"):  # keep the earlier runs of other cells
        old = json.load(open(args.out + ".json"))
        done = {(r["env"], r["variant"], r["seed"]) for r in rows}
        rows += [r for r in old["rows"] if (r["env"], r["variant"], r["seed"]) not in done]
    for r in rows:
        r["variant"] = LEGACY_NAMES.get(r["variant"], r["variant"])
    names = list(VARIANTS)
    rows.sort(key=lambda r: (ENVS.index(r["env"]) if r["env"] in ENVS else 99,
                             names.index(r["variant"]) if r["variant"] in names else 99, r["seed"]))
    lines = [
        "# What makes PPO good here: one change at a time",
        "",
        f"Command: `{command()}`  ",
        f"Runs of {args.steps} env steps each, curriculum of goal scales {args.curriculum}, {args.workers} runs at "
        f"a time ({f'{len(jobs)} runs in {wall:.0f} s by the last command' if jobs else 'the runs of the commands above'}).  Every variant is one change to the base: "
        "Box actions, l1 potential shaping, observation normalization, no gSDE, the PPO settings of "
        "`baselines/hyperparams/ppo.yml`.  Each cell: `time / t_opt` of "
        "the deterministic policy on the default instance with the goal tolerances multiplied by the column's "
        "scale (1 = the task), or `fail` if it never arrives.",
        "",
        "| env | variant | seed | scale 10 | scale 3 | scale 1 (task) | env steps/s | model |",
        "|---|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        c = _fmt(r)
        lines.append(f"| {r['env']} | {r['variant']} | {r['seed']} | {c[0]} | {c[1]} | {c[2]} | "
                     f"{r['steps_per_s']:.0f} | {r['model']} |")
    cmds = [] if args.render else [command()]
    if args.merge and os.path.exists(args.out + ".json"):
        old = json.load(open(args.out + ".json"))
        cmds = (old.get("commands") or [old["command"]]) + cmds
    if args.render:
        lines[2] = f"Command: `{cmds[-1]}`  "
    if len(cmds) > 1:
        lines.insert(3, "Earlier commands merged into this table: " + "; ".join(f"`{c}`" for c in cmds[:-1]) + "  ")
    write_text_atomic(args.out + ".md", "\n".join(lines) + "\n")
    write_json_atomic(args.out + ".json", {"commands": cmds, "machine": machine(), "steps": args.steps, "base": BASE,
                                           "curriculum": args.curriculum, "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
