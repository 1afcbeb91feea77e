"""The planar 2R arm in JAX: Example 385's equations of motion, RK4 with sub-steps, and the
env's observation, success and failure, under torque control and under path control.

An independent implementation of ``ftsolver.systems.two_link_terms``, of the numba transition
of ``envs.two_link`` (``arm_transition``) and of its path control (``path_step`` on the path's
table of TOPP coefficients, the joint state by the line's inverse kinematics), over the same
instance row; ``tests/envs/test_functional.py`` holds them equal step for step (random states,
torques, arms and lines; ``observe_line`` and ``observe_bounds`` on and off; both controls),
float64, to rounding.
"""

from __future__ import annotations

import jax.numpy as jnp

from ..two_link import (LINE_RATE_TIME, _AX, _AY, _BX, _BY, _G, _HI0, _HI1, _L1, _L2, _LEN, _LINE_TOL, _LO0,
                        _LO1, _M1, _M2, _POS_TOL, _QG0, _QG1, _VEL_TOL)

INSTANCE_LINE_TOL = _LINE_TOL
"""The column of the tube's half-width ``line_tol`` in an instance row (``params.instances.P``)."""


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


def _accel(th, ph, thd, phd, tP, tQ, arm):
    A, B, F, hP, hQ = dynamics(th, ph, thd, phd, *arm)
    r0, r1 = tP - hP, tQ - hQ
    det = A * F - B * B
    return (F * r0 - B * r1) / det, (A * r1 - B * r0) / det


def rk4(y, tau, dt, nsub: int, arm):
    """``nsub`` classical RK4 steps of ``dt / nsub`` under the constant torques ``tau`` (on
    scalars: one fused computation)."""
    h = dt / nsub
    th, ph, thd, phd = y[0], y[1], y[2], y[3]
    tP, tQ = tau[0], tau[1]
    for _ in range(nsub):
        a1, b1 = _accel(th, ph, thd, phd, tP, tQ, arm)
        a2, b2 = _accel(th + 0.5 * h * thd, ph + 0.5 * h * phd, thd + 0.5 * h * a1, phd + 0.5 * h * b1, tP, tQ, arm)
        a3, b3 = _accel(th + 0.5 * h * (thd + 0.5 * h * a1), ph + 0.5 * h * (phd + 0.5 * h * b1),
                        thd + 0.5 * h * a2, phd + 0.5 * h * b2, tP, tQ, arm)
        a4, b4 = _accel(th + h * (thd + 0.5 * h * a2), ph + h * (phd + 0.5 * h * b2), thd + h * a3, phd + h * b3,
                        tP, tQ, arm)
        th, ph = th + h * (thd + h / 6.0 * (a1 + a2 + a3)), ph + h * (phd + h / 6.0 * (b1 + b2 + b3))
        thd, phd = thd + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4), phd + h / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
    return jnp.stack([th, ph, thd, phd])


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


# ------------------------------------------------------------------ path control
# the extra columns of a path-control instance: the path's parameter range (the line extended by
# line_tol where reachable), the elbow's sign (-1 up, +1 down); and its table (``PathTable``)
EXT_S0, EXT_S1, EXT_SGN = range(3)


def _table_row(tab, s, s0, s1):
    """Linear interpolation in the rows of ``tab`` (uniform in s over [s0, s1], s clamped)."""
    n = tab.shape[0] - 1
    x = (jnp.clip(s, s0, s1) - s0) / (s1 - s0) * n
    i = jnp.minimum(jnp.floor(x).astype(jnp.int32), n - 1)
    w = x - i
    return (1.0 - w) * tab[i] + w * tab[i + 1]


def _interval(tab, s, sd, lo, hi, s0, s1):
    """The admissible path accelerations at ``(s, sd)``: every ``a_k sdd + b_k sd^2 + c_k`` (the
    table's columns a0, a1, b0, b1, c0, c1) within the torque limits."""
    r = _table_row(tab, s, s0, s1)
    return _admissible(r[0:2], r[2:4], r[4:6], sd, lo, hi)


def _path_rk4(s, sd, frac, dt, nsub: int, tab, lo, hi, s0, s1):
    """RK4 on ``(s, sd)`` with ``sdd = lo + frac (hi - lo)`` of the admissible interval at every
    stage; ``ok`` False where an interval was empty (above the velocity limit)."""
    h = dt / nsub
    ok = jnp.ones((), bool)

    def acc(s_, sd_):
        lo_s, hi_s = _interval(tab, s_, sd_, lo, hi, s0, s1)
        return lo_s + frac * (hi_s - lo_s), lo_s <= hi_s

    for _ in range(nsub):
        k1, o1 = acc(s, sd)
        k2, o2 = acc(s + 0.5 * h * sd, sd + 0.5 * h * k1)
        k3, o3 = acc(s + 0.5 * h * (sd + 0.5 * h * k1), sd + 0.5 * h * k2)
        k4, o4 = acc(s + h * (sd + 0.5 * h * k2), sd + h * k3)
        ok = ok & o1 & o2 & o3 & o4
        s, sd = s + h * (sd + h / 6.0 * (k1 + k2 + k3)), sd + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return s, sd, ok


def line_pose(s, P, ext, tab):
    """The joint angles and their path derivatives at ``s`` on the instance's line: the inverse
    kinematics of ``a + s (b - a)`` on the instance's elbow, theta on the branch of the table's
    (the path's nodes'), ``q' = J^-1 (b - a)``."""
    l1, l2 = P[_L1], P[_L2]
    dX, dY = P[_BX] - P[_AX], P[_BY] - P[_AY]
    X, Y = P[_AX] + dX * s, P[_AY] + dY * s
    c2 = (X * X + Y * Y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    s2 = jnp.sqrt(jnp.maximum(1.0 - c2 * c2, 0.0)) * ext[EXT_SGN]
    k1, k2 = l1 + l2 * c2, l2 * s2
    r2 = k1 * k1 + k2 * k2
    c1, s1 = (X * k1 + Y * k2) / r2, (Y * k1 - X * k2) / r2
    th, ph = jnp.arctan2(s1, c1), jnp.arctan2(s2, c2)
    near = _table_row(tab, s, ext[EXT_S0], ext[EXT_S1])[6]
    th = th + 2.0 * jnp.pi * jnp.floor((near - th) / (2.0 * jnp.pi) + 0.5)
    c12, s12 = c1 * c2 - s1 * s2, s1 * c2 + c1 * s2
    J = jnp.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    qs = jnp.linalg.solve(J, jnp.stack([dX, dY]))
    return jnp.stack([th, ph]), qs


def path_observe(S, P, ext, tab, failed, observe_bounds: bool):
    """Observation, success, failure of the path state ``S = (s, sd)``: the joint state at ``s``
    (clamped to the range), the arm's evaluation with the failure given, then ``s - 1``,
    ``sd / 5`` and with ``observe_bounds`` the admissible interval's signed logs."""
    s, sd = S[0], S[1]
    s0, s1 = ext[EXT_S0], ext[EXT_S1]
    q, qs = line_pose(jnp.clip(s, s0, s1), P, ext, tab)
    y = jnp.concatenate([q, qs * sd])
    base, ok, _, tip = evaluate(y, P, False, False)
    ok = ok & ~failed
    extra = [s - 1.0, sd / 5.0]
    if observe_bounds:
        lo_s, hi_s = _interval(tab, s, sd, jnp.stack([P[_LO0], P[_LO1]]), jnp.stack([P[_HI0], P[_HI1]]), s0, s1)
        extra += [_signed_log(lo_s), _signed_log(hi_s)]
    return jnp.concatenate([base, jnp.stack(extra)]), ok, failed, y


def path_transition(S, P, ext, tab, a, dt, nsub: int, observe_bounds: bool):
    """One step of path control: the action's fraction of the admissible interval held over the
    step (re-evaluated at every RK4 stage), failure above the velocity limit or off the
    parameter range."""
    frac = 0.5 * (a[0] + 1.0)
    lo, hi = jnp.stack([P[_LO0], P[_LO1]]), jnp.stack([P[_HI0], P[_HI1]])
    s0, s1 = ext[EXT_S0], ext[EXT_S1]
    s, sd, ok = _path_rk4(S[0], S[1], frac, dt, nsub, tab, lo, hi, s0, s1)
    failed = ~ok | ~((s0 <= s) & (s <= s1))
    S = jnp.stack([s, sd])
    obs, success, failed, _ = path_observe(S, P, ext, tab, failed, observe_bounds)
    return S, obs, (dt, success, failed)
