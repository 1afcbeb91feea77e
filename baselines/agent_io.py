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
"""

from __future__ import annotations

import ast
import json
import os

import numpy as np

FORMAT = "ftgym-agent/1"
WEIGHTS = "policy.safetensors"
META = "agent.json"

# names that may appear in a policy's arguments, and what they stand for
ACTIVATIONS = ("ReLU", "Tanh", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Identity", "Softplus")


def _activation(name: str):
    import torch.nn as nn

    if name not in ACTIVATIONS:
        raise ValueError(f"activation {name!r} is not one of {list(ACTIVATIONS)}.")
    return getattr(nn, name)


def _policy_classes():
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
    from gymnasium import spaces

    if d.get("type") == "Box":
        if d["dtype"] not in ("float32", "float64"):
            raise ValueError(f"Box dtype {d['dtype']!r}: float32 or float64 only.")
        return spaces.Box(np.asarray(d["low"], d["dtype"]), np.asarray(d["high"], d["dtype"]),
                          tuple(d["shape"]), dtype=d["dtype"])
    if d.get("type") == "Discrete":
        return spaces.Discrete(int(d["n"]), start=int(d.get("start", 0)))
    if d.get("type") == "MultiDiscrete":
        return spaces.MultiDiscrete(np.asarray(d["nvec"], np.int64))
    raise ValueError(f"space {d!r}: only Box, Discrete and MultiDiscrete spaces can be loaded.")


# ------------------------------------------------------------------ policies
def policy_arguments(policy) -> dict:
    """The JSON form of ``policy._get_constructor_parameters()``."""
    from stable_baselines3.common.torch_layers import FlattenExtractor

    p = dict(policy._get_constructor_parameters())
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


def build_policy(algo: str, args: dict):
    """A fresh policy of ``algo`` from :func:`policy_arguments`' JSON (untrained weights)."""
    classes = _policy_classes()
    if algo not in classes:
        raise ValueError(f"algo={algo!r}: one of {sorted(classes)}.")
    kw = dict(args)
    kw["observation_space"] = space_from_json(kw["observation_space"])
    kw["action_space"] = space_from_json(kw["action_space"])
    if "activation_fn" in kw:
        kw["activation_fn"] = _activation(kw["activation_fn"])
    kw["lr_schedule"] = lambda _: 0.0
    return classes[algo](**kw)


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
    from ftsolver._io import write_json_atomic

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
    path = os.path.join(folder, META)
    if not os.path.exists(path):
        legacy = [n for n in ("model.zip", "vecnormalize.pkl") if os.path.exists(os.path.join(folder, n))]
        hint = (f" It holds {', '.join(legacy)}: the pickle-based format of ftgym 0.1, which this "
                "version does not load (unpickling runs code from the file). If you trust its "
                f"origin, convert it once: python -m baselines.agent_io convert {folder} --trust-pickle"
                if legacy else "")
        raise FileNotFoundError(f"no {META} in {folder}: not an ftgym agent folder.{hint}")
    with open(path) as fh:
        meta = json.load(fh)
    if meta.get("format") != FORMAT:
        raise ValueError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}.")
    return meta


def load_agent(folder: str):
    """``(policy, meta)`` from a folder written by :func:`save_agent`; never unpickles."""
    from safetensors.torch import load_file

    meta = read_meta(folder)
    wpath = os.path.join(folder, WEIGHTS)
    if not os.path.exists(wpath):
        raise FileNotFoundError(f"{wpath} is missing: the agent's weights.")
    policy = build_policy(meta["algo"], meta["policy"])
    tensors = load_file(wpath, device="cpu")
    state = {k: v for k, v in tensors.items() if k in policy.state_dict()}
    missing = sorted(set(policy.state_dict()) - set(state))
    if missing:
        raise ValueError(f"{wpath} lacks the weights {missing[:4]}...: it does not match agent.json.")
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
