"""What the three environments share: actions, timing, rewards, the oracle, rendering."""

from __future__ import annotations

import math
import numbers

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ftsolver.checks import finite_real


OBS_BOUND = 50.0
"""Observations are normalized to O(1) and clipped to [-OBS_BOUND, OBS_BOUND]."""


class MinimumTimeEnv(gym.Env):
    """Base class: a bounded-force, rest-to-rest (or point-to-point) minimum-time task.

    Subclasses provide the physics (``_integrate``), the goal predicate, the
    observation, the instance sampling and the drawing.  Conventions:

    * the action lies in ``Box(-1, 1)`` and is mapped linearly onto the actuator
      limits (-1 the lower, +1 the upper bound); actions outside are clipped; a NaN or
      infinite action raises ``ValueError``;
    * the action is held over the step (zero-order hold) of ``dt`` seconds;
    * reward ``-dt`` per step, so the return is minus the elapsed time in seconds;
      a failure adds ``-(max_time - time)``, the penalty of waiting until the time
      limit, so that failing early never pays;
    * ``info``: ``time`` [s] since reset, ``is_success``, and the physical state.

    What other code may read (public, documented, the same on every env):

    * ``actuator_limits``: the bounds the action maps onto, shape (n, 2) (forces, torques
      or the bead's heading; ``torque_limits`` is its deprecated name);
    * ``goal_dims`` / ``position_dims``: the leading observation entries that are
      goal-relative errors / position errors (the rest: rates, then parameters);
    * ``goal_tolerances``: the goal tolerances in those observation units, shape
      (goal_dims,), for the current instance;
    * ``final_errors()``: ``{"position_error", "velocity_error"}`` in physical units.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}
    exploring_starts = 0.0  # the share of resets at a random state of the optimal motion (the envs that take it)

    def __init__(self, dt: float, max_time: float, render_mode: str | None = None):
        max_time = positive("max_time", max_time, "seconds")
        dt = positive("dt", dt, "seconds")
        if dt > 0.5 * max_time:
            raise ValueError(f"dt={dt!r} leaves fewer than 2 steps in max_time={max_time!r}: pass a step "
                             "much shorter than the task (the defaults give 50-500 steps).")
        if max_time / dt > MAX_EPISODE_STEPS:
            raise ValueError(f"max_time={max_time!r} / dt={dt!r}: {max_time / dt:.3g} steps an episode, more than "
                             f"{MAX_EPISODE_STEPS:g}; pass a longer step or a shorter time limit.")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: use one of {self.metadata['render_modes']}.")
        self.dt = float(dt)
        self.max_time = float(max_time)
        self._done = False
        self.render_mode = render_mode
        self.time = 0.0
        self._optimal = None
        self._screen = None
        self._clock = None
        self._usage = None

    @staticmethod
    def _check_goal_scale(goal_scale) -> float:
        return positive("goal_scale", goal_scale, "(1 = the task's tolerances)")

    goal_dims: int
    position_dims: int

    @property
    def goal_tolerances(self) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def final_errors(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def torque_limits(self) -> np.ndarray:
        """Deprecated name of :attr:`actuator_limits` (it also held forces and headings)."""
        import warnings

        warnings.warn("torque_limits is deprecated: use actuator_limits", DeprecationWarning, stacklevel=2)
        return self.actuator_limits

    # ------------------------------------------------------------------ episode
    def step(self, action):
        """One step of ``dt`` (see the subclass's ``_step``); warns, as Gymnasium's order
        checks do, when called after the episode ended without a reset."""
        if self._done:
            gym.logger.warn(
                "You are calling 'step()' even though this environment has already returned terminated = True. "
                "You should always call 'reset()' once you receive 'terminated = True' -- any further steps "
                "are undefined behavior."
            )
        out = self._step(action)
        self._done = bool(out[2])
        if self.render_mode is not None:  # what the HUD's actuator bars show
            self._usage = self._actuator_usage(action, out[4])
        return out

    def _actuator_usage(self, action, info) -> np.ndarray:
        """Each actuator's force of the last step as a fraction of its range, in [-1, 1]
        (-1 its low limit, +1 its high one): from the forces the env applied where it
        reports them (path control computes the torques itself), else the action."""
        lim = self.actuator_limits
        for key in ("torques", "force"):
            if key in info:
                f = np.atleast_1d(np.asarray(info[key], float)).reshape(-1)
                if f.size == lim.shape[0]:
                    return np.clip(self.force_to_action(f, lim), -1.0, 1.0)
        return np.clip(np.asarray(action, float).reshape(-1), -1.0, 1.0)

    def _step(self, action):  # pragma: no cover - abstract
        raise NotImplementedError

    # ------------------------------------------------------------------ the batched transition
    # Each env's step is one compiled kernel over the rows of a batch, the same for the single
    # env (a batch of one row) and its native vector env (envs.vector.BatchedEnv):
    #     transition(S, P, A, dt, O, R)
    # S (n, state_size): the states, advanced in place; P (n, param_size): the instances
    # (parameters and tolerances, param_row()); A (n, action dims): the actions, clipped to
    # [-1, 1]; O (n, base_obs_size) receives the observation before the observed parameters;
    # R (n, 3 + extra_size) receives (elapsed time, success, failure, extra...).  The reward
    # (-elapsed, and the rest of the time limit on failure), the observed parameters appended
    # and the clipping are common: _advance here, BatchedEnv._physics for a batch.
    transition = None
    # the same transition with its rows split over the cores (numba's prange; bit-identical
    # rows), for large batches (envs.vector.parallel_ok says when): None where there is none
    parallel_transition = None
    extra_size = 0

    def state_row(self) -> np.ndarray:  # pragma: no cover - abstract
        """The running state as the transition's row."""
        raise NotImplementedError

    def _set_state_row(self, row) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def param_row(self) -> np.ndarray:  # pragma: no cover - abstract
        """The current instance as the transition's row."""
        raise NotImplementedError

    def _advance(self, a):
        """One step of the transition on this env's own row: ``(obs, reward, success,
        failed, extra)``."""
        buf = self._rows
        if buf is None:
            S = self.state_row()[None, :].copy()
            O = np.empty((1, self.observation_space.shape[0] - (len(self._param_obs) if self.observe_params else 0)))
            buf = self._rows = (S, np.empty((1, self.action_space.shape[0])), O, np.empty((1, 3 + self.extra_size)))
        S, A, O, R = buf
        P = self._instance_row()
        S[0] = self.state_row()
        A[0] = a
        self.transition(S, P, A, self.dt, O, R)
        self._set_state_row(S[0])  # raises through not_finite() where the state is NaN or inf
        t_before = self.time
        elapsed, success, failed = float(R[0, 0]), bool(R[0, 1]), bool(R[0, 2])
        self.time = t_before + elapsed
        reward = -elapsed - ((self.max_time - self.time) if failed else 0.0)
        return self._obs_from(O[0]), reward, success, failed, R[0, 3:]

    def not_finite(self, row) -> ValueError:
        """The error of a step whose state became NaN or inf (each env's ``_set_state_row``
        checks): dynamics that no step of ``dt`` integrates."""
        return ValueError(f"the state became NaN or inf at t = {self.time:.6g} s ({list(map(float, row))}): the "
                          f"model's accelerations are too large for the step dt = {self.dt:g} s (a nearly massless "
                          "link?); pass a smaller dt, more substeps, or physical parameters of a similar scale.")

    def _instance_row(self) -> np.ndarray:
        """``param_row()`` as a (1, param_size) array, built once per instance."""
        cached = self._prow
        if cached is None or cached[0] is not self._instance_key:
            cached = self._prow = (self._instance_key, np.ascontiguousarray(self.param_row()[None, :]))
        return cached[1]

    def _obs_from(self, base) -> np.ndarray:
        """The observation from the transition's part of it: the observed parameters
        appended, float32, clipped to the observation space."""
        o = (np.concatenate([base, self._param_obs]) if self.observe_params else base).astype(np.float32)
        return o.clip(-OBS_BOUND, OBS_BOUND, out=o)

    _rows = None
    _prow = None
    _instance_key = None
    _param_obs = ()

    def _start(self, seed, options, allowed: tuple[str, ...]):
        """``reset``'s common part: seeding and the check of ``options``."""
        super().reset(seed=seed)
        self._done = False
        self._usage = None
        if options is not None:
            if not isinstance(options, dict):
                raise ValueError(f"options={options!r} must be a dict.")
            unknown = sorted(set(options) - set(allowed))
            if unknown:
                raise ValueError(f"reset(options=...): unknown key(s) {unknown}; this env takes {list(allowed)}.")
        return options or {}

    # ------------------------------------------------------------------ actions
    @staticmethod
    def _unit_action(action, n: int):
        if isinstance(action, (str, bytes, dict, set, bool)) or action is None:
            raise ValueError(f"action={action!r} is not numbers: pass {n} value(s) in [-1, 1].")
        if n == 1:  # the common scalar case, without numpy overhead
            if type(action) is np.ndarray and action.shape == (1,):
                a0 = float(action[0])
                if a0 != a0 or a0 in (math.inf, -math.inf):
                    raise ValueError(f"action={action.tolist()} contains NaN or inf; pass finite values in [-1, 1].")
                return (min(max(a0, -1.0), 1.0),)
            try:
                a0 = float(action[0] if np.ndim(action) else action)
            except (TypeError, IndexError, OverflowError):
                a0 = None
            if a0 is not None and np.size(action) == 1:
                if not math.isfinite(a0):
                    raise ValueError(f"action={np.asarray(action).tolist()} contains NaN or inf; pass finite values in [-1, 1].")
                return (min(max(a0, -1.0), 1.0),)
        try:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"action={action!r} is not numbers: pass {n} value(s) in [-1, 1].") from None
        if a.size != n:
            raise ValueError(f"action has {a.size} components, expected {n}.")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action={np.asarray(action).tolist()} contains NaN or inf; pass finite values in [-1, 1].")
        return np.clip(a, -1.0, 1.0)

    @staticmethod
    def action_to_force(a, limits: np.ndarray) -> np.ndarray:
        """Map ``a`` in [-1, 1]^n linearly onto ``[low_k, high_k]``."""
        lo, hi = limits[:, 0], limits[:, 1]
        return lo + 0.5 * (np.asarray(a, float) + 1.0) * (hi - lo)

    @staticmethod
    def force_to_action(f, limits: np.ndarray) -> np.ndarray:
        lo, hi = limits[:, 0], limits[:, 1]
        return np.clip(2.0 * (np.asarray(f, float) - lo) / (hi - lo) - 1.0, -1.0, 1.0)

    # ------------------------------------------------------------------ oracle
    def optimal(self):
        """The solver's optimum for the current instance (cached per instance)."""
        if self._optimal is None:
            self._optimal = self._solve_optimal()
        return self._optimal

    def _solve_optimal(self):  # pragma: no cover - abstract
        raise NotImplementedError

    # ------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'.")
            return None
        try:
            import pygame
        except ImportError as exc:  # pragma: no cover
            raise gym.error.DependencyNotInstalled(
                "pygame is not installed; run `pip install 'ftgym[render]'`"
            ) from exc
        W, H = 600, 400
        if self._screen is None:
            # no pygame.init(): it would open the audio device as well
            if self.render_mode == "human":
                pygame.display.init()
                self._screen = pygame.display.set_mode((W, H))
            else:
                self._screen = pygame.Surface((W, H))
            self._clock = pygame.time.Clock()
        surf = pygame.Surface((W, H))
        surf.fill((255, 255, 255))
        self._draw(pygame, surf, W, H)
        self._draw_hud(pygame, surf, W, H)
        if self.render_mode == "human":
            self._screen.blit(surf, (0, 0))
            pygame.event.pump()
            self._clock.tick(self.metadata["render_fps"])
            pygame.display.flip()
            return None
        return np.transpose(np.array(pygame.surfarray.pixels3d(surf)), (1, 0, 2)).copy()

    def _draw(self, pygame, surf, W, H):  # pragma: no cover - abstract
        raise NotImplementedError

    def _draw_hud(self, pygame, surf, W, H):
        """What every frame explains: the elapsed time next to the optimal one, the legend of
        the ghost (the optimal motion at the same time, in :func:`ghost_color`), and a bar per
        actuator with the share of its range the last step used (red when saturated)."""
        if not pygame.font.get_init():
            pygame.font.init()
        font = pygame.font.Font(None, 20)
        try:
            ref = self.optimal()
            t_opt = f"{ref.t_f:.3f} s" if ref.success else "none"
        except Exception:  # pragma: no cover - drawing never breaks an episode
            t_opt = "?"
        surf.blit(font.render(f"t = {self.time:.3f} s    t_opt = {t_opt}", True, (20, 20, 20)), (10, 8))
        pygame.draw.rect(surf, ghost_color(), pygame.Rect(10, 30, 14, 10), 2)
        surf.blit(font.render("optimal at t", True, (90, 90, 160)), (30, 28))
        pygame.draw.rect(surf, (200, 60, 60), pygame.Rect(130, 30, 14, 10))
        surf.blit(font.render("now", True, (150, 40, 40)), (150, 28))
        n = self.actuator_limits.shape[0]
        usage = self._usage if self._usage is not None and len(self._usage) == n else np.zeros(n)
        bw, bh, x0 = 150, 10, W - 150 - 40
        for k in range(n):
            y = 10 + k * (bh + 8)
            surf.blit(font.render(f"u{k + 1}", True, (20, 20, 20)), (x0 - 24, y - 3))
            pygame.draw.rect(surf, (225, 225, 225), pygame.Rect(x0, y, bw, bh))
            c = x0 + bw // 2
            v = float(usage[k])
            col = (200, 40, 40) if abs(v) >= 0.999 else (60, 120, 200)
            w = int(round(abs(v) * bw / 2))
            pygame.draw.rect(surf, col, pygame.Rect(c if v >= 0 else c - w, y, w, bh))
            pygame.draw.line(surf, (0, 0, 0), (c, y - 2), (c, y + bh + 1), 1)
            pygame.draw.rect(surf, (120, 120, 120), pygame.Rect(x0, y, bw, bh), 1)

    def close(self):
        if self._screen is not None:
            import pygame

            if self.render_mode == "human":
                pygame.display.quit()
            self._screen = None

    def __getstate__(self):
        d = self.__dict__.copy()
        d["_screen"] = None
        d["_clock"] = None
        return d


def positive(name: str, value, unit: str = "") -> float:
    """A finite number > 0 (numpy scalars welcome, booleans not), else ``ValueError``."""
    if not finite_real(value) or value <= 0:
        raise ValueError(f"{name}={value!r} must be a finite number > 0{(' ' + unit) if unit else ''}.")
    return float(value)


def count(name: str, value, lo: int, hi: int, unit: str = "") -> int:
    """An integer in ``[lo, hi]`` (numpy integers and integral floats such as ``4.0`` welcome,
    booleans not), else ``ValueError`` naming it: a count that reaches compiled code, where a
    value past 2**63 wraps around instead of failing."""
    ok = finite_real(value) and float(value).is_integer() and lo <= value <= hi
    if not ok:
        raise ValueError(f"{name}={value!r} must be an integer in [{lo}, {hi}]{(' ' + unit) if unit else ''}.")
    return int(value)


#: the longest episode an env accepts (max_time / dt): beyond it a typo, not a task
MAX_EPISODE_STEPS = 10**8


def check_exploring_starts(value) -> float:
    """``exploring_starts``: a share of the resets in [0, 1], else a ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0.0 <= value <= 1.0:
        raise ValueError(f"exploring_starts={value!r}: the share of resets that start at a random state of the "
                         "optimal motion, a number in [0, 1] (0: every episode starts at rest).")
    return float(value)


def box(low, high) -> spaces.Box:
    return spaces.Box(np.asarray(low, np.float32), np.asarray(high, np.float32), dtype=np.float32)


def sample_uniform(rng: np.random.Generator, ranges: dict[str, tuple[float, float]]) -> dict[str, float]:
    """One draw per documented range; a range (a, a) is a fixed value."""
    return {k: float(rng.uniform(lo, hi)) if hi > lo else float(lo) for k, (lo, hi) in ranges.items()}


COARSE_SEGMENTS = 24
"""Segments of the coarse solve that bounds an optimum from above in the workspace draws."""

TIME_FIT = 0.5
"""The workspace presets keep a draw only if its optimum takes at most this fraction of the
env's ``max_time`` (an upper bound of the optimum decides: the bead's straight chute, a
coarse solve for the arm and the mass): every instance can be finished with the time limit
at twice the best possible time."""

WORKSPACE_DRAWS = 200
"""Draws the workspace presets try per reset before giving up with a ``ValueError``."""


def draw_workspace_instance(env, draw, admissible, time_bound):
    """The workspace presets' rejection loop: ``draw()`` sets a random instance on ``env``,
    ``admissible()`` is the cheap test that it has an optimum (static holding), and
    ``time_bound()`` an upper bound of its optimal time [s] (``inf`` when unknown).  Keeps
    the first draw that passes both with ``time_bound() <= TIME_FIT * env.max_time``."""
    limit = TIME_FIT * env.max_time
    for _ in range(WORKSPACE_DRAWS):
        draw()
        if admissible() and time_bound() <= limit:
            return
    raise ValueError(f"max_time={env.max_time!r}: in {WORKSPACE_DRAWS} draws of the workspace preset none "
                     f"had an optimum within {TIME_FIT:g} x max_time; raise max_time or use a narrower "
                     "task_distribution.")


_FIXED_PASSED: set = set()  # the fixed instances check_fixed_instance has passed (type, param_row, max_time)


def check_fixed_instance(env) -> None:
    """Refuse a fixed instance (no task distribution) that no episode can finish, when the env
    is made: one with no admissible motion (where the limits cannot hold it at rest somewhere,
    ``env._holds_statically()``, the solver confirms) or whose optimum takes longer than
    ``max_time`` (the coarse upper bound ``env._time_bound()`` decides first, the optimum only
    where the bound is over).  Before, such an env was made, and every episode failed.  An
    instance that passed is not checked again (a native vector env makes one env per row, all
    alike: 1024 coarse solves made 1024 arms in 3.4 s instead of 1.2)."""
    key = (type(env), env.param_row().tobytes(), env.max_time)
    if key in _FIXED_PASSED:
        return
    name = type(env).__name__
    res = None
    holds = getattr(env, "_holds_statically", None)  # (the bead: any reachable end has a motion)
    if holds is not None and not holds():
        res = env.optimal()
    elif env._time_bound() > env.max_time:
        res = env.optimal()
    if res is not None and not res.success:
        raise ValueError(f"{name}: this instance has no admissible motion ({res.message}); widen the actuator "
                         "limits or change the task.")
    if res is not None and res.t_f > env.max_time:
        raise ValueError(f"{name}: the optimum of this instance takes {res.t_f:.4g} s, more than "
                         f"max_time={env.max_time!r}, so no episode can arrive; raise max_time (the workspace presets "
                         f"keep twice the optimum: {2.0 * res.t_f:.3g}) or change the task.")
    if len(_FIXED_PASSED) > 1024:
        _FIXED_PASSED.clear()
    _FIXED_PASSED.add(key)


PRESETS = ("chapter", "workspace")
"""Named task distributions: ``"chapter"`` (ranges around the chapter's examples, what
``randomize=True`` draws) and ``"workspace"`` (everything the system can do, see each env's
docstring and :mod:`ftsolver.problems`)."""


def resolve_preset(randomize, task_distribution, chapter_ranges: dict):
    """``(preset, ranges)`` of an env's ``randomize`` / ``task_distribution`` arguments:
    preset ``None`` (fixed instance), ``"chapter"``, ``"workspace"`` or ``"custom"`` (a dict
    of ranges); ranges are what :func:`sample_uniform` draws from."""
    if isinstance(task_distribution, str):
        if task_distribution not in PRESETS:
            raise ValueError(f"task_distribution={task_distribution!r}: one of {list(PRESETS)} or a dict of ranges.")
        return task_distribution, (dict(chapter_ranges) if task_distribution == "chapter" else {})
    if task_distribution:
        return "custom", task_distribution
    return ("chapter", dict(chapter_ranges)) if randomize else (None, {})


def corners(ranges: dict) -> list[dict]:
    """Every combination of the ends of the ranges (at most 2^len(ranges) dicts): a family of
    instances that is valid at its corners is valid inside for the box-shaped checks here."""
    out = [{}]
    for k, (lo, hi) in ranges.items():
        out = [{**c, k: v} for c in out for v in ((lo, hi) if hi > lo else (lo,))]
    return out


def check_ranges(name: str, ranges: dict, allowed: tuple[str, ...]) -> dict:
    if not isinstance(ranges, dict):
        raise ValueError(f"{name}={ranges!r} must be a dict of (low, high) ranges, keys from {allowed}.")
    out = {}
    for k, v in ranges.items():
        if k not in allowed:
            raise ValueError(f"{name}: unknown parameter {k!r}; choose from {allowed}.")
        pair = np.ravel(v) if not isinstance(v, (str, bytes, dict, set)) else None
        ends = None if pair is None or pair.size not in (1, 2) else [pair[0], pair[-1]]
        if ends is None or not all(finite_real(x) for x in ends) or not ends[0] <= ends[1]:
            raise ValueError(f"{name}[{k!r}]={v!r}: need finite (low, high) with low <= high.")
        lo, hi = float(ends[0]), float(ends[1])
        out[k] = (lo, hi)
    return out


def ghost_color():
    return (170, 170, 250)

