"""Train PPO, SAC or TD3 on an ftgym env and measure it against the optimum (the training library).

    python train.py --env ftgym/SlidingMass-v0 [--algo ppo|sac|td3] [--timesteps N] [--seed S]
                    [--n-envs K] [--config FILE] [--out DIR] [--resume] [--time-budget SECONDS]
                    [--env-kwargs mu=0.3 ...] [--hp key=value ...]
    ftgym-train ...                  (the same command, installed with the package)

Reads the env's hyperparameters from ``baselines/hyperparams/<algo>.yml`` (rl-zoo format)
and ftgym's extras from ``ftgym.yml`` next to it (an env section there may hold a
sub-section per algorithm, e.g. ``sac: {curriculum: [1]}``); trains on the native vector env (one
process, batched physics) with the observation normalization, potential-based shaping,
action parameterization and curriculum of goal scales they ask for (each stage until the
deterministic policy reaches its goal set, or its share of the budget is spent);
evaluates periodically on the task itself (deterministic, with the success rate) and
keeps the best model; checkpoints (with the VecNormalize statistics and the curriculum
stage) so that ``--resume`` continues an interrupted run; and ends with the comparison:
every evaluation episode against its own optimum, the oracle alongside, written to
``DIR/report.json`` with figures, and printed as a table.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import glob
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ftsolver.checks import finite_real


ALGOS = ("ppo", "sac", "td3")
BACKENDS = ("sb3", "jax")
HYPERPARAMS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "hyperparams")


@dataclass
class Args:
    env: str = field(default="ftgym/SlidingMass-v0", metadata={"help": "registered env id"})
    algo: str = field(default="ppo", metadata={"help": "ppo | sac | td3"})
    backend: str = field(default="sb3", metadata={
        "help": "sb3 (stable-baselines3 on the numba envs) | jax (rejax on the JAX envs, compiled together: "
                "pip install 'ftgym[jax]'; baselines.jax_training says what differs)"})
    timesteps: int | None = field(default=None, metadata={"help": "total env steps (> 0; default: n_timesteps of the YAML)"})
    seed: int = field(default=0, metadata={"help": "seed of the training, the envs and the network"})
    n_envs: int | None = field(default=None, metadata={"help": "parallel sub-envs (>= 1; default: the YAML's n_envs)"})
    config: str | None = field(default=None, metadata={
        "help": "hyperparameter file (rl-baselines3-zoo format; default baselines/hyperparams/<algo>.yml; "
                "ftgym's extras are read from ftgym.yml in the same folder)"})
    out: str | None = field(default=None, metadata={"help": "run folder (default runs/<env>__<algo>__<seed>__<time>)"})
    time_budget: float | None = field(default=None, metadata={
        "help": "stop training after this many seconds of wall time, counted from the first training step "
                "(> 0; the run is then evaluated and shipped as usual): equal-time comparisons between algorithms"})
    resume: bool = field(default=False, metadata={"help": "continue from the newest readable checkpoint in --out"})
    init: str | None = field(default=None, metadata={
        "help": "start from the policy (and normalization statistics) of this agent folder, e.g. a "
                "shipped agent: fine-tuning, or a warm start on a wider task; the algorithm, the "
                "network and the observation layout must match (read in the safe format)"})
    force: bool = field(default=False, metadata={"help": "start afresh in an --out that holds a finished or "
                                                        "checkpointed run (its files are replaced)"})
    env_kwargs: dict = field(default_factory=dict, metadata={"help": "env constructor arguments, as key=value"})
    train_env_kwargs: dict = field(default_factory=dict, metadata={
        "help": "extra env arguments for training only, as key=value (e.g. looser pos_tol/vel_tol: a "
                "curriculum); evaluation and the report use --env-kwargs alone"})
    hp: dict = field(default_factory=dict, metadata={
        "help": "override hyperparameters of the YAML, as key=value (e.g. shaping=0 use_sde=True "
                "action_repeat=2 action_levels=3 action_gain=4 curriculum=[10,3,1])"})
    eval_freq: int = field(default=20_000, metadata={"help": "env steps between periodic evaluations"})
    eval_episodes: int = field(default=5, metadata={"help": "episodes per evaluation and in the final report"})
    random_instances: int = field(default=20, metadata={"help": "seeded random instances in the final report (randomized envs)"})
    checkpoint_freq: int = field(default=50_000, metadata={"help": "env steps between checkpoints"})
    progress: bool = field(default=True, metadata={"help": "show a progress bar"})
    tensorboard: bool = field(default=True, metadata={"help": "write TensorBoard logs to <out>/tb"})


def parse_args(argv=None) -> Args:
    # the help texts say their defaults where they have one worth saying: no formatter adding it again
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for f in dataclasses.fields(Args):
        name = "--" + f.name.replace("_", "-")
        default = f.default if f.default is not dataclasses.MISSING else None
        if f.type in ("bool", bool):
            ap.add_argument(name, action=argparse.BooleanOptionalAction, default=default, help=f.metadata["help"])
        elif f.name in ("env_kwargs", "train_env_kwargs", "hp"):
            ap.add_argument(name, nargs="*", default=[], metavar="KEY=VALUE", help=f.metadata["help"])
        else:
            typ = int if "int" in str(f.type) else float if "float" in str(f.type) else str
            kw = {"choices": ALGOS} if f.name == "algo" else {"choices": BACKENDS} if f.name == "backend" else {}
            ap.add_argument(name, type=typ, default=default, help=f.metadata["help"], **kw)
    ns = vars(ap.parse_args(argv))
    for name in ("env_kwargs", "train_env_kwargs", "hp"):
        kw = {}
        for item in ns[name]:
            if "=" not in item:
                ap.error(f"--{name.replace('_', '-')} {item!r}: use key=value")
            k, v = item.split("=", 1)
            if len(v) > 10_000:
                ap.error(f"--{name.replace('_', '-')} {k}=...: a value of {len(v)} characters; at most 10000")
            try:
                kw[k] = ast.literal_eval(v)
            except (ValueError, SyntaxError, TypeError):
                kw[k] = v
            except (RecursionError, MemoryError):
                ap.error(f"--{name.replace('_', '-')} {k}=...: nests too deeply")
        ns[name] = kw
    for name, lo in (("timesteps", 1), ("n_envs", 1), ("eval_freq", 1), ("eval_episodes", 1),
                     ("checkpoint_freq", 1), ("random_instances", 0)):
        v = ns[name]
        if v is not None and v < lo:
            ap.error(f"--{name.replace('_', '-')} {v}: must be >= {lo}")
    if ns["time_budget"] is not None and not ns["time_budget"] > 0:
        ap.error(f"--time-budget {ns['time_budget']}: must be > 0 seconds")
    return Args(**ns)


def config_path(args: Args) -> str:
    """The hyperparameter file of a run: ``--config``, else ``hyperparams/<algo>.yml``."""
    if args.algo not in ALGOS:
        raise ValueError(f"algo={args.algo!r}: one of {list(ALGOS)}.")
    return args.config or os.path.join(HYPERPARAMS_DIR, f"{args.algo}.yml")


def load_hyperparams(path: str, env_id: str, algo: str = "ppo") -> dict:
    """The env's section of the zoo-format file ``path`` plus, if present, the same
    section of ``ftgym.yml`` next to it (ftgym's extras: shaping, curriculum, ...), and
    that section's sub-section named ``algo`` on top."""
    from ftsolver.io import read_yaml

    allh = read_yaml(path, what="hyperparameter file") or {}
    if not isinstance(allh, dict):
        raise ValueError(f"{path}: a mapping of env ids to hyperparameters is expected.")
    if env_id not in allh:
        raise ValueError(f"{path} has no hyperparameters for {env_id!r}; add a section for it.")
    hp = dict(allh[env_id])
    extras = os.path.join(os.path.dirname(os.path.abspath(path)), "ftgym.yml")
    if os.path.exists(extras):
        ex = dict((read_yaml(extras, what="hyperparameter file") or {}).get(env_id) or {})
        per_algo = {a: ex.pop(a) for a in ALGOS if a in ex}
        hp.update(ex)
        hp.update(per_algo.get(algo) or {})
    return hp


@dataclass
class Setup:
    """What train.py takes from the hyperparameter files besides PPO's own arguments."""

    n_envs: int
    n_timesteps: float
    policy: str
    normalize: dict | None  # VecNormalize arguments, None = no normalization
    shaping: float
    shaping_kind: str
    log_features: bool
    action_repeat: int
    action_levels: int | None
    curriculum: list
    curriculum_success: float
    noise_type: str | None = None  # the zoo's exploration noise of off-policy algorithms
    noise_std: float = 0.1
    curriculum_kwargs: tuple = ()  # env arguments the curriculum scales with the goal (e.g. line_tol)
    explore_anneal: tuple | None = None  # (start fraction of the run, final exploration): see _anneal
    lr_anneal: tuple | None = None  # (start fraction of the run, final share of the learning rate): see _lr_anneal
    log_std_init: float = 0.0  # PPO's initial log std (policy_kwargs), where the annealing starts from
    stall_end: int = 0  # training episodes end as failures after this many decisions at an unchanged state
    action_gain: float = 1.0  # the env gets clip(gain * action): sharper switches (baselines.actions)
    # the shaping's discount: a number in (0, 1] or "matched" (the algorithm's gamma).  The shaping
    # adds gamma_s Phi(s') - Phi(s); only with gamma_s the algorithm's discount does it telescope in
    # the discounted return and leave the optimal policy alone (Ng, Harada and Russell 1999).  With
    # gamma_s = 1 (the default; every recipe shipped uses it) and gamma < 1 it adds (1/gamma - 1) sum gamma^t Phi_t, a
    # per-step cost on the goal errors, the rates among them: at gamma 0.98 and shaping 1 on the mass
    # about as large as the time cost itself, a premium on moving slowly.
    shaping_gamma: float | str = 1.0
    # a failure's cost in training: "lump", the env's -(max_time - time), or "discounted", what
    # waiting for the time limit costs under the algorithm's gamma (baselines.vec_env.SB3VecEnv's
    # failure_gamma), or a number g in (0, 1]: that cost under the discount g (between the two:
    # gamma <= g < 1).  With the lump and gamma < 1 failing costs far more than never arriving
    # (the arm at gamma 0.98: up to 2 against at most 0.25), a premium on crawling
    failure_cost: str | float = "lump"
    # the share of training resets that start at a random state of the instance's optimal motion
    # (the env's exploring_starts; evaluation always starts at rest): states near the goal at speed,
    # which a cautious policy never visits, so never learns to brake from
    exploring_starts: float = 0.0


FAILURE_COSTS = ("lump", "discounted")  # Setup.failure_cost

# numeric settings checked where they enter: (low, high, low inclusive, integer)
# the upper ends are caps against settings that would exhaust the machine (a typo's extra
# zeros): far beyond any run of this benchmark, far below what a 24 GiB machine survives
_NUMERIC = {
    "gamma": (0.0, 1.0, False, False), "gae_lambda": (0.0, 1.0, True, False), "clip_range": (0.0, math.inf, False, False),
    "ent_coef": (0.0, math.inf, True, False), "vf_coef": (0.0, math.inf, True, False),
    "max_grad_norm": (0.0, math.inf, False, False), "tau": (0.0, 1.0, False, False),
    "n_steps": (2, 2**20, True, True), "batch_size": (1, 2**20, True, True), "n_epochs": (1, 1000, True, True),
    "buffer_size": (1, 10**7, True, True), "learning_starts": (0, 10**10, True, True),
    "gradient_steps": (-1, 10**4, True, True), "train_freq": (1, 10**6, True, True),
    "policy_delay": (1, 10**4, True, True), "target_update_interval": (1, 10**9, True, True),
    "n_envs": (1, 1024, True, True), "n_timesteps": (1, 1e11, True, False),
    "shaping": (0.0, math.inf, True, False), "action_repeat": (1, 10_000, True, True),
    "action_levels": (2, 1025, True, True),
    "curriculum_success": (0.0, 1.0, False, False), "noise_std": (0.0, math.inf, True, False),
    "action_gain": (1.0, 1e6, True, False), "shaping_gamma": (0.0, 1.0, False, False),
    "failure_cost": (0.0, 1.0, False, False), "exploring_starts": (0.0, 1.0, True, False),
}
#: caps on the network and the rollout: weights of the hidden layers, transitions held at once
MAX_HIDDEN_WEIGHTS = 50_000_000
MAX_ROLLOUT = 2**24
# words a numeric setting may take instead of a number: shaping_gamma "matched" (the algorithm's
# gamma, under which the shaping telescopes in the discounted return; see Setup.shaping_gamma)
_WORDS = {"shaping_gamma": ("matched",), "failure_cost": FAILURE_COSTS}


def _check_numbers(hp: dict) -> None:
    """Each numeric setting a number in its range, else a ``ValueError`` naming it (a typo in
    ``--hp gamma=0.99x`` said "could not convert string to float"; gamma=1.5 trained)."""
    for k, (lo, hi, lo_in, integer) in _NUMERIC.items():
        if k not in hp:
            continue
        v = hp[k]
        if k == "ent_coef" and isinstance(v, str) and v.startswith("auto"):  # SAC's learned entropy weight
            continue
        if isinstance(v, str) and v in _WORDS.get(k, ()):
            continue
        if k == "train_freq" and isinstance(v, (list, tuple)):  # SB3's (n, "step" | "episode")
            v = v[0] if v else None
        ok = finite_real(v)
        if ok and integer:
            ok = float(v).is_integer()
        if ok:
            ok = (v >= lo if lo_in else v > lo) and v <= hi
        if not ok:
            low = f"{'>=' if lo_in else '>'} {lo:g}"
            want = (f"{'an integer' if integer else 'a number'} "
                    + (low if hi == math.inf else f"{low} and at most {hi:g}" if integer or hi > 1
                       else f"in {'[' if lo_in else '('}{lo:g}, {hi:g}]"))
            words = "".join(f' or "{w}"' for w in _WORDS.get(k, ()))
            raise ValueError(f"{k}={v!r}: need {want}{words}.")


def _check_network(policy_kwargs: dict) -> None:
    """``net_arch`` of ``policy_kwargs``: lists of layer widths in [1, 16384], at most 64
    layers, and at most :data:`MAX_HIDDEN_WEIGHTS` weights between the hidden layers."""
    from baselines.agent_io import check_net_arch

    arch = policy_kwargs.get("net_arch")
    if arch is None:
        return
    if isinstance(arch, tuple):
        arch = list(arch)
    try:
        check_net_arch(arch, "policy_kwargs")
    except ValueError as exc:
        raise ValueError(f"{exc} (e.g. net_arch=[256, 256] or dict(pi=[64, 64], vf=[64, 64]))") from None
    nets = list(arch.values()) if isinstance(arch, dict) else [arch]
    weights = sum(x * y for net in nets for x, y in zip(net[:-1], net[1:]))
    if weights > MAX_HIDDEN_WEIGHTS:
        raise ValueError(f"net_arch={arch}: {weights} weights between the hidden layers, more than "
                         f"{MAX_HIDDEN_WEIGHTS}; use narrower or fewer layers.")


def _check_kinds(hp: dict) -> None:
    """The non-numeric settings of the right kind, else a ``ValueError`` naming them."""
    def need(key, ok, want):
        if key in hp and not ok(hp[key]):
            raise ValueError(f"{key}={hp[key]!r}: {want}.")

    need("curriculum", lambda v: v is None or (isinstance(v, (list, tuple)) and v and all(finite_real(x) for x in v)),
         "a list of goal scales, finite numbers, e.g. [10, 3, 1] (1 = the task)")
    need("log_features", lambda v: isinstance(v, bool), "true or false")
    need("shaping_kind", lambda v: v in ("l1", "log"), 'one of "l1", "log"')
    need("policy", lambda v: v in ("MlpPolicy",), 'the policy class, "MlpPolicy"')
    need("policy_kwargs", lambda v: v is None or isinstance(v, (str, dict)),
         "a dict, or its text, e.g. dict(net_arch=[64, 64])")


NORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "epsilon")


def _normalize_setting(v) -> dict | None:
    """``normalize`` (the zoo's: false, true, or a dict or its text of VecNormalize's
    arguments) as VecNormalize's keyword arguments, or None for no normalization."""
    d = v
    if isinstance(v, str):
        try:
            d = ast.literal_eval(v)
        except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
            d = None
    if isinstance(d, bool):
        return {} if d else None
    if not isinstance(d, dict) or not all(k in NORMALIZE_KEYS for k in d) or not all(
            isinstance(x, bool) if k.startswith("norm") else (finite_real(x) and x > 0) for k, x in d.items()):
        raise ValueError(f"normalize={v!r}: true, false or a dict of VecNormalize's arguments {list(NORMALIZE_KEYS)}, "
                         "e.g. \"{'norm_obs': True, 'norm_reward': False}\".")
    return d


def _failure_gamma(failure_cost, gamma: float) -> float | None:
    """The discount a failure's cost is taken under (Setup.failure_cost): None for the lump."""
    if failure_cost == "lump":
        return None
    return float(gamma) if failure_cost == "discounted" else float(failure_cost)


def split_hyperparams(hp: dict, algo: str = "ppo") -> tuple[Setup, dict]:
    """The merged <algo>.yml + ftgym.yml section of an env -> (Setup, the keyword arguments of
    the algorithm), with the zoo's conventions (``normalize`` and ``policy_kwargs`` as
    strings, ``noise_type``/``noise_std`` for the exploration noise of SAC and TD3)."""
    from baselines.vec_env import check_stall_end

    hp = dict(hp)
    _check_numbers(hp)
    noise_type = hp.pop("noise_type", None)
    noise_std = float(hp.pop("noise_std", 0.1))
    if noise_type not in (None, "normal", "ornstein-uhlenbeck"):
        raise ValueError(f"noise_type={noise_type!r}: 'normal' or 'ornstein-uhlenbeck' (or none).")
    if noise_type and algo == "ppo":
        raise ValueError("noise_type is an off-policy setting (sac, td3); PPO explores with its own Gaussian.")
    _check_kinds(hp)
    levels = hp.pop("action_levels", None)
    shaping_gamma = hp.pop("shaping_gamma", 1.0)  # "matched" or a number (checked above)
    failure_cost = hp.pop("failure_cost", "lump")  # a word of FAILURE_COSTS or a number (checked above)
    normalize = hp.pop("normalize", False)
    setup = Setup(
        n_envs=int(hp.pop("n_envs", 8)), n_timesteps=float(hp.pop("n_timesteps", 1e5)),
        policy=hp.pop("policy", "MlpPolicy"),
        normalize=_normalize_setting(normalize),
        shaping=float(hp.pop("shaping", 0.0)), shaping_kind=str(hp.pop("shaping_kind", "l1")),
        log_features=bool(hp.pop("log_features", False)), action_repeat=int(hp.pop("action_repeat", 1)),
        action_levels=int(levels) if levels else None,
        curriculum=[float(x) for x in (hp.pop("curriculum", None) or [1.0])],
        curriculum_success=float(hp.pop("curriculum_success", 0.8)), noise_type=noise_type, noise_std=noise_std,
        curriculum_kwargs=_names("curriculum_kwargs", hp.pop("curriculum_kwargs", None)),
        explore_anneal=_anneal_setting(hp.pop("explore_anneal", None), algo, noise_type),
        lr_anneal=_lr_anneal_setting(hp.pop("lr_anneal", None)),
        stall_end=check_stall_end(hp.pop("stall_end", 0)), action_gain=float(hp.pop("action_gain", 1.0)),
        shaping_gamma=shaping_gamma if isinstance(shaping_gamma, str) else float(shaping_gamma),
        failure_cost=failure_cost if isinstance(failure_cost, str) else float(failure_cost),
        exploring_starts=float(hp.pop("exploring_starts", 0.0)))
    if any(not (x > 0) for x in setup.curriculum):
        raise ValueError(f"curriculum={setup.curriculum}: give positive goal scales, e.g. [10, 3, 1] (1 = the task).")
    if isinstance(hp.get("policy_kwargs"), str):  # the zoo's convention, parsed without eval
        from baselines.agent_io import parse_policy_kwargs

        hp["policy_kwargs"] = parse_policy_kwargs(hp["policy_kwargs"])
    if isinstance(hp.get("policy_kwargs"), dict):
        _check_network(hp["policy_kwargs"])
        setup.log_std_init = float(hp["policy_kwargs"].get("log_std_init", 0.0))
    if "n_steps" in hp and int(hp["n_steps"]) * setup.n_envs > MAX_ROLLOUT:
        raise ValueError(f"n_steps={hp['n_steps']} x n_envs={setup.n_envs}: more than {MAX_ROLLOUT} transitions "
                         "in one rollout; lower one of them.")
    if setup.action_levels and algo != "ppo":
        raise ValueError(f"action_levels={setup.action_levels} needs discrete actions, which {algo.upper()} "
                         "does not take: drop action_levels or use --algo ppo.")
    if setup.lr_anneal and not isinstance(hp.get("learning_rate", 0.0), (int, float)):
        raise ValueError(f"lr_anneal={list(setup.lr_anneal)} with learning_rate={hp['learning_rate']!r}: lr_anneal "
                         "scales a constant learning rate; give a number.")
    if setup.action_levels and setup.explore_anneal:
        raise ValueError("explore_anneal caps a Gaussian's log std; with action_levels the actions are discrete: "
                         "drop one of them.")
    if setup.action_levels and setup.action_gain != 1.0:
        raise ValueError(f"action_gain={setup.action_gain:g} scales a Box action; with action_levels the actions are "
                         "discrete levels: drop one of them.")
    if setup.action_levels and hp.get("use_sde"):
        raise ValueError("use_sde=True needs Box actions: drop action_levels or use_sde.")
    if setup.action_levels and isinstance(hp.get("policy_kwargs"), dict):
        hp["policy_kwargs"].pop("log_std_init", None)  # a Gaussian's parameter
    return setup, hp


def _start_final(name: str, v, example: str) -> tuple | None:
    """An anneal setting ``[start, final]`` (a list, or its text) as two floats; None where it
    is off (None or False); a ``ValueError`` with ``example`` otherwise."""
    if v is None or v is False:
        return None
    try:
        start, final = (float(x) for x in (ast.literal_eval(v) if isinstance(v, str) else v))
    except (TypeError, ValueError, SyntaxError, OverflowError, RecursionError, MemoryError):
        raise ValueError(f"{name}={v!r}: give [start, final], e.g. {example}.") from None
    return start, final


def _anneal_setting(v, algo: str, noise_type) -> tuple | None:
    """``explore_anneal=[start, final]`` validated: ``start`` in [0, 1), for PPO ``final`` a log std,
    for TD3 and SAC with ``noise_type`` the final standard deviation of the action noise."""
    pair = _start_final("explore_anneal", v, "[0.5, -3.0] (from half the run, PPO's log std down to -3)")
    if pair is None:
        return None
    start, final = pair
    if not 0.0 <= start < 1.0 or not math.isfinite(final):
        raise ValueError(f"explore_anneal={v!r}: start must lie in [0, 1) (a fraction of the run) and final "
                         "be finite.")
    if algo == "ppo":
        return start, final
    if not noise_type:
        raise ValueError(f"explore_anneal with --algo {algo} anneals the action noise: set noise_type "
                         "(normal or ornstein-uhlenbeck) and noise_std, or drop explore_anneal (SAC's own "
                         "exploration is its entropy target).")
    if final < 0:
        raise ValueError(f"explore_anneal={v!r}: for {algo.upper()} final is the noise's standard deviation, "
                         ">= 0.")
    return start, final


def _lr_anneal_setting(v) -> tuple | None:
    """``lr_anneal=[start, final]`` validated: ``start`` in [0, 1) (a fraction of the run),
    ``final`` in [0, 1] (the share of the learning rate left at the end)."""
    pair = _start_final("lr_anneal", v, "[0.0, 0.1] (from the start of the run, the learning rate down to a "
                        "tenth at its end)")
    if pair is None:
        return None
    start, final = pair
    if not 0.0 <= start < 1.0 or not 0.0 <= final <= 1.0:
        raise ValueError(f"lr_anneal={v!r}: start must lie in [0, 1) (a fraction of the run) and final in [0, 1] "
                         "(a share of the learning rate).")
    return start, final


def anneal_value(progress: float, start: float, initial: float, final: float) -> float:
    """The annealed setting (exploration, learning rate) at ``progress`` (the fraction of the
    run done): ``initial`` until ``start``, then linearly to ``final`` at the end of the run."""
    if progress <= start:
        return initial
    f = min(1.0, (progress - start) / (1.0 - start))
    return initial + (final - initial) * f


def _anneal(algo: str, setup: Setup, progress):
    """A callback that anneals exploration late in the run (``explore_anneal=[start, final]``).

    Why: a policy evaluated deterministically can sit at a fixed point that the stochastic policy
    of training always leaves by its noise (the mass at rest inside its friction band short of
    the goal, ``results/failure_modes.md``), so training never pays for it.  With less noise late
    in the run, training plays what evaluation plays.  PPO: the learned log std is capped at
    ``anneal_value(progress, start, log_std_init, final)`` before every rollout (with gSDE it caps
    the log std of the noise weights); TD3 and SAC: the action noise's standard deviation follows
    ``anneal_value(progress, start, noise_std, final)``.  ``progress()`` is the fraction of the
    run done (wall time over ``--time-budget``, else steps over ``--timesteps``), so a resumed run
    continues the same schedule."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    start, final = setup.explore_anneal

    class Anneal(BaseCallback):
        def _on_rollout_start(self) -> None:
            p = progress(self.model)
            if algo == "ppo":
                cap = anneal_value(p, start, setup.log_std_init, final)
                with torch.no_grad():
                    self.model.policy.log_std.clamp_(max=cap)
            else:
                sigma = anneal_value(p, start, setup.noise_std, final)
                noise = self.model.action_noise
                for n in getattr(noise, "noises", None) or [noise]:  # SB3 vectorizes it for n_envs > 1
                    n._sigma = sigma * np.ones_like(n._sigma)

        def _on_step(self) -> bool:
            return True

    return Anneal()


def _lr_anneal(setup: Setup, learning_rate: float, progress):
    """A callback that anneals the learning rate (``lr_anneal=[start, final]``): before every
    rollout the rate of the next update is ``anneal_value(progress, start, learning_rate,
    final * learning_rate)``, ``progress()`` the fraction of the run done (wall time over
    ``--time-budget``, else steps over ``--timesteps``; SB3's own schedules count steps over
    ``total_timesteps``, which a time budget never reaches).  Why: a constant rate keeps
    moving a policy that has converged (the periodic evaluations of the arm's workspace
    generalist swung between 0.4 and 1.0 success over its last 15M steps); a rate that
    falls to a share of itself lets the last model settle, as CleanRL's PPO does by
    default (to zero).  Measured there: 78 of 100 held-out instances on seed 1 against 76
    without, 68 on seed 2 (``sweeps/generalists_arm_ws18.yaml``, ``ws19``): within the
    seeds' spread."""
    from stable_baselines3.common.callbacks import BaseCallback

    start, final = setup.lr_anneal

    class LrAnneal(BaseCallback):
        def _on_rollout_start(self) -> None:
            lr = anneal_value(progress(self.model), start, learning_rate, final * learning_rate)
            self.model.lr_schedule = lambda _: lr

        def _on_step(self) -> bool:
            return True

    return LrAnneal()


def _names(key: str, v) -> tuple:
    """A list of env argument names from the YAML or ``--hp`` (a list, or one name)."""
    if v is None or v == []:
        return ()
    if isinstance(v, str):  # --hp curriculum_kwargs=line_tol or =[line_tol,other]
        v = [n.strip().strip("\"'") for n in v.strip().removeprefix("[").removesuffix("]").split(",") if n.strip()]
    names = v
    if not isinstance(names, (list, tuple)) or not all(isinstance(n, str) and n.isidentifier() for n in names):
        raise ValueError(f"{key}={v!r}: give a list of env argument names, e.g. [line_tol].")
    return tuple(names)


def curriculum_bases(env_id: str, env_kwargs: dict, names) -> dict:
    """The task's values of the env arguments ``names`` that the curriculum scales with the
    goal scale (``curriculum_kwargs``): from ``env_kwargs``, else the env's default (its
    attribute of that name).  A ``ValueError`` names an argument the env does not have or
    that is not a positive number."""
    if not names:
        return {}
    import gymnasium as gym

    import envs  # noqa: F401

    u = gym.make(env_id, **env_kwargs).unwrapped
    out = {}
    for n in names:
        v = env_kwargs.get(n, getattr(u, n, None))
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (v > 0) or not np.isfinite(v):
            raise ValueError(f"curriculum_kwargs names {n!r}, which {env_id} has not as a positive number "
                             f"(found {v!r}): name a tolerance of the env, e.g. line_tol for ftgym/TwoLinkLine-v0.")
        out[n] = float(v)
    return out


def stage_env_kwargs(env_kwargs: dict, scale: float, bases: dict) -> dict:
    """The env arguments of a curriculum stage of goal scale ``scale``: the goal tolerances
    multiplied (``goal_scale``), and so each argument of ``bases`` (its task value, see
    :func:`curriculum_bases`).  Scale 1 is the task itself."""
    kw = dict(env_kwargs)
    if scale != 1.0:
        kw["goal_scale"] = scale * float(kw.get("goal_scale", 1.0))
        kw.update({k: scale * v for k, v in bases.items()})
    return kw


def training_env_kwargs(env_kwargs: dict, setup: Setup, training: bool) -> dict:
    """The env arguments of a training env (``training``) or of an evaluation env: training
    envs get ``setup.exploring_starts`` where it is on; evaluation always starts at rest."""
    if training and setup.exploring_starts:
        return {**env_kwargs, "exploring_starts": setup.exploring_starts}
    return dict(env_kwargs)


def make_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict, shaping: float, gamma: float,
             normalize: dict | None, training: bool = True, shaping_kind: str = "l1", log_feats: bool = False,
             action_repeat: int = 1, action_levels: int | None = None, stall_end: int = 0,
             action_gain: float = 1.0, shaping_gamma: float = 1.0, failure_gamma: float | None = None):
    """The wrapper stack, top to bottom: VecNormalize(VecLogFeatures?(VecPotentialShaping(
    VecDiscreteActions? or VecActionGain?(VecMonitor(SB3VecEnv(native vector env, action_repeat)))))).  Path
    control of the arm and RobotPath-v0's MuJoCo physics have no native vector env: DummyVecEnv of
    Monitor-wrapped single envs there.  ``stall_end`` and ``failure_gamma`` (training envs only): see
    :class:`baselines.vec_env.SB3VecEnv`."""
    import gymnasium as gym
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

    import envs  # noqa: F401
    from baselines.actions import ActionRepeat, VecActionGain, VecDiscreteActions
    from baselines.shaping import VecLogFeatures, VecPotentialShaping, goal_spec
    from baselines.vec_env import DiscountedFailure, SB3VecEnv

    try:
        native = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs)
    except (ValueError, gym.error.Error):  # (the arm's path control; an env without a native vector env)
        native = None
    if native is not None:
        venv = VecMonitor(SB3VecEnv(native, action_repeat, stall_end if training else 0,
                                    failure_gamma if training else None),
                          info_keywords=("is_success",))
    else:
        if stall_end and training:
            raise ValueError(f"stall_end={stall_end} needs a native vector env, which {env_id} with {env_kwargs} "
                             "has not (the arm's path control): drop stall_end.")
        def single(i):
            e = gym.make(env_id, **env_kwargs)
            e = ActionRepeat(e, action_repeat) if action_repeat > 1 else e
            if failure_gamma is not None and training:
                e = DiscountedFailure(e, failure_gamma, action_repeat * e.unwrapped.dt)
            return Monitor(e, info_keywords=("is_success",))
        venv = DummyVecEnv([lambda i=i: single(i) for i in range(n_envs)])
    venv.seed(seed)
    if action_levels:
        venv = VecDiscreteActions(venv, action_levels)
    elif action_gain != 1.0:
        venv = VecActionGain(venv, action_gain)
    goal = goal_spec(gym.make(env_id, **env_kwargs)) if (shaping or log_feats) else None
    if shaping:
        if shaping_kind == "position":
            venv = VecPotentialShaping(venv, goal["position_dims"], shaping, gamma=shaping_gamma, kind="l1")
        else:
            venv = VecPotentialShaping(venv, goal["goal_dims"], shaping, gamma=shaping_gamma, kind=shaping_kind,
                                       tol=goal["tol"])
    if log_feats:
        venv = VecLogFeatures(venv, goal["goal_dims"], goal["tol"])
    if normalize is not None:
        venv = VecNormalize(venv, gamma=gamma, training=training, **normalize)
    return venv


def _checkpoints(folder):
    """``[(steps, folder)]`` of the run's checkpoints, oldest first."""
    found = []
    for p in glob.glob(os.path.join(folder, "checkpoints", "step_*")):
        m = re.search(r"step_(\d+)$", p)
        if m and os.path.isdir(p):
            found.append((int(m.group(1)), p))
    return sorted(found)


REPLAY_FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _torch_state(model) -> dict:
    """Everything SB3 saves with ``torch.save`` besides the policy: the optimizers' state
    dicts and tensors such as SAC's ``log_ent_coef`` (plain tensors and containers)."""
    from stable_baselines3.common.save_util import recursive_getattr

    from baselines.sb3_compat import torch_save_params

    dicts, variables = torch_save_params(model)
    out = {name: recursive_getattr(model, name).state_dict() for name in dicts if name != "policy"}
    out.update({name: recursive_getattr(model, name).detach().clone() for name in variables})
    return out


def _load_torch_state(model, state: dict) -> None:
    import torch
    from stable_baselines3.common.save_util import recursive_getattr

    from baselines.sb3_compat import torch_save_params

    dicts, variables = torch_save_params(model)
    missing = [n for n in [*dicts, *variables] if n != "policy" and n not in state]
    if missing:
        raise ValueError(f"the checkpoint lacks {missing}: it was written by another algorithm.")
    for name in dicts:
        if name != "policy":
            recursive_getattr(model, name).load_state_dict(state[name])
    with torch.no_grad():
        for name in variables:
            recursive_getattr(model, name).copy_(state[name])


def _save_replay(model, path: str) -> None:
    """The filled part of an off-policy replay buffer as ``.npz`` (arrays only, no pickle)."""
    rb = model.replay_buffer
    n = rb.buffer_size if rb.full else rb.pos
    arrays = {k: getattr(rb, k)[:n] for k in REPLAY_FIELDS if getattr(rb, k, None) is not None}
    with open(path, "wb") as fh:
        np.savez(fh, pos=np.int64(rb.pos), full=np.bool_(rb.full), **arrays)


def _load_replay(model, path: str) -> None:
    """A replay buffer of :func:`_save_replay` into ``model``'s.  Before any array is read,
    the archive's members (their sizes in its directory) and each array's header (the shape
    numpy would allocate) are checked against this run's buffer: a hostile file cannot make
    the loader allocate more than the buffer itself."""
    import zipfile

    from ftsolver.io import check_file

    rb = model.replay_buffer
    limit = sum(getattr(rb, k).nbytes for k in REPLAY_FIELDS if getattr(rb, k, None) is not None) + 2**20
    check_file(path, limit + 2**20, what="replay buffer")
    try:
        with zipfile.ZipFile(path) as zf:
            infos = zf.infolist()
            if len(infos) > 16 or sum(i.file_size for i in infos) > limit:
                raise ValueError(f"{path}: {len(infos)} arrays of {sum(i.file_size for i in infos)} bytes in all, "
                                 f"more than this run's replay buffer holds ({limit} bytes).")
            for info in infos:
                with zf.open(info) as fh:
                    try:
                        version = np.lib.format.read_magic(fh)
                        read_header = {(1, 0): np.lib.format.read_array_header_1_0,
                                       (2, 0): np.lib.format.read_array_header_2_0}.get(version)
                        if read_header is None:
                            raise ValueError(f"array format {version}")
                        shape, _, dtype = read_header(fh)
                    except (ValueError, TypeError, SyntaxError) as exc:
                        raise ValueError(f"{path}: {info.filename} is not an array ({exc}).") from None
                if int(np.prod(shape, dtype=object)) * dtype.itemsize > info.file_size:
                    raise ValueError(f"{path}: {info.filename} claims an array of shape {shape}, larger than "
                                     f"its {info.file_size} bytes.")
    except zipfile.BadZipFile:
        raise ValueError(f"{path} is not a replay buffer (an .npz archive).") from None
    with np.load(path, allow_pickle=False) as z:
        n = z["observations"].shape[0]
        if n > rb.buffer_size or z["observations"].shape[1:] != rb.observations.shape[1:]:
            raise ValueError(f"{path}: a replay buffer of shape {z['observations'].shape} does not fit "
                             f"this run's ({rb.observations.shape}).")
        for k in REPLAY_FIELDS:
            if k in z.files and getattr(rb, k, None) is not None:
                getattr(rb, k)[:n] = z[k]
        rb.pos, rb.full = int(z["pos"]), bool(z["full"])


def _save_checkpoint(model, venv, folder, spec, algo="ppo"):
    """A checkpoint in the safe format (see :mod:`baselines.agent_io`): the policy's weights,
    the optimizers' states (tensors, read back with ``weights_only=True``), the counters, the
    normalization statistics and, for SAC and TD3, the replay buffer (``replay.npz``).
    Written into a temporary folder, then renamed."""
    import shutil

    import torch

    from baselines.agent_io import normalization_to_json, save_agent
    from baselines.sb3_compat import gradient_updates
    from ftsolver.io import write_json_atomic

    parent, name = os.path.split(folder)
    tmp = os.path.join(parent, ".tmp-" + name)
    shutil.rmtree(tmp, ignore_errors=True)
    save_agent(tmp, model.policy, algo, normalization_to_json(venv), spec)
    torch.save(_torch_state(model), os.path.join(tmp, "optimizer.pt"))
    if getattr(model, "replay_buffer", None) is not None:
        _save_replay(model, os.path.join(tmp, "replay.npz"))
    write_json_atomic(os.path.join(tmp, "state.json"),
                      {"num_timesteps": int(model.num_timesteps), "n_updates": gradient_updates(model), "algo": algo})
    shutil.rmtree(folder, ignore_errors=True)
    os.replace(tmp, folder)


def _load_checkpoint(model, venv, folder):
    """Put a checkpoint of :func:`_save_checkpoint` into a freshly built ``model`` (and its
    VecNormalize ``venv``); raises if any part is missing or unreadable."""
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    from baselines.agent_io import apply_normalization, load_agent
    from baselines.sb3_compat import set_gradient_updates
    from ftsolver.io import check_file, read_json

    policy, meta = load_agent(folder)
    state = read_json(os.path.join(folder, "state.json"), 2**16, within=folder)
    if not isinstance(state, dict) or not all(isinstance(state.get(k), int) and not isinstance(state.get(k), bool)
                                              and 0 <= state[k] <= 10**12 for k in ("num_timesteps", "n_updates")):
        raise ValueError(f"{folder}/state.json: num_timesteps and n_updates must be counts.")
    check_file(os.path.join(folder, "optimizer.pt"), 2**30, within=folder, what="optimizer state")  # a regular file
    opt = torch.load(os.path.join(folder, "optimizer.pt"), weights_only=True)
    if set(opt) == {"state", "param_groups"}:
        opt = {"policy.optimizer": opt}  # a PPO checkpoint of ftgym 0.2: the policy's optimizer alone
    model.policy.load_state_dict(policy.state_dict())
    _load_torch_state(model, opt)
    if getattr(model, "replay_buffer", None) is not None:
        rp = os.path.join(folder, "replay.npz")
        if os.path.exists(rp):
            _load_replay(model, rp)
        else:
            print(f"--resume: {folder} has no replay buffer; the run goes on with an empty one", file=sys.stderr)
    model.num_timesteps = int(state["num_timesteps"])
    set_gradient_updates(model, int(state["n_updates"]))
    norm = meta.get("normalization")
    if isinstance(venv, VecNormalize):
        if norm is None:
            raise ValueError(f"{folder} has no normalization statistics for this normalized run")
        apply_normalization(venv, norm)


def _init_from(model, venv, folder, algo, spec):
    """Put the policy of the agent in ``folder`` (the safe format) into a freshly built
    ``model``, and its normalization statistics into ``venv``: a warm start.  The optimizer
    and the counters start afresh.  Raises ``ValueError`` where the agent does not fit: another
    algorithm, another network or observation layout, other observation features."""
    from stable_baselines3.common.vec_env import VecNormalize

    from baselines.agent_io import apply_normalization, load_agent

    policy, meta = load_agent(folder)
    if meta["algo"] != algo:
        raise ValueError(f"--init {folder}: a {meta['algo']} agent, and this run trains {algo}; "
                         f"pass --algo {meta['algo']} or another agent.")
    theirs = meta.get("spec", {})
    for key in ("log_features", "action_levels", "action_repeat", "action_gain", "normalized"):
        if theirs.get(key, 1.0 if key == "action_gain" else None) != spec.get(key):
            raise ValueError(f"--init {folder}: its {key} is {theirs.get(key)!r}, this run's {spec.get(key)!r}; "
                             "the policy would see other observations or play other actions.")
    mine, new = model.policy.state_dict(), policy.state_dict()
    wrong = sorted(k for k in set(mine) | set(new) if k not in mine or k not in new or mine[k].shape != new[k].shape)
    if wrong:
        raise ValueError(f"--init {folder}: its network does not fit this run's (first differences: {wrong[:3]}); "
                         "the observation layout (env, observe_params, preset) and the policy_kwargs must match.")
    model.policy.load_state_dict(new)
    norm = meta.get("normalization")
    if isinstance(venv, VecNormalize) and norm is not None:
        apply_normalization(venv, norm)


def _record_elapsed(path, steps, seconds):
    """Training seconds at a checkpoint of ``steps`` steps (``checkpoints/elapsed.json``)."""
    from ftsolver.io import write_json_atomic

    from ftsolver.io import read_json

    done = read_json(path) if os.path.exists(path) else {}
    done[str(steps)] = seconds
    write_json_atomic(path, done)


def _stage_state(out):
    path = os.path.join(out, "checkpoints", "curriculum.json")
    from ftsolver.io import read_json

    return read_json(path) if os.path.exists(path) else {"stage": 0}


def _stop_on_stage_success(threshold: float):
    """``callback_after_eval`` of a stage's EvalCallback: stops ``learn`` once the
    deterministic success rate on the stage's goal set reaches ``threshold``."""
    from stable_baselines3.common.callbacks import BaseCallback

    class StopOnStageSuccess(BaseCallback):
        reached = False

        def _on_step(self) -> bool:
            buf = getattr(self.parent, "_is_success_buffer", [])
            self.reached = bool(buf) and sum(buf) / len(buf) >= threshold
            return not self.reached

    return StopOnStageSuccess()


def _deadline(when: float):
    """A callback that stops ``learn`` at the wall-clock time ``when`` (``--time-budget``)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Deadline(BaseCallback):
        def _on_step(self) -> bool:
            return time.time() < when

    return Deadline()


def _algorithm(algo, policy, venv, seed, tb, hp, setup):
    """A fresh SB3 ``PPO``, ``SAC`` or ``TD3`` on ``venv`` with the YAML's arguments."""
    from stable_baselines3 import PPO, SAC, TD3

    kw = dict(hp)
    if setup.noise_type:
        from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

        n = venv.action_space.shape[0]
        cls = NormalActionNoise if setup.noise_type == "normal" else OrnsteinUhlenbeckActionNoise
        kw["action_noise"] = cls(mean=np.zeros(n), sigma=setup.noise_std * np.ones(n))
    cls = {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]
    try:
        return cls(policy, venv, seed=seed, device="cpu", verbose=0, tensorboard_log=tb, **kw)
    except TypeError as exc:  # a hyperparameter of another algorithm
        raise ValueError(f"{algo.upper()} does not take these settings: {exc}") from None
    except AssertionError as exc:  # SB3 checks some settings by assert (n_steps * n_envs > 1, ...)
        raise ValueError(f"{algo.upper()} refuses these settings: {exc}") from None


def main(args: Args) -> dict:
    """Train, select and report one run into ``args.out`` (see the module's docstring).

    Before anything is written the settings are checked and the run folder's state decides
    what may happen to it (:func:`baselines.run_folder.plan`): a finished run is never
    rewritten without ``force``, and ``resume`` on it returns its report untouched.  While
    training, the folder is locked against a second run."""
    from baselines import run_folder
    from ftsolver.io import FolderLock, read_json

    algo = args.algo
    if args.env_kwargs.get("task_distribution") == "workspace" and args.random_instances < 1:
        raise ValueError("--random-instances 0 with task_distribution=workspace leaves nothing to evaluate: "
                         "a workspace agent is measured on random instances only.")
    import gymnasium as gym

    import envs  # noqa: F401

    try:  # the env arguments, checked by the env before anything is written
        gym.make(args.env, **{**args.env_kwargs, **args.train_env_kwargs}).close()
    except TypeError as exc:
        import inspect

        from gymnasium.envs.registration import load_env_creator

        names = [p for p in inspect.signature(load_env_creator(gym.spec(args.env).entry_point)).parameters
                 if p not in ("self", "kwargs")]
        raise ValueError(f"--env-kwargs / --train-env-kwargs: {str(exc).split(' was raised from')[0]}; "
                         f"{args.env} takes {names}.") from None
    except gym.error.Error as exc:
        raise ValueError(f"--env {args.env}: {exc}") from None
    hp = load_hyperparams(config_path(args), args.env, algo)
    hp.update(args.hp)
    setup, hp = split_hyperparams(hp, algo)
    if setup.exploring_starts:
        try:
            gym.make(args.env, **{**args.env_kwargs, **args.train_env_kwargs},
                     exploring_starts=setup.exploring_starts).close()
        except TypeError:
            raise ValueError(f"exploring_starts={setup.exploring_starts:g}: {args.env} does not take exploring starts "
                             "(ftgym/TwoLinkLine-v0 does); drop the setting.") from None
    out = args.out or os.path.join("runs", f"{args.env.replace('/', '_')}__{algo}__{args.seed}__{int(time.time())}")
    action = run_folder.plan(out, args.resume, args.force)  # refused here, before the lock's file is made
    if action != "finished":
        with FolderLock(out, "a training run"):
            action = run_folder.plan(out, args.resume, args.force)  # again, now that no other run can write
            if action != "finished":
                if args.force:
                    run_folder.clear(out)
                if args.backend == "jax":
                    from baselines import jax_training

                    return jax_training.train(args, out, hp, setup, resume=action == "resume")
                return _train(args, out, hp, setup, resume=action == "resume")
    print(f"{out} holds a finished run: nothing to do (its files are kept; --force trains it anew)")
    return read_json(os.path.join(out, "report.json"))


def check_resume_args(out: str, args: Args) -> None:
    """``--resume`` continues a run with its own settings (it may only extend the budget): a
    ``ValueError`` naming the settings that differ from those in ``out/args.json``."""
    from ftsolver.io import read_json

    path = os.path.join(out, "args.json")
    if not os.path.exists(path):
        return
    first = read_json(path, within=out, what="run arguments")
    now = dataclasses.asdict(args)
    # a run started before the backend was a setting trained on SB3
    was = {**first, "backend": first.get("backend", "sb3")} if isinstance(first, dict) else first
    differ = [k for k in ("env", "algo", "backend", "seed", "env_kwargs", "train_env_kwargs", "hp", "config", "init")
              if isinstance(was, dict) and k in was and was[k] != now[k]]
    if differ:
        raise ValueError(f"--resume: {out} was started with other settings ({', '.join(differ)}: "
                         f"{', '.join(f'{was[k]!r} there, {now[k]!r} now' for k in differ[:2])}); "
                         "resume with the run's own settings, or start a new --out.")


def _train(args: Args, out: str, hp: dict, setup: Setup, resume: bool) -> dict:
    """The training run of :func:`main` on SB3, into the checked and locked folder ``out``
    (:class:`CurriculumTrainer`)."""
    return CurriculumTrainer(args, out, hp, setup, resume).run()


class CurriculumTrainer:
    """One SB3 training run into a checked and locked run folder ``out``: the curriculum's
    stages trained one after the other (each until the deterministic policy reaches its goal
    set, or its share of the budget is spent), evaluated periodically on the task itself
    (goal scale 1, on the validation split) to keep the best model, checkpointed so that
    ``resume`` continues, and ended by :func:`select_and_report`.

    ``run()`` does it all; the steps are its methods: :meth:`restore` (the model, fresh, from
    the newest readable checkpoint, or from ``args.init``), :meth:`callbacks` (best model and
    checkpoints), :meth:`train_stage`, :meth:`next_stage` and :meth:`report_fields`.  The
    training seconds are :meth:`elapsed`: those of earlier invocations (up to the checkpoint
    resumed from) plus this one's since :meth:`start_clock`."""

    def __init__(self, args: Args, out: str, hp: dict, setup: Setup, resume: bool):
        import gymnasium as gym

        import envs  # noqa: F401
        from baselines.shaping import goal_spec

        self.args, self.out, self.hp, self.setup, self.resume = args, out, hp, setup, resume
        self.algo = args.algo
        self.n_envs = args.n_envs or setup.n_envs
        self.total = int(args.timesteps or setup.n_timesteps)
        self.repeat = setup.action_repeat
        self.stages, self.stage_success = setup.curriculum, setup.curriculum_success
        self.gamma = float(hp.get("gamma", 0.99))
        self.shaping_gamma = self.gamma if setup.shaping_gamma == "matched" else float(setup.shaping_gamma)
        self.task_kwargs = {**args.env_kwargs, **args.train_env_kwargs}
        os.makedirs(out, exist_ok=True)
        self.args_path = os.path.join(out, "args.json")
        self.el_path = os.path.join(out, "checkpoints", "elapsed.json")
        self.best_dir = os.path.join(out, "best")
        if resume:
            check_resume_args(out, args)
        # what predict() must do to raw observations, stored with every saved agent; log
        # features: the goal dims and tolerances of the task itself (goal scale 1)
        log_spec = goal_spec(gym.make(args.env, **args.env_kwargs)) if setup.log_features else False
        self.spec = {"env": args.env, "log_features": log_spec, "action_levels": setup.action_levels,
                     "action_repeat": self.repeat, "action_gain": setup.action_gain,
                     "normalized": bool(setup.normalize is not None and setup.normalize.get("norm_obs", True))}
        # env arguments scaled with the goal (curriculum_kwargs): their values in the task itself
        self.bases = curriculum_bases(args.env, self.task_kwargs, setup.curriculum_kwargs)
        # --timesteps counts env steps; the algorithm counts decisions (one per action_repeat env steps)
        self.total_decisions = -(-self.total // self.repeat)
        self.prior_s = 0.0
        self.t_start = None

    def make_env(self, env_kwargs: dict, n: int, seed: int, training: bool, **extra):
        s = self.setup
        return make_env(self.args.env, n, seed, env_kwargs, s.shaping, self.gamma, s.normalize, training=training,
                        shaping_kind=s.shaping_kind, log_feats=s.log_features, action_repeat=self.repeat,
                        action_levels=s.action_levels, action_gain=s.action_gain, shaping_gamma=self.shaping_gamma,
                        **extra)

    def build(self, scale: float, n: int, seed: int, training: bool = True):
        """The envs of a curriculum stage (goal scale ``scale``): ``n`` training envs, or one
        evaluation env (``training=False``)."""
        kw = training_env_kwargs(stage_env_kwargs(self.task_kwargs, scale, self.bases), self.setup, training)
        return self.make_env(kw, n, seed, training, stall_end=self.setup.stall_end,
                             failure_gamma=_failure_gamma(self.setup.failure_cost, self.gamma))

    def start_clock(self) -> None:
        self.t_start = time.time()

    def elapsed(self) -> float:
        """Training seconds of the run so far, earlier invocations included."""
        return self.prior_s + time.time() - self.t_start

    def _train_seed(self, stage: int) -> int:
        from baselines import protocol

        return protocol.train_seed(self.args.seed + stage, self.n_envs)

    def restore(self) -> None:
        """The curriculum stage, envs and model: from the newest checkpoint that reads back
        whole (``resume``), else fresh (from ``args.init``'s weights if given).  A ``ValueError``
        if none of the checkpoints reads back."""
        from ftsolver.io import read_json

        args, out = self.args, self.out
        ckpts = _checkpoints(out) if self.resume else []  # run_folder.plan: resume only where there are some
        state = _stage_state(out) if ckpts else {"stage": 0}
        self.stage = min(int(state["stage"]), len(self.stages) - 1)
        self.stage_log = list(state.get("log", []))
        self.venv = self.build(self.stages[self.stage], self.n_envs, self._train_seed(self.stage))
        self.model = _algorithm(self.algo, self.setup.policy, self.venv, args.seed,
                                os.path.join(out, "tb") if args.tensorboard else None, self.hp, self.setup)
        resumed = None
        done_steps = 0
        for done_steps, path in reversed(ckpts):  # the newest checkpoint that reads back whole
            try:
                _load_checkpoint(self.model, self.venv, path)
                resumed = path
                break
            except Exception as exc:  # a truncated or foreign checkpoint: say so, try the previous one
                print(f"--resume: checkpoint {path} is unreadable ({exc}); trying the previous one", file=sys.stderr)
        if ckpts and resumed is None:
            raise ValueError(f"--resume: none of the {len(ckpts)} checkpoints in {out}/checkpoints reads back; "
                             "pass --force to start afresh.")
        if resumed is None and args.init:  # a resumed run has its own weights: the checkpoint's
            _init_from(self.model, self.venv, args.init, self.algo, self.spec)
            print(f"initialized from {args.init}")
        if resumed is not None:
            if os.path.exists(self.el_path):
                self.prior_s = float(read_json(self.el_path).get(str(done_steps), 0.0))
            print(f"resumed from {resumed} ({self.model.num_timesteps} steps, curriculum stage "
                  f"{self.stage + 1}/{len(self.stages)})")
        else:
            done_steps = 0
        self.done_steps = done_steps
        self.resumed_from_checkpoint = bool(ckpts)

    def callbacks(self) -> None:
        """The evaluation on the task itself that keeps the best model (with its normalization
        statistics, chosen on the validation split: the same instances for every run) and the
        periodic checkpoints; a resumed run keeps the best model found before the interruption."""
        from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

        from baselines import protocol
        from baselines.evaluate import is_randomized
        from ftsolver.io import read_json, write_json_atomic

        args, trainer = self.args, self

        class SaveBest(BaseCallback):
            """The new best model and its statistics, in the safe format, into ``best/``."""

            def _on_step(self) -> bool:
                from baselines.agent_io import normalization_to_json, save_agent

                save_agent(trainer.best_dir, self.model.policy, trainer.algo,
                           normalization_to_json(self.model.get_env()), trainer.spec)
                write_json_atomic(os.path.join(trainer.best_dir, "best.json"),
                                  {"steps": int(self.model.num_timesteps) * trainer.repeat,
                                   "mean_reward": float(self.parent.best_mean_reward),
                                   "elapsed_s": trainer.elapsed()})
                return True

        class Checkpoint(BaseCallback):
            """Every ``save_freq`` calls: a safe checkpoint and the training seconds at it."""

            def __init__(self, save_freq):
                super().__init__()
                self.save_freq = save_freq

            def _on_step(self) -> bool:
                if self.n_calls % self.save_freq == 0:
                    n = self.model.num_timesteps
                    _save_checkpoint(self.model, self.model.get_env(),
                                     os.path.join(trainer.out, "checkpoints", f"step_{n}"), trainer.spec, trainer.algo)
                    _record_elapsed(trainer.el_path, n, trainer.elapsed())
                return True

        task_eval = self.make_env(self.task_kwargs, 1, protocol.first_seed("validation"), False)
        # a deterministic policy on a fixed instance plays the same episode every time: one is enough
        self.n_eval = args.eval_episodes if is_randomized(args.env_kwargs) else 1
        self.ckpt_cb = Checkpoint(max(1, args.checkpoint_freq // (self.n_envs * self.repeat)))
        self.eval_every = max(1, args.eval_freq // (self.n_envs * self.repeat))
        self.best_cb = EvalCallback(task_eval, n_eval_episodes=self.n_eval, eval_freq=self.eval_every,
                                    deterministic=True, best_model_save_path=None,
                                    log_path=os.path.join(self.out, "eval"), verbose=0,
                                    callback_on_new_best=SaveBest())
        best_json = os.path.join(self.best_dir, "best.json")
        if self.resumed_from_checkpoint and os.path.exists(best_json):
            self.best_cb.best_mean_reward = float(read_json(best_json)["mean_reward"])

    def progress(self, model) -> float:
        """The run's progress in [0, 1]: of the time budget if there is one, else of the steps."""
        if self.args.time_budget is not None:
            return self.elapsed() / self.args.time_budget
        return model.num_timesteps / self.total_decisions

    def train_stage(self):
        """Train the current stage: returns ``(stop, out_of_time, diverged, done)``; ``stop``:
        the stage's success check (None on the last stage, and where nothing was trained: the
        budget spent, or the time up before the stage); ``diverged``: ``{"env_steps", "error"}``
        where the policy's parameters became NaN or inf; ``done``: the run ends here."""
        from stable_baselines3.common.callbacks import CallbackList, EvalCallback

        from baselines import protocol

        args, setup, model = self.args, self.setup, self.model
        scale = self.stages[self.stage]
        last = self.stage == len(self.stages) - 1
        left_stages = len(self.stages) - self.stage
        budget = self.total_decisions - model.num_timesteps
        if budget <= 0:
            return None, False, None, True
        cap = budget if last else max(1, budget // left_stages)
        cbs = [self.ckpt_cb, self.best_cb]
        if setup.explore_anneal:
            cbs.append(_anneal(self.algo, setup, self.progress))
        if setup.lr_anneal:
            cbs.append(_lr_anneal(setup, float(self.hp.get("learning_rate", model.learning_rate)), self.progress))
        if args.time_budget is not None:  # each stage: at most its share of the time left
            left_s = args.time_budget - self.elapsed()
            if left_s <= 0:
                return None, True, None, True
            cbs.append(_deadline(time.time() + (left_s if last else left_s / left_stages)))
        stop = None
        if not last:
            stop = _stop_on_stage_success(self.stage_success)
            stage_eval = self.build(scale, 1, protocol.first_seed("validation") + 1 + self.stage, training=False)
            cbs.append(EvalCallback(stage_eval, n_eval_episodes=self.n_eval, eval_freq=self.eval_every,
                                    deterministic=True, verbose=0, callback_after_eval=stop))
        if len(self.stages) > 1:
            print(f"curriculum stage {self.stage + 1}/{len(self.stages)}: goal scale {scale:g}, "
                  f"up to {cap * self.repeat} env steps")
        try:
            model.learn(cap, callback=CallbackList(cbs), progress_bar=args.progress, reset_num_timesteps=False,
                        tb_log_name=self.algo)
        except ValueError as exc:  # torch's distributions refuse NaN parameters: the run diverged
            if policy_is_finite(model.policy):
                raise
            diverged = {"env_steps": int(model.num_timesteps) * self.repeat, "error": str(exc).splitlines()[0]}
            print(f"training diverged at {diverged['env_steps']} env steps: the policy's parameters are NaN or "
                  "inf; the run ends with its best model so far (try a lower learning_rate)", file=sys.stderr)
            return stop, False, diverged, True
        out_of_time = args.time_budget is not None and self.elapsed() >= args.time_budget
        return stop, out_of_time, None, last or out_of_time

    def next_stage(self, stop) -> None:
        """On to the next curriculum stage (its envs keep the normalization statistics), with a
        checkpoint at the boundary (written atomically, the statistics first): an interruption
        anywhere here resumes from a consistent pair."""
        from stable_baselines3.common.vec_env import VecNormalize

        from ftsolver.io import write_json_atomic

        model = self.model
        self.stage_log.append({"stage": self.stage, "goal_scale": self.stages[self.stage],
                               "end_step": int(model.num_timesteps) * self.repeat, "reached": bool(stop.reached)})
        self.stage += 1
        new = self.build(self.stages[self.stage], self.n_envs, self._train_seed(self.stage))
        if isinstance(new, VecNormalize) and isinstance(self.venv, VecNormalize):
            new.obs_rms, new.ret_rms = self.venv.obs_rms, self.venv.ret_rms
        self.venv = new
        model.set_env(self.venv)
        ck = os.path.join(self.out, "checkpoints")
        n = model.num_timesteps
        _save_checkpoint(model, self.venv, os.path.join(ck, f"step_{n}"), self.spec, self.algo)
        _record_elapsed(self.el_path, n, self.elapsed())
        write_json_atomic(os.path.join(ck, "curriculum.json"), {"stage": self.stage, "log": self.stage_log})

    def run(self) -> dict:
        import torch

        from ftsolver.io import write_json_atomic

        torch.set_num_threads(1)
        self.restore()
        self.callbacks()
        if not self.resume or not os.path.exists(self.args_path):  # once the run is set up and known to go on
            write_json_atomic(self.args_path, dataclasses.asdict(self.args))
            write_json_atomic(os.path.join(self.out, "env_kwargs.json"), self.args.env_kwargs)
        # --time-budget counts from here: building the envs, the model and the evaluation env can
        # take seconds on a loaded machine, and a short budget must still buy training
        self.start_clock()
        while True:
            stop, out_of_time, diverged, done = self.train_stage()
            if done:
                break
            self.next_stage(stop)
        wall = time.time() - self.t_start
        from baselines.agent_io import normalization_to_json, save_agent

        if diverged is None:
            save_agent(self.out, self.model.policy, self.algo, normalization_to_json(self.venv), self.spec)
        return select_and_report(self.args, self.out, have_last=diverged is None, best_dir=self.best_dir,
                                 fields=self.report_fields(wall, out_of_time, diverged))

    def report_fields(self, wall: float, out_of_time: bool, diverged) -> dict:
        """The training's part of ``report.json``: steps, time, curriculum, settings."""
        setup, repeat = self.setup, self.repeat
        env_steps = int(self.model.num_timesteps) * repeat
        new_steps = env_steps - self.done_steps * repeat
        return {
            "backend": "sb3",
            "training_steps": env_steps, "time_budget_s": self.args.time_budget,
            "stopped_by_time_budget": out_of_time, "diverged": diverged,
            "wall_time_s": self.prior_s + wall, "wall_time_this_invocation_s": wall,
            "steps_per_s": new_steps / wall if wall > 0 and new_steps > 0 else None,
            "curriculum": {"goal_scales": self.stages, "success_to_advance": self.stage_success,
                           "stages": self.stage_log, "also_scaled": self.bases},
            "hyperparameters": {**self.hp, "n_envs": self.n_envs, "shaping": setup.shaping,
                                "shaping_kind": setup.shaping_kind, "shaping_gamma": self.shaping_gamma,
                                "log_features": setup.log_features, "normalize": setup.normalize,
                                "policy": setup.policy, "action_repeat": repeat, "action_levels": setup.action_levels,
                                "action_gain": setup.action_gain, "curriculum_kwargs": list(setup.curriculum_kwargs),
                                "explore_anneal": list(setup.explore_anneal) if setup.explore_anneal else None,
                                "lr_anneal": list(setup.lr_anneal) if setup.lr_anneal else None,
                                "stall_end": setup.stall_end, "failure_cost": setup.failure_cost,
                                "exploring_starts": setup.exploring_starts,
                                "policy_kwargs": str(self.hp.get("policy_kwargs"))},
        }


def select_and_report(args: Args, out: str, have_last: bool, best_dir: str, fields: dict) -> dict:
    """The end of a run, whatever trained it: the last model (the agent folder ``out``, where
    ``have_last``) and the best one (``best_dir``, where it holds one) evaluated on the
    validation instances in the Gymnasium env; the protocol's ranking picks the one shipped in
    ``out``; ``report.json`` (``fields`` and the evaluation), the oracle on the same instances,
    the episode figure and the table."""
    import shutil

    from baselines import protocol
    from baselines.agent_io import META, WEIGHTS
    from baselines.evaluate import evaluate, is_randomized, plot_episode, table
    from baselines.policies import TrainedPolicy
    from ftsolver.io import read_json, write_json_atomic

    algo = args.algo
    best_json = os.path.join(best_dir, "best.json")
    best_info = read_json(best_json) if os.path.exists(best_json) else None
    have_best = os.path.exists(os.path.join(best_dir, META)) and best_info is not None
    candidates = {}
    if have_last:
        candidates["last"] = TrainedPolicy.load(out)
    elif not have_best:
        d = fields.get("diverged") or {}
        raise RuntimeError(f"training diverged at {d.get('env_steps')} env steps (the policy's parameters are "
                           "NaN or inf) before any model was kept: nothing to ship; try a lower learning_rate.")
    randomized = is_randomized(args.env_kwargs)
    n_random = args.random_instances if randomized else 0
    if have_best:
        candidates["best"] = TrainedPolicy.load(best_dir)
    results = {k: evaluate(lambda env, p=p: p, args.env, args.env_kwargs, args.eval_episodes, n_random)
               for k, p in candidates.items()}

    preset = args.env_kwargs.get("task_distribution") or ("chapter" if args.env_kwargs.get("randomize") else None)

    def key(name):  # the protocol's one ranking rule, on the validation instances
        return protocol.rank_key(preset, results[name]["summary"]["random" if n_random else "default"])

    chosen = max(results, key=key)
    ev = results[chosen]
    if chosen == "best":  # ship the best model of the run, not the last one
        for name in (WEIGHTS, META):
            shutil.copyfile(os.path.join(best_dir, name), os.path.join(out, ".tmp-" + name))
            os.replace(os.path.join(out, ".tmp-" + name), os.path.join(out, name))
    first = ev["episodes"][0]
    trace = first.pop("trace", None)
    for r in results.values():
        r["episodes"][0].pop("trace", None)
    total_wall = fields["wall_time_s"]
    report = {
        "env": args.env, "env_kwargs": args.env_kwargs, "seed": args.seed, "algo": algo, **fields,
        "t_opt": first["t_opt"], "success_rate": (ev["summary"].get("default") or ev["summary"]["random"])["success_rate"],
        "model": chosen if chosen == "last" else f"best at {best_info['steps']} steps",
        "model_found_after_s": total_wall if chosen == "last" else best_info.get("elapsed_s"),
        "split": ev.get("split"),  # the random instances' (baselines.protocol): validation, a choice was made on them
        "summary": ev["summary"], "episodes": ev["episodes"],
        "candidates": {k: r["summary"] for k, r in results.items()},
    }
    # the oracle on the same instances: what the table's ratios are to be read against
    from baselines.oracle import OraclePolicy

    try:
        oracle = evaluate(lambda env: OraclePolicy(env), args.env, args.env_kwargs, 1, n_random, record_first=False)
        report["oracle_summary"] = oracle["summary"]
    except Exception as exc:  # the oracle must never cost a finished training its report
        oracle = None
        report["oracle_summary"] = f"not evaluated: {exc!r}"
    write_json_atomic(os.path.join(out, "report.json"), report)
    if trace is not None:  # the figure last: the agent and the report are on disk whatever happens here
        try:
            plot_episode(ev["default_env"], {**first, "trace": trace}, os.path.join(out, "episode.png"),
                         title=f"{algo.upper()} on {args.env}: {first['time']:.4f} s vs optimal {first['t_opt']:.4f} s")
        except ImportError as exc:
            print(f"warning: no episode.png ({exc}); pip install 'ftgym[plot]' for the figure", file=sys.stderr)
    print(table(ev["summary"], algo.upper()))
    if oracle is not None:
        print("\n".join(table(oracle["summary"], "oracle").splitlines()[1:]))
    print(f"{fields['training_steps']} env steps in {total_wall:.0f} s ({report['model']} model); report and "
          f"figures in {out}/")
    return report


def policy_is_finite(policy) -> bool:
    """Are all of a torch policy's parameters finite (not a diverged run)?"""
    import torch

    return all(bool(torch.isfinite(p).all()) for p in policy.parameters())


def cli(argv=None) -> int:
    """The command line (``train.py``, ``ftgym-train``, ``python -m baselines.training``)."""
    try:
        main(parse_args(argv))
    except ValueError as exc:  # bad settings: the message, not a traceback
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(cli())
