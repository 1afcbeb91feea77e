"""The bead on a chute in JAX: ``vd = -g sin(h) - mu g cos(h) sign(v) - c1 v - c2 v |v|`` along
the chute the action chooses, and the env's success (closest approach to B on the step's
chord, the arrival time found on it) and failure.

An independent implementation of ``ftsolver.bead.bead_step`` and of the numba transition of
``envs.brachistochrone``, over the same instance row (g, mu, c1, c2, bx, by, |AB|, speed
scale, pos_tol); ``tests/test_functional.py`` holds the two equal step for step (friction and
drag on and off), float64, to rounding.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

SUBSTEPS = 8  # RK4 sub-steps with drag (the model's)


def _accel(v, grav, fr, c1, c2, start):
    """The chute acceleration; at ``v == 0`` friction opposes the direction ``start``."""
    forward = (v > 0.0) | ((v == 0.0) & (start > 0.0))
    return jnp.where(forward, grav - fr - c1 * v - c2 * v * v, grav + fr - c1 * v + c2 * v * v)


def step(v, heading, dt, g, mu, c1, c2):
    """``(v, s)``: the signed speed along the chute of direction ``heading`` after ``dt`` and
    the signed distance run.  Without drag: constant accelerations between stops, exactly (a
    stop where the speed reaches zero; static friction holds the bead while ``|g sin h| <=
    mu g cos h``); with drag: RK4 in ``SUBSTEPS`` sub-steps."""
    ch, sh = jnp.cos(heading), jnp.sin(heading)
    grav, fr = -g * sh, mu * g * ch

    def piece(_, carry):  # without drag: one constant-acceleration piece up to a stop or the end
        v, s, t_left, done = carry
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
        return (jnp.where(keep, v, nv), jnp.where(keep, s, ns), jnp.where(keep, t_left, nt), done | end)

    v0 = v
    vf, sf, _, _ = jax.lax.fori_loop(0, 4, piece, (v, jnp.zeros_like(v), dt, jnp.zeros((), bool)))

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
    drag = (c1 != 0.0) | (c2 != 0.0)
    return jnp.where(drag, vd, vf), jnp.where(drag, sd, sf)


def _time_to_travel(v0, h, dist, dt, g, mu, c1, c2, needed):
    """When the bead, from speed ``v0`` on the chute ``h``, has run ``dist``: 60 bisections on
    the step's own motion (the distance grows with the time while the bead moves forward).  Only
    where ``needed`` (an arrival): under vmap the loop runs while any row needs it, so a batch
    without an arrival (nearly every step) pays nothing for it; elsewhere ``dt``."""

    def body(c):
        lo, hi, i = c
        mid = 0.5 * (lo + hi)
        short = jnp.abs(step(v0, h, mid, g, mu, c1, c2)[1]) < dist
        return jnp.where(short, mid, lo), jnp.where(short, hi, mid), i + 1

    i0 = jnp.where(needed, 0, 60)
    return jax.lax.while_loop(lambda c: c[2] < 60, body, (jnp.zeros_like(dt), jnp.asarray(dt, jnp.result_type(dt, v0)), i0))[1]


def transition(S, P, a, dt):
    """One step of one row: the chute of heading ``a pi / 2``, the step, success where the
    chord of the step passes within ``pos_tol`` of B (the elapsed time that of the closest
    approach), failure past B by ``pos_tol`` or ``2 |AB|`` below it."""
    g, mu, c1, c2, bx, by, dist, tol = P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[8]
    h = a[0] * jnp.pi / 2
    x0, y0, v0 = S[0], S[1], jnp.abs(S[2])
    v1, s = step(v0, h, dt, g, mu, c1, c2)
    x1, y1 = x0 + s * jnp.cos(h), y0 + s * jnp.sin(h)
    dx, dy = x1 - x0, y1 - y0
    rx, ry = bx - x0, by - y0
    dd = dx * dx + dy * dy
    w = jnp.where(dd > 0, jnp.clip((rx * dx + ry * dy) / jnp.where(dd > 0, dd, 1.0), 0.0, 1.0), 0.0)
    ok = jnp.hypot(rx - w * dx, ry - w * dy) <= tol
    elapsed = _time_to_travel(v0, h, w * jnp.abs(s), dt, g, mu, c1, c2, ok)
    fail = (~ok) & ((x1 > bx + tol) | (y1 < by - 2 * dist))
    y = jnp.stack([x1, y1, v1])
    return y, observe(y, P), (elapsed, ok, fail, h)


def observe(S, P):
    return jnp.stack([(S[0] - P[4]) / P[6], (S[1] - P[5]) / P[6], jnp.abs(S[2]) / P[7]])
