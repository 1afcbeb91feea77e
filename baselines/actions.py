"""Action parameterizations for the study: discrete levels, action repeat and action gain.

* ``levels=n``: each actuator takes one of ``n`` evenly spaced values of ``[-1, 1]``
  (``n = 2``: pure bang-bang, ``n = 3``: bang-off-bang, ...).  PPO then samples a
  categorical per actuator (``MultiDiscrete``) instead of a Gaussian.
* ``action_repeat=K``: the policy decides every ``K`` env steps and the action is held.
* ``action_gain=G``: the env receives ``clip(G a, -1, 1)`` of the policy's action ``a``.  A
  Gaussian policy's mean is a smooth function of the state, and across a bang-bang switching
  surface it ramps from one bound to the other over many steps (the mass's workspace
  generalist took 25 steps, 0.5 s, from +1 to -0.5: most of its 1.20 x t_opt); with a gain
  the same smooth mean saturates ``G`` times sooner.  The exploration noise is scaled by
  ``G`` too: lower ``log_std_init`` by ``log G`` to keep it.

Training applies them as VecEnv layers (``VecDiscreteActions``, ``VecActionGain``, and the repeat inside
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


def check_gain(gain) -> float:
    """``action_gain`` validated: a finite number >= 1 (1: no gain)."""
    ok = isinstance(gain, (int, float, np.integer, np.floating)) and not isinstance(gain, bool)
    if not ok or not np.isfinite(gain) or gain < 1.0:
        raise ValueError(f"action_gain={gain!r}: need a finite number >= 1 (1 = the policy's action as it is).")
    return float(gain)


def apply_gain(actions, gain: float) -> np.ndarray:
    """``clip(gain * actions, -1, 1)`` as float32 (the env's Box)."""
    return np.clip(gain * np.asarray(actions, np.float64), -1.0, 1.0).astype(np.float32)


class VecActionGain(VecEnvWrapper):
    """The policy's Box(-1, 1) action multiplied by ``gain`` and clipped before the env below."""

    def __init__(self, venv, gain: float):
        self.gain = check_gain(gain)
        super().__init__(venv)

    def step_async(self, actions):
        self.venv.step_async(apply_gain(actions, self.gain))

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
