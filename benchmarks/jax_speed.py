"""Training speed of the two backends, side by side: env steps per second of ``train.py
--backend sb3`` (stable-baselines3 on the numba envs) and ``--backend jax`` (rejax on the JAX
envs), per env and algorithm, with the same hyperparameters (the YAML's, so the same number
of envs, minibatches and gradient steps per env step), one after the other in one run, each
training pinned to the same single core (``taskset -c CORE``; torch on one thread, XLA's
Eigen threads off); PPO also on the whole machine, each backend as ``train.py`` runs it.

Each row is one ``train.py`` run per backend on the env's default instance, its rate read
from the run's ``report.json`` (``steps_per_s``: training and its evaluations, after JAX's
compilation, which is reported on its own), the evaluation pushed past the end of the run
(``--eval-freq``) and the curriculum off, so that the number is the training's.  SAC and
TD3 run at two update-to-data ratios: the YAML's (8 envs, 2 gradient steps per vector step:
0.25 per env step, the leaderboard's) and 1 (1 env, 1 gradient step per env step), both
with ``learning_starts=0`` so that every step of the run updates.

    .venv/bin/python -m benchmarks jax_speed [--core 0] [--quick]

Writes ``results/jax_speed.md`` and ``results/jax_speed.json``.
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

from benchmarks._common import RESULTS, ROOT, command, machine

ENVS = ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0"]
# (algo, ratio name, extra --hp, env steps on SB3, env steps on JAX)
CELLS = [
    ("ppo", "yaml", [], 100_000, 2_000_000),
    ("sac", "yaml (0.25)", ["learning_starts=0"], 8_000, 40_000),
    ("sac", "1", ["learning_starts=0", "gradient_steps=1"], 3_000, 15_000),
    ("td3", "yaml (0.25)", ["learning_starts=0"], 8_000, 40_000),
    ("td3", "1", ["learning_starts=0", "gradient_steps=1"], 3_000, 15_000),
]


def run(backend: str, env_id: str, algo: str, hp: list, steps: int, core: int | None, ratio: str) -> dict:
    """One ``train.py`` run's rate; ``core`` None: on the whole machine, as ``train.py`` runs
    (torch on one thread, as it sets; XLA on its own threads)."""
    out = tempfile.mkdtemp(prefix=f"jax_speed_{backend}_")
    n_envs = ["--n-envs", "1"] if ratio == "1" else []
    pin = ["taskset", "-c", str(core)] if core is not None else []
    cmd = [*pin, sys.executable, os.path.join(ROOT, "train.py"), "--backend", backend,
           "--algo", algo, "--env", env_id, "--timesteps", str(steps), "--eval-freq", str(10 * steps),
           "--checkpoint-freq", str(10 * steps), "--out", os.path.join(out, "run"), "--no-progress",
           "--no-tensorboard", *n_envs, "--hp", "curriculum=[1]", *hp]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
           "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false"} if core is not None else dict(os.environ)
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    wall = time.time() - t0
    if p.returncode != 0:
        shutil.rmtree(out, ignore_errors=True)
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{p.stderr[-3000:]}")
    with open(os.path.join(out, "run", "report.json")) as f:
        rep = json.load(f)
    shutil.rmtree(out, ignore_errors=True)
    return {"steps": rep["training_steps"], "steps_per_s": rep["steps_per_s"], "compile_s": rep.get("compile_s"),
            "process_wall_s": wall}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--core", type=int, default=0, help="the core both backends are pinned to")
    ap.add_argument("--quick", action="store_true", help="a tenth of the steps (a smoke run, not for results/)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="pairs of runs per row, the backends alternating (SB3, JAX, SB3, ...): the row reports each "
                         "backend's median rate, their ratio and the range of the pairs' ratios")
    ap.add_argument("--algos", nargs="+", choices=("ppo", "sac", "td3"), default=None,
                    help="measure these algorithms again and keep the other rows of results/jax_speed.json (each "
                         "row keeps the command that measured it)")
    a = ap.parse_args(argv)
    if a.repeat < 1:
        ap.error(f"--repeat {a.repeat}: at least 1")
    scale = 0.1 if a.quick else 1.0
    rows = []
    kept = []
    if a.algos:
        with open(os.path.join(RESULTS, "jax_speed.json")) as f:
            old = json.load(f)
        kept = [{**r, "command": r.get("command", old["command"]), "date": r.get("date", old["machine"]["date"])}
                for r in old["rows"] if r["algo"] not in a.algos]
    for env_id in ENVS:
        for algo, ratio, hp, n_sb3, n_jax in CELLS:
            if a.algos and algo not in a.algos:
                rows += [r for r in kept if r["env"] == env_id and r["algo"] == algo and r["ratio"] == ratio]
                continue
            r = {"env": env_id, "algo": algo, "ratio": ratio, "command": command(), "date": time.strftime("%Y-%m-%d %H:%M:%S")}
            places = [("", a.core)] + ([("_machine", None)] if algo == "ppo" else [])  # PPO also on the whole machine
            for suffix, core in places:
                pairs = []
                for _ in range(a.repeat):
                    pair = {}
                    for backend, n in (("sb3", n_sb3), ("jax", n_jax)):
                        pair[backend] = run(backend, env_id, algo, hp, max(1000, int(n * scale)), core, ratio)
                        where = "" if core is not None else " whole machine"
                        print(f"{env_id} {algo} {ratio} {backend}{where}: {pair[backend]['steps_per_s']:,.0f} steps/s"
                              + (f" (compile {pair[backend]['compile_s']:.1f} s)" if backend == "jax" else ""),
                              flush=True)
                    pairs.append(pair)
                _summarize(r, pairs, suffix)
            rows.append(r)
    data = {"command": command(), "machine": machine(), "rows": rows}
    if a.quick:
        print(json.dumps(data, indent=1))
        return 0
    with open(os.path.join(RESULTS, "jax_speed.json"), "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    write_table(data)
    return 0


def _summarize(r: dict, pairs: list, suffix: str) -> None:
    """A row's numbers from its pairs of runs: each backend's median run (``sb3``, ``jax``),
    every run's rate (``*_runs``), the ratio of the medians and the pairs' ratios."""
    import statistics

    for backend in ("sb3", "jax"):
        runs = sorted((p[backend] for p in pairs), key=lambda x: x["steps_per_s"])
        r[backend + suffix] = runs[(len(runs) - 1) // 2]  # the median run (the lower one of an even count)
        r[backend + suffix + "_runs"] = [p[backend]["steps_per_s"] for p in pairs]
    r["speedup" + suffix] = (statistics.median(r["jax" + suffix + "_runs"])
                             / statistics.median(r["sb3" + suffix + "_runs"]))
    r["speedup" + suffix + "_pairs"] = [p["jax"]["steps_per_s"] / p["sb3"]["steps_per_s"] for p in pairs]


def _ratio(r: dict, suffix: str = "") -> str:
    pairs = r.get("speedup" + suffix + "_pairs", [])
    spread = f" ({min(pairs):.1f}-{max(pairs):.1f}x, {len(pairs)} pairs)" if len(pairs) > 1 else ""
    return f"**{r['speedup' + suffix]:.1f}x**{spread}"


def _rate(r: dict, key: str) -> str:
    """A backend's rate in a row: the median of its runs (the one run of a row without repeats)."""
    import statistics

    runs = r.get(key + "_runs") or [r[key]["steps_per_s"]]
    return f"{statistics.median(runs):,.0f}"


def write_table(data: dict) -> None:
    cmds = sorted({r.get("command", data["command"]) for r in data["rows"]})
    lines = ["# Training speed: SB3 and JAX backends, side by side", "",
             f"{', '.join(f'`{c}`' for c in cmds)} on {data['machine']['cpu']} (each row's date in "
             "`jax_speed.json`); both backends pinned "
             "to one core, one after the other per row. Env steps per second of training (its evaluations "
             "included), read from each run's `report.json`; JAX's compile time on its own. SAC/TD3 at the YAML's "
             "update-to-data ratio (8 envs, 2 gradient steps per vector step: 0.25 gradient steps per env step, "
             "the leaderboard's) and at 1 (1 env, 1 gradient step per env step). Rows measured with `--repeat N` "
             "give each backend's median over N runs, the ratio of the medians and, in brackets, the range of "
             "the N side-by-side pairs' ratios: this machine's rates move by 10-20 % from run to run.", "",
             "| env | algo | updates / env step | SB3 steps/s | JAX steps/s | JAX / SB3 | JAX compile [s] |",
             "|---|---|---|---:|---:|---:|---:|"]
    for r in data["rows"]:
        lines.append(f"| {r['env']} | {r['algo'].upper()} | {r['ratio']} | {_rate(r, 'sb3')} | "
                     f"{_rate(r, 'jax')} | {_ratio(r)} | {r['jax']['compile_s']:.1f} |")
    lines += ["", "PPO on the whole machine (2 cores), each backend as `train.py` runs it: torch on one thread (the "
              "SB3 backend's setting: its small networks run no faster on two), XLA on its own threads.", "",
              "| env | SB3 steps/s | JAX steps/s | JAX / SB3 |", "|---|---:|---:|---:|"]
    for r in data["rows"]:
        if "speedup_machine" in r:
            lines.append(f"| {r['env']} | {_rate(r, 'sb3_machine')} | {_rate(r, 'jax_machine')} "
                         f"| {_ratio(r, '_machine')} |")
    lines.append("")
    with open(os.path.join(RESULTS, "jax_speed.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    raise SystemExit(main())
