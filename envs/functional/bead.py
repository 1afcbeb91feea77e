"""The bead on a chute in JAX: ``vd = -g sin(h) - mu g cos(h) sign(v) - c1 v - c2 v |v|`` along
the chute the action chooses, and the env's success (closest approach to B on the step's
chord, the arrival time found on it) and failure.

An independent implementation of ``ftsolver.bead.bead_step`` and of the numba transition of
``envs.brachistochrone``, over the same instance row (g, mu, c1, c2, bx, by, |AB|, speed
scale, pos_tol); ``tests/envs/test_functional.py`` holds the two equal step for step (friction and
drag on and off), float64, to rounding.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

SUBSTEPS = 8  # RK4 sub-steps with drag (the model's)
DRAG = (2, 3)  # the instance row's drag columns, c1 and c2


def _accel(v, grav, fr, c1, c2, start):
    """The chute acceleration; at ``v == 0`` friction opposes the direction ``start``."""
    forward = (v > 0.0) | ((v == 0.0) & (start > 0.0))
    return jnp.where(forward, grav - fr - c1 * v - c2 * v * v, grav + fr - c1 * v + c2 * v * v)


def _pieces(v, grav, fr, dt, dist=None, side=1.0):
    """Without drag: the motion as up to 4 constant-acceleration pieces, each up to a stop or the
    end of ``dt``, exactly (a stop where the speed reaches zero; static friction holds the bead
    while ``|g sin h| <= mu g cos h``).  ``(v, s)`` after ``dt``; with ``dist``, also the time at
    which ``s`` first reaches ``side * dist`` (``side`` +-1; ``dt`` if it does not): within a
    piece the bead moves one way, so the crossing is the root of a quadratic, taken in its stable
    form, in the pieces that move towards ``side``."""

    def piece(_, carry):
        v, s, t_left, done, hit = carry
        held = (v == 0.0) & (jnp.abs(grav) <= fr)
        a = jnp.where(v == 0.0, grav - jnp.sign(grav) * fr, grav - jnp.where(v >= 0.0, fr, -fr))
        stops = (a != 0.0) & (v * a < 0.0)
        t_stop = jnp.where(stops, -v / jnp.where(a == 0.0, 1.0, a), jnp.inf)
        t = jnp.minimum(t_left, t_stop)
        ns = s + v * t + 0.5 * a * t * t
        nv = jnp.where(t == t_stop, 0.0, v + a * t)
        nt = t_left - t
        end = held | (nt <= 0.0)
        keep = done | held
        if dist is not None:  # the piece's crossing of side s = dist, moving the way of side
            d = jnp.where(v != 0.0, jnp.sign(v), jnp.sign(a))
            u, alpha, c = side * v, side * a, dist - side * s
            disc = u * u + 2.0 * alpha * c
            den = u + jnp.sqrt(jnp.maximum(disc, 0.0))
            tau = jnp.where(den > 0.0, 2.0 * c / jnp.where(den > 0.0, den, 1.0), jnp.inf)
            reached = c <= 0.0  # at the piece's start already (dist 0: the start is the closest point)
            found = jnp.isinf(hit) & (reached | ((~keep) & (d == side) & (disc >= 0.0) & (tau <= t)))
            hit = jnp.where(found, (dt - t_left) + jnp.where(reached, 0.0, tau), hit)
        return (jnp.where(keep, v, nv), jnp.where(keep, s, ns), jnp.where(keep, t_left, nt), done | end, hit)

    z = jnp.zeros_like(v)
    vf, sf, _, _, hit = jax.lax.fori_loop(0, 4, piece, (v, z, dt + z, jnp.zeros((), bool), z + jnp.inf))
    return vf, sf, jnp.minimum(hit, dt)


def step(v, heading, dt, g, mu, c1, c2, drag: bool = True):
    """``(v, s)``: the signed speed along the chute of direction ``heading`` after ``dt`` and
    the signed distance run.  Without drag: :func:`_pieces`, exactly; with drag: RK4 in
    ``SUBSTEPS`` sub-steps.  ``drag`` (static) False compiles the drag-free motion alone (for
    rows whose ``c1 = c2 = 0``)."""
    ch, sh = jnp.cos(heading), jnp.sin(heading)
    grav, fr = -g * sh, mu * g * ch
    v0 = v
    vf, sf, _ = _pieces(v, grav, fr, dt)
    if not drag:
        return vf, sf

    h = dt / SUBSTEPS
    start = jnp.copysign(1.0, grav)  # at rest the bead starts the way gravity pulls

    def sub(_, carry):
        v, s = carry
        k1 = _accel(v, grav, fr, c1, c2, start)
        k2 = _accel(v + 0.5 * h * k1, grav, fr, c1, c2, start)
        k3 = _accel(v + 0.5 * h * k2, grav, fr, c1, c2, start)
        k4 = _accel(v + h * k3, grav, fr, c1, c2, start)
        return v + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), s + h * (v + h / 6.0 * (k1 + k2 + k3))

    vd, sd = jax.lax.fori_loop(0, SUBSTEPS, sub, (v0, jnp.zeros_like(v0)))
    held = (v0 == 0.0) & (jnp.abs(grav) <= fr)
    vd, sd = jnp.where(held, 0.0, vd), jnp.where(held, 0.0, sd)
    has_drag = (c1 != 0.0) | (c2 != 0.0)  # per row
    return jnp.where(has_drag, vd, vf), jnp.where(has_drag, sd, sf)


def _time_to_travel(v0, h, dist, side, dt, g, mu, c1, c2, needed, drag: bool = True):
    """When the bead, from speed ``v0`` on the chute ``h``, has run ``dist`` on the ``side``
    (+-1) where the step ends: without drag in closed form (:func:`_pieces`), with drag by 60
    bisections on the step's own motion.  Only where ``needed`` (an arrival; elsewhere ``dt``):
    under vmap the bisection runs while any row with drag needs it, so a batch without such an
    arrival (nearly every step) pays nothing for it, and ``drag`` (static) False compiles none."""

    def body(c):
        lo, hi, i = c
        mid = 0.5 * (lo + hi)
        short = side * step(v0, h, mid, g, mu, c1, c2)[1] < dist
        return jnp.where(short, mid, lo), jnp.where(short, hi, mid), i + 1

    ch, sh = jnp.cos(h), jnp.sin(h)
    grav, fr = -g * sh, mu * g * ch
    exact = _pieces(v0, grav, fr, dt, dist, side)[2]
    if not drag:
        return jnp.where(needed, exact, dt)
    has_drag = (c1 != 0.0) | (c2 != 0.0)
    i0 = jnp.where(needed & has_drag, 0, 60)
    bisected = jax.lax.while_loop(lambda c: c[2] < 60, body,
                                  (jnp.zeros_like(dt), jnp.asarray(dt, jnp.result_type(dt, v0)), i0))[1]
    return jnp.where(needed, jnp.where(has_drag & (dist > 0.0), bisected, exact), dt)


def transition(S, P, a, dt, drag: bool = True):
    """One step of one row: the chute of heading ``a pi / 2``, the step, success where the
    chord of the step passes within ``pos_tol`` of B (the elapsed time that of the closest
    approach: in closed form without drag, by bisection with it), failure past B by
    ``pos_tol`` or ``2 |AB|`` below it.  ``drag`` (static) False: rows without drag only."""
    g, mu, c1, c2, bx, by, dist, tol = P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[8]
    h = a[0] * jnp.pi / 2
    x0, y0, v0 = S[0], S[1], jnp.abs(S[2])
    v1, s = step(v0, h, dt, g, mu, c1, c2, drag)
    x1, y1 = x0 + s * jnp.cos(h), y0 + s * jnp.sin(h)
    dx, dy = x1 - x0, y1 - y0
    rx, ry = bx - x0, by - y0
    dd = dx * dx + dy * dy
    w = jnp.where(dd > 0, jnp.clip((rx * dx + ry * dy) / jnp.where(dd > 0, dd, 1.0), 0.0, 1.0), 0.0)
    ok = jnp.hypot(rx - w * dx, ry - w * dy) <= tol
    side = jnp.where(s < 0.0, -1.0, 1.0)  # B lies on the step's chord, ahead of it or behind
    elapsed = _time_to_travel(v0, h, w * jnp.abs(s), side, dt, g, mu, c1, c2, ok, drag)
    fail = (~ok) & ((x1 > bx + tol) | (y1 < by - 2 * dist))
    y = jnp.stack([x1, y1, v1])
    return y, observe(y, P), (elapsed, ok, fail, h)


def observe(S, P):
    return jnp.stack([(S[0] - P[4]) / P[6], (S[1] - P[5]) / P[6], jnp.abs(S[2]) / P[7]])
