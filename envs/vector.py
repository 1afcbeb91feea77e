"""Native vector environments: many instances stepped as one batch.

``gym.make_vec("ftgym/SlidingMass-v0", num_envs=1024, vectorization_mode="vector_entry_point")``
returns one of these.  Each sub-env keeps its own instance (sampled exactly as the
single env samples it, from ``seed + i``), and the physics of all sub-envs is advanced
together by the env's own transition (``transition`` of ``envs.base``: the compiled step,
observation, success and failure of every row), the very function the single env steps
with on its one row: both give identical trajectories, and nothing of an env is written
here.

The batch arrays are the state of record: the sub-env objects hold the instances
(parameters, tolerances, ``optimal()``), not the running state.
Autoreset follows Gymnasium's default ``NEXT_STEP`` mode: the step after an episode
ended resets that sub-env and returns its first observation (reward 0).  The time limit
of the registration (``max_episode_steps``) truncates.  :class:`SB3VecEnv` adapts any of
them to stable-baselines3.
"""

from __future__ import annotations

import math
import os

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numba import njit

from .base import OBS_BOUND
from .brachistochrone import BrachistochroneEnv
from .sliding_mass import SlidingMassEnv
from .two_link import TwoLinkLineEnv

# from this many sub-envs a native vector env steps with its env's parallel transition, where it
# has one and parallel_ok() (the arm's RK4 over the cores: 1.7x at 1024 on 2 cores; below, the
# threads' start costs more than they save)
PARALLEL_ROWS = 256
_PARALLEL = {"ok": None}


def _no_parallel_after_fork():
    _PARALLEL["ok"] = False  # GNU OpenMP's threads do not survive a fork: a forked child steps serially


if hasattr(os, "register_at_fork"):  # no fork where there is none (Windows)
    os.register_at_fork(after_in_child=_no_parallel_after_fork)


def parallel_ok(env=None) -> bool:
    """Whether a parallel transition may run in this process: numba's threading layer must be
    one that is safe from several Python threads (``omp`` or ``tbb``; ``workqueue`` aborts on
    concurrent launches), and this process must not be a fork (GNU OpenMP hangs in a forked
    child whose parent has used it; every forked child steps serially, spawned ones are free).
    Decided once per process, on a two-row trial of ``env``'s parallel transition on its own
    rows (default: the arm's, the one env that has one)."""
    if _PARALLEL["ok"] is None:
        import numba

        e = TwoLinkLineEnv() if env is None else env
        S, P = np.tile(e.state_row(), (2, 1)), np.tile(e.param_row(), (2, 1))
        A = np.zeros((2,) + tuple(e.action_space.shape))
        O, R = np.empty((2, e.observation_space.shape[0])), np.zeros((2, 3 + e.extra_size))
        try:
            e.parallel_transition(S, P, A, e.dt, O, R)
            _PARALLEL["ok"] = numba.threading_layer() in ("omp", "tbb")
        except Exception:  # noqa: BLE001 - any failure of the threaded path: step serially
            _PARALLEL["ok"] = False
    return bool(_PARALLEL["ok"])


@njit(cache=True)
def _clip_actions(a, out):
    """``out = clip(a, -1, 1)``; False (``out`` unfinished) at the first NaN or inf."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            v = a[i, j]
            if not math.isfinite(v):
                return False
            out[i, j] = -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)
    return True


@njit(cache=True)
def _step_outcome(R, O, extra, with_extra, time, max_time, bound, obs, reward, success, failed, t):
    """A batched step's outcome from the transition's results ``R`` (elapsed time, success,
    failure) and observation ``O``, in one pass: the time ``t``, the reward (``-elapsed``, and
    a failure's penalty ``-(max_time - t)``), success, failure, and the observation (with the
    parameters ``extra`` where ``with_extra``) clipped to ``+-bound``, as float32."""
    n, k = O.shape
    for i in range(n):
        el = R[i, 0]
        s = R[i, 1] > 0.0
        f = R[i, 2] > 0.0
        ti = time[i] + el
        t[i] = ti
        reward[i] = -el - (max_time - ti if f else 0.0)
        success[i] = s
        failed[i] = f
        for j in range(k + (extra.shape[1] if with_extra else 0)):
            v = O[i, j] if j < k else extra[i, j - k]
            if v < -bound:  # (NaN stays NaN, as in np.clip)
                v = -bound
            elif v > bound:
                v = bound
            obs[i, j] = v


#: the most sub-envs one native vector env holds
MAX_NUM_ENVS = 65536


def seed_list(seed, num_envs: int) -> list:
    """The sub-envs' reset seeds: ``seed + i`` for one integer, the list itself, or None each."""
    if seed is None:
        return [None] * num_envs
    seeds = [seed + i for i in range(num_envs)] if np.isscalar(seed) else list(seed)
    if len(seeds) != num_envs:
        raise ValueError(f"seed={seed!r}: one integer, or a list of num_envs={num_envs} seeds.")
    return seeds


def checked_actions(actions, num_envs: int, single_space) -> np.ndarray:
    """A batch of actions as float64 rows, clipped to [-1, 1]: a ``ValueError`` for a shape that
    is not ``(num_envs, *action_shape)`` (or ``(num_envs,)`` for one action each) or for NaN or
    inf."""
    a = np.asarray(actions, dtype=np.float64)
    want = (num_envs,) + tuple(single_space.shape)
    if a.shape != want and not (a.ndim == 1 and want[1:] == (1,) and a.shape == want[:1]):
        raise ValueError(f"actions of shape {a.shape}: expected {want} (num_envs, *action_shape).")
    out = np.empty((num_envs, a.size // num_envs))
    if not _clip_actions(np.ascontiguousarray(a).reshape(num_envs, -1), out):
        raise ValueError("actions contain NaN or inf; pass finite values in [-1, 1].")
    return out


class BatchedEnv(VectorEnv):
    """Any ftgym env batched: ``single_cls`` names the env; its ``transition`` steps the rows
    ``S`` (states) of the instances ``P`` (``param_row()`` of every sub-env)."""

    single_cls = None
    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, **kwargs):
        if (isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer))
                or not 1 <= num_envs <= MAX_NUM_ENVS):
            raise ValueError(f"num_envs={num_envs!r} must be an integer in [1, {MAX_NUM_ENVS}] (one env object "
                             "each: beyond that, several processes).")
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
        n = self.num_envs
        self.S = np.zeros((n, len(e0.state_row())))
        self.S0 = np.zeros_like(self.S)  # each sub-env's start state (an autoreset of a fixed instance restores it)
        self.P = np.zeros((n, len(e0.param_row())))
        # the sub-envs whose autoreset draws nothing (no random instance, no exploring start)
        self._fixed = np.array([not (e.randomize or e.exploring_starts) for e in self.envs])
        # the sub-envs on an instance of reset(options=...): their autoreset, a plain reset as a
        # single env's, goes back to the default instance (gathered anew, not restored)
        self._optioned = np.zeros(self.num_envs, dtype=bool)
        self._obs_extra = np.zeros((n, len(e0._param_obs)))
        n_base = e0.observation_space.shape[0] - (len(e0._param_obs) if e0.observe_params else 0)
        self._O = np.empty((n, n_base))
        self._R = np.empty((n, 3 + e0.extra_size))
        self._gather_all()

    def reset(self, *, seed=None, options=None):
        seeds = seed_list(seed, self.num_envs)
        obs = []
        for i, (e, s) in enumerate(zip(self.envs, seeds)):
            o, _ = e.reset(seed=s, options=options)
            obs.append(o)
            self._gather(i)
        self.steps[:] = 0
        self.time[:] = 0.0
        self._needs_reset[:] = False
        self._optioned[:] = bool(options)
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
        fresh = e.randomize or e.exploring_starts  # a new instance or a new start at every reset
        if fresh or self._first_obs is None or self._optioned[i]:
            o, _ = e.reset()  # (without options: a fixed env is back on its default instance)
            if not fresh:
                self._first_obs = o
        else:
            o = self._first_obs
        self._restart(i)
        self._optioned[i] = False
        self.steps[i] = 0
        self.time[i] = 0.0
        return o

    def _restart(self, i):
        """Back to the start: the instance is resampled only when the env randomizes."""
        if self.envs[i].randomize or self._optioned[i]:
            self._gather(i)
        else:
            self._start_state(i)

    def _gather_all(self):
        for i in range(self.num_envs):
            self._gather(i)

    def _gather(self, i):
        """Sub-env ``i``'s instance and state (after its reset) into the batch."""
        e = self.envs[i]
        self.S[i] = self.S0[i] = e.state_row()
        self.P[i] = e.param_row()
        self._obs_extra[i] = e._param_obs

    def _start_state(self, i):
        self.S[i] = self.envs[i].state_row()  # the sub-env itself stays at its reset state

    def _physics(self, a):
        e0 = self.envs[0]
        step = e0.transition
        if e0.parallel_transition is not None and self.num_envs >= PARALLEL_ROWS and parallel_ok(e0):
            step = e0.parallel_transition
        step(self.S, self.P, np.ascontiguousarray(a), self.dt, self._O, self._R)
        total = self.S.sum()
        if total != total or total in (math.inf, -math.inf):  # NaN or inf in any row shows in the sum
            bad = np.nonzero(~np.isfinite(self.S).all(axis=1))[0]
            raise ValueError(f"the state of sub-env {int(bad[0])} became NaN or inf ({self.S[bad[0]].tolist()}): the "
                             f"model's accelerations are too large for the step dt = {self.dt:g} s (a nearly massless "
                             "link?); pass a smaller dt, more substeps, or physical parameters of a similar scale.")
        n = self.num_envs
        obs = np.empty((n, self._O.shape[1] + (self._obs_extra.shape[1] if e0.observe_params else 0)), np.float32)
        reward, t = np.empty(n), np.empty(n)
        success, failed = np.empty(n, np.bool_), np.empty(n, np.bool_)
        _step_outcome(self._R, self._O, self._obs_extra, bool(e0.observe_params), self.time, float(e0.max_time),
                      float(OBS_BOUND), obs, reward, success, failed, t)
        return obs, reward, success | failed, success, t

    def _check_actions(self, actions):
        return checked_actions(actions, self.num_envs, self.single_action_space)

    def step(self, actions):
        a = self._check_actions(actions)
        obs, reward, terminated, success, t = self._physics(a)
        self.steps += 1
        self.time = t
        truncated = self.steps >= self.max_episode_steps  # as TimeLimit: also when terminated
        done_before = np.nonzero(self._needs_reset)[0]
        if self._first_obs is not None and done_before.size:
            # NEXT_STEP autoreset of the fixed instances at once: their start state and first
            # observation, as _reset_one gives them (about 2.5 us a sub-env in a loop)
            batch = self._fixed[done_before] & ~self._optioned[done_before]
            fixed = done_before[batch]
            if fixed.size:
                obs[fixed] = self._first_obs
                self.S[fixed] = self.S0[fixed]
                self.steps[fixed] = 0
                self.time[fixed] = 0.0
                reward[fixed] = 0.0
                terminated[fixed] = truncated[fixed] = success[fixed] = False
                done_before = done_before[~batch]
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


# ------------------------------------------------------------------------ the three envs
class SlidingMassVectorEnv(BatchedEnv):
    single_cls = SlidingMassEnv

    def __init__(self, num_envs=1, max_episode_steps=None, **kwargs):
        if kwargs.get("physics", "analytic") != "analytic":
            raise ValueError('the vector SlidingMass steps the analytic model; use gym.make for physics="pymunk".')
        super().__init__(num_envs, max_episode_steps, **kwargs)


class TwoLinkLineVectorEnv(BatchedEnv):
    """Torque control only (path mode keeps a per-instance table: use the single env)."""

    single_cls = TwoLinkLineEnv

    def __init__(self, num_envs=1, max_episode_steps=None, **kwargs):
        if kwargs.get("control", "torque") != "torque":
            raise ValueError('the vector TwoLinkLine supports control="torque"; use gym.make for "path".')
        if kwargs.get("physics", "analytic") != "analytic":
            raise ValueError('the vector TwoLinkLine steps the analytic model; use gym.make for physics="pymunk".')
        super().__init__(num_envs, max_episode_steps, **kwargs)


class BrachistochroneVectorEnv(BatchedEnv):
    single_cls = BrachistochroneEnv


class RobotPathVectorEnv(VectorEnv):
    """``ftgym/RobotPath-v0`` batched, on the analytic physics: every sub-env a
    :class:`~envs.robot_path.RobotPathEnv` holding its instance (drawn as the single env
    draws it, from ``seed + i``), and the batch stepped by one compiled call over the rows
    (:func:`~envs.robot_path.torque_rows`, :func:`~envs.robot_path.path_rows`), each row by
    the single env's own step function with its own line, limits and payload: the same
    trajectories as the single envs.  Autoreset ``NEXT_STEP`` and the time limit as
    :class:`BatchedEnv`'s."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, **kwargs):
        from .robot_path import RobotPathEnv

        if (isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer))
                or not 1 <= num_envs <= MAX_NUM_ENVS):
            raise ValueError(f"num_envs={num_envs!r} must be an integer in [1, {MAX_NUM_ENVS}].")
        if kwargs.get("physics", "analytic") != "analytic":
            raise ValueError('the vector RobotPath steps the analytic model; use gym.make for physics="mujoco".')
        kwargs.pop("render_mode", None)
        self.num_envs = n = int(num_envs)
        self.envs = [RobotPathEnv(**kwargs) for _ in range(n)]
        e0 = self.envs[0]
        self.control = e0.control
        self.single_observation_space = e0.observation_space
        self.single_action_space = e0.action_space
        self.observation_space = batch_space(e0.observation_space, n)
        self.action_space = batch_space(e0.action_space, n)
        self.dt = e0.dt
        self.max_episode_steps = max_episode_steps or int(round(e0.max_time / e0.dt))
        self.steps = np.zeros(n, dtype=np.int64)
        self.time = np.zeros(n)
        self._needs_reset = np.zeros(n, dtype=bool)
        nj, nb = e0.n, e0._model[5].shape[0]
        self._shared = tuple(np.ascontiguousarray(x) for x in e0._model[:5])  # parent, kind, axis, rot, trans
        self._gravity, self._armature = np.ascontiguousarray(e0._model[8]), np.ascontiguousarray(e0._model[9])
        self.Q, self.QD = np.zeros((n, nj)), np.zeros((n, nj))
        self.SS = np.zeros((n, 2))
        self.X, self.C = np.zeros((n,) + e0._X.shape), np.zeros((n,) + e0._C.shape)  # the paths' pieces
        self.P, self.REACH = np.zeros((n,) + e0._P.shape), np.zeros((n, 2))  # the tubes' polylines, the ends' reach
        self.QG = np.zeros((n, nj))
        self.LO, self.HI = np.zeros((n, nj)), np.zeros((n, nj))
        self.TUBE, self.PTOL, self.VTOL = np.zeros(n), np.zeros(n), np.zeros(n)
        self.MASS, self.COM, self.INERTIA = np.zeros((n, nb)), np.zeros((n, nb, 3)), np.zeros((n, nb, 3, 3))
        self.MAXT = np.zeros(n)
        self._param_obs = np.zeros((n, len(e0._param_obs)))
        self._O = np.zeros((n, 2 * nj + (2 if self.control == "path" else 0)))
        for i in range(n):
            self._gather(i)

    def _gather(self, i):
        """Sub-env ``i``'s instance and state (after its reset) into the batch (the kinematics are
        every sub-env's, built from the same arguments: a payload changes the masses alone)."""
        e = self.envs[i]
        self.Q[i], self.QD[i] = e.q, e.qd
        self.SS[i] = (e.s, e.sd)
        self.X[i], self.C[i], self.P[i], self.REACH[i], self.QG[i] = e._X, e._C, e._P, e._reach, e.q_goal
        self.LO[i], self.HI[i] = e._lo, e._hi
        self.TUBE[i], self.PTOL[i], self.VTOL[i], self.MAXT[i] = e.tube, e.pos_tol, e.vel_tol, e.max_time
        self.MASS[i], self.COM[i], self.INERTIA[i] = e._model[5], e._model[6], e._model[7]
        self._param_obs[i] = e._param_obs

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError(f"options={options!r}: RobotPath's reset takes none.")
        seeds = seed_list(seed, self.num_envs)
        obs = []
        for i, (e, s) in enumerate(zip(self.envs, seeds)):
            o, _ = e.reset(seed=s)
            obs.append(o)
            self._gather(i)
        self.steps[:] = 0
        self.time[:] = 0.0
        self._needs_reset[:] = False
        return np.stack(obs), {}

    def reset_at(self, i: int):
        """Start a new episode in sub-env ``i`` now and return its first observation (it cancels
        the autoreset that sub-env would get at its next step)."""
        self._needs_reset[i] = False
        return self._reset_one(i)

    def cancel_autoresets(self):
        """Forget the pending next-step autoresets (the caller resets the sub-envs itself)."""
        self._needs_reset[:] = False

    def _reset_one(self, i):
        o, _ = self.envs[i].reset()
        self._gather(i)
        self.steps[i] = 0
        self.time[i] = 0.0
        return o

    def step(self, actions):
        from .robot_path import path_rows, torque_rows

        A = checked_actions(actions, self.num_envs, self.single_action_space)
        n = self.num_envs
        failed, success = np.zeros(n, np.bool_), np.zeros(n, np.bool_)
        e0 = self.envs[0]
        model = (*self._shared, self.MASS, self.COM, self.INERTIA, self._gravity, self._armature)
        if self.control == "torque":
            bad = torque_rows(self.Q, self.QD, A, self.LO, self.HI, self.dt, e0.substeps, self.P, self.QG,
                              self.TUBE, self.PTOL, self.VTOL, *model, self._O, failed, success)
            if bad >= 0:
                raise ValueError(f"the state of sub-env {bad} became NaN or inf: the model's accelerations are too "
                                 f"large for the step dt = {self.dt:g} s; pass a smaller dt or more substeps.")
        else:
            path_rows(self.SS, A, self.dt, e0.substeps, self.X, self.C, self.QG, self.REACH, self.LO, self.HI,
                      self.PTOL, self.VTOL, *model, self._O, failed, success)
        self.steps += 1
        self.time = self.time + self.dt
        reward = -self.dt - np.where(failed, self.MAXT - self.time, 0.0)
        base = np.concatenate([self._O, self._param_obs], axis=1) if e0.observe_params else self._O
        obs = base.astype(np.float32)
        obs.clip(-OBS_BOUND, OBS_BOUND, out=obs)
        terminated = success | failed
        truncated = self.steps >= self.max_episode_steps
        for i in np.nonzero(self._needs_reset)[0]:  # NEXT_STEP autoreset
            obs[i] = self._reset_one(i)
            reward[i] = 0.0
            terminated[i] = truncated[i] = success[i] = False
        self._needs_reset = terminated | truncated
        info = {"time": self.time.copy(), "is_success": success.copy()}
        return obs, reward, terminated, truncated, info

    def optimal(self, i: int):
        """Sub-env ``i``'s optimum (its instance's, from the solver)."""
        return self.envs[i].optimal()
