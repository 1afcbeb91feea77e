"""The floating-time method (Algorithms 14.1-14.2, generalized): ``solve(system, path)``.

Problem: a system (:mod:`ftsolver.systems`) and a path of nodes ``q_0 .. q_{s+1}``,
rest at both ends.  Unknowns: the floating times ``tau_0 .. tau_s``.  At every node
the discrete equations of motion give the actuator forces from ``(tau_{i-1}, tau_i)``
(ghost nodes ``q_{-1} = q_1``, ``q_{s+2} = q_s``, ``tau_{-1} = tau_0``,
``tau_{s+1} = tau_s``, eq. 14.78-14.79).

Method (see :mod:`ftsolver._kernel`):

1. backward sweep from the end: for every segment the largest rate ``1/tau`` from
   which the rest of the path can still be run and the end reached at rest (the
   chapter's backward pass, run over the whole path: the "velocities that can still
   be brought to rest" of ERRATA.md, which also caps the speed where the forward
   pass would run into the maximum-velocity limit);
2. forward sweep from the start: at every node the smallest floating time that keeps
   every actuator within its bounds (one of them then sits on a bound), capped by
   step 1.  Where the cap takes over the forward and backward passes meet: a
   switching point.

Result: :class:`Result`, with the motion, the forces at every node, which actuator is
saturated on which bound, the switching points, and evaluation at any time.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from . import _kernel
from .systems import MechanicalSystem, Path, _check_segments

log = logging.getLogger(__name__)

__all__ = ["solve", "Result", "SwitchPoint", "STENCILS", "node_rates"]

STENCILS = {"consistent": 0, "chapter": 1}
"""Available stencils: ``"consistent"`` (default; exact for motion quadratic in time)
and ``"chapter"`` (eq. 14.76-14.77 as printed; kept to reproduce the chapter)."""

SATURATION_TOL = 1e-7
"""Relative distance to a bound (of ``high - low``) under which a force counts as saturated."""

_MESSAGES = {
    _kernel.OK: "optimal: every node has at least one actuator on a bound except at switches",
    _kernel.FAIL_END: "the end cannot be held at rest: the forces needed to stop at node {node} "
                      "are outside the limits even at vanishing speed",
    _kernel.FAIL_BACKWARD: "no speed at node {node} can still be brought to rest at the end "
                           "within the limits (static forces exceed them?)",
    _kernel.FAIL_START: "the motion cannot start: at node 0 no acceleration is admissible "
                        "(static forces exceed the limits?)",
    _kernel.FAIL_FORWARD: "forward sweep found no admissible floating time at node {node}",
    _kernel.FAIL_CHECK: "the final rest node is violated after the forward sweep",
}


@dataclass(frozen=True)
class SwitchPoint:
    """A change of the saturated actuator or of its bound.

    :param time: estimated switching time [s] (for a change of bound of one actuator,
        placed so that the piecewise-constant bang-bang force has the same impulse as
        the unsaturated meeting node over its cell).
    :param node: index of the node where the saturation pattern changes.
    :param actuator: actuator that becomes saturated there.
    :param bound: ``"high"`` or ``"low"``: the bound it becomes saturated on.
    """

    time: float
    node: int
    actuator: int
    bound: Literal["high", "low"]


@dataclass(frozen=True)
class Result:
    """Time-optimal motion along a path.  Shapes: ``N = s + 2`` nodes, ``n`` actuators.

    :param t_f: minimum time [s] (``inf`` when ``success`` is False).
    :param t: node times, shape (N,).
    :param tau: floating times ``t_{i+1} - t_i``, shape (N-1,).
    :param q: node coordinates, shape (N, n).
    :param qd: node velocities from the stencil, shape (N, n).
    :param qdd: node accelerations from the stencil, shape (N, n).
    :param forces: actuator forces at the nodes, shape (N, n).
    :param saturation: +1 on the high bound, -1 on the low bound, 0 inside, shape (N, n).
    :param switches: the switching points, in time order.
    :param success: whether an admissible time-optimal motion was found.
    :param status: 0 on success, otherwise a ``ftsolver._kernel.FAIL_*`` code.
    :param message: the reason, in words.
    """

    t_f: float
    t: np.ndarray
    tau: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    forces: np.ndarray
    saturation: np.ndarray
    switches: tuple[SwitchPoint, ...]
    success: bool
    status: int
    message: str
    limits: np.ndarray
    stencil: str
    path: Path = field(repr=False)
    system: MechanicalSystem = field(repr=False)

    @property
    def segments(self) -> int:
        return len(self.tau)

    @property
    def cartesian(self) -> np.ndarray | None:
        return self.path.cartesian

    def _require_success(self):
        if not self.success:
            raise RuntimeError(f"no motion to evaluate: {self.message}")

    def state(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity at time(s) ``t`` [s]: shapes (..., n) each.

        Piecewise cubic Hermite through the nodes with the stencil velocities (C1,
        exact for the bang-bang motion of the mass up to the node spacing); held at
        the end points outside [0, t_f].
        """
        self._require_success()
        from scipy.interpolate import CubicHermiteSpline

        tt = np.clip(np.asarray(t, float), 0.0, self.t_f)
        spline = CubicHermiteSpline(self.t, self.q, self.qd, axis=0)
        return spline(tt), spline(tt, 1)

    def control(self, t) -> np.ndarray:
        """Actuator forces at time(s) ``t``, shape (..., n).

        Bang-bang arcs are reproduced exactly: where one actuator switches between its
        bounds the force jumps at the switching time; elsewhere the node forces are
        interpolated linearly in time.  Zero outside [0, t_f].
        """
        self._require_success()
        tt = np.asarray(t, float)
        out = np.stack([np.interp(tt, self.t, self.forces[:, k]) for k in range(self.forces.shape[1])], -1)
        for sw in self.switches:
            i, k = sw.node, sw.actuator
            if 0 < i < len(self.t) - 1 and self.saturation[i, k] == 0 and \
                    self.saturation[i - 1, k] == -self.saturation[i + 1, k] != 0:
                before = self.forces[i - 1, k]
                after = self.forces[i + 1, k]
                cell = (tt >= self.t[i - 1]) & (tt <= self.t[i + 1])
                out[..., k] = np.where(cell, np.where(tt < sw.time, before, after), out[..., k])
        outside = (tt < 0.0) | (tt > self.t_f)
        return np.where(outside[..., None], 0.0, out)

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
            "t": self.t.tolist(), "q": self.q.tolist(), "forces": self.forces.tolist(),
        }

    def plot(self, path=None, title: str | None = None):
        """Forces, motion and phase plane in one figure (see :mod:`ftsolver.plotting`)."""
        from .plotting import plot_result

        return plot_result(self, path=path, title=title)


# --------------------------------------------------------------------------- set-up
def _differences(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d+ and d- at every node, with the rest ghosts of eq. 14.78."""
    Dp = np.empty_like(q)
    Dm = np.empty_like(q)
    Dp[:-1] = q[1:] - q[:-1]
    Dp[-1] = q[-2] - q[-1]
    Dm[1:] = q[1:] - q[:-1]
    Dm[0] = q[0] - q[1]
    return Dp, Dm


def _coefficients(system: MechanicalSystem, q: np.ndarray) -> np.ndarray:
    """Path-only coefficients of the node forces, shape (s+2, n, 12) (see _kernel)."""
    Dp, Dm = _differences(q)
    M = np.asarray(system.mass_matrix(q), float)
    aP = np.einsum("nij,nj->ni", M, Dp)
    aM = np.einsum("nij,nj->ni", M, Dm)
    zero = np.zeros_like(q)
    g0 = np.asarray(system.bias_forces(q, zero), float)

    def even_odd(v):
        bp = np.asarray(system.bias_forces(q, v), float)
        bm = np.asarray(system.bias_forces(q, -v), float)
        return 0.5 * (bp + bm) - g0, 0.5 * (bp - bm)

    cPP, dP = even_odd(Dp)
    cMM, dM = even_odd(Dm)
    cS, dS = even_odd(Dp + Dm)
    cPM = cS - cPP - cMM
    # The closed form needs h(q, qd) quadratic + linear in qd: check it at 2 d+.
    c2, d2 = even_odd(2.0 * Dp)
    scale = np.abs(cPP).max() + np.abs(dP).max() + np.abs(g0).max() + 1e-300
    err = max(np.abs(c2 - 4 * cPP).max(), np.abs(d2 - 2 * dP).max(), np.abs(dS - dP - dM).max())
    if err > 1e-7 * scale:
        raise ValueError(
            "bias_forces(q, qd) is not of the mechanical form (quadratic plus linear in qd): "
            f"deviation {err:.3g} at scale {scale:.3g}; the floating-time closed form "
            "cannot represent it."
        )
    cf = np.asarray(system.coulomb(q), float)
    sgn = np.where(np.sign(Dp) == np.sign(Dm), np.sign(Dp), 0.0)
    sgn[0] = np.sign(Dp[0])
    sgn[-1] = np.sign(Dm[-1])
    return np.ascontiguousarray(
        np.stack([aP, aM, cPP, cPM, cMM, dP, dM, g0, cf, sgn, Dp, Dm], -1), dtype=float
    )


def _basin(q: np.ndarray, stencil: int) -> tuple[np.ndarray, np.ndarray]:
    """Ratios ``u/p`` bounding the search at every node.

    In the forward pass the path acceleration must grow with ``u`` (``u/p > rmin``), in
    the backward pass fall with ``p`` (``u/p < rmax``): the basin of convergence of
    Example 382.  Outside it spurious roots exist (an endless pause of zero stencil
    acceleration).  ``delta = |q_i - q_{i-1}| / |q_{i+1} - q_i|``.
    """
    ds = np.linalg.norm(np.diff(q, axis=0), axis=1)
    delta = np.ones(len(q))
    delta[1:-1] = ds[:-1] / ds[1:]
    if stencil == 0:
        return np.sqrt(1.0 + delta) - 1.0, delta + np.sqrt(delta**2 + delta)
    # The printed stencil: locate the extrema of its acceleration numerically.
    rmin = np.empty_like(delta)
    rmax = np.empty_like(delta)
    r = np.geomspace(1e-3, 1e3, 20001)
    for d in np.unique(np.round(delta, 6)):
        fwd = r**2 * (r - d) / ((r**2 + 1) * (r + 1))  # p = 1, u = r
        p = 1.0 / r
        bwd = p**2 * (1 - d * p) / ((1 + p**2) * (1 + p))  # u = 1, p = 1/r
        sel = np.round(delta, 6) == d
        rmin[sel] = r[np.argmin(fwd)]
        rmax[sel] = r[np.argmax(bwd)]
    return rmin, rmax


def _as_path(system: MechanicalSystem, path, segments: int) -> Path:
    if path is None:
        return system.default_path(_check_segments(segments))
    if isinstance(path, Path):
        return path
    return Path.from_nodes(path)


def _classify(forces, lo, hi):
    w = hi - lo
    sat = np.zeros(forces.shape, dtype=np.int8)
    sat[np.abs(forces - hi) <= SATURATION_TOL * w] = 1
    sat[np.abs(forces - lo) <= SATURATION_TOL * w] = -1
    return sat


def _switches(t, tau, forces, sat, lo, hi) -> tuple[SwitchPoint, ...]:
    """Where the set of (actuator, bound) saturations changes along the nodes."""
    out = []
    N, n = sat.shape
    last = {(k, int(sat[0, k])) for k in range(n) if sat[0, k] != 0}
    for i in range(1, N):
        now = {(k, int(sat[i, k])) for k in range(n) if sat[i, k] != 0}
        if not now:
            continue
        for k, b in sorted(now - last):
            time = t[i]
            # A change of bound through one unsaturated node: place the jump so that
            # the bang-bang force carries the node's impulse over its cell.
            j = i - 1
            if j > 0 and sat[j, k] == 0 and sat[j - 1, k] == -b:
                ta = t[j] - 0.5 * tau[j - 1]
                tb = t[j] + 0.5 * tau[j]
                f_before = hi[j, k] if b == -1 else lo[j, k]
                f_after = lo[j, k] if b == -1 else hi[j, k]
                ts = (forces[j, k] * (tb - ta) - f_after * tb + f_before * ta) / (f_before - f_after)
                time, node = float(np.clip(ts, ta, tb)), j
            else:
                node = i
            out.append(SwitchPoint(float(time), int(node), int(k), "high" if b > 0 else "low"))
        last = now
    out.sort(key=lambda sw: (sw.time, sw.node))
    return tuple(out)


def _solve_piece(system, q, s, stencil_id):
    C = _coefficients(system, q)
    N, n = q.shape
    lim = np.asarray(system.limits, float)
    lo = np.ascontiguousarray(np.broadcast_to(lim[:, 0], (N, n)))
    hi = np.ascontiguousarray(np.broadcast_to(lim[:, 1], (N, n)))
    rmin, rmax = _basin(q, stencil_id)
    U = np.zeros(N - 1)
    Ubar = np.zeros(N - 1)
    status, node = _kernel.run_passes(C, lo, hi, rmin, rmax, stencil_id, U, Ubar)
    forces = np.zeros((N, n))
    if status == _kernel.OK:
        _kernel.all_node_forces(C, U, stencil_id, forces)
    return int(status), int(node), U, forces, C, lo, hi


def _rates(Dp, Dm, U, stencil_id):
    """qd and qdd at the nodes for differences d+ and d- (shape (N,) or (N, n)) and the
    segment rates U = 1/tau, from the kernel's own stencil weights (vectorized)."""
    p = np.concatenate([[U[0]], U])
    u = np.concatenate([U, [U[-1]]])
    al, be, gp, gm = _kernel._weights(p, u, stencil_id)
    if Dp.ndim == 2:
        al, be, gp, gm = (w[:, None] for w in (al, be, gp, gm))
    return al * Dp + be * Dm, gp * Dp - gm * Dm


def _stencil_kinematics(C, U, stencil_id):
    """qd and qdd at the nodes of a solved piece (C: its coefficients)."""
    return _rates(C[:, :, 10], C[:, :, 11], U, stencil_id)


def node_rates(q, tau, stencil: str = "consistent"):
    """Velocity and acceleration at the nodes of any coordinate ``q`` (shape (N,) or
    (N, n)) moving with the floating times ``tau``, by the solver's stencil with the
    rest ghosts (e.g. the path parameter's rate along a solved path)."""
    q = np.asarray(q, float)
    Dp, Dm = _differences(q)
    return _rates(Dp, Dm, 1.0 / np.asarray(tau, float), STENCILS[stencil])


def solve(
    system: MechanicalSystem,
    path: Path | np.ndarray | None = None,
    segments: int = 200,
    stencil: str = "consistent",
) -> Result:
    """Minimum-time rest-to-rest motion of ``system`` along ``path``.

    :param system: a :class:`~ftsolver.systems.MechanicalSystem`.
    :param path: a :class:`~ftsolver.systems.Path`, an array of nodes of shape
        (s+2, n) or (s+2,), or None for the system's default path with ``segments``
        intervals.
    :param segments: number of intervals ``s + 1`` when ``path`` is None.
    :param stencil: ``"consistent"`` (default) or ``"chapter"`` (eq. 14.76-14.77).
    :returns: a :class:`Result`; ``success=False`` with the reason if no admissible
        motion exists.
    :raises ValueError: for input that makes no sense (see the message).
    """
    if stencil not in STENCILS:
        raise ValueError(f"stencil={stencil!r}: choose one of {sorted(STENCILS)}.")
    sid = STENCILS[stencil]
    path = _as_path(system, path, segments)
    q = path.nodes
    if q.shape[1] != system.n_dof:
        raise ValueError(
            f"path has {q.shape[1]} coordinates per node but the system has {system.n_dof}."
        )
    # Rest nodes split the path into rest-to-rest pieces solved one after the other.
    cuts = [0, *sorted(path.rest), q.shape[0] - 1]
    t_all, tau_all, qd_all, qdd_all, f_all = [np.zeros(1)], [], [], [], []
    t0 = 0.0
    lo_all, hi_all = [], []
    status, message = _kernel.OK, _MESSAGES[_kernel.OK]
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b - a < 2:
            raise ValueError(f"the piece between rest nodes {a} and {b} needs at least 2 segments.")
        st, node, U, forces, C, lo, hi = _solve_piece(system, q[a:b + 1], path.s[a:b + 1], sid)
        if st != _kernel.OK:
            status = st
            message = _MESSAGES[st].format(node=a + node)
            break
        tau = 1.0 / U
        qd, qdd = _stencil_kinematics(C, U, sid)
        if a > 0:  # an interior rest node ends one piece and starts the next: keep the departure
            for arrays in (f_all, qd_all, qdd_all, lo_all, hi_all):
                arrays[-1] = arrays[-1][:-1]
        t_all.append(t0 + np.cumsum(tau))
        t0 += tau.sum()
        tau_all.append(tau)
        qd_all.append(qd)
        qdd_all.append(qdd)
        f_all.append(forces)
        lo_all.append(lo)
        hi_all.append(hi)

    lim = np.asarray(system.limits, float)
    N, n = q.shape
    if status != _kernel.OK:
        nan = np.full((N, n), np.nan)
        return Result(math.inf, np.full(N, np.nan), np.full(N - 1, np.nan), q, nan, nan, nan,
                      np.zeros((N, n), np.int8), (), False, int(status), message, lim,
                      stencil, path, system)
    t = np.concatenate(t_all)
    tau = np.concatenate(tau_all)
    forces = np.concatenate(f_all)
    lo = np.concatenate(lo_all)
    hi = np.concatenate(hi_all)
    sat = _classify(forces, lo, hi)
    over = np.maximum(forces - hi, lo - forces) / (hi - lo)
    if np.max(over) > 1e-9:
        i, k = np.unravel_index(np.argmax(over), over.shape)
        return Result(math.inf, t, tau, q, np.concatenate(qd_all), np.concatenate(qdd_all), forces,
                      sat, (), False, _kernel.FAIL_CHECK,
                      f"force of actuator {k} at node {i} is {forces[i, k]:.6g}, outside "
                      f"[{lo[i, k]:.6g}, {hi[i, k]:.6g}]", lim, stencil, path, system)
    switches = _switches(t, tau, forces, sat, lo, hi)
    return Result(float(t[-1]), t, tau, q, np.concatenate(qd_all), np.concatenate(qdd_all),
                  forces, sat, switches, True, 0, message, lim, stencil, path, system)
