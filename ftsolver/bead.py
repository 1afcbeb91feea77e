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

from ._chapter_kernel import njit

__all__ = ["forward_acceleration", "chute_acceleration", "bead_step", "bead_steps"]


@njit(cache=True)
def forward_acceleration(v, gt, c1, c2):
    """``vd`` while the bead moves forward (``v > 0``), with ``gt = grav - fr`` the
    along-chute gravity less friction.  Arithmetic only, so complex ``v`` works too (the
    planner's complex-step derivatives)."""
    return gt - c1 * v - c2 * v * v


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
