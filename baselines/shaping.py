"""Potential-based reward shaping (Ng et al. 1999): it keeps the optimal policy.

``r' = r + gamma * Phi(s') - Phi(s)`` with ``Phi(s) = -scale * |goal-relative part of
the observation|_1`` (``kind="l1"``) or ``-scale * log(1 + sum_k |o_k| / tol_k)``
(``kind="log"``: steep near the goal, where the tolerance must be met; ``tol_k`` the
goal tolerances in observation units, the env's ``goal_tolerances``); ``shaping_kind="position"``
in train.py is the l1 potential on the position errors alone (the env's ``position_dims``): with the rates in the
potential, every acceleration is paid for at once and only refunded when braking, which
teaches creeping. the first ``k`` observation entries of every ftgym env are the
distance to the goal in normalized units (mass: position and velocity errors; 2R: tip
error, joint errors, joint rates; bead: position error).  With ``gamma = 1`` the shaped
return differs from the plain one by ``Phi(s_T) - Phi(s_0)`` only.
"""

from __future__ import annotations

import numpy as np

try:
    from stable_baselines3.common.vec_env import VecEnvWrapper
except ImportError:  # pragma: no cover
    VecEnvWrapper = object

def goal_spec(env) -> dict:
    """What shaping and log features need of an env, read from its public interface:
    ``{"goal_dims", "position_dims", "tol"}`` (the goal tolerances in observation units of
    the env's instance as made)."""
    u = getattr(env, "unwrapped", env)
    return {"goal_dims": int(u.goal_dims), "position_dims": int(u.position_dims),
            "tol": [float(t) for t in u.goal_tolerances]}


class VecPotentialShaping(VecEnvWrapper):
    """Adds ``gamma Phi(s') - Phi(s)`` to the rewards of a SB3 VecEnv (raw observations:
    put it below VecNormalize)."""

    def __init__(self, venv, goal_dims: int, scale: float = 1.0, gamma: float = 1.0, kind: str = "l1",
                 tol=None):
        super().__init__(venv)
        if kind not in ("l1", "log"):
            raise ValueError(f'kind={kind!r}: use "l1" or "log".')
        self.k, self.scale, self.gamma, self.kind = goal_dims, scale, gamma, kind
        self.tol = None if tol is None else np.asarray(tol, float)
        self._phi = None

    def _potential(self, obs):
        err = np.abs(np.asarray(obs, float)[:, : self.k])
        if self.kind == "log":
            return -self.scale * np.log1p((err / self.tol).sum(axis=1))
        return -self.scale * err.sum(axis=1)

    def reset(self):
        obs = self.venv.reset()
        self._phi = self._potential(obs)
        return obs

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        nxt = self._potential(obs)
        for i, d in enumerate(done):
            if d:  # the potential of the state the episode ended in, not of the reset one
                nxt_i = self._potential(infos[i]["terminal_observation"][None])[0]
                rew[i] += self.gamma * nxt_i - self._phi[i]
        shaped = np.where(done, rew, rew + self.gamma * nxt - self._phi)
        self._phi = nxt
        return obs, shaped.astype(np.float32), done, infos


def log_features(obs, goal_dims: int, tol) -> np.ndarray:
    """``obs`` with ``sign(o_k) log(1 + |o_k| / tol_k)`` appended for the goal-relative
    entries: resolution at the scale of the goal tolerance, where raw normalized
    observations are ~1e-3 and an MLP cannot tell them apart."""
    obs = np.asarray(obs, np.float32)
    o = obs[..., :goal_dims]
    extra = np.sign(o) * np.log1p(np.abs(o) / np.asarray(tol, np.float32))
    return np.concatenate([obs, extra.astype(np.float32)], axis=-1)


class VecLogFeatures(VecEnvWrapper):
    """Appends :func:`log_features` to the observations of a SB3 VecEnv."""

    def __init__(self, venv, goal_dims: int, tol):
        from gymnasium import spaces

        self.k, self.tol = goal_dims, np.asarray(tol, np.float32)
        box = venv.observation_space
        hi = np.concatenate([box.high, np.full(goal_dims, 50.0, np.float32)])
        super().__init__(venv, observation_space=spaces.Box(-hi, hi, dtype=np.float32))

    def reset(self):
        return log_features(self.venv.reset(), self.k, self.tol)

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        for inf in infos:
            if "terminal_observation" in inf:
                inf["terminal_observation"] = log_features(inf["terminal_observation"], self.k, self.tol)
        return log_features(obs, self.k, self.tol), rew, done, infos
