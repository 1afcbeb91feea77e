"""ftgym/Brachistochrone-v0: steer a bead from A to B in minimum time (Example 384)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ftsolver.checks import flag, floats, number
from ftsolver.bead import bead_step  # the model, the solver's own  # noqa: F401 (re-exported)
from ftsolver.brachistochrone import chute_time, solve_brachistochrone
from ftsolver.problems import random_bead

from .base import (OBS_BOUND, MinimumTimeEnv, check_fixed_instance, draw_workspace_instance, box, check_ranges, corners, ghost_color, positive, resolve_preset,
                   sample_uniform)

RANDOM_RANGES = {"bx": (0.6, 2.0), "by": (-0.3, 0.3)}


def _bad(name, value):
    raise ValueError(f"{name}={value!r} must be a finite number >= 0.")


@njit(cache=True)
def _time_to_travel(v0, h, dist, side, dt, g, mu, c1, c2):
    """When the bead, from speed ``v0`` on the chute ``h``, has run ``dist`` on the ``side``
    (+-1) where the step ends (bisection).  Signed: a bead that runs up the chute, stops and
    slides back reaches a point behind its start once, on the way back (its distance from the
    start passes ``dist`` on the way up too).  ``dist`` 0: the start, at once."""
    if dist <= 0.0:
        return 0.0
    lo, hi = 0.0, dt
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if side * bead_step(0.0, 0.0, v0, h, mid, g, mu, c1, c2)[3] < dist:
            lo = mid
        else:
            hi = mid
    return hi


@njit(cache=True)
def bead_transition(S, P, A, dt, O, R):
    """The bead's step on every row (see envs.base): the chute of heading ``a pi / 2``, the
    model's step (``ftsolver.bead.bead_step``; the bead keeps its speed when the chute
    turns), success at the closest approach to B on the step's chord (the arrival time
    interpolated on it), failure past B or 2 |AB| below it."""
    for i in range(S.shape[0]):
        g, mu, c1, c2, bx, by, dist, tol = P[i, 0], P[i, 1], P[i, 2], P[i, 3], P[i, 4], P[i, 5], P[i, 6], P[i, 8]
        h = A[i, 0] * math.pi / 2
        x0, y0, v0 = S[i, 0], S[i, 1], abs(S[i, 2])
        x1, y1, v1, s = bead_step(x0, y0, v0, h, dt, g, mu, c1, c2)
        dx, dy = x1 - x0, y1 - y0
        rx, ry = bx - x0, by - y0
        dd = dx * dx + dy * dy
        w = min(max((rx * dx + ry * dy) / dd, 0.0), 1.0) if dd > 0 else 0.0
        success = math.hypot(rx - w * dx, ry - w * dy) <= tol
        side = -1.0 if s < 0.0 else 1.0
        elapsed = _time_to_travel(v0, h, w * abs(s), side, dt, g, mu, c1, c2) if success else dt
        failed = (not success) and (x1 > bx + tol or y1 < by - 2 * dist)
        S[i, 0], S[i, 1], S[i, 2] = x1, y1, v1
        R[i, 0], R[i, 1], R[i, 2], R[i, 3] = elapsed, success, failed, h
    bead_observe(S, P, O)


@njit(cache=True)
def bead_observe(S, P, O):
    """The bead's observation on every row: its offset from B over |AB|, its speed over the
    speed scale (the transition's, and the reset's)."""
    for i in range(S.shape[0]):
        bx, by, dist, vs = P[i, 4], P[i, 5], P[i, 6], P[i, 7]
        O[i, 0], O[i, 1], O[i, 2] = (S[i, 0] - bx) / dist, (S[i, 1] - by) / dist, abs(S[i, 2]) / vs


class BrachistochroneEnv(MinimumTimeEnv):
    """
    ## Description
    A bead released at rest at A(0, 1) slides under gravity (g = 10 m/s^2 along -Y, as
    in Example 384) and must reach B(1, 0) as fast as possible.  The agent steers: at
    every step it chooses the direction of the chute the bead slides along.  Coulomb
    friction (normal force ``m g cos(slope)``) and linear/quadratic drag are the
    solver's models (``ftsolver.brachistochrone``); the optimum without drag is the
    cycloid.

    ## Action Space
    ``Box(-1, 1, (1,))`` mapped linearly onto the heading in [-90, +90] degrees from +X
    (-1 straight down, +1 straight up), held over the step.  Clipped; NaN raises.

    ## Observation Space
    ``Box(-50, 50, float32)`` (values clipped to it):

    | index | observation | unit |
    |---|---|---|
    | 0, 1 | ``(x - x_B, y - y_B)`` | the distance from A to B |
    | 2 | the bead's speed | ``sqrt(2 g AB)``, AB that distance |
    | 3, 4 | with ``randomize`` (a task distribution) or ``observe_params``: B | 2 m |
    | 5, 6, 7 | with the ``"workspace"`` preset also: mu, c1, c2 | 0.3, 0.5, 0.5 |

    ## Rewards
    ``-dt`` per step; a failure (passing B by more than ``pos_tol`` in x, or falling
    more than 2 |AB| below B) adds ``-(max_time - time)``.

    ## Starting State
    At rest at A.

    ## Episode End
    Terminated with success when the bead's path during the step passes within
    ``pos_tol`` (5 mm) of B; ``info["time"]`` is then the time of closest approach
    (the arrival time), not the end of the step.  Arriving 5 mm early at ~4.5 m/s
    saves about 1 ms, 0.2 % of the optimal 0.577 s.  Truncated by ``TimeLimit``
    (300 steps).

    ## Arguments
    ``b`` (the goal), ``g``, ``mu``, ``drag_linear``, ``drag_quadratic``, ``dt``
    (0.01 s: 58 steps for the default optimum), ``pos_tol``, ``randomize`` /
    ``task_distribution`` (``"chapter"`` = ``randomize=True``: ranges ``RANDOM_RANGES`` of ``bx``,
    ``by``; ``"workspace"``: B with x in [0.3, 2.5] m and y in [-1.5, 0.9] m below the friction
    line, mu in [0, 0.3], drag c1 in [0, 0.5] 1/s and c2 in [0, 0.5] 1/m, all observed
    (``ftsolver.problems.random_bead``), kept where the straight chute (an upper bound of the
    optimum) takes at most ``envs.base.TIME_FIT`` = half of ``max_time``; or a dict of ranges), ``observe_params`` (B in the
    observation without randomizing), ``goal_scale`` (multiplies
    ``pos_tol``: the stages of a training curriculum), ``render_mode``.

    >>> import gymnasium as gym, envs
    >>> env = gym.make("ftgym/Brachistochrone-v0")
    >>> obs, info = env.reset(seed=0)
    >>> round(env.unwrapped.optimal().t_f, 3)
    0.577

    ## Version History
    * v0: initial version.
    """

    def __init__(self, b=(1.0, 0.0), g=10.0, mu=0.0, drag_linear=0.0, drag_quadratic=0.0, dt=0.01,
                 pos_tol=5e-3, randomize=False, task_distribution=None, observe_params=False, max_time=3.0, goal_scale=1.0, render_mode=None):
        super().__init__(dt, max_time, render_mode)
        self.goal_scale = self._check_goal_scale(goal_scale)
        number("g", g, 0.0, lo_open=True, unit="m/s^2")
        for name, v in (("mu", mu), ("drag_linear", drag_linear), ("drag_quadratic", drag_quadratic)):
            number(name, v, 0.0)
        self.a = np.array([0.0, 1.0])
        self._base_b = tuple(floats("b", b, (2,), "the end point (x, y)").tolist())
        self.g, self.mu, self.c1, self.c2 = float(g), float(mu), float(drag_linear), float(drag_quadratic)
        self.actuator_limits = np.array([[-math.pi / 2, math.pi / 2]])  # heading bounds [rad]
        self.pos_tol = self.goal_scale * positive("pos_tol", pos_tol, "m")
        self._base_params = (self.g, self.mu, self.c1, self.c2)
        self.preset, ranges = resolve_preset(randomize, task_distribution, RANDOM_RANGES)
        self.randomize = self.preset is not None
        self.task_distribution = check_ranges("task_distribution", ranges, ("bx", "by"))
        for c in corners(self.task_distribution):  # every end point the distribution can draw is valid
            try:
                self._check_b((c.get("bx", self._base_b[0]), c.get("by", self._base_b[1])))
            except ValueError as exc:
                raise ValueError(f"task_distribution={task_distribution!r} draws invalid instances, e.g. {c}: "
                                 f"{exc}") from None
        self.observe_params = self.randomize or flag("observe_params", observe_params)
        self.b = np.asarray(self._base_b, float)  # (the instance is set below; the layout needs only the preset)
        n_obs = 3 + (len(self.param_observation()) if self.observe_params else 0)
        self.observation_space = box([-OBS_BOUND] * n_obs, [OBS_BOUND] * n_obs)
        self.action_space = box([-1.0], [1.0])
        self._set_instance(self._base_b)
        self.state = np.array([0.0, 1.0, 0.0])
        if self.preset is None:
            check_fixed_instance(self)
        self._xyv = (0.0, 1.0, 0.0)

    def _check_b(self, b):
        b = floats("b", b, (2,), "pass a finite (x, y) pair")
        if not b[0] > self.a[0] or b[1] >= self.a[1] - self.mu * (b[0] - self.a[0]):
            raise ValueError(f"b={tuple(b)} is not reachable from A(0, 1) with mu={self.mu}: it must lie to the "
                             "right of A and below the friction-loss line.")
        return b

    def _set_instance(self, b):
        b = self._check_b(b)
        self.b = b
        self._bx, self._by = float(b[0]), float(b[1])
        self.dist = float(np.linalg.norm(self.b - self.a))
        self.vscale = math.sqrt(2 * self.g * self.dist)
        self._optimal = None
        self._param_obs = np.array(self.param_observation(), float)
        self._instance_key = object()

    # the transition's rows (envs.base): state (x, y, signed speed); instance (g, mu, c1, c2,
    # bx, by, |AB|, speed scale, pos_tol); extra out: the heading
    transition = staticmethod(bead_transition)
    extra_size = 1

    def state_row(self):
        return np.array(self._xyv)

    def _set_state_row(self, row):
        x, y, v = float(row[0]), float(row[1]), float(row[2])
        if (x - x) or (y - y) or (v - v):  # NaN (true) for NaN or inf, 0.0 (false) for a finite number
            raise self.not_finite(row)
        self._xyv = (x, y, v)
        self.state = np.array(self._xyv)

    def param_row(self):
        return np.array([self.g, self.mu, self.c1, self.c2, self._bx, self._by, self.dist, self.vscale, self.pos_tol])

    def reset(self, *, seed=None, options=None):
        options = self._start(seed, options, ("b", "params"))
        b = self._base_b
        g, mu, c1, c2 = self._base_params
        if "params" in options:  # the bead's physics for this episode
            names = ("g", "mu", "drag_linear", "drag_quadratic")
            extra = set(options["params"]) - set(names)
            if extra:
                raise ValueError(f"reset(options={{'params': ...}}): unknown parameter(s) {sorted(extra)}; "
                                 f"choose from {list(names)}.")
            p = {**dict(zip(names, (g, mu, c1, c2))), **options["params"]}
            g = positive("g", p["g"], "m/s^2")
            mu, c1, c2 = (float(p[k]) if isinstance(p[k], (int, float)) and math.isfinite(p[k]) and p[k] >= 0
                          else _bad(k, p[k]) for k in names[1:])
        if self.preset == "workspace" and "params" not in options:
            def draw():
                w = random_bead(self.np_random, tuple(self.a))
                self.g, self.mu, self.c1, self.c2 = g, w["mu"], w["drag_linear"], w["drag_quadratic"]
                self._set_instance(w["b"])

            # every B below the friction line is reachable (the straight chute is admissible);
            # keep the draws whose chute time, an upper bound of the optimum, fits the time limit
            draw_workspace_instance(self, draw, lambda: True, self._time_bound)
            g, mu, c1, c2, b = self.g, self.mu, self.c1, self.c2, tuple(self.b)
        if (g, mu, c1, c2) != (self.g, self.mu, self.c1, self.c2):
            self.g, self.mu, self.c1, self.c2 = g, mu, c1, c2
            self._set_instance(b if self._reachable(b) else self.b)
        if self.randomize and self.preset != "workspace":
            p = sample_uniform(self.np_random, self.task_distribution)
            b = (p.get("bx", b[0]), p.get("by", b[1]))
        if "b" in options:
            b = tuple(options["b"])
        if not np.allclose(b, self.b) or (self.preset == "workspace" and "params" in options):
            self._set_instance(b)
        # No optimum is solved here (it is solved when asked for, by optimal()): every B below the
        # friction line is reachable whatever the drag, down the straight chute A-B already.  Its
        # slope beats friction (tan > mu), so the bead starts from rest, and drag, zero at rest,
        # only caps the speed at a positive terminal value (tests/envs/test_envs.py checks the chord
        # with solve_ivp on random workspace instances).
        self.state = np.array([0.0, 1.0, 0.0])  # x, y, signed speed along the last chute
        self._xyv = (0.0, 1.0, 0.0)
        self.time = 0.0
        return self._obs(), self._info(False, False)

    def _step(self, action):
        a = self._unit_action(action, 1)
        obs, reward, success, failed, extra = self._advance(a)
        if self.render_mode == "human":
            self.render()
        return obs, reward, bool(success or failed), False, self._info(success, failed, float(extra[0]))

    goal_dims = 2  # position error / |AB| (2)
    position_dims = 2

    @property
    def goal_tolerances(self) -> np.ndarray:
        return np.array([self.pos_tol / self.dist] * 2)

    def final_errors(self) -> dict:
        x, y, v = self._xyv
        return {"position_error": float(math.hypot(x - self.b[0], y - self.b[1])), "velocity_error": float(abs(v))}

    def _reachable(self, b) -> bool:
        try:
            self._check_b(b)
            return True
        except ValueError:
            return False

    def param_observation(self) -> list:
        """The instance as observed (``observe_params``): B over 2 m; with the
        ``"workspace"`` preset also mu / 0.3, c1 / 0.5 and c2 / 0.5."""
        o = [self.b[0] / 2.0, self.b[1] / 2.0]
        if self.preset == "workspace":
            o += [self.mu / 0.3, self.c1 / 0.5, self.c2 / 0.5]
        return o

    def _obs(self):
        O = np.empty((1, 3))
        bead_observe(self.state_row()[None, :], self._instance_row(), O)
        return self._obs_from(O[0])

    def _info(self, success, failed, heading=0.0):
        x, y, v = self._xyv
        return {"time": self.time, "is_success": bool(success), "failed": bool(failed), "x": x, "y": y,
                "speed": abs(v), "heading": heading}

    def _time_bound(self) -> float:
        """An upper bound of the optimal time [s]: the straight chute from A to B."""
        return chute_time(tuple(self.a), tuple(self.b), self.g, self.mu, self.c1, self.c2)

    def _solve_optimal(self):
        return solve_brachistochrone(tuple(self.a), tuple(self.b), self.g, 100, self.mu, self.c1, self.c2)

    def _draw(self, pygame, surf, W, H):
        xs = [self.a[0], self.b[0], 0.0]
        ys = [self.a[1], self.b[1], self.b[1] - 0.5 * self.dist]
        x0, x1, y0, y1 = min(xs) - 0.1, max(xs) + 0.1, min(ys) - 0.1, max(ys) + 0.1
        sc = min((W - 40) / (x1 - x0), (H - 40) / (y1 - y0))
        P = lambda p: (int(20 + sc * (p[0] - x0)), int(H - 20 - sc * (p[1] - y0)))
        pygame.draw.circle(surf, (0, 160, 0), P(self.b), 8, 2)
        pygame.draw.circle(surf, (200, 60, 60), P(self.state[:2]), 7)
        try:  # the ghost on top, as an outline: visible where it coincides
            ref = self.optimal()
            if ref.success:
                pygame.draw.lines(surf, ghost_color(), False, [P(p) for p in zip(ref.x, ref.y)], 2)
                g = ref.state(min(self.time, ref.t_f))
                pygame.draw.circle(surf, ghost_color(), P(g[:2]), 9, 2)
        except Exception:  # pragma: no cover
            pass
