"""Do the two backends learn alike?  The same recipe trained with ``train.py --backend sb3`` and
``--backend jax``, several seeds each, one after the other on one core: the learning curve (the
deterministic policy's success on the validation instance at every evaluation) and the final
model's evaluation in the Gymnasium env (the same code for both: ``report.json``'s summary).

The recipe is the env's YAML one (PPO, the curriculum of goal scales, the shaping, the log
features, the observation normalization); the SB3 backend adds its state-dependent exploration
(``use_sde``), which the JAX backend does not have (its report says so).

    .venv/bin/python -m benchmarks jax_curves [--env ftgym/SlidingMass-v0] [--timesteps 1000000]
                                              [--seeds 0 1 2] [--core 1]

Writes ``results/jax_curves_<env>.md``, ``.json`` and ``.png``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from benchmarks._common import RESULTS, ROOT, command, machine


def curve(run: str, backend: str, dt: float, t_opt: float) -> dict:
    """``{"timesteps", "success", "ratio"}`` of a run's periodic evaluations on the validation
    instance: the success rate and the arrivals' mean time / t_opt (None where none arrived).
    SB3's evaluation returns carry the shaping, so its time is read off the episode lengths (the
    env's step ``dt`` per step up to the arrival)."""
    if backend == "jax":
        with open(os.path.join(run, "eval", "evaluations.json")) as f:
            d = json.load(f)
        return {"timesteps": d["timesteps"], "success": d["success_rate"], "ratio": d["mean_ratio"]}
    d = np.load(os.path.join(run, "eval", "evaluations.npz"), allow_pickle=False)
    succ = d["successes"].astype(bool)
    ratio = [float(np.mean(ln[s] * dt / t_opt)) if s.any() else None for ln, s in zip(d["ep_lengths"], succ)]
    return {"timesteps": d["timesteps"].tolist(), "success": succ.mean(axis=1).tolist(), "ratio": ratio}


def train(backend: str, env_id: str, seed: int, steps: int, eval_freq: int, core: int) -> dict:
    tmp = tempfile.mkdtemp(prefix=f"jax_curves_{backend}_")
    out = os.path.join(tmp, "run")
    cmd = ["taskset", "-c", str(core), sys.executable, os.path.join(ROOT, "train.py"), "--backend", backend,
           "--env", env_id, "--seed", str(seed), "--timesteps", str(steps), "--eval-freq", str(eval_freq),
           "--checkpoint-freq", str(10 * steps), "--out", out, "--no-progress", "--no-tensorboard"]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"}
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    if p.returncode != 0:
        shutil.rmtree(tmp, ignore_errors=True)
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{p.stderr[-3000:]}")
    with open(os.path.join(out, "report.json")) as f:
        rep = json.load(f)
    res = {"seed": seed, "wall_s": time.time() - t0, "training_wall_s": rep["wall_time_s"],
           "steps": rep["training_steps"], "model": rep["model"], "summary": rep["summary"]["default"],
           "curve": curve(out, backend, rep["episodes"][0]["dt"], rep["t_opt"])}
    shutil.rmtree(tmp, ignore_errors=True)
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="ftgym/SlidingMass-v0")
    ap.add_argument("--timesteps", type=int, default=1_000_000)
    ap.add_argument("--eval-freq", type=int, default=50_000)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--core", type=int, default=1)
    a = ap.parse_args(argv)
    runs = {"sb3": [], "jax": []}
    for seed in a.seeds:
        for backend in ("sb3", "jax"):
            r = train(backend, a.env, seed, a.timesteps, a.eval_freq, a.core)
            runs[backend].append(r)
            s = r["summary"]
            print(f"{backend} seed {seed}: success {s['success_rate']:.2f}, t/t_opt {s['mean_ratio']}, "
                  f"{r['training_wall_s']:.0f} s", flush=True)
    data = {"command": command(), "machine": machine(), "env": a.env, "timesteps": a.timesteps, "runs": runs}
    slug = a.env.split("/")[-1]
    with open(os.path.join(RESULTS, f"jax_curves_{slug}.json"), "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    write_table(data, slug)
    plot(data, slug)
    return 0


def _stats(values):
    v = [x for x in values if x is not None]
    return (float(np.mean(v)), float(np.min(v)), float(np.max(v))) if v else (None, None, None)


def write_table(data: dict, slug: str) -> None:
    lines = [f"# Learning alike: {data['env']} on both backends", "",
             f"`{data['command']}` on {data['machine']['cpu']} ({data['machine']['date']}); each run pinned to one "
             f"core, {data['timesteps']:,} env steps, the YAML's recipe. The final model of each run (the run's "
             "own choice of best or last, on the validation instance) evaluated in the Gymnasium env by the same "
             "code for both backends.", "",
             "| backend | seed | success | t / t_opt | model | training wall [s] |", "|---|---:|---:|---:|---|---:|"]
    for b, rs in data["runs"].items():
        for r in rs:
            s = r["summary"]
            mr = "-" if s["mean_ratio"] is None else f"{s['mean_ratio']:.4f}"
            lines.append(f"| {b} | {r['seed']} | {s['success_rate']:.2f} | {mr} | {r['model']} | "
                         f"{r['training_wall_s']:.0f} |")
    lines += ["", "| backend | seeds that arrive | mean t / t_opt of those (min-max) | mean training wall [s] |",
              "|---|---:|---|---:|"]
    for b, rs in data["runs"].items():
        m, lo, hi = _stats([r["summary"]["mean_ratio"] for r in rs])
        w = np.mean([r["training_wall_s"] for r in rs])
        arrive = sum(r["summary"]["success_rate"] > 0 for r in rs)
        lines.append(f"| {b} | {arrive} / {len(rs)} | " + ("-" if m is None else f"{m:.4f} ({lo:.4f}-{hi:.4f})")
                     + f" | {w:.0f} |")
    lines += ["", f"![curves](jax_curves_{slug}.png)", ""]
    with open(os.path.join(RESULTS, f"jax_curves_{slug}.md"), "w") as f:
        f.write("\n".join(lines))


def plot(data: dict, slug: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    for b, color in (("sb3", "tab:blue"), ("jax", "tab:orange")):
        for i, r in enumerate(data["runs"][b]):
            c = r["curve"]
            axes[0].plot(c["timesteps"], c["success"], color=color, alpha=0.6, marker=".", label=b if i == 0 else None)
            axes[1].plot(c["timesteps"], [np.nan if v is None else v for v in c["ratio"]], color=color, alpha=0.6,
                         marker=".", label=b if i == 0 else None)
    axes[0].set_ylabel("validation success (deterministic)")
    axes[1].set_ylabel("time / t_opt where it arrives")
    axes[1].set_ylim(0.98, 2.0)
    for ax in axes:
        ax.set_xlabel("env steps")
        ax.legend()
    ax = axes[0]
    fig.suptitle(f"{data['env']}: PPO, the same recipe on both backends")
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, f"jax_curves_{slug}.png"), dpi=110)


if __name__ == "__main__":
    raise SystemExit(main())
