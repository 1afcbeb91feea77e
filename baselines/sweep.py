"""Sweeps on Ray Tune: every trial is one run of the training library.

    python -m baselines.sweep SWEEP.yaml --out DIR [--timesteps N] [--time-budget S] [--address ADDR] [--cpus K]

``SWEEP.yaml`` names what to train and on what (see ``sweeps/smoke.yaml``)::

    name: smoke                        # the Ray experiment's name (DIR/ray/<name>)
    env: ftgym/SlidingMass-v0          # an id, or a list: one grid axis
    algo: ppo                          # ppo | sac | td3, or a list: one grid axis
    seeds: [0, 1]                      # training seeds: one grid axis
    timesteps: 3000                    # env steps per trial (--timesteps overrides it), or one per
                                       # algorithm: {ppo: 3000000, sac: 300000, td3: 300000}
    backend: sb3                       # or jax (train.py --backend): every trial's
    time_budget: null                  # or seconds of training per trial (equal-time comparisons)
    env_kwargs: {task_distribution: {grid: [chapter, workspace]}, observe_params: true}
    hp:                                # the algorithm's and ftgym's hyperparameters
      learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
      n_steps: {grid: [64, 128]}
    samples: 1                         # random draws of the sampled entries per grid point
    evaluation: {eval_freq: 2000, eval_episodes: 2, random_instances: 0, validation: 100}
    cpus_per_trial: 1
    init: null                         # or an agent folder to start every trial from (train.py --init)

Any value of ``env_kwargs`` or ``hp`` may be ``{grid: [...]}`` (a grid axis) or one of
``{choice: [...]}``, ``{uniform: [lo, hi]}``, ``{loguniform: [lo, hi]}``, ``{randint: [lo, hi]}``
(drawn ``samples`` times).  Each trial trains into ``DIR/runs/<trial key>/`` through
:func:`baselines.training.main` (with checkpoints, resumed when the trial runs again), then
plays its shipped agent on ``validation`` random instances of the validation split
(:mod:`baselines.protocol`; ``validation.json``): the trial's score, on which a sweep's
choices are made.  No sweep reads the test split.  ``DIR/summary.json`` has one
entry per trial: its settings, success rate and time / t_opt.

By default a local Ray starts on this machine's cores (nothing to install or start by hand);
``--address auto`` or ``--address HOST:PORT`` joins a running cluster, whose nodes need ftgym
installed and ``DIR`` on a shared file system.  Run the same command again after an
interruption: the experiment is restored (``Tuner.restore``), finished trials are kept, and
an interrupted trial resumes from its newest training checkpoint.
"""

from __future__ import annotations

import argparse
import glob
import hashlib
import json
import os
import re
import sys

TOP_KEYS = {"name", "env", "algo", "seeds", "timesteps", "time_budget", "env_kwargs", "train_env_kwargs", "hp",
            "samples", "evaluation", "cpus_per_trial", "init", "backend", "hyperparams", "env_kwargs_per_env"}
EVAL_KEYS = {"eval_freq": 20_000, "eval_episodes": 5, "random_instances": 20, "validation": 0,
             "checkpoint_freq": 50_000}
SAMPLERS = ("grid", "choice", "uniform", "loguniform", "randint")
SETTINGS = ("env", "algo", "seed", "timesteps", "time_budget", "env_kwargs", "train_env_kwargs", "hp")  # of a trial


def _as_list(v):
    return list(v) if isinstance(v, (list, tuple)) else [v]


def _check_sampler(where: str, v):
    if isinstance(v, dict) and len(v) == 1 and next(iter(v)) not in SAMPLERS:
        import difflib

        near = difflib.get_close_matches(str(next(iter(v))), SAMPLERS, n=1, cutoff=0.6)
        if near:
            raise ValueError(f"{where}: {v!r}: no sampler {next(iter(v))!r}; did you mean {near[0]!r}? "
                             f"The samplers are {list(SAMPLERS)}.")
    if isinstance(v, dict) and len(v) == 1 and next(iter(v)) in SAMPLERS:
        kind, arg = next(iter(v.items()))
        if not isinstance(arg, list) or not arg:
            raise ValueError(f"{where}: {{{kind}: ...}} takes a non-empty list, got {arg!r}.")
        if kind in ("uniform", "loguniform", "randint") and (len(arg) != 2 or not arg[0] < arg[1]):
            raise ValueError(f"{where}: {{{kind}: [lo, hi]}} needs lo < hi, got {arg!r}.")
        if kind == "loguniform" and arg[0] <= 0:
            raise ValueError(f"{where}: {{loguniform: [lo, hi]}} needs lo > 0, got {arg!r}.")


def load_spec(path: str) -> dict:
    """The sweep file, validated: unknown keys, envs and algorithms are errors here, before
    Ray starts."""
    from ftsolver.io import read_yaml

    spec = read_yaml(path, what="sweep file") or {}
    name = _checked_top(path, spec)
    out = {"name": name,
           "env": _as_list(spec["env"]), "algo": _as_list(spec["algo"]), "seeds": _as_list(spec["seeds"]),
           "timesteps": spec.get("timesteps"), "time_budget": spec.get("time_budget"),
           "backend": spec.get("backend", "sb3"),
           "env_kwargs": dict(spec.get("env_kwargs") or {}), "train_env_kwargs": dict(spec.get("train_env_kwargs") or {}),
           "hp": dict(spec.get("hp") or {}), "samples": int(spec.get("samples", 1)),
           "cpus_per_trial": float(spec.get("cpus_per_trial", 1))}
    _check_runs(path, out)
    _take_env_kwargs_per_env(path, spec, out)
    _take_folders(path, spec, out)
    if out["samples"] < 1 or out["cpus_per_trial"] <= 0:
        raise ValueError(f"{path}: samples must be >= 1 and cpus_per_trial > 0.")
    out["evaluation"] = _evaluation(path, spec)
    for section in ("env_kwargs", "train_env_kwargs", "hp"):
        for k, v in out[section].items():
            _check_sampler(f"{path}: {section}.{k}", v)
    _check_settings(path, out)
    return out


def _checked_top(path: str, spec) -> str:
    """The sweep's name, once its top-level keys are known and of their kinds."""
    if not isinstance(spec, dict):
        raise ValueError(f"{path}: a mapping of settings, see sweeps/smoke.yaml.")
    unknown = sorted(set(spec) - TOP_KEYS)
    if unknown:
        raise ValueError(f"{path}: unknown keys {unknown}; the keys are {sorted(TOP_KEYS)}.")
    for k in ("env", "algo", "seeds"):
        if k not in spec:
            raise ValueError(f"{path}: {k!r} is required (see sweeps/smoke.yaml).")
    for k in ("env_kwargs", "train_env_kwargs", "hp", "evaluation"):
        if spec.get(k) is not None and not (isinstance(spec[k], dict) and all(isinstance(x, str) for x in spec[k])):
            raise ValueError(f"{path}: {k} must be a mapping of names to values, got {spec[k]!r}.")
    for k in ("env", "algo"):
        if not all(isinstance(x, str) for x in _as_list(spec[k])):
            raise ValueError(f"{path}: {k} {spec[k]!r}: a name or a list of names.")
    for k, lo in (("samples", 1), ("cpus_per_trial", 0)):
        v = spec.get(k, 1)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= lo or (k == "samples" and v != int(v)):
            raise ValueError(f"{path}: {k} {v!r} must be {'an integer >= 1' if k == 'samples' else 'a number > 0'}.")
    name = spec.get("name") or os.path.splitext(os.path.basename(path))[0]
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}", name):
        raise ValueError(f"{path}: name {name!r}: letters, digits, '_', '.' and '-' (a folder's name under DIR/ray), "
                         "not starting with '.' or '-'.")
    return name


def _check_runs(path: str, out: dict) -> None:
    """The envs, algorithms, seeds, budgets and backend of the runs."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the ids)
    from baselines.training import ALGOS, BACKENDS

    for k in ("env", "algo", "seeds"):
        if not out[k]:
            raise ValueError(f"{path}: {k} is empty; give at least one (see sweeps/smoke.yaml).")
    for e in out["env"]:
        if e not in gym.registry:
            raise ValueError(f"{path}: env {e!r} is not registered; ftgym has "
                             f"{sorted(k for k in gym.registry if k.startswith('ftgym/'))}.")
    for a in out["algo"]:
        if a not in ALGOS:
            raise ValueError(f"{path}: algo {a!r}; one of {list(ALGOS)}.")
    if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in out["seeds"]):
        raise ValueError(f"{path}: seeds {out['seeds']!r} must be non-negative integers.")
    budgets = out["timesteps"] if isinstance(out["timesteps"], dict) else {None: out["timesteps"]}
    if isinstance(out["timesteps"], dict) and sorted(budgets) != sorted(out["algo"]):
        raise ValueError(f"{path}: timesteps {out['timesteps']!r}: one budget per algorithm of the sweep, "
                         f"{out['algo']}.")
    for v in budgets.values():
        if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and 1 <= v <= 1e11):
            raise ValueError(f"{path}: timesteps {out['timesteps']!r} must be >= 1 (or left out: the YAML's budget).")
    if out["backend"] not in BACKENDS:
        raise ValueError(f"{path}: backend {out['backend']!r}; one of {list(BACKENDS)}.")
    if out["time_budget"] is not None and not (isinstance(out["time_budget"], (int, float)) and out["time_budget"] > 0):
        raise ValueError(f"{path}: time_budget {out['time_budget']!r} must be > 0 seconds.")


def _take_env_kwargs_per_env(path: str, spec: dict, out: dict) -> None:
    """``env_kwargs_per_env``: env arguments of one env only (an option the others do not have)."""
    per_env = spec.get("env_kwargs_per_env")
    if per_env is not None:
        if not isinstance(per_env, dict) or not all(isinstance(v, dict) and all(isinstance(k, str) for k in v)
                                                    for v in per_env.values()):
            raise ValueError(f"{path}: env_kwargs_per_env {per_env!r}: a mapping of env ids to mappings of names "
                             "to values.")
        stray = sorted(set(per_env) - set(out["env"]))
        if stray:
            raise ValueError(f"{path}: env_kwargs_per_env names {stray}, which the sweep does not train "
                             f"({out['env']}).")
        for e, kw in per_env.items():
            both = sorted(set(kw) & set(out["env_kwargs"]))
            if both:
                raise ValueError(f"{path}: env_kwargs_per_env[{e!r}] sets {both}, which env_kwargs sets for every env.")
            for k, v in kw.items():
                if isinstance(v, dict):
                    raise ValueError(f"{path}: env_kwargs_per_env[{e!r}].{k} {v!r}: plain values only (no grids).")
        out["env_kwargs_per_env"] = {e: dict(kw) for e, kw in per_env.items()}


def _take_folders(path: str, spec: dict, out: dict) -> None:
    """``hyperparams`` (a folder of zoo-format files, the sweep's recipes) and ``init`` (a warm
    start), made absolute."""
    hyper = spec.get("hyperparams")
    if hyper is not None:  # a folder of zoo-format files, <algo>.yml (+ ftgym.yml): the sweep's recipes
        if not isinstance(hyper, str) or not os.path.isdir(hyper):
            raise ValueError(f"{path}: hyperparams {hyper!r} is not a folder (relative to where the sweep is "
                             "started) of <algo>.yml files.")
        missing = [a for a in out["algo"] if not os.path.isfile(os.path.join(hyper, f"{a}.yml"))]
        if missing:
            raise ValueError(f"{path}: hyperparams {hyper!r} has no {', '.join(f'{a}.yml' for a in missing)}.")
        out["hyperparams"] = os.path.abspath(hyper)
    init = spec.get("init")
    if init is not None:  # a warm start (train.py --init), made absolute here: Ray runs trials elsewhere
        if not isinstance(init, str) or not os.path.exists(os.path.join(init, "agent.json")):
            raise ValueError(f"{path}: init {init!r} is not an agent folder (one with agent.json), "
                             "relative to where the sweep is started.")
        out["init"] = os.path.abspath(init)


def _evaluation(path: str, spec: dict) -> dict:
    """The ``evaluation`` section with its defaults (:data:`EVAL_KEYS`)."""
    ev = dict(spec.get("evaluation") or {})
    if "heldout" in ev:  # the deprecated name of evaluation.validation
        import warnings

        warnings.warn(f"{path}: evaluation.heldout is now evaluation.validation (instances of the validation "
                      "split, baselines.protocol); the old name will be removed", DeprecationWarning, stacklevel=3)
        ev["validation"] = ev.pop("heldout")
    bad = sorted(set(ev) - set(EVAL_KEYS))
    if bad:
        raise ValueError(f"{path}: unknown evaluation keys {bad}; they are {sorted(EVAL_KEYS)}.")
    for k, v in ev.items():
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 10**9:
            raise ValueError(f"{path}: evaluation.{k} {v!r} must be an integer in [0, 1e9].")
    return {k: int(ev.get(k, d)) for k, d in EVAL_KEYS.items()}


#: the most trials a sweep starts unless ``--max-trials`` says otherwise
MAX_TRIALS = 1000


def trial_count(spec: dict) -> int:
    """How many trials ``spec`` (:func:`load_spec`'s) asks for: the product of its grid axes
    (env, algo, seeds and every ``{grid: [...]}``) times ``samples``."""
    n = len(spec["env"]) * len(spec["algo"]) * len(spec["seeds"]) * spec["samples"]
    for section in ("env_kwargs", "train_env_kwargs", "hp"):
        for v in spec[section].values():
            if isinstance(v, dict) and len(v) == 1 and next(iter(v)) == "grid":
                n *= len(v["grid"])
    return n


def check_trial_count(path: str, spec: dict, max_trials: int = MAX_TRIALS) -> int:
    n = trial_count(spec)
    if n > max_trials:
        raise ValueError(f"{path} asks for {n} trials, more than {max_trials}: pass --max-trials {n} if you mean it, "
                         "or shrink its grid (env x algo x seeds x grid axes x samples).")
    return n


def _values(v) -> list:
    """The values a spec entry can take that are worth checking up front: every grid and
    choice value, the ends of a range."""
    if isinstance(v, dict) and len(v) == 1 and next(iter(v)) in SAMPLERS:
        kind, arg = next(iter(v.items()))
        if kind in ("grid", "choice"):
            return list(arg)
        return [arg[0], arg[1] - 1] if kind == "randint" else [arg[0], arg[1]]
    return [v]


def _combos(section: dict, limit: int = 64) -> list[dict]:
    """Settings of a section, one per combination of its entries' values (at most ``limit``:
    beyond that each value is checked once, with the others at their first)."""
    import itertools

    keys = list(section)
    vals = [_values(section[k]) for k in keys]
    n = 1
    for v in vals:
        n *= len(v)
    if n <= limit:
        return [dict(zip(keys, c)) for c in itertools.product(*vals)]
    first = {k: v[0] for k, v in zip(keys, vals)}
    return [first] + [{**first, k: x} for k, v in zip(keys, vals) for x in v[1:]]


def _check_settings(path: str, spec: dict) -> None:
    """What each trial would refuse, refused here, before Ray starts: the hyperparameters
    through the training library's own parser, the env arguments through ``gym.make``."""
    import gymnasium as gym

    from baselines.training import Args, config_path, load_hyperparams, split_hyperparams

    for env_id in spec["env"]:
        for kw in _combos({**env_kwargs_of(spec, env_id), **spec["train_env_kwargs"]}):
            try:
                gym.make(env_id, **kw).close()
            except (ValueError, TypeError) as exc:
                raise ValueError(f"{path}: {env_id} with env_kwargs {kw}: {exc}") from None
        for algo in spec["algo"]:
            base = load_hyperparams(config_path(Args(algo=algo, config=_config_file(spec, algo))), env_id, algo)
            for hp in _combos(spec["hp"]):
                try:
                    setup, rest = split_hyperparams({**base, **hp}, algo)
                    if spec.get("backend") == "jax":  # what the JAX backend refuses (baselines.jax_training)
                        from baselines.jax_training import check_setup

                        check_setup(algo, rest, setup)
                except ValueError as exc:
                    raise ValueError(f"{path}: {env_id} {algo} with hp {hp}: {exc}") from None


def env_kwargs_of(spec: dict, env_id: str | None = None) -> dict:
    """The env arguments of ``env_id`` in a spec, or of a trial's config (its own env): the
    sweep's ``env_kwargs`` and the env's ``env_kwargs_per_env``."""
    env_id = env_id or spec["env"]
    return {**spec["env_kwargs"], **(spec.get("env_kwargs_per_env") or {}).get(env_id, {})}


def _config_file(spec: dict, algo: str):
    """The hyperparameter file of ``algo`` in a spec's (or trial's) ``hyperparams`` folder;
    None: the training library's default (``baselines/hyperparams/<algo>.yml``)."""
    return os.path.join(spec["hyperparams"], f"{algo}.yml") if spec.get("hyperparams") else None


def _tune_value(v):
    from ray import tune

    if isinstance(v, dict) and len(v) == 1 and next(iter(v)) in SAMPLERS:
        kind, arg = next(iter(v.items()))
        if kind == "grid":
            return tune.grid_search(arg)
        if kind == "choice":
            return tune.choice(arg)
        return getattr(tune, kind)(*arg)
    return v


def param_space(spec: dict, out: str, timesteps=None, time_budget=None) -> dict:
    """The Tune search space of a spec: env, algo and seed are grid axes, and so is every
    ``{grid: [...]}`` entry."""
    from ray import tune

    return {
        "out": os.path.abspath(out), "env": tune.grid_search(spec["env"]), "algo": tune.grid_search(spec["algo"]),
        "seed": tune.grid_search(spec["seeds"]),
        "timesteps": int(timesteps) if timesteps else (
            {k: int(v) for k, v in spec["timesteps"].items()} if isinstance(spec["timesteps"], dict)
            else int(spec["timesteps"]) if spec["timesteps"] else None),
        "time_budget": float(time_budget) if time_budget else spec["time_budget"], "evaluation": spec["evaluation"],
        "env_kwargs": {k: _tune_value(v) for k, v in spec["env_kwargs"].items()},
        "train_env_kwargs": {k: _tune_value(v) for k, v in spec["train_env_kwargs"].items()},
        "hp": {k: _tune_value(v) for k, v in spec["hp"].items()},
        **({"init": spec["init"]} if spec.get("init") else {}),
        **({"hyperparams": spec["hyperparams"]} if spec.get("hyperparams") else {}),
        **({"env_kwargs_per_env": spec["env_kwargs_per_env"]} if spec.get("env_kwargs_per_env") else {}),
        **({"backend": spec["backend"]} if spec.get("backend", "sb3") != "sb3" else {}),
    }


def trial_key(config: dict) -> str:
    """The run folder's name of a trial: readable, and unique for its settings."""
    settings = {k: config[k] for k in SETTINGS}
    settings["env_kwargs"] = env_kwargs_of(config)  # with the env's own (env_kwargs_per_env)
    if config.get("init"):  # only then: the keys of the sweeps without it stay what they were
        settings["init"] = config["init"]
    if config.get("backend", "sb3") != "sb3":  # likewise
        settings["backend"] = config["backend"]
    if config.get("hyperparams"):  # likewise: the recipe files' contents, wherever the checkout lives
        from ftsolver.io import YAML_MAX_BYTES, read_bytes

        h = hashlib.sha1()
        for name in (f"{config['algo']}.yml", "ftgym.yml"):
            f = os.path.join(config["hyperparams"], name)
            h.update(name.encode() + (read_bytes(f, YAML_MAX_BYTES, what="recipe file") if os.path.exists(f) else b"-"))
        settings["hyperparams"] = h.hexdigest()
    digest = hashlib.sha1(json.dumps(settings, sort_keys=True, default=str).encode()).hexdigest()[:8]
    preset = config["env_kwargs"].get("task_distribution")
    parts = [config["env"].split("/")[-1], str(preset) if isinstance(preset, str) else None, config["algo"],
             f"s{config['seed']}", digest]
    return "__".join(p for p in parts if p)


def optima_name(env_id: str, env_kwargs: dict, split: str) -> str:
    """The file name of a task's optima on ``split`` (``DIR/optima/<name>.json``)."""
    from baselines.protocol import SPLITS

    if split not in SPLITS:
        raise ValueError(f"split={split!r}: one of {list(SPLITS)}.")
    digest = hashlib.sha1(json.dumps(env_kwargs, sort_keys=True, default=str).encode()).hexdigest()[:8]
    return f"{env_id.split('/')[-1]}__{digest}__{split}"


def optima_path(out: str, env_id: str, env_kwargs: dict, split: str) -> str:
    return os.path.join(out, "optima", optima_name(env_id, env_kwargs, split) + ".json")


def read_optima(out: str, env_id: str, env_kwargs: dict, split: str) -> tuple[dict, dict] | None:
    """``({seed: t_opt}, {seed: param_observation()})`` of a task's instances of ``split`` if
    solved already (by the leaderboard's oracle stage, :func:`write_optima`), else None."""
    path = optima_path(out, env_id, env_kwargs, split)
    if not os.path.exists(path):
        return None
    from ftsolver.io import read_json

    d = read_json(path, 256 * 2**20, within=os.path.join(out, "optima"), what="optima file")
    if not isinstance(d, dict) or not isinstance(d.get("t_opt"), dict):
        raise ValueError(f"{path} is not an optima file (an object with t_opt): remove it.")
    if d.get("env") != env_id or d.get("env_kwargs") != env_kwargs or d.get("split") != split:
        raise ValueError(f"{path} holds the optima of {d.get('env')} {d.get('env_kwargs')} on {d.get('split')}, not "
                         f"of {env_id} {env_kwargs} on {split}: remove it.")
    return ({int(k): float(v) for k, v in d["t_opt"].items()},
            {int(k): v for k, v in (d.get("params") or {}).items()})


def write_optima(out: str, env_id: str, env_kwargs: dict, split: str, t_opt: dict, params: dict,
                 extra: dict | None = None) -> str:
    from ftsolver.io import write_json_atomic

    path = optima_path(out, env_id, env_kwargs, split)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_json_atomic(path, {"env": env_id, "env_kwargs": env_kwargs, "split": split,
                             "t_opt": {str(k): v for k, v in t_opt.items()},
                             "params": {str(k): list(map(float, v)) for k, v in params.items()}, **(extra or {})})
    return path


def split_evaluation(folder: str, env_id: str, env_kwargs: dict, n: int, split: str,
                     optima: tuple | None = None) -> dict:
    """The agent in ``folder`` on the first ``n`` random instances of ``split``
    (:mod:`baselines.protocol`) or, for a run on a fixed instance, on that instance:
    per-episode time / t_opt.  ``optima``: the instances' optimal times and parameters where
    solved already (:func:`read_optima`)."""
    from baselines.evaluate import evaluate, is_randomized
    from baselines.policies import TrainedPolicy

    pol = TrainedPolicy.load(folder)
    if is_randomized(env_kwargs):
        t_opt, params = optima if optima is not None else (None, None)
        ev = evaluate(lambda env: pol, env_id, env_kwargs, 0, n, record_first=False, split=split,
                      optima=t_opt, optima_params=params)
    else:
        ev = evaluate(lambda env: pol, env_id, env_kwargs, 1, 0, record_first=False)
    eps = [{k: e[k] for k in ("seed", "instance", "time", "t_opt", "dt", "max_time", "ratio", "is_success")}
           for e in ev["episodes"]]
    return {"env": env_id, "env_kwargs": env_kwargs, "split": split if is_randomized(env_kwargs) else None,
            "episodes": eps, "summary": ev["summary"]}


def trial_timesteps(config: dict):
    """A trial's budget of env steps: the sweep's, or its algorithm's where it has one per algorithm."""
    t = config["timesteps"]
    return t.get(config["algo"]) if isinstance(t, dict) else t


def run_trial(config: dict) -> dict:
    """One trial: train (or resume, or reuse a finished run), evaluate on validation instances;
    returns the metrics (:func:`_tune_trial` reports them to Tune)."""
    from baselines.training import Args, main
    from ftsolver.io import write_json_atomic

    from baselines import run_folder

    run = os.path.join(config["out"], "runs", trial_key(config))
    ev = config["evaluation"]
    if config.get("backend") == "jax" and "xla_cpu_multi_thread_eigen" not in os.environ.get("XLA_FLAGS", ""):
        # trials run side by side, one core each: XLA's own thread pool would oversubscribe the
        # cores (set before JAX is first imported in this worker; a reused worker has it already)
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " --xla_cpu_multi_thread_eigen=false").strip()
    st = run_folder.state(run)
    if not st.finished:
        # the sweep owns its trials' folders: one interrupted before its first checkpoint
        # (a best model at most) has nothing to resume from and trains again
        restart = st.trained and not st.checkpointed
        main(Args(force=restart, env=config["env"], algo=config["algo"], seed=int(config["seed"]),
                  timesteps=trial_timesteps(config), backend=config.get("backend", "sb3"),
                  time_budget=config["time_budget"], out=run, resume=True, env_kwargs=env_kwargs_of(config),
                  train_env_kwargs=dict(config["train_env_kwargs"]), hp=dict(config["hp"]),
                  eval_freq=ev["eval_freq"], eval_episodes=ev["eval_episodes"],
                  random_instances=ev["random_instances"], checkpoint_freq=ev["checkpoint_freq"],
                  progress=False, tensorboard=False, init=config.get("init"),
                  config=_config_file(config, config["algo"])))
    if ev["validation"] and not os.path.exists(os.path.join(run, "validation.json")):
        kw = env_kwargs_of(config)
        write_json_atomic(os.path.join(run, "validation.json"),
                          split_evaluation(run, config["env"], kw, ev["validation"], "validation",
                                           read_optima(config["out"], config["env"], kw, "validation")))
    return run_metrics(run)


def run_metrics(run: str) -> dict:
    """A finished run's metrics: its training steps and time, and its success rate and mean
    time / t_opt on the validation instances where it has them (``validation.json``), else on
    the report's own instances (validation ones where it has random instances)."""
    from ftsolver.io import read_json

    report = read_json(os.path.join(run, "report.json"), within=run, what="report")
    kind = "random" if "random" in report["summary"] else "default"
    s = report["summary"][kind]
    vpath = os.path.join(run, "validation.json")
    if os.path.exists(vpath):
        held = read_json(vpath, within=run, what="validation evaluation")["summary"]
        kind, s = ("validation", held["random"]) if "random" in held else ("default", held["default"])
    return {"run": run, "training_steps": report["training_steps"], "wall_time_s": report["wall_time_s"],
            "success_rate": s["success_rate"], "mean_ratio": s["mean_ratio"], "instances": kind}


def _tune_trial(config: dict) -> None:
    """:func:`run_trial` as a Tune function trainable: reports its metrics once."""
    from ray import tune

    metrics = run_trial(config)
    tune.report({k: (-1.0 if v is None else v) if k == "mean_ratio" else v for k, v in metrics.items()})


def summarize(out: str, results=None) -> list:
    """``DIR/summary.json``: one entry per trial (its settings, status, success rate and
    time / t_opt), from Tune's results when given, else from the run folders alone."""
    from ftsolver.io import read_json, write_json_atomic

    entries = []
    if results is not None:
        for r in results:
            cfg = dict(r.config or {})
            entry = {"trial": os.path.basename(r.path) if r.path else None,
                     "status": "error" if r.error else "done",
                     "error": None if r.error is None else str(r.error).splitlines()[0][:500],
                     "settings": {k: cfg.get(k) for k in SETTINGS}}
            if cfg.get("env") and cfg.get("env_kwargs") is not None:
                entry["settings"]["env_kwargs"] = env_kwargs_of(cfg)
            m = r.metrics or {}
            entry.update({k: m.get(k) for k in ("run", "success_rate", "mean_ratio", "instances",
                                                "training_steps", "wall_time_s")})
            if entry["mean_ratio"] == -1.0:
                entry["mean_ratio"] = None
            if entry["run"] is None and cfg.get("out"):
                entry["run"] = os.path.join(cfg["out"], "runs", trial_key(cfg))
            entries.append(entry)
    else:  # from the run folders alone (an interrupted sweep: its finished runs count)
        for args_path in sorted(glob.glob(os.path.join(out, "runs", "*", "args.json"))):
            run = os.path.dirname(args_path)
            a = read_json(args_path, within=run, what="run arguments")
            entry = {"trial": None, "status": "unfinished", "error": None, "run": run,
                     "settings": {k: a.get(k) for k in SETTINGS},
                     "success_rate": None, "mean_ratio": None, "instances": None, "training_steps": None,
                     "wall_time_s": None}
            if os.path.exists(os.path.join(run, "report.json")):
                entry.update(status="done", **run_metrics(run))
            entries.append(entry)
    entries.sort(key=lambda e: (str(e["settings"]), e["trial"] or ""))
    write_json_atomic(os.path.join(out, "summary.json"), entries)
    return entries


def _signer(exp: str):
    """A Tune callback that signs the experiment folder (:mod:`baselines.signing`) after
    a step of the Tune loop in which any of its files changed, at most every 2 s (the loop
    steps many times a second; a folder walk each time is work the driver need not do): an
    interrupted sweep, even a killed one, leaves a folder this installation can restore,
    unless it was killed within 2 s of a change (then ``--fresh``)."""
    import time

    from ray.tune import Callback

    from baselines import signing

    class Sign(Callback):
        seen = None
        checked = 0.0

        def _snapshot(self):
            snap = []
            for root, _, files in os.walk(exp):
                for name in files:
                    if name != signing.SIGNATURE:
                        try:
                            st = os.stat(os.path.join(root, name))
                        except FileNotFoundError:
                            continue
                        snap.append((root, name, st.st_mtime_ns, st.st_size))
            return sorted(snap)

        def on_step_end(self, iteration, trials, **info):
            if time.monotonic() - self.checked < 2.0:
                return
            self.checked = time.monotonic()
            snap = self._snapshot()
            if snap != self.seen and os.path.isdir(exp):
                signing.sign(exp)
                self.seen = snap

    return Sign()


def _untrusted(exp: str, why: str) -> str:
    return (f"{exp} holds Ray Tune state that this installation did not write, or that changed since "
            f"({why}). Restoring it would unpickle it, which runs any code it holds, so it is not restored. "
            "Pass --fresh to set it aside (renamed, not deleted) and start the sweep's Ray state anew: finished "
            "trials in runs/ are reused and interrupted ones resume from their checkpoints.")


def run_sweep(spec_path: str, out: str, timesteps=None, address=None, cpus=None, verbose=1, time_budget=None,
              max_trials: int = MAX_TRIALS, fresh: bool = False) -> list:
    import time

    import ray
    from ray import tune

    from baselines import signing

    spec = load_spec(spec_path)
    n = check_trial_count(spec_path, spec, max_trials)
    out = os.path.abspath(out)
    exp = os.path.join(out, "ray", spec["name"])
    restore = tune.Tuner.can_restore(exp) if os.path.isdir(exp) else False
    if os.path.lexists(exp):
        why = signing.verify(exp) if os.path.isdir(exp) and not os.path.islink(exp) else "not a folder"
        if why is not None:
            if not fresh:
                raise ValueError(_untrusted(exp, why))
            aside = f"{exp}.set-aside-{time.strftime('%Y%m%d-%H%M%S')}"
            os.replace(exp, aside)
            print(f"--fresh: {exp} set aside as {aside} ({why})", file=sys.stderr)
            restore = False
    os.makedirs(out, exist_ok=True)
    print(f"sweep {spec['name']}: {n} trials" + (" (restoring)" if restore else ""), file=sys.stderr)
    os.environ.setdefault("RAY_CHDIR_TO_TRIAL_DIR", "0")  # trials use absolute paths; keep the cwd
    if address:
        ray.init(address=address, log_to_driver=verbose > 1)
    else:
        ray.init(num_cpus=cpus or os.cpu_count(), include_dashboard=False, log_to_driver=verbose > 1,
                 configure_logging=False)
    try:
        trainable = tune.with_resources(_tune_trial, {"cpu": spec["cpus_per_trial"]})
        if restore:  # signed by this installation and unchanged since (checked above)
            print(f"restoring the interrupted sweep in {exp} (finished trials are kept)", file=sys.stderr)
            tuner = tune.Tuner.restore(exp, trainable, resume_errored=True)
        else:
            tuner = tune.Tuner(trainable, param_space=param_space(spec, out, timesteps, time_budget),
                               tune_config=tune.TuneConfig(num_samples=spec["samples"]),
                               run_config=tune.RunConfig(name=spec["name"], storage_path=os.path.join(out, "ray"),
                                                         verbose=verbose, callbacks=[_signer(exp)]))
        try:
            results = tuner.fit()
        finally:  # however fit ends, the state it leaves is this installation's
            if os.path.isdir(exp):
                signing.sign(exp)
        entries = summarize(out, results)
    finally:
        ray.shutdown()
    return entries


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m baselines.sweep", description=__doc__.split("\n\n")[0])
    ap.add_argument("spec", help="the sweep file (YAML), e.g. sweeps/smoke.yaml")
    ap.add_argument("--out", required=True, help="the sweep's folder: runs/, ray/ and summary.json")
    ap.add_argument("--timesteps", type=int, default=None, help="env steps per trial (overrides the file's)")
    ap.add_argument("--time-budget", type=float, default=None,
                    help="seconds of training per trial (overrides the file's time_budget)")
    ap.add_argument("--address", default=None, help="join a running Ray cluster ('auto' or HOST:PORT) "
                                                    "instead of starting a local one")
    ap.add_argument("--cpus", type=int, default=None, help="CPUs of the local Ray (default: all cores)")
    ap.add_argument("--quiet", action="store_true", help="no trial table")
    ap.add_argument("--max-trials", type=int, default=MAX_TRIALS,
                    help=f"refuse a sweep of more trials than this (default {MAX_TRIALS})")
    ap.add_argument("--fresh", action="store_true",
                    help="set aside Ray state in --out that this installation cannot vouch for (renamed, not "
                         "deleted) and start anew; finished trials in --out/runs are reused")
    args = ap.parse_args(argv)
    if args.timesteps is not None and args.timesteps < 1:
        ap.error(f"--timesteps {args.timesteps}: must be >= 1")
    if args.time_budget is not None and not args.time_budget > 0:
        ap.error(f"--time-budget {args.time_budget}: must be > 0 seconds")
    if args.cpus is not None and args.cpus < 1:
        ap.error(f"--cpus {args.cpus}: must be >= 1")
    if args.max_trials < 1:
        ap.error(f"--max-trials {args.max_trials}: must be >= 1")
    if args.cpus is not None and args.address:
        ap.error(f"--cpus {args.cpus} sizes the local Ray; with --address {args.address} the cluster's own "
                 "CPUs are used (leave out one of the two)")
    try:
        entries = run_sweep(args.spec, args.out, args.timesteps, args.address, args.cpus, 0 if args.quiet else 1,
                            args.time_budget, max_trials=args.max_trials, fresh=args.fresh)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    bad = [e for e in entries if e["status"] != "done"]
    print(f"{len(entries)} trials, {len(bad)} failed; summary in {os.path.join(os.path.abspath(args.out), 'summary.json')}")
    for e in entries:
        s = e["settings"]
        mr = "-" if e["mean_ratio"] is None else f"{e['mean_ratio']:.4f}"
        sr = "-" if e["success_rate"] is None else f"{e['success_rate']:.2f}"
        print(f"  {s['env']:28s} {s['algo']:4s} seed {s['seed']:<3} success {sr:>5s}  t/t_opt {mr:>7s}  {e['status']}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
