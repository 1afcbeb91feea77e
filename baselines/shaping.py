"""Potential-based reward shaping (Ng et al. 1999): it keeps the optimal policy.

``r' = r + gamma * Phi(s') - Phi(s)`` with ``Phi(s) = -scale * |goal-relative part of
the observation|_1``: the first ``k`` observation entries of every ftgym env are the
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


class VecPotentialShaping(VecEnvWrapper):
    """Adds ``gamma Phi(s') - Phi(s)`` to the rewards of a SB3 VecEnv (raw observations:
    put it below VecNormalize)."""

    def __init__(self, venv, goal_dims: int, scale: float = 1.0, gamma: float = 1.0):
        super().__init__(venv)
        self.k, self.scale, self.gamma = goal_dims, scale, gamma
        self._phi = None

    def _potential(self, obs):
        return -self.scale * np.abs(np.asarray(obs)[:, : self.k]).sum(axis=1)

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
