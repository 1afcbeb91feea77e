"""The sliding mass in JAX: ``m xdd + c xd + k x = f - fr sign(xd)`` stepped exactly over an
interval of constant force, with Coulomb stick-slip by events.

An independent implementation of the model of ``ftsolver.mass`` (the numba one the
Gymnasium env steps with): the propagator of the spring-damper is the matrix exponential of
the augmented system (scaling and squaring of its Taylor series, in matrix form) where there
is a spring and the closed form of the damper where there is none; the stop events are found by a bracketed Newton iteration on the exact
velocity.  ``tests/envs/test_functional.py`` holds the two equal on random states, forces and
instances (friction, damping and spring on and off), float64, to rounding.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ..sliding_mass import _C, _D, _FR, _HI, _K, _LO, _LS, _M, _PTOL, _VS, _VTOL

EVENTS = 8  # stick/slip events handled within one step (a step of the env holds at most a few)


def _damper(s, t):
    """``(Phi00, Phi01, Phi10, Phi11, Gamma0, Gamma1)`` of ``xdd = -s xd + u`` over ``t``:
    ``v = e v0 + (1 - e)/s u``, ``x = x0 + (1 - e)/s v0 + (t - (1 - e)/s)/s u``, ``e = exp(-s t)``;
    without damping (``s = 0``) the limits ``t`` and ``t^2 / 2``."""
    st = s * t
    small = jnp.abs(st) < 1e-4
    s_safe = jnp.where(small, 1.0, s)
    g1 = jnp.where(small, t * (1.0 - st / 2.0 + st * st / 6.0 - st ** 3 / 24.0), -jnp.expm1(-st) / s_safe)
    g2 = jnp.where(small, t * t * (0.5 - st / 6.0 + st * st / 24.0 - st ** 3 / 120.0), (t - g1) / s_safe)
    one, zero = jnp.ones_like(t), jnp.zeros_like(t)
    return one, g1, zero, jnp.exp(-st), g2, g1


def _spring(m, c, k, t):
    """The same with a spring: ``exp(A t)`` of the augmented ``A = [[0, 1, 0], [-k/m, -c/m, 1],
    [0, 0, 0]]`` by scaling and squaring: ``A t / 2^j`` with norm at most 1/2, its Taylor
    series to 18 terms (below 1e-19), then ``j`` squarings."""
    dtype = jnp.result_type(t, float)
    A = jnp.array([[0.0, 1.0, 0.0], [-k / m, -c / m, 1.0], [0.0, 0.0, 0.0]], dtype=dtype)
    norm = jnp.max(jnp.sum(jnp.abs(A), axis=1)) * jnp.abs(t)
    j = jnp.maximum(0, jnp.ceil(jnp.log2(jnp.maximum(norm, 1e-300) / 0.5))).astype(jnp.int32)
    X = A * (t / 2.0 ** j)
    E, term = jnp.eye(3, dtype=dtype), jnp.eye(3, dtype=dtype)
    for n in range(1, 19):
        term = term @ X / n
        E = E + term
    E = jax.lax.fori_loop(0, j, lambda _, E: E @ E, E)
    return E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2]


def propagate(m, c, k, t, spring: bool):
    """The exact solution of ``m xdd + c xd + k x = m u`` over ``t`` with ``u`` constant:
    ``y(t) = Phi y0 + Gamma u``.  ``spring`` (static): whether any instance has ``k != 0``
    (the matrix exponential is computed only then)."""
    d = _damper(c / m, t)
    if not spring:
        return d
    s = _spring(m, c, jnp.where(k == 0.0, 1.0, k), t)
    return tuple(jnp.where(k == 0.0, a, b) for a, b in zip(d, s))


def _stop_time(m, c, k, x, v, u, s, T, tol, spring, needed=True):
    """The first time in (0, T] where the velocity from ``(x, v)`` under ``u`` reaches zero,
    given its sign ``s`` at 0 and the other sign (or zero) at ``T``: a time at or just past the
    root, within ``tol``.  Closed forms without a spring; else Newton's method on the exact
    velocity, each iterate kept inside the bracket (bisection where Newton leaves it)."""
    # without a spring: v(t) = e v + (1 - e)/s' u reaches 0 at t = log1p(-s' v / u) / s'
    cm = c / m
    u_safe = jnp.where(u == 0.0, 1.0, u)
    cm_safe = jnp.where(cm == 0.0, 1.0, cm)
    arg = -cm * v / u_safe
    t_damped = jnp.where(cm == 0.0, -v / u_safe, jnp.log1p(jnp.maximum(arg, -1.0 + 1e-300)) / cm_safe)
    closed = jnp.where((u != 0.0) & (v * u < 0.0), jnp.minimum(T, t_damped), T)
    if not spring:
        return closed

    def vel(t):
        q = propagate(m, c, k, t, True)
        vt = q[2] * x + q[3] * v + q[5] * u
        xt = q[0] * x + q[1] * v + q[4] * u
        return vt, u - (c * vt + k * xt) / m

    def body(carry):
        lo, hi, t, i = carry
        vt, at = vel(t)
        pos = vt * s > 0.0
        lo, hi = jnp.where(pos, t, lo), jnp.where(pos, hi, t)
        tn = jnp.where(at != 0.0, t - vt / jnp.where(at == 0.0, 1.0, at), 0.5 * (lo + hi))
        tn = jnp.where(jnp.abs(tn - t) < 0.25 * tol, jnp.where(pos, t + 0.5 * tol, t - 0.5 * tol), tn)
        tn = jnp.where((lo < tn) & (tn < hi), tn, 0.5 * (lo + hi))
        return lo, hi, tn, i + 1

    acc0 = u - (c * v + k * x) / m
    t0 = jnp.where(acc0 * s < 0.0, -v / jnp.where(acc0 == 0.0, 1.0, acc0), 0.5 * T)
    t0 = jnp.where((0.0 < t0) & (t0 < T), t0, 0.5 * T)
    # where no stop is needed (or no spring) the bracket starts closed: no iteration
    zero = jnp.where(needed & (k != 0.0), jnp.zeros_like(T), T)
    _, hi, _, _ = jax.lax.while_loop(lambda cr: (cr[1] - cr[0] >= tol) & (cr[3] < 100), body, (zero, T, t0, 0))
    return jnp.where(k == 0.0, closed, hi)


def step(x, v, f, dt, m, fr, k, c, spring: bool = True, eps=1e-12):
    """Advance the mass over ``dt`` under the constant force ``f``, exactly: ``(x, v)``.
    While moving, friction ``fr`` opposes the velocity; when the velocity reaches zero the mass
    sticks where ``|f - k x| <= fr`` (static = kinetic), else it moves off the way the net
    force pulls."""

    def event(carry):
        x, v, t_left, done, i = carry
        net = f - k * x
        stuck = (v == 0.0) & (jnp.abs(net) <= fr)
        s = jnp.where(v == 0.0, jnp.sign(net), jnp.sign(v))
        u = (f - s * fr) / m
        q = propagate(m, c, k, t_left, spring)
        x1 = q[0] * x + q[1] * v + q[4] * u
        v1 = q[2] * x + q[3] * v + q[5] * u
        through = (v1 * s > 0.0) | (fr == 0.0)  # no stop within the interval: its end
        te = _stop_time(m, c, k, x, v, u, s, t_left, eps * dt, spring, ~(done | stuck | through))
        qe = propagate(m, c, k, te, spring)
        xe = qe[0] * x + qe[1] * v + qe[4] * u
        t_rest = t_left - te
        end = stuck | through | (t_rest <= eps * dt)
        nx = jnp.where(stuck, x, jnp.where(through, x1, xe))
        nv = jnp.where(stuck, 0.0, jnp.where(through, v1, 0.0))
        nt = jnp.where(through | stuck, t_left, t_rest)
        return (jnp.where(done, x, nx), jnp.where(done, v, nv), jnp.where(done, t_left, nt), done | end, i + 1)

    # a step ends after at most EVENTS stops (under vmap the loop runs while any row goes on)
    x, v, _, _, _ = jax.lax.while_loop(lambda cr: ~cr[3] & (cr[4] < EVENTS), event,
                                       (x, v, dt, jnp.zeros((), bool), 0))
    return x, v


def transition(S, P, a, dt, spring: bool = True):
    """One step of one row (the row layout of ``envs.sliding_mass``): the action in [-1, 1]
    mapped onto the force limits, the exact step, the observation ``((x - d) / L, v / V)``
    and ``(elapsed, success, failure, force)``."""
    f = P[_LO] + 0.5 * (a[0] + 1.0) * (P[_HI] - P[_LO])
    x, v = step(S[0], S[1], f, dt, P[_M], P[_FR], P[_K], P[_C], spring)
    return jnp.stack([x, v]), observe(jnp.stack([x, v]), P), (dt, success(jnp.stack([x, v]), P), False, f)


def observe(S, P):
    return jnp.stack([(S[0] - P[_D]) / P[_LS], S[1] / P[_VS]])


def success(S, P):
    return (jnp.abs(S[0] - P[_D]) <= P[_PTOL]) & (jnp.abs(S[1]) <= P[_VTOL])
