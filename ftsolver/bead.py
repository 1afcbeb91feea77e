"""The bead's model, the only copy: a bead sliding along a straight chute under gravity,
Coulomb friction (normal force ``m g cos(h)``) and drag ``m (c1 v + c2 v|v|)``.

Along a chute of direction ``h`` (from +X, down negative) the acceleration of the signed
speed ``v`` along it is

    vd = -g sin(h) - mu g cos(h) sign(v) - c1 v - c2 v |v|,

and at rest static friction holds the bead while ``|g sin(h)| <= mu g cos(h)``.  The
brachistochrone planner (:mod:`ftsolver.brachistochrone`, one chute per segment) and the
environment (``envs.brachistochrone``, one chute per step, and its vector version) use
these functions; numba-compiled where available.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit

__all__ = ["forward_acceleration", "forward_motion", "chute_acceleration", "bead_step", "bead_steps"]


@njit(cache=True)
def forward_acceleration(v, gt, c1, c2):
    """``vd`` while the bead moves forward (``v > 0``), with ``gt = grav - fr`` the
    along-chute gravity less friction.  Arithmetic only, so complex ``v`` works too (the
    planner's complex-step derivatives)."""
    return gt - c1 * v - c2 * v * v


@njit(cache=True)
def _log1p(z):
    """``log(1 + z)`` accurate for small ``z``, real or complex (Kahan's trick: numba has no
    complex log1p, and the complex-step derivatives run this code on complex inputs)."""
    w = 1.0 + z
    if w == 1.0:
        return z
    return np.log(w) * (z / (w - 1.0))


@njit(cache=True)
def _expm1(x):
    """``exp(x) - 1`` accurate for small ``x``, real or complex (Kahan's trick)."""
    u = np.exp(x)
    if u == 1.0:
        return x
    um1 = u - 1.0
    if um1 == -1.0:
        return um1
    return um1 * (x / np.log(u))


@njit(cache=True)
def _cosh_sinh(lam2, t):
    """``(cosh(l t) - 1, sinh(l t) / l)`` with ``l^2 = lam2`` of any sign (entire in
    ``lam2``: trigonometric where it is negative; a series where ``|lam2 t^2|`` is small)."""
    x = lam2 * t * t
    if abs(x) < 1e-2:
        cm1 = 0.5 * x * (1.0 + x / 12.0 * (1.0 + x / 30.0 * (1.0 + x / 56.0 * (1.0 + x / 90.0))))
        sh = t * (1.0 + x / 6.0 * (1.0 + x / 20.0 * (1.0 + x / 42.0 * (1.0 + x / 72.0))))
        return cm1, sh
    if lam2.real >= 0.0:
        lam = lam2 ** 0.5
        half = np.sinh(0.5 * lam * t)
        return 2.0 * half * half, np.sinh(lam * t) / lam
    om = (-lam2) ** 0.5
    half = np.sin(0.5 * om * t)
    return -2.0 * half * half, np.sin(om * t) / om


_SERIES_TERMS = 60


@njit(cache=True)
def _series_motion(v0, t, gt, c1, c2):
    """``(s, v)`` of :func:`forward_motion` by the Taylor series of ``v(t)`` about 0: with
    ``v = sum v_n t^n``, ``v_1 = gt - c1 v_0 - c2 v_0^2`` and ``(n + 1) v_(n+1) = -c1 v_n -
    c2 sum_(i+j=n) v_i v_j``; summed until two terms in a row fall below 1e-17 of the sum
    (one alone can be a zero coefficient: from rest without linear drag the series is odd);
    for ``|t| < R / 4``, R the radius of convergence, within about 30 terms."""
    c = np.zeros(_SERIES_TERMS, dtype=np.asarray(v0 + t + gt).dtype)
    c[0] = v0
    c[1] = gt - c1 * v0 - c2 * v0 * v0
    s = v0 * t + 0.5 * c[1] * t * t
    v = v0 + c[1] * t
    tn = t  # t^n
    small = False  # was the last term negligible (two in a row end the sum: a series can have zeros)
    for n in range(1, _SERIES_TERMS - 1):
        conv = 0.0 * c[0]
        for i in range(n + 1):
            conv = conv + c[i] * c[n - i]
        c[n + 1] = -(c1 * c[n] + c2 * conv) / (n + 1)
        tn = tn * t
        dv = c[n + 1] * tn
        v = v + dv
        ds = dv * t / (n + 2)
        s = s + ds
        now = abs(dv) <= 1e-17 * abs(v) and abs(ds) <= 1e-17 * abs(s)
        if now and small:
            break
        small = now
    return s, v


@njit(cache=True)
def forward_motion(v0, t, gt, c1, c2):
    """Distance and speed ``(s, v)`` after time ``t`` of forward motion along a chute from
    speed ``v0``: the exact solution of ``vd = gt - c1 v - c2 v^2``
    (:func:`forward_acceleration`).  A Riccati equation: ``v = y' / (c2 y)`` with
    ``y'' + c1 y' - gt c2 y = 0``, so ``y = exp(-c1 t / 2) (cosh(l t) + m sinh(l t) / l)``,
    ``l^2 = c1^2 / 4 + gt c2``, ``m = c2 v0 + c1 / 2``, and ``s = ln(y) / c2``; with
    ``c2 = 0`` the linear law ``v = w + (v0 - w) exp(-c1 t)``, ``w = gt / c1``.  Valid while
    the bead moves forward (``v > 0``: the caller checks; past the stop the formula runs on
    into negative speeds, and ``s`` is NaN once ``y <= 0``).  Arithmetic only (complex inputs
    work: the planner's complex-step derivatives)."""
    if c2 == 0.0:
        if c1 == 0.0:
            return v0 * t + 0.5 * gt * t * t, v0 + gt * t
        x = c1 * t
        om = -_expm1(-x)                                    # 1 - exp(-c1 t)
        if abs(x) < 0.1:  # (x - om) / x^2, whose direct form cancels for small x
            g2 = 0.5 - x / 6.0 * (1.0 - x / 4.0 * (1.0 - x / 5.0 * (1.0 - x / 6.0 * (1.0 - x / 7.0 * (1.0 - x / 8.0)))))
        else:
            g2 = (x - om) / (x * x)
        return v0 * t * (om / x) + gt * t * t * g2, v0 * (1.0 - om) + gt * t * (om / x)
    D = c1 * c1 + 4.0 * gt * c2  # 4 l^2, the discriminant of gt - c1 v - c2 v^2
    # The closed forms below cancel digits where the drag is weak: a terminal speed r+ far
    # above the bead's (real roots), or c1 / 2 far above c2 v (complex roots).  There, if well
    # inside the radius of convergence in t, the Taylor series instead: the poles of v are the
    # zeros of cosh(l t) + m sinh(l t) / l, none within |t| (|l| + |m|) <= 1/2 (it stays within
    # 0.65 of 1 there), and the series is used within a quarter of that.
    speed = abs(v0) + abs(gt * t)  # the bead's speed scale over the step
    if D.real > 0.0:
        weak = abs(2.0 * gt / (c1 + D ** 0.5)) > 1e3 * speed
    else:
        weak = 0.5 * abs(c1) > 1e3 * abs(c2) * speed
    if weak and abs(t) * (0.5 * abs(D) ** 0.5 + abs(c2 * v0 + 0.5 * c1)) <= 0.125:
        return _series_motion(v0, t, gt, c1, c2)
    if D.real > 0.0:
        # two real roots r+ > r-: (v - r+) / (v - r-) = rho exp(-k t), k = sqrt(D); written
        # without r- = -(c1 + k) / (2 c2) itself and without 1 - rho as a difference, so that
        # neither a small c2 (r- far away) nor a small k (rho near 1) cancels digits
        k = D ** 0.5
        rp = 2.0 * gt / (c1 + k)            # r+
        den = c2 * v0 + 0.5 * (c1 + k)      # c2 (v0 - r-) > 0
        rho_c = (v0 - rp) / den             # rho / c2
        one_m_rho = k / den                 # 1 - rho
        rho = c2 * rho_c
        om = -_expm1(-k * t)                # 1 - exp(-k t)
        x = rho * om / one_m_rho            # (1 - rho E) / (1 - rho) - 1
        if not ((1.0 + x).real > 0.0):
            return np.nan + 0.0 * x, -1.0 + 0.0 * x
        lx = _log1p(x) / x if x != 0.0 else 1.0 + 0.0 * x
        s = rp * t + rho_c * om / one_m_rho * lx
        # v = r+ + (v0 - r+) (1 - rho) E / (1 - rho E), the denominator as a sum
        v = rp + (v0 - rp) * one_m_rho * (1.0 - om) / (one_m_rho + rho * om)
        return s, v
    lam2 = 0.25 * D
    m = c2 * v0 + 0.5 * c1
    cm1, sh = _cosh_sinh(lam2, t)
    z = cm1 + m * sh  # y exp(c1 t / 2) - 1
    if not ((1.0 + z).real > 0.0):
        return np.nan + 0.0 * z, -1.0 + 0.0 * z
    s = (_log1p(z) - 0.5 * c1 * t) / c2
    v = ((lam2 * sh + m * (1.0 + cm1)) / (1.0 + z) - 0.5 * c1) / c2
    return s, v


@njit(cache=True)
def chute_acceleration(v, grav, fr, c1, c2, start):
    """``vd`` of the module docstring with ``grav = -g sin(h)`` and ``fr = mu g cos(h)``;
    at ``v == 0`` friction opposes the direction ``start`` the bead starts in."""
    forward = v > 0.0 or (v == 0.0 and start > 0.0)
    if forward:
        return forward_acceleration(v, grav - fr, c1, c2)
    return -forward_acceleration(-v, -grav - fr, c1, c2)  # the mirror image: moving backwards


@njit(cache=True)
def bead_step(x, y, v, heading, dt, g, mu, c1, c2, substeps=8):
    """Advance the bead along a straight chute of direction ``heading`` for ``dt``.

    The bead may run back down the chute (signed speed along it).  Without drag the
    motion is piecewise constant-acceleration, integrated exactly with the stop event;
    with drag by RK4 sub-steps.  Returns ``(x, y, v_signed, s)`` with ``s`` the signed
    distance travelled along the chute.
    """
    ch, sh = math.cos(heading), math.sin(heading)
    grav = -g * sh
    fr = mu * g * ch
    s = 0.0
    if c1 == 0.0 and c2 == 0.0:
        t_left = dt
        for _ in range(4):
            if v == 0.0:
                if abs(grav) <= fr:
                    break
                a = grav - math.copysign(fr, grav)
            else:
                a = grav - math.copysign(fr, v)
            t_stop = -v / a if (a != 0.0 and v * a < 0.0) else math.inf
            t = min(t_left, t_stop)
            s += v * t + 0.5 * a * t * t
            v = 0.0 if t == t_stop else v + a * t
            t_left -= t
            if t_left <= 0.0:
                break
    else:
        if v == 0.0 and abs(grav) <= fr:
            return x, y, 0.0, 0.0  # held by static friction
        h = dt / substeps
        start = math.copysign(1.0, grav)  # at rest the bead starts the way gravity pulls
        for _ in range(substeps):
            k1 = chute_acceleration(v, grav, fr, c1, c2, start)
            k2 = chute_acceleration(v + 0.5 * h * k1, grav, fr, c1, c2, start)
            k3 = chute_acceleration(v + 0.5 * h * k2, grav, fr, c1, c2, start)
            k4 = chute_acceleration(v + h * k3, grav, fr, c1, c2, start)
            s += h * (v + h / 6.0 * (k1 + k2 + k3))
            v += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x + s * ch, y + s * sh, v, s


@njit(cache=True)
def bead_steps(S, heading, dt, phys, out_s):
    """:func:`bead_step` for a batch: ``S`` (n, 3) rows ``(x, y, |v|)`` updated in place to
    ``(x, y, v_signed)``, ``heading`` (n,), ``phys`` (n, 4) rows ``(g, mu, c1, c2)``;
    ``out_s`` (n,) receives the signed distances."""
    for i in range(S.shape[0]):
        x, y, v, s = bead_step(S[i, 0], S[i, 1], S[i, 2], heading[i], dt, phys[i, 0], phys[i, 1],
                               phys[i, 2], phys[i, 3])
        S[i, 0], S[i, 1], S[i, 2] = x, y, v
        out_s[i] = s
