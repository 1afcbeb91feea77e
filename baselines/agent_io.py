"""Agents stored as data only: weights in safetensors, everything else in JSON.

A shipped or checkpointed agent folder holds

* ``policy.safetensors``: the policy network's ``state_dict`` (tensors only);
* ``agent.json``: ``format``, ``algo``, the policy's constructor arguments (spaces,
  ``net_arch``, the activation by name, ...), the observation normalization statistics
  and what :class:`baselines.policies.TrainedPolicy` must do to raw observations.

Loading builds the policy from the JSON and copies the tensors into it: nothing is
unpickled and no code from the folder runs (SB3's ``model.zip`` decodes its ``data`` entry
with cloudpickle and ``VecNormalize.load`` is ``pickle.load``; neither is called here).
Optimizer states of checkpoints go through ``torch.load(weights_only=True)``, which
accepts tensors and plain containers only.

A folder may come from anyone, so loading is bounded before anything is built: each file
must be a regular file inside the folder and below a size cap (:data:`META_MAX_BYTES`,
:data:`WEIGHTS_MAX_BYTES`); every field of ``agent.json`` is type- and range-checked
(:func:`check_meta`); the network it describes is compared with the weights file's header
(names, shapes, dtypes) and its size with the file's before the network is allocated; and
weights that are not finite are refused.
"""

from __future__ import annotations

import ast
import json
import os

import numpy as np

FORMAT = "ftgym-agent/1"
WEIGHTS = "policy.safetensors"
META = "agent.json"
#: caps on an agent folder's files (``load_agent(..., max_weights_bytes=...)`` raises the second)
META_MAX_BYTES = 2**20
WEIGHTS_MAX_BYTES = 256 * 2**20
#: ranges of agent.json's numbers: far beyond what any run uses, far below what hurts
MAX_WIDTH, MAX_DEPTH, MAX_OBS_DIM, MAX_DISCRETE = 16384, 64, 100_000, 1_000_000
MAX_ACTION_LEVELS, MAX_ACTION_REPEAT, MAX_ACTION_GAIN = 1025, 10_000, 1e6

# names that may appear in a policy's arguments, and what they stand for
ACTIVATIONS = ("ReLU", "Tanh", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Identity", "Softplus")


def _activation(name: str):
    import torch.nn as nn

    if name not in ACTIVATIONS:
        raise ValueError(f"activation {name!r} is not one of {list(ACTIVATIONS)}.")
    return getattr(nn, name)


def _require_rl():
    """Import-check the ``[rl]`` extra, with the command that installs it."""
    missing = []
    for mod in ("torch", "stable_baselines3", "safetensors"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        raise ImportError(f"trained agents need {', '.join(missing)}, which are not installed: "
                          "pip install 'ftgym[rl]' (install torch==2.13.0 first for a CPU build).")


def _policy_classes():
    _require_rl()
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.sac.policies import SACPolicy
    from stable_baselines3.td3.policies import TD3Policy

    return {"ppo": ActorCriticPolicy, "sac": SACPolicy, "td3": TD3Policy}


# ------------------------------------------------------------------ spaces
def space_to_json(space) -> dict:
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        return {"type": "Box", "low": space.low.tolist(), "high": space.high.tolist(),
                "shape": list(space.shape), "dtype": str(space.dtype)}
    if isinstance(space, spaces.Discrete):
        return {"type": "Discrete", "n": int(space.n), "start": int(space.start)}
    if isinstance(space, spaces.MultiDiscrete):
        return {"type": "MultiDiscrete", "nvec": np.asarray(space.nvec).tolist()}
    raise ValueError(f"space {space!r}: only Box, Discrete and MultiDiscrete spaces can be stored.")


def space_from_json(d: dict):
    """A Gymnasium space from :func:`space_to_json`'s form, every field checked first."""
    from gymnasium import spaces

    if not isinstance(d, dict):
        raise ValueError(f"space {d!r}: a JSON object with a 'type' is expected.")
    kind = d.get("type")
    if kind == "Box":
        if d.get("dtype") not in ("float32", "float64"):
            raise ValueError(f"Box dtype {d.get('dtype')!r}: float32 or float64 only.")
        shape = _int_list(d.get("shape"), "Box shape", 0, MAX_OBS_DIM, max_len=4)
        n = int(np.prod(shape)) if shape else 1
        if n > MAX_OBS_DIM:
            raise ValueError(f"Box shape {shape}: {n} entries, more than {MAX_OBS_DIM}.")
        bounds = []
        for key in ("low", "high"):
            v = d.get(key)
            flat = v if isinstance(v, list) and all(not isinstance(x, list) for x in v) else None
            # numbers (a float may be +-inf: an unbounded Box; an integer must fit a float)
            if flat is None or len(flat) != n or not all(
                    isinstance(x, float) or (_is_number(x) and _finite(x)) for x in flat):
                raise ValueError(f"Box {key} {str(v)[:80]!r}: a flat list of {n} numbers (the shape {shape}).")
            bounds.append(np.asarray(flat, d["dtype"]).reshape(shape))
        if np.isnan(bounds[0]).any() or np.isnan(bounds[1]).any() or (bounds[0] > bounds[1]).any():
            raise ValueError("Box bounds: low <= high and no NaN needed.")
        return spaces.Box(bounds[0], bounds[1], tuple(shape), dtype=d["dtype"])
    if kind == "Discrete":
        n = _int_in(d.get("n"), "Discrete n", 1, MAX_DISCRETE)
        return spaces.Discrete(n, start=_int_in(d.get("start", 0), "Discrete start", -MAX_DISCRETE, MAX_DISCRETE))
    if kind == "MultiDiscrete":
        nvec = _int_list(d.get("nvec"), "MultiDiscrete nvec", 1, MAX_DISCRETE, max_len=MAX_OBS_DIM)
        if not nvec or sum(nvec) > MAX_DISCRETE:
            raise ValueError(f"MultiDiscrete nvec: 1 to {MAX_DISCRETE} choices in all, got {sum(nvec)}.")
        return spaces.MultiDiscrete(np.asarray(nvec, np.int64))
    raise ValueError(f"space of type {kind!r}: only Box, Discrete and MultiDiscrete spaces can be loaded.")


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _finite(x) -> bool:
    """A JSON number (a Python int or float, not a boolean) with a finite float value."""
    from ftsolver.checks import finite_real

    return _is_number(x) and finite_real(x)


def _int_in(v, what: str, lo: int, hi: int) -> int:
    if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
        raise ValueError(f"{what} = {v!r}: an integer in [{lo}, {hi}] is expected.")
    return v


def _int_list(v, what: str, lo: int, hi: int, max_len: int) -> list:
    if not isinstance(v, list) or len(v) > max_len:
        raise ValueError(f"{what} = {str(v)[:80]}: a list of at most {max_len} integers is expected.")
    return [_int_in(x, f"{what} entry", lo, hi) for x in v]


def _float_in(v, what: str, lo: float, hi: float, lo_open: bool = False) -> float:
    ok = _finite(v) and (lo < v if lo_open else lo <= v) and v <= hi
    if not ok:
        raise ValueError(f"{what} = {v!r}: a finite number in {'(' if lo_open else '['}{lo:g}, {hi:g}] is expected.")
    return float(v)


# ------------------------------------------------------------------ policies
def policy_arguments(policy) -> dict:
    """The JSON form of the policy's constructor arguments (:mod:`baselines.sb3_compat`)."""
    from stable_baselines3.common.torch_layers import FlattenExtractor

    from baselines.sb3_compat import constructor_parameters

    p = constructor_parameters(policy)
    out = {}
    for k, v in p.items():
        if k in ("lr_schedule", "optimizer_class"):
            continue  # a fresh schedule is supplied on load; the optimizer is Adam
        if k in ("observation_space", "action_space"):
            out[k] = space_to_json(v)
        elif k == "activation_fn":
            out[k] = v.__name__
        elif k == "features_extractor_class":
            if v is not FlattenExtractor:
                raise ValueError(f"features_extractor_class {v!r}: only FlattenExtractor can be stored.")
        elif k == "optimizer_kwargs":
            out[k] = {kk: vv for kk, vv in (v or {}).items() if isinstance(vv, (int, float, bool, str))}
        else:
            json.dumps(v)  # raises for anything that is not plain data
            out[k] = v
    return out


def build_policy(algo: str, args: dict, init: bool = True):
    """A fresh policy of ``algo`` from :func:`policy_arguments`' JSON (untrained weights).

    ``init=False`` skips the orthogonal initialization of PPO's layers (seconds for wide
    ones), for a policy whose weights are loaded next; the policy still reports the
    arguments it was given."""
    classes = _policy_classes()
    if algo not in classes:
        raise ValueError(f"algo={algo!r}: one of {sorted(classes)}.")
    kw = dict(args)
    kw["observation_space"] = space_from_json(kw["observation_space"])
    kw["action_space"] = space_from_json(kw["action_space"])
    if "activation_fn" in kw:
        kw["activation_fn"] = _activation(kw["activation_fn"])
    kw["lr_schedule"] = lambda _: 0.0
    ortho = kw.get("ortho_init", True)
    if not init and algo == "ppo":
        kw["ortho_init"] = False
    try:
        policy = classes[algo](**kw)
    except TypeError as exc:  # an argument this SB3 version's policy does not take
        raise ValueError(f"{algo} policy arguments {sorted(args)}: {exc}") from None
    if algo == "ppo":
        policy.ortho_init = ortho
    return policy


# ------------------------------------------------------------------ normalization
def normalization_to_json(venv) -> dict | None:
    """The statistics of a ``VecNormalize`` (or None for anything else)."""
    from stable_baselines3.common.vec_env import VecNormalize

    if not isinstance(venv, VecNormalize):
        return None

    def rms(r):
        return None if r is None else {"mean": np.asarray(r.mean, float).tolist(),
                                       "var": np.asarray(r.var, float).tolist(), "count": float(r.count)}

    return {"norm_obs": bool(venv.norm_obs), "norm_reward": bool(venv.norm_reward),
            "clip_obs": float(venv.clip_obs), "clip_reward": float(venv.clip_reward),
            "gamma": float(venv.gamma), "epsilon": float(venv.epsilon),
            "obs_rms": rms(venv.obs_rms) if venv.norm_obs else None,
            "ret_rms": rms(venv.ret_rms)}


def apply_normalization(venv, d: dict) -> None:
    """Put statistics of :func:`normalization_to_json` into a ``VecNormalize``."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd

    def rms(r, shape):
        out = RunningMeanStd(shape=shape)
        out.mean = np.asarray(r["mean"], np.float64).reshape(shape)
        out.var = np.asarray(r["var"], np.float64).reshape(shape)
        out.count = float(r["count"])
        return out

    if d.get("obs_rms") is not None:
        shape = np.shape(venv.obs_rms.mean)
        if np.shape(d["obs_rms"]["mean"]) != shape:
            raise ValueError(f"normalization statistics of shape {np.shape(d['obs_rms']['mean'])} "
                             f"for observations of shape {shape}: they belong to another env.")
        venv.obs_rms = rms(d["obs_rms"], shape)
    if d.get("ret_rms") is not None:
        venv.ret_rms = rms(d["ret_rms"], ())


# ------------------------------------------------------------------ folders
def _write_json(path, obj):
    from ftsolver.io import write_json_atomic

    write_json_atomic(path, obj)


def save_agent(folder: str, policy, algo: str, normalization: dict | None, spec: dict,
               extra_tensors: dict | None = None) -> None:
    """Write ``policy.safetensors`` and ``agent.json`` into ``folder`` (each atomically).

    :param spec: what predict() does to raw observations (``env``, ``log_features``,
        ``action_levels``, ``action_repeat``) and anything else worth keeping (plain data).
    """
    from safetensors.torch import save_file

    os.makedirs(folder, exist_ok=True)
    state = {k: v.detach().cpu().contiguous() for k, v in policy.state_dict().items()}
    tmp = os.path.join(folder, ".tmp-" + WEIGHTS)
    save_file({**state, **(extra_tensors or {})}, tmp)
    os.replace(tmp, os.path.join(folder, WEIGHTS))
    _write_json(os.path.join(folder, META), {
        "format": FORMAT, "algo": algo, "policy": policy_arguments(policy),
        "normalization": normalization, "spec": spec})


def read_meta(folder: str) -> dict:
    """``agent.json`` of ``folder``, read bounded (:func:`ftsolver.io.read_json`) and checked
    whole (:func:`check_meta`)."""
    from ftsolver.io import read_json

    path = os.path.join(folder, META)
    if not os.path.lexists(path):
        legacy = [n for n in ("model.zip", "vecnormalize.pkl") if os.path.exists(os.path.join(folder, n))]
        hint = (f" It holds {', '.join(legacy)}: the pickle-based format of ftgym 0.1, which this "
                "version does not load (unpickling runs code from the file). If you trust its "
                f"origin, convert it once: python -m baselines.agent_io convert {folder} --trust-pickle"
                if legacy else "")
        raise FileNotFoundError(f"no {META} in {folder}: not an ftgym agent folder.{hint}")
    meta = read_json(path, META_MAX_BYTES, within=folder, what="agent file")
    check_meta(meta, path)
    return meta


# the policies' constructor arguments that agent.json may carry, and their checks
_BOOL_ARGS = ("normalize_images", "use_sde", "squash_output", "full_std", "use_expln", "ortho_init",
              "share_features_extractor")


def check_net_arch(v, where: str) -> None:
    def layers(x, what):
        _int_list(x, f"{where}: {what}", 1, MAX_WIDTH, max_len=MAX_DEPTH)

    if isinstance(v, dict):
        bad = sorted(set(v) - {"pi", "vf", "qf"})
        if bad:
            raise ValueError(f"{where}: net_arch keys {bad}; only 'pi', 'vf' and 'qf'.")
        for k, x in v.items():
            layers(x, f"net_arch[{k!r}]")
    else:
        layers(v, "net_arch")


def check_meta(meta, where: str = META) -> None:
    """Every field of an ``agent.json`` checked for type and range (``ValueError`` naming the
    field): what the folder asks the loader to build or to apply to observations."""
    if not isinstance(meta, dict):
        raise ValueError(f"{where}: a JSON object is expected.")
    if meta.get("format") != FORMAT:
        raise ValueError(f"{where}: format {meta.get('format')!r}, expected {FORMAT!r}.")
    if meta.get("algo") not in ("ppo", "sac", "td3"):
        raise ValueError(f"{where}: algo {meta.get('algo')!r}; one of ['ppo', 'sac', 'td3'].")
    obs = _check_policy_meta(meta.get("policy"), where)
    _check_normalization_meta(meta.get("normalization"), int(obs.shape[0]), where)
    _check_spec_meta(meta.get("spec"), where)


def _check_policy_meta(pol, where: str):
    """``agent.json``'s ``policy``: the policy's arguments; returns its observation space."""
    if not isinstance(pol, dict):
        raise ValueError(f"{where}: 'policy' must be an object of the policy's arguments.")
    known = {"observation_space", "action_space", "net_arch", "activation_fn", "log_std_init", "n_critics",
             "clip_mean", "optimizer_kwargs", "features_extractor_kwargs", *_BOOL_ARGS}
    unknown = sorted(set(pol) - known)
    if unknown:
        raise ValueError(f"{where}: unknown policy arguments {unknown}; the known ones are {sorted(known)}.")
    obs = space_from_json(pol.get("observation_space"))
    act = space_from_json(pol.get("action_space"))
    if obs.shape is None or len(obs.shape) != 1:
        raise ValueError(f"{where}: observation space of shape {obs.shape}: flat observations only.")
    del act
    if "net_arch" in pol and pol["net_arch"] is not None:
        check_net_arch(pol["net_arch"], where)
    if "activation_fn" in pol and pol["activation_fn"] not in ACTIVATIONS:
        raise ValueError(f"{where}: activation {pol['activation_fn']!r} is not one of {list(ACTIVATIONS)}.")
    for k in _BOOL_ARGS:
        if pol.get(k) is not None and not isinstance(pol[k], bool):
            raise ValueError(f"{where}: {k} = {pol[k]!r}: true, false or null.")
    if "log_std_init" in pol:
        _float_in(pol["log_std_init"], f"{where}: log_std_init", -50.0, 50.0)
    if "clip_mean" in pol:
        _float_in(pol["clip_mean"], f"{where}: clip_mean", 0.0, 1e6, lo_open=True)
    if "n_critics" in pol:
        _int_in(pol["n_critics"], f"{where}: n_critics", 1, 32)
    if pol.get("features_extractor_kwargs") not in (None, {}):
        raise ValueError(f"{where}: features_extractor_kwargs {pol['features_extractor_kwargs']!r}: the flatten "
                         "extractor takes none.")
    ok = pol.get("optimizer_kwargs", {})
    if not isinstance(ok, dict) or not all(isinstance(k, str) and (_finite(v) or isinstance(v, (bool, str)))
                                           for k, v in ok.items()):
        raise ValueError(f"{where}: optimizer_kwargs {ok!r}: names and finite numbers only.")
    return obs


def _check_normalization_meta(norm, dim: int, where: str) -> None:
    """``agent.json``'s ``normalization``: VecNormalize's settings and statistics (``dim``
    observation entries), or null."""
    if norm is not None:
        if not isinstance(norm, dict):
            raise ValueError(f"{where}: normalization must be an object or null.")
        for k in ("norm_obs", "norm_reward"):
            if not isinstance(norm.get(k, False), bool):
                raise ValueError(f"{where}: normalization.{k} = {norm.get(k)!r}: true or false.")
        _float_in(norm.get("clip_obs", 10.0), f"{where}: normalization.clip_obs", 0.0, 1e12, lo_open=True)
        _float_in(norm.get("clip_reward", 10.0), f"{where}: normalization.clip_reward", 0.0, 1e12, lo_open=True)
        _float_in(norm.get("gamma", 0.99), f"{where}: normalization.gamma", 0.0, 1.0)
        _float_in(norm.get("epsilon", 1e-8), f"{where}: normalization.epsilon", 0.0, 1.0)
        for key, n in (("obs_rms", None), ("ret_rms", ())):
            r = norm.get(key)
            if r is None:
                continue
            if not isinstance(r, dict):
                raise ValueError(f"{where}: normalization.{key} must be an object or null.")
            for f in ("mean", "var"):
                v = np.asarray(r.get(f), dtype=object)
                want = (dim,) if n is None else n
                if v.shape != want or not all(_finite(x) for x in v.ravel()):
                    raise ValueError(f"{where}: normalization.{key}.{f}: {want or 'one'} finite number(s) expected.")
                if f == "var" and (np.asarray(v, float) < 0).any():
                    raise ValueError(f"{where}: normalization.{key}.var has a negative variance.")
            _float_in(r.get("count"), f"{where}: normalization.{key}.count", 0.0, 1e18)


def _check_spec_meta(spec, where: str) -> None:
    """``agent.json``'s ``spec``: what the agent does to observations and actions."""
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: 'spec' must be an object (what the agent does to observations).")
    if spec.get("env") is not None and not isinstance(spec["env"], str):
        raise ValueError(f"{where}: spec.env = {spec['env']!r}: an env id.")
    if spec.get("action_levels") is not None:
        _int_in(spec["action_levels"], f"{where}: spec.action_levels", 2, MAX_ACTION_LEVELS)
    _int_in(spec.get("action_repeat", 1) or 1, f"{where}: spec.action_repeat", 1, MAX_ACTION_REPEAT)
    _float_in(spec.get("action_gain", 1.0) if spec.get("action_gain") is not None else 1.0,
              f"{where}: spec.action_gain", 1.0, MAX_ACTION_GAIN)
    if not isinstance(spec.get("normalized", False), bool):
        raise ValueError(f"{where}: spec.normalized = {spec.get('normalized')!r}: true or false.")
    lf = spec.get("log_features")
    if lf not in (None, False):
        if not isinstance(lf, dict):
            raise ValueError(f"{where}: spec.log_features must be an object or false.")
        k = _int_in(lf.get("goal_dims"), f"{where}: spec.log_features.goal_dims", 1, MAX_OBS_DIM)
        tol = lf.get("tol")
        if not isinstance(tol, list) or len(tol) != k:
            raise ValueError(f"{where}: spec.log_features.tol: {k} tolerances expected.")
        for t in tol:
            _float_in(t, f"{where}: spec.log_features.tol entry", 0.0, 1e12, lo_open=True)


_ST_DTYPES = {"F64": 8, "F32": 4, "F16": 2, "BF16": 2, "I64": 8, "I32": 4, "I16": 2, "I8": 1, "U8": 1, "BOOL": 1}


def weights_header(data: bytes, where: str) -> dict:
    """``{name: (dtype, shape)}`` of a safetensors file's bytes, every entry checked against
    the file (offsets inside it, sizes that match the shapes) without reading the tensors."""
    if len(data) < 8:
        raise ValueError(f"{where}: {len(data)} bytes, not a safetensors file.")
    n = int.from_bytes(data[:8], "little")
    if n > len(data) - 8 or n > 2**24:
        raise ValueError(f"{where}: its header claims {n} bytes, the file has {len(data) - 8}: not a "
                         "safetensors file, or a truncated one.")
    try:
        head = json.loads(data[8:8 + n].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        raise ValueError(f"{where}: its header is not JSON: not a safetensors file.") from None
    if not isinstance(head, dict):
        raise ValueError(f"{where}: its header is not a JSON object.")
    body = len(data) - 8 - n
    out = {}
    for name, e in head.items():
        if name == "__metadata__":
            continue
        ok = (isinstance(e, dict) and e.get("dtype") in _ST_DTYPES and isinstance(e.get("shape"), list)
              and all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in e["shape"])
              and isinstance(e.get("data_offsets"), list) and len(e["data_offsets"]) == 2
              and all(isinstance(x, int) and not isinstance(x, bool) for x in e["data_offsets"]))
        if not ok:
            raise ValueError(f"{where}: the header's entry {name!r} is malformed.")
        lo, hi = e["data_offsets"]
        size = int(np.prod(e["shape"], dtype=object)) * _ST_DTYPES[e["dtype"]]
        if not 0 <= lo <= hi <= body or hi - lo != size:
            raise ValueError(f"{where}: tensor {name!r} of shape {e['shape']} does not fit its bytes "
                             f"({lo}-{hi} of {body}).")
        out[name] = (e["dtype"], tuple(e["shape"]))
    return out


def _min_parameters(algo: str, pol: dict) -> int:
    """A lower bound on the parameter count of the network ``pol`` describes (its hidden
    layers' weight matrices and the action head), from the JSON alone."""
    obs = int(np.prod(pol["observation_space"]["shape"] or [1]))
    a = pol["action_space"]
    n_act = (int(np.prod(a["shape"] or [1])) if a["type"] == "Box"
             else int(a["n"]) if a["type"] == "Discrete" else int(sum(a["nvec"])))
    arch = pol.get("net_arch")
    if arch is None:
        arch = [64, 64] if algo == "ppo" else [256, 256]
    nets = ([arch.get("pi", []), arch.get("vf" if algo == "ppo" else "qf", [])] if isinstance(arch, dict)
            else [arch, arch])

    def chain(dims, first, last):
        sizes = [first, *dims, last]
        return sum(x * y for x, y in zip(sizes[:-1], sizes[1:]))

    total = chain(nets[0], obs, n_act)
    q_in = obs if algo == "ppo" else obs + n_act
    return total + chain(nets[1], q_in, 1) * (1 if algo == "ppo" else int(pol.get("n_critics", 2)))


def load_agent(folder: str, max_weights_bytes: int = WEIGHTS_MAX_BYTES):
    """``(policy, meta)`` from a folder written by :func:`save_agent`; never unpickles, and
    allocates no network the weights file does not hold (see the module's docstring).

    The returned policy is for acting (``predict``): its optimizers are not set up.
    """
    from ftsolver.io import read_bytes

    meta = read_meta(folder)
    _require_rl()
    import torch
    from safetensors.torch import load as load_bytes

    wpath = os.path.join(folder, WEIGHTS)
    if not os.path.lexists(wpath):
        raise FileNotFoundError(f"{wpath} is missing: the agent's weights.")
    data = read_bytes(wpath, max_weights_bytes, within=folder, what="weights file")
    header = weights_header(data, wpath)
    stored = sum(int(np.prod(shape, dtype=object)) for _, shape in header.values())
    need = _min_parameters(meta["algo"], meta["policy"])
    if need > stored:
        raise ValueError(f"{META} in {folder} describes a network of at least {need} parameters; {WEIGHTS} holds "
                         f"{stored}: they do not belong together (nothing was built).")
    policy = build_policy(meta["algo"], meta["policy"], init=False)
    expected = {k: (str(v.dtype).replace("torch.", ""), tuple(v.shape)) for k, v in policy.state_dict().items()}
    names = {"float32": "F32", "float64": "F64", "float16": "F16", "bfloat16": "BF16", "int64": "I64"}
    missing = sorted(set(expected) - set(header))
    if missing:
        raise ValueError(f"{wpath} lacks the weights {missing[:4]}...: it does not match {META}.")
    wrong = [k for k, (dt, shape) in expected.items() if header[k] != (names.get(dt, dt), shape)]
    if wrong:
        k = wrong[0]
        raise ValueError(f"{wpath}: tensor {k!r} is {header[k][0]} {list(header[k][1])}, {META}'s network has "
                         f"{expected[k][0]} {list(expected[k][1])}: they do not belong together.")
    tensors = load_bytes(data)
    state = {k: tensors[k] for k in expected}
    bad = [k for k, v in state.items() if v.is_floating_point() and not bool(torch.isfinite(v).all())]
    if bad:
        raise ValueError(f"{wpath}: the weights {bad[:4]} hold NaN or inf: a diverged or corrupt agent.")
    policy.load_state_dict(state, strict=True)
    policy.set_training_mode(False)
    norm = meta.get("normalization")
    if norm is None and meta["spec"].get("normalized"):
        raise ValueError(f"{folder}: the agent was trained on normalized observations but "
                         "agent.json has no statistics; it cannot act on raw observations.")
    return policy, meta


# ------------------------------------------------------------------ policy_kwargs
def parse_policy_kwargs(text: str) -> dict:
    """``policy_kwargs`` as the zoo writes them (``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``),
    parsed without ``eval``: literals, ``dict(...)`` calls with keyword arguments, and
    activation names (``nn.Tanh``, ``th.nn.ReLU``, ``Tanh``) only."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"policy_kwargs {text!r} is not a Python literal: {exc.msg}") from None

    def conv(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, str, bool, type(None))):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Constant):
            return -conv(node.operand)
        if isinstance(node, (ast.List, ast.Tuple)):
            vals = [conv(e) for e in node.elts]
            return vals if isinstance(node, ast.List) else tuple(vals)
        if isinstance(node, ast.Dict):
            return {conv(k): conv(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" \
                and not node.args:
            return {kw.arg: conv(kw.value) for kw in node.keywords if kw.arg is not None}
        name = _dotted(node)
        if name is not None:
            last = name.split(".")[-1]
            if last in ACTIVATIONS and name in (last, f"nn.{last}", f"th.nn.{last}", f"torch.nn.{last}"):
                return _activation(last)
        raise ValueError(
            f"policy_kwargs {text!r}: {ast.unparse(node)!r} is not allowed; use literals, "
            f"dict(...), lists and activation names ({', '.join('nn.' + a for a in ACTIVATIONS)})."
        )

    out = conv(tree.body)
    if not isinstance(out, dict):
        raise ValueError(f"policy_kwargs {text!r} must be a dict, e.g. dict(net_arch=[64, 64]).")
    return out


def _dotted(node) -> str | None:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return None


# ------------------------------------------------------------------ conversion
def convert_legacy(folder: str) -> None:
    """Rewrite a folder of the pickle-based 0.1 format (``model.zip``, ``vecnormalize.pkl``,
    ``policy.json``) in the safe format, then remove the pickles.  This unpickles: run it
    only on files whose origin you trust (the command line asks for --trust-pickle)."""
    import pickle

    from stable_baselines3 import PPO

    model = PPO.load(os.path.join(folder, "model.zip"), device="cpu")
    norm = None
    vn = os.path.join(folder, "vecnormalize.pkl")
    if os.path.exists(vn):
        with open(vn, "rb") as fh:
            norm = normalization_to_json(pickle.load(fh))
    spec = {}
    pj = os.path.join(folder, "policy.json")
    if os.path.exists(pj):
        with open(pj) as fh:
            spec = json.load(fh)
    spec["normalized"] = norm is not None and norm["obs_rms"] is not None
    save_agent(folder, model.policy, "ppo", norm, spec)
    for name in ("model.zip", "vecnormalize.pkl", "policy.json"):
        if os.path.exists(os.path.join(folder, name)):
            os.remove(os.path.join(folder, name))


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m baselines.agent_io",
                                 description="Convert agent folders of ftgym 0.1 (pickles) to the safe format.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("convert", help="rewrite FOLDER in the safe format (unpickles: trusted files only)")
    c.add_argument("folders", nargs="+")
    c.add_argument("--trust-pickle", action="store_true",
                   help="required: conversion unpickles the old files, which runs any code they hold")
    args = ap.parse_args(argv)
    if not args.trust_pickle:
        ap.error("conversion unpickles model.zip and vecnormalize.pkl; pass --trust-pickle if you "
                 "trust where these files come from")
    for f in args.folders:
        convert_legacy(f)
        print(f"converted {f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
