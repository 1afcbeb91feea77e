"""The leaderboard: PPO, SAC and TD3 generalists against the optimum, with confidence intervals.

    .venv/bin/python -m benchmarks leaderboard [--out runs/leaderboard] [--time-budget S]
                                               [--cpus K] [--stage all|oracle|sweep|score|stats|ship]

One command, four stages (each skips what an earlier, interrupted invocation finished), on the
instance splits of :mod:`baselines.protocol`:

1. ``oracle``: the validation and test instances of every (env, task preset) cell, their
   optimal times, and the closed-loop oracle (``OraclePolicy``) played on them:
   ``DIR/optima/*.json``.  Instances the env no longer draws (its task preset changed) are
   solved again.
2. ``sweep``: ``sweeps/leaderboard.yaml`` on Ray Tune (``baselines.sweep``): every env x
   preset x algorithm x seed trained for the same wall time, its model selected on validation
   instances, then played on the validation instances (``DIR/runs/*/validation.json``).
3. ``score``: every finished run played on the test instances (``DIR/runs/*/test.json``), and
   again on validation instances that changed.
4. ``stats``: on the test scores alone, with rliable, per cell and per algorithm over all
   cells: the IQM and mean of time / t_opt with 95 % stratified-bootstrap intervals (over the
   training seeds), the success rate with its interval, performance profiles (the fraction of
   episodes with time / t_opt <= x) and the probability of improvement between algorithms.
   Writes ``results/leaderboard.md``, ``.json``, the figures ``results/leaderboard_*.png`` and
   every episode's score, ``results/leaderboard_scores.json``, from which ``--stage stats
   --scores results/leaderboard_scores.json`` recomputes every number without the runs.

``ship`` (separately) chooses on validation and reports the test scores.

Scores: an episode that arrives scores its time / t_opt; one that does not is scored at its
time limit, max_time / t_opt (a lower bound of what it would have taken: the statistics of
time / t_opt are then optimistic for agents that fail, and the success rate says how often).
The performance profiles count a failure as never within x.
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import json
import os
import sys
import time
from multiprocessing import get_context

import numpy as np

from benchmarks._common import RESULTS, ROOT, command, log_command, machine, read_history
from ftsolver.io import read_json

SPEC = os.path.join(ROOT, "sweeps", "leaderboard.yaml")
ALGOS = ("ppo", "sac", "td3")
REPS = 2000  # bootstrap replications


def cells(spec):
    """``[(env_id, env_kwargs, preset)]`` of the sweep file's grid."""
    from baselines.sweep import env_kwargs_of

    presets = spec["env_kwargs"]["task_distribution"]
    presets = presets["grid"] if isinstance(presets, dict) else [presets]
    out = []
    for e in spec["env"]:
        kw = env_kwargs_of(spec, e)
        kw.pop("task_distribution")
        out += [(e, {"task_distribution": p, **kw}, p) for p in presets]
    return out


def _oracle_cell(job):
    env_id, kw, n, out, split = job
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from baselines.protocol import seeds as split_seeds
    from baselines.sweep import read_optima, write_optima

    t0 = time.time()
    env = gym.make(env_id, **kw)
    seeds = split_seeds(split, n)
    old = read_optima(out, env_id, kw, split)
    stored = _stored_oracle(out, env_id, kw, split) if old is not None else {}
    keep = set()
    if old is not None:  # kept where the instance the env draws today is the one solved then
        for sd in seeds:
            env.reset(seed=sd)
            if sd in old[1] and sd in stored and np.allclose(old[1][sd], env.unwrapped.param_observation()):
                keep.add(sd)
        if len(keep) == n:
            return env_id, kw["task_distribution"], split, "kept"
    pol = OraclePolicy(env)
    eps, params = [], {}
    for sd in seeds:
        if sd in keep:
            eps.append(stored[sd])
            params[sd] = old[1][sd]
            continue
        eps.append(run_episode(env, pol, seed=sd) | {"seed": sd})
        params[sd] = env.unwrapped.param_observation()
    write_optima(out, env_id, kw, split, {e["seed"]: e["t_opt"] for e in eps}, params,
                 {"oracle": [{k: e[k] for k in ("seed", "time", "t_opt", "max_time", "ratio", "is_success")}
                             for e in eps], "oracle_seconds": time.time() - t0})
    how = f"{time.time() - t0:.0f} s" if old is None else \
        f"{n - len(keep)} of {n} instances changed since they were solved: re-solved in {time.time() - t0:.0f} s"
    return env_id, kw["task_distribution"], split, how


def _stored_oracle(out, env_id, kw, split) -> dict:
    """The oracle's episodes stored with a task's optima on ``split``, by seed."""
    from baselines.sweep import optima_path

    return {int(e["seed"]): e for e in read_json(optima_path(out, env_id, kw, split)).get("oracle", [])}


def stage_oracle(spec, out, cpus):
    """The optima (and the oracle's episodes) of every cell's validation instances (the trials'
    scores, on which shipping chooses) and test instances (the leaderboard's)."""
    n = spec["evaluation"]["validation"]
    jobs = [(e, kw, n, out, split) for split in ("validation", "test") for e, kw, _ in cells(spec)]
    with get_context("spawn").Pool(cpus) as pool:
        for env_id, preset, split, how in pool.imap_unordered(_oracle_cell, jobs):
            print(f"oracle on the {split} instances of {env_id} {preset}: {how}", flush=True)


def stage_score(spec, out):
    """Every finished run on the test instances (``test.json``: the leaderboard's scores, read
    by nothing that chooses), and again on the validation instances where their optimum
    changed since ``validation.json`` was written (an env's task preset changed: the oracle
    stage re-solved them), so that no score is against a stale instance."""
    from baselines.sweep import read_optima, split_evaluation
    from ftsolver.io import write_json_atomic

    optima = {}
    n = spec["evaluation"]["validation"]
    for path in sorted(glob.glob(os.path.join(out, "runs", "*", "validation.json"))):
        run = os.path.dirname(path)
        if not os.path.exists(os.path.join(run, "report.json")):
            continue
        held = read_json(path)
        env_id, kw = held["env"], held["env_kwargs"]
        if "random" not in {e["instance"] for e in held["episodes"]}:
            continue
        for split in ("validation", "test"):
            key = (env_id, json.dumps(kw, sort_keys=True), split)
            if key not in optima:
                optima[key] = read_optima(out, env_id, kw, split)
            opt = optima[key]
            target = os.path.join(run, f"{split}.json")
            have = read_json(target) if os.path.exists(target) else None
            stale = None if have is None else [e["seed"] for e in have["episodes"] if opt is None
                                               or opt[0].get(e["seed"]) != e["t_opt"]]
            if have is not None and not stale:
                continue
            t0 = time.time()
            write_json_atomic(target, split_evaluation(run, env_id, kw, n, split, opt))
            why = "scored" if have is None else f"rescored ({len(stale)} instances had changed)"
            print(f"{why} {os.path.basename(run)} on {split} ({time.time() - t0:.0f} s)", flush=True)


# ------------------------------------------------------------------ statistics
def _scores(episodes):
    """(censored time / t_opt, success) per episode, in seed order."""
    eps = sorted(episodes, key=lambda e: e["seed"])
    ratio = np.array([e["time"] / e["t_opt"] if e["is_success"] else e["max_time"] / e["t_opt"] for e in eps])
    return ratio, np.array([bool(e["is_success"]) for e in eps], float)


@contextlib.contextmanager
def _seeded(seed=0):
    """numpy's global generator seeded for the block, then put back: rliable's
    ``StratifiedBootstrap.update_indices`` draws from it and ignores ``random_state``, so
    without this the intervals change from one run of the statistics to the next."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def _interval(score_dict, func):
    from rliable import library as rly

    with _seeded():
        point, ci = rly.get_interval_estimates(score_dict, func, reps=REPS, random_state=np.random.RandomState(0))
    return {k: (float(point[k][0]), float(ci[k][0][0]), float(ci[k][1][0])) for k in score_dict}


def collect_scores(out, spec) -> dict:
    """Every finished run's per-episode scores on the test split (``test.json``) and the
    oracle's, as plain data: what ``results/leaderboard_scores.json`` holds and
    :func:`statistics_from_scores` reads, so that every number of the leaderboard is
    recomputed from the repository (``--stage stats --scores results/leaderboard_scores.json``)."""
    if not os.path.exists(os.path.join(out, "summary.json")):  # an interrupted sweep: its finished runs
        from baselines.sweep import summarize

        summarize(out)

    from baselines.sweep import optima_path

    summary = read_json(os.path.join(out, "summary.json"))
    cells_out, runs = {}, {}
    for e in summary:
        s = e["settings"]
        if not s.get("env"):  # a trial the sweep has not started (no settings of its own yet)
            continue
        preset = (s.get("env_kwargs") or {}).get("task_distribution")
        path = os.path.join(e["run"] or "", "test.json")
        key = "|".join((s["env"], str(preset), s["algo"]))
        runs.setdefault(key, []).append({"seed": s["seed"], "status": e["status"],
                                         "run": os.path.basename(e["run"] or ""),
                                         "training_steps": e.get("training_steps"), "wall_time_s": e.get("wall_time_s")})
        if e["status"] == "done" and os.path.exists(path):
            ratio, success = _scores(read_json(path)["episodes"])
            cells_out.setdefault(key, {})[str(s["seed"])] = {"ratio": ratio.tolist(), "success": success.tolist()}
    oracle = {}
    for env_id, kw, preset in cells(spec):
        o_ratio, o_succ = _scores(read_json(optima_path(out, env_id, kw, "test"))["oracle"])
        oracle[f"{env_id}|{preset}"] = {"ratio": o_ratio.tolist(), "success": o_succ.tolist()}
    return {"format": "ftgym-leaderboard-scores/1", "split": "test", "cells": cells_out, "oracle": oracle,
            "runs": runs}


def statistics(out, spec):
    """:func:`statistics_from_scores` of the runs in ``out`` (:func:`collect_scores`)."""
    return statistics_from_scores(collect_scores(out, spec), spec)


def statistics_from_scores(scores, spec):
    import warnings

    from rliable import library as rly
    from rliable import metrics

    from baselines.protocol import TARGETS

    warnings.filterwarnings("ignore", category=FutureWarning, module="arch")  # rliable's RandomState to arch
    if scores.get("format") != "ftgym-leaderboard-scores/1" or scores.get("split") != "test":
        raise ValueError("not the leaderboard's scores on the test split (format ftgym-leaderboard-scores/1).")
    by_cell = {}  # (env, preset, algo) -> {seed: (ratio[], success[])}: the test split's scores
    for key, seeds in scores["cells"].items():
        env_id, preset, algo = key.split("|")
        by_cell[(env_id, preset, algo)] = {int(k): (np.array(v["ratio"], float), np.array(v["success"], float))
                                           for k, v in seeds.items()}
    runs = {tuple(k.split("|")): v for k, v in scores["runs"].items()}
    iqm = lambda x: np.array([metrics.aggregate_iqm(x)])  # noqa: E731
    mean = lambda x: np.array([metrics.aggregate_mean(x)])  # noqa: E731
    rows, oracle_rows = [], []
    profiles_in = {}  # algo -> (time / t_opt, success) over all cells
    for env_id, kw, preset in cells(spec):
        ref = scores["oracle"][f"{env_id}|{preset}"]
        o_ratio, o_succ = np.array(ref["ratio"], float), np.array(ref["success"], float)
        oracle_rows.append({"env": env_id, "preset": preset, "episodes": len(o_ratio),
                            "success": float(o_succ.mean()), "mean": float(o_ratio.mean()),
                            "iqm": float(metrics.aggregate_iqm(o_ratio[None, :]))})
        for algo in spec["algo"]:
            got = by_cell.get((env_id, str(preset), algo), {})
            if not got:
                rows.append({"env": env_id, "preset": preset, "algo": algo, "seeds": 0})
                continue
            R = np.stack([got[k][0] for k in sorted(got)])
            S = np.stack([got[k][1] for k in sorted(got)])
            name = f"{env_id}|{preset}|{algo}"
            r_iqm, r_mean, succ = _interval({name: R}, iqm)[name], _interval({name: R}, mean)[name], \
                _interval({name: S}, mean)[name]
            t_succ, t_ratio = TARGETS[preset]  # the preset's targets: success >=, mean time/t_opt <=
            steps = [r["training_steps"] for r in runs.get((env_id, str(preset), algo), []) if r["training_steps"]]
            rows.append({"env": env_id, "preset": preset, "algo": algo, "seeds": len(got), "episodes": int(R.size),
                         "iqm": r_iqm, "mean": r_mean, "success": succ,
                         "median_training_steps": float(np.median(steps)) if steps else None,
                         "target": {"success": t_succ, "mean_ratio": t_ratio},
                         "target_met": bool(succ[0] >= t_succ and r_mean[0] <= t_ratio)})
    # per algorithm over all cells: the seeds' scores side by side (cells x instances as tasks)
    overall = {}
    per_run = {}  # algo -> (seeds x cells) of -mean ratio, for the probability of improvement
    for algo in spec["algo"]:
        mats = [by_cell.get((env_id, str(preset), algo), {}) for env_id, _, preset in cells(spec)]
        seeds = sorted(set.intersection(*[set(m) for m in mats])) if all(mats) else []
        if not seeds:
            continue
        R = np.concatenate([np.stack([m[s][0] for s in seeds]) for m in mats], axis=1)
        S = np.concatenate([np.stack([m[s][1] for s in seeds]) for m in mats], axis=1)
        overall[algo] = {"seeds": len(seeds), "episodes": int(R.size), "iqm": _interval({algo: R}, iqm)[algo],
                         "mean": _interval({algo: R}, mean)[algo], "success": _interval({algo: S}, mean)[algo]}
        per_run[algo] = np.stack([[-np.mean(m[s][0]) for m in mats] for s in seeds])
        profiles_in[algo] = (R, S)
    poi = {}
    algos = list(per_run)
    for i, x in enumerate(algos):
        for y in algos[i + 1:]:
            key = f"{x},{y}"
            with _seeded():
                p, ci = rly.get_interval_estimates({key: (per_run[x], per_run[y])},
                                                   metrics.probability_of_improvement, reps=REPS,
                                                   random_state=np.random.RandomState(0))
            lo, hi = np.ravel(ci[key])
            poi[key] = (float(np.ravel(p[key])[0]), float(lo), float(hi))
    taus = np.linspace(1.0, 2.0, 101)
    profiles = {}
    for algo in overall:  # the fraction of episodes within x of the optimum: failures never are
        R, S = profiles_in[algo]
        sd = {algo: np.where(S > 0, -R, -np.inf)}
        with _seeded():
            p, ci = rly.create_performance_profile(sd, -taus, reps=REPS)
        profiles[algo] = {"x": taus.tolist(), "fraction": p[algo].tolist(),
                          "lo": ci[algo][0].tolist(), "hi": ci[algo][1].tolist()}
    return {"rows": rows, "oracle": oracle_rows, "overall": overall, "probability_of_improvement": poi,
            "profiles": profiles, "runs": {"|".join(map(str, k)): v for k, v in runs.items()}, "split": "test"}


def _rank(preset, r):
    """How shipping ranks agents of a preset (:func:`baselines.evaluate.rank_key`)."""
    from baselines.evaluate import rank_key

    return rank_key(preset, r)


def _split_key(summary, preset):
    return _rank(preset, summary["random"])


def _budget_words(st) -> str:
    if st.get("time_budget") is not None:
        return f"{st['time_budget']:g} s of training"
    return f"{st['timesteps']:g} env steps" if st.get("timesteps") is not None else "the YAML's env steps"


def _run_budget(stats, spec) -> str:
    """What each run of the leaderboard got: its wall time, or its env steps per algorithm, and
    the backend that trained it."""
    backend = spec.get("backend", "sb3")
    on = "stable-baselines3" if backend == "sb3" else "the JAX backend (rejax, `train.py --backend jax`)"
    if stats.get("time_budget") is not None:
        return (f"{stats['time_budget']:g} s of training on {on} (equal wall time per algorithm; the median env "
                "steps this bought is in the table)")
    t = spec.get("timesteps")
    if isinstance(t, dict):
        return ", ".join(f"{a.upper()} {int(n):,}" for a, n in t.items()) + f" env steps on {on}"
    return (f"{int(t):,} env steps" if t else "the YAML's env steps") + f" on {on}"


def ship_variant(preset, settings) -> str:
    """The shipped variant of a run on ``preset``: the preset's name, with ``_path`` for the
    arm's path control (another action space: it must not replace the torque agent)."""
    return preset + ("_path" if settings["env_kwargs"].get("control") == "path" else "")


def ship(out, spec, trained_dir=None):
    """Each cell's chosen run, shipped as the generalist ``baselines/trained/<env>__<preset>[__<algo>]``
    (``load_trained(env, variant=preset, algo=algo)``; ``<preset>_path`` for path control,
    :func:`ship_variant`): of the cell's seeds, the run that did best on its own model-selection
    instances (the report's random instances, of the validation split), with its test episodes
    (``test.json``, the score stage's) as ``evaluation.json``: the test split is reported, never
    chosen on.

    Any sweep can ship (the leaderboard's, or the longer runs of ``sweeps/generalists.yaml``): a
    shipped agent is replaced only by one at least as good on the validation instances (meeting
    the preset's target, then success rate, then mean time / t_opt: :func:`_rank`; the shipped one
    is played on them where its evaluation.json does not have them), so the folder keeps the best
    agent found."""
    import shlex
    import shutil

    from baselines.agent_io import META, WEIGHTS
    from baselines.policies import TRAINED_DIR, trained_folder
    from ftsolver.io import write_json_atomic

    trained_dir = trained_dir or TRAINED_DIR
    summary = read_json(os.path.join(out, "summary.json"))
    shipped = []
    for env_id, kw, preset in cells(spec):
        for algo in spec["algo"]:
            cands = []
            for e in summary:
                st = e["settings"]
                if (st["env"], st["env_kwargs"].get("task_distribution"), st["algo"]) != (env_id, preset, algo):
                    continue
                rep_path, val_path, test_path = (os.path.join(e["run"] or "", n)
                                                 for n in ("report.json", "validation.json", "test.json"))
                if e["status"] != "done" or not all(os.path.exists(p) for p in (rep_path, val_path, test_path)):
                    continue
                r = read_json(rep_path)["summary"]["random"]
                cands.append((_rank(preset, r), e))
            if not cands:
                continue
            _, e = max(cands, key=lambda c: c[0])
            st = e["settings"]
            dest = os.path.join(trained_dir, os.path.basename(trained_folder(env_id, ship_variant(preset, st),
                                                                             algo)))
            tmp = dest + ".tmp"
            shutil.rmtree(tmp, ignore_errors=True)
            os.makedirs(tmp)
            for name in (META, WEIGHTS, "env_kwargs.json", "report.json", "episode.png"):
                if os.path.exists(os.path.join(e["run"], name)):
                    shutil.copyfile(os.path.join(e["run"], name), os.path.join(tmp, name))
            val = read_json(os.path.join(e["run"], "validation.json"))
            test = read_json(os.path.join(e["run"], "test.json"))
            old_eval = os.path.join(dest, "evaluation.json")
            if os.path.exists(os.path.join(dest, META)):
                theirs = read_json(old_eval).get("validation") if os.path.exists(old_eval) else None
                if theirs is None or theirs.get("episodes") != val["summary"]["random"]["episodes"]:
                    from baselines.sweep import read_optima, split_evaluation

                    theirs = split_evaluation(dest, env_id, kw, val["summary"]["random"]["episodes"], "validation",
                                              read_optima(out, env_id, kw, "validation"))["summary"]["random"]
                if _rank(preset, theirs) > _split_key(val["summary"], preset):
                    shutil.rmtree(tmp, ignore_errors=True)
                    print(f"kept {os.path.relpath(dest, ROOT)}: better on the validation instances than "
                          f"{os.path.basename(e['run'])}")
                    continue
            write_json_atomic(os.path.join(tmp, "evaluation.json"), {
                "command": f".venv/bin/python -m benchmarks leaderboard --out {out} --spec "
                           f"{os.path.relpath(spec.get('path', SPEC), ROOT)} --stage ship "
                           f"(run {os.path.basename(e['run'])})",
                "split": "test", "summary": test["summary"], "episodes": test["episodes"],
                "validation": val["summary"]["random"],
                "note": "test split (baselines.protocol): reported, never chosen on; shipping chose on validation"})
            # each key=value one shell word (a list such as curriculum=[10, 3, 1] has spaces)
            env_args = " ".join(shlex.quote(f"{k}={v}") for k, v in st["env_kwargs"].items())
            hp = st.get("hp") or {}
            hp_args = (" --hp " + " ".join(shlex.quote(f"{k}={v!r}" if isinstance(v, str) else f"{k}={v}")
                                           for k, v in hp.items())
                       if hp else "")
            hp_note = (" but " + ", ".join(f"{k}={v}" for k, v in hp.items())) if hp else ""
            ev = spec["evaluation"]
            recipes = (os.path.relpath(spec["hyperparams"], ROOT) if spec.get("hyperparams")
                       else "baselines/hyperparams")
            extra = (f" --config {recipes}/{algo}.yml" if spec.get("hyperparams") else "") + \
                (f" --backend {spec['backend']}" if spec.get("backend", "sb3") != "sb3" else "")
            budget = (f"--timesteps {int(st['timesteps'])} " if st["timesteps"] is not None else "") + \
                (f"--time-budget {st['time_budget']:g} " if st["time_budget"] is not None else "")
            with open(os.path.join(tmp, "train.sh"), "w") as fh:
                fh.write(
                    "#!/usr/bin/env bash\n"
                    f"# The command that produced this agent (run from the repository root): {algo.upper()} with the\n"
                    f"# settings of {recipes}/{algo}.yml + ftgym.yml{hp_note}, on the {preset!r} task preset (a new\n"
                    f"# instance every episode, its parameters observed), {_budget_words(st)}; the best\n"
                    f"# of the {spec.get('name', 'sweep')} sweep's {len(cands)} run(s) on its own model-selection "
                    "instances.\n# Its test-split numbers are in evaluation.json.\n"
                    "set -euo pipefail\n"
                    f".venv/bin/python train.py --env {env_id} --algo {algo} --seed {st['seed']}{extra} --env-kwargs {env_args}{hp_args} \\\n"
                    f"  {budget}--eval-freq {ev['eval_freq']} "
                    f"--eval-episodes {ev['eval_episodes']} --random-instances {ev['random_instances']} \\\n"
                    f"  --checkpoint-freq {ev['checkpoint_freq']} --no-progress --out \"${{1:-runs/{os.path.basename(dest)}}}\"\n")
            shutil.rmtree(dest, ignore_errors=True)
            os.replace(tmp, dest)
            shipped.append(dest)
            print(f"shipped {os.path.relpath(dest, ROOT)} (seed {st['seed']})")
    return shipped


def _fmt(t, digits=3):
    return "-" if t is None else f"{t[0]:.{digits}f} [{t[1]:.{digits}f}, {t[2]:.{digits}f}]"


def _commands_line(cmd, history):
    """The header's account of the commands that made the runs (``DIR/history.json``) and of
    this statistics command."""
    if not history:
        return f"Command: `{cmd}`  "
    parts = []
    for h in history:
        p = f"`{h['command']}` ({h['wall_time_s'] / 60:.0f} min"
        if h.get("retrained") is not None:
            p += (f"; {len(h['retrained'])} of the {h['runs_total']} runs trained again: their training had "
                  f"bought under {h['fraction']:g} of their cell's median env steps per second, slowed by "
                  "other work on the cores")
        parts.append(p + ")")
    return "Commands: " + ", then ".join(parts) + f", then `{cmd}`.  "


def write_results(stats, spec, cmd, wall_s, results=RESULTS, history=()):
    """``leaderboard.md``, ``.json`` and the figures; ``history``: the entries of the runs'
    ``history.json`` (every command that trained, scored or retrained them, in order)."""
    from ftsolver.io import write_json_atomic

    history = list(history)
    os.makedirs(results, exist_ok=True)
    retrained = sorted({r["run"] for h in history for r in h.get("retrained", [])})
    write_json_atomic(os.path.join(results, "leaderboard.json"),
                      {"command": cmd, "machine": machine(), "wall_time_s": wall_s,
                       "time_budget_s": stats.get("time_budget"), **stats,
                       "commands": [h["command"] for h in history] + [cmd], "history": history,
                       "retrained": retrained})
    n_runs = len(cells(spec)) * len(spec["algo"]) * len(spec["seeds"])
    n_scored = sum(r["seeds"] for r in stats["rows"])
    L = ["# Leaderboard: generalists against the optimum", ""]
    if n_scored < n_runs:
        L += [f"**Partial: {n_scored} of the sweep's {n_runs} runs are finished and scored** (the sweep goes on "
              "by the same command; a cell's intervals are over the seeds it has so far).", ""]
    L += [_commands_line(cmd, history),
         f"Machine: {machine()['cpus']} CPUs, no GPU; training and scoring took {wall_s / 60:.0f} min.  ",
         f"Each run: {_run_budget(stats, spec)}, the hyperparameters of `baselines/hyperparams/<algo>.yml` and "
         "`ftgym.yml`, the instance's parameters observed.  Scores on "
         f"the first {spec['evaluation']['validation']} instances of the test split per cell (baselines.protocol), "
         "never seen in training, model selection or shipping.  Intervals: 95 % stratified bootstrap "
         f"over the training seeds ({REPS} replications, rliable).  time / t_opt of an episode that does not "
         "arrive is counted at its time limit (max_time / t_opt): an optimistic bound for agents that fail.", "",
         "| env | preset | policy | seeds | success | IQM time/t_opt | mean time/t_opt | env steps/run | target |",
         "|---|---|---|---|---|---|---|---|---|"]
    oracle = {(o["env"], o["preset"]): o for o in stats["oracle"]}
    for r in stats["rows"]:
        env = r["env"].split("/")[-1]
        o = oracle.get((r["env"], r["preset"]))
        if o and r["algo"] == spec["algo"][0]:
            L.append(f"| {env} | {r['preset']} | oracle (closed loop) | - | {o['success']:.2f} | {o['iqm']:.4f} | "
                     f"{o['mean']:.4f} | - | - |")
        if not r.get("seeds"):
            L.append(f"| {env} | {r['preset']} | {r['algo'].upper()} | 0 | no finished run | | | | |")
            continue
        t = r["target"]
        mark = "met" if r["target_met"] else "missed"
        steps = "-" if r["median_training_steps"] is None else f"{r['median_training_steps'] / 1e3:.0f}k"
        L.append(f"| {env} | {r['preset']} | {r['algo'].upper()} | {r['seeds']} | {_fmt(r['success'], 2)} | "
                 f"{_fmt(r['iqm'])} | {_fmt(r['mean'])} | {steps} | {mark} (>= {t['success']:.2f}, "
                 f"<= {t['mean_ratio']:.2f}) |")
    L += ["", "## Over all cells", "",
          f"Each algorithm's scores on all {len(cells(spec))} cells x {spec['evaluation']['validation']} test "
          "instances, per seed.", "",
          "| algorithm | seeds | episodes | success | IQM time/t_opt | mean time/t_opt |", "|---|---|---|---|---|---|"]
    for algo, o in stats["overall"].items():
        L.append(f"| {algo.upper()} | {o['seeds']} | {o['episodes']} | {_fmt(o['success'], 2)} | {_fmt(o['iqm'])} | "
                 f"{_fmt(o['mean'])} |")
    if stats["probability_of_improvement"]:
        L += ["", "Probability of improvement, P(X is faster than Y) on a cell (per-seed mean time / t_opt, "
              "Mann-Whitney, averaged over the cells):", "",
              "| X, Y | P(X < Y) [95 % CI] |", "|---|---|"]
        for k, v in stats["probability_of_improvement"].items():
            L.append(f"| {k.upper().replace(',', ', ')} | {_fmt(v)} |")
    where = os.path.relpath(os.path.abspath(results), ROOT)
    spec_arg = "" if os.path.abspath(spec.get("path", SPEC)) == os.path.abspath(SPEC) else \
        f"--spec {os.path.relpath(spec['path'], ROOT)} "
    L += ["", f"Every episode's score is in `{where}/leaderboard_scores.json`: `.venv/bin/python -m benchmarks "
          f"leaderboard {spec_arg}--stage stats --scores {where}/leaderboard_scores.json"
          f"{'' if where == 'results' else f' --results {where}'}` recomputes this page from it, without the runs."]
    L += ["", f"Figures: `{where}/leaderboard_profiles.png` (the fraction of test episodes with "
          f"time / t_opt <= x, per algorithm over all cells, with 95 % bands) and `{where}/leaderboard_cells.png` "
          "(IQM and success per cell with their intervals)."]
    with open(os.path.join(results, "leaderboard.md"), "w") as fh:
        fh.write("\n".join(L) + "\n")
    _figures(stats, results)


def _figures(stats, results):
    from ftsolver.plotting import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for algo, p in stats["profiles"].items():
        ax.plot(p["x"], p["fraction"], label=algo.upper())
        ax.fill_between(p["x"], p["lo"], p["hi"], alpha=0.2)
    ax.set(xlabel="x", ylabel="fraction of episodes with time / t_opt <= x", ylim=(0, 1.02),
           title="performance profiles (test instances, all cells)")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, os.path.join(results, "leaderboard_profiles.png"))
    plt.close(fig)
    rows = [r for r in stats["rows"] if r.get("seeds")]
    if not rows:
        return
    fig, ax = plt.subplots(1, 2, figsize=(12, 0.35 * len(rows) + 1.5), sharey=True)
    labels = [f"{r['env'].split('/')[-1].replace('-v0', '')} {r['preset']} {r['algo'].upper()}" for r in rows]
    y = np.arange(len(rows))
    for k, (field, name) in enumerate((("iqm", "IQM time / t_opt"), ("success", "success rate"))):
        v = np.array([r[field] for r in rows])
        ax[k].errorbar(v[:, 0], y, xerr=[v[:, 0] - v[:, 1], v[:, 2] - v[:, 0]], fmt="o", capsize=3)
        ax[k].set(xlabel=name)
        ax[k].grid(alpha=0.3)
    ax[0].axvline(1.0, color="k", lw=0.8)
    ax[0].set_yticks(y, labels, fontsize=7)
    ax[0].invert_yaxis()
    fig.tight_layout()
    save_figure(fig, os.path.join(results, "leaderboard_cells.png"))
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "leaderboard"), help="the runs' folder")
    ap.add_argument("--spec", default=SPEC, help="the sweep file")
    ap.add_argument("--time-budget", type=float, default=None,
                    help="seconds of training per run (default: the sweep file's)")
    ap.add_argument("--cpus", type=int, default=os.cpu_count(), help="parallel runs")
    ap.add_argument("--results", default=RESULTS, help="where leaderboard.md, .json and the figures go")
    ap.add_argument("--stage", choices=("all", "oracle", "sweep", "score", "stats", "ship"), default="all",
                    help="all = oracle, sweep, score and stats (score: play finished runs on the test instances, "
                         "and again on validation instances that changed); ship (separately) copies each "
                         "cell's chosen run (chosen on validation) into baselines/trained/")
    ap.add_argument("--fresh", action="store_true",
                    help="with the sweep stage: set aside Ray state in --out this installation cannot vouch for "
                         "(baselines.sweep --fresh; finished runs are reused)")
    ap.add_argument("--scores", default=None,
                    help="with --stage stats: compute the statistics from this per-episode scores file (the "
                         "committed results/leaderboard_scores.json) instead of the runs in --out")
    args = ap.parse_args(argv)
    from baselines.sweep import load_spec, run_sweep

    spec = load_spec(args.spec)
    spec["path"] = os.path.abspath(args.spec)
    t0 = time.time()
    timing = os.path.join(args.out, "wall_time.json")
    prior = read_json(timing) if os.path.exists(timing) else {}
    if args.stage in ("all", "oracle"):
        os.makedirs(args.out, exist_ok=True)
        stage_oracle(spec, args.out, args.cpus)
    unfinished = 0
    if args.stage in ("all", "sweep"):
        from baselines import run_folder

        entries = run_sweep(args.spec, args.out, cpus=args.cpus, verbose=0, time_budget=args.time_budget,
                            fresh=args.fresh)
        unfinished = sum(1 for e in entries if not (e.get("run") and run_folder.state(e["run"]).finished))
    if args.stage in ("all", "score"):
        stage_score(spec, args.out)
    if args.stage in ("oracle", "sweep", "score", "all"):
        from ftsolver.io import write_json_atomic

        prior[args.stage] = prior.get(args.stage, 0.0) + time.time() - t0
        write_json_atomic(timing, prior)
        log_command(args.out, args.stage, time.time() - t0)
    if args.stage == "all" and unfinished:
        # an interrupted sweep: its finished runs are scored, but a leaderboard of part of the
        # runs must not replace the committed one
        print(f"the sweep has {unfinished} unfinished run(s): run the same command again to go on; the "
              f"statistics in {args.results} are left as they are.", file=sys.stderr)
        return 3
    if args.stage in ("all", "stats"):
        from ftsolver.io import write_json_atomic

        if args.scores:  # the committed per-episode scores: no runs needed
            scores = read_json(args.scores, 64 * 2**20, what="leaderboard scores")
        else:
            scores = collect_scores(args.out, spec)
            write_json_atomic(os.path.join(args.results, "leaderboard_scores.json"), scores)
        stats = statistics_from_scores(scores, spec)
        stats["time_budget"] = args.time_budget or spec["time_budget"]
        history = read_history(args.out)
        # every command that made the runs, from their history; runs made before it existed
        # have only wall_time.json
        wall = sum(h["wall_time_s"] for h in history) if history else sum(prior.values())
        write_results(stats, spec, command(), wall, args.results, history=history)
        with open(os.path.join(args.results, "leaderboard.md")) as fh:
            print(fh.read())
    if args.stage == "ship":
        ship(args.out, spec)


if __name__ == "__main__":
    raise SystemExit(main())
