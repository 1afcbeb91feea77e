"""Trained agents behind SB3's ``predict`` on raw env observations."""

from __future__ import annotations

import os

import numpy as np

TRAINED_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "trained")


def slug(env_id: str) -> str:
    return env_id.replace("/", "__")


class TrainedPolicy:
    """A policy network plus the observation statistics it was trained with.

    ``model`` is anything with SB3's ``predict`` (an SB3 policy or algorithm).

    ``predict`` takes raw observations (as the env returns them), normalizes them with
    the saved VecNormalize statistics and returns the deterministic action by default.
    """

    def __init__(self, model, obs_mean=None, obs_var=None, clip_obs=10.0, epsilon=1e-8, env_kwargs=None,
                 log_features: dict | None = None, action_levels: int | None = None, action_repeat: int = 1,
                 action_gain: float = 1.0):
        from .actions import check_gain, level_values

        self.model = model
        self.algo = None  # the algorithm's name, where the policy was loaded from an agent folder
        self.action_levels = int(action_levels) if action_levels else None
        self._values = None if self.action_levels is None else level_values(self.action_levels)
        self.action_repeat = int(action_repeat or 1)
        self.action_gain = check_gain(action_gain if action_gain is not None else 1.0)
        self._held = None
        self._age = 0
        self.log_features = log_features or None  # {"goal_dims", "tol"} of the task trained on
        self.obs_mean = None if obs_mean is None else np.asarray(obs_mean, np.float64)
        self.obs_var = None if obs_var is None else np.asarray(obs_var, np.float64)
        self.clip_obs = clip_obs
        self.epsilon = epsilon
        self.env_kwargs = env_kwargs or {}

    def normalize(self, obs):
        if self.log_features is not None:
            from .shaping import log_features

            obs = log_features(obs, self.log_features["goal_dims"], self.log_features["tol"])
        obs = np.asarray(obs, np.float64)
        if self.obs_mean is None:
            return obs.astype(np.float32)
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def reset(self):
        """Start of an episode: forget the held action (``action_repeat > 1``)."""
        self._held, self._age = None, 0

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """The action in the env's own Box(-1, 1) (discrete levels mapped, the gain applied, repeats held)."""
        if self.action_repeat > 1 and self._held is not None and self._age < self.action_repeat:
            self._age += 1
            return self._held.copy(), state
        a, state = self.model.predict(self.normalize(observation), state=state, episode_start=episode_start,
                                      deterministic=deterministic)
        if self._values is not None:
            a = self._values[np.asarray(a, np.int64)].astype(np.float32)
        elif self.action_gain != 1.0:
            from .actions import apply_gain

            a = apply_gain(a, self.action_gain)
        self._held, self._age = np.asarray(a), 1
        return a, state

    @classmethod
    def load(cls, folder: str):
        """From an agent folder (``policy.safetensors`` + ``agent.json``, see
        :mod:`baselines.agent_io`): the network is built from JSON and the weights are
        tensors; nothing in the folder is unpickled or run."""
        from .agent_io import load_agent

        policy, meta = load_agent(folder)
        spec = meta["spec"]
        mean = var = None
        clip, eps = 10.0, 1e-8
        norm = meta.get("normalization")
        if norm is not None and norm.get("obs_rms") is not None:
            mean, var = norm["obs_rms"]["mean"], norm["obs_rms"]["var"]
            clip, eps = norm["clip_obs"], norm["epsilon"]
        kwargs = {}
        kw_path = os.path.join(folder, "env_kwargs.json")
        if os.path.lexists(kw_path):
            from ftsolver.io import read_json

            kwargs = read_json(kw_path, 2**20, within=folder, what="env arguments file")
            if not isinstance(kwargs, dict) or not all(isinstance(k, str) for k in kwargs):
                raise ValueError(f"{kw_path}: an object of env arguments is expected.")
        pol = cls(policy, mean, var, clip, eps, kwargs, spec.get("log_features") or None, spec.get("action_levels"),
                  spec.get("action_repeat", 1), spec.get("action_gain", 1.0))
        pol.algo = meta.get("algo")  # "ppo", "sac" or "td3", as agent.json names it
        return pol


def trained_folder(env_id: str, variant: str | None = None, algo: str = "ppo") -> str:
    """``baselines/trained/<env>[__<variant>][__<algo>]/`` (PPO's folders carry no suffix)."""
    from .agent_io import _policy_classes

    if algo not in _policy_classes():
        raise ValueError(f"algo={algo!r}: one of {sorted(_policy_classes())}.")
    name = slug(env_id) + (f"__{variant}" if variant else "") + ("" if algo == "ppo" else f"__{algo}")
    return os.path.join(TRAINED_DIR, name)


def shipped_agents() -> list[dict]:
    """Every shipped agent: ``{"env", "variant", "algo", "folder"}`` (from the folders' JSON)."""
    out = []
    if not os.path.isdir(TRAINED_DIR):
        return out
    for name in sorted(os.listdir(TRAINED_DIR)):
        meta_path = os.path.join(TRAINED_DIR, name, "agent.json")
        if not os.path.exists(meta_path):
            continue
        from .agent_io import read_meta

        meta = read_meta(os.path.join(TRAINED_DIR, name))
        env_id, algo = meta["spec"].get("env"), meta.get("algo", "ppo")
        rest = name[len(slug(env_id)):].lstrip("_") if env_id and name.startswith(slug(env_id)) else ""
        if algo != "ppo" and rest.endswith(algo):
            rest = rest[: -len(algo)].rstrip("_")
        out.append({"env": env_id, "variant": rest or None, "algo": algo, "folder": os.path.join(TRAINED_DIR, name)})
    return out


def load_trained(env_id: str, variant: str | None = None, algo: str = "ppo", *,
                 folder: str | None = None) -> TrainedPolicy:
    """The shipped agent of ``algo`` (``"ppo"``, ``"sac"``, ``"td3"``) for ``env_id``
    (``baselines/trained/<env>[__<variant>][__<algo>]/``).  Variants: ``"chapter"`` and
    ``"workspace"``, the generalists trained on the task presets of that name (they see the
    instance's parameters: play them with ``task_distribution=...`` and
    ``observe_params=True``; ``"random"``, the chapter preset's deprecated name, loads the
    chapter agent with a deprecation warning);
    ``"mu0.3"`` (the mass with friction) and ``"path"`` (the arm's path control), trained on
    the instance in their ``env_kwargs``; ``"chapter_path"`` and ``"workspace_path"``, the
    arm's generalists in path control.  :func:`shipped_agents` lists what there is.

    ``folder=`` loads an agent folder of your own (a ``train.py --out``) in the same safe way.

    >>> pol = load_trained("ftgym/SlidingMass-v0")   # doctest: +SKIP
    >>> action, _ = pol.predict(obs)                   # doctest: +SKIP
    """
    if variant == "random" and folder is None:  # the chapter preset's deprecated name
        import warnings

        warnings.warn('variant="random" is the chapter preset under its old name: use variant="chapter" (the '
                      "old name will be removed)", DeprecationWarning, stacklevel=2)
        variant = "chapter"
    folder = folder or trained_folder(env_id, variant, algo)
    if not os.path.isdir(folder) or not os.listdir(folder):
        have = [f"{a['variant']}/{a['algo']}" for a in shipped_agents() if a["env"] == env_id]
        raise FileNotFoundError(
            f"no trained agent for {env_id!r} (variant={variant!r}, algo={algo!r}) in {folder}: train one with "
            f"`python train.py --env {env_id} --algo {algo} --out {folder}`"
            + (f"; shipped for this env (variant/algo): {', '.join(have)}" if have else "")
        )
    return TrainedPolicy.load(folder)
