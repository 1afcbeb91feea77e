"""Reachability passes of the default formulation: exact small linear problems per segment.

Notation: nodes ``i = 0..m`` (``m = s + 1`` segments of length ``h_i`` in the path
parameter), node path speeds ``sd_i`` and ``x_i = sd_i^2``.  Over segment ``i``, with
``theta = (s - s_i) / h_i``, the squared path speed is the quadratic

    x(theta) = (1 - theta) x_i + theta x_{i+1} + kappa_i theta (1 - theta),

so the path acceleration ``sdd = (dx/ds) / 2`` is linear in ``s`` there (``kappa = 0`` is
constant path acceleration; the extra unknown makes the scheme second order).  The
actuator forces at any point of the segment are then affine in ``(x_i, x_{i+1}, kappa_i)``
(see :func:`ftsolver.solver._rows`): every bound at every collocation point is a
half-space ``alpha x_i + beta x_{i+1} + delta kappa_i <= gamma``, a row of ``rows[i]``.

Backward pass (controllable sets, as in TOPP-RA): ``K_m`` is the end speed; ``K_i`` is the
set of ``x_i`` from which some ``(x_{i+1}, kappa_i)`` with ``x_{i+1}`` in ``K_{i+1}`` is
admissible on segment ``i``: the projection of a convex polytope onto the ``x_i`` axis, an
interval, computed exactly by Fourier-Motzkin elimination (first ``kappa_i``, then
``x_{i+1}``: every pair of a lower and an upper bound).  Nothing is searched, bracketed or
scanned, so no part of the admissible set can be missed.

Forward pass: from the start speed, the largest admissible ``x_{i+1}`` in ``K_{i+1}``, then
the largest ``kappa_i`` (the fastest motion inside the segment).  Maximizing every node's
speed over the controllable sets is the chapter's forward pass (an actuator saturates at
every step) and TOPP-RA's greedy step.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit

OK = 0
FAIL_EMPTY = 1  # some node has no speed from which the end can be reached
FAIL_START_FAST = 2  # the start speed is above what can still be brought to the end
FAIL_START_SLOW = 3  # the start speed is below every admissible one
FAIL_FORWARD = 4  # the forward pass lost admissibility (rounding beyond tolerance)
FAIL_UNBOUNDED = 5  # nothing bounds the speed: the path acceleration is not limited

_TOL = 1e-9  # rows are normalized by the actuator range: a fraction of it
_ZERO = 1e-11  # a coefficient below this fraction of the largest in its column is rounding
_CANCEL = 1e-13  # a difference below this fraction of its terms is rounding (it cancelled)


@njit(cache=True)
def _colmax(rows, nrows, col):
    big = 0.0
    for r in range(nrows):
        big = max(big, abs(rows[r, col]))
    return big


@njit(cache=True)
def _eliminate(rows, out, up, dn):
    """Fourier-Motzkin elimination of the third unknown.

    ``rows[r] = (alpha, beta, delta, gamma)``: ``alpha x + beta y + delta k <= gamma``.
    Writes the rows ``(alpha, beta, gamma)`` of the projection onto ``(x, y)`` into
    ``out`` and returns their number.  ``up``, ``dn``: work space of shape (>= R, 3).
    """
    R = rows.shape[0]
    n = 0
    nu = 0
    nd = 0
    zero = _ZERO * _colmax(rows, R, 2)
    for r in range(R):
        d = rows[r, 2]
        if abs(d) <= zero:
            big = max(abs(rows[r, 0]), abs(rows[r, 1]))
            big = big if big > 0.0 else 1.0
            out[n, 0] = rows[r, 0] / big
            out[n, 1] = rows[r, 1] / big
            out[n, 2] = rows[r, 3] / big
            n += 1
        elif d > 0.0:  # k <= (gamma - alpha x - beta y) / delta: divided once
            up[nu, 0] = rows[r, 0] / d
            up[nu, 1] = rows[r, 1] / d
            up[nu, 2] = rows[r, 3] / d
            nu += 1
        elif d < 0.0:
            dn[nd, 0] = rows[r, 0] / d
            dn[nd, 1] = rows[r, 1] / d
            dn[nd, 2] = rows[r, 3] / d
            nd += 1
    for u in range(nu):
        for l in range(nd):
            # row_u / du + row_l / |dl|: the kappa terms cancel
            al = up[u, 0] - dn[l, 0]
            be = up[u, 1] - dn[l, 1]
            ga = up[u, 2] - dn[l, 2]
            # what cancels to rounding is zero ...
            if abs(al) <= _CANCEL * (abs(up[u, 0]) + abs(dn[l, 0])):
                al = 0.0
            if abs(be) <= _CANCEL * (abs(up[u, 1]) + abs(dn[l, 1])):
                be = 0.0
            # ... and the row is scaled to unit size: a row divided by a tiny delta (an
            # actuator whose speed term crosses zero inside the segment) is ~1/delta times
            # the others, and the zero tests of _project, relative to the largest
            # coefficient of a column, would then take the O(1) coefficients of the other
            # rows for rounding (at 6400 segments a 2R line was 19 % slow that way)
            big = max(abs(al), abs(be))
            if big == 0.0:
                big = abs(up[u, 2]) + abs(dn[l, 2])  # 0 <= gamma: relative to its terms
            if big > 0.0:
                al /= big
                be /= big
                ga /= big
            out[n, 0] = al
            out[n, 1] = be
            out[n, 2] = ga
            n += 1
    return n


@njit(cache=True)
def _project(rows, nrows, ylo, yhi, xlo0, xhi0, bounds, hint):
    """Interval of ``x`` such that some ``y`` in [ylo, yhi] satisfies every row.

    ``rows[r] = (alpha, beta, gamma)``: ``alpha x + beta y <= gamma`` for ``r < nrows``;
    ``x`` is kept within [xlo0, xhi0].  Returns ``(xlo, xhi)``; ``xlo > xhi`` when empty.
    ``bounds``: work space of shape (4, >= nrows + 1); ``hint`` (4 integers, updated): the
    pairs of bounds on ``y`` that were tightest on the previous call.

    One compiled kernel, not split: called for every segment of every pass, it collects the
    bounds, pairs them (Fourier-Motzkin) and keeps the tightest in one sweep over the rows.
    """
    xlo = xlo0
    xhi = xhi0
    # upper bounds on y: y <= pu - qu x ; lower bounds: y >= pl - ql x
    nu = 0
    nl = 0
    pu = bounds[0]
    qu = bounds[1]
    pl = bounds[2]
    ql = bounds[3]
    zero = _ZERO * _colmax(rows, nrows, 1)
    for r in range(nrows):
        a = rows[r, 0]
        b = rows[r, 1]
        g = rows[r, 2]
        if abs(b) <= zero:
            if a > 0.0:
                xhi = min(xhi, g / a)
            elif a < 0.0:
                xlo = max(xlo, g / a)
            elif g < -_TOL:
                return 1.0, 0.0
        elif b > 0.0:
            pu[nu] = g / b
            qu[nu] = a / b
            nu += 1
        else:
            pl[nl] = g / b
            ql[nl] = a / b
            nl += 1
    if yhi < np.inf:
        pu[nu] = yhi
        qu[nu] = 0.0
        nu += 1
    if ylo > -np.inf:
        pl[nl] = ylo
        ql[nl] = 0.0
        nl += 1
    # every pair bounds x: (pl - ql x) <= (pu - qu x)  <=>  c x <= rr.  First the pairs
    # that were tightest on the previous call (``hint``; neighbouring segments share their
    # active pairs): a pair's bound is a valid bound, so where y is feasible at it, it is
    # the tightest, exactly (nu + nl operations instead of nu nl)
    fast = False
    uh, lh, ul, ll = hint[0], hint[1], hint[2], hint[3]
    if uh < nu and lh < nl and ul < nu and ll < nl:
        ch = qu[uh] - ql[lh]
        cl = qu[ul] - ql[ll]
        if ch > 0.0 and cl < 0.0:
            xh = (pu[uh] - pl[lh]) / ch
            xl = (pu[ul] - pl[ll]) / cl
            fast = xl <= xh and _y_feasible(xh, pu, qu, nu, pl, ql, nl) and _y_feasible(xl, pu, qu, nu, pl, ql, nl)
            if fast:
                return max(xlo, xl), min(xhi, xh)
    # all pairs.  The tightest bound of each side is found by cross-multiplication (c > 0
    # throughout: rr1 / c1 < rr2 / c2 <=> rr1 c2 < rr2 c1) and divided out once
    hn, hd = 0.0, 0.0  # the best upper bound hn / hd so far (hd = 0: none)
    ln, ld = 0.0, 0.0  # the best lower bound ln / ld, ld > 0 (the pair's -c)
    for u in range(nu):
        for l in range(nl):
            c = qu[u] - ql[l]
            rr = pu[u] - pl[l]
            if c > 0.0:
                if hd == 0.0 or rr * hd < hn * c:
                    hn, hd = rr, c
                    hint[0], hint[1] = u, l
            elif c < 0.0:
                if ld == 0.0 or -rr * ld > ln * -c:
                    ln, ld = -rr, -c
                    hint[2], hint[3] = u, l
            elif rr < -_TOL * max(1.0, abs(pu[u]), abs(pl[l])):
                return 1.0, 0.0
    if hd > 0.0:
        xhi = min(xhi, hn / hd)
    else:
        hint[0] = nu  # no pair: no hint
    if ld > 0.0:
        xlo = max(xlo, ln / ld)
    else:
        hint[2] = nu
    return xlo, xhi


@njit(cache=True)
def _y_feasible(x, pu, qu, nu, pl, ql, nl):
    """Whether some ``y`` has ``pl - ql x <= y <= pu - qu x`` for every bound, to rounding
    (1e-13 of the values)."""
    U = np.inf
    for u in range(nu):
        U = min(U, pu[u] - qu[u] * x)
    L = -np.inf
    for l in range(nl):
        L = max(L, pl[l] - ql[l] * x)
    return L <= U + 1e-13 * max(1.0, abs(U), abs(L))


# Warm-started vertices.  Neighbouring segments share their active constraints (the same
# actuator on the same bound at the same collocation points), so each pass first tries the
# previous segment's optimal vertex: it is the exact optimum of this segment's small linear
# problem when it is primal feasible (every row holds at it) and dual feasible (the
# objective is a nonnegative combination of its active normals), to rounding.  Where that
# check fails (a switch, a rest, a bound of the sets becoming active) the exact elimination
# decides, and the new optimal vertex, found among the constraints nearest to the point it
# gives, is the next segment's hint.  On Example 385's line at 200 segments 196 of the 200
# backward and 196 of the 200 forward steps take the vertex: the backward pass 60 -> 20 us, the
# forward pass 35 -> 20 us against the elimination alone (best of 500, one process).
_VTOL = 1e-12  # a vertex's row may exceed its bound by this fraction of its terms (rounding)
_VCOND = 1e-6  # a vertex whose normals are this close to dependent is left to the elimination
_VCAND = 6  # the constraints nearest to the optimum among which a new vertex is looked for


@njit(cache=True)
def _con3(rows, c, ylo, yhi, xlo, xhi):
    """Constraint ``c`` of a segment's problem in ``(x, y, kappa)`` as ``(a, b, d, g)``,
    ``a x + b y + d kappa <= g``: the rows, then ``y <= yhi``, ``y >= ylo``, ``x <= xhi``,
    ``x >= xlo`` (an infinite bound is no constraint: ``g`` infinite)."""
    nr = rows.shape[0]
    if c < nr:
        return rows[c, 0], rows[c, 1], rows[c, 2], rows[c, 3]
    if c == nr:
        return 0.0, 1.0, 0.0, yhi
    if c == nr + 1:
        return 0.0, -1.0, 0.0, -ylo
    if c == nr + 2:
        return 1.0, 0.0, 0.0, xhi
    return -1.0, 0.0, 0.0, -xlo


@njit(cache=True)
def _holds(rows, x, y, k):
    """Whether every row holds at ``(x, y, kappa)`` to rounding (:data:`_VTOL` of its terms);
    a NaN anywhere does not (the elimination decides then)."""
    for r in range(rows.shape[0]):
        ta = rows[r, 0] * x
        tb = rows[r, 1] * y
        tk = rows[r, 2] * k
        g = rows[r, 3]
        if not ta + tb + tk - g <= _VTOL * (abs(ta) + abs(tb) + abs(tk) + abs(g)):
            return False
    return True


@njit(cache=True)
def _vertex3(rows, ylo, yhi, xlo, xhi, sgn, c0, c1, c2):
    """``(ok, x)``: whether the vertex where constraints ``c0, c1, c2`` (:func:`_con3`) are
    active is the optimum of ``max sgn x`` over the segment's polytope, and its ``x``."""
    a0, b0, d0, g0 = _con3(rows, c0, ylo, yhi, xlo, xhi)
    a1, b1, d1, g1 = _con3(rows, c1, ylo, yhi, xlo, xhi)
    a2, b2, d2, g2 = _con3(rows, c2, ylo, yhi, xlo, xhi)
    if not (abs(g0) < np.inf and abs(g1) < np.inf and abs(g2) < np.inf):
        return False, 0.0
    # the inverse of the matrix of normals, column by column: n1 x n2, n2 x n0, n0 x n1 over det
    p0, p1, p2 = b1 * d2 - d1 * b2, d1 * a2 - a1 * d2, a1 * b2 - b1 * a2
    q0, q1, q2 = b2 * d0 - d2 * b0, d2 * a0 - a2 * d0, a2 * b0 - b2 * a0
    r0, r1, r2 = b0 * d1 - d0 * b1, d0 * a1 - a0 * d1, a0 * b1 - b0 * a1
    det = a0 * p0 + b0 * p1 + d0 * p2
    nn = math.sqrt((a0 * a0 + b0 * b0 + d0 * d0) * (a1 * a1 + b1 * b1 + d1 * d1) * (a2 * a2 + b2 * b2 + d2 * d2))
    if not abs(det) > _VCOND * nn:
        return False, 0.0
    # dual feasibility: (sgn, 0, 0) = sum_j lam_j n_j with every lam_j >= 0 (lam = (sgn p0,
    # sgn q0, sgn r0) / det)
    lt = -_VTOL * (abs(p0) + abs(q0) + abs(r0)) * abs(det)
    if sgn * p0 * det < lt or sgn * q0 * det < lt or sgn * r0 * det < lt:
        return False, 0.0
    x = (g0 * p0 + g1 * q0 + g2 * r0) / det
    y = (g0 * p1 + g1 * q1 + g2 * r1) / det
    k = (g0 * p2 + g1 * q2 + g2 * r2) / det
    if not _holds(rows, x, y, k):
        return False, 0.0
    if y > yhi + _VTOL * max(1.0, abs(yhi)) or y < ylo - _VTOL * max(1.0, abs(ylo)):
        return False, 0.0
    if x > xhi + _VTOL * max(1.0, abs(xhi)) or x < xlo - _VTOL * max(1.0, abs(xlo)):
        return False, 0.0
    return True, min(max(x, xlo), xhi)


@njit(cache=True)
def _point_in(rows, work, n, x, ylo, yhi, zero):
    """A point ``(y, kappa)`` of the segment's polytope at ``x`` (the middle of the ranges
    that the projected rows ``work[:n]`` and the rows leave; their ends where one is open)."""
    yl, yu = ylo, yhi
    for r in range(n):
        b = work[r, 1]
        if b > 0.0:
            yu = min(yu, (work[r, 2] - work[r, 0] * x) / b)
        elif b < 0.0:
            yl = max(yl, (work[r, 2] - work[r, 0] * x) / b)
    y = _middle(yl, yu)
    kl, ku = -np.inf, np.inf
    for r in range(rows.shape[0]):
        d = rows[r, 2]
        if abs(d) <= zero:
            continue
        g = rows[r, 3] - rows[r, 0] * x - rows[r, 1] * y
        if d > 0.0:
            ku = min(ku, g / d)
        else:
            kl = max(kl, g / d)
    return y, _middle(kl, ku)


@njit(cache=True)
def _middle(lo, hi):
    if lo > -np.inf and hi < np.inf:
        return 0.5 * (lo + hi)
    if hi < np.inf:
        return hi
    if lo > -np.inf:
        return lo
    return 0.0


@njit(cache=True)
def _nearest(slack, nc, cand):
    """The :data:`_VCAND` constraints of least ``slack`` into ``cand`` (-1 past the finite ones)."""
    for j in range(_VCAND):
        best = -1
        for c in range(nc):
            if slack[c] < np.inf and (best < 0 or slack[c] < slack[best]):
                new = True
                for jj in range(j):
                    if cand[jj] == c:
                        new = False
                if new:
                    best = c
        cand[j] = best


@njit(cache=True)
def _new_vertex3(rows, ylo, yhi, xlo, xhi, sgn, x, y, k, hint, off, cand, slack):
    """The optimal vertex of ``max sgn x`` at the optimum ``(x, y, kappa)`` the elimination
    found, among the constraints nearest to it, into ``hint[off:off + 3]`` (``-1``: none)."""
    nc = rows.shape[0] + 4
    for c in range(nc):
        a, b, d, g = _con3(rows, c, ylo, yhi, xlo, xhi)
        slack[c] = (g - a * x - b * y - d * k) / math.sqrt(a * a + b * b + d * d + 1e-300) if abs(g) < np.inf else np.inf
    _nearest(slack, nc, cand)
    for i0 in range(_VCAND):
        for i1 in range(i0 + 1, _VCAND):
            for i2 in range(i1 + 1, _VCAND):
                c0, c1, c2 = cand[i0], cand[i1], cand[i2]
                if c0 >= 0 and c1 >= 0 and c2 >= 0 and _vertex3(rows, ylo, yhi, xlo, xhi, sgn, c0, c1, c2)[0]:
                    hint[off], hint[off + 1], hint[off + 2] = c0, c1, c2
                    return
    hint[off] = -1


@njit(cache=True)
def _con2(rows, c, x, ylo, yhi):
    """Constraint ``c`` of a forward step at ``x_i = x`` in ``(y, kappa)`` as ``(b, d, g)``,
    ``b y + d kappa <= g``: the rows, then ``y <= yhi``, ``y >= ylo``."""
    nr = rows.shape[0]
    if c < nr:
        return rows[c, 1], rows[c, 2], rows[c, 3] - rows[c, 0] * x
    if c == nr:
        return 1.0, 0.0, yhi
    return -1.0, 0.0, -ylo


@njit(cache=True)
def _vertex2(rows, x, ylo, yhi, c0, c1):
    """``(ok, y)``: whether the vertex of constraints ``c0, c1`` (:func:`_con2`) is the
    optimum of ``max y`` of the forward step at ``x``, and its ``y``."""
    b0, d0, g0 = _con2(rows, c0, x, ylo, yhi)
    b1, d1, g1 = _con2(rows, c1, x, ylo, yhi)
    if not (abs(g0) < np.inf and abs(g1) < np.inf):
        return False, 0.0
    det = b0 * d1 - d0 * b1
    if not abs(det) > _VCOND * math.sqrt((b0 * b0 + d0 * d0) * (b1 * b1 + d1 * d1)):
        return False, 0.0
    # dual feasibility: (1, 0) = lam0 (b0, d0) + lam1 (b1, d1), lam = (d1, -d0) / det >= 0
    lt = -_VTOL * (abs(d0) + abs(d1)) * abs(det)
    if d1 * det < lt or -d0 * det < lt:
        return False, 0.0
    y = (g0 * d1 - d0 * g1) / det
    k = (b0 * g1 - g0 * b1) / det
    if not _holds(rows, x, y, k):
        return False, 0.0
    if y > yhi + _VTOL * max(1.0, abs(yhi)) or y < ylo - _VTOL * max(1.0, abs(ylo)):
        return False, 0.0
    return True, y


@njit(cache=True)
def _new_vertex2(rows, x, ylo, yhi, y, k, hint, cand, slack):
    """:func:`_new_vertex3` of a forward step, into ``hint[:2]``."""
    nc = rows.shape[0] + 2
    for c in range(nc):
        b, d, g = _con2(rows, c, x, ylo, yhi)
        slack[c] = (g - b * y - d * k) / math.sqrt(b * b + d * d + 1e-300) if abs(g) < np.inf else np.inf
    _nearest(slack, nc, cand)
    for i0 in range(_VCAND):
        for i1 in range(i0 + 1, _VCAND):
            c0, c1 = cand[i0], cand[i1]
            if c0 >= 0 and c1 >= 0 and _vertex2(rows, x, ylo, yhi, c0, c1)[0]:
                hint[0], hint[1] = c0, c1
                return
    hint[0] = -1



@njit(cache=True)
def backward(rows, node_lo, node_hi, Kmin, Kmax):
    """Controllable sets ``[Kmin_i, Kmax_i]`` of every node (filled in place).

    ``rows`` shape (m, R, 4); ``node_lo``/``node_hi`` (shape (m+1,)): what each node
    allows on its own (``[0, inf)`` in general, ``[0, 0]`` at rest nodes, the end speed
    at node m).  Returns ``(status, node)``.
    """
    m = rows.shape[0]
    Kmin[m] = node_lo[m]
    Kmax[m] = node_hi[m]
    st, node, _ = backward_update(rows, node_lo, node_hi, Kmin, Kmax, m - 1, -1)
    return st, node


@njit(cache=True)
def backward_update(rows, node_lo, node_hi, Kmin, Kmax, top, below, warm=True):
    """:func:`backward` from segment ``top`` down, the sets of the nodes above it kept.

    For a rerun after the rows of segments ``below .. top`` changed: under ``below`` the
    rows are as before, so where a node's set comes out as it was, every set under it is
    too, and the pass stops there (``below = -1``: never).  Returns ``(status, node,
    lowest)``, ``lowest`` the lowest node whose set changed (``top + 2`` if none did).
    ``warm``: try the previous segment's optimal vertices first (see :data:`_VTOL`); False:
    the elimination on every segment (the same sets to rounding, for tests).
    """
    R = rows.shape[1]
    work = np.empty((R + (R // 2 + 1) ** 2, 3))
    bounds = np.empty((4, work.shape[0] + 1))
    up = np.empty((R, 3))
    dn = np.empty((R, 3))
    hint = np.full(4, bounds.shape[1], np.int64)
    vh = np.full(6, -1, np.int64)  # the vertices of max x and of min x (warm start)
    cand = np.empty(_VCAND, np.int64)
    slack = np.empty(R + 4)
    lowest = top + 2
    for i in range(top, -1, -1):
        ylo, yhi, xlo, xhi = Kmin[i + 1], Kmax[i + 1], node_lo[i], node_hi[i]
        ok = False
        if warm and vh[0] >= 0 and vh[3] >= 0:
            ok, hi = _vertex3(rows[i], ylo, yhi, xlo, xhi, 1.0, vh[0], vh[1], vh[2])
            if ok:
                ok, lo = _vertex3(rows[i], ylo, yhi, xlo, xhi, -1.0, vh[3], vh[4], vh[5])
                ok = ok and lo <= hi
        if not ok:
            n = _eliminate(rows[i], work, up, dn)
            lo, hi = _project(work, n, ylo, yhi, xlo, xhi, bounds, hint)
            if lo <= hi < np.inf:  # the next segment's hint: this one's optimal vertices
                zero = _ZERO * _colmax(rows[i], R, 2)
                y, k = _point_in(rows[i], work, n, hi, ylo, yhi, zero)
                _new_vertex3(rows[i], ylo, yhi, xlo, xhi, 1.0, hi, y, k, vh, 0, cand, slack)
                y, k = _point_in(rows[i], work, n, lo, ylo, yhi, zero)
                _new_vertex3(rows[i], ylo, yhi, xlo, xhi, -1.0, lo, y, k, vh, 3, cand, slack)
        scale = max(1.0, abs(hi)) if hi < np.inf else max(1.0, abs(lo))
        if lo > hi:
            if lo - hi <= 1e-9 * scale:
                lo = hi = 0.5 * (lo + hi)
            else:
                return FAIL_EMPTY, i, i
        if hi == np.inf:
            return FAIL_UNBOUNDED, i, i
        if lo == Kmin[i] and hi == Kmax[i]:
            if i < below:
                return OK, -1, lowest
        else:
            lowest = i
        Kmin[i] = lo
        Kmax[i] = hi
    return OK, -1, lowest


@njit(cache=True)
def _kappa_max(rows, x, y):
    """Largest ``kappa`` admissible with the node speeds ``(x, y)`` (the least violating
    one where rounding leaves none)."""
    klo = -np.inf
    khi = np.inf
    zero = _ZERO * _colmax(rows, rows.shape[0], 2)
    for r in range(rows.shape[0]):
        d = rows[r, 2]
        g = rows[r, 3] - rows[r, 0] * x - rows[r, 1] * y
        if abs(d) <= zero:
            continue
        if d > 0.0:
            khi = min(khi, g / d)
        else:
            klo = max(klo, g / d)
    if khi < klo:
        if 0.5 * (klo - khi) * _colmax(rows, rows.shape[0], 2) <= 1e-12:
            return 0.5 * (klo + khi)  # crossed by rounding: the midpoint violates by 1e-12 at most
        return _kappa_least_violating(rows, x, y, zero, khi, klo)
    return khi


@njit(cache=True)
def _kappa_least_violating(rows, x, y, zero, khi, klo):
    """Where rounding leaves no admissible ``kappa`` (``khi < klo``), the one whose largest
    row violation ``delta kappa - g`` (in the rows' own units, fractions of a range) is least.
    Not the midpoint of the two crossed bounds: a row whose ``kappa`` coefficient is just above
    the rounding threshold (a middle collocation point, where only the geometry's rounding
    leaves one, 1e-11 of the others) bounds ``kappa`` by rounding over rounding, an arbitrary
    number; the midpoint then swung the forces at the segment's ends by that much times their
    own, larger coefficient (the frictionless mass at 10000 segments: 8.7e-5 of the range,
    tightened by the bulge check as a real excess and the time 7.5e-8 slow; 1.5e-4 at 100000
    segments).  The largest violation is the max of the rows ``kappa`` pushes against from
    below (rising lines) and of those from above (falling lines), least where the two cross:
    Newton on the active pair (the crossing of the two lines on top), kept inside the bracket
    ``[khi, klo]`` by bisection, the best point seen returned (a few steps).  Half the
    forward steps on Example 385's line at 200 segments meet crossed bounds (204 of 400), most
    of them crossed by rounding alone: :func:`_kappa_max` keeps the midpoint where it violates no
    row by more than 1e-12 (148 of them), and comes here for the other 56."""
    lo, hi = khi, klo
    k = khi
    best_k, best_v = khi, np.inf
    for _ in range(12):
        up, du, gu = -np.inf, 0.0, 0.0  # the largest violation among the rising lines, and its line
        dn, dd, gd = -np.inf, 0.0, 0.0  # ... among the falling ones
        for r in range(rows.shape[0]):
            d = rows[r, 2]
            if abs(d) <= zero:
                continue
            g = rows[r, 3] - rows[r, 0] * x - rows[r, 1] * y
            v = d * k - g
            if d > 0.0:
                if v > up:
                    up, du, gu = v, d, g
            elif v > dn:
                dn, dd, gd = v, d, g
        worst = max(up, dn)
        if worst < best_v:
            best_k, best_v = k, worst
        if up == dn:
            break
        if up < dn:
            lo = k
        else:
            hi = k
        kn = (gu - gd) / (du - dd)  # where the two active lines cross (du > 0 > dd)
        if not (lo < kn < hi):
            kn = 0.5 * (lo + hi)
            if not (lo < kn < hi):
                break
        k = kn
    return best_k


@njit(cache=True)
def forward_update(rows, Kmin, Kmax, x0, X, kappa, start, quiet, warm=True):
    """Greedy forward pass from ``x_0 = x0``: the largest admissible next speed, then the
    largest ``kappa``.  Fills ``X`` (shape (m+1,)) and ``kappa`` (shape (m,)); returns
    ``(status, node)``.  The whole pass with ``start = 0, quiet = m``.

    A rerun from segment ``start`` on (``X[start]`` as it stands), after the rows of segments
    ``start ..`` or the sets of nodes ``start + 1 ..`` changed, none of either past segment /
    node ``quiet - 1``: from there on, where a node's speed comes out as it was, every later
    speed and ``kappa`` does too, and the pass stops.  ``warm``: as in :func:`backward_update`.
    """
    m = rows.shape[0]
    R = rows.shape[1]
    if start == 0:
        tol0 = 1e-9 * max(1.0, Kmax[0])
        if x0 > Kmax[0] + tol0:
            return FAIL_START_FAST, 0
        if x0 < Kmin[0] - tol0:
            return FAIL_START_SLOW, 0
        X[0] = min(max(x0, Kmin[0]), Kmax[0])
    sub = np.empty((R, 3))
    bounds = np.empty((4, R + 1))
    hint = np.full(4, R + 1, np.int64)
    vh = np.full(2, -1, np.int64)  # the vertex of max x_{i+1} (warm start)
    cand = np.empty(_VCAND, np.int64)
    slack = np.empty(R + 2)
    for i in range(start, m):
        x = X[i]
        ok = False
        if warm and vh[0] >= 0:
            ok, yhi = _vertex2(rows[i], x, Kmin[i + 1], Kmax[i + 1], vh[0], vh[1])
        if not ok:
            for r in range(R):  # rows in (x_{i+1}, kappa) at the fixed x_i
                sub[r, 0] = rows[i, r, 1]
                sub[r, 1] = rows[i, r, 2]
                sub[r, 2] = rows[i, r, 3] - rows[i, r, 0] * x
            hint[0] = R + 1  # few rows here: the pairs' hint rarely pays (measured), all pairs
            ylo, yhi = _project(sub, R, -np.inf, np.inf, Kmin[i + 1], Kmax[i + 1], bounds, hint)
            if ylo > yhi:
                # (x_i, K_{i+1}) is admissible up to rounding: tolerate 1e-9 of a range
                if ylo - yhi > 1e-9 * max(1.0, abs(yhi), abs(ylo)):
                    return FAIL_FORWARD, i
                yhi = ylo
        y = min(max(yhi, Kmin[i + 1]), Kmax[i + 1])  # exactly a rest where one is due
        kappa[i] = _kappa_max(rows[i], x, y)
        if not ok:  # the next step's hint: this one's optimal vertex
            _new_vertex2(rows[i], x, Kmin[i + 1], Kmax[i + 1], y, kappa[i], vh, cand, slack)
        if i >= quiet and y == X[i + 1]:
            return OK, -1
        X[i + 1] = y
    return OK, -1


@njit(cache=True)
def _s_of_t(t, u0, p, r):
    """Distance and speed after time ``t`` from speed ``u0`` under ``sdd = p + r s``.

    ``s = u0 S + p Cm``, ``sd = u0 (1 + r Cm) + p S`` with ``S = sinh(w t)/w`` and
    ``Cm = (cosh(w t) - 1)/w^2``, ``w^2 = r`` (trigonometric for r < 0); series for small
    ``r t^2``.
    """
    z = r * t * t
    if abs(z) < 1e-3:
        S = t * (1.0 + z / 6.0 * (1.0 + z / 20.0 * (1.0 + z / 42.0)))
        Cm = 0.5 * t * t * (1.0 + z / 12.0 * (1.0 + z / 30.0 * (1.0 + z / 56.0)))
    elif z > 0.0:
        w = math.sqrt(r)
        S = math.sinh(w * t) / w
        Cm = (math.cosh(w * t) - 1.0) / r
    else:
        w = math.sqrt(-r)
        S = math.sin(w * t) / w
        Cm = (1.0 - math.cos(w * t)) / (-r)
    return u0 * S + p * Cm, u0 * (1.0 + r * Cm) + p * S


@njit(cache=True)
def _time_into_rest(h, x0, k):
    """:func:`segment_time` of a segment that ends at rest: ``int_0^1 h dtheta / sqrt((1 - theta)
    (x0 + k theta))`` = ``2 h g(z) / sqrt(a)``, ``a = x0 + k``, ``z^2 = |k| / a``, ``g(z) = asin(z) / z``
    for ``k > 0`` and ``asinh(z) / z`` for ``k < 0`` (their series where ``z`` is small); inf
    where ``a <= 0`` (the speed vanishes before the end)."""
    a = x0 + k
    if not a > 0.0:
        return np.inf
    z2 = abs(k) / a
    if z2 < 1e-6:  # g = 1 +- z^2 / 6 + 3 z^4 / 40 +- 5 z^6 / 112: the next term is below 1e-21
        sg = 1.0 if k > 0.0 else -1.0
        g = 1.0 + sg * z2 / 6.0 + 3.0 * z2 * z2 / 40.0 + sg * 5.0 * z2 * z2 * z2 / 112.0
    else:
        z = math.sqrt(z2)
        g = (math.asin(min(z, 1.0)) if k > 0.0 else math.asinh(z)) / z
    return 2.0 * h * g / math.sqrt(a)


@njit(cache=True)
def segment_time(h, x0, x1, k):
    """Time to run a segment of length ``h`` with ``x(theta)`` of the module docstring.

    Newton on ``s(t) = h`` (``s`` is increasing while ``sd > 0``), safeguarded by
    bisection; inf if the speed vanishes inside the segment.  Into a rest (``x1 = 0``) the
    root is double (the speed vanishes there), where Newton converges slowly and its residual
    test stops up to sqrt(1e-15) of the time short (2.4e-7 of a random arm's last segment):
    there the closed form, ``x = (1 - theta)(x0 + kappa theta)`` integrating to
    ``2 h asin(z) / (z sqrt(x0 + kappa))`` with ``z^2 = kappa / (x0 + kappa)`` (asinh for
    ``kappa < 0``).  Where the speed falls over the segment the root is sought on the segment
    run backwards (the same time), at its faster end.
    """
    u0 = math.sqrt(max(x0, 0.0))
    u1 = math.sqrt(max(x1, 0.0))
    B = x1 - x0 + k
    C = -k
    p = B / (2.0 * h)
    r = C / h / h  # not C / (h * h): no underflow at tiny h
    # the speed must stay positive inside: min of x over (0, 1)
    if C > 0.0 or C < 0.0:
        tm = -B / (2.0 * C)
        if 0.0 < tm < 1.0 and x0 + B * tm + C * tm * tm <= 0.0:
            return np.inf
    if u0 + u1 <= 0.0:
        return np.inf
    if x1 == 0.0:
        return _time_into_rest(h, x0, k)
    if x1 < x0:
        # the same time backwards (x(theta) mirrored: x1 to x0, the same kappa), so that the
        # root of s(t) = h lies where the speed is the larger one: into a near rest the root is
        # nearly double, Newton's residual test stops far from it (1e-6 of the time where
        # x1 = 1e-12 x0), and the time is ill-conditioned as a root there, not as an integral
        u0, u1 = u1, u0
        B = x0 - x1 + k
        p = B / (2.0 * h)
    # s(t) rises while sd > 0: the root of s(t) = h is the first time s reaches h, or the
    # turning point where the motion stops exactly at the end of the segment
    lo = 0.0
    t0 = hi = 2.0 * h / (u0 + u1)  # the time at kappa = 0: the first guess
    s0 = v0 = 0.0
    for it in range(200):  # an upper bracket: past h, or past the turning point
        s, v = _s_of_t(hi, u0, p, r)
        if it == 0:
            s0, v0 = s, v
        if s >= h or v <= 0.0:
            break
        lo = hi
        hi *= 2.0
    # Newton's first step from the first guess (close to the root, where the bracket's far end
    # is not: from there the steps fell below the bracket and bisected, 5 times on a line)
    t = t0 - (s0 - h) / v0 if v0 > 0.0 else -1.0
    if not (lo < t < hi):
        t = 0.5 * (lo + hi)
    for _ in range(200):
        s, v = _s_of_t(t, u0, p, r)
        f = s - h
        if f >= 0.0 or v <= 0.0:
            hi = t
        else:
            lo = t
        # converged: the residual at rounding, or the Newton step below 1e-15 of t (the
        # residual's own rounding, some ulps of h, can stay above 1e-15 h)
        if abs(f) <= 1e-15 * h and v > 0.0 or hi - lo <= 1e-15 * hi or v > 0.0 and abs(f) <= 1e-15 * t * v:
            break
        tn = t - f / v if v > 0.0 else -1.0
        if not (lo < tn < hi):
            tn = 0.5 * (lo + hi)
        t = tn
    return t


@njit(cache=True)
def floating_times(h, X, kappa, tau):
    """The floating times of every segment (``segment_time``); inf where it stops."""
    for i in range(h.shape[0]):
        tau[i] = segment_time(h[i], X[i], X[i + 1], kappa[i])


@njit(cache=True)
def advance(dt, u0, p, r):
    """Vectorized :func:`_s_of_t`: arrays of equal shape; returns (s, sd)."""
    s = np.empty_like(dt)
    v = np.empty_like(dt)
    for j in range(dt.shape[0]):
        s[j], v[j] = _s_of_t(dt[j], u0[j], p[j], r[j])
    return s, v
