"""Wrappers that perturb an ftgym env, for robustness studies."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from .base import positive


class ActionNoise(gym.ActionWrapper):
    """Gaussian noise on every action: the command clipped into [-1, 1] (as the env clips
    it), plus ``N(0, (sigma * 2)^2)`` per component, clipped to [-1, 1] again (``sigma`` is a
    fraction of the action range [-1, 1]; the default 5 % is a standard deviation of 0.1).
    Seeded by ``reset(seed=...)``, so an episode is reproducible.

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
        # the command is clipped into the actuator's range first, as the env would: an action
        # sent beyond it must not drown the noise (an out-of-range 2.0 would have arrived as 1.0
        # nearly always, a saturated actuator without its noise)
        a = np.clip(np.asarray(action, np.float64), -1.0, 1.0)
        noisy = a + self._rng.normal(0.0, 2.0 * self.sigma, a.shape)
        return np.clip(noisy, -1.0, 1.0).astype(np.float32)
