"""Potential-based reward shaping (Ng et al. 1999): it keeps the optimal policy.

``r' = r + gamma * Phi(s') - Phi(s)`` with ``Phi(s) = -scale * |goal-relative part of
the observation|_1`` (``kind="l1"``) or ``-scale * log(1 + sum_k |o_k| / tol_k)``
(``kind="log"``: steep near the goal, where the tolerance must be met; ``tol_k`` the
default goal tolerances in observation units). the first ``k`` observation entries of every ftgym env are the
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

GOAL_DIMS = {"ftgym/SlidingMass-v0": 2, "ftgym/TwoLinkLine-v0": 6, "ftgym/Brachistochrone-v0": 2}

GOAL_TOL = {  # the default goal tolerances in observation units (for the "log" potential)
    "ftgym/SlidingMass-v0": [5e-5, 1e-3],
    "ftgym/TwoLinkLine-v0": [5e-4, 5e-4, 3e-4, 3e-4, 2.5e-3, 2.5e-3],
    "ftgym/Brachistochrone-v0": [3.5e-3, 3.5e-3],
}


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
