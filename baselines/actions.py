"""Action parameterizations for the study: discrete levels and action repeat.

* ``levels=n``: each actuator takes one of ``n`` evenly spaced values of ``[-1, 1]``
  (``n = 2``: pure bang-bang, ``n = 3``: bang-off-bang, ...).  PPO then samples a
  categorical per actuator (``MultiDiscrete``) instead of a Gaussian.
* ``action_repeat=K``: the policy decides every ``K`` env steps and the action is held.

Training applies them as VecEnv layers (``VecDiscreteActions``, and the repeat inside
``baselines.vec_env.SB3VecEnv`` or :class:`ActionRepeat` for single envs); a trained policy
applies the same two maps to its own output (``baselines.policies.TrainedPolicy``), so it
is played on the unmodified env.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

try:
    from stable_baselines3.common.vec_env import VecEnvWrapper
except ImportError:  # pragma: no cover
    VecEnvWrapper = object


def level_values(levels: int) -> np.ndarray:
    if int(levels) < 2:
        raise ValueError(f"action_levels={levels}: need at least 2 levels (2 = bang-bang).")
    return np.linspace(-1.0, 1.0, int(levels))


class VecDiscreteActions(VecEnvWrapper):
    """``MultiDiscrete([levels] * n)`` actions mapped onto the Box(-1, 1)^n of the env below."""

    def __init__(self, venv, levels: int):
        from gymnasium import spaces

        self.values = level_values(levels)
        n = int(np.prod(venv.action_space.shape))
        super().__init__(venv, action_space=spaces.MultiDiscrete([len(self.values)] * n))

    def step_async(self, actions):
        idx = np.asarray(actions, dtype=np.int64).reshape(self.num_envs, -1)
        self.venv.step_async(self.values[idx].astype(np.float32))

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        return self.venv.step_wait()


class ActionRepeat(gym.Wrapper):
    """Holds each action for ``k`` steps of a single env (rewards summed, stops at the end
    of the episode); for the envs without a native vector version."""

    def __init__(self, env, k: int):
        super().__init__(env)
        if int(k) < 1:
            raise ValueError(f"action_repeat={k} must be an integer >= 1.")
        self.k = int(k)

    def step(self, action):
        total = 0.0
        for _ in range(self.k):
            obs, r, te, tr, info = self.env.step(action)
            total += r
            if te or tr:
                break
        return obs, total, te, tr, info
