"""The planar 2R arm in JAX, torque control: Example 385's equations of motion, RK4 with
sub-steps, and the env's observation, success and failure.

An independent implementation of ``ftsolver.systems.two_link_terms`` and of the numba
transition of ``envs.two_link`` (``arm_transition``), over the same instance row;
``tests/test_functional.py`` holds the two equal step for step (random states, torques,
arms and lines; ``observe_line`` and ``observe_bounds`` on and off), float64, to rounding.
"""

from __future__ import annotations

import jax.numpy as jnp

from ..two_link import (LINE_RATE_TIME, _AX, _AY, _BOUNDS, _BX, _BY, _G, _HI0, _HI1, _L1, _L2, _LEN, _LINE_TOL, _LO0,
                        _LO1, _M1, _M2, _NSUB, _POS_TOL, _QG0, _QG1, _VEL_TOL)


def dynamics(q0, q1, w0, w1, m1, m2, l1, l2, g):
    """Mass matrix ``[[A, B], [B, F]]`` and bias torques ``(hP, hQ)`` of the 2R of point masses
    at the link ends (joint angles ``q0`` from +X, ``q1`` relative; gravity along -Y): the
    torques are ``M qdd + h``."""
    c1 = jnp.cos(q1)
    k = m2 * l1 * l2
    A = (m1 + m2) * l1 ** 2 + m2 * l2 ** 2 + 2.0 * k * c1
    B = m2 * l2 ** 2 + k * c1
    F = m2 * l2 ** 2
    g2 = m2 * g * l2 * jnp.cos(q0 + q1)
    hP = -k * jnp.sin(q1) * (2.0 * w0 * w1 + w1 * w1) + (m1 + m2) * g * l1 * jnp.cos(q0) + g2
    hQ = k * jnp.sin(q1) * w0 * w0 + g2
    return A, B, F, hP, hQ


def _accel(y, tau, arm):
    A, B, F, hP, hQ = dynamics(y[0], y[1], y[2], y[3], *arm)
    r0, r1 = tau[0] - hP, tau[1] - hQ
    det = A * F - B * B
    return jnp.stack([y[2], y[3], (F * r0 - B * r1) / det, (A * r1 - B * r0) / det])


def rk4(y, tau, dt, nsub: int, arm):
    """``nsub`` classical RK4 steps of ``dt / nsub`` under the constant torques ``tau``."""
    h = dt / nsub
    for _ in range(nsub):
        k1 = _accel(y, tau, arm)
        k2 = _accel(y + 0.5 * h * k1, tau, arm)
        k3 = _accel(y + 0.5 * h * k2, tau, arm)
        k4 = _accel(y + h * k3, tau, arm)
        y = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return y


def _admissible(a, b, c, sd, lo, hi):
    """The path accelerations ``x`` with every ``a_k x + b_k sd^2 + c_k`` in ``[lo_k, hi_k]``."""
    rest = b * sd * sd + c
    pos, neg = a > 0, a < 0
    a_safe = jnp.where(a == 0, 1.0, a)
    low = jnp.where(pos, (lo - rest) / a_safe, jnp.where(neg, (hi - rest) / a_safe, -1e300))
    high = jnp.where(pos, (hi - rest) / a_safe, jnp.where(neg, (lo - rest) / a_safe, 1e300))
    return jnp.max(low), jnp.min(high)


def _signed_log(x):
    return jnp.sign(x) * jnp.log1p(jnp.abs(x))


def transition(S, P, a, dt, nsub: int, observe_line: bool, observe_bounds: bool):
    """One step of one row (the row layout of ``envs.two_link``; ``nsub`` static, the row's
    ``substeps``): torques from the action, RK4, then the observation and ``(elapsed,
    success, failure, tip x, tip y, P, Q)``."""
    tau = jnp.stack([P[_LO0] + 0.5 * (a[0] + 1.0) * (P[_HI0] - P[_LO0]),
                     P[_LO1] + 0.5 * (a[1] + 1.0) * (P[_HI1] - P[_LO1])])
    arm = (P[_M1], P[_M2], P[_L1], P[_L2], P[_G])
    y = rk4(S, tau, dt, nsub, arm)
    obs, ok, fail, tip = evaluate(y, P, observe_line, observe_bounds)
    return y, obs, (dt, ok, fail, tip[0], tip[1], tau[0], tau[1])


def evaluate(y, P, observe_line: bool, observe_bounds: bool):
    """Observation, success, failure (the tip off the segment by more than ``line_tol``) and the
    tip of the state ``y``."""
    th, ph, thd, phd = y[0], y[1], y[2], y[3]
    l1, l2 = P[_L1], P[_L2]
    x = l1 * jnp.cos(th) + l2 * jnp.cos(th + ph)
    yy = l1 * jnp.sin(th) + l2 * jnp.sin(th + ph)
    ax, ay, bx, by, L = P[_AX], P[_AY], P[_BX], P[_BY], P[_LEN]
    dx, dy = bx - ax, by - ay
    w = jnp.clip(((x - ax) * dx + (yy - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    off = jnp.hypot(x - ax - w * dx, yy - ay - w * dy)
    fail = off > P[_LINE_TOL]
    ok = (~fail) & (jnp.hypot(x - bx, yy - by) <= P[_POS_TOL]) & (jnp.maximum(jnp.abs(thd), jnp.abs(phd)) <= P[_VEL_TOL])
    obs = [(x - bx) / L, (yy - by) / L, (th - P[_QG0]) / jnp.pi, (ph - P[_QG1]) / jnp.pi, thd / 20.0, phd / 20.0]
    # the tip's velocity J(q) qd
    vx = -(l1 * jnp.sin(th) + l2 * jnp.sin(th + ph)) * thd - l2 * jnp.sin(th + ph) * phd
    vy = (l1 * jnp.cos(th) + l2 * jnp.cos(th + ph)) * thd + l2 * jnp.cos(th + ph) * phd
    if observe_line:
        ux, uy, tol = dx / L, dy / L, P[_LINE_TOL]
        obs += [((x - bx) * ux + (yy - by) * uy) / L, (-(x - bx) * uy + (yy - by) * ux) / tol,
                (vx * ux + vy * uy) / (5.0 * L), (-vx * uy + vy * ux) * LINE_RATE_TIME / tol]
    if observe_bounds:
        lo_s, hi_s = line_interval(th, ph, (vx * dx + vy * dy) / (L * L), dx, dy, P)
        obs += [_signed_log(lo_s), _signed_log(hi_s)]
    return jnp.stack(obs), ok, fail, (x, yy)


def line_interval(th, ph, sd, dX, dY, P):
    """The path accelerations along the line's direction ``(dX, dY)`` at path speed ``sd`` that
    the torque limits admit at the pose: ``tau = M q' sdd + (M q'' + h(q, q') - h(q, 0)) sd^2 +
    h(q, 0)``, with ``q' = J^-1 X'``, ``q'' = -J^-1 J' q'`` along the straight line."""
    l1, l2 = P[_L1], P[_L2]
    arm = (P[_M1], P[_M2], l1, l2, P[_G])
    s1, s12, c1, c12 = jnp.sin(th), jnp.sin(th + ph), jnp.cos(th), jnp.cos(th + ph)
    J = jnp.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    qs = jnp.linalg.solve(J, jnp.stack([dX, dY]))
    w12 = qs[0] + qs[1]
    jdot_qs = jnp.stack([-l1 * c1 * qs[0] ** 2 - l2 * c12 * w12 ** 2, -l1 * s1 * qs[0] ** 2 - l2 * s12 * w12 ** 2])
    qss = jnp.linalg.solve(J, -jdot_qs)
    A, B, F, h0P, h0Q = dynamics(th, ph, 0.0, 0.0, *arm)
    _, _, _, h1P, h1Q = dynamics(th, ph, qs[0], qs[1], *arm)
    Mqs = jnp.stack([A * qs[0] + B * qs[1], B * qs[0] + F * qs[1]])
    Mqss = jnp.stack([A * qss[0] + B * qss[1], B * qss[0] + F * qss[1]])
    b = Mqss + jnp.stack([h1P - h0P, h1Q - h0Q])
    c = jnp.stack([h0P, h0Q])
    return _admissible(Mqs, b, c, sd, jnp.stack([P[_LO0], P[_LO1]]), jnp.stack([P[_HI0], P[_HI1]]))
