"""The floating-time method as exact reachability: ``solve(system, path)``.

Problem: a system (:mod:`ftsolver.systems`) and a path of nodes ``q_0 .. q_m`` at path
parameters ``s_0 .. s_m`` (``m = s + 1`` segments), with a given path speed at both ends
(rest by default) and rest at the path's interior rest nodes.  The path between the
nodes is the cubic spline through them (per rest-to-rest piece), so the solver knows
``q(s)``, ``q'(s)`` and ``q''(s)`` everywhere.

Unknowns: the node path speeds ``sd_i`` and, per segment, the curvature ``kappa_i`` of
``x = sd^2`` over it (the path acceleration is linear in ``s`` along a segment; the
chapter's floating times ``tau_i`` are read off the result, and with ``kappa = 0`` they are
``2 h_i / (sd_i + sd_{i+1})``).  The force of every actuator at every point of a
segment is affine in ``(x_i, x_{i+1}, kappa_i)`` (damping enters through ``sd = sqrt(x)``
and is handled by successive linearization, exact at its fixed point; a failure of the
passes under it counts only when they fail under a relaxation of the damped bounds too,
and next to a rest, where the speed grows like sqrt(distance), nodes are added to a path
that is not graded there: :func:`ftsolver.systems.refine_near_rest`), so the bounds at
the ``collocation`` points of each segment are half-spaces, and

1. the backward pass computes, segment by segment, the exact interval of speeds from
   which the end can still be reached (the chapter's backward pass, capping the forward pass
   with the speeds that can still be brought to rest: docs/method.md, "The printed
   equations"), without any search;
2. the forward pass takes at every node the largest admissible next speed inside it,
   which saturates an actuator at every step (Algorithm 14.2, step 4).

Every result is then certified: :meth:`Result.verify` plays the motion through the
system's own inverse dynamics at points inside every segment and ``success`` is True
only when no bound is exceeded by more than ``VERIFY_TOL`` of its range and the end
speed is met.

``stencil="chapter"`` runs the chapter's printed node stencil (eq. 14.76-14.79,
:mod:`ftsolver._chapter`) to reproduce its numbers; its motions fail the certificate
(the stencil under-estimates the acceleration: docs/method.md, "The printed equations").
"""

from __future__ import annotations

import enum
import functools
import logging
import math
import warnings
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from . import _reach
from ._chapter import chapter_floating_times
from ._jit import njit
from .limits import Limited, limited
from .systems import (MAX_SEGMENTS, MechanicalSystem, Path, PathGeometry, _check_segments, refine_at_reversals, refine_near_rest,
                      undeclared_break,
                      with_nodes)
from .systems import unit_grid as _unit_grid

log = logging.getLogger(__name__)

__all__ = ["solve", "Result", "SwitchPoint", "Verification", "STENCILS", "VERIFY_TOL"]

STENCILS = ("segment", "chapter")
"""Available formulations: ``"segment"`` (default; constant path acceleration per segment,
bounds at collocation points, exact reachability passes) and ``"chapter"`` (eq. 14.76-14.77
as printed; kept to reproduce the chapter).  ``"consistent"`` (the node stencil of
version 0.1) is an alias of ``"segment"``."""

SATURATION_TOL = 1e-6
"""Fraction of an actuator's range within which it counts as saturated (``Result.saturation``)."""

HOLD_TOL = 1e-3
"""Fraction of the range within which an actuator counts as held on a bound over a whole
segment, for locating the switches (a linear path acceleration cannot follow the bound
exactly over a segment where damping bends it)."""

_REFINE = 2  # the check grid of the passes is this many times finer than the collocation
_MAX_PASSES = 40  # reruns for tightened bounds and for the linearization of damping

VERIFY_TOL = 1e-6
"""Largest bound violation, as a fraction of the actuator's range, that :func:`solve`
accepts from :meth:`Result.verify` (rounding plus the curvature of the force between
collocation points; measured below 1e-7 at 50 segments and more, see the tests)."""
SWITCH_DENSITY = 4
"""How many times as many check points a segment next to a switch gets, in the passes and in
the certificate (the forces can bend sharply there between two points)."""
BULGE_REFINE = 1e-3
"""Where the passes have tightened a bound of a segment by more than this fraction of the
actuator's range (twice a bulge of the forces between its collocation points), the segment is
halved and the problem solved again, up to ``_MAX_BULGE_ROUNDS`` times.  The tightening keeps
the time second-order accurate while the bulge is O(h^2) small (median 4e-6 of a range on
random 2R lines); next to a zero-inertia point, where ``(M q')_k`` changes sign, the bulge is
not, and the tightening held a whole segment 2-9 % of a range below its bound
(``results/bulge_refine.md``)."""
_MAX_BULGE_ROUNDS = 6

_MESSAGES = {
    _reach.FAIL_EMPTY: "no path speed at node {node} (s = {s:.6g}) can still be brought to the "
                       "end within the limits (static forces exceed them, or the end speed is "
                       "too high to reach)",
    _reach.FAIL_START_FAST: "the start speed {v0:.6g} is too fast to stop in the remaining path: "
                            "at most {vmax:.6g} can still reach the end within the limits",
    _reach.FAIL_START_SLOW: "the start speed {v0:.6g} is too slow: only from {vmin:.6g} or more "
                            "can the end be reached within the limits (static forces, e.g. "
                            "a spring or gravity, exceed them on the way at low speed)",
    _reach.FAIL_FORWARD: "the forward pass lost admissibility at node {node} (rounding beyond "
                         "tolerance: the problem is ill-conditioned there)",
    _reach.FAIL_UNBOUNDED: "nothing bounds the path acceleration on segment {node} "
                           "(s = {s:.6g}): the mass matrix is singular along the path",
}


class Status(enum.IntEnum):
    """What :attr:`Result.status` says (an ``int``, equal to these): why a solve failed, or 0.

    ``CHAPTER_*``: the chapter stencil's own failures (``stencil="chapter"``)."""

    OK = 0
    NO_SPEED = _reach.FAIL_EMPTY  #: some node has no speed from which the end can be reached
    START_TOO_FAST = _reach.FAIL_START_FAST  #: the start speed cannot be brought to the end (``Result.start_speeds``)
    START_TOO_SLOW = _reach.FAIL_START_SLOW  #: static forces exceed the limits on the way at that speed
    LOST_ADMISSIBILITY = _reach.FAIL_FORWARD  #: rounding beyond tolerance in the forward pass (ill-conditioned)
    UNBOUNDED = _reach.FAIL_UNBOUNDED  #: nothing bounds the path acceleration (a singular mass matrix)
    CERTIFICATE = 10  #: a motion was found but its certificate failed (``Result.verification`` says where)
    CHAPTER_END = 21  #: the chapter stencil: the final rest node has no admissible floating time
    CHAPTER_BACKWARD = 22  #: the chapter stencil: nothing at a node can still be brought to rest
    CHAPTER_START = 23  #: the chapter stencil: the start node has no admissible floating time
    CHAPTER_FORWARD = 24  #: the chapter stencil: no admissible floating time at a node
    CHAPTER_CHECK = 25  #: the chapter stencil: the final rest node is violated after the forward sweep


@dataclass(frozen=True)
class SwitchPoint:
    """A change of the saturated actuator or of its bound.

    :param time: switching time [s] (for a change of bound of one actuator through one
        unsaturated segment, placed where the piecewise-constant bang-bang force carries
        the same impulse as that segment).
    :param node: index of the node where the new saturation pattern starts.
    :param actuator: actuator that becomes saturated there.
    :param bound: ``"high"`` or ``"low"``: the bound it becomes saturated on.
    """

    time: float
    node: int
    actuator: int
    bound: Literal["high", "low"]


@dataclass(frozen=True)
class Verification:
    """The certificate of a motion: :meth:`Result.verify`.

    :param max_violation: largest bound excess over all actuators and points, as a fraction
        of that actuator's range (<= 0: inside every bound).
    :param actuator: actuator where it occurs.
    :param time: time [s] where it occurs.
    :param s: path parameter where it occurs.
    :param segment: segment index where it occurs.
    :param end_speed_error: ``|sd(t_f) - end_speed|`` in path units per second.
    :param points_per_segment: points checked in every segment (both ends included).
    :param passed: ``max_violation <= tol`` and the end speed met to ``tol`` relative.
    :param tol: the tolerance used.
    :param switch_segments: segments next to a change of the saturated bounds, checked at
        ``SWITCH_DENSITY`` times as many points.
    :param margins: with velocity, acceleration or tool-speed limits, the largest excess of
        each kind (``"force"``, ``"velocity"``, ``"acceleration"``, ``"tool speed"``) over its
        bounds at the points checked, as ``max_violation`` measures it (<= 0: inside); the
        velocity's and the tool speed's in fractions of the speed itself (``|v| / v_max - 1``).
        None without such limits.
    """

    max_violation: float
    actuator: int
    time: float
    s: float
    segment: int
    end_speed_error: float
    points_per_segment: int
    passed: bool
    tol: float
    switch_segments: int = 0
    margins: dict | None = None

    def describe(self) -> str:
        if self.passed:
            dense = (f", {SWITCH_DENSITY * (self.points_per_segment - 1) + 1} on the {self.switch_segments} "
                     "next to a switch" if self.switch_segments else "")
            return (f"verified: largest bound excess {self.max_violation:.2e} of the range "
                    f"({self.points_per_segment} points per segment{dense})")
        return (f"actuator {self.actuator} exceeds its bound by {self.max_violation:.3g} of its "
                f"range at t = {self.time:.6g} s (s = {self.s:.6g}, segment {self.segment}); "
                f"end speed error {self.end_speed_error:.3g}")


@dataclass(frozen=True)
class Result:
    """Time-optimal motion along a path.  Shapes: ``N = s + 2`` nodes, ``n`` actuators.

    :param t_f: minimum time [s]; ``inf`` when no motion was found (``success`` False and
        ``t`` NaN).  A motion that was found but failed its certificate keeps its time,
        with ``success`` False and the reason in ``message``.
    :param t: node times, shape (N,).
    :param tau: floating times ``t_{i+1} - t_i``, shape (N-1,).
    :param s: path parameter of the nodes, shape (N,).
    :param sd: path speed at the nodes [path units / s], shape (N,).
    :param kappa: curvature of ``x = sd^2`` over each segment (see :mod:`ftsolver._reach`),
        shape (N-1,).
    :param q: node coordinates, shape (N, n).
    :param qd: node velocities, shape (N, n).
    :param forces: actuator forces at the nodes as the motion leaves them (the last node:
        as it arrives), shape (N, n).
    :param saturation: +1 on the high bound, -1 on the low bound, 0 inside, for the segment
        that starts at each node (the last node: the last segment), shape (N, n).
    :param _switches: the switching points in time order, or what computes them on first use (read
        them as ``switches``).
    :param success: whether an admissible time-optimal motion was found and certified.
    :param status: 0 on success, otherwise why not: a :class:`Status` (an ``int`` equal to it,
        ``res.status == Status.START_TOO_FAST``).
    :param message: the reason, in words.
    :param limits: actuator bounds, shape (n, 2).
    :param stencil: the formulation used.
    :param verification: the certificate (None when no motion was found).
    :param start_speeds: where the start speed was outside what can still reach the end
        (``message`` says "too fast to stop" or "too slow"), the ``(lowest, highest)`` start
        speed that can; the one that was violated is a speed from which :func:`solve` succeeds
        (the passes' own bound, before the bulge tightening that a motion gets, was up to 1e-4
        of itself too high: it is solved from until one succeeds); None otherwise.
    :param node_index: None when the motion is on the nodes of the path given to
        :func:`solve`.  With forces linear in the velocity (damping) on a path not graded
        towards its rests, and where a joint with Coulomb friction reverses inside a segment,
        :func:`solve` adds nodes (:func:`ftsolver.systems.refine_near_rest`,
        :func:`~ftsolver.systems.refine_at_reversals`: the same curve, every given node kept;
        else the time is only first-order accurate), and it halves the segments whose bound
        bulged by more than :data:`BULGE_REFINE` (unless ``halve_bulges=False``);
        then the arrays above are on the refined nodes, ``path`` is the refined path, and
        ``node_index`` holds the indices of the given nodes among them (``t[node_index]``:
        the times at the given nodes).
    """

    t_f: float
    t: np.ndarray
    tau: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    kappa: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    forces: np.ndarray
    saturation: np.ndarray
    _switches: object = field(repr=False)  # the switches, or what computes them on first use
    success: bool
    status: int
    message: str
    limits: np.ndarray
    stencil: str
    verification: Verification | None
    path: Path = field(repr=False)
    system: MechanicalSystem = field(repr=False)
    geometry: PathGeometry = field(repr=False)
    start_speeds: tuple[float, float] | None = None
    node_index: np.ndarray | None = None

    @property
    def segments(self) -> int:
        return len(self.tau)

    @property
    def switches(self) -> tuple[SwitchPoint, ...]:
        """The switching points, in time order (found on first use, then kept: a solve that
        only needs the time skips them)."""
        sw = self._switches
        if callable(sw):
            sw = sw()
            object.__setattr__(self, "_switches", sw)
        return sw

    @property
    def row_names(self) -> tuple[str, ...]:
        """What each column of ``forces``, ``saturation`` and ``limits`` bounds: ``"force k"``
        for actuator k, then ``"velocity k"`` (joint k's velocity squared, bounds ``+-v_k^2``),
        ``"acceleration k"`` and ``"tool speed"`` (squared) where :func:`solve` was given them."""
        if isinstance(self.system, Limited):
            return self.system.row_names
        return tuple(f"force {k}" for k in range(self.limits.shape[0]))

    @property
    def cartesian(self) -> np.ndarray | None:
        return self.path.cartesian

    @property
    def start_speed(self) -> float:
        return float(self.sd[0])

    @property
    def sdd(self) -> np.ndarray:
        """Path acceleration at the start and the end of every segment (linear in ``s``
        between), shape (N-1, 2)."""
        h = np.diff(self.s)
        d = self.sd[1:] ** 2 - self.sd[:-1] ** 2
        return np.stack([(d + self.kappa) / (2 * h), (d - self.kappa) / (2 * h)], -1)

    def _require_motion(self):
        if not np.isfinite(self.t).all():
            raise RuntimeError(f"no motion to evaluate: {self.message}")

    # ---- the motion at any time: constant path acceleration over each segment
    def path_state(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(s, sd, sdd, segment)`` at time(s) ``t`` [s]; held at the ends outside [0, t_f]."""
        self._require_motion()
        tt = np.asarray(t, float)
        if np.isnan(tt).any():
            raise ValueError(f"t={t!r}: a time is NaN; pass times in seconds (held at the ends outside [0, t_f]).")
        tt = np.clip(tt, 0.0, self.t_f)
        i = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.segments - 1)
        dt = (tt - self.t[i]).ravel()
        h = np.diff(self.s)[i].ravel()
        x0 = self.sd[i].ravel() ** 2
        k = self.kappa[i].ravel()
        p = (self.sd[i + 1].ravel() ** 2 - x0 + k) / (2.0 * h)
        r = -k / (h * h)
        ds, sd = _reach.advance(np.ascontiguousarray(dt), np.sqrt(x0), p, r)
        ds = np.clip(ds, 0.0, h)
        end = (tt >= self.t_f).ravel()  # exactly the end state, not the root's rounding
        ds[end] = h[end]
        sd[end] = self.sd[-1]
        shape = np.shape(tt)
        return ((self.s[i].ravel() + ds).reshape(shape), np.maximum(sd, 0.0).reshape(shape),
                (p + r * ds).reshape(shape), i)

    def _joint_state(self, s, sd, sdd, seg, moving=False):
        """q, qd, qdd; ``moving``: at zero path speed use a vanishing forward speed, so
        that Coulomb friction takes the sign of the motion along the path (the limit from
        inside the motion, as the solver's constraints do) rather than of qdd."""
        q, qs, qss = self.geometry.at(seg, s)
        v = np.where(sd > 0.0, sd, 1e-12 * max(float(np.max(self.sd)), 1e-300)) if moving else sd
        return q, qs * v[..., None], qss * (sd * sd)[..., None] + qs * sdd[..., None]

    def state(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity at time(s) ``t`` [s]: shapes (..., n) each (exact for the
        solved motion: constant path acceleration over each segment along the path)."""
        s, sd, sdd, seg = self.path_state(t)
        q, qd, _ = self._joint_state(s, sd, sdd, seg)
        return q, qd

    def control(self, t) -> np.ndarray:
        """Actuator forces at time(s) ``t``, shape (..., n): the inverse dynamics of the
        solved motion (so ``control`` and ``state`` are consistent to rounding); the
        actuators' alone where velocity or acceleration limits are rows beside them.  Zero
        outside [0, t_f]."""
        tt = np.asarray(t, float)
        s, sd, sdd, seg = self.path_state(tt)
        q, qd, qdd = self._joint_state(s, sd, sdd, seg, moving=True)
        f = np.asarray(self.system.actuator_forces(q, qd, qdd), float)
        outside = (tt < 0.0) | (tt > self.t_f)
        return np.where(outside[..., None], 0.0, f)

    def sample(self, dt: float) -> dict:
        """The motion sampled at a controller's rate: ``{"t", "q", "qd", "qdd", "forces"}`` at
        ``t = 0, dt, 2 dt, ...`` and at ``t_f`` (the last sample, exactly the end state),
        shapes (k,) and (k, n).  ``qdd`` within a segment (the path acceleration is constant
        over it; at a node the next segment's); ``forces`` the inverse dynamics of the sample,
        as :meth:`control` gives them.  At most 10^7 samples."""
        self._require_motion()
        if isinstance(dt, (bool, str, bytes)) or not isinstance(dt, (int, float, np.integer, np.floating)) \
                or not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt={dt!r}: the sampling period, a finite number of seconds > 0.")
        n = int(math.floor(self.t_f / dt))
        if n + 2 > 10**7:
            raise ValueError(f"dt={dt!r}: {n + 2} samples of a {self.t_f:.6g} s motion, more than 10^7; pass a "
                             "longer period.")
        t = np.arange(n + 1) * float(dt)
        t = np.append(t[t < self.t_f], self.t_f)
        s, sd, sdd, seg = self.path_state(t)
        q, qd, qdd = self._joint_state(s, sd, sdd, seg)
        return {"t": t, "q": q, "qd": qd, "qdd": qdd, "forces": self.control(t)}

    def verify(self, points_per_segment: int = 5, tol: float = VERIFY_TOL, *, _switch_forces=None) -> Verification:
        """Certificate: play the motion through the system's inverse dynamics.

        At ``points_per_segment`` points of every segment (equally spaced in ``s``, both
        ends included; at a node each side of the jump of the path acceleration counts)
        the forces of the motion are compared with the bounds; on the segments next to a
        change of the saturated bounds (a switch, where the forces can bend sharply between
        points) at ``SWITCH_DENSITY`` times as many.  Independent of how the solver built its
        constraints: it calls only ``system.inverse_dynamics`` and the path geometry.
        """
        self._require_motion()
        if (isinstance(points_per_segment, bool) or not isinstance(points_per_segment, (int, np.integer))
                or not 2 <= points_per_segment <= 10_000):
            raise ValueError(f"points_per_segment={points_per_segment!r}: need an integer, at least 2 (both ends) "
                             "and at most 10000.")
        if (isinstance(tol, (bool, str, bytes)) or not isinstance(tol, (int, float, np.integer, np.floating))
                or not math.isfinite(tol) or tol < 0):
            raise ValueError(f"tol={tol!r}: the largest bound violation accepted, a finite fraction of the actuator "
                             f"range >= 0 (solve uses {VERIFY_TOL:g}).")
        P = int(points_per_segment)
        th = _unit_grid(P)
        q, qs, qss = self.geometry.points(th)
        qd, qdd = np.empty(q.shape), np.empty(q.shape)
        _motion_at_points(self.s, self.sd, self.kappa, th, qs, qss,
                          1e-12 * max(float(self.sd.max()), 1e-300), qd, qdd)  # see _joint_state
        f = _checked_inverse_dynamics(self.system, q, qd, qdd)
        lim = np.ascontiguousarray(self.limits)
        r, k, worst = _worst_excess(np.ascontiguousarray(f), lim)
        i, jj = divmod(int(r), P)
        tt = th[jj]
        if _switch_forces is not None:  # solve() computed them on this very motion already
            segs, fd = _switch_forces
        else:
            segs = _switch_segments(self.saturation[:-1])
            fd = None
        if segs.size:
            th_d = _unit_grid(SWITCH_DENSITY * (P - 1) + 1)
            if fd is None:
                fd = _motion_forces(self.system, self.geometry, self.s, self.sd, self.kappa, segs, th_d)
            rd, kd, wd = _worst_excess(np.ascontiguousarray(fd.reshape(-1, fd.shape[-1])), lim)
            if wd > worst:
                worst, k = wd, kd
                i, jj = int(segs[int(rd) // th_d.size]), int(rd) % th_d.size
                tt = th_d[jj]
        # time of that point: inside segment i, s - s_i = sd_i dt + sdd dt^2 / 2
        hi_ = self.s[i + 1] - self.s[i]
        x0, x1, kap = self.sd[i] ** 2, self.sd[i + 1] ** 2, self.kappa[i]
        x = max(x0 + tt * (x1 - x0) + kap * tt * (1.0 - tt), 0.0)
        dt = _reach.segment_time(tt * hi_, x0, x, kap * tt ** 2) if tt > 0 else 0.0
        end_err = abs(float(self.sd[-1]) - self._end_speed)
        passed = worst <= tol and end_err <= tol * max(1.0, self._end_speed)
        margins = None
        if isinstance(self.system, Limited):
            rows = [f] if fd is None else [f, fd.reshape(-1, fd.shape[-1])]
            margins = _margins_by_kind(np.concatenate(rows), lim, self.system.row_kinds())
        return Verification(worst, int(k), float(self.t[i] + dt), float(self.s[i] + tt * hi_), i, end_err, P,
                            bool(passed), float(tol), int(segs.size), margins)

    @property
    def _end_speed(self) -> float:
        return float(self.geometry.end_speed)

    def summary(self) -> str:
        lines = [f"t_f = {self.t_f:.9g} s  ({self.segments} segments, stencil {self.stencil!r})"]
        if not self.success:
            lines.append(f"FAILED: {self.message}")
        for sw in self.switches:
            lines.append(
                f"  switch at t = {sw.time:.6g} s, node {sw.node}: actuator {sw.actuator} -> {sw.bound}"
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            "t_f": self.t_f, "success": self.success, "status": self.status,
            "message": self.message, "segments": self.segments, "stencil": self.stencil,
            "switches": [sw.__dict__ for sw in self.switches],
            "t": self.t.tolist(), "s": self.s.tolist(), "sd": self.sd.tolist(),
            "q": self.q.tolist(), "forces": self.forces.tolist(),
            "max_violation": None if self.verification is None else self.verification.max_violation,
            "node_index": None if self.node_index is None else self.node_index.tolist(),
        }

    def plot(self, path=None, title: str | None = None):
        """Forces, motion and phase plane in one figure (see :mod:`ftsolver.plotting`)."""
        from .plotting import plot_result

        return plot_result(self, path=path, title=title)


_KINDS = ("force", "velocity", "acceleration", "tool speed")


def _margins_by_kind(f, lim, kinds) -> dict:
    """The largest excess of each kind of row over its bounds (:attr:`Verification.margins`):
    forces and accelerations in fractions of their range, the squared speeds' rows as the
    speed's own fraction over its bound, ``|v| / v_max - 1``."""
    out = {}
    with np.errstate(all="ignore"):
        for kind in np.unique(kinds):
            cols = np.nonzero(kinds == kind)[0]
            x, lo, hi = f[:, cols], lim[cols, 0], lim[cols, 1]
            if kind in (1, 3):  # x = v^2 <= v_max^2
                e = np.sqrt(np.maximum(x, 0.0) / hi) - 1.0
            else:
                e = np.maximum(x - hi, lo - x) / (hi - lo)
            e = np.where(np.isfinite(e), e, np.inf)
            out[_KINDS[int(kind)]] = float(e.max())
    return out


@njit(cache=True)
def _worst_excess(f, lim):
    """Row, actuator and size of the largest excess of forces ``f`` (shape (P, n)) over
    their bounds, in fractions of the range (NaN or inf: an infinite excess)."""
    worst, rw, kw = -np.inf, 0, 0
    for r in range(f.shape[0]):
        for k in range(f.shape[1]):
            lo, hi = lim[k, 0], lim[k, 1]
            e = max(f[r, k] - hi, lo - f[r, k]) / (hi - lo)
            if not math.isfinite(e):
                e = np.inf
            if e > worst:
                worst, rw, kw = e, r, k
    return rw, kw, worst


@njit(cache=True)
def _motion_at_points(s, sd, kappa, th, qs, qss, v_min, qd, qdd):
    """Joint velocities and accelerations of the motion at the fractions ``th`` of every
    segment (rows segment by segment, as :meth:`PathGeometry.points`): ``x = sd^2``
    quadratic over the segment, ``sdd = x'(s) / 2``; at zero path speed ``v_min`` stands for
    ``sd`` in ``qd`` (so that Coulomb friction takes the sign of the motion)."""
    _motion_rows(s, sd, kappa, np.arange(s.shape[0] - 1), th, qs, qss, v_min, qd, qdd)


@njit(cache=True)
def _motion_rows(s, sd, kappa, segs, th, qs, qss, v_min, qd, qdd):
    """:func:`_motion_at_points` on the segments ``segs`` only (rows segment by segment)."""
    P = th.shape[0]
    n = qs.shape[1]
    for row in range(segs.shape[0]):
        i = segs[row]
        h = s[i + 1] - s[i]
        x0 = sd[i] * sd[i]
        x1 = sd[i + 1] * sd[i + 1]
        kap = kappa[i]
        for j in range(P):
            t = th[j]
            x = max(x0 + t * (x1 - x0) + kap * t * (1.0 - t), 0.0)
            v = math.sqrt(x)
            if not v > 0.0:
                v = v_min
            sdd = (x1 - x0 + kap * (1.0 - 2.0 * t)) / (2.0 * h)
            r = row * P + j
            # at a segment's end, a joint that reverses there (q' zero, or of the other sign
            # than inside by rounding) moves with a vanishing velocity of the inside's sign:
            # Coulomb friction as the limit from inside the segment
            inner = r + 1 if j == 0 else (r - 1 if j == P - 1 else r)
            for k in range(n):
                if (inner != r and qs[r, k] * qs[inner, k] <= 0.0
                        and abs(qs[r, k]) <= 1e-6 * abs(qs[inner, k])):
                    qd[r, k] = qs[inner, k] * v * 1e-12
                else:
                    qd[r, k] = qs[r, k] * v
                qdd[r, k] = qss[r, k] * x + qs[r, k] * sdd


def _switch_segments(sat) -> np.ndarray:
    """Segments whose pattern of saturated bounds (``sat``, shape (m, n): +1, -1, 0 per
    actuator) differs from a neighbour's: both sides of every switch."""
    return _switch_segments_kernel(np.ascontiguousarray(sat))


@njit(cache=True)
def _switch_segments_kernel(sat):
    m, n = sat.shape
    near = np.zeros(m, np.bool_)
    for i in range(m - 1):
        for k in range(n):
            if sat[i, k] != sat[i + 1, k]:
                near[i] = True
                near[i + 1] = True
                break
    return np.nonzero(near)[0].astype(np.int64)


def _motion_forces(system, geometry, s, sd, kappa, segs, th):
    """The forces of the motion (node speeds ``sd``, ``kappa``) at the fractions ``th`` of the
    segments ``segs``, through ``system.inverse_dynamics``: shape (len(segs), len(th), n)."""
    segs = np.ascontiguousarray(segs, np.int64)
    pts = _segment_points(s, segs, th)
    q, qs, qss = geometry.at(None if geometry.exact is not None else np.repeat(segs, th.size), pts)
    q, qs, qss = np.ascontiguousarray(q), np.ascontiguousarray(qs), np.ascontiguousarray(qss)
    qd, qdd = np.empty(q.shape), np.empty(q.shape)
    _motion_rows(s, sd, kappa, segs, th, qs, qss, 1e-12 * max(float(sd.max()), 1e-300), qd, qdd)
    return _checked_inverse_dynamics(system, q, qd, qdd).reshape(segs.size, th.size, -1)


@njit(cache=True)
def _segment_points(s, segs, th):
    """The path parameters at the fractions ``th`` of the segments ``segs``, segment by segment
    (``s_i + (s_{i+1} - s_i) th``, the arithmetic of :meth:`PathGeometry.points`)."""
    out = np.empty(segs.shape[0] * th.shape[0])
    for r in range(segs.shape[0]):
        i = segs[r]
        h = s[i + 1] - s[i]
        for j in range(th.shape[0]):
            out[r * th.shape[0] + j] = s[i] + h * th[j]
    return out


def _checked_inverse_dynamics(system, q, qd, qdd) -> np.ndarray:
    """``system.inverse_dynamics`` at the rows of ``q, qd, qdd``, its shape checked (NaN and
    inf pass through silently: the certificate counts them as an infinite excess)."""
    with np.errstate(all="ignore"):
        f = np.asarray(system.inverse_dynamics(q, qd, qdd), float)
    want = q.shape if not isinstance(system, Limited) else q.shape[:-1] + (system.limits.shape[0],)
    if f.shape != want:
        raise ValueError(f"the model's inverse_dynamics returned shape {f.shape}; expected {want}.")
    return f


# --------------------------------------------------------------------------- set-up
def _speed(name, value) -> float:
    if isinstance(value, (bool, str, bytes)):
        raise ValueError(f"{name}={value!r}: pass a speed >= 0 in path units per second.")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}={value!r}: pass a speed >= 0 in path units per second.") from None
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"{name}={value!r}: pass a finite speed >= 0 in path units per second "
                         "(the motion runs forward along the path).")
    return v


def _point_terms(system: MechanicalSystem, q, qs, qss):
    """Affine terms of the forces at points of the path, each shape (P, n):

    ``f = a sdd + b sd^2 + e sd + c`` with ``a = M q'``, ``b = M q'' + quadratic part of
    h(q, q')``, ``e`` the part of ``h`` linear in ``qd`` at ``q'``, ``c = h(q, 0)`` plus the
    Coulomb term with the sign of ``q'``.  Checks what the model returns where it enters.
    """
    P, n = q.shape
    known = system.path_terms(q, qs, qss)
    if known is not None:  # a built-in model's closed form (tested against the probing below)
        return known
    M = _model_output(system.mass_matrix(q), (P, n, n), "mass_matrix")
    h0 = _model_output(system.bias_forces(q, np.zeros_like(q)), (P, n), "bias_forces")
    hp = _model_output(system.bias_forces(q, qs), (P, n), "bias_forces")
    hm = _model_output(system.bias_forces(q, -qs), (P, n), "bias_forces")
    h2 = _model_output(system.bias_forces(q, 2.0 * qs), (P, n), "bias_forces")
    quad = 0.5 * (hp + hm) - h0
    lin = 0.5 * (hp - hm)
    scale = np.abs(hp).max() + np.abs(h0).max() + np.abs(M).max() * (1.0 + np.abs(qs).max()) + 1e-300
    err = np.abs(h2 - h0 - 4.0 * quad - 2.0 * lin).max()
    if err > 1e-7 * scale:
        raise ValueError(
            "the model's velocity forces are not of the mechanical form (quadratic plus linear "
            f"in qd): h(q, 2 qd) deviates from it by {err:.3g} at scale {scale:.3g}; write the "
            "inverse dynamics as M(q) qdd + C(q, qd) qd + D qd + g(q)."
        )
    sym = M - np.swapaxes(M, -1, -2)
    if np.abs(sym).max() > 1e-9 * (np.abs(M).max() + 1e-300):
        raise ValueError("mass_matrix(q) is not symmetric; check the model (the inverse dynamics "
                         "must be affine in qdd with a symmetric positive definite mass matrix).")
    w = _extreme_eigenvalues(M)
    if not np.all(w[:, 0] > 1e-12 * np.maximum(w[:, -1], 1e-300)):
        r = int(np.argmin(w[:, 0]))
        raise ValueError(
            f"the mass matrix is not positive definite at q = {np.round(q[r], 6).tolist()} "
            f"(smallest eigenvalue {w[r, 0]:.3g}): every body needs a positive mass/inertia."
        )
    cf = _model_output(system.coulomb(q), (P, n), "coulomb")
    a = np.einsum("pij,pj->pi", M, qs)
    b = np.einsum("pij,pj->pi", M, qss) + quad
    c = h0 + cf * np.sign(qs)
    return a, b, lin, c


def _friction_from_inside(system, pts, terms, P):
    """The terms with Coulomb friction at the ends of every segment taken from inside the
    segment: where a joint's ``q'`` at a segment's end is zero or, of the other sign than at
    the next point inside, a millionth of it or less (a reversal on that node, as
    :func:`~ftsolver.systems.refine_at_reversals` places them, to rounding), ``sign(q')``
    there is the inside one's.  At the
    reversal itself the velocity is zero and friction can be anything within its magnitude;
    the limit from each side is what each segment's smooth forces need."""
    q, qs = pts[0], pts[1]
    n = qs.shape[1]
    v = qs.reshape(-1, P, n)
    sg = np.sign(v)
    inside = sg.copy()
    inside[:, 0] = sg[:, 1]
    inside[:, -1] = sg[:, -2]
    fix = np.zeros(sg.shape, bool)  # (a reversal between the end and the next point is not at the end)
    fix[:, 0] = (sg[:, 0] * sg[:, 1] <= 0) & (np.abs(v[:, 0]) <= 1e-6 * np.abs(v[:, 1]))
    fix[:, -1] = (sg[:, -1] * sg[:, -2] <= 0) & (np.abs(v[:, -1]) <= 1e-6 * np.abs(v[:, -2]))
    if not fix.any():
        return terms
    cf = np.asarray(system.coulomb(q), float).reshape(sg.shape)
    a, b, e, c = terms
    c = c.copy()  # (the actuators' columns: any rows after them, Limited's, have no friction)
    c[:, :n] += (np.where(fix, cf * (inside - sg), 0.0)).reshape(-1, n)
    return a, b, e, c


def _extreme_eigenvalues(M):
    """Smallest and largest eigenvalue of symmetric matrices (P, n, n): shape (P, 2);
    closed forms for n <= 2 (the common case, 20x faster than eigvalsh)."""
    n = M.shape[-1]
    if n == 1:
        return np.concatenate([M[:, 0], M[:, 0]], -1)
    if n == 2:
        a, b, d = M[:, 0, 0], 0.5 * (M[:, 0, 1] + M[:, 1, 0]), M[:, 1, 1]
        mid, rad = 0.5 * (a + d), np.hypot(0.5 * (a - d), b)
        return np.stack([mid - rad, mid + rad], -1)
    w = np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, -1, -2)))
    return w[:, [0, -1]]


def _model_output(value, shape, what) -> np.ndarray:
    if value is None:
        raise ValueError(f"the model's {what} returned None; it must return an array of shape {shape}.")
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        try:
            arr = np.broadcast_to(arr, shape)
        except ValueError:
            raise ValueError(f"the model's {what} returned shape {np.shape(value)}; expected "
                             f"{shape} (one row per state).") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"the model's {what} returned NaN or inf on the path; check the model's "
                         "parameters and the path (every value must be finite).")
    return arr


@njit(cache=True)
def _rows_kernel(a, b, e, c, lim, h, th, x_lin, linear, margin, scale, out):
    """:func:`_rows_segments` of every segment."""
    _rows_segments(a, b, e, c, lim, h, th, x_lin, linear, margin, scale, out, 0, a.shape[0])


# how the rows hold a force linear in the velocity, e sd = e sqrt(x) (_rows_segments' `linear`)
LIN_NONE, LIN_SECANT, LIN_RELAXED = 0, 1, 2


@njit(cache=True)
def _rows_segments(a, b, e, c, lim, h, th, x_lin, linear, margin, scale, out, i0, i1):
    """The half-spaces ``alpha x_i + beta x_{i+1} + delta kappa_i <= gamma`` of every
    segment into ``out``, shape (m, 2 J n + J - 2, 4): the bounds in fractions of each
    actuator's range, then ``x >= 0`` at the interior collocation points.  ``a .. c``: the
    force terms at the collocation points ``th`` (shape (m, J, n)).  ``margin`` (shape
    (m, n, 2), fractions of the range) tightens the high and low bounds of every segment;
    ``scale`` multiplies the coefficients of the bound rows (the rows in ``x / scale``;
    the rows ``x >= 0`` are the same in any unit).  ``x(theta) = (1-theta) x_i + theta x_{i+1}
    + kappa theta (1-theta)``, ``sdd = x'(s) / 2``.  Segments ``i0 .. i1 - 1``.

    The velocity-linear term ``e sqrt(x)`` (``linear``): ``LIN_NONE`` leaves it out;
    ``LIN_SECANT``: ``sqrt(x) ~ x / sqrt(x_lin)``, the secant through 0 and ``x_lin``, exact at
    both (at a rest point x_lin = 0 and x = 0: the term vanishes); ``LIN_RELAXED``: a
    relaxation (every motion the true bounds admit, the rows admit), for certifying that
    there is none: on a bound the term pushes towards it is left out (it is >= 0 there), on
    a bound it pushes away from it is the tangent at ``x_lin`` (sqrt is concave: the tangent
    is above it everywhere; at ``x_lin = 0`` the tangent at ``x = scale``)."""
    m, J, n = a.shape
    for i in range(i0, i1):
        for j in range(J):
            t = th[j]
            xl = max(x_lin[i, j], 0.0)
            r0 = math.sqrt(xl) if linear != LIN_NONE else 0.0
            if linear == LIN_RELAXED and r0 <= 0.0:
                r0 = math.sqrt(scale)
            for k in range(n):
                ek = e[i, j, k]
                aa = a[i, j, k] / (2.0 * h[i])
                w = lim[k, 1] - lim[k, 0]
                # (sign, bound row, the term's x coefficient and constant on this row)
                for side in range(2):
                    bx, cx = 0.0, 0.0
                    if ek != 0.0 and r0 > 0.0:
                        if linear == LIN_SECANT:
                            bx = ek / r0
                        elif linear == LIN_RELAXED and (ek < 0.0) == (side == 0):
                            bx, cx = 0.5 * ek / r0, 0.5 * ek * r0
                    bb = b[i, j, k] + bx
                    cc = c[i, j, k] + cx
                    fx = -aa + bb * (1.0 - t)
                    fy = aa + bb * t
                    fk = aa * (1.0 - 2.0 * t) + bb * t * (1.0 - t)
                    if side == 0:  # the high bound: f <= hi
                        up = j * n + k
                        out[i, up, 0] = fx / w * scale
                        out[i, up, 1] = fy / w * scale
                        out[i, up, 2] = fk / w * scale
                        out[i, up, 3] = (lim[k, 1] - cc) / w - margin[i, k, 0]
                    else:  # the low bound: f >= lo
                        dn = (J + j) * n + k
                        gamma = (cc - lim[k, 0]) / w - margin[i, k, 1]
                        if aa == 0.0 and bb >= 0.0 and gamma >= 0.0:
                            # -bb x(theta) <= gamma follows from x(theta) >= 0 (a speed's square
                            # bounded above, Limited's rows): a null row, out of the eliminations
                            out[i, dn, 0] = 0.0
                            out[i, dn, 1] = 0.0
                            out[i, dn, 2] = 0.0
                            out[i, dn, 3] = 1.0
                            continue
                        out[i, dn, 0] = -fx / w * scale
                        out[i, dn, 1] = -fy / w * scale
                        out[i, dn, 2] = -fk / w * scale
                        out[i, dn, 3] = gamma
        for j in range(1, J - 1):
            t = th[j]
            r = 2 * J * n + j - 1
            out[i, r, 0] = -(1.0 - t)
            out[i, r, 1] = -t
            out[i, r, 2] = -t * (1.0 - t)
            out[i, r, 3] = 0.0


@njit(cache=True)
def _collocation_terms(a, b, e, c, step):
    """The force terms (each shape (m, J_fine, n)) at every ``step``-th check point: those at
    the collocation points, four contiguous arrays of shape (m, J, n), in one pass."""
    m, Jf, n = a.shape
    J = (Jf - 1) // step + 1
    out = np.empty((4, m, J, n))
    for i in range(m):
        for j in range(J):
            for k in range(n):
                out[0, i, j, k] = a[i, j * step, k]
                out[1, i, j, k] = b[i, j * step, k]
                out[2, i, j, k] = e[i, j * step, k]
                out[3, i, j, k] = c[i, j * step, k]
    return out[0], out[1], out[2], out[3]


@njit(cache=True)
def _collocation_check(a, b, e, c, h, th, X, kappa, lim, margin, F, sat):
    """The motion's forces at the collocation points into ``F`` (:func:`_point_forces_kernel`),
    its saturations per segment into ``sat`` (:func:`_segment_saturation`), and the segments
    next to a switch (:func:`_switch_segments`), in one call."""
    _point_forces_kernel(a, b, e, c, h, th, X, kappa, F)
    _saturation_kernel(F, lim, margin, SATURATION_TOL, False, sat)
    return _switch_segments_kernel(sat)


@njit(cache=True)
def _motion_arrays(h, X, kappa, F, sat, qs, Jf):
    """The node arrays of a solved motion in one call: ``sd``, the floating times ``tau``
    (:func:`_reach.floating_times`), the node times ``t`` (their running sum), the forces and the
    saturations at the nodes as the motion leaves them (the last node: as it arrives; ``F`` at
    the collocation points, ``sat`` per segment) and the node velocities ``q' sd`` (``qs``: the
    geometry at the ``Jf`` check points of every segment, rows segment by segment); and the
    first segment whose time is not finite (-1: none)."""
    m, J, n = F.shape
    sd = np.empty(m + 1)
    tau = np.empty(m)
    t = np.empty(m + 1)
    forces = np.empty((m + 1, n))
    saturation = np.empty((m + 1, n), np.int8)
    qd = np.empty((m + 1, qs.shape[1]))
    stop = -1
    t[0] = 0.0
    for i in range(m + 1):
        sd[i] = math.sqrt(max(X[i], 0.0))
    _reach.floating_times(h, X, kappa, tau)
    for i in range(m):
        if stop < 0 and not math.isfinite(tau[i]):
            stop = i
        t[i + 1] = t[i] + tau[i]
        for k in range(n):
            forces[i, k] = F[i, 0, k]
            saturation[i, k] = sat[i, k]
        for k in range(qs.shape[1]):
            qd[i, k] = qs[i * Jf, k] * sd[i]
    for k in range(n):
        forces[m, k] = F[m - 1, J - 1, k]
        saturation[m, k] = sat[m - 1, k]
    for k in range(qs.shape[1]):
        qd[m, k] = qs[m * Jf - 1, k] * sd[m]
    return sd, tau, t, forces, saturation, qd, stop


@njit(cache=True)
def _speed_scale(a, b, lim, h, th):
    """``x_s``: the speed^2 over which a segment's forces change by a whole range, the
    inverse of the median of ``|alpha| + |beta|`` over the bound rows (without the
    velocity-linear terms), or 1 where no force depends on the speed."""
    m, J, n = a.shape
    vals = np.empty(m * J * n)
    c = 0
    for i in range(m):
        for j in range(J):
            t = th[j]
            for k in range(n):
                aa = a[i, j, k] / (2.0 * h[i])
                w = lim[k, 1] - lim[k, 0]
                v = abs((-aa + b[i, j, k] * (1.0 - t)) / w) + abs((aa + b[i, j, k] * t) / w)
                if v > 0.0:
                    vals[c] = v
                    c += 1
    return 1.0 / np.median(vals[:c]) if c > 0 else 1.0


@njit(cache=True)
def _whole_passes(a, b, e, c, lim, h, th, x_lin, linear, margin, x_s, rows, lo_s, hi_s, x0_s, Ks_min, Ks_max, Xs, ks):
    """Every segment's rows (:func:`_rows_segments`, the velocity-linear term as ``linear``
    says) and both whole passes over them; returns their ``(status, node)``."""
    m = a.shape[0]
    _rows_kernel(a, b, e, c, lim, h, th, x_lin, linear, margin, x_s, rows)
    Ks_min[m] = lo_s[m]
    Ks_max[m] = hi_s[m]
    st, node, _low = _reach.backward_update(rows, lo_s, hi_s, Ks_min, Ks_max, m - 1, -1)
    if st == _reach.OK:
        st, node = _reach.forward_update(rows, Ks_min, Ks_max, x0_s, Xs, ks, 0, m)
    return st, node


@njit(cache=True)
def _passes(a, b, e, c, af, bf, ef, cf, lim, h, th, fine, w_start, W, node_lo, node_hi, x0, x_s, has_linear,
            max_passes, bulge_tol, Kmin, Kmax, X, kappa, margin, rows):
    """The backward and forward passes, rerun until nothing bulges.

    ``a .. c`` (shape (m, J, n)): the force terms at the collocation points ``th``;
    ``af .. cf``: at the check points ``fine``.  Where the forces bulge past a bound between
    the collocation points (at the check points, or between them by the local polynomials
    ``w_start``, ``W``: :func:`_excess_between`) by more than ``bulge_tol`` of the range,
    that segment's bound is tightened (``margin``, in place) by twice the bulge and the
    passes rerun (the bulge is O(h^2): the time stays second-order accurate).  With ``has_linear`` (damping) the
    velocity-linear terms are linearized at the previous pass's speeds, and the bounds are
    tightened only once that has settled.  Fills ``Kmin``, ``Kmax`` (the controllable
    sets), ``X`` and ``kappa`` (the motion); returns the passes' ``(status, node)``.

    One compiled kernel, not split: the passes, the linearization and the tightening share
    their state (the margins, the rows, the previous pass's speeds), which a split would hand
    around in some 27 arguments per call; its phases are marked by comments.
    """
    m, J, n = a.shape
    x_lin = np.zeros((m, J))
    linear = LIN_NONE
    F = np.empty(af.shape)
    lo_s = node_lo / x_s
    hi_s = node_hi / x_s
    # the passes' own sets and motion, in x / x_s (Kmin .. kappa get them in x at the end)
    Ks_min = np.empty(m + 1)
    Ks_max = np.empty(m + 1)
    Xs = np.empty(m + 1)
    ks = np.empty(m)
    old_margin = margin.copy()
    full = True
    seg_lo, seg_hi = 0, m - 1
    st, node = _reach.OK, -1
    for _ in range(max_passes):
        if full:  # every segment's rows and both whole passes
            st, node = _whole_passes(a, b, e, c, lim, h, th, x_lin, linear, margin, x_s, rows,
                                     lo_s, hi_s, x0 / x_s, Ks_min, Ks_max, Xs, ks)
        else:
            # only some segments' bounds were tightened (seg_lo .. seg_hi): their rows anew,
            # and both passes rerun only as far as something changes (the same motion as
            # whole passes, to rounding: each pass stops where a node comes out as before)
            _rows_segments(a, b, e, c, lim, h, th, x_lin, linear, margin, x_s, rows, seg_lo, seg_hi + 1)
            st, node, low = _reach.backward_update(rows, lo_s, hi_s, Ks_min, Ks_max, seg_hi, seg_lo)
            if st == _reach.OK:
                start = max(min(seg_lo, low - 1), 0)
                st, node = _reach.forward_update(rows, Ks_min, Ks_max, x0 / x_s, Xs, ks, start, seg_hi + 1)
        if st != _reach.OK and has_linear:
            # the rows hold the velocity-linear forces only as linearized, and a linearization
            # may have no motion where the true bounds do (a feasible system was reported
            # infeasible where damping helped it brake): the passes again under a relaxation
            # of them (_rows_segments), whose failure proves that there is none
            st, node = _whole_passes(a, b, e, c, lim, h, th, x_lin, LIN_RELAXED, margin, x_s, rows,
                                     lo_s, hi_s, x0 / x_s, Ks_min, Ks_max, Xs, ks)
            if st == _reach.OK:  # a motion of the relaxation: linearize the true bounds there
                linear = LIN_NONE  # (so that the linearization below counts as not settled)
                full = True
        for i in range(m + 1):
            Kmin[i] = Ks_min[i] * x_s
            Kmax[i] = Ks_max[i] * x_s
        if st != _reach.OK:
            return st, node
        for i in range(m + 1):
            X[i] = Xs[i] * x_s
        for i in range(m):
            kappa[i] = ks[i] * x_s
        if has_linear:
            # settled when the linearization's force error at the new motion is below a
            # hundredth of the bulge tolerance (a tolerance on x itself never settled where
            # the passes' vertices chatter at 1e-9 of x, 5e-11 of the range in the forces)
            settled = linear == LIN_SECANT
            for i in range(m):
                for j in range(J):
                    t = th[j]
                    x = X[i] * (1.0 - t) + X[i + 1] * t + kappa[i] * t * (1.0 - t)
                    if settled:
                        xp = max(x, 0.0)
                        r0 = math.sqrt(max(x_lin[i, j], 0.0))
                        d = abs(xp / r0 - math.sqrt(xp)) if r0 > 0.0 else math.sqrt(xp)
                        for k in range(n):
                            if abs(e[i, j, k]) * d > 0.01 * bulge_tol * (lim[k, 1] - lim[k, 0]):
                                settled = False
                                break
                    x_lin[i, j] = x
            linear = LIN_SECANT
            if not settled:
                continue  # tighten only once the linearization has settled
        _point_forces_kernel(af, bf, ef, cf, h, fine, X, kappa, F)
        if not _tighten(_excess_between(F, w_start, W, lim), np.arange(m), bulge_tol, margin):
            break
        # the segments whose bounds moved; with damping the linearization moves every row
        seg_lo, seg_hi = m, -1
        for i in range(m):
            for k in range(n):
                if margin[i, k, 0] != old_margin[i, k, 0] or margin[i, k, 1] != old_margin[i, k, 1]:
                    seg_lo = min(seg_lo, i)
                    seg_hi = max(seg_hi, i)
                old_margin[i, k, 0] = margin[i, k, 0]
                old_margin[i, k, 1] = margin[i, k, 1]
        full = has_linear
    return _reach.OK, -1


@njit(cache=True)
def _tighten(exc, segs, tol, margin):
    """Where the excess ``exc`` (shape (len(segs), n, 2), :func:`_excess_between`) of segment
    ``segs[r]`` over a bound is above ``tol`` of its range, that bound's ``margin`` grows by
    twice the excess; returns whether any did."""
    any_ = False
    for r in range(exc.shape[0]):
        for k in range(exc.shape[1]):
            for side in range(2):
                if exc[r, k, side] > tol:
                    margin[segs[r], k, side] += 2.0 * exc[r, k, side]
                    any_ = True
    return any_


@njit(cache=True)
def _point_forces_kernel(a, b, e, c, h, th, X, kappa, F):
    """Forces at the points ``th`` of every segment for node speeds ``X = sd^2`` into ``F``
    (shape (m, J, n), as the terms ``a .. e``): ``f = a sdd + b x + e sqrt(x) + c`` with
    ``x(theta)`` and ``sdd = x'(s) / 2`` of the segment's quadratic."""
    m, J, n = a.shape
    for i in range(m):
        for j in range(J):
            t = th[j]
            x = X[i] * (1.0 - t) + X[i + 1] * t + kappa[i] * t * (1.0 - t)
            sdd = (X[i + 1] - X[i] + kappa[i] * (1.0 - 2.0 * t)) / (2.0 * h[i])
            r = math.sqrt(max(x, 0.0))
            for k in range(n):
                F[i, j, k] = a[i, j, k] * sdd + b[i, j, k] * x + e[i, j, k] * r + c[i, j, k]


@njit(cache=True)
def _segment_range(F, i, k):
    """Largest and smallest force of actuator ``k`` over the points of segment ``i``."""
    hi, lo = -np.inf, np.inf
    for j in range(F.shape[1]):
        hi = max(hi, F[i, j, k])
        lo = min(lo, F[i, j, k])
    return hi, lo


@njit(cache=True)
def _peak(f0, f1, f2, lo, hi):
    """Largest value of the parabola through ``f0, f1, f2`` (at -1, 0, 1) over
    ``[lo, hi]`` (inside [-1, 1]), its ends included."""
    d = f0 - 2.0 * f1 + f2
    b = 0.5 * (f2 - f0)
    best = max(f1 + lo * (b + 0.5 * d * lo), f1 + hi * (b + 0.5 * d * hi))
    if d < 0.0:
        t = -b / d
        if lo < t < hi:
            best = max(best, f1 - 0.5 * b * b / d)
    return best


@njit(cache=True)
def _excess_between(F, start, W, lim):
    """Largest excess over the high and the low bound on every segment, in fractions of the
    range: shape (m, n, 2) (<= 0 inside); at the check points and between them.  Within a
    segment the forces are
    smooth (the geometry is, and ``x`` is quadratic), but next to a bound they can curve
    fast enough for their peak to lie between two checks (a random 2R arc at 100 segments:
    5e-6 of a range, 0.1 check spacings wide, between checks at +2e-8 and below).  So each
    segment's forces are interpolated onto a grid ``W.shape[0]`` strong (the local polynomial
    through ``W.shape[1]`` consecutive checks from ``start[e]``: :func:`_between_weights`),
    and the peak of the parabola through every three consecutive grid values counts too."""
    m, J, n = F.shape
    E, w = W.shape
    step = (E - 1) // (J - 1)  # the checks are every step-th grid point
    g = np.empty(E)
    fk = np.empty(J)
    out = np.empty((m, n, 2))
    for i in range(m):
        for k in range(n):
            # in units of the range (the parabolas square their slopes: no overflow at 1e300)
            wk = lim[k, 1] - lim[k, 0]
            hi, lo = _segment_range(F, i, k)
            hi, lo = hi / wk, lo / wk
            top, bottom = lim[k, 1] / wk, lim[k, 0] / wk
            # the estimate rises above the checks' largest by at most 0.59 of their spread
            # (measured over 20000 random sets of 5 checks; the quartic's Lebesgue constant is
            # 2.2): a side whose bound is more than twice the spread away is settled by them
            reach = 2.0 * (hi - lo) + 1e-9
            up = hi + reach >= top
            down = lo - reach <= bottom
            if up or down:
                for j in range(J):  # each check in units of the range, divided once
                    fk[j] = F[i, j, k] / wk
                for e in range(E):
                    if e % step == 0:
                        g[e] = fk[e // step]
                    else:
                        f = 0.0
                        s0 = start[e]
                        for r in range(w):
                            f += W[e, r] * fk[s0 + r]
                        g[e] = f
                for e in range(E):
                    hi = max(hi, g[e])
                    lo = min(lo, g[e])
                # a parabola's peak over the middle half-intervals lies there only where the
                # middle value is a local extreme; the end intervals always count
                for e in range(1, E - 1):
                    end = e == 1 or e == E - 2
                    a0 = -1.0 if e == 1 else -0.5
                    b1 = 1.0 if e == E - 2 else 0.5
                    if up and (end or (g[e] >= g[e - 1] and g[e] >= g[e + 1])):
                        hi = max(hi, _peak(g[e - 1], g[e], g[e + 1], a0, b1))
                    if down and (end or (g[e] <= g[e - 1] and g[e] <= g[e + 1])):
                        lo = min(lo, -_peak(-g[e - 1], -g[e], -g[e + 1], a0, b1))
            out[i, k, 0] = hi - top
            out[i, k, 1] = bottom - lo
    return out


_BETWEEN = 4  # points of the interpolated grid per interval between check points
_WINDOW = 5  # check points per local polynomial (a quartic)


@functools.lru_cache(maxsize=16)
def _between_weights(P: int):
    """``(start, W)`` for :func:`_excess_between` on ``P`` equally spaced check points: the
    grid of ``_BETWEEN (P - 1) + 1`` points (the check points among them), each from the
    Lagrange polynomial through the ``min(_WINDOW, P)`` check points centred nearest it."""
    x = np.linspace(0.0, 1.0, P)
    e = np.linspace(0.0, 1.0, _BETWEEN * (P - 1) + 1)
    w = min(_WINDOW, P)
    start = np.clip(np.round(e * (P - 1) - 0.5 * (w - 1)).astype(np.int64), 0, P - w)
    W = np.empty((e.size, w))
    for r, (t, s0) in enumerate(zip(e, start)):
        nodes = x[s0:s0 + w]
        for c in range(w):
            others = np.delete(nodes, c)
            W[r, c] = np.prod((t - others) / (nodes[c] - others))
    start.setflags(write=False)  # shared by every solve (cached)
    W.setflags(write=False)
    return start, W


def _segment_saturation(F, lim, margin):
    """+1/-1 where an actuator reaches its high/low bound on a segment (at a collocation
    point, to ``SATURATION_TOL`` of its range plus the segment's tightening ``margin``,
    shape (m, n, 2)) and not the other one; 0 where it reaches neither, or both (a
    bang-bang switch inside the segment): shape (m, n)."""
    sat = np.empty(F.shape[::2], np.int8)
    _saturation_kernel(F, np.ascontiguousarray(lim), margin, SATURATION_TOL, False, sat)
    return sat


def _staying(F, lim):
    """+1/-1 where an actuator stays within ``HOLD_TOL`` of its high/low bound at every
    collocation point of a segment, else 0: shape (m, n).  The switching points are
    changes of this pattern."""
    sat = np.empty(F.shape[::2], np.int8)
    _saturation_kernel(F, np.ascontiguousarray(lim), np.zeros((1, 1, 2)), HOLD_TOL, True, sat)
    return sat


@njit(cache=True)
def _saturation_kernel(F, lim, margin, tol, whole, sat):
    """:func:`_segment_saturation` (``whole=False``: the bound reached at some point, and
    not the other) and :func:`_staying` (``whole=True``: the bound held at every point)."""
    m, J, n = F.shape
    for i in range(m):
        for k in range(n):
            hi, lo = _segment_range(F, i, k)
            w = lim[k, 1] - lim[k, 0]
            if whole:
                up = lo >= lim[k, 1] - tol * w
                down = hi <= lim[k, 0] + tol * w
                sat[i, k] = 1 if up else (-1 if down else 0)
            else:
                up = hi >= lim[k, 1] - (tol + margin[i, k, 0]) * w
                down = lo <= lim[k, 0] + (tol + margin[i, k, 1]) * w
                sat[i, k] = 1 if up and not down else (-1 if down and not up else 0)


@njit(cache=True)
def _impulse(F, X, kappa, h, th, j0, j1, k):
    """Time integral of actuator k's force over segments ``j0 .. j1 - 1`` (trapezoid in
    time through the collocation points of each)."""
    total = 0.0
    for j in range(j0, j1):
        t_prev, f_prev = 0.0, F[j, 0, k]
        for c in range(1, th.shape[0]):
            p = th[c]
            tc = _reach.segment_time(p * h[j], X[j], X[j] + p * (X[j + 1] - X[j]) + kappa[j] * p * (1 - p),
                                     kappa[j] * p * p)
            total += 0.5 * (f_prev + F[j, c, k]) * (tc - t_prev)
            t_prev, f_prev = tc, F[j, c, k]
    return total


@njit(cache=True)
def _pattern_rows(sat):
    """The segments :func:`_switches` visits, in order: where some actuator holds a bound and
    that pattern differs from the last segment that held one, and that last segment (where
    the previous pattern was last seen)."""
    m, n = sat.shape
    out = np.empty(2 * m, np.int64)
    k, prev = 0, -1
    for i in range(m):
        held = False
        for j in range(n):
            if sat[i, j] != 0:
                held = True
                break
        if not held:
            continue
        change = prev < 0
        if not change:
            for j in range(n):
                if sat[i, j] != sat[prev, j]:
                    change = True
                    break
        if change:
            if prev >= 0 and (k == 0 or out[k - 1] != prev):
                out[k] = prev
                k += 1
            out[k] = i
            k += 1
        prev = i
    return out[:k]


def _switch_points(t, F, X, kappa, h, th, lim) -> tuple[SwitchPoint, ...]:
    """:attr:`Result.switches` of the motion (node times ``t``, forces ``F`` at the collocation
    points ``th``, ``X``, ``kappa``, segment lengths ``h``)."""
    return _switches(t, F, _staying(F, lim), lim, lambda j0, j1, k: _impulse(F, X, kappa, h, th, j0, j1, k))


def _switches(t, F, sat, lim, impulse) -> tuple[SwitchPoint, ...]:
    """Where the set of (actuator, bound) saturations changes from segment to segment.

    A change of bound of one actuator through transition segments (where it is on
    neither bound, or on both) is placed where the bang-bang force carries the same
    impulse as the motion's force over them (``impulse(j0, j1, k)``: over segments j0 .. j1 - 1).
    """
    out = []
    m, n = sat.shape
    last, i_last = None, -1
    for i in _pattern_rows(np.ascontiguousarray(sat)).tolist():
        now = {(k, int(sat[i, k])) for k in range(n) if sat[i, k] != 0}
        if last is not None and now != last:
            for k, bnd in sorted(now - last):
                time = float(t[i])
                if (k, -bnd) in last and i > i_last + 1:
                    f_after = float(lim[k, 1] if bnd > 0 else lim[k, 0])
                    f_before = float(lim[k, 0] if bnd > 0 else lim[k, 1])
                    ta, tb = float(t[i_last + 1]), float(t[i])
                    imp = impulse(i_last + 1, i, k)
                    ts = (imp - f_after * tb + f_before * ta) / (f_before - f_after)
                    time = min(max(ts, ta), tb)
                out.append(SwitchPoint(float(time), int(i), int(k), "high" if bnd > 0 else "low"))
        last, i_last = now, i
    out.sort(key=lambda sw: (sw.time, sw.node))
    return tuple(out)


def _static_reason(terms, lim, path, th) -> str:
    """Where the static forces alone (at rest: gravity, springs) are outside the bounds,
    the first such place in words; '' if nowhere."""
    c = terms[3]  # the force at zero speed and acceleration, shape (m J, n)
    over = np.maximum(c - lim[:, 1], lim[:, 0] - c)
    if not np.any(over > 0):
        return ""
    r, k = np.unravel_index(int(np.argmax(over > 0)), over.shape)
    i, j = divmod(r, len(th))
    s = path.s[i] + th[j] * (path.s[i + 1] - path.s[i])
    return (f"; at s = {s:.6g} holding the system at rest alone needs actuator {k} = {c[r, k]:.6g}, "
            f"outside [{lim[k, 0]:.6g}, {lim[k, 1]:.6g}]")


def _failed(status, message, path, system, geometry, stencil, lim, start_speeds=None, node_index=None) -> Result:
    N, n = path.nodes.shape[0], lim.shape[0]
    nan = np.full(N, np.nan)
    return Result(math.inf, nan, nan[:-1], path.s, nan, nan[:-1], path.nodes, np.full((N, n), np.nan),
                  np.full((N, n), np.nan), np.zeros((N, n), np.int8), (), False, int(status),
                  message, lim, stencil, None, path, system, geometry, start_speeds, node_index)


_MAX_COLLOCATION = 64  # points per segment: the passes' elimination grows with the square


def _still_at_a_rest_end(qs, v0: float, v1: float) -> bool:
    """Does the path's tangent ``q'`` vanish (to 1e-9 of its largest) at an end where the
    motion rests?  ``qs``: ``q'`` at the check points, the first and the last at the ends."""
    scale = float(np.abs(qs).max())
    if not scale > 0.0:
        return False
    small = 1e-9 * scale
    return bool((v0 == 0.0 and np.abs(qs[0]).max() <= small) or (v1 == 0.0 and np.abs(qs[-1]).max() <= small))


def _undeclared_reversal(path: Path) -> int | None:
    """The first interior node, not declared a rest, at which every coordinate of the path
    reverses direction (or stands still while the others reverse): there ``dq/ds`` is zero
    and the motion must stop, a rest the method must be told of.  None if there is none."""
    d = np.diff(path.nodes, axis=0)
    prod = np.sign(d[:-1]) * np.sign(d[1:])  # signs alone: no overflow for huge coordinates
    turns = np.nonzero(np.all(prod <= 0.0, axis=1) & np.any(prod < 0.0, axis=1))[0] + 1
    rest = set(path.rest)
    for i in turns:
        if int(i) not in rest:
            return int(i)
    return None


def solve(
    system: MechanicalSystem,
    path: Path | np.ndarray | None = None,
    segments: int | None = None,
    stencil: str = "segment",
    *,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    collocation: int = 3,
    halve_bulges: bool = True,
    velocity_limits="system",
    acceleration_limits=None,
    tool_speed: tuple | None = None,
) -> Result:
    """Minimum-time motion of ``system`` along ``path``, rest to rest by default.

    :param system: a :class:`~ftsolver.systems.MechanicalSystem`.
    :param path: a :class:`~ftsolver.systems.Path`, an array of nodes of shape (s+2, n)
        or (s+2,), or None for the system's default path with ``segments`` intervals.
    :param segments: number of intervals ``s + 1`` of the default path (200 if None);
        with a path given it must be None or agree with the path.
    :param stencil: ``"segment"`` (default) or ``"chapter"`` (eq. 14.76-14.77 as printed).
    :param start_speed: path speed at the first node [units of ``path.s`` per second].
    :param end_speed: path speed at the last node (0 = rest).
    :param collocation: points per segment (both ends included) where the bounds are imposed.
    :param halve_bulges: halve the segments where the forces bulge past a bound between the
        collocation points by more than :data:`BULGE_REFINE` of its range, and solve again
        (the given nodes are kept: ``Result.node_index``); False: the nodes as given (a
        coarse solve that must stay what it was, as the environments' time bound).
    :param velocity_limits: ``|qd_k| <= velocity_limits[k]`` (one bound per joint, or one for
        all; inf: none for that joint); ``"system"`` (default): the system's own
        ``velocity_limits`` (a URDF robot's, from its ``velocity`` attributes; other systems
        have none); None: no velocity bound.
    :param acceleration_limits: ``|qdd_k| <= acceleration_limits[k]`` likewise (default none).
    :param tool_speed: ``(frame, v_max)``: the speed of a URDF robot's frame (its origin) at
        most ``v_max`` [m/s].
        These bounds are rows beside the actuators' forces (:mod:`ftsolver.limits`): exact in
        the passes, certified by :meth:`Result.verify`; the Result's ``forces``,
        ``saturation`` and ``limits`` then hold them after the actuators' columns
        (``Result.row_names``).
    :returns: a :class:`Result`; ``success=False`` with the reason if no admissible
        motion exists (or it could not be certified).
    :raises ValueError: for input that makes no sense (see the message).
    """
    if not isinstance(halve_bulges, (bool, np.bool_)):
        raise ValueError(f"halve_bulges={halve_bulges!r}: pass True or False.")
    if isinstance(system, MechanicalSystem):
        system = limited(system, velocity_limits, acceleration_limits, tool_speed)
        if isinstance(system, Limited) and stencil == "chapter":
            raise ValueError("the chapter stencil bounds the actuators' forces only; use stencil='segment' for "
                             "velocity, acceleration or tool-speed limits.")
    res = _solve(system, path, segments, stencil, start_speed, end_speed, collocation, True, bool(halve_bulges))
    if not res.success and path is not None:
        p = path if isinstance(path, Path) else Path.from_nodes(path)  # the nodes as the user gave them
        turn = _undeclared_reversal(p)
        if turn is not None:  # the likelier reason than what the passes saw
            res = _replace(res, message=(
                f"the path turns back at node {turn} (s = {p.s[turn]:.6g}, q = {np.round(p.nodes[turn], 6).tolist()}) "
                "without a declared rest: every coordinate reverses there, so the motion stops there, and no "
                "admissible motion through that turn was found between the nodes; declare the rest, "
                f"Path(nodes, s, rest=({turn},)) (for the mass: SlidingMass.waypoint_path with the turning point as "
                f"a waypoint). The passes reported: {res.message}"))
    return res


def _solve(system, path, segments, stencil, start_speed, end_speed, collocation, confirm_bound,
           halve_bulges=True) -> Result:
    """:func:`solve`; ``confirm_bound``: a start too fast or too slow reports a bound that a
    solve from it certifies (:func:`_confirmed_start_bound`, whose own solves do not);
    ``halve_bulges``: halve the segments of large bulges (:data:`BULGE_REFINE`).  Where a solve
    on halved segments fails, the one without them is returned: the halving never turns a
    result into a failure.

    The steps: the problem checked (:func:`_checked_problem`), the path given nodes where its
    geometry or its forces need them (:func:`_prepared_grid`), the motion found by the
    chapter's stencil or by the exact passes (:func:`_chapter_motion`,
    :func:`_segment_motion`), then certified (:func:`_certified`)."""
    stencil, path, v0, v1 = _checked_problem(system, path, segments, stencil, start_speed, end_speed, collocation)
    grid = _prepared_grid(system, path, stencil, v0, v1, collocation)
    unhalved = functools.partial(_solve, system, path, None, stencil, start_speed, end_speed, collocation,
                                 confirm_bound, False)
    if stencil == "chapter":
        motion = _chapter_motion(grid, v0, v1)
    else:
        motion = _segment_motion(grid, stencil, v0, v1, halve_bulges, confirm_bound, path, unhalved)
    if isinstance(motion, Result):
        return motion
    return _certified(grid, motion, stencil, unhalved)


def _checked_problem(system, path, segments, stencil, start_speed, end_speed, collocation):
    """``(stencil, path, v0, v1)`` of a problem whose every argument has been checked (a
    ``ValueError`` naming the value and the fix otherwise): the stencil's current name, the
    path as a :class:`Path` (the system's default path if None), the end speeds."""
    if stencil == "consistent":
        warnings.warn('stencil="consistent" is now "segment" (exact reachability); the name '
                      "will be removed in a later release", DeprecationWarning, stacklevel=4)
        stencil = "segment"
    if stencil not in STENCILS:
        raise ValueError(f"stencil={stencil!r}: choose one of {list(STENCILS)}.")
    if not isinstance(system, MechanicalSystem):
        raise ValueError(f"system={system!r} is not an ftsolver MechanicalSystem; build one from "
                         "ftsolver.systems (e.g. InverseDynamicsSystem(fn, limits)).")
    if path is None:
        # the chapter's examples are on uniform grids
        try:
            path = system.default_path(_check_segments(200 if segments is None else segments),
                                       grid="uniform" if stencil == "chapter" else "graded")
        except NotImplementedError:
            raise ValueError(f"{type(system).__name__} has no default path: pass path=...") from None
    else:
        if not isinstance(path, Path):
            path = Path.from_nodes(path)
        if path.segments > MAX_SEGMENTS:
            raise ValueError(f"the path has {path.segments} segments, more than {MAX_SEGMENTS:,} (a solve takes "
                             "about 1 kB of memory per segment); pass fewer nodes: the time converges at second "
                             "order, 10^4 segments give it to about 1e-7, 10^5 to 1e-8.")
        if segments is not None and _check_segments(segments) != path.segments:
            raise ValueError(f"segments={segments} disagrees with the path, which has "
                             f"{path.segments}; pass one or the other.")
    v0 = _speed("start_speed", start_speed)
    v1 = _speed("end_speed", end_speed)
    if isinstance(collocation, bool) or not isinstance(collocation, (int, np.integer)) or collocation < 2:
        raise ValueError(f"collocation={collocation!r}: need an integer >= 2 (both segment ends).")
    if collocation > _MAX_COLLOCATION:
        raise ValueError(f"collocation={collocation}: at most {_MAX_COLLOCATION} points per segment (the exact "
                         "passes grow with its square: 1000 takes minutes); for a finer motion pass a path "
                         "with more segments.")
    if path.nodes.shape[1] != system.n_dof:
        raise ValueError(
            f"path has {path.nodes.shape[1]} coordinates per node but the system has {system.n_dof}."
        )
    if path.rest and (v0 > 0 and 0 in path.rest):
        raise ValueError("start_speed > 0 with a rest at node 0 contradict each other.")
    return stencil, path, v0, v1


class _Grid:
    """The path as a solve refines it, with the dynamics terms at its check points.

    The bounds are imposed at ``collocation`` points per segment (``th``); the forces are also
    checked on a grid :data:`_REFINE` times finer (``fine``, where the certificate is checked
    too).  ``node_index``: where the given path's nodes are among the refined path's (None
    while no node has been added)."""

    def __init__(self, system, path, geometry, collocation):
        self.system, self.path, self.geometry = system, path, geometry
        self.lim = np.asarray(system.limits, float)
        self.collocation = collocation
        self.fine = _unit_grid(_REFINE * (collocation - 1) + 1)
        self.th = np.ascontiguousarray(self.fine[::_REFINE])  # (a strided view makes the compiled passes 5x slower)
        self.node_index = None
        self.friction = np.zeros(0, np.int64)
        self.evaluate()

    def evaluate(self):
        """The path's points and dynamics terms at the check points, for the path as it stands."""
        self.pts = self.geometry.points(self.fine)
        self.terms_fine = _point_terms(self.system, *self.pts)

    def add(self, refined):
        """Take the path and geometry of a refinement (``(path, geometry, index)``, as
        :func:`with_nodes` returns), keeping track of where the given nodes went."""
        self.path, self.geometry, idx = refined
        self.node_index = idx if self.node_index is None else idx[self.node_index]

    def collocation_terms(self):
        """``(h, TF, T, terms)``: the segments' lengths, the terms at the check points ((m,
        len(fine), n) each), at the collocation points ((m, J, n)) and the same flattened to
        (m J, n); friction's terms taken from inside each segment first."""
        if self.friction.size:
            self.terms_fine = _friction_from_inside(self.system, self.pts, self.terms_fine, len(self.fine))
        m = self.path.segments
        h = self.path.s[1:] - self.path.s[:-1]
        TF = tuple(np.ascontiguousarray(t.reshape(m, len(self.fine), -1)) for t in self.terms_fine)
        T = _collocation_terms(*TF, _REFINE)
        return h, TF, T, tuple(t.reshape(m * self.collocation, -1) for t in T)

    def failed(self, status, message, stencil, start_speeds=None, node_index=None) -> Result:
        return _failed(status, message, self.path, self.system, self.geometry, stencil, self.lim, start_speeds,
                       node_index)


def _prepared_grid(system, path, stencil, v0, v1, collocation) -> _Grid:
    """The path with the nodes its geometry and its forces need before any solve: at the
    geometry's declared breaks (a spline's knots, for the forces are certified as smooth
    between nodes), graded next to a rest where the joints stand still or the forces are linear
    in the velocity (:func:`refine_near_rest`), at the reversals of joints with Coulomb
    friction (:func:`refine_at_reversals`).  Refuses a geometry that is not smooth inside a
    segment where the solver was not told of it."""
    geometry = PathGeometry(path, end_speed=v1)
    grid = _Grid(system, path, geometry, collocation)
    L_path = float(path.s[-1] - path.s[0])
    off_nodes = [b for b in path.breaks if np.min(np.abs(path.s - b)) > 1e-12 * L_path]
    if off_nodes:
        if stencil == "chapter":
            raise ValueError(f"breaks {off_nodes} lie inside segments, and the chapter stencil keeps its nodes: "
                             "put nodes at them, or use stencil='segment'.")
        grid.add(with_nodes(path, geometry, np.array(off_nodes)))
        grid.evaluate()
    if stencil != "chapter":
        kink = undeclared_break(grid.path)
        if kink is not None:
            raise ValueError(
                f"the path's geometry is not smooth inside segment {kink[0]} (near s = {kink[1]:.6g}): its q'' has a "
                "kink or a jump there, which the certificate cannot see between its check points (a bound could "
                "be exceeded there unseen); declare where the geometry is not smooth, Path(nodes, s, geometry=..., "
                "breaks=[...]) (Path.from_spline does it for a scipy spline), and solve puts nodes there.")
    # the joints with Coulomb friction (none where the model keeps the base class's zero)
    if type(system).coulomb is not MechanicalSystem.coulomb:
        grid.friction = np.nonzero(np.any(np.asarray(system.coulomb(grid.pts[0]), float) != 0.0, axis=0))[0]
    if stencil == "chapter":
        return grid
    refined = None
    if grid.terms_fine[2].any() or _still_at_a_rest_end(grid.pts[1], v0, v1):
        # forces linear in the velocity (damping), or a path whose joints stand still at a
        # rest end (q' = 0 there: a clamped spline's): next to that rest the nodes must be
        # graded for second-order accuracy (see refine_near_rest); a path that is not gets
        # nodes added.  A clamped 2R spline at 200 segments: 2.4e-3 slow on equal nodes,
        # 1.6e-4 graded (first order against second, tests/solver/test_robot_paths.py)
        refined = refine_near_rest(grid.path, grid.geometry, start_rest=v0 == 0.0, end_rest=v1 == 0.0)
        if refined is not None:
            grid.add(refined)
    # Coulomb friction jumps where a joint reverses: a node there (refine_at_reversals)
    at_reversals = (refine_at_reversals(grid.path, grid.geometry, grid.friction, grid.fine,
                                        None if refined else grid.pts[1])
                    if grid.friction.size else None)
    if at_reversals is not None:
        grid.add(at_reversals)
    if refined is not None or at_reversals is not None:
        grid.evaluate()
    return grid


@dataclass
class _Motion:
    """A motion found on a grid, before its certificate: the collocation terms it was found on
    (``_Grid.collocation_terms``), the squared speeds ``X`` at the nodes and the path
    accelerations ``kappa`` of the segments, the bounds' tightenings ``margin``, the
    collocation forces ``F`` with their saturation and the switches' dense check where the
    passes already computed them (else None), and the message of success."""

    h: np.ndarray
    T: tuple
    X: np.ndarray
    kappa: np.ndarray
    margin: np.ndarray
    message: str
    F: np.ndarray | None = None
    seg_sat: np.ndarray | None = None
    switch_forces: tuple | None = None
    added: int = 0


def _chapter_motion(grid: _Grid, v0, v1):
    """The chapter's printed floating-time stencil (eq. 14.76-14.77), in the same motion
    representation as the passes': constant path acceleration over each segment.  A failed
    :class:`Result` if the stencil fails."""
    h, _, T, _ = grid.collocation_terms()
    if v0 or v1:
        raise ValueError("the chapter stencil is rest to rest only; use stencil='segment' "
                         "for a moving start or end.")
    path, m = grid.path, grid.path.segments
    st, msg, tau = chapter_floating_times(grid.system, path.nodes, [0, *sorted(path.rest), m])
    if st:
        return grid.failed(20 + st, msg, "chapter")
    sd = np.zeros(m + 1)
    for i in range(m):
        sd[i + 1] = max(2.0 * h[i] / tau[i] - sd[i], 0.0)
    return _Motion(h, T, sd**2, np.zeros(m), np.zeros((m, grid.lim.shape[0], 2)),
                   "chapter stencil (eq. 14.76-14.77)")


def _segment_motion(grid: _Grid, stencil, v0, v1, halve_bulges, confirm_bound, given_path, unhalved):
    """The exact passes (:func:`_tightened_passes`) and, where a bound bulged between the
    collocation points by more than the tightening is meant for (:func:`_under_resolved`),
    those segments halved and solved again.  A failed :class:`Result` where the passes fail:
    the solve without halving if there was any, else the reason, with the start's speed bounds
    when the start is too fast or too slow."""
    refine_round = added = 0  # nodes added where a bound bulged far between the collocation points
    seg_prev = seg_strikes = None  # per segment: the margin of the segment it was halved from, strikes
    while True:
        h, TF, T, terms = grid.collocation_terms()
        st, node, X, kappa, margin, Kmin, Kmax, F, seg_sat, switch_forces = _tightened_passes(grid, h, TF, T, v0, v1)
        under = (_under_resolved(margin, grid.path.s, refine_round, seg_prev, seg_strikes)
                 if halve_bulges and st == _reach.OK else None)
        if under is None:
            break
        under, seg_prev, seg_strikes = under
        grid.add(with_nodes(grid.path, grid.geometry, under))
        grid.evaluate()
        refine_round += 1
        added += under.size
    if st != _reach.OK and added:
        return unhalved()
    if st != _reach.OK:
        path = grid.path
        vmin, vmax = math.sqrt(max(Kmin[0], 0.0)), math.sqrt(max(Kmax[0], 0.0))
        start = st in (_reach.FAIL_START_FAST, _reach.FAIL_START_SLOW)
        if start and confirm_bound:
            # The start's bound as the failing passes found it is the untightened one (no
            # motion, nothing to check between the collocation points): on random arms up to
            # 1e-4 above what a certified motion allows, so a solve from it failed in turn.
            # The bound reported is one that a solve from it certifies
            vmin, vmax = _confirmed_start_bound(st, vmin, vmax, grid.system, given_path, stencil, v1,
                                                grid.collocation, halve_bulges=halve_bulges)
        msg = _MESSAGES[st].format(node=node, s=path.s[max(node, 0)], v0=v0, vmax=vmax, vmin=vmin)
        return grid.failed(st, msg + _static_reason(terms, grid.lim, path, grid.th), stencil,
                           (vmin, vmax) if start else None, grid.node_index)
    message = "optimal: an actuator on a bound everywhere except at switches"
    if added:
        message += (f" ({added} nodes added where a bound bulged by more than {BULGE_REFINE:g} of its "
                    "range between the collocation points)")
    return _Motion(h, T, X, kappa, margin, message, F, seg_sat, switch_forces, added)


def _tightened_passes(grid: _Grid, h, TF, T, v0, v1):
    """The exact passes on the grid as it stands, with the bounds tightened where the forces
    bulge past them between the collocation points: that segment's bound is tightened by twice
    the bulge and the passes rerun (the bulge is O(h^2): the time stays second-order accurate).
    Next to a switch the forces can bend sharply between the check points (a bump of 2.9e-6 of
    the range inside the first eighth of a segment of a random RRR line): those segments are
    checked :data:`SWITCH_DENSITY` times as densely, as the certificate does, and tightened
    there in the same way.

    Returns ``(status, node, X, kappa, margin, Kmin, Kmax, F, seg_sat, switch_forces)``; the
    last three are those of the final motion's check where the loop ended on one, else None."""
    path, lim, th, fine = grid.path, grid.lim, grid.th, grid.fine
    m = path.segments
    node_lo = np.zeros(m + 1)
    node_hi = np.full(m + 1, np.inf)
    for r in path.rest:
        node_hi[r] = 0.0
    node_lo[m] = node_hi[m] = v1 * v1
    Kmin = np.empty(m + 1)
    Kmax = np.empty(m + 1)
    X = np.empty(m + 1)
    kappa = np.empty(m)
    margin = np.zeros((m, lim.shape[0], 2))
    J = len(th)
    lim_c = np.ascontiguousarray(lim)
    # the passes run on x / x_s, x_s the speed^2 over which a segment's forces change by
    # a whole range: their tolerances are then relative at any scale
    x_s = float(_speed_scale(T[0], T[1], lim_c, h, th))
    if not (math.isfinite(x_s) and x_s > 0.0):  # e.g. a mass of 1e308 kg: M q' overflows
        raise ValueError(f"the path's dynamics terms leave double precision (their speed scale is {x_s!r}): "
                         "express the problem in units in which masses, forces, lengths and limits lie "
                         "within about 1e-100 to 1e100.")
    rows = np.empty((m, 2 * J * lim.shape[0] + J - 2, 4))
    between = _between_weights(len(fine))

    def passes():  # with the margins as they stand; fills Kmin, Kmax, X and kappa
        return _passes(*T, *TF, lim_c, h, th, fine, *between, node_lo, node_hi, v0 * v0, x_s, bool(T[2].any()),
                       _MAX_PASSES, 0.1 * VERIFY_TOL, Kmin, Kmax, X, kappa, margin, rows)

    st, node = passes()
    F = seg_sat = switch_forces = None
    th_d = _unit_grid(SWITCH_DENSITY * (len(fine) - 1) + 1)
    for _ in range(_MAX_PASSES):
        if st != _reach.OK:
            break
        F, seg_sat = np.empty(T[0].shape), np.empty((m, lim.shape[0]), np.int8)
        segs = _collocation_check(*T, h, th, X, kappa, lim_c, margin, F, seg_sat)
        fd = None
        if not segs.size:
            break
        fd = _motion_forces(grid.system, grid.geometry, path.s, np.sqrt(np.maximum(X, 0.0)), kappa, segs, th_d)
        # (len(segs), n, 2), tightened as the passes tighten their bulges
        fd = np.ascontiguousarray(fd)
        if not _tighten(_excess_between(fd, *_between_weights(fd.shape[1]), lim_c), segs, 0.1 * VERIFY_TOL,
                        margin):
            break
        F = None  # the motion changes: checked again
        st, node = passes()
    if F is not None:  # the loop ended on a check of the final motion: the certificate reuses it
        switch_forces = (segs, fd)
    else:
        seg_sat = None
    return st, node, X, kappa, margin, Kmin, Kmax, F, seg_sat, switch_forces


def _certified(grid: _Grid, motion: _Motion, stencil, unhalved) -> Result:
    """The motion's :class:`Result` with its certificate (:meth:`Result.verify`); a failed one
    where the motion stops on a segment or the certificate fails (the solve without halving,
    if any nodes were added)."""
    path, lim, h, T = grid.path, grid.lim, motion.h, motion.T
    F, seg_sat = motion.F, motion.seg_sat
    if F is None:
        F = np.empty(T[0].shape)
        _point_forces_kernel(*T, h, grid.th, motion.X, motion.kappa, F)
        seg_sat = _segment_saturation(F, lim, motion.margin)
    sd, tau, t, forces, saturation, qd, stop = _motion_arrays(h, motion.X, motion.kappa, F, seg_sat,
                                                              grid.geometry.points(grid.fine)[1], len(grid.fine))
    if stop >= 0:
        if motion.added:
            return unhalved()
        return grid.failed(_reach.FAIL_EMPTY, f"the motion stops on segment {stop} (s = {path.s[stop]:.6g}): "
                           "no admissible speed moves it there", stencil, node_index=grid.node_index)
    switches = functools.partial(_switch_points, t, F, motion.X, motion.kappa, h, grid.th, lim)  # on first use
    res = Result(float(t[-1]), t, tau, path.s, sd, motion.kappa, path.nodes, qd, forces, saturation, switches,
                 True, 0, motion.message, lim, stencil, None, path, grid.system, grid.geometry, None, grid.node_index)
    ver = res.verify(len(grid.fine), _switch_forces=motion.switch_forces)
    if not ver.passed:
        if motion.added:
            return unhalved()
        msg = ("the chapter's printed stencil under-estimates the acceleration (docs/method.md, 'The printed "
               "equations'): "
               if stencil == "chapter" else "certificate failed: ")
        return _replace(res, success=False, status=10, message=msg + ver.describe(), verification=ver)
    # the Result is this function's own so far: fill in its certificate in place
    # (dataclasses.replace would copy every field for 8 us)
    object.__setattr__(res, "verification", ver)
    object.__setattr__(res, "message", f"{motion.message}; {ver.describe()}")
    return res


def _under_resolved(margin, s, rounds, prev=None, strikes=None):
    """Where to halve: the segments whose bound the passes tightened by more than
    :data:`BULGE_REFINE` of its range (``margin``, shape (m, n, 2)).

    A segment halved from one of margin ``M`` whose own margin is not below ``M / 2`` gets a
    strike (``prev``, ``strikes``: per segment, that margin and the strikes so far; None before
    the first round); one with two strikes is not halved again: next to a zero-inertia point at
    a node the bulge does not shrink with the segment (the force's hold on the path
    acceleration shrinks with the distance to it).  Returns ``(midpoints, prev, strikes)`` with
    the last two for the segments after the halving, or None if nothing is to be halved or
    ``rounds`` reached ``_MAX_BULGE_ROUNDS``."""
    if rounds >= _MAX_BULGE_ROUNDS or not margin.max() > BULGE_REFINE:  # (the common case: one reduction)
        return None
    peak = margin.max(axis=(1, 2))
    m = peak.size
    prev = np.full(m, np.inf) if prev is None else prev
    strikes = np.zeros(m, np.int64) if strikes is None else strikes.copy()
    big = peak > BULGE_REFINE
    strikes[big & (peak >= 0.5 * prev)] += 1
    halve = big & (strikes < 2)
    if not halve.any():
        return None
    counts = np.where(halve, 2, 1)
    new_prev = np.repeat(np.where(halve, peak, prev), counts)
    segs = np.nonzero(halve)[0]
    return 0.5 * (s[segs] + s[segs + 1]), new_prev, np.repeat(strikes, counts)


def _confirmed_start_bound(status, vmin, vmax, system, path, stencil, end_speed, collocation, tries=8,
                           halve_bulges=True):
    """``(vmin, vmax)`` of a start too fast (``status`` FAIL_START_FAST) or too slow, the
    violated one replaced by a speed from which :func:`solve` succeeds: each try solves from
    the bound the last one reported, until one succeeds (within ``tries``; else the last bound,
    as good as the passes know it)."""
    fast = status == _reach.FAIL_START_FAST
    for _ in range(tries):
        b = vmax if fast else vmin
        r = _solve(system, path, None, stencil, b, end_speed, collocation, False, halve_bulges)
        if r.success:
            break
        if r.status != status or r.start_speeds is None:
            break
        vmin, vmax = (vmin, r.start_speeds[1]) if fast else (r.start_speeds[0], vmax)
    return vmin, vmax


def _replace(res: Result, **kw) -> Result:
    from dataclasses import replace

    return replace(res, **kw)
