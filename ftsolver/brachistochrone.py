"""Brachistochrone path planning by floating times (Example 384).

Problem: a bead released at rest at ``start`` slides to ``end`` under gravity ``g``
(along -Y), optionally against Coulomb friction and linear/quadratic drag.  The end
points are fixed, the path is free.  As in the chapter, the node abscissae ``x_i`` are
fixed (``i = 0..s+1``) and the ordinates ``y_i`` of the interior nodes are the
unknowns; the floating time of every straight segment follows from the motion along
it, and their sum ``t_f`` is minimized over the ``y_i``.

Models (per unit mass, so the result does not depend on the mass):

* Coulomb friction with the normal force taken as ``m g cos(slope)`` (the weight's
  normal component; the centripetal part is neglected, as in the classical problem
  with friction).  Along a segment of slope angle ``theta`` the friction force is
  ``mu m g cos(theta)``, so the work lost is ``mu m g |dx|``: the speed is the closed
  form ``v^2 = 2 g (y_A - y - mu |x - x_A|)`` whatever the shape.  The optimum is then
  again a cycloid, in axes rotated by ``atan(mu)`` with gravity ``g sqrt(1 + mu^2)``
  (:func:`cycloid`).  Paths must advance monotonically in x (they do: the grid is).
* Drag ``m (c1 v + c2 v^2)`` opposing the motion, ``c1`` in 1/s, ``c2`` in 1/m.  No
  closed form for the path, but along one straight segment the motion is the exact solution
  of a Riccati equation (:func:`ftsolver.bead.forward_motion`), and the segment's floating
  time is found by Newton on its length, to convergence; a
  segment the bead cannot finish (it stops on it) or whose Newton does not converge is
  inadmissible (:func:`_drag_segment`).  The optimizer's objective, its gradient and the
  returned path all use that one function.

Without drag every segment's floating time is exact for the straight segment
(``tau = 2 L / (v_i + v_{i+1})``, constant acceleration), so the discrete optimum is
the time of a real, admissible path: never below the true minimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq, minimize

from ._jit import njit
from .bead import forward_motion
from .systems import _check_segments, _finite
from .checks import finite_real, floats

__all__ = ["solve_brachistochrone", "BrachistochroneResult", "cycloid", "chute_time"]


@dataclass(frozen=True)
class BrachistochroneResult:
    """Optimal path of the bead.  ``N = s + 2`` nodes.

    :param t_f: travel time [s]: ``inf`` when no admissible path was found; finite with
        ``success`` False when the optimizer stopped before converging (the path found is
        admissible and ``t_f`` an upper bound of the optimum; ``message`` says so).
    :param x, y: node coordinates [m], shape (N,).
    :param t: node times [s], shape (N,).
    :param speed: speed at the nodes [m/s], shape (N,).
    :param tau: floating times of the segments [s], shape (N-1,).
    :param heading: direction of motion on each segment [rad] from +X (down is
        negative), shape (N-1,).
    """

    t_f: float
    x: np.ndarray
    y: np.ndarray
    t: np.ndarray
    speed: np.ndarray
    tau: np.ndarray
    heading: np.ndarray
    success: bool
    status: int
    message: str
    g: float
    mu: float
    drag_linear: float
    drag_quadratic: float
    iterations: int = 0
    params: dict = field(default_factory=dict, repr=False)

    @property
    def segments(self) -> int:
        return len(self.tau)

    def state(self, t) -> np.ndarray:
        """(x, y, speed) at time(s) ``t``, shape (..., 3), by arc length along the
        segments (constant acceleration on each, exact without drag)."""
        tt = np.clip(np.asarray(t, float), 0.0, self.t_f)
        i = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.segments - 1)
        dt = tt - self.t[i]
        v0, v1 = self.speed[i], self.speed[i + 1]
        acc = (v1 - v0) / self.tau[i]
        v = v0 + acc * dt
        L = np.hypot(np.diff(self.x), np.diff(self.y))[i]
        frac = np.where(L > 0, (v0 * dt + 0.5 * acc * dt**2) / L, 0.0)
        x = self.x[i] + frac * (self.x[i + 1] - self.x[i])
        y = self.y[i] + frac * (self.y[i + 1] - self.y[i])
        return np.stack([x, y, v], -1)

    def heading_at(self, t) -> np.ndarray:
        """Direction of motion [rad] at time(s) ``t`` (the control of the env)."""
        tt = np.clip(np.asarray(t, float), 0.0, self.t_f)
        i = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.segments - 1)
        return self.heading[i]

    def summary(self) -> str:
        s = f"t_f = {self.t_f:.9g} s  ({self.segments} segments)"
        return s if self.success else s + f"\nFAILED: {self.message}"

    def to_dict(self) -> dict:
        return {"t_f": self.t_f, "success": self.success, "message": self.message,
                "segments": self.segments, "x": self.x.tolist(), "y": self.y.tolist(),
                "t": self.t.tolist()}

    def plot(self, path=None, title=None):
        from .plotting import plot_brachistochrone

        return plot_brachistochrone(self, path=path, title=title)


def cycloid(start, end, g: float, mu: float = 0.0, n: int = 400):
    """Closed-form optimum without drag: ``(t_f, x, y)`` of the (rotated) cycloid.

    With Coulomb friction (normal force ``m g cos(slope)``) the energy equation is
    that of a frictionless bead under gravity ``g sqrt(1+mu^2)`` pointing along
    ``(-mu, -1)/sqrt(1+mu^2)``; in axes aligned with it the optimum is the cycloid
    ``x' = r (b - sin b)``, ``y' = r (1 - cos b)`` (eq. 14.110-14.114), ``t_f = b_B sqrt(r/g')``.
    """
    (xa, ya), (xb, yb) = np.asarray(start, float), np.asarray(end, float)
    ge = g * math.hypot(1.0, mu)
    down = np.array([-mu, -1.0]) / math.hypot(1.0, mu)  # effective gravity direction
    along = np.array([-down[1], down[0]])  # +90 deg from "down": towards +x
    d = np.array([xb - xa, yb - ya])
    X, Y = float(d @ along), float(d @ down)  # horizontal / drop in rotated axes
    if Y <= 0 or X <= 0:
        raise ValueError(f"end={tuple(end)} is not reachable from start={tuple(start)} with mu={mu}.")
    b = brentq(lambda b: (b - math.sin(b)) / (1 - math.cos(b)) - X / Y, 1e-4, 2 * math.pi - 1e-4,
               xtol=1e-15)
    r = Y / (1 - math.cos(b))
    beta = np.linspace(0, b, n)
    pts = np.outer(r * (beta - np.sin(beta)), along) + np.outer(r * (1 - np.cos(beta)), down)
    return b * math.sqrt(r / ge), xa + pts[:, 0], ya + pts[:, 1]


def _grid(xa, xb, n_seg, grid):
    sig = np.linspace(0.0, 1.0, n_seg + 1)
    if grid == "uniform":
        w = sig
    elif grid == "graded":
        # Near the start the optimum falls vertically (x ~ t^3, y ~ t^2): crowd the
        # nodes there, x ~ sigma^2, blending into uniform spacing at the end.
        w = sig**2 * (2.0 - sig)
    else:
        raise ValueError(f'grid={grid!r}: use "uniform" or "graded".')
    return xa + (xb - xa) * w


NEWTON_ITERATIONS = 30  # Newton on s(T) = L per drag segment: 3-5 suffice, more only near a stall
NEWTON_TOL = 1e-13      # |dT| / T at convergence


@njit(cache=True)
def _drag_segment(E0, dx, dY, g, mu, c1, c2, T_start=0.0):
    """One straight segment with drag: entry ``E0 = v0^2``, run ``(dx, dY)`` ->
    ``(tau, E1)``, or ``(inf, 0)`` when the bead cannot reach the segment's end.

    The motion along the segment is :func:`ftsolver.bead.forward_motion`, the exact
    solution of :func:`ftsolver.bead.forward_acceleration` (closed form, or its Taylor
    series where the closed forms would cancel digits: nothing is integrated step by step),
    and ``T`` is found by Newton on ``s(T) = L``, started at the drag-free
    duration (a lower bound: drag only slows the bead).  Where the bead decelerates,
    ``s(T)`` is concave, so the iterates rise monotonically to the root; where no root
    exists (the bead stops before ``L``) they pass the stopping time and the trial's speed
    falls to zero: the segment is inadmissible.  So is a segment whose Newton does not
    converge.  Arithmetic only: the same code runs on complex inputs for the complex-step
    derivatives (``dY`` and ``E0`` may be complex, ``dx`` is real); those start from the
    converged real duration ``T_start``, where one Newton step carries the derivative
    exactly (the linearized correction is all a complex step of 1e-30 sees).
    """
    L = (dx * dx + dY * dY) ** 0.5
    gt = g * (-dY - mu * abs(dx)) / L  # along-path gravity minus friction
    e1 = E0 + 2.0 * gt * L             # the drag-free exit energy: an upper bound
    if not (e1.real > 0.0):
        return np.inf + 0.0 * L, 0.0 * L
    v0 = E0 ** 0.5
    T = 2.0 * L / (v0 + e1 ** 0.5) if T_start <= 0.0 else T_start + 0.0 * L
    for _ in range(NEWTON_ITERATIONS):
        s_, v = forward_motion(v0, T, gt, c1, c2)
        if not (v.real > 0.0) or not (abs(s_.real) < np.inf):  # past the stopping time
            return np.inf + 0.0 * L, 0.0 * L
        dT = (L - s_) / v
        T = T + dT
        if not (T.real > 0.0 and abs(T.real) < np.inf):
            return np.inf + 0.0 * L, 0.0 * L
        if abs(dT.real) <= NEWTON_TOL * T.real:
            v = forward_motion(v0, T, gt, c1, c2)[1]
            if not (v.real > 0.0):
                return np.inf + 0.0 * L, 0.0 * L
            return T, v * v
    return np.inf + 0.0 * L, 0.0 * L  # Newton did not converge: not admissible, never a guess


@njit(cache=True)
def _drag_segments(E0, dx, dY, g, mu, c1, c2, T_start, tau, E1):
    """:func:`_drag_segment` on independent segments (complex arrays: the derivatives)."""
    for k in range(dx.shape[0]):
        tau[k], E1[k] = _drag_segment(E0[k], dx[k], dY[k], g, mu, c1, c2, T_start[k])


def _segment_step(E0, dx, dY, g, mu, c1, c2, T_start=None):
    """Every segment at once given its entry energy ``E0 = v0^2``: ``(tau, E1)``.
    Complex inputs allowed (the local derivatives are taken by complex step).

    Without drag exact: energy ``E1 = E0 + 2 g (-dY - mu |dx|)``, ``tau = 2 L / (v0 + v1)``.
    With drag: :func:`_drag_segment` on each (from the durations ``T_start`` if given).
    """
    if c1 == 0.0 and c2 == 0.0:
        L = np.sqrt(dx * dx + dY * dY)
        gt = g * (-dY - mu * np.abs(dx)) / L
        v0 = np.sqrt(E0)
        v1 = np.sqrt(E0 + 2.0 * gt * L)
        return 2.0 * L / (v0 + v1), v1 * v1
    n = len(dx)
    E0 = np.ascontiguousarray(np.broadcast_to(E0, (n,)), complex)
    tau = np.empty(n, complex)
    E1 = np.empty(n, complex)
    T0 = np.zeros(n) if T_start is None else np.ascontiguousarray(np.real(T_start), float)
    _drag_segments(E0, np.ascontiguousarray(dx, float), np.ascontiguousarray(np.broadcast_to(dY, (n,)), complex),
                   float(g), float(mu), float(c1), float(c2), T0, tau, E1)
    return tau, E1


def _segment_times(x, Y, ya, g, mu, c1, c2):
    """Floating times of all segments and the energies ``E = v^2`` at the nodes for the
    ordinates ``Y`` (shape (N,)): ``(tau (N-1,), E (N,))``."""
    dx = np.diff(x)
    dY = np.diff(Y)
    if c1 == 0.0 and c2 == 0.0:  # the energy is known in closed form: all segments at once
        E = 2.0 * g * ((ya - Y) - mu * np.abs(x - x[0]))
        E[0] = 0.0
        v = np.sqrt(np.maximum(E, 0.0))
        L = np.sqrt(dx * dx + dY * dY)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(E[1:] > 0, 2.0 * L / (v[:-1] + v[1:]), np.inf), E
    tau = np.zeros(Y.size - 1)
    E = np.zeros(Y.size)
    _forward_with_drag(np.ascontiguousarray(dx, float), np.ascontiguousarray(dY, float),
                       float(g), float(mu), float(c1), float(c2), tau, E)
    return tau, E


@njit(cache=True)
def _forward_with_drag(dx, dY, g, mu, c1, c2, tau, E):
    """The sequential pass along the path: :func:`_drag_segment` from each node's energy
    to the next; inf (and NaN energies) from where the bead stops."""
    for k in range(dx.shape[0]):
        T, e1 = _drag_segment(E[k], dx[k], dY[k], g, mu, c1, c2)
        if not (T < np.inf):
            for j in range(k, dx.shape[0]):
                tau[j] = np.inf
                E[j + 1] = np.nan
            return
        tau[k] = T
        E[k + 1] = e1


def chute_time(start, end, g: float = 10.0, mu: float = 0.0, drag_linear: float = 0.0,
               drag_quadratic: float = 0.0) -> float:
    """Time [s] of the bead released at rest down the straight chute from ``start`` to
    ``end`` (``inf`` if it stops on the way): an upper bound of the optimum, the chute being
    one admissible path whenever its slope beats friction (with drag in closed form, as every
    segment of the planner: :func:`_drag_segment`)."""
    (xa, ya), (xb, yb) = (tuple(_finite(n, v) for v in p) for n, p in (("start", start), ("end", end)))
    tau, _ = _segment_step(np.zeros(1), np.array([xb - xa]), np.array([yb - ya]), float(g), float(mu),
                           float(drag_linear), float(drag_quadratic))
    t = float(np.real(tau[0]))
    return t if math.isfinite(t) and t > 0 else math.inf


def _time_and_gradient(x, Y, ya, g, mu, c1, c2, h):
    """Total time and its gradient with respect to the interior ordinates, in O(N): the
    local derivatives of every segment by complex step (all segments at once), chained
    by an adjoint sweep backwards along the path.

    ``E_{k+1} = F_k(E_k, Y_k, Y_{k+1})``, ``T = sum tau_k(E_k, Y_k, Y_{k+1})``; with
    ``a_k = dT/dE_k``: ``a_k = dtau_k/dE_k + a_{k+1} dF_k/dE_k`` and
    ``dT/dY_j = sum_{k in (j-1, j)} dtau_k/dY_j + a_{k+1} dF_k/dY_j``.
    """
    tau, E = _segment_times(x, Y, ya, g, mu, c1, c2)
    T = float(tau.sum())
    if not np.isfinite(T) or np.any(E[1:] <= 0):
        return np.inf, None
    dx = np.diff(x)
    E0 = E[:-1].astype(complex)
    dY = np.diff(Y).astype(complex)
    one = 1j * h
    t_e, f_e = _segment_step(E0 + one, dx, dY, g, mu, c1, c2, tau)
    # a segment depends on its end ordinates only through dY = Y_{k+1} - Y_k: one complex step
    # in dY gives both, d/dY_{k+1} = d/d(dY) = -d/dY_k
    t_y, f_y = _segment_step(E0, dx, dY + one, g, mu, c1, c2, tau)
    dte, dfe = t_e.imag / h, f_e.imag / h
    dte[0] = dfe[0] = 0.0  # E_0 = 0 is given (rest), and sqrt has no complex step at 0
    a = np.zeros(tau.size + 1)
    _adjoint(dte, dfe, a)
    d = t_y.imag / h + a[1:] * (f_y.imag / h)  # d T / d(dY_k)
    return T, d[:-1] - d[1:]


@njit(cache=True)
def _adjoint(dte, dfe, a):
    """``a_k = dtau_k/dE_k + a_{k+1} dF_k/dE_k`` backwards from ``a_m = 0`` (in place)."""
    for k in range(dte.shape[0] - 1, -1, -1):
        a[k] = dte[k] + a[k + 1] * dfe[k]


def _tridiagonal_hessian(fun_grad, y, eps):
    """The tridiagonal Hessian of ``fun_grad`` (returns ``(f, gradient)``) at ``y``: central
    differences of the gradient, every third ordinate perturbed at once (exact where the
    Hessian is tridiagonal, as the drag-free time is: a segment's time depends on its two
    end ordinates, its entry energy on its own)."""
    n = y.size
    d0, d1 = np.zeros(n), np.zeros(max(n - 1, 0))
    for c in range(3):
        e = np.zeros(n)
        e[c::3] = eps
        dg = (fun_grad(y + e)[1] - fun_grad(y - e)[1]) / (2.0 * eps)
        d0[c::3] = dg[c::3]
        j = np.arange(c, n - 1, 3)
        d1[j] = dg[j + 1]  # H[j + 1, j]
    return d0, d1


def _newton_decrement(fun, fun_free, y):
    """``g^T H^-1 g / 2`` at ``y``: what a Newton step would still take off the time, ``g`` its
    gradient and ``H`` the drag-free Hessian (tridiagonal; the preconditioner's); None where
    that Hessian is not positive definite."""
    from scipy.linalg import LinAlgError, cho_solve_banded, cholesky_banded

    n = y.size
    T, grad = fun(y)
    if grad is None or n < 1 or not np.all(np.isfinite(grad)):
        return None
    d0, d1 = _tridiagonal_hessian(fun_free, y, 1e-6 * max(1.0, float(np.abs(y).max())))
    ab = np.zeros((2, n))
    ab[0, 1:], ab[1] = d1, d0
    try:
        U = cholesky_banded(ab)
    except LinAlgError:
        return None
    if not np.all(np.isfinite(U)):
        return None
    return 0.5 * float(grad @ cho_solve_banded((U, False), grad))


def _preconditioned_minimize(fun, fun_free, y_start, maxiter, tol, rounds=30, per_round=40):
    """L-BFGS on ``fun`` in the variables ``z = U (y - y0)``, ``U^T U`` the drag-free Hessian
    at ``y0`` (tridiagonal, banded Cholesky): the time's Hessian has a condition number that
    grows like N^2 (plain L-BFGS took 500-1900 iterations at 1000 segments), the
    preconditioned one converges in tens.  ``y0`` is the start, and again the iterate after
    every round that did not converge (``per_round`` iterations, or a line search that gave
    up: from a poor start, such as the chord, the Hessian there is a poor preconditioner near
    the optimum): a Newton-like refresh, at most ``rounds`` of them.  Unbounded: a step past the friction line or onto a
    stall is inadmissible (``fun`` returns 1e6) and the line search steps back.  Returns the
    last round's result with ``x`` in the ordinates (its ``nit`` the total), or None where the
    Hessian is not positive definite at the start."""
    from scipy.linalg import LinAlgError, cholesky_banded, solve_banded

    n = y_start.size
    if n < 2:
        return None
    y0, nit, r = y_start, 0, None
    for _ in range(rounds):
        d0, d1 = _tridiagonal_hessian(fun_free, y0, 1e-6 * max(1.0, float(np.abs(y0).max())))
        ab = np.zeros((2, n))
        ab[0, 1:], ab[1] = d1, d0
        try:
            U = cholesky_banded(ab)  # upper banded: H = U^T U
        except LinAlgError:
            U = None
        if U is None or not np.all(np.isfinite(U)):
            if r is None:
                return None
            break  # keep the last round's result
        Lt = np.zeros_like(U)  # U^T, lower banded
        Lt[0], Lt[1, :-1] = U[1], U[0, 1:]

        def f(z, U=U, Lt=Lt, y0=y0):
            T, grad = fun(y0 + solve_banded((0, 1), U, z))
            return T, solve_banded((1, 0), Lt, grad)

        cap = min(per_round, maxiter - nit)
        r = minimize(f, np.zeros(n), jac=True, method="L-BFGS-B",
                     options=dict(maxiter=cap, maxfun=4 * cap, ftol=tol, gtol=1e-12))
        r.x = y0 + solve_banded((0, 1), U, r.x)
        k = int(r.nit)
        nit += k
        r.nit = nit
        if r.success or nit >= maxiter or k <= 1:  # converged, out of iterations, or no progress
            break
        y0 = r.x  # at the round's cap, or its line search gave up: refresh where the iterate is now
    return r


def solve_brachistochrone(
    start=(0.0, 1.0),
    end=(1.0, 0.0),
    g: float = 10.0,
    segments: int = 100,
    mu: float = 0.0,
    drag_linear: float = 0.0,
    drag_quadratic: float = 0.0,
    grid: str = "graded",
    substeps=None,
    tol: float = 1e-13,
    maxiter: int = 20000,
) -> BrachistochroneResult:
    """Fastest path from ``start`` to ``end`` (Example 384).

    :param start, end: (x, y) [m]; ``end`` to the right of ``start`` (x_B > x_A).
    :param g: gravitational acceleration [m/s^2] along -Y.
    :param segments: number of straight segments ``s + 1``.
    :param mu: Coulomb friction coefficient (normal force ``m g cos(slope)``).
    :param drag_linear: ``c1`` [1/s] of the drag ``m (c1 v + c2 v^2)``.
    :param drag_quadratic: ``c2`` [1/m].
    :param grid: ``"graded"`` (nodes crowded near the start, default) or ``"uniform"``
        (the chapter's equal spacing in x).
    :param substeps: no longer used (deprecated): the segments with drag are solved in
        closed form (:func:`ftsolver.bead.forward_motion`); passing it warns.
    :returns: :class:`BrachistochroneResult`; ``success=False`` if the end cannot be
        reached (e.g. friction too strong) or the optimizer failed.
    """
    xa, ya, xb, yb, g, mu, c1, c2, n_seg = _checked_bead_args(start, end, g, segments, mu, drag_linear,
                                                              drag_quadratic, substeps, tol, maxiter)
    params = dict(start=(xa, ya), end=(xb, yb), grid=grid)
    x = _grid(xa, xb, n_seg, grid)
    N = x.size

    def fail(msg, status=1):
        nan = np.full(N, np.nan)
        return BrachistochroneResult(math.inf, x, nan, nan, nan, nan[:-1], nan[:-1], False, status,
                                     msg, g, mu, c1, c2, 0, params)

    # Energy reachable without drag: the bead must stay below the friction-loss line.
    ceiling = ya - mu * (x - xa)
    if yb >= ceiling[-1]:
        return fail(
            f"the end is not reachable: with mu={mu} the bead released at rest at start can "
            f"at best reach y < {ceiling[-1]:.6g} at x={xb} (end y={yb})."
        )
    opt = _BeadOptimization(x, xa, ya, xb, yb, g, mu, c1, c2, ceiling, tol, maxiter)
    y0, warm = opt.start(start, end, segments, n_seg, grid)
    res, T, E = opt.run(y0, warm)
    chord = np.minimum((ya + (yb - ya) * (x - xa) / (xb - xa))[1:-1], ceiling[1:-1] - 1e-3 * opt.scale)
    if (not np.isfinite(T) or T <= 0 or np.any(E[1:] <= 0) or T >= 1e5) and not np.array_equal(y0, chord):
        # The straight chute is admissible whenever the end is below the friction line (it
        # is steeper than friction, and drag vanishes at rest): start again from there.
        res, T, E = opt.run(chord)
    if not np.isfinite(T) or T <= 0 or np.any(E[1:] <= 0) or T >= 1e5:
        return fail(f"no admissible path found: the bead stops before the end ({res.message}).", 2)
    Y = np.concatenate([[ya], res.x, [yb]])
    tau, E = _segment_times(x, Y, ya, g, mu, c1, c2)
    v = np.sqrt(np.maximum(E, 0.0))
    t = np.concatenate([[0.0], np.cumsum(tau)])
    heading = np.arctan2(np.diff(Y), np.diff(x))
    ok = bool(res.success) or "REL_REDUCTION" in str(res.message)
    msg = ("optimal path found" if ok else
           f"optimizer stopped before converging ({res.message}): the path is admissible, its time "
           "t_f is an upper bound of the optimum; raise maxiter or lower tol")
    return BrachistochroneResult(float(t[-1]), x, Y, t, v, tau, heading, ok, 0 if ok else 3, msg,
                                 g, mu, c1, c2, int(res.nit), params)


def _checked_bead_args(start, end, g, segments, mu, drag_linear, drag_quadratic, substeps, tol, maxiter):
    """:func:`solve_brachistochrone`'s arguments checked (a ``ValueError`` naming the value
    otherwise): ``(xa, ya, xb, yb, g, mu, c1, c2, segments)``."""
    xa, ya = floats("start", start, (2,), "the point A (x, y)").tolist()
    xb, yb = floats("end", end, (2,), "the point B (x, y)").tolist()
    g = _finite("g", g)
    mu = _finite("mu", mu)
    c1 = _finite("drag_linear", drag_linear)
    c2 = _finite("drag_quadratic", drag_quadratic)
    n_seg = _check_segments(segments, minimum=2)
    if g <= 0:
        raise ValueError(f"g={g} must be positive (m/s^2).")
    if mu < 0 or c1 < 0 or c2 < 0:
        raise ValueError(f"mu={mu}, drag_linear={c1}, drag_quadratic={c2} must be >= 0.")
    if not xb > xa:
        raise ValueError(
            f"end x={xb} must be to the right of start x={xa}: the path is a function "
            "y(x) on a grid in x; mirror the problem if needed."
        )
    if substeps is not None:
        import warnings

        warnings.warn("solve_brachistochrone(substeps=...) has no effect: the segments with drag are "
                      "solved in closed form; drop the argument.", DeprecationWarning, stacklevel=3)
    for name, v, lo in (("maxiter", maxiter, 1),):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ValueError(f"{name}={v!r} must be an integer >= {lo}.")
    if not (finite_real(tol) and tol > 0):
        raise ValueError(f"tol={tol!r} must be a positive number.")
    return xa, ya, xb, yb, g, mu, c1, c2, n_seg


class _BeadOptimization:
    """The heights of the interior nodes as the unknowns of :func:`solve_brachistochrone`: the
    time and its gradient (with drag, and drag-free for the preconditioner), the start, the
    minimization and its convergence test.  ``ceiling``: the friction-loss line the bead must
    stay below."""

    def __init__(self, x, xa, ya, xb, yb, g, mu, c1, c2, ceiling, tol, maxiter):
        self.x, self.xa, self.ya, self.xb, self.yb = x, xa, ya, xb, yb
        self.g, self.mu, self.c1, self.c2 = g, mu, c1, c2
        self.ceiling, self.tol, self.maxiter = ceiling, tol, maxiter
        self.scale = ya - ceiling[-1] + (ya - yb)
        self.h = 1e-30 * self.scale
        self.margin = 1e-9 * self.scale
        self.bounds = [(None, c - self.margin) for c in ceiling[1:-1]]

    def _nodes(self, yi):
        return np.concatenate([[self.ya], yi, [self.yb]])

    def total(self, yi):
        tau, E = _segment_times(self.x, self._nodes(yi), self.ya, self.g, self.mu, self.c1, self.c2)
        return tau.sum(), E

    def fun(self, yi):
        T, grad = _time_and_gradient(self.x, self._nodes(yi), self.ya, self.g, self.mu, self.c1, self.c2, self.h)
        if grad is None:
            return 1e6, np.zeros(yi.size)
        return T, grad

    def fun_free(self, yi):  # drag-free (friction kept): the preconditioner's objective
        T, grad = _time_and_gradient(self.x, self._nodes(yi), self.ya, self.g, self.mu, 0.0, 0.0, self.h)
        if grad is None:
            return 1e6, np.zeros(yi.size)
        return T, grad

    def start(self, start, end, segments, n_seg, grid):
        """``(y0, warm)``: the start of the minimization, the straight line kept just under the
        reachable ceiling, or a start near the optimum (``warm``: one preconditioner serves):
        on fine grids the optimum of a grid 4x coarser (in sigma), with drag the drag-free
        optimum pulled towards the chord until admissible."""
        x, xa, ya, xb, yb, ceiling = self.x, self.xa, self.ya, self.xb, self.yb, self.ceiling
        N = x.size
        y0 = ya + (yb - ya) * (x - xa) / (xb - xa)
        y0 = np.minimum(y0[1:-1], ceiling[1:-1] - 1e-3 * self.scale)
        warm = False
        if n_seg > 160:
            pre = solve_brachistochrone(start, end, self.g, max(40, n_seg // 4), self.mu, self.c1, self.c2, grid,
                                        tol=self.tol, maxiter=self.maxiter)
            if pre.success:
                sig_c = np.linspace(0.0, 1.0, pre.x.size)
                sig_f = np.linspace(0.0, 1.0, N)
                y0 = np.minimum(CubicSpline(sig_c, pre.y)(sig_f)[1:-1], ceiling[1:-1] - self.margin)
                warm = True
        elif self.c1 > 0 or self.c2 > 0:
            pre = solve_brachistochrone(start, end, self.g, segments, self.mu, 0.0, 0.0, grid, tol=self.tol,
                                        maxiter=self.maxiter)
            if pre.success:
                chord = y0
                for lam in (1.0, 0.5, 0.25, 0.125, 0.0):
                    y_try = chord + lam * (pre.y[1:-1] - chord)
                    T_try, E_try = self.total(y_try)
                    if np.isfinite(T_try) and np.all(E_try[1:] > 0):
                        y0, warm = y_try, lam > 0.0
                        break
        return y0, warm

    def converged(self, r, T):
        """Whether ``r`` is optimal: L-BFGS-B says so, or its line search gave up where a Newton
        step would take less than ``tol`` of the time off (at the rounding level: on a workspace
        instance of the bead, 4.7e-17 of it, where the runs that converge end near 1e-14)."""
        if r.success or "REL_REDUCTION" in str(r.message):
            return True
        if not np.all(r.x <= self.ceiling[1:-1] - self.margin):  # on a bound: the decrement does not apply
            return False
        dec = _newton_decrement(self.fun, self.fun_free, r.x)
        if dec is not None and 0.0 <= dec <= self.tol * T:
            r.success = True
            r.message = (f"CONVERGENCE: NEWTON DECREMENT {dec / T:.1e} OF THE TIME <= TOL (the line search "
                         f"ended at the rounding level: {r.message})")
            return True
        return False

    def run(self, y_start, warm=False):
        """``(result, T, E)`` of the minimization from ``y_start``: from a warm start the
        preconditioner at the start serves to the end; from the chord it does not (the Hessian
        changes along the way): plain L-BFGS-B there."""
        r = _preconditioned_minimize(self.fun, self.fun_free, y_start, self.maxiter, self.tol) if warm else None
        if r is not None:
            out = (r,) + tuple(self.total(r.x))
            if (np.isfinite(out[1]) and out[1] < 1e5 and np.all(out[2][1:] > 0)
                    and np.all(r.x <= self.ceiling[1:-1] - self.margin)):
                if self.converged(r, out[1]):
                    return out
                y_start = r.x  # admissible but not converged (its line search gave up): go on plainly
        # no preconditioner (its Hessian not positive definite at the start), no admissible
        # result from it, or not converged: plain L-BFGS-B, with the ceiling as bounds
        r = minimize(self.fun, y_start, jac=True, method="L-BFGS-B", bounds=self.bounds,
                     options=dict(maxiter=self.maxiter, maxfun=4 * self.maxiter, ftol=self.tol, gtol=1e-12))
        out = (r,) + tuple(self.total(r.x))
        if np.isfinite(out[1]) and out[1] < 1e5:
            self.converged(r, out[1])
        return out
