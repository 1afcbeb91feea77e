"""The sliding mass's exact stepping, the only copy: ``m xdd + c xd + k x = f - fr sign(xd)``
over an interval of constant force, with Coulomb stick-slip by events.  The parameters are
read off :class:`ftsolver.SlidingMass`'s own equations (``linear_model``); the environment
(``envs.sliding_mass`` and its vector version) steps with these functions.
"""

from __future__ import annotations

import math

import numpy as np
from ._jit import njit
from .systems import SlidingMass

__all__ = ["linear_model", "propagate", "Propagator", "step_mass", "step_mass_with"]


def linear_model(system: SlidingMass):
    """(m, c, k, friction) read off the model's own equations (1): no private copy."""
    m = float(system.mass_matrix(np.zeros(1))[0, 0])
    k = float(system.bias_forces(np.ones(1), np.zeros(1))[0] - system.bias_forces(np.zeros(1), np.zeros(1))[0])
    c = float(system.bias_forces(np.zeros(1), np.ones(1))[0] - system.bias_forces(np.zeros(1), np.zeros(1))[0])
    fr = float(system.coulomb(np.zeros(1))[0])
    return m, c, k, fr


@njit(cache=True)
def _exp_augmented(a10, a11, t):
    """``exp(A t)`` of ``A = [[0, 1, 0], [a10, a11, 1], [0, 0, 0]]`` (the spring-damper with a
    constant input), as ``(Phi00, Phi01, Phi10, Phi11, Gamma0, Gamma1)``: Taylor series of
    the scaled matrix (norm <= 1/2, 20 terms: below 1e-18) and repeated squaring,
    ``[[Phi, Gamma], [0, 1]]^2 = [[Phi^2, Phi Gamma + Gamma], [0, 1]]``.  ~1 us, against
    ~100 us for scipy's expm."""
    norm = max(1.0, abs(a10) + abs(a11)) * abs(t)
    sq = 0
    while norm > 0.5:
        norm *= 0.5
        sq += 1
    h = t / (2.0 ** sq)
    # Phi = sum M^n h^n / n!, Gamma = sum_{n>=1} M^(n-1) b h^n / n!, M = [[0, 1], [a10, a11]], b = (0, 1)
    q00, q01, q10, q11 = 1.0, 0.0, 0.0, 1.0  # the current term of Phi
    p00, p01, p10, p11 = 1.0, 0.0, 0.0, 1.0
    r0, r1 = 0.0, h                           # the current term of Gamma
    g0, g1 = 0.0, h
    for n in range(1, 21):
        f = h / n
        q00, q01, q10, q11 = f * q01 * a10, f * (q00 + q01 * a11), f * q11 * a10, f * (q10 + q11 * a11)
        p00 += q00
        p01 += q01
        p10 += q10
        p11 += q11
        f = h / (n + 1)
        r0, r1 = f * r1, f * (a10 * r0 + a11 * r1)
        g0 += r0
        g1 += r1
    for _ in range(sq):
        g0, g1 = p00 * g0 + p01 * g1 + g0, p10 * g0 + p11 * g1 + g1
        p00, p01, p10, p11 = (p00 * p00 + p01 * p10, p00 * p01 + p01 * p11,
                              p10 * p00 + p11 * p10, p10 * p01 + p11 * p11)
    return p00, p01, p10, p11, g0, g1


@njit(cache=True)
def _damper(s, t):
    """exp(A t) for ``xdd = -s xd + u`` (no spring): v = e v0 + (1 - e)/s u, x = x0 + (1 - e)/s
    v0 + (t - (1 - e)/s)/s u, e = exp(-s t); series where s t is small."""
    st = s * t
    if st < 1e-5:
        g1 = t * (1.0 - st / 2.0 + st * st / 6.0)             # (1 - e)/s
        g2 = t * t * (0.5 - st / 6.0 + st * st / 24.0)        # (t - (1 - e)/s)/s
    else:
        g1 = -math.expm1(-st) / s
        g2 = (t - g1) / s
    return 1.0, g1, 0.0, math.exp(-st), g2, g1


@njit(cache=True)
def propagate(m, c, k, t):
    """``(Phi00, Phi01, Phi10, Phi11, Gamma0, Gamma1)``: the exact solution of
    ``m xdd + c xd + k x = u`` over ``t`` with ``u`` constant, ``y(t) = Phi y0 + Gamma u / m``:
    in closed form without a spring, else :func:`_exp_augmented`."""
    if k == 0.0:
        return _damper(c / m, t)
    return _exp_augmented(-k / m, -c / m, t)


@njit(cache=True)
def _zero_velocity_time(s, v, u):
    """Without a spring: when the velocity ``v`` reaches zero under the net acceleration
    ``u`` of the opposite sign (closed form; -1 if it does not)."""
    if u == 0.0 or v * u >= 0.0:
        return -1.0
    if s == 0.0:
        return -v / u
    return math.log1p(-s * v / u) / s  # v / u < 0: the argument is positive


class Propagator:
    """:func:`propagate` for one system, as a callable of ``t`` (the matrix ``A`` of the
    augmented system kept for reference)."""

    def __init__(self, m, c, k):
        self.m, self.c, self.k = float(m), float(c), float(k)
        self.A = np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, 1.0], [0.0, 0.0, 0.0]])
        self.s = c / m
        self.closed_form = k == 0.0  # no spring: exp(A t) in closed form

    def __call__(self, t):
        return propagate(self.m, self.c, self.k, float(t))

    def zero_velocity_time(self, v, u):
        """For no spring: when the velocity ``v`` reaches zero under the net acceleration
        ``u`` of the opposite sign (closed form; ``None`` if it does not)."""
        t = _zero_velocity_time(self.s, float(v), float(u))
        return None if t < 0.0 else t


@njit(cache=True)
def _velocity_root(m, c, k, x, v, u, s, T, tol):
    """The first time in (0, T] where the velocity of ``m xdd + c xd + k x = m u`` from
    ``(x, v)`` reaches zero, given that it has the sign ``s`` at 0 and not at ``T``: a time
    at or just past the root (the velocity there is 0 or of the other sign), within ``tol``
    of it.  Newton's method on the exact velocity (``propagate``), each iterate keeping the
    bracket; a bisection step where Newton would leave it.  Three to five propagations,
    where the bisection alone took about 47."""
    lo, hi = 0.0, T
    acc = u - (c * v + k * x) / m  # the acceleration at 0: the first guess is that of constant deceleration
    t = -v / acc if acc * s < 0.0 else 0.5 * T
    if not (0.0 < t < T):
        t = 0.5 * T
    for _ in range(100):
        q = propagate(m, c, k, t)
        vt = q[2] * x + q[3] * v + q[5] * u
        if vt * s > 0.0:
            lo = t
        else:
            hi = t
        if hi - lo < tol:
            return hi
        at = u - (c * vt + k * (q[0] * x + q[1] * v + q[4] * u)) / m
        tn = t - vt / at if at != 0.0 else 0.5 * (lo + hi)
        if abs(tn - t) < 0.25 * tol:  # converged: step just past the root to close the bracket
            tn = t + 0.5 * tol if vt * s > 0.0 else t - 0.5 * tol
        if not (lo < tn < hi):
            tn = 0.5 * (lo + hi)
        t = tn
    return hi


@njit(cache=True)
def step_mass(x, v, f, dt, m, fr, k, c, eps=1e-12):
    """Advance the mass over ``dt`` under the constant force ``f``, exactly: ``(x, v)``.

    Coulomb friction by events: while moving, friction opposes the velocity; when the
    velocity reaches zero the mass sticks if ``|f - k x| <= fr`` (static = kinetic
    coefficient), else it moves off in the direction of the net force.
    """
    return step_mass_with(x, v, f, dt, m, fr, k, c, propagate(m, c, k, dt), eps)


@njit(cache=True)
def step_mass_with(x, v, f, dt, m, fr, k, c, P, eps=1e-12):
    """:func:`step_mass` given ``P = propagate(m, c, k, dt)``, the whole interval's propagator
    (the same for every step of one system: many steps compute it once; with a spring it
    costs about a microsecond).  The same arithmetic, the same result to the bit."""
    t_left = dt
    for _ in range(8):  # a step holds at most a few stick/slip events
        if v == 0.0:
            net = f - k * x
            if abs(net) <= fr:
                return x, 0.0
            s = 1.0 if net > 0 else -1.0
        else:
            s = 1.0 if v > 0 else -1.0
        u = (f - s * fr) / m
        if t_left == dt:
            p00, p01, p10, p11, g0, g1 = P
        else:
            p00, p01, p10, p11, g0, g1 = propagate(m, c, k, t_left)
        x1 = p00 * x + p01 * v + g0 * u
        v1 = p10 * x + p11 * v + g1 * u
        if v1 * s > 0.0 or fr == 0.0:
            return x1, v1
        # the velocity reaches zero inside the interval: locate the event
        hi = t_left
        if k == 0.0 and c == 0.0:
            hi = min(t_left, -v / u) if u != 0 else t_left
        elif k == 0.0 and _zero_velocity_time(c / m, v, u) >= 0.0:
            hi = min(t_left, _zero_velocity_time(c / m, v, u))
        else:
            hi = _velocity_root(m, c, k, x, v, u, s, t_left, eps * dt)
        q = propagate(m, c, k, hi)
        x = q[0] * x + q[1] * v + q[4] * u
        v = 0.0
        t_left -= hi
        if t_left <= eps * dt:
            return x, 0.0
    return x, v
