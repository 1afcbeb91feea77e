"""ftgym/TwoLinkLine-v0: a 2R arm moving its tip rest to rest along a straight line."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ftsolver.checks import flag, floats
from ftsolver import TwoLinkArm, solve
from ftsolver.systems import two_link_path_rates, two_link_terms, two_link_tip, two_link_tip_velocity

from ftsolver.problems import random_two_link

from .base import (COARSE_SEGMENTS, OBS_BOUND, MinimumTimeEnv, check_fixed_instance, check_exploring_starts, draw_workspace_instance, box,
                   check_ranges, corners, count, ghost_color, positive, resolve_preset, sample_uniform)

RANDOM_RANGES = {"y": (1.0, 1.6), "x_start": (0.6, 1.2), "x_end": (-1.2, -0.6)}

_terms = njit(cache=True)(two_link_terms)  # the model's own functions, compiled
_tip = njit(cache=True)(two_link_tip)
_tip_velocity = njit(cache=True)(two_link_tip_velocity)
_path_rates = njit(cache=True)(two_link_path_rates)


@njit(cache=True)
def _accel(th, ph, thd, phd, P, Q, m1, m2, l1, l2, g):
    A, B, F, hP, hQ = _terms(th, ph, thd, phd, m1, m2, l1, l2, g)
    det = A * F - B * B
    rP = P - hP
    rQ = Q - hQ
    return (F * rP - B * rQ) / det, (A * rQ - B * rP) / det


@njit(cache=True)
def arm_step(y, P, Q, dt, nsub, m1, m2, l1, l2, g):
    """RK4 with ``nsub`` sub-steps of the 2R under constant torques (P, Q): the state
    ``(theta, phi, theta', phi')`` after ``dt``, a new array."""
    out = np.empty(4)
    out[0], out[1], out[2], out[3] = _arm_step(y[0], y[1], y[2], y[3], P, Q, dt, nsub, m1, m2, l1, l2, g)
    return out


@njit(cache=True)
def _arm_step(th, ph, thd, phd, P, Q, dt, nsub, m1, m2, l1, l2, g):
    """:func:`arm_step` on floats, returning a tuple (no array per row of a batch)."""
    h = dt / nsub
    for _ in range(nsub):
        a1, b1 = _accel(th, ph, thd, phd, P, Q, m1, m2, l1, l2, g)
        a2, b2 = _accel(th + 0.5 * h * thd, ph + 0.5 * h * phd, thd + 0.5 * h * a1, phd + 0.5 * h * b1,
                        P, Q, m1, m2, l1, l2, g)
        a3, b3 = _accel(th + 0.5 * h * (thd + 0.5 * h * a1), ph + 0.5 * h * (phd + 0.5 * h * b1),
                        thd + 0.5 * h * a2, phd + 0.5 * h * b2, P, Q, m1, m2, l1, l2, g)
        a4, b4 = _accel(th + h * (thd + 0.5 * h * a2), ph + h * (phd + 0.5 * h * b2),
                        thd + h * a3, phd + h * b3, P, Q, m1, m2, l1, l2, g)
        th += h * (thd + h / 6.0 * (a1 + a2 + a3))
        ph += h * (phd + h / 6.0 * (b1 + b2 + b3))
        thd += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        phd += h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
    return th, ph, thd, phd


# exploring starts (a training aid) on a random preset reuse a drawn instance at most this often
EXPLORE_REUSES = 3

# observe_line: the cross-track rate as the distance it covers in this time, over line_tol
LINE_RATE_TIME = 0.05


@njit(cache=True)
def _tip_and_line_distance(th, ph, l1, l2, ax, ay, bx, by):
    """Tip position and its distance to the segment a-b."""
    x, y = _tip(th, ph, l1, l2)
    dx, dy = bx - ax, by - ay
    w = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
    w = min(max(w, 0.0), 1.0)
    return x, y, math.hypot(x - ax - w * dx, y - ay - w * dy)


@njit(cache=True)
def _interp(table, s, s0, s1):
    """Linear interpolation of the rows of ``table`` (uniform in s over [s0, s1], clamped)."""
    n = table.shape[0] - 1
    x = (min(max(s, s0), s1) - s0) / (s1 - s0) * n
    i = min(int(x), n - 1)
    w = x - i
    return (1.0 - w) * table[i] + w * table[i + 1]


@njit(cache=True)
def _admissible_sdd(a0, a1, b0, b1, c0, c1, sd, lo0, hi0, lo1, hi1):
    """The path accelerations sdd at path speed ``sd`` for which both torques
    ``a_k sdd + b_k sd^2 + c_k`` lie within ``[lo_k, hi_k]``: ``(lowest, highest)``."""
    lo_s, hi_s = -1e300, 1e300
    for a, b, c, lo, hi in ((a0, b0, c0, lo0, hi0), (a1, b1, c1, lo1, hi1)):
        rest = b * sd * sd + c
        if a > 0:
            lo_s = max(lo_s, (lo - rest) / a)
            hi_s = min(hi_s, (hi - rest) / a)
        elif a < 0:
            lo_s = max(lo_s, (hi - rest) / a)
            hi_s = min(hi_s, (lo - rest) / a)
    return lo_s, hi_s


@njit(cache=True)
def _sdd_interval(tab, s, sd, lo, hi, s0, s1):
    """Admissible path accelerations at (s, sd): torque_k = a_k sdd + b_k sd^2 + c_k, the
    coefficients tabulated over [s0, s1]."""
    r = _interp(tab, s, s0, s1)
    return _admissible_sdd(r[0], r[1], r[2], r[3], r[4], r[5], sd, lo[0], hi[0], lo[1], hi[1])


@njit(cache=True)
def path_step(s, sd, frac, dt, nsub, tab, lo, hi, s0, s1):
    """RK4 on (s, sd) with sdd = lo(s, sd) + frac (hi - lo) re-evaluated at every stage
    (``tab`` the path's coefficients over [s0, s1]).

    Returns (s, sd, ok); ok is False when the interval is empty (the speed is above the
    maximum-velocity curve: no admissible torque keeps the tip on the line)."""
    h = dt / nsub
    ok = True
    for _ in range(nsub):
        l1, h1 = _sdd_interval(tab, s, sd, lo, hi, s0, s1)
        k1v = l1 + frac * (h1 - l1)
        l2, h2 = _sdd_interval(tab, s + 0.5 * h * sd, sd + 0.5 * h * k1v, lo, hi, s0, s1)
        k2v = l2 + frac * (h2 - l2)
        l3, h3 = _sdd_interval(tab, s + 0.5 * h * (sd + 0.5 * h * k1v), sd + 0.5 * h * k2v, lo, hi, s0, s1)
        k3v = l3 + frac * (h3 - l3)
        l4, h4 = _sdd_interval(tab, s + h * (sd + 0.5 * h * k2v), sd + h * k3v, lo, hi, s0, s1)
        k4v = l4 + frac * (h4 - l4)
        if l1 > h1 or l2 > h2 or l3 > h3 or l4 > h4:
            ok = False
        s += h * (sd + h / 6.0 * (k1v + k2v + k3v))
        sd += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return s, sd, ok


# the transition's instance row (envs.base): the arm, its limits, the line, the goal, tolerances
_M1, _M2, _L1, _L2, _G, _LO0, _HI0, _LO1, _HI1, _AX, _AY, _BX, _BY, _QG0, _QG1, _LEN, _LINE_TOL, _POS_TOL, \
    _VEL_TOL, _NSUB, _BOUNDS = range(21)


@njit(cache=True)
def _signed_log(x):
    return math.copysign(math.log1p(abs(x)), x)


@njit(cache=True)
def line_sdd_interval(th, ph, sd, dX, dY, lo0, hi0, lo1, hi1, m1, m2, l1, l2, g):
    """The path accelerations that the torque limits admit at the pose ``(th, ph)`` moving
    along the line's direction ``(dX, dY)`` (the line's end minus its start: s from 0 to 1)
    at the path speed ``sd``: torque_k = a_k sdd + b_k sd^2 + c_k, with ``a = M q'``,
    ``b = M q'' + h(q, q') - h(q, 0)`` and ``c = h(q, 0)`` (``q'``, ``q''`` along the line at
    this pose, h the bias torques of the model).  On the line it is path control's
    interval (``sdd_interval``), without its table."""
    c1, s1, c12, s12 = math.cos(th), math.sin(th), math.cos(th + ph), math.sin(th + ph)
    w0, w1, v0, v1 = _path_rates(c1, s1, c12, s12, dX, dY, 0.0, 0.0, l1, l2)
    A, B, F, hP0, hQ0 = _terms(th, ph, 0.0, 0.0, m1, m2, l1, l2, g)
    _, _, _, hP1, hQ1 = _terms(th, ph, w0, w1, m1, m2, l1, l2, g)
    return _admissible_sdd(A * w0 + B * w1, B * w0 + F * w1, A * v0 + B * v1 + hP1 - hP0, B * v0 + F * v1 + hQ1 - hQ0,
                           hP0, hQ0, sd, lo0, hi0, lo1, hi1)


@njit(cache=True)
def arm_evaluate(S, P, O, R, failed, use_line):
    """The arm's observation, success and failure on every row (envs.base): the tip off the
    line by more than ``line_tol`` fails where ``use_line`` (torque control; else the
    caller's ``failed[i]``: path control), success at the end within ``pos_tol`` with both
    rates within ``vel_tol``.  ``R[i, 1:5] = (success, failure, tip x, tip y)``."""
    for i in range(S.shape[0]):
        th, ph, thd, phd = S[i, 0], S[i, 1], S[i, 2], S[i, 3]
        bx, by, L = P[i, _BX], P[i, _BY], P[i, _LEN]
        x, y, off = _tip_and_line_distance(th, ph, P[i, _L1], P[i, _L2], P[i, _AX], P[i, _AY], bx, by)
        fail = off > P[i, _LINE_TOL] if use_line else failed[i]
        R[i, 1] = (not fail) and math.hypot(x - bx, y - by) <= P[i, _POS_TOL] and max(abs(thd), abs(phd)) <= P[i, _VEL_TOL]
        R[i, 2] = fail
        R[i, 3], R[i, 4] = x, y
        O[i, 0], O[i, 1] = (x - bx) / L, (y - by) / L
        O[i, 2], O[i, 3] = (th - P[i, _QG0]) / math.pi, (ph - P[i, _QG1]) / math.pi
        O[i, 4], O[i, 5] = thd / 20.0, phd / 20.0
        bounds = P[i, _BOUNDS] > 0.0
        if bounds or O.shape[1] >= 10:
            vx, vy = _tip_velocity(th, ph, thd, phd, P[i, _L1], P[i, _L2])
        if bounds:  # observe_bounds (torque mode): the last two columns
            dX, dY = bx - P[i, _AX], by - P[i, _AY]
            lo_s, hi_s = line_sdd_interval(th, ph, (vx * dX + vy * dY) / (L * L), dX, dY, P[i, _LO0], P[i, _HI0],
                                           P[i, _LO1], P[i, _HI1], P[i, _M1], P[i, _M2], P[i, _L1], P[i, _L2],
                                           P[i, _G])
            n = O.shape[1]
            O[i, n - 2], O[i, n - 1] = _signed_log(lo_s), _signed_log(hi_s)
        if O.shape[1] >= 10 + 2 * bounds:  # observe_line: the tip in the line's frame
            ux, uy = (bx - P[i, _AX]) / L, (by - P[i, _AY]) / L
            tol = P[i, _LINE_TOL]
            O[i, 6] = ((x - bx) * ux + (y - by) * uy) / L
            O[i, 7] = (-(x - bx) * uy + (y - by) * ux) / tol
            O[i, 8] = (vx * ux + vy * uy) / (5.0 * L)
            O[i, 9] = (-vx * uy + vy * ux) * LINE_RATE_TIME / tol


@njit(cache=True)
def _arm_row(S, P, A, dt, R, i):
    """Row ``i`` of :func:`arm_transition`'s step: the actions mapped onto the row's torque
    limits and :func:`arm_step` (RK4)."""
    tP = P[i, _LO0] + 0.5 * (A[i, 0] + 1.0) * (P[i, _HI0] - P[i, _LO0])
    tQ = P[i, _LO1] + 0.5 * (A[i, 1] + 1.0) * (P[i, _HI1] - P[i, _LO1])
    S[i, 0], S[i, 1], S[i, 2], S[i, 3] = _arm_step(S[i, 0], S[i, 1], S[i, 2], S[i, 3], tP, tQ, dt, int(P[i, _NSUB]),
                                                   P[i, _M1], P[i, _M2], P[i, _L1], P[i, _L2], P[i, _G])
    R[i, 0] = dt
    R[i, 5], R[i, 6] = tP, tQ


@njit(cache=True)
def arm_transition(S, P, A, dt, O, R):
    """The arm's step under torque control on every row (envs.base): the actions mapped onto
    each row's torque limits, :func:`arm_step` (RK4), then :func:`arm_evaluate`.
    ``R[i] = (dt, success, failure, tip x, tip y, P, Q)``."""
    for i in range(S.shape[0]):
        _arm_row(S, P, A, dt, R, i)
    arm_evaluate(S, P, O, R, np.zeros(S.shape[0], dtype=np.bool_), True)


@njit(cache=True, parallel=True)
def arm_transition_parallel(S, P, A, dt, O, R):
    """:func:`arm_transition` with its rows' RK4 split over the machine's cores (numba's
    ``prange``): each row's arithmetic is the serial one's, so the numbers are the same to the
    bit.  For large batches (``envs.vector`` decides when it is safe and worth it)."""
    for i in prange(S.shape[0]):
        _arm_row(S, P, A, dt, R, i)
    arm_evaluate(S, P, O, R, np.zeros(S.shape[0], dtype=np.bool_), True)


class TwoLinkLineEnv(MinimumTimeEnv):
    """
    ## Description
    The planar 2R arm of Example 385 (tip masses m1 = m2 = 1 kg, links l1 = l2 = 1 m,
    gravity along -Y) must move its tip rest to rest along a straight line, by
    default from (1, 1.5) to (-1, 1.5) with |P|, |Q| <= 100 N m.  Example 386's line
    Y = 0 from X = 1.9 to 0.5 (three switches) is ``start=(1.9, 0), end=(0.5, 0)``.
    The equations of motion are ``ftsolver.systems.two_link_terms``, the solver's.

    ## Action Space
    ``control="torque"`` (default): ``Box(-1, 1, (2,))`` mapped linearly onto the joint
    torque limits.  ``control="path"``: ``Box(-1, 1, (1,))``, the path acceleration as
    a fraction of the interval of accelerations that the torque limits admit at the
    current state (-1 the strongest braking, +1 the strongest acceleration): the tip
    stays exactly on the line and the torques are always admissible.  Clipped; NaN
    raises ``ValueError``.

    ## Observation Space
    ``Box(-50, 50, float32)`` (values clipped to it), in this order:

    | entries | observation | unit |
    |---|---|---|
    | 2 | tip minus goal (X, Y) | the line's length |
    | 2 | joint angles minus their goal values | pi rad |
    | 2 | joint rates | 20 rad/s |
    | 4 | ``observe_line`` (torque mode), the tip in the line's frame: along it the signed distance to the end (-1 at the start), across it the signed distance (+-1: the failure), the along rate, the across rate as the distance covered in 0.05 s | the length, ``line_tol``, 5 lengths/s, ``line_tol`` |
    | 2 | ``observe_bounds`` in torque mode: the path accelerations along the line that the torque limits admit at the current pose and along-line speed, lowest and highest (how hard the arm can brake and push now, :func:`line_sdd_interval`) | ``sign(x) log(1 + abs(x))`` of 1/s^2 |
    | 2 | path mode: the path parameter minus 1, its rate | 1, 5 /s |
    | 2 | path mode with ``observe_bounds``: the interval of admissible path accelerations at the current state (the action's range) | ``sign(x) log(1 + abs(x))`` of 1/s^2 |
    | 4 | with a task distribution or ``observe_params``: the line's end points | 2 m |
    | 9 | the ``"workspace"`` preset also: the elbow (+1 up, -1 down), masses, lengths, torque limits (low, high per joint) | 2 kg, 1.5 m, 150 N m |

    ## Rewards
    ``-dt`` per step; leaving the line (torque mode, tip further than ``line_tol``
    from the segment) or, in path mode, running above the velocity limit or past either
    end of the line by more than ``line_tol`` (``path_range``: the same tube) ends the
    episode as a failure with the penalty ``-(max_time - time)``.

    ## Starting State
    At rest with the tip at ``start`` on the chosen elbow branch.

    ## Episode End
    Terminated with success when the tip is within ``pos_tol`` (1 mm) of ``end`` and
    both joint rates are below ``vel_tol`` (0.05 rad/s); the optimal motion enters that
    set 0.14 % of t_f before its end on the default line, 0.19 % on Example 386's
    (measured; the tests bound it at 1 %).  Terminated with failure as above.  Truncated by ``TimeLimit``
    (400 steps, 2 s).

    ## Arguments
    ``start, end, elbow, torque_limits, m1, m2, l1, l2, g, control, dt`` (0.005 s: 87
    steps for the default optimum), ``substeps`` (RK4 sub-steps per step, 4),
    ``line_tol`` (0.05 m), ``physics`` (``"analytic"``, default, or ``"pymunk"``: two
    bodies with pivot joints in the pymunk engine, torque control only), ``randomize`` / ``task_distribution`` (``"chapter"`` = ``randomize=True``: ranges of the line
    height ``y`` and the end abscissae ``x_start``, ``x_end``; ``"workspace"``: any line in the annulus
    ``|l1 - l2| + 0.1 (l1 + l2) <= r <= 0.9 (l1 + l2)``, elbow up or down, masses in
    [0.5, 2] kg, lengths in [0.5, 1.5] m, torque limits low in [-150, -40], high in
    [40, 150] N m per joint, infeasible draws rejected and those whose optimum (coarse solve)
    takes more than half of ``max_time`` (``envs.base.TIME_FIT``) (``ftsolver.problems.random_two_link``);
    with it the observed parameters add the elbow, masses, lengths and limits; or a dict
    of ranges), ``observe_line`` (the tip's along and across errors and rates in the
    line's frame, torque mode: on lines of any direction an agent need not work out the
    frame itself), ``observe_bounds`` (the admissible path accelerations, see the
    observation), ``observe_params`` (the line's
    parameters in the observation without randomizing), ``goal_scale`` (multiplies
    ``pos_tol`` and ``vel_tol``: the stages of a training curriculum), ``exploring_starts`` (a
    training aid, default 0: the share of resets that start at a random state of the instance's
    optimal motion, at a uniform time with its speed scaled by a uniform factor in [0, 1], the
    tip on the line; an unseeded one on a random preset keeps the last episode's instance, up to
    3 times per drawn instance (no new draw and solve: a cheap reset); the reset's info says
    ``exploring_start``; such an episode's optimum is not ``optimal()``, so evaluate without
    it), ``render_mode``.

    >>> import gymnasium as gym, envs
    >>> env = gym.make("ftgym/TwoLinkLine-v0")
    >>> obs, info = env.reset(seed=0)
    >>> round(env.unwrapped.optimal().t_f, 3)
    0.437

    ## Version History
    * v0: initial version.
    """

    def __init__(self, start=(1.0, 1.5), end=(-1.0, 1.5), elbow="up", torque_limits=((-100.0, 100.0), (-100.0, 100.0)),
                 m1=1.0, m2=1.0, l1=1.0, l2=1.0, g=9.81, control="torque", dt=0.005, substeps=4,
                 line_tol=0.05, pos_tol=1e-3, vel_tol=0.05, randomize=False, task_distribution=None, observe_params=False,
                 max_time=2.0, physics="analytic", goal_scale=1.0, render_mode=None, observe_line=False,
                 observe_bounds=False, exploring_starts=0.0):
        super().__init__(dt, max_time, render_mode)
        self.exploring_starts = check_exploring_starts(exploring_starts)
        if self.exploring_starts and physics == "pymunk":
            raise ValueError('exploring_starts starts the arm moving; physics="pymunk" starts it at rest: use '
                             'physics="analytic" for training with exploring starts.')
        self.goal_scale = self._check_goal_scale(goal_scale)
        if physics not in ("analytic", "pymunk"):
            raise ValueError(f'physics={physics!r}: use "analytic" (RK4) or "pymunk" (independent engine).')
        if physics == "pymunk" and control != "torque":
            raise ValueError('physics="pymunk" simulates joint torques: use control="torque".')
        self.physics = physics
        self._pm = None
        if control not in ("torque", "path"):
            raise ValueError(f'control={control!r}: use "torque" or "path".')
        self.control = control
        self.substeps = count("substeps", substeps, 1, 1000, "(RK4 sub-steps per step)")
        self.arm = TwoLinkArm(m1, m2, l1, l2, torque_limits, g)
        self.actuator_limits = self.arm.limits
        self.elbow = elbow
        self.line_tol = positive("line_tol", line_tol, "m")
        self.pos_tol = self.goal_scale * positive("pos_tol", pos_tol, "m")
        self.vel_tol = self.goal_scale * positive("vel_tol", vel_tol, "rad/s")
        self._base_arm = self.arm
        self._base = (tuple(floats("start", start, (2,), "the tip's start (X, Y) [m]").tolist()),
                      tuple(floats("end", end, (2,), "the tip's end (X, Y) [m]").tolist()))
        self.preset, ranges = resolve_preset(randomize, task_distribution, RANDOM_RANGES)
        self.randomize = self.preset is not None
        self._base_elbow = elbow
        self.task_distribution = check_ranges("task_distribution", ranges, ("y", "x_start", "x_end"))
        for c in corners(self.task_distribution):  # the end points it can draw are in the workspace
            y = c.get("y", start[1])
            try:
                self.arm.inverse_kinematics([[c.get("x_start", start[0]), y], [c.get("x_end", end[0]), y]], elbow)
            except ValueError as exc:
                if not c:  # no ranges: the fixed line itself
                    raise ValueError(f"start={tuple(start)}, end={tuple(end)}: {exc}") from None
                raise ValueError(f"task_distribution={task_distribution!r} draws invalid lines, e.g. {c}: "
                                 f"{exc}") from None
        self._reuses = -1  # exploring starts on the drawn instance so far (-1: none drawn yet)
        self.observe_params = self.randomize or flag("observe_params", observe_params)
        if not isinstance(observe_line, (bool, np.bool_)):
            raise ValueError(f"observe_line={observe_line!r}: True or False.")
        if observe_line and control != "torque":
            raise ValueError('observe_line=True is for control="torque": path control observes the '
                             "path parameter and its rate already.")
        self.observe_line = bool(observe_line)
        if not isinstance(observe_bounds, (bool, np.bool_)):
            raise ValueError(f"observe_bounds={observe_bounds!r}: True or False.")
        self.observe_bounds = bool(observe_bounds)
        # torque mode computes the bounds in its transition (line_sdd_interval), path mode from its table
        self._n_base = (10 if self.observe_line else 6) + (2 if self.observe_bounds and control == "torque" else 0)
        n_obs = (self._n_base + (2 if control == "path" else 0) + (2 if self.observe_bounds and control == "path" else 0)
                 + (len(self._param_layout()) if self.observe_params else 0))
        self.observation_space = box([-OBS_BOUND] * n_obs, [OBS_BOUND] * n_obs)
        self.action_space = box([-1.0] * (2 if control == "torque" else 1), [1.0] * (2 if control == "torque" else 1))
        self._set_instance(*self._base)
        self.state = np.zeros(4)
        if self.preset is None:
            check_fixed_instance(self)

    def _set_instance(self, start, end):
        self.start, self.end = np.asarray(start, float), np.asarray(end, float)
        self.path = self.arm.line(start, end, self.elbow, 400)  # validates workspace/singularity
        self.q_start, self.q_goal = self.path.nodes[0], self.path.nodes[-1]
        self._ab = (float(self.start[0]), float(self.start[1]), float(self.end[0]), float(self.end[1]))
        self._qg = (float(self.q_goal[0]), float(self.q_goal[1]))
        self._tip = (self._ab[0], self._ab[1])
        self.length = float(np.linalg.norm(self.end - self.start))
        self._lo = np.ascontiguousarray(self.actuator_limits[:, 0])
        self._hi = np.ascontiguousarray(self.actuator_limits[:, 1])
        self._tab_cache = self._range_cache = None
        self._optimal = self._coarse = None
        self._param_obs = np.array(self.param_observation(), float)
        self._instance_key = object()

    def _holds_statically(self, margin: float = 1e-3) -> bool:
        """Can the arm hold every pose of the line at rest, each torque inside its limits by
        ``margin`` of the range?  Then a slow enough motion along it is feasible, so the
        rest-to-rest problem has an optimum: the workspace preset's test of a draw (1 ms;
        tests/envs/test_envs.py checks it against the solver on random draws)."""
        q, _, _ = self.arm.line_geometry(self.start, self.end, np.linspace(0.0, 1.0, 1001), self.elbow)
        c = self.arm.bias_forces(q, np.zeros_like(q))
        lo, hi = self.actuator_limits[:, 0], self.actuator_limits[:, 1]
        m = margin * (hi - lo)
        return bool(np.all(c > lo + m) and np.all(c < hi - m))

    def _time_bound(self) -> float:
        """An upper bound of the optimal time [s]: the optimum on a coarse grid (24
        segments: 0.01-2 % above the optimum on random workspace lines, ~2 ms)."""
        # the nodes as given (halve_bulges=False): the bound, and with it which draws the workspace
        # preset keeps, stays what it was before the solver halved segments of large bulges
        self._coarse = res = solve(self.arm, self.arm.line(self.start, self.end, self.elbow, COARSE_SEGMENTS),
                                   halve_bulges=False)
        return res.t_f if res.success else math.inf

    @property
    def path_range(self) -> tuple[float, float]:
        """``(s0, s1)``: the path parameters the tip may take in path control, the line
        extended by ``line_tol`` past either end (torque mode's tube around the segment
        allows as much) where the extension is reachable and off the singular poses (else the
        line ends at that end); leaving it fails the episode."""
        if self._range_cache is None or self._range_cache[0] != self.line_tol:
            e = self.line_tol / self.length
            d = self.end - self.start

            def reachable(p, q):  # the extension inside the workspace and off the singular poses
                try:
                    self.arm.line(p, q, self.elbow, 8)
                    return True
                except ValueError:
                    return False

            s0 = -e if reachable(self.start, self.start - e * d) else 0.0
            s1 = 1.0 + e if reachable(self.end, self.end + e * d) else 1.0
            self._range_cache = (self.line_tol, (s0, s1))
            self._tab_cache = None
        return self._range_cache[1]

    @property
    def _tab(self) -> np.ndarray:
        """The path's TOPP coefficients at 4001 points over :attr:`path_range`: ``torque_k =
        a_k sdd + b_k sd^2 + c_k``, columns (a0, a1, b0, b1, c0, c1); from the model's mass
        matrix and bias forces on the exact line geometry.  Built on first use (path mode,
        oracle)."""
        s0, s1 = self.path_range
        if self._tab_cache is None:
            s = np.linspace(s0, s1, 4001)
            q, qs, qss = self.arm.line_geometry(self.start, self.end, s, self.elbow)
            M = self.arm.mass_matrix(q)
            a = np.einsum("nij,nj->ni", M, qs)
            c = self.arm.bias_forces(q, np.zeros_like(q))
            b = np.einsum("nij,nj->ni", M, qss) + self.arm.bias_forces(q, qs) - c
            self._tab_cache = np.ascontiguousarray(np.concatenate([a, b, c], 1))
        return self._tab_cache

    def reset(self, *, seed=None, options=None):
        options = self._start(seed, options, ("line", "params"))
        explore = bool(self.exploring_starts) and self.np_random.random() < self.exploring_starts
        if explore and seed is None and not options and (self.preset is None or 0 <= self._reuses < EXPLORE_REUSES):
            # a new start on the instance of the last episode (no draw, no solve); a seeded reset
            # draws, so that it stays a function of its seed
            self._reuses += self.preset is not None
            return self._begin(True)
        start, end = self._base
        custom = False
        arm = self._base_arm
        self.elbow = self._base_elbow
        if self.preset == "workspace" and not ({"line", "params"} & set(options)):
            def draw():  # a line anywhere in the annulus
                spec = random_two_link(self.np_random, "line")
                arm = TwoLinkArm(spec["m1"], spec["m2"], spec["l1"], spec["l2"],
                                 tuple(map(tuple, spec["torque_limits"])), self._base_arm.g)
                self.arm, self.actuator_limits, self.elbow = arm, arm.limits, spec["elbow"]
                self._set_instance(spec["path"]["start"], spec["path"]["end"])

            draw_workspace_instance(self, draw, self._holds_statically, self._time_bound)
            self._reuses = 0
            return self._begin(explore)
        if "params" in options:  # the arm's parameters for this episode (validated by TwoLinkArm)
            kw = {"m1": arm.m1, "m2": arm.m2, "l1": arm.l1, "l2": arm.l2, "torque_limits": arm.torque_limits,
                  "g": arm.g}
            extra = set(options["params"]) - set(kw)
            if extra:
                raise ValueError(f"reset(options={{'params': ...}}): unknown parameter(s) {sorted(extra)}; "
                                 f"choose from {sorted(kw)}.")
            arm = TwoLinkArm(**{**kw, **options["params"]})
        if arm is not self.arm:
            self.arm = arm
            self.actuator_limits = arm.limits
            custom = True
        if self.randomize:
            p = sample_uniform(self.np_random, self.task_distribution)
            y = p.get("y", start[1])
            start, end = (p.get("x_start", start[0]), y), (p.get("x_end", end[0]), y)
            custom, self._reuses = True, 0
        if "line" in options:
            start, end = options["line"]
            custom = True
        if custom or not (np.allclose(start, self.start) and np.allclose(end, self.end)):
            self._set_instance(start, end)
        return self._begin(explore)

    def _begin(self, explore=False):
        self.state = np.concatenate([self.q_start, [0.0, 0.0]])
        self._tip = (self._ab[0], self._ab[1])
        self.s, self.sd = 0.0, 0.0
        if self.physics == "pymunk":
            from .pymunk_backend import PymunkArm

            self._pm = PymunkArm(self.arm, self.q_start)
        self.time = 0.0
        explored = explore and self._exploring_start()
        info = self._info(False, False)
        if self.exploring_starts:
            info["exploring_start"] = explored
        return self._obs(), info

    def _exploring_start(self) -> bool:
        """Place the arm at a random state of the instance's optimal motion (the coarse solve the
        workspace preset draws with, else made now): at a time uniform in [0, t_f], its path
        speed scaled by a factor uniform in [0, 1], the tip on the line.  Any speed below the
        optimum's at the same point can still be braked to rest at the end, so the start is
        feasible.  False (the start at rest stays) where the instance has no optimum."""
        if self._coarse is None:
            self._time_bound()
        ref = self._coarse
        if not ref.success:
            return False
        s, sd, _, _ = ref.path_state(self.np_random.uniform(0.0, ref.t_f))
        s, sd = float(s), float(sd) * self.np_random.uniform(0.0, 1.0)
        q, qs, _ = self.path.geometry(np.array([s]))
        self.state = np.concatenate([q[0], qs[0] * sd])
        self.s, self.sd = s, sd
        return True

    # ------------------------------------------------------------------ the transition (envs.base)
    transition = staticmethod(arm_transition)
    parallel_transition = staticmethod(arm_transition_parallel)
    extra_size = 4  # tip x, tip y, P, Q

    def state_row(self):
        return np.asarray(self.state, float)

    def _set_state_row(self, row):
        a, b, c, d = row.tolist()
        if (a - a) or (b - b) or (c - c) or (d - d):  # NaN (true) for NaN or inf: RK4 past its stability
            raise self.not_finite(row)
        self.state = row.copy()

    def param_row(self):
        a, lim = self.arm, self.actuator_limits
        return np.array([a.m1, a.m2, a.l1, a.l2, a.g, lim[0, 0], lim[0, 1], lim[1, 0], lim[1, 1], *self._ab,
                         *self._qg, self.length, self.line_tol, self.pos_tol, self.vel_tol, self.substeps,
                         float(self.observe_bounds and self.control == "torque")], float)

    def _evaluate(self, failed=False):
        """:func:`arm_evaluate` on the current state: ``(base observation, success, failure)``
        (path control and the pymunk engine step outside the transition)."""
        O, R = np.empty((1, self._n_base)), np.zeros((1, 3 + self.extra_size))
        arm_evaluate(self.state[None, :], self._instance_row(), O, R, np.array([bool(failed)]),
                     self.control == "torque")
        self._tip = (float(R[0, 3]), float(R[0, 4]))
        return O[0], bool(R[0, 1]), bool(R[0, 2])

    # ------------------------------------------------------------------ dynamics
    def simulate(self, state, torques, dt):
        return arm_step(np.asarray(state, float), float(torques[0]), float(torques[1]), dt, self.substeps,
                        *self.arm.params)

    def _step(self, action):
        if self.control == "torque" and self._pm is None:
            obs, reward, success, failed, extra = self._advance(self._unit_action(action, 2))
            self._tip = (float(extra[0]), float(extra[1]))
            tau = np.array(extra[2:4])
        else:
            t_before = self.time
            if self.control == "torque":  # the independent engine
                a = self._unit_action(action, 2)
                tau = self._lo + 0.5 * (a + 1.0) * (self._hi - self._lo)
                self.state = self._pm.step(tau, self.dt)
                failed = False
            else:
                a = self._unit_action(action, 1)
                frac = 0.5 * (a[0] + 1.0)
                tau = self._path_torques(frac)  # the joint torques of the commanded path acceleration, at the step's start
                s0, s1 = self.path_range
                self.s, self.sd, ok = path_step(self.s, self.sd, frac, self.dt, self.substeps, self._tab,
                                                self._lo, self._hi, s0, s1)
                # off the line's ends by more than line_tol: a failure, as in torque mode (the
                # geometry and dynamics end there; before, the tip was shown at the goal past it)
                failed = not ok or not (s0 <= self.s <= s1)
                s_c = min(max(self.s, s0), s1)
                # the joint state on the path's own branch of theta (the nodes', which the start,
                # the goal and torque mode's integration share); line_geometry picks the branch
                # of each point alone, 2 pi off the goal's on lines that cross theta = +-pi
                q, qs, _ = self.path.geometry(np.array([s_c]))
                self.state = np.concatenate([q[0], qs[0] * self.sd])
            self.time = t_before + self.dt
            base, success, failed = self._evaluate(failed)
            obs = self._obs(base)
            reward = -self.dt - ((self.max_time - self.time) if failed else 0.0)
        if self.render_mode == "human":
            self.render()
        return obs, reward, bool(success or failed), False, self._info(success, failed, tau)

    def _path_torques(self, frac):
        """Joint torques of the path acceleration a fraction ``frac`` of the way from the
        smallest to the largest admissible one at the current (s, sd)."""
        s0, s1 = self.path_range
        r = _interp(self._tab, self.s, s0, s1)
        lo_s, hi_s = _sdd_interval(self._tab, self.s, self.sd, self._lo, self._hi, s0, s1)
        sdd = lo_s + frac * (hi_s - lo_s)
        return r[:2] * sdd + r[2:4] * self.sd**2 + r[4:]

    def _obs(self, base=None):
        if base is None:
            base = self._evaluate()[0]
        if self.control == "path":
            extra = [self.s - 1.0, self.sd / 5.0]
            if self.observe_bounds:
                lo, hi = self.sdd_interval(self.s, self.sd)
                extra += [math.copysign(math.log1p(abs(lo)), lo), math.copysign(math.log1p(abs(hi)), hi)]
            base = np.concatenate([base, extra])
        return self._obs_from(base)

    def _param_layout(self):
        return ["start_x", "start_y", "end_x", "end_y"] + (
            ["elbow", "m1", "m2", "l1", "l2", "P_low", "P_high", "Q_low", "Q_high"] if self.preset == "workspace" else [])

    def param_observation(self) -> list:
        """The instance as observed (``observe_params``): the line's ends over 2 m; with the
        ``"workspace"`` preset also the elbow (+1 up, -1 down), the masses over 2 kg, the
        lengths over 1.5 m and the torque limits over 150 N m."""
        o = [*(self.start / 2.0), *(self.end / 2.0)]
        if self.preset == "workspace":
            a = self.arm
            o += [1.0 if self.elbow == "up" else -1.0, a.m1 / 2.0, a.m2 / 2.0, a.l1 / 1.5, a.l2 / 1.5,
                  *(a.limits.ravel() / 150.0)]
        return [float(v) for v in o]

    def _info(self, success, failed, tau=(0.0, 0.0)):
        return {"time": self.time, "is_success": bool(success), "failed": bool(failed),
                "q": self.state[:2].copy(), "qd": self.state[2:].copy(), "torques": tau}

    goal_dims = 6  # tip error / length (2), joint errors / pi (2), joint rates / 20 (2)
    position_dims = 4

    @property
    def goal_tolerances(self) -> np.ndarray:
        """The tip tolerance in tip units; the joint errors it allows (about pos_tol rad for
        links of about 1 m) and the rate tolerance in their units."""
        return np.array([self.pos_tol / self.length] * 2 + [self.pos_tol / math.pi] * 2 + [self.vel_tol / 20.0] * 2)

    def final_errors(self) -> dict:
        tip = self.arm.forward_kinematics(self.state[:2])
        return {"position_error": float(np.linalg.norm(tip - self.end)),
                "velocity_error": float(np.max(np.abs(self.state[2:])))}

    # ---- the path's own state and model (path control, the oracle)
    @property
    def path_state(self) -> tuple[float, float]:
        """``(s, sd)``: the path parameter (0 at the start, 1 at the end, within
        :attr:`path_range`) and its rate (path control)."""
        return float(self.s), float(self.sd)

    def sdd_interval(self, s: float, sd: float) -> tuple[float, float]:
        """The admissible path accelerations at ``(s, sd)`` (the action range of path control)."""
        s0, s1 = self.path_range
        return _sdd_interval(self._tab, float(s), float(sd), self._lo, self._hi, s0, s1)

    def simulate_path(self, s: float, sd: float, action: float, dt: float) -> tuple[float, float, bool]:
        """Path control's integrator from ``(s, sd)`` with ``action`` in [-1, 1] over ``dt``:
        ``(s, sd, admissible)`` (False where the held acceleration left the admissible set:
        a failure in the env)."""
        lo_end, hi_end = self.path_range
        s1, sd1, ok = path_step(float(s), float(sd), 0.5 * (float(action) + 1.0), dt, self.substeps, self._tab,
                                self._lo, self._hi, lo_end, hi_end)
        return s1, sd1, bool(ok)

    def _solve_optimal(self):
        return solve(self.arm, self.arm.line(self.start, self.end, self.elbow, 400))

    # ------------------------------------------------------------------ drawing
    def _draw(self, pygame, surf, W, H):
        scale = min(W, H) / 4.6
        P = lambda p: (int(W / 2 + scale * p[0]), int(H / 2 - scale * p[1]))
        pygame.draw.line(surf, (0, 160, 0), P(self.start), P(self.end), 2)
        pygame.draw.circle(surf, (0, 160, 0), P(self.end), 6, 2)
        q = self.state[:2]
        e = self.arm.elbow_position(q)
        t = self.arm.forward_kinematics(q)
        pygame.draw.lines(surf, (200, 60, 60), False, [P((0, 0)), P(e), P(t)], 5)
        for p in ((0, 0), e, t):
            pygame.draw.circle(surf, (40, 40, 40), P(p), 6)
        try:  # the ghost on top, thin: visible where it coincides
            ref = self.optimal()
            if ref.success:
                qr = ref.state(min(self.time, ref.t_f))[0]
                e = self.arm.elbow_position(qr)
                pygame.draw.lines(surf, ghost_color(), False, [P((0, 0)), P(e), P(self.arm.forward_kinematics(qr))], 2)
        except Exception:  # pragma: no cover
            pass
