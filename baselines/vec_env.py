"""stable-baselines3's view of ftgym's native vector envs (``envs.vector``), through their
public API only (``step``, ``reset``, ``reset_at``, ``cancel_autoresets``)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv


def check_stall_end(value) -> int:
    """``stall_end`` (see :class:`SB3VecEnv`): an integer >= 0, else a ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"stall_end={value!r}: the decisions at an unchanged state that end a training "
                         "episode as a failure, an integer >= 1 (0: off).")
    return int(value)


def discounted_failure_cost(lump: float, decision_time: float, gamma: float) -> float:
    """What waiting ``lump`` seconds for the time limit costs in decisions of ``decision_time``
    seconds under the discount ``gamma``: ``D (1 - gamma^n) / (1 - gamma)`` with ``n = lump / D``
    (``lump`` itself at ``gamma = 1``)."""
    if gamma == 1.0 or lump <= 0.0:
        return max(lump, 0.0)
    d = float(decision_time)
    return d * -math.expm1(lump / d * math.log(gamma)) / (1.0 - gamma)


def check_failure_gamma(value):
    """``failure_gamma``: None (off) or a discount in (0, 1], else a ``ValueError`` naming it."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating))
                              or not 0.0 < float(value) <= 1.0):
        raise ValueError(f"failure_gamma={value!r}: the algorithm's discount, in (0, 1] (None: off).")
    return None if value is None else float(value)


class DiscountedFailure(gym.Wrapper):
    """A single env's failure (terminated without success) charged
    :func:`discounted_failure_cost` of its lump ``-(max_time - time)`` instead of the lump, one
    step of this wrapper being one decision of ``decision_time`` seconds: the training option
    ``failure_cost="discounted"`` for the envs without a native vector version (the arm's path
    control), as :class:`SB3VecEnv`'s ``failure_gamma`` does for the others."""

    def __init__(self, env, gamma: float, decision_time: float):
        super().__init__(env)
        self.gamma = check_failure_gamma(gamma)
        self.decision_time = float(decision_time)

    def step(self, action):
        obs, r, te, tr, info = self.env.step(action)
        if te and not info.get("is_success", False):
            u = self.env.unwrapped
            lump = max(float(u.max_time) - float(u.time), 0.0)
            r = r + lump - discounted_failure_cost(lump, self.decision_time, self.gamma)
        return obs, r, te, tr, info


class SB3VecEnv(VecEnv):
    """stable-baselines3 view of a native vector env (SB3 resets in the same step and
    passes the last observation as ``info["terminal_observation"]``).

    ``action_repeat=K`` holds each action for ``K`` env steps (rewards summed; an episode
    that ends inside the ``K`` steps ends there, and the sub-env is reset again after the
    last of them, so that no step of the next episode is taken with a stale action).

    ``stall_end=K`` (a training option, 0 = off): a sub-env whose observation has stayed
    exactly the same for ``K`` decisions (the mass at rest, held by static friction) ends
    there as a failure, with the reward ``-(max_time - time)``: what waiting for the time
    limit would cost, paid now instead of over a discounted tail.  Its info says
    ``"stalled": True``.

    ``failure_gamma=g`` (a training option, None = off): a failure's lump ``-(max_time - time)``
    (the env's, and the stall's) becomes what waiting for the time limit costs under the
    discount ``g``: ``-D (1 - g^n) / (1 - g)`` for the ``n = (max_time - time) / D`` decisions
    of ``D = action_repeat dt`` left.  With the lump and ``g < 1`` a failure costs far more
    than never arriving (at g = 0.98 and dt = 0.005: up to 2 against at most 0.25), and the
    agent learns to crawl rather than risk one; at ``g = 1`` the two are equal.
    """

    def __init__(self, venv, action_repeat: int = 1, stall_end: int = 0, failure_gamma: float | None = None):
        if int(action_repeat) < 1:
            raise ValueError(f"action_repeat={action_repeat} must be an integer >= 1.")
        self.venv = venv
        self.action_repeat = int(action_repeat)
        self.stall_end = check_stall_end(stall_end)
        self.failure_gamma = check_failure_gamma(failure_gamma)
        self._still = np.zeros(venv.num_envs, dtype=np.int64)
        self._last = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions = None
        self._seed = None

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed)
        self._seed = None
        self._still[:] = 0
        self._last = obs.copy()
        return obs

    def step_async(self, actions):
        self._actions = actions

    def step_wait(self):
        v = self.venv
        n = self.num_envs
        total = np.zeros(n)
        ended = np.zeros(n, dtype=bool)
        infos = [None] * n
        for _ in range(self.action_repeat):
            obs, rew, term, trunc, info = v.step(self._actions)
            live = ~ended
            total[live] += rew[live]
            done = (term | trunc) & live
            if self.failure_gamma is not None:
                for i in np.nonzero(term & live & ~info["is_success"])[0]:  # failures: their lump
                    t_i = float(info["time"][i])
                    total[i] += self._lump(i, t_i) - self._failure_cost(i, t_i)
            for i in np.nonzero(live)[0]:
                d = {"is_success": bool(info["is_success"][i]), "time": float(info["time"][i])}
                if done[i]:
                    d["terminal_observation"] = obs[i].copy()
                    d["TimeLimit.truncated"] = bool(trunc[i])
                    obs[i] = v.reset_at(i)
                infos[i] = d
            v.cancel_autoresets()
            ended |= done
            if ended.all():
                break
        if self.action_repeat > 1:
            for i in np.nonzero(ended)[0]:  # drop the steps taken into the next episode
                obs[i] = v.reset_at(i)
        if self.stall_end:
            self._stalls(obs, total, ended, infos)
        return obs, total.astype(np.float32), ended, infos

    def _stalls(self, obs, total, ended, infos):
        """End the episodes whose observation has not changed for ``stall_end`` decisions."""
        v = self.venv
        if self._last is None:  # stepped before any reset: nothing to compare with yet
            self._last = obs.copy()
            return
        same = np.all(obs == self._last, axis=1) & ~ended
        self._still = np.where(same, self._still + 1, 0)
        for i in np.nonzero(self._still >= self.stall_end)[0]:
            total[i] -= self._failure_cost(i, float(infos[i]["time"]))
            infos[i].update(terminal_observation=obs[i].copy(), stalled=True, is_success=False)
            infos[i]["TimeLimit.truncated"] = False
            ended[i] = True
            obs[i] = v.reset_at(i)
            self._still[i] = 0
        self._last = obs.copy()

    def _lump(self, i: int, time: float) -> float:
        """Sub-env ``i``'s failure penalty at ``time``: waiting for the time limit, undiscounted."""
        return max(float(self.venv.envs[i].max_time) - time, 0.0)

    def _failure_cost(self, i: int, time: float) -> float:
        """What a failure of sub-env ``i`` at ``time`` costs in training: the lump, or with
        ``failure_gamma`` its discounted value (see the class docstring)."""
        lump = self._lump(i, time)
        if self.failure_gamma is None:
            return lump
        return discounted_failure_cost(lump, self.action_repeat * float(self.venv.dt), self.failure_gamma)

    def seed(self, seed=None):
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def close(self):
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv.envs[i], attr_name) for i in self._idx(indices)]

    def set_attr(self, attr_name, value, indices=None):
        for i in self._idx(indices):
            setattr(self.venv.envs[i], attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(self.venv.envs[i], method_name)(*args, **kwargs) for i in self._idx(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._idx(indices)]

    def _idx(self, indices):
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else indices
