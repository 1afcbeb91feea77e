"""Wrappers that perturb an ftgym env, for robustness studies."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from .base import positive


class ActionNoise(gym.ActionWrapper):
    """Gaussian noise on every action: ``a + N(0, (sigma * 2)^2)`` per component, then
    clipped to [-1, 1] (``sigma`` is a fraction of the action range [-1, 1]; the default
    5 % is a standard deviation of 0.1).  Seeded by ``reset(seed=...)``, so an episode is
    reproducible.

    >>> import gymnasium as gym, envs
    >>> from envs.wrappers import ActionNoise
    >>> env = ActionNoise(gym.make("ftgym/SlidingMass-v0"), sigma=0.05)
    >>> obs, _ = env.reset(seed=0)
    """

    def __init__(self, env, sigma: float = 0.05):
        super().__init__(env)
        space = env.action_space
        if not (isinstance(space, gym.spaces.Box) and np.all(space.low == -1.0) and np.all(space.high == 1.0)):
            raise ValueError(f"ActionNoise needs Box(-1, 1) actions (ftgym's envs); {env} has {space}.")
        self.sigma = positive("sigma", sigma, "(a fraction of the action range)")
        self._rng = np.random.default_rng()

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng([seed, 0x5EED])
        return self.env.reset(seed=seed, options=options)

    def action(self, action):
        a = np.asarray(action, np.float64)
        noisy = a + self._rng.normal(0.0, 2.0 * self.sigma, a.shape)
        return np.clip(noisy, -1.0, 1.0).astype(np.float32)
