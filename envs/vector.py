"""Native vector environments: many instances stepped as one batch.

``gym.make_vec("ftgym/SlidingMass-v0", num_envs=1024, vectorization_mode="vector_entry_point")``
returns one of these.  Each sub-env keeps its own instance (sampled exactly as the
single env samples it, from ``seed + i``), and the physics of all sub-envs is advanced
together: batched numpy (mass, bead) or a compiled loop over the sub-envs (2R) around
the very integrators of the single envs, so both give identical trajectories.

The batch arrays are the state of record: the sub-env objects hold the instances
(parameters, tolerances, ``optimal()``), not the running state.
Autoreset follows Gymnasium's default ``NEXT_STEP`` mode: the step after an episode
ended resets that sub-env and returns its first observation (reward 0).  The time limit
of the registration (``max_episode_steps``) truncates.  :class:`SB3VecEnv` adapts any of
them to stable-baselines3.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numba import njit

from ftsolver.bead import bead_steps

from .brachistochrone import BrachistochroneEnv
from .sliding_mass import SlidingMassEnv, step_mass
from .two_link import TwoLinkLineEnv, _tip_and_line_distance, arm_step


class _BatchedEnv(VectorEnv):
    """Common bookkeeping; subclasses implement ``_gather(i)`` and ``_physics(actions)``."""

    single_cls = None
    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, **kwargs):
        if int(num_envs) < 1:
            raise ValueError(f"num_envs={num_envs} must be >= 1.")
        self.num_envs = int(num_envs)
        kwargs.pop("render_mode", None)
        self.envs = [self.single_cls(**kwargs) for _ in range(self.num_envs)]
        e0 = self.envs[0]
        self.single_observation_space = e0.observation_space
        self.single_action_space = e0.action_space
        self.observation_space = batch_space(e0.observation_space, self.num_envs)
        self.action_space = batch_space(e0.action_space, self.num_envs)
        self.dt = e0.dt
        self.max_episode_steps = max_episode_steps or int(round(e0.max_time / e0.dt))
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.time = np.zeros(self.num_envs)
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._first_obs = None

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if np.isscalar(seed) else list(seed)
        else:
            seeds = [None] * self.num_envs
        obs = []
        for i, (e, s) in enumerate(zip(self.envs, seeds)):
            o, _ = e.reset(seed=s, options=options)
            obs.append(o)
            self._gather(i)
        self.steps[:] = 0
        self.time[:] = 0.0
        self._needs_reset[:] = False
        return np.stack(obs), {}

    def reset_at(self, i: int):
        """Start a new episode in sub-env ``i`` now and return its first observation (for
        callers that reset in the same step, as SB3's VecEnv protocol does); it cancels the
        autoreset that sub-env would otherwise get at its next step."""
        self._needs_reset[i] = False
        return self._reset_one(i)

    def cancel_autoresets(self):
        """Forget the pending next-step autoresets (the caller resets the sub-envs itself)."""
        self._needs_reset[:] = False

    def _reset_one(self, i):
        """Autoreset of sub-env i.  With a fixed instance the first observation is
        cached: nothing is resampled, so the sub-env's reset would return it again."""
        e = self.envs[i]
        if e.randomize or self._first_obs is None:
            o, _ = e.reset()
            if not e.randomize:
                self._first_obs = o
        else:
            o = self._first_obs
        self._restart(i)
        self.steps[i] = 0
        self.time[i] = 0.0
        return o

    def _restart(self, i):
        """Back to the start: the instance is resampled only when the env randomizes."""
        if self.envs[i].randomize:
            self._gather(i)
        else:
            self._start_state(i)

    def _gather_all(self):
        for i in range(self.num_envs):
            self._gather(i)

    def _check_actions(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        want = (self.num_envs,) + tuple(self.single_action_space.shape)
        if a.shape != want and not (a.ndim == 1 and want[1:] == (1,) and a.shape == want[:1]):
            raise ValueError(f"actions of shape {a.shape}: expected {want} (num_envs, *action_shape).")
        a = a.reshape(self.num_envs, -1)
        if not np.all(np.isfinite(a)):
            raise ValueError("actions contain NaN or inf; pass finite values in [-1, 1].")
        return np.clip(a, -1.0, 1.0)

    def step(self, actions):
        a = self._check_actions(actions)
        obs, reward, terminated, success, t = self._physics(a)
        self.steps += 1
        self.time = t
        truncated = self.steps >= self.max_episode_steps  # as TimeLimit: also when terminated
        done_before = np.nonzero(self._needs_reset)[0]
        for i in done_before:  # NEXT_STEP autoreset
            obs[i] = self._reset_one(i)
            reward[i] = 0.0
            terminated[i] = truncated[i] = False
            success[i] = False
        self._needs_reset = terminated | truncated
        info = {"time": self.time.copy(), "is_success": success.copy()}
        return obs, reward, terminated, truncated, info

    # the sub-envs' optima (the oracle per instance)
    def optimal(self, i: int):
        return self.envs[i].optimal()


# ------------------------------------------------------------------------ mass
class SlidingMassVectorEnv(_BatchedEnv):
    single_cls = SlidingMassEnv

    def __init__(self, num_envs=1, max_episode_steps=None, **kwargs):
        super().__init__(num_envs, max_episode_steps, **kwargs)
        n = self.num_envs
        self.x = np.zeros(n)
        self.v = np.zeros(n)
        self._P = np.zeros((n, 6))
        self._par = np.zeros((n, 6))  # m, fr, k, lo, hi, distance
        self._tol = np.zeros((n, 2))
        self._obs_extra = np.zeros((n, len(self.envs[0].param_observation())))
        self._gather_all()

    def _start_state(self, i):
        self.x[i] = self.v[i] = 0.0

    def _gather(self, i):
        e = self.envs[i]
        self.x[i], self.v[i] = e.state
        self._P[i] = e._prop(self.dt)
        lo, hi = e.system.force_limits
        self._par[i] = (e._m, e._fr, e._k, lo, hi, e.distance)
        self._tol[i] = (e.pos_tol, e.vel_tol)
        self._obs_extra[i] = e.param_observation()

    def _physics(self, a):
        m, fr, k, lo, hi, dist = self._par.T
        f = lo + 0.5 * (a[:, 0] + 1.0) * (hi - lo)
        x, v = self.x, self.v
        net = f - k * x
        s = np.where(v != 0.0, np.sign(v), np.sign(net))
        stuck = (v == 0.0) & (np.abs(net) <= fr)
        u = (f - s * fr) / m
        P = self._P
        x1 = P[:, 0] * x + P[:, 1] * v + P[:, 4] * u
        v1 = P[:, 2] * x + P[:, 3] * v + P[:, 5] * u
        x1 = np.where(stuck, x, x1)
        v1 = np.where(stuck, 0.0, v1)
        event = (fr > 0.0) & ~stuck & (v1 * s <= 0.0)
        for i in np.nonzero(event)[0]:  # stick-slip: the single env's exact stepping
            e = self.envs[i]
            x1[i], v1[i] = step_mass(x[i], v[i], f[i], self.dt, e._m, e._fr, e._prop, e._k)
        self.x, self.v = x1, v1
        success = (np.abs(x1 - dist) <= self._tol[:, 0]) & (np.abs(v1) <= self._tol[:, 1])
        e0 = self.envs[0]
        cols = [(x1 - dist) / e0.L, v1 / e0.V]
        obs = np.stack(cols, 1)
        if e0.observe_params:
            obs = np.concatenate([obs, self._obs_extra], 1)
        obs = np.clip(obs.astype(np.float32), -50, 50)
        return obs, np.full(self.num_envs, -self.dt), success.copy(), success, self.time + self.dt


# ------------------------------------------------------------------------ 2R arm
@njit(cache=True)
def _arm_batch(Y, P, Q, dt, nsub, par, ab, tol, out_obs, line_tol, pos_tol, vel_tol, qg, L):
    """Every sub-env's arm (its own parameters ``par[i] = (m1, m2, l1, l2, g)``) one step."""
    n = Y.shape[0]
    fail = np.zeros(n, dtype=np.bool_)
    succ = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        m1, m2, l1, l2, g = par[i, 0], par[i, 1], par[i, 2], par[i, 3], par[i, 4]
        y = arm_step(Y[i], P[i], Q[i], dt, nsub, m1, m2, l1, l2, g)
        Y[i] = y
        x, yy, off = _tip_and_line_distance(y[0], y[1], l1, l2, ab[i, 0], ab[i, 1], ab[i, 2], ab[i, 3])
        fail[i] = off > line_tol
        succ[i] = (not fail[i]) and math.hypot(x - ab[i, 2], yy - ab[i, 3]) <= pos_tol and \
            max(abs(y[2]), abs(y[3])) <= vel_tol
        out_obs[i, 0] = (x - ab[i, 2]) / L[i]
        out_obs[i, 1] = (yy - ab[i, 3]) / L[i]
        out_obs[i, 2] = (y[0] - qg[i, 0]) / math.pi
        out_obs[i, 3] = (y[1] - qg[i, 1]) / math.pi
        out_obs[i, 4] = y[2] / 20.0
        out_obs[i, 5] = y[3] / 20.0
    return fail, succ


class TwoLinkLineVectorEnv(_BatchedEnv):
    """Torque control only (path mode keeps a per-instance table: use the single env)."""

    single_cls = TwoLinkLineEnv

    def __init__(self, num_envs=1, max_episode_steps=None, **kwargs):
        if kwargs.get("control", "torque") != "torque":
            raise ValueError('the vector TwoLinkLine supports control="torque"; use gym.make for "path".')
        super().__init__(num_envs, max_episode_steps, **kwargs)
        n = self.num_envs
        self.Y = np.zeros((n, 4))
        self.ab = np.zeros((n, 4))
        self.qg = np.zeros((n, 2))
        self.L = np.ones(n)
        self.par = np.zeros((n, 5))  # m1, m2, l1, l2, g of each instance
        self.lim = np.zeros((n, 2, 2))  # its torque limits
        self._obs_extra = np.zeros((n, len(self.envs[0].param_observation())))
        self._gather_all()

    def _start_state(self, i):
        self.Y[i, :2] = self.envs[i].q_start
        self.Y[i, 2:] = 0.0

    def _gather(self, i):
        e = self.envs[i]
        self.Y[i] = e.state
        self.ab[i] = e._ab
        self.qg[i] = e._qg
        self.L[i] = e.length
        self.par[i] = e.arm.params
        self.lim[i] = e.actuator_limits
        self._obs_extra[i] = e.param_observation()

    def _physics(self, a):
        e0 = self.envs[0]
        lo, hi = self.lim[:, :, 0], self.lim[:, :, 1]
        tau = lo + 0.5 * (a + 1.0) * (hi - lo)
        obs = np.empty((self.num_envs, 6))
        fail, succ = _arm_batch(self.Y, np.ascontiguousarray(tau[:, 0]), np.ascontiguousarray(tau[:, 1]), self.dt,
                                e0.substeps, self.par, self.ab, 0.0, obs, e0.line_tol, e0.pos_tol,
                                e0.vel_tol, self.qg, self.L)
        t = self.time + self.dt
        if e0.observe_params:
            obs = np.concatenate([obs, self._obs_extra], 1)
        reward = -self.dt - np.where(fail, e0.max_time - t, 0.0)
        return np.clip(obs.astype(np.float32), -50, 50), reward, fail | succ, succ, t


# ------------------------------------------------------------------------ bead
class BrachistochroneVectorEnv(_BatchedEnv):
    single_cls = BrachistochroneEnv

    def __init__(self, num_envs=1, max_episode_steps=None, **kwargs):
        super().__init__(num_envs, max_episode_steps, **kwargs)
        n = self.num_envs
        self.S = np.zeros((n, 3))
        self.B = np.zeros((n, 4))  # bx, by, dist, vscale
        self.phys = np.zeros((n, 4))  # g, mu, c1, c2 of each instance
        self._obs_extra = np.zeros((n, len(self.envs[0].param_observation())))
        self._gather_all()

    def _start_state(self, i):
        self.S[i] = (0.0, 1.0, 0.0)

    def _gather(self, i):
        e = self.envs[i]
        self.S[i] = e._xyv
        self.B[i] = (e._bx, e._by, e.dist, e.vscale)
        self.phys[i] = (e.g, e.mu, e.c1, e.c2)
        self._obs_extra[i] = e.param_observation()

    def _physics(self, a):
        e0 = self.envs[0]
        dt = self.dt
        h = np.ascontiguousarray(a[:, 0] * (math.pi / 2))
        x0, y0 = self.S[:, 0].copy(), self.S[:, 1].copy()
        v0 = np.abs(self.S[:, 2])
        S = np.stack([x0, y0, v0], 1)
        s = np.empty(self.num_envs)
        bead_steps(S, h, dt, self.phys, s)  # the model's own step (ftsolver.bead), every sub-env
        x1, y1, v1 = S[:, 0], S[:, 1], S[:, 2]
        bx, by, dist, vs = self.B.T
        dx, dy = x1 - x0, y1 - y0
        rx, ry = bx - x0, by - y0
        dd = dx * dx + dy * dy
        w = np.clip(np.where(dd > 0, (rx * dx + ry * dy) / np.where(dd > 0, dd, 1.0), 0.0), 0.0, 1.0)
        success = np.hypot(rx - w * dx, ry - w * dy) <= e0.pos_tol
        t = self.time + dt
        for i in np.nonzero(success)[0]:
            t[i] = self.time[i] + self.envs[i]._time_to_travel(v0[i], h[i], w[i] * abs(s[i]))
        failed = ~success & ((x1 > bx + e0.pos_tol) | (y1 < by - 2 * dist))
        self.S = np.stack([x1, y1, v1], 1)
        obs = np.stack([(x1 - bx) / dist, (y1 - by) / dist, np.abs(v1) / vs], 1)
        if e0.observe_params:
            obs = np.concatenate([obs, self._obs_extra], 1)
        reward = -(t - self.time) - np.where(failed, e0.max_time - t, 0.0)
        return np.clip(obs.astype(np.float32), -50, 50), reward, success | failed, success, t
