"""Training on JAX (``train.py --backend jax``): rejax's PPO, SAC and TD3 on the JAX envs.

The env (:mod:`envs.functional`) and the agent are compiled together and run as one XLA
program per chunk of ``--eval-freq`` env steps; between chunks the same run as on the SB3
backend goes on in Python: the deterministic policy evaluated on the protocol's
validation instances (here, in JAX, on a pool of those instances), the best model kept,
the curriculum's stages advanced, checkpoints written, and at the end the same selection,
report and figure (:func:`baselines.training.select_and_report`, in the Gymnasium env).

What is the same as on the SB3 backend: the hyperparameter files and ``--hp`` (the keys
below), the env's instances (the training pool from the train split, model selection on the
validation split), the potential-based shaping, the log features, the observation
normalization (clipped at 10, as VecNormalize), the failure cost, the curriculum of goal
scales (and ``curriculum_kwargs`` ``line_tol``), the report and the agent format: every agent
is exported to the SB3 policy of the same architecture (``agent.json`` +
``policy.safetensors``), so it loads with :func:`baselines.policies.load_trained` and acts in
the Gymnasium envs.

PPO's networks start as SB3's (orthogonal kernels, gains sqrt 2, 0.01 on the action mean, 1 on
the value). What differs, rejax's own choices: PPO clips its value updates with the policy's
clip range, clips each gradient entry (SB3: the global norm) and keeps one Adam per network;
its Gaussian noise is state-independent (``use_sde`` is dropped, said in the report). The
time limit is treated as SB3 treats it (rejax ends an episode there like a termination): PPO
adds ``gamma V(s_T)`` to a truncated step's reward, SAC and TD3 store the observation the
step ended in with ``done`` false. Settings the JAX backend does not have (action repeat,
discrete levels, action gain, stall ends, exploring starts, annealing) are refused with a
``ValueError``.

Checkpoints hold the whole training state (networks, optimizers, replay buffer, env states,
normalization, random keys) as tensors in safetensors with a JSON of the run's place; a
resume rebuilds the state from the run's own settings and fills it from the file (shapes and
dtypes checked): nothing is unpickled.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import time

import numpy as np

# the SB3 keys each algorithm takes on this backend (a YAML of the zoo's format)
COMMON = {"learning_rate", "gamma", "batch_size", "max_grad_norm", "policy_kwargs", "n_envs", "n_timesteps",
          "policy", "normalize", "train_instances"}  # train_instances: the training pool's size (this backend's)
KEYS = {
    "ppo": COMMON | {"n_steps", "n_epochs", "gae_lambda", "clip_range", "ent_coef", "vf_coef", "use_sde",
                     "sde_sample_freq"},
    "sac": COMMON | {"buffer_size", "learning_starts", "train_freq", "gradient_steps", "tau", "ent_coef"},
    "td3": COMMON | {"buffer_size", "learning_starts", "train_freq", "gradient_steps", "tau", "policy_delay",
                     "target_policy_noise", "target_noise_clip"},
}
ACTIVATIONS = {"Tanh": "tanh", "ReLU": "relu", "SiLU": "swish", "ELU": "elu", "GELU": "gelu",
               "LeakyReLU": "leaky_relu", "Sigmoid": "sigmoid"}
CLIP_OBS, NORM_EPS = 10.0, 1e-8  # VecNormalize's
KEEP_CHECKPOINTS = 3  # the newest checkpoints kept (each holds the whole state, SAC's and TD3's replay buffer too)


def _require_jax():
    missing = []
    for mod in ("jax", "flax", "optax", "gymnax", "rejax"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        raise ImportError(f"--backend jax needs {', '.join(missing)}, which are not installed: "
                          "pip install 'ftgym[jax]'.")


# ------------------------------------------------------------------ settings
def check_setup(algo: str, hp: dict, setup) -> list[str]:
    """Refuse what this backend cannot do (a ``ValueError`` naming the setting); return the
    notes of what it changes (``use_sde``)."""
    bad = []
    if setup.action_repeat != 1:
        bad.append(f"action_repeat={setup.action_repeat}")
    if setup.action_levels:
        bad.append(f"action_levels={setup.action_levels}")
    if setup.action_gain != 1.0:
        bad.append(f"action_gain={setup.action_gain:g}")
    if setup.stall_end:
        bad.append(f"stall_end={setup.stall_end}")
    if setup.exploring_starts:
        bad.append(f"exploring_starts={setup.exploring_starts:g}")
    if setup.explore_anneal:
        bad.append(f"explore_anneal={list(setup.explore_anneal)}")
    if setup.lr_anneal:
        bad.append(f"lr_anneal={list(setup.lr_anneal)}")
    if setup.policy != "MlpPolicy":
        bad.append(f"policy={setup.policy!r}")
    unknown = sorted(set(hp) - KEYS[algo])
    if unknown:
        bad.append(f"{', '.join(unknown)} (the JAX backend's {algo} takes {sorted(KEYS[algo] - COMMON)} and "
                   f"{sorted(COMMON - {'n_envs', 'n_timesteps', 'policy', 'normalize'})})")
    if algo in ("sac", "td3") and int(hp.get("train_freq", 1)) != 1:
        bad.append(f"train_freq={hp['train_freq']} (1 only: one vector step between updates)")
    if algo == "sac" and hp.get("ent_coef", "auto") != "auto":
        bad.append(f"ent_coef={hp['ent_coef']!r} ('auto' only: rejax tunes the temperature)")
    if algo == "td3" and setup.noise_type not in (None, "normal"):
        bad.append(f"noise_type={setup.noise_type!r} ('normal' only)")
    if bad:
        raise ValueError("--backend jax does not take " + "; ".join(bad) + ": use --backend sb3 for them, or drop "
                         "them (--hp key=...).")
    notes = []
    if algo == "ppo" and hp.get("use_sde"):
        notes.append("use_sde: rejax's PPO has no state-dependent exploration; its Gaussian noise has a "
                     "state-independent log std (log_std_init as given)")
    return notes


def _net(hp: dict, algo: str) -> tuple[dict, str, float]:
    """``(net_arch, activation, log_std_init)`` of ``policy_kwargs`` in SB3's defaults."""
    from baselines.agent_io import parse_policy_kwargs

    pk = hp.get("policy_kwargs") or {}
    if isinstance(pk, str):
        pk = parse_policy_kwargs(pk)
    extra = sorted(set(pk) - {"net_arch", "activation_fn", "log_std_init"})
    if extra:
        raise ValueError(f"policy_kwargs {extra}: the JAX backend takes net_arch, activation_fn and log_std_init.")
    default = {"ppo": [64, 64], "sac": [256, 256], "td3": [400, 300]}[algo]
    arch = pk.get("net_arch", default)
    if isinstance(arch, dict):
        pi = list(arch.get("pi", default))
        vf = list(arch.get("vf" if algo == "ppo" else "qf", pi))
    else:
        pi = vf = list(arch)
    if algo != "ppo" and pi != vf:
        raise ValueError(f"net_arch {arch!r}: rejax's {algo} has one width for the actor and the critics.")
    act = pk.get("activation_fn", "Tanh" if algo == "ppo" else "ReLU")
    act = getattr(act, "__name__", act)
    if act not in ACTIVATIONS:
        raise ValueError(f"activation_fn {act!r}: the JAX backend takes {sorted(ACTIVATIONS)}.")
    return {"pi": pi, "vf": vf}, act, float(pk.get("log_std_init", 0.0))


# ------------------------------------------------------------------ the training env
def training_env(fenv, goal: dict | None, shaping: float, shaping_kind: str, shaping_gamma: float,
                 log_feats: bool, failure_gamma: float | None):
    """``fenv`` with what training adds on top: the potential-based shaping of
    :mod:`baselines.shaping` (on the raw observation, the terminal one at an episode's end), the
    log features appended, and the failure's lump replaced by its discounted value."""
    import jax
    import jax.numpy as jnp
    from flax import struct
    from gymnax.environments import environment, spaces

    k = None if goal is None else (goal["position_dims"] if shaping_kind == "position" else goal["goal_dims"])
    kind = "l1" if shaping_kind == "position" else shaping_kind
    tol = None if goal is None else jnp.asarray(goal["tol"][: k], jnp.float32) if k else None
    ltol = None if goal is None else jnp.asarray(goal["tol"], jnp.float32)
    gdims = None if goal is None else goal["goal_dims"]

    @struct.dataclass
    class Wrapped:
        inner: object
        phi: jax.Array

    class TrainingEnv(environment.Environment):
        def __init__(self):
            self.inner = fenv
            self.n_obs = fenv.n_obs + (gdims if log_feats else 0)

        def potential(self, obs):
            if not shaping:
                return jnp.zeros((), jnp.float32)
            err = jnp.abs(obs[:k])
            if kind == "log":
                return -shaping * jnp.log1p(jnp.sum(err / tol))
            return -shaping * jnp.sum(err)

        def features(self, obs):
            if not log_feats:
                return obs
            o = obs[:gdims]
            return jnp.concatenate([obs, (jnp.sign(o) * jnp.log1p(jnp.abs(o) / ltol)).astype(jnp.float32)])

        def reset_env(self, key, params):
            obs, st = fenv.reset_env(key, params)
            return self.features(obs), Wrapped(st, self.potential(obs))

        def reset_to(self, index, params):
            obs, st = fenv.reset_to(index, params)
            return self.features(obs), Wrapped(st, self.potential(obs))

        def step_env(self, key, state, action, params):
            obs, st, reward, done, info = fenv.step_env(key, state.inner, action, params)
            phi = self.potential(obs)
            reward = reward + shaping_gamma * phi - state.phi if shaping else reward
            if failure_gamma is not None and failure_gamma < 1.0:
                lump = jnp.maximum(fenv.max_time - st.t, 0.0)
                d = fenv.dt
                disc = d * -jnp.expm1(lump / d * math.log(failure_gamma)) / (1.0 - failure_gamma)
                reward = reward + jnp.where(info["failure"], lump - disc, 0.0)
            # float32 rewards, the networks' precision (rejax's scans carry them with the values);
            # the observation the step ended in, before gymnax's auto-reset replaces it: what a
            # time-limit truncation bootstraps from
            feats = self.features(obs)
            info = {**info, "terminal_obs": feats}
            return feats, Wrapped(st, phi), reward.astype(jnp.float32), done, info

        def action_space(self, params=None):
            return fenv.action_space(params)

        def observation_space(self, params=None):
            return spaces.Box(-1e6, 1e6, (self.n_obs,), jnp.float32)

        @property
        def num_actions(self):
            return fenv.n_act

    return TrainingEnv()


# ------------------------------------------------------------------ the algorithms
def _algorithm_class(algo: str):
    """rejax's class of ``algo`` as this backend trains it (:mod:`baselines._rejax_agents`)."""
    from baselines import _rejax_agents

    return _rejax_agents.CLASSES[algo]


def algorithm_config(algo: str, hp: dict, n_envs: int, chunk: int) -> dict:
    """rejax's arguments for the SB3 hyperparameters ``hp`` (a chunk of ``chunk`` env steps per
    call of ``train``)."""
    net, act, log_std = _net(hp, algo)
    cfg = {"num_envs": n_envs, "learning_rate": float(hp.get("learning_rate", 3e-4)),
           "gamma": float(hp.get("gamma", 0.99)), "total_timesteps": chunk, "eval_freq": chunk,
           "skip_initial_evaluation": True, "normalize_observations": False}
    if "max_grad_norm" in hp:
        cfg["max_grad_norm"] = float(hp["max_grad_norm"])
    if algo == "ppo":
        n_steps = int(hp.get("n_steps", 2048))
        batch = int(hp.get("batch_size", 64))
        if (n_envs * n_steps) % batch:
            raise ValueError(f"n_envs * n_steps = {n_envs * n_steps} is not a multiple of batch_size={batch}: "
                             "rejax's PPO splits each rollout into whole minibatches.")
        cfg.update(num_steps=n_steps, num_minibatches=(n_envs * n_steps) // batch, num_epochs=int(hp.get("n_epochs", 10)),
                   gae_lambda=float(hp.get("gae_lambda", 0.95)), clip_eps=float(hp.get("clip_range", 0.2)),
                   ent_coef=float(hp.get("ent_coef", 0.0)), vf_coef=float(hp.get("vf_coef", 0.5)),
                   max_grad_norm=float(hp.get("max_grad_norm", 0.5)),
                   agent_kwargs={"pi": net["pi"], "vf": net["vf"], "activation": ACTIVATIONS[act],
                                 "log_std_init": log_std})
    else:
        steps = int(hp.get("gradient_steps", 1))
        if steps < 1:
            raise ValueError(f"gradient_steps={steps}: the JAX backend takes a positive count per vector step.")
        tau = float(hp.get("tau", 0.005))
        cfg.update(buffer_size=int(hp.get("buffer_size", 1_000_000)), batch_size=int(hp.get("batch_size", 256)),
                   fill_buffer=int(hp.get("learning_starts", 100)), num_epochs=steps)
        if algo == "sac":
            # SB3 moves the targets by tau after every gradient step, rejax once per vector step
            cfg.update(polyak=(1.0 - tau) ** steps, hidden_layer_sizes=tuple(net["pi"]),
                       agent_kwargs={"activation": ACTIVATIONS[act]})
        else:
            delay = int(hp.get("policy_delay", 2))
            # SB3: a target step after each actor update (every policy_delay gradient steps); rejax:
            # one per policy_delay vector steps of gradient_steps updates each
            cfg.update(policy_delay=delay, polyak=(1.0 - tau) ** steps,
                       target_noise=float(hp.get("target_policy_noise", 0.2)),
                       target_noise_clip=float(hp.get("target_noise_clip", 0.5)),
                       agent_kwargs={"pi": net["pi"], "activation": ACTIVATIONS[act]})
    return cfg


# ------------------------------------------------------------------ acting and evaluation
def deterministic_act(algo_obj, ts):
    """The deterministic action of the agent in ``ts`` on a batch of training-env observations
    (PPO: the Gaussian's mean clipped; SAC: the squashed mean; TD3: the actor)."""
    import jax.numpy as jnp

    actor = algo_obj.actor
    norm = bool(algo_obj.normalize_observations)

    def act(obs):
        if norm:
            obs = algo_obj.normalize_obs(ts.obs_rms_state, obs)
        p = ts.actor_ts.params
        if algo_obj.__class__.__name__ == "SAC":
            mean = actor.apply(p, obs, method=lambda m, o: m.action_mean(m.features(o)))
            return actor.action_loc + jnp.tanh(mean) * actor.action_scale
        if algo_obj.__class__.__name__ == "TD3":
            return actor.apply(p, obs)
        return actor.apply(p, obs, None, method="act")

    return act


def rollout(env, params, act, max_steps: int):
    """Every instance of ``params``' pool once, from rest, with the deterministic ``act`` (a
    function of a batch of observations): ``(success, time, return)`` per instance, the time
    that of arrival."""
    import jax
    import jax.numpy as jnp

    n = params.instances.P.shape[0]
    obs, st = jax.vmap(lambda i: env.reset_to(i, params))(jnp.arange(n))

    def body(carry, _):
        obs, st, done, ok, t, ret = carry
        a = act(obs)
        o2, st2, r, d, info = jax.vmap(env.step_env, in_axes=(None, 0, 0, None))(jax.random.PRNGKey(0), st, a, params)
        live = ~done
        ok = ok | (live & info["success"])
        t = jnp.where(live & d, info["elapsed"], t)
        ret = ret + jnp.where(live, r, 0.0)
        return (o2, st2, done | d, ok, t, ret), None

    z = jnp.zeros(n, bool)
    init = (obs, st, z, z, jnp.full(n, jnp.nan), jnp.zeros(n))
    (_, _, _, ok, t, ret), _ = jax.lax.scan(body, init, None, max_steps)
    return ok, t, ret


def summary(ok, t, t_opt) -> dict:
    """``success_rate`` and ``mean_ratio`` (the arrivals' time / t_opt), the evaluation's form."""
    ok, t, t_opt = np.asarray(ok, bool), np.asarray(t, float), np.asarray(t_opt, float)
    ratios = (t / t_opt)[ok]
    return {"episodes": int(ok.size), "success_rate": float(ok.mean()),
            "mean_ratio": float(ratios.mean()) if ratios.size else None}


# ------------------------------------------------------------------ export to the agent format
def _dense(p) -> tuple:
    return np.asarray(p["kernel"], np.float32).T.copy(), np.asarray(p["bias"], np.float32).copy()


def _mlp_layers(params: dict) -> list:
    """The Dense layers of a flax MLP's parameters in order (``Dense_0``, ``Dense_1``, ...)."""
    names = sorted((k for k in params if k.startswith("Dense_")), key=lambda k: int(k.split("_")[1]))
    return [_dense(params[k]) for k in names]


def export_policy(algo: str, ts, cfg: dict, obs_space, act_space):
    """The SB3 policy of ``algo`` with the trained weights of the rejax state ``ts`` (kernels
    transposed into torch's layout): what :func:`baselines.agent_io.save_agent` stores."""
    import torch

    from baselines.agent_io import build_policy, policy_arguments

    act_name = {v: k for k, v in ACTIVATIONS.items()}[cfg["agent_kwargs"]["activation"]]
    sd = {}

    def put(prefix, wb):
        sd[prefix + ".weight"], sd[prefix + ".bias"] = torch.tensor(wb[0]), torch.tensor(wb[1])

    actor = ts.actor_ts.params["params"]
    if algo == "ppo":
        kw = cfg["agent_kwargs"]
        args = {"observation_space": obs_space, "action_space": act_space,
                "net_arch": {"pi": kw["pi"], "vf": kw["vf"]}, "activation_fn": act_name,
                "log_std_init": kw["log_std_init"], "ortho_init": False}
        for i, wb in enumerate(_mlp_layers(actor["features"])):
            put(f"mlp_extractor.policy_net.{2 * i}", wb)
        put("action_net", _dense(actor["action_mean"]))
        sd["log_std"] = torch.tensor(np.asarray(actor["action_log_std"], np.float32))
        critic = ts.critic_ts.params["params"]
        layers = _mlp_layers(critic)
        for i, wb in enumerate(layers[:-1]):
            put(f"mlp_extractor.value_net.{2 * i}", wb)
        put("value_net", layers[-1])
    else:
        width = list(cfg["hidden_layer_sizes"] if algo == "sac" else cfg["agent_kwargs"]["pi"])
        args = {"observation_space": obs_space, "action_space": act_space, "net_arch": width,
                "activation_fn": act_name, "n_critics": 2}
        if algo == "sac":
            for i, wb in enumerate(_mlp_layers(actor["features"])):
                put(f"actor.latent_pi.{2 * i}", wb)
            put("actor.mu", _dense(actor["action_mean"]))
            put("actor.log_std", _dense(actor["action_log_std"]))
        else:
            layers = _mlp_layers(actor)
            for i, wb in enumerate(layers):
                put(f"actor.mu.{2 * i}", wb)
            target = _mlp_layers(ts.actor_target_params["params"])
            for i, wb in enumerate(target):
                put(f"actor_target.mu.{2 * i}", wb)
        for name, tree in (("critic", ts.critic_ts.params), ("critic_target", ts.critic_target_params)):
            crit = tree["params"]
            for c in range(2):
                layers = _mlp_layers({k: {kk: np.asarray(vv)[c] for kk, vv in v.items()} for k, v in crit.items()})
                for i, wb in enumerate(layers):
                    put(f"{name}.qf{c}.{2 * i}", wb)
    from baselines.agent_io import space_to_json

    js = {**args, "observation_space": space_to_json(obs_space), "action_space": space_to_json(act_space)}
    policy = build_policy(algo, js, init=False)
    missing = set(policy.state_dict()) - set(sd)
    extra = set(sd) - set(policy.state_dict())
    if missing or extra:
        raise RuntimeError(f"exporting the {algo} agent: the SB3 policy has {sorted(missing)} more and "
                           f"{sorted(extra)} fewer tensors than rejax's (a layout this exporter does not know)")
    policy.load_state_dict(sd)
    policy_arguments(policy)  # plain data only
    return policy


def normalization(ts, gamma: float, normalized: bool) -> dict | None:
    if not normalized:
        return None
    r = ts.obs_rms_state
    return {"norm_obs": True, "norm_reward": False, "clip_obs": CLIP_OBS, "clip_reward": 10.0, "gamma": float(gamma),
            "epsilon": NORM_EPS, "obs_rms": {"mean": np.asarray(r.mean, float).tolist(),
                                             "var": np.asarray(r.var, float).tolist(), "count": float(r.count)},
            "ret_rms": None}


# ------------------------------------------------------------------ checkpoints
def _leaves(ts):
    import jax

    flat, treedef = jax.tree_util.tree_flatten_with_path(ts)
    return [(jax.tree_util.keystr(p), leaf) for p, leaf in flat], treedef


def save_checkpoint(folder: str, ts, place: dict) -> None:
    """The training state ``ts`` (every array of it, by its path in the tree) and ``place``
    (plain data: steps, stage, best score, ...), written atomically: the tensors first, the
    JSON that names them last."""
    from safetensors.numpy import save_file

    from ftsolver.io import write_json_atomic

    os.makedirs(folder, exist_ok=True)
    leaves, _ = _leaves(ts)
    # safetensors stores no 0-d tensors: the scalars (step counts, keys' counters) as shape (1,)
    tensors = {f"{i:05d}": np.ascontiguousarray(np.atleast_1d(np.asarray(v))) for i, (_, v) in enumerate(leaves)}
    tmp = os.path.join(folder, ".tmp-state.safetensors")
    save_file(tensors, tmp)
    os.replace(tmp, os.path.join(folder, "state.safetensors"))
    write_json_atomic(os.path.join(folder, "state.json"), {**place, "paths": [p for p, _ in leaves]})


def load_checkpoint(folder: str, ts):
    """``ts`` (a fresh state of the same run) filled from :func:`save_checkpoint`'s files, each
    array's path, shape and dtype checked; ``(state, place)``."""
    import jax
    from safetensors.numpy import load_file

    from ftsolver.io import read_json

    place = read_json(os.path.join(folder, "state.json"), 2**22, within=folder, what="checkpoint")
    leaves, treedef = _leaves(ts)
    if not isinstance(place, dict) or place.get("paths") != [p for p, _ in leaves]:
        raise ValueError(f"{folder}: the checkpoint's training state has another layout than this run's.")
    path = os.path.join(folder, "state.safetensors")
    size = sum(np.asarray(v).nbytes for _, v in leaves)
    if os.path.getsize(path) > size + 2**20 + 100 * len(leaves):
        raise ValueError(f"{path}: {os.path.getsize(path)} bytes, more than this run's state holds.")
    data = load_file(path)
    new = []
    for i, (p, v) in enumerate(leaves):
        a = data.get(f"{i:05d}")
        ref = np.atleast_1d(np.asarray(v))
        if a is None or a.shape != ref.shape or a.dtype != ref.dtype:
            raise ValueError(f"{path}: {p} is {None if a is None else (a.shape, a.dtype)}, expected "
                             f"{(ref.shape, ref.dtype)}.")
        new.append(jax.numpy.asarray(a.reshape(np.shape(v))))
    return jax.tree_util.tree_unflatten(treedef, new), place


def _checkpoint_dirs(out: str) -> list[tuple[int, str]]:
    root = os.path.join(out, "checkpoints")
    found = []
    if os.path.isdir(root):
        for name in os.listdir(root):
            if name.startswith("step_") and name[5:].isdigit():
                found.append((int(name[5:]), os.path.join(root, name)))
    return sorted(found)


# ------------------------------------------------------------------ the run
def train(args, out: str, hp: dict, setup, resume: bool) -> dict:
    """The run of :func:`baselines.training.main` on JAX, into the checked and locked ``out``
    (:class:`JaxRun`)."""
    _require_jax()
    return JaxRun(args, out, hp, setup, resume).run()


class JaxRun:
    """One training run on JAX: the settings checked and the JAX envs drawn
    (:meth:`__init__`), the agent built and compiled (:meth:`build`), the state restored from the
    newest readable checkpoint (:meth:`restore`), then chunks of about ``--eval-freq`` env steps
    trained one after the other, each followed by the evaluation on the validation instances
    that keeps the best model (:meth:`evaluate`), the curriculum's check (:meth:`advance`) and
    a checkpoint when due (:meth:`checkpoint`); the end is the SB3 backend's
    (:func:`baselines.training.select_and_report`)."""

    def __init__(self, args, out: str, hp: dict, setup, resume: bool):
        import gymnasium as gym
        import jax

        jax.config.update("jax_enable_x64", True)  # the envs' physics in float64, as the numba envs

        import envs  # noqa: F401
        from baselines import protocol
        from baselines.evaluate import is_randomized
        from baselines.shaping import goal_spec
        from baselines.training import check_resume_args, curriculum_bases
        from envs import functional

        self.args, self.out, self.hp, self.setup, self.resume = args, out, hp, setup, resume
        self.algo = algo = args.algo
        if resume:
            check_resume_args(out, args)
        self.notes = check_setup(algo, hp, setup)
        for n in self.notes:
            print(f"note: {n}", file=sys.stderr)
        self.n_envs = args.n_envs or setup.n_envs
        self.total = int(args.timesteps or setup.n_timesteps)
        self.gamma = float(hp.get("gamma", 0.99))
        self.shaping_gamma = self.gamma if setup.shaping_gamma == "matched" else float(setup.shaping_gamma)
        self.stages, self.stage_success = setup.curriculum, setup.curriculum_success
        kw = {**args.env_kwargs, **args.train_env_kwargs}
        self.bases = curriculum_bases(args.env, kw, setup.curriculum_kwargs)
        if set(self.bases) - {"line_tol"}:
            raise ValueError(f"curriculum_kwargs {sorted(set(self.bases) - {'line_tol'})}: the JAX backend scales "
                             "line_tol only (a column of the arm's instances).")
        self.normalized = bool(setup.normalize is not None and setup.normalize.get("norm_obs", True))
        if setup.normalize is not None and setup.normalize.get("norm_reward", False):
            raise ValueError("normalize norm_reward=True: the JAX backend normalizes observations only.")
        self.goal = goal_spec(gym.make(args.env, **args.env_kwargs)) if (setup.shaping or setup.log_features) else None
        self.spec = {"env": args.env, "log_features": self.goal if setup.log_features else False,
                     "action_levels": None, "action_repeat": 1, "action_gain": 1.0, "normalized": self.normalized,
                     "backend": "jax"}
        randomized = is_randomized(args.env_kwargs)
        self.pool = int(hp.pop("train_instances", functional.env.POOL if randomized else 1))
        if not 1 <= self.pool <= functional.env.MAX_POOL:
            raise ValueError(f"train_instances={self.pool}: 1 to {functional.env.MAX_POOL}.")
        t0 = time.time()
        self.fenv, self.tparams = functional.make(args.env, seeds=protocol.train_pool(args.seed, self.pool), **kw)
        n_eval = args.eval_episodes if randomized else 1
        self.venv, self.vparams = functional.make(args.env, seeds=protocol.seeds("validation", n_eval), optima=True,
                                                  **args.env_kwargs)
        self.t_opt = np.asarray(self.vparams.instances.t_opt)
        self.line_col = None
        if self.bases:
            from envs.functional.two_link import INSTANCE_LINE_TOL

            self.line_col = INSTANCE_LINE_TOL
        print(f"JAX envs: {self.pool} training and {n_eval} validation instances drawn in {time.time() - t0:.1f} s")
        self.best_dir = os.path.join(out, "best")

    def stage_params(self, p, scale):
        """The env parameters ``p`` at goal scale ``scale`` (``line_tol`` follows the goal scale:
        its task value times the scale)."""
        p = p.replace(goal_scale=float(scale))
        if self.line_col is not None:
            P = p.instances.P.at[:, self.line_col].set(self.bases["line_tol"] * scale)
            p = p.replace(instances=p.instances.replace(P=P))
        return p

    def build(self) -> None:
        """The training and evaluation envs (shaping, log features, failure cost), rejax's
        agent with its configuration, the policy's spaces, the first training state."""
        import gymnasium as gym
        import jax

        from baselines.training import _failure_gamma

        args, setup, hp, algo = self.args, self.setup, self.hp, self.algo
        self.env = training_env(self.fenv, self.goal, setup.shaping, setup.shaping_kind, self.shaping_gamma,
                                bool(setup.log_features), _failure_gamma(setup.failure_cost, self.gamma))
        self.eval_env = training_env(self.venv, self.goal, 0.0, setup.shaping_kind, 1.0, bool(setup.log_features),
                                     None)
        if algo == "ppo":
            unit = self.n_envs * int(hp.get("n_steps", 2048))
        elif algo == "td3":
            unit = self.n_envs * int(hp.get("policy_delay", 2))
        else:
            unit = self.n_envs
        # chunks of whole rollouts (PPO) or vector steps, about --eval-freq each, that add up to the
        # budget within a rollout per chunk (SB3's PPO rounds up to whole rollouts too)
        n_chunks = max(1, -(-self.total // max(1, args.eval_freq)))
        chunk = unit * max(1, -(-self.total // (n_chunks * unit)))
        cfg = algorithm_config(algo, hp, self.n_envs, chunk)
        cfg["normalize_observations"] = self.normalized
        if algo == "td3":  # the zoo's Gaussian action noise (none without noise_type, as SB3)
            cfg["exploration_noise"] = float(setup.noise_std) if setup.noise_type else 0.0
        self.cfg = cfg
        cls = _algorithm_class(algo)
        # the algorithm's numbers as float32 leaves: under x64 a Python float becomes a float64 array
        # and drags the losses and updates it enters into float64
        leaves = {k: (np.float32(v) if isinstance(v, float) else v) for k, v in cfg.items()}
        agent = cls.create(env=self.env, env_params=self.stage_params(self.tparams, self.stages[0]), **leaves)
        # evaluation is this module's, between chunks; the env stays ours (rejax wraps it to cast the
        # observations to Python's float, float64 under x64: ours are float32 already)
        self.agent = agent.replace(eval_callback=_no_evaluation, env=self.env)
        g = gym.make(args.env, **args.env_kwargs)
        # the policy's observation space, as the SB3 backend's (VecLogFeatures appends entries within +-50)
        n_obs = self.env.n_obs
        self.obs_space = (gym.spaces.Box(-np.full(n_obs, 50.0, np.float32), np.full(n_obs, 50.0, np.float32))
                          if setup.log_features else g.observation_space)
        self.act_space = g.action_space
        self.ts = self.agent.init_state(jax.random.PRNGKey(args.seed))

    def restore(self) -> None:
        """The training state and the run's place (steps, stage, best score, evaluations) from
        the newest checkpoint that reads back whole (``resume``); a ``ValueError`` if none does."""
        self.place = {"steps": 0, "stage": 0, "best": None, "log": [], "elapsed_s": 0.0}
        ckpts = _checkpoint_dirs(self.out) if self.resume else []
        for _, path in reversed(ckpts):
            try:
                self.ts, self.place = load_checkpoint(path, self.ts)
                print(f"resumed from {path} ({self.place['steps']} env steps, curriculum stage "
                      f"{self.place['stage'] + 1}/{len(self.stages)})")
                break
            except Exception as exc:  # a truncated or foreign checkpoint: say so, try the previous one
                print(f"--resume: checkpoint {path} is unreadable ({exc}); trying the previous one", file=sys.stderr)
        else:
            if ckpts:
                raise ValueError(f"--resume: none of the {len(ckpts)} checkpoints in {self.out}/checkpoints reads "
                                 "back; pass --force to start afresh.")

    def compile(self) -> None:
        """The training chunk and the evaluation rollout, compiled ahead of time (the compile
        time on its own, ``compile_s``)."""
        import jax

        eval_env, max_steps = self.eval_env, int(self.vparams.max_steps_in_episode)
        train_chunk = jax.jit(lambda a, ts: a.train(train_state=ts)[0])

        @jax.jit
        def evaluate_on(a, ts, params):
            return rollout(eval_env, params, deterministic_act(a, ts), max_steps)

        self.task_vparams = self.stage_params(self.vparams, 1.0)
        self.train_chunk = train_chunk.lower(self.agent, self.ts).compile()
        self.evaluate_on = evaluate_on.lower(self.agent, self.ts, self.task_vparams).compile()

    def export(self):
        """The current policy as the SB3 policy of the same architecture."""
        return export_policy(self.algo, self.ts, self.cfg, self.obs_space, self.act_space)

    def evaluate(self, steps: int, elapsed: float) -> None:
        """The deterministic policy on the validation instances (the task itself), logged to
        ``eval/evaluations.json``; a new best score saves the policy into ``best/``."""
        from baselines.agent_io import save_agent
        from ftsolver.io import write_json_atomic

        ok, t, ret = self.evaluate_on(self.agent, self.ts, self.task_vparams)
        score = float(np.mean(np.asarray(ret)))
        val = summary(ok, t, self.t_opt)
        for k, v in (("timesteps", steps), ("mean_return", score), ("success_rate", val["success_rate"]),
                     ("mean_ratio", val["mean_ratio"])):
            self.evals[k].append(v)
        write_json_atomic(os.path.join(self.out, "eval", "evaluations.json"), {"split": "validation", **self.evals})
        if self.place["best"] is None or score > self.place["best"]:
            self.place["best"] = score
            save_agent(self.best_dir, self.export(), self.algo, normalization(self.ts, self.gamma, self.normalized),
                       self.spec)
            write_json_atomic(os.path.join(self.best_dir, "best.json"),
                              {"steps": steps, "mean_reward": score, "elapsed_s": elapsed, "validation": val})

    def advance(self, steps: int) -> None:
        """On to the next curriculum stage once the policy reaches the stage's goal set on
        ``stage_success`` of the validation instances, or has spent the stage's share."""
        if self.stage == len(self.stages) - 1:
            return
        sok, _, _ = self.evaluate_on(self.agent, self.ts, self.stage_params(self.vparams, self.stages[self.stage]))
        share = (self.total - self.stage_start) // (len(self.stages) - self.stage)
        reached = float(np.mean(np.asarray(sok))) >= self.stage_success
        if reached or steps - self.stage_start >= share:
            self.place["log"].append({"stage": self.stage, "goal_scale": self.stages[self.stage], "end_step": steps,
                                      "reached": bool(reached)})
            self.stage += 1
            self.stage_start = steps
            self.agent = self.agent.replace(env_params=self.stage_params(self.tparams, self.stages[self.stage]))
            print(f"curriculum stage {self.stage + 1}/{len(self.stages)}: goal scale {self.stages[self.stage]:g} "
                  f"from {steps} env steps")

    def checkpoint(self, steps: int, elapsed: float) -> None:
        """The whole training state with the run's place; the newest :data:`KEEP_CHECKPOINTS`
        kept (a state holds the replay buffer)."""
        self.place.update(steps=steps, stage=self.stage, elapsed_s=elapsed, stage_start=self.stage_start)
        save_checkpoint(os.path.join(self.out, "checkpoints", f"step_{steps}"), self.ts, self.place)
        for _, old in _checkpoint_dirs(self.out)[:-KEEP_CHECKPOINTS]:
            shutil.rmtree(old, ignore_errors=True)

    def run(self) -> dict:
        import dataclasses

        import jax
        import jax.numpy as jnp

        from baselines.agent_io import save_agent
        from baselines.training import select_and_report
        from ftsolver.io import write_json_atomic

        args, out = self.args, self.out
        self.build()
        self.restore()
        args_path = os.path.join(out, "args.json")
        if not self.resume or not os.path.exists(args_path):
            write_json_atomic(args_path, dataclasses.asdict(args))
            write_json_atomic(os.path.join(out, "env_kwargs.json"), args.env_kwargs)
        place = self.place
        self.stage = int(place["stage"])
        steps = int(place["steps"])
        prior_s = float(place["elapsed_s"])
        self.stage_start = int(place.get("stage_start", 0))
        # the exporter's libraries loaded before the clock starts, as the SB3 backend has them
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401

        # --time-budget counts from here, the compilation included (a real cost of this backend)
        t_start = time.time()
        steps_at_start = steps
        self.compile()
        compile_s = time.time() - t_start
        self.evals = place.setdefault("evals", {"timesteps": [], "mean_return": [], "success_rate": [],
                                                "mean_ratio": []})
        out_of_time = False
        diverged = None
        last_ckpt = steps
        self.agent = self.agent.replace(env_params=self.stage_params(self.tparams, self.stages[self.stage]))
        progress = _progress(self.total, steps, args.progress)
        while steps < self.total:
            self.ts = self.train_chunk(self.agent, self.ts)
            jax.block_until_ready(self.ts)
            steps = int(self.ts.global_step)
            progress(steps)
            if not all(bool(jnp.all(jnp.isfinite(x))) for x in jax.tree_util.tree_leaves(self.ts.actor_ts.params)):
                diverged = {"env_steps": steps, "error": "the policy's parameters are NaN or inf"}
                print(f"training diverged at {steps} env steps; the run ends with its best model so far",
                      file=sys.stderr)
                break
            elapsed = prior_s + time.time() - t_start
            self.evaluate(steps, elapsed)
            self.advance(steps)
            if args.time_budget is not None and elapsed >= args.time_budget:
                out_of_time = True
            if steps - last_ckpt >= args.checkpoint_freq or out_of_time or steps >= self.total:
                self.checkpoint(steps, elapsed)
                last_ckpt = steps
            if out_of_time:
                break
        progress(None)
        wall = time.time() - t_start
        have_last = diverged is None
        if have_last:
            save_agent(out, self.export(), self.algo, normalization(self.ts, self.gamma, self.normalized), self.spec)
        fields = self.report_fields(steps, steps_at_start, prior_s, wall, compile_s, out_of_time, diverged)
        return select_and_report(args, out, have_last=have_last, best_dir=self.best_dir, fields=fields)

    def report_fields(self, steps, steps_at_start, prior_s, wall, compile_s, out_of_time, diverged) -> dict:
        """The training's part of ``report.json`` (plain data): steps, time, compile time,
        curriculum, settings (rejax's configuration among them)."""
        setup, hp, cfg = self.setup, self.hp, self.cfg
        new = steps - steps_at_start
        fields = {
            "backend": "jax", "backend_notes": self.notes,
            "training_steps": steps, "time_budget_s": self.args.time_budget, "stopped_by_time_budget": out_of_time,
            "diverged": diverged, "wall_time_s": prior_s + wall, "wall_time_this_invocation_s": wall,
            "compile_s": compile_s,
            # training (and its evaluations) after the compilation, and with it
            "steps_per_s": new / (wall - compile_s) if wall > compile_s and new > 0 else None,
            "steps_per_s_with_compile": new / wall if wall > 0 and new > 0 else None,
            "training_instances": self.pool,
            "curriculum": {"goal_scales": self.stages, "success_to_advance": self.stage_success,
                           "stages": self.place["log"], "also_scaled": self.bases},
            "hyperparameters": {**{k: (str(v) if k == "policy_kwargs" else v) for k, v in hp.items()},
                                "n_envs": self.n_envs, "shaping": setup.shaping, "shaping_kind": setup.shaping_kind,
                                "shaping_gamma": self.shaping_gamma, "log_features": setup.log_features,
                                "normalize": setup.normalize, "failure_cost": setup.failure_cost,
                                "rejax": {k: (list(v) if isinstance(v, tuple) else v) for k, v in cfg.items()
                                          if not isinstance(v, dict)} | {"agent_kwargs": cfg.get("agent_kwargs")}},
        }
        json.dumps(fields)  # plain data
        return fields


def _no_evaluation(algo, ts, rng):
    return ()


def _progress(total: int, start: int, show: bool):
    """A progress bar over env steps (tqdm where installed and asked for); ``bar(None)`` closes it."""
    if not show:
        return lambda n: None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return lambda n: None
    bar = tqdm(total=total, initial=start, unit="step", unit_scale=True, desc="jax")
    last = [start]

    def update(n):
        if n is None:
            bar.close()
            return
        bar.update(max(0, n - last[0]))
        last[0] = n

    return update
