"""The chapter's node-stencil passes (``stencil="chapter"``, :mod:`ftsolver._chapter`),
compiled with numba when it is available (``ftsolver._jit``).

The default formulation is :mod:`ftsolver._reach`; these sweeps, which bracket and scan
the admissible rates, are kept only to reproduce the chapter's printed stencil.

Notation (chapter, eq. 14.76-14.79): nodes ``i = 0..s+1``, floating times
``tau_i = t_{i+1} - t_i`` for ``i = 0..s``.  The kernel works with the segment rates
``u_i = 1 / tau_i``.  At node ``i`` the previous rate is called ``p = u_{i-1}`` and the
next one ``u = u_i``; the ghost nodes of eq. 14.78-14.79 make ``p = u`` at both ends.

With ``d+ = q_{i+1} - q_i`` and ``d- = q_i - q_{i-1}`` every stencil has the form

    qd_i  = alpha(p, u) d+ + beta(p, u) d-
    qdd_i = gamma+(p, u) d+ - gamma-(p, u) d-

so for a mechanical system ``f = M qdd + qd^T C qd + D qd + g + c sign(qd)`` the
force of actuator ``k`` at node ``i`` is a closed form in ``(p, u)`` with eight
path-only coefficients per node and actuator (computed once, vectorized, by
:func:`ftsolver._chapter._coefficients`):

    f = gamma+ aP - gamma- aM + alpha^2 cPP + alpha beta cPM + beta^2 cMM
        + alpha dP + beta dM + g + cf sign(qd_k)

Coefficient layout ``C[i, k, :]``: ``aP, aM, cPP, cPM, cMM, dP, dM, g, cf, sgn, d+_k,
d-_k``; ``sgn`` is the sign of the joint velocity when it is fixed by the path (0 when
the joint reverses at that node and the sign must be computed from ``(p, u)``).

Stencils (only 1 is used; 0 was the node stencil of version 0.1):
    0, "consistent": exact when q(t) is quadratic in t over the two segments
        (``alpha = u^2/(u+p)``, ``beta = p^2/(u+p)``, ``gamma+ = 2u^2 p/(u+p)``,
        ``gamma- = 2u p^2/(u+p)``; see docs/method.md, "The printed equations").
    1, "chapter": the printed eq. 14.76-14.77.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import HAVE_NUMBA, drop_stale_kernel_caches, njit  # noqa: F401  (re-exported)


# status codes returned by ``run_passes``
OK = 0
FAIL_END = 1  # the final rest node has no admissible floating time
FAIL_BACKWARD = 2  # backward sweep: nothing at node i can still be brought to rest
FAIL_START = 3  # the start node has no admissible floating time
FAIL_FORWARD = 4  # forward sweep: no admissible floating time at node i
FAIL_CHECK = 5  # the final rest node is violated after the forward sweep

_NSCAN = 8


@njit(cache=True)
def _weights(p, u, stencil):
    """(alpha, beta, gamma+, gamma-) of the stencil; floats or arrays alike."""
    den = u + p
    if stencil == 0:
        al = u * u / den
        be = p * p / den
        gp = 2.0 * u * u * p / den
        gm = 2.0 * u * p * p / den
    else:
        al = u * p / den
        be = al
        q2 = u * u + p * p
        gp = 4.0 * u * u * u * p * p / (q2 * den)
        gm = 4.0 * u * u * p * p * p / (q2 * den)
    return al, be, gp, gm


@njit(cache=True)
def _force(c, al, be, gp, gm):
    """The force of one actuator from its coefficients ``c = C[i, k]`` and the weights."""
    f = (gp * c[0] - gm * c[1] + al * al * c[2] + al * be * c[3] + be * be * c[4]
         + al * c[5] + be * c[6] + c[7])
    if c[8] != 0.0:
        sg = c[9]
        if sg == 0.0:
            v = al * c[10] + be * c[11]
            if v == 0.0:
                v = gp * c[10] - gm * c[11]
            sg = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
        f += c[8] * sg
    return f


@njit(cache=True)
def _violation(C, lo, hi, i, p, u, stencil):
    """Largest normalized bound violation at node ``i``; <= 0 means admissible."""
    al, be, gp, gm = _weights(p, u, stencil)
    worst = -np.inf
    for k in range(C.shape[1]):
        f = _force(C[i, k], al, be, gp, gm)
        w = hi[i, k] - lo[i, k]
        a = (f - hi[i, k]) / w
        b = (lo[i, k] - f) / w
        if a > worst:
            worst = a
        if b > worst:
            worst = b
    return worst


@njit(cache=True)
def _viol_x(C, lo, hi, i, mode, fixed, x, stencil):
    # mode 0: x = u with p fixed (forward); 1: x = p with u fixed (backward);
    # 2: x = p = u (a rest node with its ghost).
    if mode == 0:
        return _violation(C, lo, hi, i, fixed, x, stencil)
    if mode == 1:
        return _violation(C, lo, hi, i, x, fixed, stencil)
    return _violation(C, lo, hi, i, x, x, stencil)


@njit(cache=True)
def _golden_min(C, lo, hi, i, mode, fixed, a, b, stencil):
    """Least violation over [a, b] (0 < a < b), golden section on log x.

    The violation is V-shaped in x inside the basin (the path acceleration is
    monotone there), so this finds the admissible interval however narrow it is.
    It stops at the first admissible point.
    """
    invphi = 0.6180339887498949
    la = math.log(a)
    lb = math.log(b)
    x1 = lb - invphi * (lb - la)
    x2 = la + invphi * (lb - la)
    f1 = _viol_x(C, lo, hi, i, mode, fixed, math.exp(x1), stencil)
    f2 = _viol_x(C, lo, hi, i, mode, fixed, math.exp(x2), stencil)
    for _ in range(200):
        if f1 <= 0.0 or f2 <= 0.0 or lb - la <= 1e-15:
            break
        if f1 < f2:
            lb, x2, f2 = x2, x1, f1
            x1 = lb - invphi * (lb - la)
            f1 = _viol_x(C, lo, hi, i, mode, fixed, math.exp(x1), stencil)
        else:
            la, x1, f1 = x1, x2, f2
            x2 = la + invphi * (lb - la)
            f2 = _viol_x(C, lo, hi, i, mode, fixed, math.exp(x2), stencil)
    if f2 <= f1:
        return math.exp(x2), f2
    return math.exp(x1), f1


@njit(cache=True)
def _boundary(C, lo, hi, i, mode, fixed, x_in, f_in, x_out, f_out, stencil):
    """Upper end of an admissible interval: x_in admissible, x_out > x_in not.

    Regula falsi (Illinois) with bisection safeguards, to ~1e-14 relative.
    """
    width_prev = x_out - x_in
    for _ in range(200):
        width = x_out - x_in
        if width <= 1e-14 * x_out:
            break
        if width > 0.5 * width_prev:
            xm = 0.5 * (x_in + x_out)
        else:
            xm = x_out - f_out * (x_out - x_in) / (f_out - f_in)
            if not (x_in < xm < x_out):
                xm = 0.5 * (x_in + x_out)
        width_prev = width
        fm = _viol_x(C, lo, hi, i, mode, fixed, xm, stencil)
        if fm <= 0.0:
            x_in = xm
            f_in = fm
            f_out *= 0.5  # Illinois: keep the stale end from stalling the secant
        else:
            x_out = xm
            f_out = fm
            f_in *= 0.5
    return x_in


@njit(cache=True)
def _largest_admissible(C, lo, hi, i, mode, fixed, a, b, stencil):
    """Largest x in [a, b] with violation <= 0, given that b itself is violated.

    A coarse scan from the top finds the admissible interval nearest to ``b``; where
    the scan sees none (a narrow interval) a golden section search for the least
    violation finds it.  Returns -1.0 when nothing in [a, b] is admissible.
    """
    fb = _viol_x(C, lo, hi, i, mode, fixed, b, stencil)
    x_out = b
    f_out = fb
    step = (b - a) / _NSCAN
    for j in range(1, _NSCAN + 1):
        x = a if j == _NSCAN else b - step * j
        fx = _viol_x(C, lo, hi, i, mode, fixed, x, stencil)
        if fx <= 0.0:
            return _boundary(C, lo, hi, i, mode, fixed, x, fx, x_out, f_out, stencil)
        x_out = x
        f_out = fx
    xm, fm = _golden_min(C, lo, hi, i, mode, fixed, a, b, stencil)
    if fm > 0.0:
        return -1.0
    x_out = min(b, xm + step)
    f_out = _viol_x(C, lo, hi, i, mode, fixed, x_out, stencil)
    if f_out <= 0.0:  # pragma: no cover - the scan point above is violated
        x_out = b
        f_out = fb
    return _boundary(C, lo, hi, i, mode, fixed, xm, fm, x_out, f_out, stencil)


@njit(cache=True)
def _rest_node_max(C, lo, hi, i, stencil):
    """Largest rate at a rest node (node 0 or s+1, whose ghost makes p = u)."""
    x = 1.0
    fx = _viol_x(C, lo, hi, i, 2, 0.0, x, stencil)
    n = 0
    if fx <= 0.0:
        while fx <= 0.0 and n < 400:
            x *= 2.0
            fx = _viol_x(C, lo, hi, i, 2, 0.0, x, stencil)
            n += 1
        if fx <= 0.0:
            return np.inf
        return _largest_admissible(C, lo, hi, i, 2, 0.0, 0.5 * x, x, stencil)
    while fx > 0.0 and n < 400:
        x *= 0.5
        fx = _viol_x(C, lo, hi, i, 2, 0.0, x, stencil)
        n += 1
    if fx > 0.0:
        return -1.0
    return _largest_admissible(C, lo, hi, i, 2, 0.0, x, 2.0 * x, stencil)


@njit(cache=True)
def _expand(C, lo, hi, i, mode, fixed, x_in, f_in, top, stencil):
    """From an admissible x_in, step up (growing steps) to a violated point below
    ``top``, then locate the boundary; ``top`` itself if it is admissible."""
    step = 1e-6 * x_in
    while True:
        x = x_in + step
        if x >= top:
            f_top = _viol_x(C, lo, hi, i, mode, fixed, top, stencil)
            if f_top <= 0.0:
                return top
            return _boundary(C, lo, hi, i, mode, fixed, x_in, f_in, top, f_top, stencil)
        fx = _viol_x(C, lo, hi, i, mode, fixed, x, stencil)
        if fx > 0.0:
            return _boundary(C, lo, hi, i, mode, fixed, x_in, f_in, x, fx, stencil)
        x_in = x
        f_in = fx
        step *= 8.0


@njit(cache=True)
def _p_max(C, lo, hi, i, u, rmax, rmin, restricted, stencil, guess=-1.0):
    """Largest admissible previous rate p at node i for the next rate u (-1: none).

    The basin ``rmin <= u/p <= rmax`` of Example 382 is where the path acceleration
    falls with p and rises with u.  Beyond ``u/p < rmin`` lies a spurious branch: a
    vanishing u (an endless pause) admits any p, because the stencil spreads the
    deceleration over the pause.  At a *fixed* u the acceleration still falls with p
    there, so with ``restricted=False`` the search may go past that edge (next to a
    rest node the exact answer sits right on it); only a search over u must not.
    ``guess`` (from the neighbouring node) starts the search when admissible.
    """
    a = u / rmax
    b = u / rmin
    top = b if restricted else 64.0 * b
    if a < guess < top:
        fg = _viol_x(C, lo, hi, i, 1, u, guess, stencil)
        if fg <= 0.0:
            return _expand(C, lo, hi, i, 1, u, guess, fg, top, stencil)
    f_top = _viol_x(C, lo, hi, i, 1, u, top, stencil)
    if f_top <= 0.0:
        if restricted:
            return top
        n = 0
        while f_top <= 0.0 and n < 200:
            a = top
            top *= 2.0
            f_top = _viol_x(C, lo, hi, i, 1, u, top, stencil)
            n += 1
        if f_top <= 0.0:
            return np.inf
        return _boundary(C, lo, hi, i, 1, u, a, -1.0, top, f_top, stencil)
    xm, fm = _golden_min(C, lo, hi, i, 1, u, a, top, stencil)
    if fm > 0.0:
        return -1.0
    return _boundary(C, lo, hi, i, 1, u, xm, fm, top, f_top, stencil)


@njit(cache=True)
def _backward_step(C, lo, hi, i, ubar, rmax, rmin, stencil, guess):
    """Upper bound of the rates u_{i-1} from which node i can still be passed with
    u_i <= ubar: ``max p over {(p, u) admissible at node i, u <= ubar}``.

    Usually the maximum sits on the cap ``u = ubar`` with node i saturated (the
    decelerating bang).  At the cap the search may leave the basin on the side of
    small ``u/p`` (next to a rest node the exact solution sits on its edge).  Where
    ``ubar`` lies beyond node i's maximum-velocity tip the maximum is at a smaller
    ``u``, found inside the basin by a log scan plus golden refinement.
    """
    p_cap = _p_max(C, lo, hi, i, ubar, rmax, rmin, False, stencil, guess)
    # The search over u keeps well inside the basin (u/p >= sqrt(rmin), halfway to
    # 1 on a log scale): towards its edge P*(u) grows spuriously as u shrinks.  A
    # genuine maximum-velocity tip lies near u/p = 1.
    rtip = math.sqrt(rmin)
    if p_cap > 0.0:
        if ubar < rtip * p_cap or p_cap == np.inf:
            return p_cap
        # Is P*(u) still rising at the cap?  Implicit slope of the active boundary.
        h = 1e-7
        g0 = _violation(C, lo, hi, i, p_cap, ubar, stencil)
        gp = _violation(C, lo, hi, i, p_cap * (1.0 + h), ubar, stencil) - g0
        gu = _violation(C, lo, hi, i, p_cap, ubar * (1.0 + h), stencil) - g0
        if gp > 0.0 and gu <= 0.0:
            return p_cap
    # maximize p_max(u) over u in (0, ubar]
    best_u = ubar
    best_p = p_cap
    nscan = 24
    for j in range(1, nscan + 1):
        uu = ubar * 10.0 ** (-3.0 * j / nscan)
        pp = _p_max(C, lo, hi, i, uu, rmax, rtip, True, stencil)
        if pp > best_p:
            best_p = pp
            best_u = uu
    if best_p <= 0.0:
        return -1.0
    la = math.log(best_u) - 3.0 / nscan
    lb = min(math.log(best_u) + 3.0 / nscan, math.log(ubar))
    invphi = 0.6180339887498949
    x1 = lb - invphi * (lb - la)
    x2 = la + invphi * (lb - la)
    f1 = _p_max(C, lo, hi, i, math.exp(x1), rmax, rtip, True, stencil)
    f2 = _p_max(C, lo, hi, i, math.exp(x2), rmax, rtip, True, stencil)
    for _ in range(60):
        if lb - la < 1e-12:
            break
        if f1 > f2:
            lb, x2, f2 = x2, x1, f1
            x1 = lb - invphi * (lb - la)
            f1 = _p_max(C, lo, hi, i, math.exp(x1), rmax, rtip, True, stencil)
        else:
            la, x1, f1 = x1, x2, f2
            x2 = la + invphi * (lb - la)
            f2 = _p_max(C, lo, hi, i, math.exp(x2), rmax, rtip, True, stencil)
    return max(best_p, f1, f2)


@njit(cache=True)
def run_passes(C, lo, hi, rmin, rmax, stencil, U, Ubar):
    """Backward sweep of the bounds ``Ubar``, then the forward sweep capped by them.

    ``U`` and ``Ubar`` (shape (s+1,)) are filled with the rates.  Returns
    ``(status, node)``; status 0 is success, otherwise one of the FAIL_* codes with the
    node where it failed.
    """
    N = C.shape[0]
    m = N - 1
    # Backward: the end rest node, then the rates that can still be brought to rest.
    Ubar[m - 1] = _rest_node_max(C, lo, hi, N - 1, stencil)
    if not (Ubar[m - 1] > 0.0):
        return FAIL_END, N - 1
    for i in range(m - 1, 0, -1):
        # the neighbour's ratio of rates is the first guess (it varies slowly)
        guess = -1.0
        if i < m - 1:
            guess = Ubar[i] * (Ubar[i] / Ubar[i + 1]) * (1.0 - 1e-3)
        Ubar[i - 1] = _backward_step(C, lo, hi, i, Ubar[i], rmax[i], rmin[i], stencil, guess)
        if not (Ubar[i - 1] > 0.0):
            return FAIL_BACKWARD, i
    # Forward: saturate at every node, never above what can still be stopped.
    u0 = _rest_node_max(C, lo, hi, 0, stencil)
    if not (u0 > 0.0):
        return FAIL_START, 0
    U[0] = min(u0, Ubar[0])
    for i in range(1, m):
        p = U[i - 1]
        top = Ubar[i]
        if _violation(C, lo, hi, i, p, top, stencil) <= 0.0:
            U[i] = top
            continue
        x = -1.0
        if i > 1:
            guess = p * (p / U[i - 2]) * (1.0 - 1e-3)
            if guess < top:
                fg = _violation(C, lo, hi, i, p, guess, stencil)
                if fg <= 0.0:
                    x = _expand(C, lo, hi, i, 0, p, guess, fg, top, stencil)
        if x < 0.0:
            a = rmin[i] * p
            if a >= top:
                a = 0.5 * top
            x = _largest_admissible(C, lo, hi, i, 0, p, a, top, stencil)
        if not (x > 0.0):
            return FAIL_FORWARD, i
        U[i] = x
    if _violation(C, lo, hi, N - 1, U[m - 1], U[m - 1], stencil) > 1e-9:
        return FAIL_CHECK, N - 1
    return OK, -1
