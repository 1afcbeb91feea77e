"""An independent reference for general systems: the phase plane of a one-actuator system.

A system ``tau = I(q) qdd + b qd + k qd^2 + G cos q (+ Coulomb)`` along a monotone path
``q(s)`` has no velocity limit curve (``I q' != 0``), so its time-optimal motion is the
lower envelope of two curves in the phase plane: the largest acceleration forward from the
start and the largest deceleration backward from the end.  Here both are integrated by
``solve_ivp`` and the motion is timed by integrating it in time to their crossing.  Nothing
is shared with :func:`ftsolver.solve` (no segments, no linearization, no LP, no
certificate); it reaches damping (``b``), which toppra cannot hold.  Used by
``tests/solver/test_solver_general.py`` and ``benchmarks/phase_plane_truth.py``.

A problem is a dict of plain numbers (:func:`draw`): ``I0, I1`` (inertia
``I0 (1 + I1 sin q)``), ``b`` (damping), ``k`` (quadratic drag), ``G`` (gravity), ``c``
(Coulomb), ``lo, hi`` (the force bounds), ``q0, q1`` (the path's ends), ``wig`` (the path
``q0 + (q1 - q0) (s + wig sin(pi s))``, s in [0, 1]).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .systems import InverseDynamicsSystem, Path

__all__ = ["draw", "geometry", "system", "path", "sdd_range", "phase_plane_time", "stoppable_speed"]


def draw(rng, damped=None):
    """A random 1-DOF system and path (a dict of plain numbers); ``damped`` True / False
    forces damping on or off (None: either, evenly)."""
    p = dict(I0=rng.uniform(0.2, 3), I1=rng.uniform(-0.9, 0.9),
             b=rng.uniform(0.2, 2) if (damped if damped is not None else rng.random() < 0.5) else 0.0,
             k=rng.uniform(0, 1) * rng.integers(0, 2), G=rng.uniform(0, 10) * rng.integers(0, 2),
             c=rng.uniform(0, 2) * rng.integers(0, 2), lo=-rng.uniform(3, 20), hi=rng.uniform(3, 20),
             q0=rng.uniform(-2, 2), wig=rng.uniform(-0.3, 0.3) * rng.integers(0, 2))
    d = rng.uniform(0.3, 3.0) * rng.choice([-1.0, 1.0])
    p["q1"] = p["q0"] + d
    return p


def geometry(p, s):
    """q(s) = q0 + d (s + wig sin(pi s)) and its derivatives (monotone: |wig| < 1 / pi)."""
    s = np.asarray(s, float)
    d = p["q1"] - p["q0"]
    return (p["q0"] + d * (s + p["wig"] * np.sin(np.pi * s)),
            d * (1 + p["wig"] * np.pi * np.cos(np.pi * s)),
            -d * p["wig"] * np.pi ** 2 * np.sin(np.pi * s))


def system(p):
    def inverse_dynamics(q, qd, qdd):
        q, qd, qdd = (np.asarray(v, float) for v in (q, qd, qdd))
        return (p["I0"] * (1 + p["I1"] * np.sin(q)) * qdd + p["b"] * qd + p["k"] * qd * qd
                + p["G"] * np.cos(q))
    return InverseDynamicsSystem(inverse_dynamics, ((p["lo"], p["hi"]),),
                                 coulomb_friction=(p["c"],) if p["c"] else None)


def path(p, N):
    s = np.linspace(0.0, 1.0, N + 1)  # equally spaced: not graded towards the rests
    return Path(geometry(p, s)[0][:, None], s,
                geometry=lambda s: tuple(np.asarray(v)[:, None] for v in geometry(p, s)))


def sdd_range(p, s, sd):
    """The admissible path accelerations at (s, sd) from the bounds, in closed form."""
    q, qs, qss = (float(v) for v in geometry(p, s))
    inertia = p["I0"] * (1 + p["I1"] * math.sin(q))
    qd = qs * sd
    rest = (inertia * qss * sd * sd + p["b"] * qd + p["k"] * qd * qd + p["G"] * math.cos(q)
            + p["c"] * math.copysign(1.0, qs))  # Coulomb: the sign of the motion along the path
    lo, hi = (p["lo"] - rest) / (inertia * qs), (p["hi"] - rest) / (inertia * qs)
    return min(lo, hi), max(lo, hi)


def phase_plane_time(p, v0=0.0):
    """The minimum time from path speed ``v0`` to rest, or None where the curves do not give
    one cleanly (the end unreachable, or more than one crossing)."""
    if v0 == 0.0 and sdd_range(p, 0.0, 0.0)[1] <= 0 or sdd_range(p, 1.0, 0.0)[0] >= 0:
        return None

    def dx(which):  # x = sd^2: dx/ds = 2 sdd
        return lambda s, x: [2.0 * sdd_range(p, s, math.sqrt(max(x[0], 0.0)))[which]]

    opts = dict(dense_output=True, rtol=1e-11, atol=1e-13, max_step=1e-3)
    fwd = solve_ivp(dx(1), (0.0, 1.0), [v0 * v0], **opts)
    bwd = solve_ivp(dx(0), (1.0, 0.0), [0.0], **opts)
    if fwd.status != 0 or bwd.status != 0:
        return None
    ss = np.linspace(1e-6, 1 - 1e-6, 20001)
    d = fwd.sol(ss)[0] - bwd.sol(ss)[0]
    if np.any(np.minimum(fwd.sol(ss)[0], bwd.sol(ss)[0]) <= 0) or np.sum(np.diff(np.sign(d)) != 0) != 1:
        return None
    sw = brentq(lambda s: fwd.sol(s)[0] - bwd.sol(s)[0], ss[0], ss[-1], xtol=1e-14)
    at_switch = lambda t, y: y[0] - sw  # noqa: E731
    at_switch.terminal = True
    up = solve_ivp(lambda t, y: [y[1], sdd_range(p, y[0], max(y[1], 0.0))[1]], (0, 100), [0.0, v0],
                   events=at_switch, rtol=1e-12, atol=1e-14)
    down = solve_ivp(lambda t, y: [-y[1], -sdd_range(p, y[0], max(y[1], 0.0))[0]], (0, 100), [1.0, 0.0],
                     events=at_switch, rtol=1e-12, atol=1e-14)  # backward in time from the end
    return float(up.t_events[0][0] + down.t_events[0][0])


def stoppable_speed(p) -> float | None:
    """The fastest path speed at s = 0 from which full deceleration still brings the motion
    to rest at s = 1 (the max-deceleration curve integrated backward from the end), or None
    where that curve does not reach s = 0 with a positive speed."""
    brake = solve_ivp(lambda s, x: [2.0 * sdd_range(p, s, math.sqrt(max(x[0], 0.0)))[0]], (1.0, 0.0), [0.0],
                      rtol=1e-10, atol=1e-12)
    if brake.status != 0 or brake.y[0, -1] <= 0:
        return None
    return math.sqrt(brake.y[0, -1])
