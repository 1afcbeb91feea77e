"""The models: each system's parameters and its equations of motion, in one place.

Every system here is a fully actuated mechanical system written in the form

    f = M(q) qdd + h(q, qd) + c(q) * sign(qd)                              (1)

with ``M`` the mass matrix, ``h`` the velocity- and position-dependent forces
(Coriolis/centrifugal terms quadratic in ``qd``, viscous damping linear in ``qd``,
gravity and springs independent of it) and ``c >= 0`` the Coulomb friction
magnitudes acting on each joint.  The solver (:mod:`ftsolver.solver`) and the
Gymnasium environments (:mod:`envs`) both use these methods; neither has a copy
of the physics.

Array conventions: ``q``, ``qd``, ``qdd`` and forces have shape ``(..., n)``;
mass matrices ``(..., n, n)``.  All units are SI.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ._jit import HAVE_NUMBA, njit
from .checks import floats

__all__ = [
    "MechanicalSystem",
    "SlidingMass",
    "TwoLinkArm",
    "InverseDynamicsSystem",
    "polar_manipulator",
    "Path",
    "PathGeometry",
    "refine_near_rest",
    "refine_at_reversals",
    "with_nodes",
    "two_link_terms",
    "two_link_ik",
    "two_link_path_rates",
]


def _finite(name: str, value: float) -> float:
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise ValueError(f"{name}={value!r} is not a number; pass a finite number.")
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a number; pass a finite number.") from None
    except OverflowError:  # an integer past float range
        raise ValueError(f"{name}={value!r} is not finite; pass a finite number.") from None
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} is not finite; pass a finite number.")
    return value


_floats = floats  # the shared check, under the name this module uses


def _min_sin(name: str, value) -> float:
    """A singularity threshold ``|sin|`` in [0, 1): 0 refuses only the singular pose itself."""
    v = float(_floats(name, value, (), "a threshold on |sin| of the elbow angle"))
    if not 0.0 <= v < 1.0:
        raise ValueError(f"{name}={value!r} must lie in [0, 1) (a threshold on |sin| of the elbow angle).")
    return v


def _check_limits(name: str, limits) -> np.ndarray:
    try:
        raw = np.asarray(limits, dtype=object)
    except (TypeError, ValueError):
        raw = None
    if raw is not None and raw.dtype == object and any(
            isinstance(x, (str, bytes, bool, np.bool_)) or x is None for x in raw.ravel()):
        raise ValueError(f"{name}={limits!r} must be a (low, high) pair of numbers per actuator, e.g. "
                         "((-10, 10), (-5, 5)); strings, booleans and None are not numbers.")
    try:
        arr = np.asarray(limits, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}={limits!r} must be a (low, high) pair of numbers per actuator, "
                         "e.g. ((-10, 10), (-5, 5)).") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(
            f"{name}={limits!r} must be a (low, high) pair per actuator, shape (n, 2)."
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}={limits!r} contains NaN or inf; pass finite bounds.")
    bad = np.nonzero(arr[:, 0] >= arr[:, 1])[0]
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"{name}[{k}]=({arr[k, 0]}, {arr[k, 1]}): the low bound must be below the "
            "high bound, e.g. (-10, 10)."
        )
    return arr


class MechanicalSystem:
    """Interface shared by all systems: equation (1) of the module docstring."""

    n_dof: int

    @property
    def limits(self) -> np.ndarray:
        """Actuator bounds, shape (n, 2): ``limits[k] = (low_k, high_k)``."""
        raise NotImplementedError

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def bias_forces(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def coulomb(self, q: np.ndarray) -> np.ndarray:
        """Coulomb friction magnitude per joint, shape (..., n); zero by default."""
        return np.zeros(np.shape(q))

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """Actuator forces that produce ``qdd`` at state ``(q, qd)``: equation (1).

        At ``qd == 0`` the Coulomb term takes the sign of ``qdd`` (the motion that is
        starting), which is what the floating-time rest nodes need.
        """
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        qdd = np.asarray(qdd, float)
        M = self.mass_matrix(q)
        f = np.einsum("...ij,...j->...i", M, qdd) + self.bias_forces(q, qd)
        sgn = np.where(qd != 0.0, np.sign(qd), np.sign(qdd))
        return f + self.coulomb(q) * sgn

    def actuator_forces(self, q, qd, qdd) -> np.ndarray:
        """The actuators' forces of a motion: :meth:`inverse_dynamics` (a system whose
        inverse dynamics also returns other bounded quantities, :class:`ftsolver.limits.Limited`,
        gives the actuators' columns alone)."""
        return self.inverse_dynamics(q, qd, qdd)

    def forward_dynamics(self, q, qd, f) -> np.ndarray:
        """Accelerations under forces ``f`` while moving (``qd != 0`` for friction).

        Sticking of Coulomb friction at rest is the integrator's business
        (it needs events); here the sign of ``qd`` is used, and at ``qd == 0`` the
        friction opposes the net applied force, capped by the friction magnitude.
        """
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        f = np.asarray(f, float)
        rhs = f - self.bias_forces(q, qd)
        c = self.coulomb(q)
        fric = np.where(qd != 0.0, c * np.sign(qd), np.clip(rhs, -c, c))
        return np.linalg.solve(self.mass_matrix(q), (rhs - fric)[..., None])[..., 0]

    def default_path(self, segments: int, grid: str = "graded") -> "Path":
        """The system's example path with ``segments`` intervals (``grid="uniform"``: the
        chapter's equal spacing, where the system's default grades it)."""
        raise NotImplementedError

    def path_terms(self, q, qs, qss):
        """The affine terms of the forces along a path, ``f = a sdd + b sd^2 + e sd + c``
        at points ``(q, q', q'')`` (each (P, n)), in closed form where a system knows them:
        ``(a, b, e, c)`` each (P, n), or None (the default), and the solver then reads them
        off ``mass_matrix`` and ``bias_forces`` with checks of their form."""
        return None


@functools.lru_cache(maxsize=16)
def _unit_grid_cached(n: int) -> np.ndarray:
    return np.linspace(0.0, 1.0, n)


def unit_grid(n: int) -> np.ndarray:
    """``np.linspace(0, 1, n)`` (a copy of a cached one: linspace costs 10 us, a copy 1)."""
    return _unit_grid_cached(int(n)).copy()


def _rows_like(a, shape) -> np.ndarray:
    """``a`` (one row, or rows of ``shape``) as a float array of ``shape``: returned as it is
    when it has that shape, else a new array holding its rows (``np.broadcast_to`` and a copy,
    without their 5 us of Python)."""
    a = np.asarray(a, float)
    if a.shape == shape:
        return a
    out = np.empty(shape)
    out[...] = a
    return out


@njit(cache=True)
def _path_defect(q, s):
    """What :class:`Path` rejects, in one pass: ``(1, i)`` node i not finite, ``(2, 0)`` s not
    finite or not strictly increasing, ``(3, i)`` nodes i and i + 1 equal; ``(0, 0)`` if none
    (in that order of precedence)."""
    N, n = q.shape
    for i in range(N):
        for k in range(n):
            if not math.isfinite(q[i, k]):
                return 1, i
    for i in range(N):
        if not math.isfinite(s[i]) or (i > 0 and not s[i] > s[i - 1]):
            return 2, 0
    for i in range(N - 1):
        same = True
        for k in range(n):
            if q[i + 1, k] != q[i, k]:
                same = False
                break
        if same:
            return 3, i
    return 0, 0


@dataclass(frozen=True)
class Path:
    """A joint-space path given by its nodes.

    :param nodes: joint coordinates ``q_i`` of the nodes, shape (s+2, n), ``i = 0..s+1``.
    :param s: path parameter at each node, shape (s+2,), strictly increasing: the unit of
        the path speeds (``start_speed``, ``Result.sd``); the path between the nodes is the
        cubic spline through ``(s_i, q_i)``.
    :param rest: indices of interior nodes where the motion must come to rest
        (a reversal of direction); the ends are always rest nodes.
    :param cartesian: optional end-effector coordinates of the nodes, shape (s+2, 2).
    :param geometry: optional ``s -> (q, dq/ds, d2q/ds2)`` (arrays of shape (len(s), n)) of
        the path between the nodes, exact where the path is known analytically (the arm's
        lines, arcs and Cartesian curves); without it, the cubic spline through the nodes.
    :param breaks: with ``geometry``, the path parameters where it is not smooth (the knots
        of a spline, where ``d2q/ds2`` has a kink or a jump): :func:`~ftsolver.solve` puts a
        node at each, since the forces are certified as smooth between nodes (a knot inside a
        segment let a bound be exceeded by up to 4e-4 of its range between the check points).

    Validated on construction (directly or through :meth:`from_nodes`): finite nodes,
    increasing ``s``, no zero-length segment, rest nodes strictly inside.
    """

    nodes: np.ndarray
    s: np.ndarray | None = None
    rest: tuple[int, ...] = ()
    cartesian: np.ndarray | None = None
    geometry: Callable | None = field(default=None, repr=False, compare=False)
    breaks: tuple = ()

    def __post_init__(self):
        try:
            q = np.array(self.nodes, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"path nodes {self.nodes!r} are not numbers; pass an array of "
                             "shape (s+2, n).") from None
        if q.ndim == 1:
            q = q[:, None]
        if q.ndim != 2 or q.shape[0] < 3:
            raise ValueError(
                f"path nodes have shape {np.shape(self.nodes)}; need (s+2, n) with s+2 >= 3 nodes."
            )
        s = unit_grid(q.shape[0]) if self.s is None else np.array(self.s, dtype=float)
        what, i = (_path_defect(q, s) if s.shape == (q.shape[0],) else (2, 0))
        if what == 1:
            raise ValueError(f"path node {i} is {q[i].tolist()} (NaN or inf): nodes must be finite coordinates.")
        if what == 2:
            raise ValueError("path parameter s must be finite and strictly increasing, one value "
                             f"per node ({q.shape[0]} values).")
        if what == 3:
            raise ValueError(
                f"path nodes {i} and {i + 1} coincide (zero-length segment); "
                "remove repeated nodes or use fewer segments."
            )
        rest = tuple(sorted({int(r) for r in self.rest}))
        if any(r <= 0 or r >= q.shape[0] - 1 for r in rest):
            raise ValueError(f"rest={self.rest!r}: interior node indices 1..{q.shape[0] - 2} only "
                             "(the ends are always at rest).")
        cart = self.cartesian
        if cart is not None:
            cart = np.asarray(cart, float)
            if cart.shape[0] != q.shape[0]:
                raise ValueError(f"cartesian has {cart.shape[0]} rows for {q.shape[0]} nodes.")
        q.setflags(write=False)
        s.setflags(write=False)
        object.__setattr__(self, "nodes", q)
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "rest", rest)
        object.__setattr__(self, "cartesian", cart)
        if self.geometry is not None and (rest or not callable(self.geometry)):
            raise ValueError("geometry must be a callable, and only on a path without interior "
                             "rest nodes (a reversal is a kink: give the pieces as nodes).")
        breaks = ()
        if len(self.breaks):
            if self.geometry is None:
                raise ValueError("breaks are the points where a given geometry is not smooth: pass them with "
                                 "geometry=... (the spline through the nodes is smooth between them).")
            b = np.unique(floats("breaks", self.breaks, hint="path parameters where the geometry's "
                                 "second derivative jumps (a spline's knots)").reshape(-1))
            if b.size and not (b[0] > s[0] and b[-1] < s[-1]):
                raise ValueError(f"breaks={list(self.breaks)} must lie strictly inside the path, "
                                 f"({s[0]:g}, {s[-1]:g}).")
            breaks = tuple(b.tolist())
        object.__setattr__(self, "breaks", breaks)

    @classmethod
    def from_nodes(cls, nodes, s=None, rest=(), cartesian=None, geometry=None, breaks=()) -> "Path":
        return cls(nodes, s, tuple(rest), cartesian, geometry, tuple(np.ravel(breaks).tolist()))

    @classmethod
    def from_spline(cls, spline, segments: int) -> "Path":
        """The path of a scipy piecewise polynomial in ``s`` (``CubicSpline``, ``PPoly``,
        ``BSpline`` of joint coordinates): ``segments`` equal intervals over its range, the
        spline itself as the exact geometry, its interior knots as ``breaks``."""
        x = np.asarray(getattr(spline, "x", getattr(spline, "t", None)), float)
        if x.ndim != 1 or x.size < 2 or not callable(spline) or not hasattr(spline, "derivative"):
            raise ValueError(f"spline={spline!r}: a scipy CubicSpline, PPoly or BSpline of the joint coordinates.")
        lo, hi = float(x[0]), float(x[-1])
        if isinstance(spline, __import__("scipy.interpolate", fromlist=["BSpline"]).BSpline):
            k = int(spline.k)
            lo, hi = float(x[k]), float(x[-k - 1])
        s = np.linspace(lo, hi, _check_segments(segments) + 1)
        d1, d2 = spline.derivative(1), spline.derivative(2)

        def geometry(t):
            t = np.asarray(t, float)
            q, qs, qss = spline(t), d1(t), d2(t)
            return (q.reshape(t.size, -1), qs.reshape(t.size, -1), qss.reshape(t.size, -1))

        geometry.smooth_between_breaks = True  # a polynomial between its knots: no check needed
        inner = np.unique(x[(x > lo) & (x < hi)])
        return cls(geometry(s)[0], s, (), None, geometry, tuple(inner.tolist()))

    @property
    def segments(self) -> int:
        """Number of intervals, ``s + 1``."""
        return self.nodes.shape[0] - 1


class PathGeometry:
    """``q(s)``, ``q'(s)``, ``q''(s)`` of a :class:`Path` between its nodes: the cubic spline
    (not-a-knot) through the nodes of every rest-to-rest piece (a reversal is a kink).

    :param path: the path.
    :param end_speed: the path speed required at the last node (kept for the certificate).
    """

    def __init__(self, path: Path, end_speed: float = 0.0):
        self.path = path
        self.end_speed = float(end_speed)
        m = path.segments
        self.cuts = np.array([0, *path.rest, m])
        self.exact = path.geometry
        # splines in sigma = (s - s_0) / L: no overflow at extreme scales of s
        self.s0, self.L = float(path.s[0]), float(path.s[-1] - path.s[0])
        self.splines = []
        if self.exact is None:
            from scipy.interpolate import CubicSpline

            sig = (path.s - self.s0) / self.L
            self.splines = [CubicSpline(sig[a:b + 1], path.nodes[a:b + 1], axis=0, bc_type="not-a-knot")
                            for a, b in zip(self.cuts[:-1], self.cuts[1:])]

    def _piece(self, seg):
        return np.searchsorted(self.cuts, seg, side="right") - 1

    def at(self, seg, s):
        """Geometry at path parameters ``s`` (any shape) of segments ``seg`` (same shape):
        three arrays of shape ``s.shape + (n,)``."""
        s = np.asarray(s, float)
        if self.exact is not None:
            shape = s.shape + (self.path.nodes.shape[1],)
            q, qs, qss = self.exact(s.ravel())
            return (np.asarray(q, float).reshape(shape), np.asarray(qs, float).reshape(shape),
                    np.asarray(qss, float).reshape(shape))
        seg = np.broadcast_to(np.asarray(seg), s.shape)
        sig = (s - self.s0) / self.L
        L = self.L
        if len(self.splines) == 1:
            sp = self.splines[0]
            return sp(sig), sp(sig, 1) / L, sp(sig, 2) / L / L
        piece = np.minimum(self._piece(seg), len(self.splines) - 1)
        n = self.path.nodes.shape[1]
        out = [np.empty(s.shape + (n,)) for _ in range(3)]
        for p, sp in enumerate(self.splines):
            sel = piece == p
            if np.any(sel):
                for d in range(3):
                    out[d][sel] = sp(sig[sel], d) / L**d
        return tuple(out)

    def points(self, theta):
        """Geometry at the fractions ``theta`` (shape (J,)) of every segment, flattened to
        (m J, n) segment by segment (kept for the last grid asked for)."""
        key = tuple(np.asarray(theta, float).tolist())
        if getattr(self, "_cache_key", None) == key:
            return self._cache
        self._cache = self._points(theta)
        self._cache_key = key
        return self._cache

    def _points(self, theta):
        ps = self.path.s
        theta = np.asarray(theta, float)
        s = (ps[:-1, None] + (ps[1:] - ps[:-1])[:, None] * theta[None, :]).ravel()
        if self.exact is not None:  # no segment indices needed
            return self.at(None, s)
        return self.at(np.repeat(np.arange(self.path.segments), theta.size), s)


# a cubic's interpolation of q'' through 4 of 13 equally spaced points of a segment, at the
# points between them: (weights, fitted points, predicted points) for the whole segment and
# each half.  A smooth q'' misses by O(h^4) (16 times less on a half); a kink by O(h) (2 times)
def _cubic_weights(fit, at):
    V = np.vander(np.asarray(fit, float), 4, increasing=True)
    return np.vander(np.asarray(at, float), 4, increasing=True) @ np.linalg.inv(V)


_BREAK_GRID = np.linspace(0.0, 1.0, 13)
_BREAK_TESTS = tuple((_cubic_weights(f, p), np.array(f), np.array(p)) for f, p in
                     (((0, 4, 8, 12), (2, 6, 10)), ((0, 2, 4, 6), (1, 3, 5)), ((3, 5, 7, 9), (4, 6, 8)),
                      ((6, 8, 10, 12), (7, 9, 11))))


_BREAK_W = np.ascontiguousarray([w for w, _, _ in _BREAK_TESTS])  # (tests, 3 predicted, 4 fitted)
_BREAK_F = np.ascontiguousarray([f for _, f, _ in _BREAK_TESTS], np.int64)
_BREAK_P = np.ascontiguousarray([p for _, _, p in _BREAK_TESTS], np.int64)


@njit(cache=True)
def _cubic_misses(qs, qss, h, W, F, P, out):
    """``out[t, i]``: the largest miss of test ``t``'s cubic (weights ``W[t]`` from the points
    ``F[t]`` to the points ``P[t]``) on segment ``i``, over the joints, for ``q''`` and for
    ``q'`` over the segment's length ``h[i]`` (both in units of ``q''``)."""
    m, _, n = qs.shape
    for t in range(W.shape[0]):
        for i in range(m):
            worst = 0.0
            for j in range(W.shape[1]):
                for k in range(n):
                    p2 = 0.0
                    p1 = 0.0
                    for f in range(W.shape[2]):
                        p2 += W[t, j, f] * qss[i, F[t, f], k]
                        p1 += W[t, j, f] * qs[i, F[t, f], k]
                    worst = max(worst, abs(p2 - qss[i, P[t, j], k]), abs(p1 - qs[i, P[t, j], k]) / h[i])
            out[t, i] = worst


def undeclared_break(path: Path, rtol: float = 1e-9):
    """Where a path's given ``geometry`` is not smooth inside a segment (a kink or a jump of
    ``q''`` or ``q'`` that no declared break or node accounts for), ``(segment, s)``; None if
    nowhere.

    Per segment, ``q'`` and ``q''`` at 13 equally spaced points; a cubic through 4 of them
    predicts the others on the whole segment and on each half (the first, the middle, the
    last).  A smooth geometry misses by
    O(h^4), 16 times less on a half; a kink of ``q''`` (a spline's knot) by O(h), about half as
    much on the half that holds it.  A segment is flagged where a half's miss is above 1/6 of
    the whole's and above ``rtol`` of the path's scale (its largest ``|q''|`` and ``|q'| / L``;
    ``q'`` misses count divided by the segment's length) and well above rounding.
    Geometries that declare themselves smooth between their breaks (``Path.from_spline``'s,
    the built-in lines and arcs: attribute ``smooth_between_breaks``) and segments next to a
    declared break (where the geometry's value at the node is one side's) are not checked."""
    geo = path.geometry
    if geo is None or getattr(geo, "smooth_between_breaks", False):
        return None
    s = path.s
    m = path.segments
    L = float(s[-1] - s[0])
    near_break = np.zeros(m, bool)
    for b in path.breaks:
        i = int(np.argmin(np.abs(s - b)))
        near_break[max(i - 1, 0):i + 1] = True
    found = None
    chunk = 4096  # segments at a time: memory bounded at any number of segments
    scale = None
    for lo in range(0, m, chunk):
        hi = min(lo + chunk, m)
        h = np.diff(s[lo:hi + 1])[:, None]
        pts = (s[lo:hi, None] + h * _BREAK_GRID[None, :]).ravel()
        with np.errstate(all="ignore"):
            out = geo(pts)
            qs, qss = (np.asarray(v, float).reshape(hi - lo, _BREAK_GRID.size, -1) for v in out[1:3])
        if not (np.all(np.isfinite(qs)) and np.all(np.isfinite(qss))):
            return None  # the solver's own checks name non-finite geometry
        if scale is None:  # (the first chunk's; a path's scale does not change much along it)
            scale = float(np.abs(qss).max() + np.abs(qs).max() / L)
            if not scale > 0.0:
                return None
        floor = np.maximum(rtol * scale, 1e4 * np.finfo(float).eps * (np.abs(qss).max() + np.abs(qs).max() / h))
        miss = np.empty((len(_BREAK_TESTS), hi - lo))
        _cubic_misses(np.ascontiguousarray(qs), np.ascontiguousarray(qss), np.ravel(h), _BREAK_W, _BREAK_F, _BREAK_P,
                      miss)
        whole, halves = miss[0], miss[1:]
        half = halves.max(axis=0)
        bad = (half > whole / 6.0) & (half > floor.ravel()) & ~near_break[lo:hi]
        if bad.any():
            i = int(np.argmax(np.where(bad, half, -np.inf)))
            side = (0.25, 0.5, 0.75)[int(np.argmax(halves[:, i]))]
            found = lo + i, float(s[lo + i] + side * (s[lo + i + 1] - s[lo + i]))
            break
    return found


class _RefinedGeometry(PathGeometry):
    """The geometry of a path whose nodes were refined (:func:`refine_near_rest`): the same
    curve as the original path's, evaluated through its geometry (so no re-spline moves it)."""

    def __init__(self, path: Path, base: PathGeometry, parent_segment: np.ndarray):
        self.path = path
        self.end_speed = base.end_speed
        self.base = base
        self.parent = np.asarray(parent_segment, np.intp)
        self.exact = base.exact
        self.cuts = np.array([0, *path.rest, path.segments])
        self.splines = base.splines
        self.s0, self.L = base.s0, base.L

    def at(self, seg, s):
        if self.exact is not None:
            return self.base.at(None, s)
        return self.base.at(self.parent[np.asarray(seg, np.intp)], s)


def refine_near_rest(path: Path, geometry: PathGeometry, start_rest: bool = True, end_rest: bool = True):
    """Nodes added next to the rest nodes of ``path`` where they are coarser than a grading
    towards the rest; ``None`` if none are needed, else ``(path, geometry, node_index)``: the
    refined path (the same curve, every original node kept), its geometry, and the indices
    of the original nodes among the new ones.

    Why: next to a rest the speed grows like the square root of the distance, and a force
    linear in the velocity (damping) then puts a ``d^{3/2}`` term into ``x = sd^2``, which the
    segments' quadratics do not hold: on equally spaced nodes the time is then only
    first-order accurate (1.6e-3 slow at 200 segments on a damped 1-DOF system).  The
    profile is the one of ``SlidingMass.waypoint_path``'s smoothstep grading: on a
    rest-to-rest piece of length ``L`` with ``N`` segments, the points ``d_j = 3 L (j / N)^2``
    from each rest, spaced ``6 L j / N^2``, where that is finer than ``L / N``; a point is added
    only where the segment holding it is over 1.5 times that spacing (a graded path gets
    none).  About N / 12 nodes per rest end on an equally spaced path."""
    s = np.asarray(path.s, float)
    m = path.segments
    cuts = [0, *path.rest, m]
    add = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        ends = []
        if a > 0 or start_rest:
            ends.append((s[a], 1.0))
        if b < m or end_rest:
            ends.append((s[b], -1.0))
        L, N = s[b] - s[a], b - a
        j = np.arange(1, max(int(N // 6), 0) + 1)
        d = 3.0 * L * (j / N) ** 2
        w = 6.0 * L * j / (N * N)
        keep = (w < L / N) & (d < 0.5 * L)
        d, w = d[keep], w[keep]
        for s_end, sign in ends:
            pts = s_end + sign * d
            k = np.clip(np.searchsorted(s, pts, side="right") - 1, a, b - 1)
            seg_len = s[k + 1] - s[k]
            gap = np.minimum(pts - s[k], s[k + 1] - pts)
            ok = (seg_len > 1.5 * w) & (gap > 0.25 * w)
            add.append(pts[ok])
    new = np.concatenate(add) if add else np.empty(0)
    return with_nodes(path, geometry, new) if new.size else None


def refine_at_reversals(path: Path, geometry: PathGeometry, joints, theta, qs=None):
    """Nodes added where a joint of ``joints`` reverses inside a segment (its ``q'(s)``
    changes sign between two of the points ``theta`` of the segment, located by ``brentq``);
    ``None`` if there is none, else as :func:`refine_near_rest`.

    Why: Coulomb friction ``c sign(qd)`` jumps by ``2 c`` where a joint reverses, and a jump
    inside a segment is what its smooth force model does not hold: on a random 2R line with
    friction up to 0.3 of the torque range the time was 3.2e-3 slow at 200 segments and
    erratic in N (5.1e-4 at 400, 1.4e-3 at 800).  With a node there the forces are smooth on
    every segment, and each segment takes its friction from inside itself.  ``qs``: ``q'``
    at the points ``theta`` of every segment, shape (m len(theta), n), if known already."""
    from scipy.optimize import brentq

    joints = np.asarray(joints, np.intp)
    if not joints.size:
        return None
    s = np.asarray(path.s, float)
    m = path.segments
    th = np.asarray(theta, float)
    pts = (s[:-1, None] + (s[1:] - s[:-1])[:, None] * th[None, :])
    if qs is None:
        qs = geometry.at(np.repeat(np.arange(m)[:, None], th.size, 1), pts)[1]
    qs = np.asarray(qs, float).reshape(m, th.size, -1)[..., joints]  # (m, P, k)
    if not np.any(qs[:, :-1] * qs[:, 1:] <= 0.0):
        return None
    new = []
    # a zero exactly at an interior point with a change of sign across it (a symmetric path
    # at its middle): the node goes there
    for i, j, k in zip(*np.nonzero((qs[:, 1:-1] == 0.0) & (qs[:, :-2] * qs[:, 2:] < 0.0))):
        new.append(pts[i, j + 1])
    for i, j, k in zip(*np.nonzero(qs[:, :-1] * qs[:, 1:] < 0.0)):
        a, b = pts[i, j], pts[i, j + 1]
        f = lambda x, i=i, k=k: float(geometry.at(np.array([i]), np.array([x]))[1][0, joints[k]])  # noqa: E731
        r = brentq(f, a, b, xtol=1e-15 * max(1.0, abs(b)), rtol=4 * np.finfo(float).eps)
        h = s[i + 1] - s[i]
        if min(r - s[i], s[i + 1] - r) > 1e-9 * h:  # else the node is there already
            new.append(r)
    return with_nodes(path, geometry, np.array(new)) if new else None


def with_nodes(path: Path, geometry: PathGeometry, new_s):
    """``path`` with nodes added at the path parameters ``new_s`` (inside its range, off its
    nodes): ``(path, geometry, node_index)``, the same curve (evaluated through ``geometry``;
    the new path keeps ``path.geometry`` where it has one), every original node kept to the
    bit, ``node_index`` their indices among the new ones."""
    s = np.asarray(path.s, float)
    m = path.segments
    s_new = np.unique(np.concatenate([s, np.asarray(new_s, float)]))
    node_index = np.searchsorted(s_new, s)
    parent = np.searchsorted(s, s_new[:-1], side="right") - 1  # the original segment of each new one
    q = geometry.at(np.concatenate([parent, [m - 1]]), s_new)[0]
    q[node_index] = path.nodes  # the original nodes to the bit
    rest = tuple(int(node_index[r]) for r in path.rest)
    cart = None
    if path.cartesian is not None:  # for plots: linear between the given nodes
        c = np.asarray(path.cartesian, float)
        cart = np.stack([np.interp(s_new, s, c[:, k]) for k in range(c.shape[1])], -1)
    # an exact geometry is the same curve on the new nodes (it takes s alone)
    refined = Path(q, s_new, rest, cart, path.geometry, path.breaks)
    return refined, _RefinedGeometry(refined, geometry, parent), node_index


# --------------------------------------------------------------------------- mass
@dataclass(frozen=True)
class SlidingMass(MechanicalSystem):
    """A point mass on a straight line (Example 380, Exercises 7-10).

    ``m xdd = f - mu m g sign(xd) - c xd - k x``; at rest Coulomb friction holds the
    mass while ``|f - k x| <= mu m g`` (static and kinetic coefficients are equal).

    :param mass: m [kg], > 0.
    :param force_limits: (low, high) bounds of the control force f [N]; low < 0 < high.
    :param distance: l [m], the rest-to-rest displacement from x = 0 (either sign).
    :param mu: Coulomb friction coefficient [-], >= 0.
    :param damping: viscous coefficient c [N s/m], >= 0.
    :param stiffness: spring to the wall k [N/m], >= 0 (its rest length at x = 0).
    :param g: gravitational acceleration [m/s^2], > 0.
    """

    mass: float = 1.0
    force_limits: tuple[float, float] = (-10.0, 10.0)
    distance: float = 10.0
    mu: float = 0.0
    damping: float = 0.0
    stiffness: float = 0.0
    g: float = 9.81
    n_dof: int = field(default=1, init=False, repr=False)

    def __post_init__(self):
        for name in ("mass", "distance", "mu", "damping", "stiffness", "g"):
            _finite(name, getattr(self, name))
        if self.mass <= 0:
            raise ValueError(f"mass={self.mass} must be positive (kg).")
        if self.g <= 0:
            raise ValueError(f"g={self.g} must be positive (m/s^2).")
        for name in ("mu", "damping", "stiffness"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)} must be >= 0.")
        lim = _check_limits("force_limits", self.force_limits)
        if lim.shape[0] != 1:
            raise ValueError(f"force_limits={self.force_limits!r}: the mass has one actuator; pass "
                             "one (low, high) pair, e.g. (-10, 10).")
        lim = lim[0]
        if not (lim[0] < 0.0 < lim[1]):
            raise ValueError(
                f"force_limits={tuple(self.force_limits)} must bracket zero (low < 0 < high) "
                "for a rest-to-rest motion."
            )
        if self.distance == 0.0:
            raise ValueError("distance=0 is a zero-length path; pass a nonzero distance (m).")
        fric = self.mu * self.mass * self.g
        push = lim[1] if self.distance > 0 else -lim[0]
        if push <= fric:
            raise ValueError(
                f"the force limit {push} N in the direction of motion does not exceed the "
                f"friction mu*m*g = {fric:.6g} N: the mass cannot start; raise the limit or "
                "lower mu."
            )

    @property
    def limits(self) -> np.ndarray:
        return np.array([self.force_limits], dtype=float)

    def mass_matrix(self, q):
        q = np.asarray(q, float)
        return np.full(q.shape[:-1] + (1, 1), self.mass)

    def bias_forces(self, q, qd):
        return self.damping * np.asarray(qd, float) + self.stiffness * np.asarray(q, float)

    def coulomb(self, q):
        return np.full(np.shape(q), self.mu * self.mass * self.g)

    def default_path(self, segments: int, grid: str = "graded") -> Path:
        return self.waypoint_path([0.0, self.distance], segments, grid)

    def waypoint_path(self, waypoints: Sequence[float], segments: int, grid: str = "graded") -> Path:
        """Rest-to-rest through ``waypoints`` (Exercise 8: P1 -> P2 -> P3).

        The mass must stop at every waypoint where the direction reverses; the
        ``segments`` intervals are shared out in proportion to the legs' lengths (exactly
        ``segments`` in all), each leg's nodes graded towards its ends (``grid="uniform"``:
        equally spaced, as in the chapter).  The path parameter ``s`` is the distance
        travelled [m].
        """
        if grid not in ("graded", "uniform"):
            raise ValueError(f'grid={grid!r}: use "graded" or "uniform".')
        w = np.asarray(waypoints, dtype=float)
        if w.ndim != 1 or w.size < 2 or not np.all(np.isfinite(w)):
            raise ValueError(f"waypoints={waypoints!r}: need at least two finite positions.")
        legs = np.diff(w)
        if np.any(legs == 0):
            raise ValueError(f"waypoints={list(w)} repeat a position; remove the repeat.")
        segments = _check_segments(segments, minimum=2 * legs.size)
        # exactly `segments` in all, at least 2 per leg, the rest by largest remainder
        ideal = segments * np.abs(legs) / np.abs(legs).sum()
        share = np.maximum(2, np.floor(ideal)).astype(int)
        order = np.argsort(-(ideal - np.floor(ideal)), kind="stable")
        k = 0
        while share.sum() < segments:  # largest remainders first
            share[order[k % legs.size]] += 1
            k += 1
        while share.sum() > segments:
            share[int(np.argmax(share - ideal))] -= 1
        nodes, s_par, rest = [w[:1]], [np.zeros(1)], []
        s0 = 0.0
        for k, (a, b, m) in enumerate(zip(w[:-1], w[1:], share)):
            # nodes graded quadratically towards both rests of a leg (smoothstep): there
            # the speed grows like sqrt(distance), and with damping a uniform grid would
            # make the time first-order accurate only (second order on this grid)
            sig = np.linspace(0.0, 1.0, m + 1)[1:]
            frac = sig * sig * (3.0 - 2.0 * sig) if grid == "graded" else sig
            nodes.append(a + (b - a) * frac)
            s_par.append(s0 + abs(b - a) * frac)
            s0 += abs(b - a)
            if k < legs.size - 1:
                rest.append(sum(len(n) for n in nodes) - 1)
        # Rest is needed only where the direction reverses; a waypoint passed in the
        # same direction does not have to stop.
        rest = [r for r, k in zip(rest, range(legs.size - 1)) if legs[k] * legs[k + 1] < 0]
        return Path.from_nodes(np.concatenate(nodes), np.concatenate(s_par), rest)


#: the largest length, mass and gravity an arm takes: beyond it the squares and products of
#: the equations of motion leave floating point (a typo, not a robot)
ARM_SCALE = 1e6


def _check_arm(arm, positive) -> None:
    """The checks every arm dataclass needs: ``positive`` fields > 0, ``g >= 0``, one
    (low, high) pair per joint in ``torque_limits`` (stored as a tuple of tuples)."""
    for name in positive:
        if not 0 < _finite(name, getattr(arm, name)) <= ARM_SCALE:
            raise ValueError(f"{name}={getattr(arm, name)} must be positive and at most {ARM_SCALE:g} (SI units).")
    if not 0 <= _finite("g", arm.g) <= ARM_SCALE:
        raise ValueError(f"g={arm.g} must be >= 0 and at most {ARM_SCALE:g} m/s^2.")
    lim = _check_limits("torque_limits", arm.torque_limits)
    if lim.shape[0] != arm.n_dof:
        raise ValueError(f"torque_limits={arm.torque_limits!r}: need {arm.n_dof} (low, high) pairs.")
    object.__setattr__(arm, "torque_limits", tuple(map(tuple, lim.tolist())))


MAX_SEGMENTS = 10_000_000  # a solve takes about 1 kB of memory per segment (1 GB at 10^6)


def _check_segments(segments, minimum: int = 2) -> int:
    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)):
        raise ValueError(f"segments={segments!r} must be an integer >= {minimum}.")
    if segments < minimum:
        raise ValueError(f"segments={segments} is too few; use at least {minimum}.")
    if segments > MAX_SEGMENTS:
        raise ValueError(f"segments={segments} is more than {MAX_SEGMENTS:,} (a solve takes about 1 kB of memory "
                         "per segment); the time converges at second order: 10^4 segments give it to about 1e-7, 10^5 to 1e-8.")
    return int(segments)


# --------------------------------------------------------------------------- 2R arm
def two_link_terms(th, ph, thd, phd, m1, m2, l1, l2, g):
    """The 2R equations of motion, the only copy (eq. 14.118-14.120, eq. 14.120 corrected: docs/method.md).

    Works elementwise on floats and on numpy arrays, and compiles with numba (the
    environments' integrator uses the compiled twin of this very function).
    Returns ``(A, B, F, hP, hQ)``: the mass matrix ``[[A, B], [B, F]]`` and the
    velocity and gravity torques, so that ``P = A thdd + B phdd + hP`` and
    ``Q = B thdd + F phdd + hQ``.
    """
    c2 = np.cos(ph)
    h = m2 * l1 * l2 * np.sin(ph)
    A = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2)
    B = m2 * (l2 * l2 + l1 * l2 * c2)
    F = m2 * l2 * l2 + 0.0 * c2
    N = m2 * g * l2 * np.cos(th + ph)
    M = (m1 + m2) * g * l1 * np.cos(th) + N
    hP = -2.0 * h * thd * phd - h * phd * phd + M
    hQ = h * thd * thd + N
    return A, B, F, hP, hQ


def two_link_ik(X, Y, c2, l1, l2, sgn):
    """Joint angles ``(theta, phi)`` reaching ``(X, Y)``, given ``c2 = cos phi`` (from the
    law of cosines, ``|c2| <= 1``) and the elbow ``sgn`` (-1 up, +1 down); floats, arrays,
    or compiled by numba alike."""
    s2 = np.sqrt(np.maximum(1.0 - c2 * c2, 0.0)) * sgn
    return np.arctan2(Y, X) - np.arctan2(l2 * s2, l1 + l2 * c2), np.arctan2(s2, c2)


def two_link_path_rates(c1, s1, c12, s12, dX, dY, ddX, ddY, l1, l2):
    """Joint rates along a Cartesian curve: ``q' = J^-1 X'`` and ``q'' = J^-1 (X'' - J' q')``
    (``J' = dJ/ds``) at the pose with ``cos, sin`` of ``theta`` and of ``theta + phi``,
    returned as ``(q'_0, q'_1, q''_0, q''_1)``; floats, arrays, or compiled by numba alike.
    ``det J = l1 l2 sin(phi)``: nonzero off the singular poses."""
    j00, j01, j10, j11 = -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12
    det = j00 * j11 - j01 * j10
    w0 = (j11 * dX - j01 * dY) / det
    w1 = (j00 * dY - j10 * dX) / det
    w12 = w0 + w1
    r0 = ddX - (-l1 * c1 * w0 * w0 - l2 * c12 * w12 * w12)
    r1 = ddY - (-l1 * s1 * w0 * w0 - l2 * s12 * w12 * w12)
    return w0, w1, (j11 * r0 - j01 * r1) / det, (j00 * r1 - j10 * r0) / det


def two_link_tip(th, ph, l1, l2):
    """Tip position (X, Y) of the 2R; floats, arrays, or compiled by numba alike."""
    return l1 * np.cos(th) + l2 * np.cos(th + ph), l1 * np.sin(th) + l2 * np.sin(th + ph)


def two_link_tip_velocity(th, ph, thd, phd, l1, l2):
    """Tip velocity (dX/dt, dY/dt) of the 2R at joint rates ``(thd, phd)``: ``J(q) qd``;
    floats, arrays, or compiled by numba alike."""
    s1, s12 = np.sin(th), np.sin(th + ph)
    c1, c12 = np.cos(th), np.cos(th + ph)
    return -(l1 * s1 + l2 * s12) * thd - l2 * s12 * phd, (l1 * c1 + l2 * c12) * thd + l2 * c12 * phd


_MIN_SIN_PHI = 1e-3  # |sin phi| below this on a Cartesian path: a singular pose, rejected


def _check_grid(grid: str) -> str:
    if grid not in ("graded", "uniform"):
        raise ValueError(f'grid={grid!r}: use "graded" (nodes denser where the joints move fast) or '
                         '"uniform" (equally spaced in s, as in the chapter).')
    return grid


def joint_graded_s(s, qs, qss=None) -> np.ndarray:
    """Node parameters for a path whose joint-space derivatives at the nodes ``s``
    (increasing) are ``qs = dq/ds`` and ``qss = d2q/ds2`` (each shape (len(s), n)): the same
    count from ``s[0]`` to ``s[-1]``, spaced so that every segment holds an equal share of
    ``int w ds`` (the trapezoidal rule on the given nodes, linear between them), with

        w = 1/3 + |q'| / (3 mean|q'|) + sqrt|q''| / (3 mean sqrt|q''|)

    a third equal spacing in ``s``, a third equal spacing in joint-space arc length, a third
    the node density that is optimal for piecewise-linear interpolation of ``q(s)``
    (proportional to ``sqrt|q''|``).  Without ``qss``: ``w = 1/2 + |q'| / (2 mean|q'|)``.

    Where a Cartesian path nears a singular pose the joint rates and curvatures grow many
    times their mean over a short stretch; equal spacing in ``s`` leaves that stretch to a few
    segments, and the discretization error there dominates.  On 40 random 2R lines and arcs
    passing within 0.04-0.2 % of the reach of the stretched-out or folded pose, against
    ftsolver at 6400 segments, at 400 segments (``results/node_grading.md``): equal spacing
    median 2.2e-4, worst 8.6e-3; without the curvature term median 7.0e-5, worst 7.9e-4; ``w``
    median 3.0e-5, worst 2.8e-4 (at 200 segments 1 of 40 above 1e-3, was 4; equally spaced 18).
    The equal-spacing third keeps a third of the uniform density everywhere: pure joint arc
    length under-resolves stretches where the joints nearly stop and the forces still change."""
    s = np.ascontiguousarray(s, dtype=float)
    qs = np.ascontiguousarray(qs, dtype=float)
    if s.ndim != 1 or qs.shape[0] != s.size or s.size < 2:
        raise ValueError(f"s (shape {s.shape}) and qs (shape {qs.shape}): one row of qs per node.")
    qs = qs.reshape(s.size, -1)
    if qss is None:
        qss = np.zeros_like(qs)
        curv = False
    else:
        qss = np.ascontiguousarray(qss, dtype=float)
        if qss.shape[0] != s.size:
            raise ValueError(f"qss (shape {qss.shape}): one row per node, like qs (shape {qs.shape}).")
        qss = qss.reshape(s.size, -1)
        curv = True
    out = np.empty_like(s)
    if not _graded_kernel(s, qs, qss, curv, out):
        return s  # no joint motion, or not finite: equal spacing
    return out


@njit(cache=True)
def _norms(x):
    v = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        acc = 0.0
        for k in range(x.shape[1]):
            acc += x[i, k] * x[i, k]
        v[i] = math.sqrt(acc)
    return v


@njit(cache=True)
def _trap_mean(v, s):
    total = 0.0
    for i in range(s.size - 1):
        total += 0.5 * (v[i] + v[i + 1]) * (s[i + 1] - s[i])
    return total / (s[s.size - 1] - s[0])


@njit(cache=True)
def _graded_kernel(s, qs, qss, curv, out):
    m = s.size
    v = _norms(qs)
    mean = _trap_mean(v, s)
    if not (mean > 0.0 and mean < math.inf):
        return False
    w = np.empty(m)
    if curv:
        r = np.sqrt(_norms(qss))
        mr = _trap_mean(r, s)
        if not (mr < math.inf):
            return False
        for i in range(m):
            w[i] = (1.0 + v[i] / mean + (r[i] / mr if mr > 0.0 else 1.0)) / 3.0
    else:
        for i in range(m):
            w[i] = 0.5 + 0.5 * v[i] / mean
    W = np.empty(m)  # the cumulative weight, trapezoidal
    W[0] = 0.0
    for i in range(m - 1):
        W[i + 1] = W[i] + 0.5 * (w[i] + w[i + 1]) * (s[i + 1] - s[i])
    j = 0
    out[0] = s[0]
    for k in range(1, m - 1):  # invert W at equal shares
        target = W[m - 1] * k / (m - 1)
        while W[j + 1] < target:
            j += 1
        out[k] = s[j] + (s[j + 1] - s[j]) * (target - W[j]) / (W[j + 1] - W[j])
    out[m - 1] = s[m - 1]
    for k in range(m - 1):
        if not out[k + 1] > out[k]:
            return False
    return True

# compiled twins of the model's functions above (the same source), and the loops over the
# points of a path that the solver runs on them
_terms_c = njit(cache=True)(two_link_terms)
_rates_c = njit(cache=True)(two_link_path_rates)


@njit(cache=True)
def _unwrap(p):
    """``np.unwrap(p)`` of a 1-d array (period 2 pi), compiled: numpy's own rule, step by step."""
    out = np.empty_like(p)
    if p.shape[0] == 0:
        return out
    two_pi = 2.0 * math.pi
    out[0] = p[0]
    corr = 0.0
    for i in range(1, p.shape[0]):
        dd = p[i] - p[i - 1]
        ddmod = (dd + math.pi) % two_pi - math.pi
        if ddmod == -math.pi and dd > 0.0:
            ddmod = math.pi
        if abs(dd) >= math.pi:
            corr += ddmod - dd
        out[i] = p[i] + corr
    return out


@njit(cache=True)
def _arm_geometry_kernel(xy, dxy, ddxy, th_near, chain, l1, l2, sgn, q, qs, qss):
    """:meth:`TwoLinkArm.cartesian_geometry` point by point, theta on the branch nearest
    ``th_near`` (with ``chain``: the first point's ``th_near[0]``, then the previous point's
    theta, as ``np.unwrap`` from the first).  ``dxy``, ``ddxy``: one row per point, or one
    row for all.  Returns -1, or the first point outside the workspace."""
    two_pi = 2.0 * math.pi
    one_d, one_dd = dxy.shape[0] == 1, ddxy.shape[0] == 1
    for p in range(xy.shape[0]):
        X, Y = xy[p, 0], xy[p, 1]
        pd = 0 if one_d else p
        pdd = 0 if one_dd else p
        if (p > 0 and X == xy[p - 1, 0] and Y == xy[p - 1, 1] and (chain or th_near[p] == th_near[p - 1])
                and (one_d or (dxy[p, 0] == dxy[p - 1, 0] and dxy[p, 1] == dxy[p - 1, 1]))
                and (one_dd or (ddxy[p, 0] == ddxy[p - 1, 0] and ddxy[p, 1] == ddxy[p - 1, 1]))):
            # the point before once more (a segment's end is the next one's start): the same
            # arithmetic on the same numbers, so its result
            for k in range(2):
                q[p, k], qs[p, k], qss[p, k] = q[p - 1, k], qs[p - 1, k], qss[p - 1, k]
            continue
        c2 = (X * X + Y * Y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        if not abs(c2) <= 1.0:
            return p
        # two_link_ik without its trigonometry: with k = (l1 + l2 c2, l2 s2) the tip is
        # R(theta) k, so cos and sin of theta follow from (X, Y) by one rotation (theta's
        # branch is th_near's here; inverse_kinematics keeps two_link_ik's, which the
        # environments observe)
        s2 = math.sqrt(max(1.0 - c2 * c2, 0.0)) * sgn
        k1, k2 = l1 + l2 * c2, l2 * s2
        r2 = k1 * k1 + k2 * k2
        c1, s1 = (X * k1 + Y * k2) / r2, (Y * k1 - X * k2) / r2
        th, ph = math.atan2(s1, c1), math.atan2(s2, c2)
        near = q[p - 1, 0] if chain and p > 0 else th_near[p]
        th += two_pi * math.floor((near - th) / two_pi + 0.5)
        w0, w1, a0, a1 = _rates_c(c1, s1, c1 * c2 - s1 * s2, s1 * c2 + c1 * s2, dxy[pd, 0], dxy[pd, 1],
                                  ddxy[pdd, 0], ddxy[pdd, 1], l1, l2)
        q[p, 0], q[p, 1] = th, ph
        qs[p, 0], qs[p, 1] = w0, w1
        qss[p, 0], qss[p, 1] = a0, a1
    return -1


@njit(cache=True)
def _line_xy(a0, a1, d0, d1, s):
    """The points ``a + d s`` of a line at the parameters ``s``, shape (len(s), 2): ``_Line``'s
    arithmetic (one multiply, one add), so the same points to the bit."""
    xy = np.empty((s.shape[0], 2))
    for i in range(s.shape[0]):
        xy[i, 0] = a0 + d0 * s[i]
        xy[i, 1] = a1 + d1 * s[i]
    return xy


@njit(cache=True)
def _line_nodes_kernel(a0, a1, d0, d1, s, l1, l2, sgn, min_sin_phi):
    """:meth:`TwoLinkArm.line`'s graded nodes in one compiled pass: the Python route's kernels
    in its order on the same arithmetic, so the same nodes to the bit (``tests/solver/test_kernels.py``).
    Returns ``(ok, s, q, xy)``; ``ok`` False where the Python route must say what is wrong
    (a point outside the workspace or a singular pose)."""
    P = s.shape[0]
    xy = _line_xy(a0, a1, d0, d1, s)
    d = np.empty((1, 2))
    d[0, 0], d[0, 1] = d0, d1
    dd = np.zeros((1, 2))
    c2 = (xy[0, 0] * xy[0, 0] + xy[0, 1] * xy[0, 1] - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    c2 = min(max(c2, -1.0), 1.0)
    s2 = math.sqrt(max(1.0 - c2 * c2, 0.0)) * sgn
    th_near = np.empty(1)  # the first node's branch as two_link_ik gives it (then chained)
    th_near[0] = math.atan2(xy[0, 1], xy[0, 0]) - math.atan2(l2 * s2, l1 + l2 * c2)
    q, qs, qss = np.empty((P, 2)), np.empty((P, 2)), np.empty((P, 2))
    if _arm_geometry_kernel(xy, d, dd, th_near, True, l1, l2, sgn, q, qs, qss) >= 0:
        return False, s, q, xy
    for i in range(P):
        if not abs(math.sin(q[i, 1])) >= min_sin_phi:
            return False, s, q, xy
    sg = np.empty(P)
    if not _graded_kernel(s, qs, qss, True, sg):
        return True, s, q, xy  # no joint motion to grade by: equal spacing
    X = _line_xy(a0, a1, d0, d1, sg)
    th_g = np.interp(sg, s, q[:, 0])
    qg = np.empty((P, 2))
    if _arm_geometry_kernel(X, d, dd, th_g, False, l1, l2, sgn, qg, qs, qss) >= 0:
        return False, s, q, xy
    for i in range(P):
        if not abs(math.sin(qg[i, 1])) >= min_sin_phi:
            return False, s, q, xy
    return True, sg, qg, X


@njit(cache=True)
def _line_points_kernel(a0, a1, d0, d1, s, node_s, node_th, l1, l2, sgn, q, qs, qss):
    """:class:`_ArmGeometry` of a line at the parameters ``s`` in one compiled pass (its
    Python route's arithmetic: the same geometry to the bit); returns -1, or the first point
    outside the workspace."""
    d = np.empty((1, 2))
    d[0, 0], d[0, 1] = d0, d1
    return _arm_geometry_kernel(_line_xy(a0, a1, d0, d1, s), d, np.zeros((1, 2)), _interp_in_order(s, node_s, node_th), False,
                                l1, l2, sgn, q, qs, qss)


@njit(cache=True)
def _interp_in_order(x, xp, fp):
    """``np.interp(x, xp, fp)`` (``xp`` increasing, held at the ends) for points that mostly come
    in order, as a segment's check points do: each point's interval found by walking on from the
    previous point's, by bisection where a point steps back or far ahead (8.5 -> 3.4 us for
    the 1000 check points of 200 segments).  The nearest branch of theta is all it picks (the
    rounding of a hint moves no angle)."""
    n = xp.shape[0]
    out = np.empty(x.shape[0])
    j = 0
    for i in range(x.shape[0]):
        v = x[i]
        if not v > xp[0]:
            out[i] = fp[0]
            continue
        if not v < xp[n - 1]:
            out[i] = fp[n - 1]
            continue
        if v < xp[j] or (j + 2 < n and v >= xp[j + 2]):
            j = np.searchsorted(xp, v, side="right") - 1
        while v >= xp[j + 1]:
            j += 1
        out[i] = fp[j] + (fp[j + 1] - fp[j]) * (v - xp[j]) / (xp[j + 1] - xp[j])
    return out


@njit(cache=True)
def _arm_path_terms_kernel(q, qs, qss, m1, m2, l1, l2, g, a, b, c):
    """:meth:`TwoLinkArm.path_terms` point by point."""
    for p in range(q.shape[0]):
        if (p > 0 and q[p, 0] == q[p - 1, 0] and q[p, 1] == q[p - 1, 1] and qs[p, 0] == qs[p - 1, 0]
                and qs[p, 1] == qs[p - 1, 1] and qss[p, 0] == qss[p - 1, 0] and qss[p, 1] == qss[p - 1, 1]):
            for k in range(2):  # the point before once more (a segment's end is the next one's start)
                a[p, k], b[p, k], c[p, k] = a[p - 1, k], b[p - 1, k], c[p - 1, k]
            continue
        A, B, F, hP, hQ = _terms_c(q[p, 0], q[p, 1], qs[p, 0], qs[p, 1], m1, m2, l1, l2, g)
        _, _, _, gP, gQ = _terms_c(q[p, 0], q[p, 1], 0.0, 0.0, m1, m2, l1, l2, g)
        a[p, 0] = A * qs[p, 0] + B * qs[p, 1]
        a[p, 1] = B * qs[p, 0] + F * qs[p, 1]
        b[p, 0] = A * qss[p, 0] + B * qss[p, 1] + hP - gP
        b[p, 1] = B * qss[p, 0] + F * qss[p, 1] + hQ - gQ
        c[p, 0], c[p, 1] = gP, gQ


@njit(cache=True)
def _arm_inverse_dynamics_kernel(q, qd, qdd, m1, m2, l1, l2, g, out):
    """:meth:`TwoLinkArm.inverse_dynamics` point by point."""
    A = B = F = hP = hQ = 0.0
    for p in range(q.shape[0]):
        # at a node both sides' state is the same (only qdd jumps): its terms once
        if not (p > 0 and q[p, 0] == q[p - 1, 0] and q[p, 1] == q[p - 1, 1] and qd[p, 0] == qd[p - 1, 0]
                and qd[p, 1] == qd[p - 1, 1]):
            A, B, F, hP, hQ = _terms_c(q[p, 0], q[p, 1], qd[p, 0], qd[p, 1], m1, m2, l1, l2, g)
        out[p, 0] = A * qdd[p, 0] + B * qdd[p, 1] + hP
        out[p, 1] = B * qdd[p, 0] + F * qdd[p, 1] + hQ


@dataclass(frozen=True)
class TwoLinkArm(MechanicalSystem):
    """Planar 2R arm with point masses at the link tips (Example 385, eq. 14.118-14.120).

    Joint angles ``q = (theta, phi)``: ``theta`` of link 1 from the +X axis, ``phi`` of
    link 2 relative to link 1.  Gravity acts along -Y.  From the Lagrangian of the two
    tip masses (eq. 14.120's signs corrected, docs/method.md)::

        P = A thdd + B phdd + C thd phd + D phd^2 + M
        Q = B thdd + F phdd + G thd^2 + N
        A = m1 l1^2 + m2 (l1^2 + l2^2 + 2 l1 l2 cos phi),  B = m2 (l2^2 + l1 l2 cos phi)
        C = -2 m2 l1 l2 sin phi,  D = -m2 l1 l2 sin phi,  F = m2 l2^2,  G = m2 l1 l2 sin phi
        M = (m1 + m2) g l1 cos theta + m2 g l2 cos(theta + phi),  N = m2 g l2 cos(theta + phi)

    :param m1, m2: tip masses [kg].
    :param l1, l2: link lengths [m].
    :param torque_limits: ((low_P, high_P), (low_Q, high_Q)) [N m].
    :param g: gravitational acceleration [m/s^2] (0 for a horizontal arm).
    """

    m1: float = 1.0
    m2: float = 1.0
    l1: float = 1.0
    l2: float = 1.0
    torque_limits: tuple = ((-100.0, 100.0), (-100.0, 100.0))
    g: float = 9.81
    n_dof: int = field(default=2, init=False, repr=False)

    def __post_init__(self):
        _check_arm(self, ("m1", "m2", "l1", "l2"))

    @property
    def limits(self) -> np.ndarray:
        return np.array(self.torque_limits, dtype=float)

    @property
    def params(self) -> tuple:
        """(m1, m2, l1, l2, g): the argument tuple of :func:`two_link_terms`."""
        return (self.m1, self.m2, self.l1, self.l2, self.g)

    def mass_matrix(self, q):
        q = np.asarray(q, float)
        z = np.zeros_like(q[..., 0])
        A, B, F, _, _ = two_link_terms(q[..., 0], q[..., 1], z, z, *self.params)
        F = np.broadcast_to(F, np.shape(A))
        return np.stack([np.stack([A, B], -1), np.stack([B, F], -1)], -2)

    def bias_forces(self, q, qd):
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        _, _, _, hP, hQ = two_link_terms(q[..., 0], q[..., 1], qd[..., 0], qd[..., 1], *self.params)
        return np.stack([hP, hQ], -1)

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """Joint torques ``(P, Q)`` for ``qdd`` at ``(q, qd)``, shape (..., 2): one call of
        :func:`two_link_terms` (no friction)."""
        q, qd, qdd = np.asarray(q, float), np.asarray(qd, float), np.asarray(qdd, float)
        if HAVE_NUMBA and q.ndim == 2 and q.shape[1] == 2 and q.shape == qd.shape == qdd.shape:
            out = np.empty(q.shape)
            _arm_inverse_dynamics_kernel(np.ascontiguousarray(q), np.ascontiguousarray(qd),
                                         np.ascontiguousarray(qdd), self.m1, self.m2, self.l1, self.l2, self.g, out)
            return out
        A, B, F, hP, hQ = two_link_terms(q[..., 0], q[..., 1], qd[..., 0], qd[..., 1], *self.params)
        out = np.empty(np.broadcast_shapes(q.shape, qd.shape, qdd.shape))
        out[..., 0] = A * qdd[..., 0] + B * qdd[..., 1] + hP
        out[..., 1] = B * qdd[..., 0] + F * qdd[..., 1] + hQ
        return out

    def path_terms(self, q, qs, qss):
        """``(a, b, e, c)`` of :meth:`MechanicalSystem.path_terms` from two evaluations of
        :func:`two_link_terms` (at ``qd = q'`` and at rest): ``a = M q'``,
        ``b = M q'' + h(q, q') - h(q, 0)``, ``e = 0``, ``c = h(q, 0)`` (no friction)."""
        if HAVE_NUMBA:
            a, b, c = np.empty(q.shape), np.empty(q.shape), np.empty(q.shape)
            _arm_path_terms_kernel(np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qs, dtype=float),
                                   np.ascontiguousarray(qss, dtype=float), *self.params, a, b, c)
            return a, b, np.zeros(q.shape), c
        th, ph = q[:, 0], q[:, 1]
        A, B, F, hP, hQ = two_link_terms(th, ph, qs[:, 0], qs[:, 1], *self.params)
        z = np.zeros_like(th)
        _, _, _, gP, gQ = two_link_terms(th, ph, z, z, *self.params)
        a = np.empty_like(q)
        b = np.empty_like(q)
        c = np.empty_like(q)
        a[:, 0] = A * qs[:, 0] + B * qs[:, 1]
        a[:, 1] = B * qs[:, 0] + F * qs[:, 1]
        b[:, 0] = A * qss[:, 0] + B * qss[:, 1] + hP - gP
        b[:, 1] = B * qss[:, 0] + F * qss[:, 1] + hQ - gQ
        c[:, 0], c[:, 1] = gP, gQ
        return a, b, np.zeros_like(q), c

    def cartesian_geometry(self, xy, dxy, ddxy, elbow: str = "up", q_near=None):
        """Joint-space geometry of a Cartesian path: ``(q, dq/ds, d2q/ds2)`` at points
        ``xy`` with Cartesian derivatives ``dxy = dX/ds``, ``ddxy`` (each shape (P, 2)),
        exactly, from the inverse kinematics and the Jacobian (``J q' = X'``,
        ``J q'' = X'' - J' q'``, :func:`two_link_path_rates`).  ``q_near`` (shape (P, 2))
        picks the branch of ``theta`` (multiples of 2 pi) nearest to it."""
        xy = np.atleast_2d(np.asarray(xy, float))
        return self._geometry(xy, dxy, ddxy, elbow, None if q_near is None else np.asarray(q_near, float)[:, 0])

    def _geometry(self, xy, dxy, ddxy, elbow, th_near):
        """:meth:`cartesian_geometry` with ``th_near`` (shape (P,)) for the branch; None:
        :meth:`inverse_kinematics`' (two_link_ik's at the first point, then unwrapped)."""
        if HAVE_NUMBA and xy.ndim == 2 and xy.shape[0] > 0 and elbow in ("up", "down"):
            # compiled: the same two functions, one pass over the points (the solver
            # evaluates the geometry at every check point of every segment)
            chain = th_near is None
            if chain:  # the first point's branch as inverse_kinematics gives it
                X, Y = float(xy[0, 0]), float(xy[0, 1])
                c2 = (X * X + Y * Y - self.l1 ** 2 - self.l2 ** 2) / (2.0 * self.l1 * self.l2)
                sgn = -1.0 if elbow == "up" else 1.0
                th_near = np.array([float(two_link_ik(X, Y, min(max(c2, -1.0), 1.0), self.l1, self.l2, sgn)[0])])
            d1, d2 = np.asarray(dxy, float), np.asarray(ddxy, float)
            d1 = d1.reshape(1, 2) if d1.shape == (2,) else d1
            d2 = d2.reshape(1, 2) if d2.shape == (2,) else d2
            if d1.shape in ((1, 2), xy.shape) and d2.shape in ((1, 2), xy.shape):
                q, qs, qss = np.empty(xy.shape), np.empty(xy.shape), np.empty(xy.shape)
                try:
                    bad = _arm_geometry_kernel(np.ascontiguousarray(xy), np.ascontiguousarray(d1),
                                               np.ascontiguousarray(d2), np.ascontiguousarray(th_near, dtype=float),
                                               chain, self.l1, self.l2, -1.0 if elbow == "up" else 1.0, q, qs, qss)
                except ZeroDivisionError:  # exactly singular (or the base): the numpy route gives inf
                    bad = 0
                if bad < 0:
                    return q, qs, qss
            if chain:
                th_near = None
            # outside the workspace: the numpy route below says where
        dxy = _rows_like(dxy, xy.shape)
        ddxy = _rows_like(ddxy, xy.shape)
        q = self.inverse_kinematics(xy, elbow)
        if th_near is not None:
            q[:, 0] += 2 * np.pi * np.round((th_near - q[:, 0]) / (2 * np.pi))
        th, ph = q[:, 0], q[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):  # a singular pose: inf, rejected by the callers
            r = two_link_path_rates(np.cos(th), np.sin(th), np.cos(th + ph), np.sin(th + ph), dxy[:, 0],
                                    dxy[:, 1], ddxy[:, 0], ddxy[:, 1], self.l1, self.l2)
        return q, np.stack(r[:2], -1), np.stack(r[2:], -1)

    def line_geometry(self, start, end, s, elbow: str = "up"):
        """Exact path geometry of the line ``start -> end`` at parameters ``s`` in [0, 1]:
        ``(q, dq/ds, d2q/ds2)``, each shape (len(s), 2)."""
        a = _floats("start", start, (2,), "a point (X, Y)")
        b = _floats("end", end, (2,), "a point (X, Y)")
        s = np.atleast_1d(_floats("s", s))
        return self.cartesian_geometry(a + (b - a) * s[:, None], b - a, np.zeros(2), elbow)

    # ---- kinematics
    def forward_kinematics(self, q) -> np.ndarray:
        """End-effector (X, Y), shape (..., 2)."""
        q = np.asarray(q, float)
        return np.stack(two_link_tip(q[..., 0], q[..., 1], self.l1, self.l2), -1)

    def elbow_position(self, q) -> np.ndarray:
        q = np.asarray(q, float)
        return self.l1 * np.stack([np.cos(q[..., 0]), np.sin(q[..., 0])], -1)

    def jacobian(self, q) -> np.ndarray:
        """d(X, Y)/d(theta, phi), shape (..., 2, 2)."""
        q = np.asarray(q, float)
        th, ph = q[..., 0], q[..., 1]
        s1, c1 = np.sin(th), np.cos(th)
        s12, c12 = np.sin(th + ph), np.cos(th + ph)
        l1, l2 = self.l1, self.l2
        return np.stack(
            [
                np.stack([-l1 * s1 - l2 * s12, -l2 * s12], -1),
                np.stack([l1 * c1 + l2 * c12, l2 * c12], -1),
            ],
            -2,
        )

    def inverse_kinematics(self, xy, elbow: str = "up") -> np.ndarray:
        """Joint angles reaching ``xy`` (shape (..., 2)).

        ``elbow="up"`` puts the elbow on the left of the base-to-tip line (``phi < 0``),
        ``"down"`` on its right (``phi > 0``).  Raises ``ValueError`` outside the workspace
        ``|l1 - l2| <= r <= l1 + l2``.
        """
        if elbow not in ("up", "down"):
            raise ValueError(f'elbow={elbow!r}: use "up" or "down".')
        xy = np.asarray(xy, float)
        X, Y = xy[..., 0], xy[..., 1]
        r2 = X**2 + Y**2
        c2 = (r2 - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2)
        if not np.abs(c2).max(initial=0.0) <= 1.0:  # NaN fails too
            bad = np.argmax(np.abs(np.nan_to_num(c2, nan=np.inf)))
            p = xy.reshape(-1, 2)[int(bad)]
            raise ValueError(
                f"point ({p[0]:.6g}, {p[1]:.6g}) is outside the workspace "
                f"{abs(self.l1 - self.l2):.6g} <= r <= {self.l1 + self.l2:.6g} m; "
                "move the target inside it."
            )
        th, ph = two_link_ik(X, Y, c2, self.l1, self.l2, -1.0 if elbow == "up" else 1.0)
        return np.stack([_unwrap(th) if th.ndim == 1 and HAVE_NUMBA else (np.unwrap(th) if th.ndim else th), ph], -1)

    def cartesian_path(
        self, fn: Callable[[np.ndarray], tuple], elbow: str = "up", segments: int = 200,
        min_sin_phi: float = _MIN_SIN_PHI, derivatives: Callable | None = None, grid: str = "graded",
    ) -> Path:
        """Joint-space path of ``fn(s) -> (X, Y)``, ``s`` in [0, 1], by inverse kinematics.

        :param fn: receives the array of path parameters (shape (segments+1,)) and returns
            the arrays X and Y (use numpy functions: ``np.cos``, not ``math.cos``).
        :param derivatives: optional ``s -> ((X', Y'), (X'', Y''))``; without it the
            Cartesian curve is the cubic spline through ``fn`` at equally spaced ``s`` (graded
            nodes lie on that spline).  Either way the joint-space derivatives follow exactly
            from the Jacobian.

        ``grid="graded"`` (default) spaces the nodes by :func:`joint_graded_s`: denser where
        the joints move fast (near a singular pose), ``"uniform"`` equally in ``s`` (the
        chapter's).  A path that passes through a singular pose (``|sin phi| < min_sin_phi``:
        arm stretched out or folded) is rejected: there the joint rates of a Cartesian path
        are unbounded.
        """
        if derivatives is None:
            curve = None
        else:
            curve = _GivenCurve(fn, derivatives)
        return self._cartesian_path(fn, elbow, segments, min_sin_phi, curve, grid)

    def _cartesian_path(self, fn, elbow, segments, min_sin_phi, curve, grid="graded") -> Path:
        """:meth:`cartesian_path` with the curve between the nodes given (None: the spline)."""
        segments = _check_segments(segments)
        min_sin_phi = _min_sin("min_sin_phi", min_sin_phi)
        _check_grid(grid)
        s = unit_grid(segments + 1)
        if (HAVE_NUMBA and grid == "graded" and elbow in ("up", "down") and isinstance(curve, _BuiltinCurve)
                and isinstance(curve.shape, _Line)):
            # a line: every step below in one compiled pass (100 us of Python at 100 segments);
            # where it finds a fault, the Python route says what it is
            ln = curve.shape
            try:
                ok, s_g, q, xy = _line_nodes_kernel(float(ln.a[0]), float(ln.a[1]), float(ln.d[0]), float(ln.d[1]),
                                                    s, self.l1, self.l2, -1.0 if elbow == "up" else 1.0,
                                                    float(min_sin_phi))
            except ZeroDivisionError:  # exactly singular: the Python route rejects it
                ok = False
            if ok:
                return Path.from_nodes(q, s_g, cartesian=xy, geometry=_ArmGeometry(self, elbow, s_g, q, curve))
        xy = self._cartesian_points(fn, s, "fn")
        if curve is None:
            from scipy.interpolate import CubicSpline

            curve = _SplineCurve(CubicSpline(s, xy, axis=0))
        if grid == "graded":
            # the nodes' angles (inverse_kinematics': unwrapped) and rates in one pass
            X, dX, ddX = curve(s)
            q, qs, qss = self._geometry(xy, dX, ddX, elbow, None)
            self._check_off_singular(q, xy, s, min_sin_phi)
            s_g = joint_graded_s(s, qs, qss)
            if s_g is not s:  # the nodes' angles on the branch of the equally spaced ones
                X, dX, ddX = curve(s_g)
                q_g = self._geometry(np.atleast_2d(X), dX, ddX, elbow, np.interp(s_g, s, q[:, 0]))[0]
                self._check_off_singular(q_g, X, s_g, min_sin_phi)
                s, q, xy = s_g, q_g, np.atleast_2d(X)
        else:
            q = self._nodes_off_singular(xy, s, elbow, min_sin_phi)
        return Path.from_nodes(q, s, cartesian=xy, geometry=_ArmGeometry(self, elbow, s, q, curve))

    def _nodes_off_singular(self, xy, s, elbow, min_sin_phi):
        """The nodes' joint angles by IK; a ``ValueError`` where one is a singular pose."""
        q = self.inverse_kinematics(xy, elbow)
        self._check_off_singular(q, xy, s, min_sin_phi)
        return q

    @staticmethod
    def _check_off_singular(q, xy, s, min_sin_phi):
        sp = np.abs(np.sin(q[:, 1]))
        if not sp.min() >= min_sin_phi:
            i = int(np.argmin(sp))
            raise ValueError(
                f"the path passes through a singular pose at s={s[i]:.4g} "
                f"(X, Y)=({xy[i, 0]:.6g}, {xy[i, 1]:.6g}), |sin phi|={sp[i]:.2e}: "
                "keep the path away from r = |l1-l2| and r = l1+l2."
            )

    @staticmethod
    def _cartesian_points(fn, s, name) -> np.ndarray:
        try:
            out = fn(s)
            X, Y = out
            X, Y = np.asarray(X, float), np.asarray(Y, float)
            if X.shape == Y.shape:  # the usual case, without broadcast_arrays' 8 us
                xy = np.empty(X.shape + (2,))
                xy[..., 0], xy[..., 1] = X, Y
            else:
                xy = np.stack(np.broadcast_arrays(X, Y), -1)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{name}(s) must accept the array s of shape {s.shape} and return two arrays "
                f"(X, Y) of that shape (use numpy functions such as np.cos): {exc}"
            ) from None
        if xy.shape != s.shape + (2,):
            xy = np.broadcast_to(xy, s.shape + (2,)).copy() if xy.size in (2,) else xy
        if xy.shape != s.shape + (2,) or not np.all(np.isfinite(xy)):
            raise ValueError(f"{name}(s) returned shape {xy.shape[:-1]} (or non-finite values) "
                             f"for s of shape {s.shape}; return finite X, Y arrays like s.")
        return xy

    def line(self, start, end, elbow: str = "up", segments: int = 200, grid: str = "graded") -> Path:
        """Straight line from ``start`` to ``end`` (each (X, Y)); ``grid`` as for
        :meth:`cartesian_path` (``"uniform"``: nodes equally spaced along the line)."""
        a = _floats("start", start, (2,), "a point (X, Y)")
        b = _floats("end", end, (2,), "a point (X, Y)")
        if all(abs(x - y) <= 1e-8 + 1e-5 * abs(y) for x, y in zip(a.tolist(), b.tolist())):  # np.allclose, 50 us
            raise ValueError("start and end coincide: a zero-length path.")
        line = _Line(a, b)
        return self._cartesian_path(line, elbow, segments, _MIN_SIN_PHI, _BuiltinCurve(line), grid)

    def arc(self, center, radius: float, angle0: float, angle1: float, elbow: str = "up",
            segments: int = 200, grid: str = "graded") -> Path:
        """Circular arc ``center + radius (cos a, sin a)`` for ``a`` from ``angle0`` to
        ``angle1`` [rad] (either direction); ``grid`` as for :meth:`cartesian_path`
        (``"uniform"``: nodes equally spaced in angle)."""
        c = _floats("center", center, (2,), "a point (X, Y)")
        r = float(_floats("radius", radius, (), "a radius > 0"))
        if not r > 0:
            raise ValueError(f"center={center!r}, radius={radius!r}: a finite (X, Y) and a radius > 0.")
        a0 = float(_floats("angle0", angle0, (), "an angle [rad]"))
        a1 = float(_floats("angle1", angle1, (), "an angle [rad]"))
        if a0 == a1:
            raise ValueError(f"angle0={angle0!r}, angle1={angle1!r}: two different finite angles.")
        arc = _Arc(c, r, a0, a1)
        return self._cartesian_path(arc, elbow, segments, _MIN_SIN_PHI, _BuiltinCurve(arc), grid)

    def default_path(self, segments: int, grid: str = "graded") -> Path:
        """Example 385's line (``grid="uniform"``: equally spaced nodes, the chapter's)."""
        return self.line((1.0, 1.5), (-1.0, 1.5), "up", segments, grid)


class _Line:
    """``a + (b - a) s``: a picklable Cartesian curve with its derivatives."""

    def __init__(self, a, b):
        self.a, self.d = np.asarray(a, float), np.asarray(b, float) - np.asarray(a, float)

    def __call__(self, s):
        return self.a[0] + self.d[0] * s, self.a[1] + self.d[1] * s

    def derivatives(self, s):
        z = np.zeros_like(np.asarray(s, float))
        return (self.d[0] + z, self.d[1] + z), (z, z)

    def curve(self, s):
        """``(X, X', X'')`` at ``s`` (shape (P,)), each shape (P, 2) or broadcastable to it."""
        return self.a + self.d * s[:, None], self.d, np.zeros(2)


class _Arc:
    """``c + r (cos a, sin a)``, ``a = a0 + (a1 - a0) s``."""

    def __init__(self, c, r, a0, a1):
        self.c, self.r, self.a0, self.da = np.asarray(c, float), r, a0, a1 - a0

    def __call__(self, s):
        a = self.a0 + self.da * np.asarray(s, float)
        return self.c[0] + self.r * np.cos(a), self.c[1] + self.r * np.sin(a)

    def derivatives(self, s):
        a = self.a0 + self.da * np.asarray(s, float)
        r, d = self.r, self.da
        return ((-r * d * np.sin(a), r * d * np.cos(a)),
                (-r * d * d * np.cos(a), -r * d * d * np.sin(a)))

    def curve(self, s):
        """``(X, X', X'')`` at ``s`` (shape (P,)), each shape (P, 2)."""
        a = self.a0 + self.da * s
        u = np.stack([np.cos(a), np.sin(a)], -1)
        r, d = self.r, self.da
        return self.c + r * u, (r * d) * np.stack([-u[:, 1], u[:, 0]], -1), (-r * d * d) * u


class _SplineCurve:
    def __init__(self, spline):
        self.spline = spline

    def __call__(self, s):
        return self.spline(s), self.spline(s, 1), self.spline(s, 2)


class _BuiltinCurve:
    """A line or arc of this module: its own exact ``curve`` (no checks of user output)."""

    def __init__(self, shape):
        self.shape = shape

    def __call__(self, s):
        return self.shape.curve(np.atleast_1d(np.asarray(s, float)))


class _GivenCurve:
    def __init__(self, fn, derivatives):
        self.fn, self.derivatives = fn, derivatives

    def __call__(self, s):
        d1, d2 = self.derivatives(s)
        pts = TwoLinkArm._cartesian_points
        return (pts(self.fn, s, "fn"), pts(lambda _: d1, s, "derivatives"),
                pts(lambda _: d2, s, "derivatives"))


class _ArmGeometry:
    """The exact joint-space geometry of a Cartesian curve of the 2R arm (see
    :meth:`TwoLinkArm.cartesian_geometry`); the branch of theta follows the nodes."""

    @property
    def smooth_between_breaks(self) -> bool:  # the built-in lines and arcs are; a user's curve is checked
        return not isinstance(self.curve, _GivenCurve)

    def __init__(self, arm, elbow, s, q, curve):
        self.arm, self.elbow, self.s, self.q, self.curve = arm, elbow, s, q, curve
        # the compiled route's arguments, once (a line of the module's own)
        self._line = None
        if HAVE_NUMBA and isinstance(curve, _BuiltinCurve) and isinstance(curve.shape, _Line):
            ln = curve.shape
            self._line = (float(ln.a[0]), float(ln.a[1]), float(ln.d[0]), float(ln.d[1]))
            self._kernel_args = (np.ascontiguousarray(s, dtype=float), np.ascontiguousarray(q[:, 0], dtype=float),
                                 float(arm.l1), float(arm.l2), -1.0 if elbow == "up" else 1.0)

    def __call__(self, s):
        s = np.asarray(s, float)
        if self._line is not None and s.ndim == 1 and s.size:
            P = s.shape[0]
            q, qs, qss = np.empty((P, 2)), np.empty((P, 2)), np.empty((P, 2))
            try:
                bad = _line_points_kernel(*self._line, np.ascontiguousarray(s), *self._kernel_args, q, qs, qss)
            except ZeroDivisionError:  # exactly singular: the Python route's inf
                bad = 0
            if bad < 0:
                return q, qs, qss
        X, dX, ddX = self.curve(s)
        return self.arm._geometry(np.atleast_2d(X), dX, ddX, self.elbow, np.interp(s, self.s, self.q[:, 0]))


# --------------------------------------------------------------------------- generic
@dataclass(frozen=True)
class InverseDynamicsSystem(MechanicalSystem):
    """Any fully actuated system given by ``forces = inverse_dynamics(q, qd, qdd)``.

    The callable must accept arrays of shape (..., n) (or single states, shape (n,);
    it is then called node by node) and be of the mechanical form (1): affine in
    ``qdd`` and at most quadratic in ``qd``.  The solver checks this and says so if not.

    :param inverse_dynamics_fn: callable returning forces, shape (..., n) (the first positional
        argument).
    :param force_limits: (low, high) per actuator, shape (n, 2).
    :param coulomb_friction: optional Coulomb magnitudes per joint, shape (n,).
    """

    inverse_dynamics_fn: Callable
    force_limits: tuple
    coulomb_friction: tuple | None = None
    name: str = "system"

    def __post_init__(self):
        lim = _check_limits("force_limits", self.force_limits)
        object.__setattr__(self, "force_limits", tuple(map(tuple, lim.tolist())))
        object.__setattr__(self, "n_dof", lim.shape[0])
        if self.coulomb_friction is not None:
            c = np.asarray(self.coulomb_friction, float)
            if c.shape != (lim.shape[0],) or np.any(c < 0) or not np.all(np.isfinite(c)):
                raise ValueError(
                    f"coulomb_friction={self.coulomb_friction!r}: need {lim.shape[0]} "
                    "finite values >= 0."
                )

    @property
    def limits(self) -> np.ndarray:
        return np.array(self.force_limits, dtype=float)

    def _call(self, q, qd, qdd):
        out = self._call_raw(q, qd, qdd)
        if not np.all(np.isfinite(out)):
            r = np.argwhere(~np.isfinite(out))[0][:-1]
            qq = np.asarray(q, float)[tuple(r)] if np.ndim(q) > 1 else np.asarray(q, float)
            raise ValueError(f"inverse_dynamics returned NaN or inf at q = {np.round(qq, 6).tolist()}; "
                             "check the model's parameters (every force must be finite).")
        return out

    def _call_raw(self, q, qd, qdd):
        q, qd, qdd = np.broadcast_arrays(*(np.asarray(a, float) for a in (q, qd, qdd)))
        try:
            out = np.asarray(self.inverse_dynamics_fn(q, qd, qdd), float)
            if out.shape == q.shape:
                return out
        except Exception:  # the callable is not vectorized: go node by node
            pass
        n = q.shape[-1]
        flat = []
        for a, b, c in zip(q.reshape(-1, n), qd.reshape(-1, n), qdd.reshape(-1, n)):
            out = self.inverse_dynamics_fn(a, b, c)
            if out is None or np.shape(out) != (n,):
                raise ValueError(
                    f"inverse_dynamics returned {'None' if out is None else f'shape {np.shape(out)}'} "
                    f"for a state of shape ({n},); it must return the {n} forces, "
                    "shape (..., n) for states of shape (..., n)."
                )
            flat.append(np.asarray(out, float))
        return np.asarray(flat).reshape(q.shape)

    def mass_matrix(self, q):
        q = np.asarray(q, float)
        n = self.n_dof
        z = np.zeros_like(q)
        f0 = self._call(q, z, z)
        cols = [self._call(q, z, np.broadcast_to(np.eye(n)[j], q.shape)) - f0 for j in range(n)]
        # affine in qdd: the response to t e_j is t times the response to e_j, t = 2.75 (not
        # an integer: a model that rounds its forces to integers is affine at the integers)
        t = 2.75
        for j in range(n):
            f2 = self._call(q, z, np.broadcast_to(t * np.eye(n)[j], q.shape)) - f0
            dev = np.abs(f2 - t * cols[j]).max()
            scale = np.abs(cols[j]).max() + np.abs(f0).max() + 1e-300
            if not dev <= 1e-7 * scale:
                raise ValueError(
                    f"inverse_dynamics is not affine in qdd (joint {j}: the force for qdd = {t} e_j "
                    f"deviates from {t} times that for e_j by {dev:.3g}); the model must be "
                    "M(q) qdd + h(q, qd)."
                )
        return np.stack(cols, -1)

    def bias_forces(self, q, qd):
        return self._call(q, qd, np.zeros_like(np.asarray(q, float)))

    def coulomb(self, q):
        if self.coulomb_friction is None:
            return np.zeros(np.shape(q))
        return np.broadcast_to(np.asarray(self.coulomb_friction, float), np.shape(q)).copy()

    def inverse_dynamics(self, q, qd, qdd):
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        sgn = np.where(qd != 0.0, np.sign(qd), np.sign(np.asarray(qdd, float)))
        return self._call(q, qd, qdd) + self.coulomb(q) * sgn


def polar_manipulator(
    m1: float = 5.0, m2: float = 3.0, l1: float = 0.5, torque_limit: float = 100.0,
    force_limit: float = 80.0, g: float = 9.81,
) -> InverseDynamicsSystem:
    """The polar (RP) manipulator of Exercise 13 through the generic entry.

    Joint coordinates ``q = (theta, r)``: base rotation from +X and slider extension.
    Link 1 is a point mass ``m1`` at the fixed radius ``l1``; the slider a point mass
    ``m2`` at radius ``r`` (the exercise's figure does not give the geometry; this is
    our reading).  Gravity along -Y.  From the Lagrangian
    ``L = (m1 l1^2 + m2 r^2) thd^2 / 2 + m2 rd^2 / 2 - (m1 l1 + m2 r) g sin theta``::

        Q = (m1 l1^2 + m2 r^2) thdd + 2 m2 r rd thd + (m1 l1 + m2 r) g cos theta
        P = m2 rdd - m2 r thd^2 + m2 g sin theta

    Actuator 0 is the torque Q [N m], actuator 1 the force P [N].
    """

    for name, v in (("m1", m1), ("m2", m2), ("l1", l1), ("torque_limit", torque_limit),
                    ("force_limit", force_limit)):
        if not _finite(name, v) > 0:
            raise ValueError(f"{name}={v} must be positive.")
    if _finite("g", g) < 0:
        raise ValueError(f"g={g} must be >= 0.")

    def inverse_dynamics(q, qd, qdd):
        th, r = q[..., 0], q[..., 1]
        thd, rd = qd[..., 0], qd[..., 1]
        Q = (m1 * l1**2 + m2 * r**2) * qdd[..., 0] + 2 * m2 * r * rd * thd \
            + (m1 * l1 + m2 * r) * g * np.cos(th)
        P = m2 * qdd[..., 1] - m2 * r * thd**2 + m2 * g * np.sin(th)
        return np.stack([Q, P], -1)

    return InverseDynamicsSystem(
        inverse_dynamics, ((-torque_limit, torque_limit), (-force_limit, force_limit)),
        name="polar RP manipulator",
    )


def polar_line(start=(1.5, 1.0), end=(-1.0, 0.5), segments: int = 200) -> Path:
    """Straight Cartesian line for the polar manipulator, as a (theta, r) path."""
    a, b = _floats("start", start, (2,), "a point (X, Y)"), _floats("end", end, (2,), "a point (X, Y)")
    s = np.linspace(0.0, 1.0, _check_segments(segments) + 1)
    xy = a + (b - a) * s[:, None]
    r = np.hypot(xy[:, 0], xy[:, 1])
    if np.any(r < 1e-6):
        raise ValueError("the line passes through the base, where theta is undefined.")
    th = np.unwrap(np.arctan2(xy[:, 1], xy[:, 0]))
    return Path.from_nodes(np.stack([th, r], -1), s, cartesian=xy,
                           geometry=_PolarLineGeometry(a, b, s, th))


class _PolarLineGeometry:
    """Exact ``(theta, r)`` geometry of the line ``a + (b - a) s``: with ``d = b - a``,
    ``r' = X.d / r``, ``theta' = (X x d) / r^2`` and, the Cartesian path being straight,
    ``r'' = r theta'^2``, ``theta'' = -2 r' theta' / r``."""

    smooth_between_breaks = True

    def __init__(self, a, b, s, th):
        self.a, self.d, self.s, self.th = a, b - a, s, th

    def __call__(self, s):
        s = np.asarray(s, float)
        X = self.a + self.d * s[:, None]
        r = np.hypot(X[:, 0], X[:, 1])
        th = np.arctan2(X[:, 1], X[:, 0])
        th += 2 * np.pi * np.round((np.interp(s, self.s, self.th) - th) / (2 * np.pi))
        rs = (X @ self.d) / r
        ths = (X[:, 0] * self.d[1] - X[:, 1] * self.d[0]) / r**2
        return (np.stack([th, r], -1), np.stack([ths, rs], -1),
                np.stack([-2 * rs * ths / r, r * ths**2], -1))
