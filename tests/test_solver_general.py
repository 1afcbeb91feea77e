"""The solver on general user systems (``InverseDynamicsSystem``) against the phase plane.

A one-actuator system ``tau = I(q) qdd + b qd + k qd^2 + G cos q (+ Coulomb)`` along a path
``q(s)`` has no velocity limit curve (``I q' != 0``), so its time-optimal motion is the
lower envelope of two curves in the phase plane: the largest acceleration forward from the
start and the largest deceleration backward from the end, each integrated here by
``solve_ivp`` and timed by integrating the motion in time to the switch.  That shares
nothing with the solver (no segments, no linearization, no LP), and it reaches damping
(``b``), which toppra cannot hold.  The systems are drawn at random by the tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ftsolver import InverseDynamicsSystem, Path, SlidingMass, TwoLinkArm, solve
from ftsolver.systems import PathGeometry


def draw(rng, damped=None):
    """A random 1-DOF system and path (a dict of plain numbers)."""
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


def _cases(seed, n, damped=None, moving=False):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        p = draw(rng, damped)
        v0 = 0.0
        if moving:
            fast = solve_ivp(lambda s, x: [2.0 * sdd_range(p, s, math.sqrt(max(x[0], 0.0)))[0]],
                             (1.0, 0.0), [0.0], rtol=1e-10, atol=1e-12)
            if fast.status == 0 and fast.y[0, -1] > 0:
                v0 = float(rng.uniform(0.1, 0.9) * math.sqrt(fast.y[0, -1]))  # below stopping in time
        t = phase_plane_time(p, v0)
        if t is not None:
            out.append((p, v0, t))
    return out


@pytest.mark.parametrize("moving", [False, True])
def test_random_systems_against_the_phase_plane(moving):
    """Random systems with and without damping, from rest and from a moving start, on
    equally spaced paths: certified and within 1e-3 of the phase plane at 200 segments
    (the accuracy target of the 2R arm) and 1e-4 at 400."""
    for p, v0, t_true in _cases(1 + moving, 8, moving=moving):
        for N, tol in ((200, 1e-3), (400, 1e-4)):
            r = solve(system(p), path(p, N), start_speed=v0)
            assert r.success, (p, v0, r.message)
            assert abs(r.t_f - t_true) / t_true <= tol, (p, v0, N, r.t_f, t_true)


def test_damping_next_to_a_rest_is_second_order_on_an_equally_spaced_path():
    """With damping the speed grows like sqrt(distance) from a rest and puts a d^{3/2} term
    into sd^2; on equally spaced nodes the time was first order (the error halved from 200
    to 400 segments, 1.6e-3 slow at 200).  The solver now grades the nodes there."""
    for p, _, t_true in _cases(7, 4, damped=True):
        e200 = (solve(system(p), path(p, 200)).t_f - t_true) / t_true
        e400 = (solve(system(p), path(p, 400)).t_f - t_true) / t_true
        assert abs(e200) <= 2e-4, (p, e200)
        assert abs(e400) <= abs(e200) / 3.0 + 1e-7, (p, e200, e400)


def test_refined_motion_keeps_the_given_nodes_and_the_curve():
    p = dict(I0=1.0, I1=0.3, b=1.2, k=0.2, G=2.0, c=0.5, lo=-9.0, hi=8.0, q0=0.2, q1=1.9, wig=0.2)
    given = path(p, 120)
    r = solve(system(p), given)
    assert r.success, r.message
    assert r.node_index is not None and r.segments > given.segments
    np.testing.assert_array_equal(r.q[r.node_index], given.nodes)
    np.testing.assert_array_equal(r.s[r.node_index], given.s)
    np.testing.assert_allclose(r.q[:, 0], geometry(p, r.s)[0], rtol=0, atol=1e-14)
    # a spline path (no geometry given): the added nodes lie on the given nodes' spline
    spline = Path(given.nodes, given.s)
    rs = solve(system(p), spline)
    assert rs.success, rs.message
    q_spline = PathGeometry(spline).at(np.searchsorted(given.s, rs.s, side="right").clip(1, 120) - 1, rs.s)[0]
    np.testing.assert_allclose(rs.q, q_spline, rtol=0, atol=1e-13)
    assert abs(rs.t_f - r.t_f) / r.t_f < 1e-4  # the spline is that close to the curve


def test_graded_paths_are_left_alone():
    """The built-in paths are graded already: nothing is added."""
    for m in (SlidingMass(damping=1.5, stiffness=0.4, force_limits=(-10.0, 12.0)), SlidingMass(mu=0.3)):
        assert solve(m, segments=200).node_index is None
    arm = TwoLinkArm()
    assert solve(arm, arm.line((1.0, 1.5), (-1.0, 1.5), "up", 200)).node_index is None


def test_interior_rests_are_graded_too():
    """Exercise 8's reversal with damping on equally spaced legs: as accurate as on the
    graded legs at the same number of segments (1.45e-4 at 200 on both, against 3200
    graded segments), the rest node kept at rest."""
    m = SlidingMass(damping=1.5, force_limits=(-10.0, 12.0))
    uniform = solve(m, m.waypoint_path([0.0, 2.0, 0.5], 200, grid="uniform"))
    graded = solve(m, m.waypoint_path([0.0, 2.0, 0.5], 200))
    ref = solve(m, m.waypoint_path([0.0, 2.0, 0.5], 3200)).t_f
    assert uniform.success and graded.success
    assert uniform.node_index is not None
    assert abs(uniform.t_f - ref) <= 1.25 * abs(graded.t_f - ref)
    (rest,) = uniform.path.rest
    assert uniform.sd[rest] == 0.0


def test_damping_that_helps_braking_does_not_make_a_feasible_system_infeasible():
    """Found by fuzzing: gravity beyond the upper bound at the start, damping that helps the
    motion stay within it.  The first passes leave the damping out, and found no motion:
    ``success=False``, "no path speed ... can still be brought to the end", at every N.  A
    failure now counts only when a relaxation of the damped bounds fails as well."""
    p = dict(I0=0.5497, I1=-0.8406, b=1.0067, k=0.0, G=8.6048, c=0.0, lo=-14.3877, hi=7.5197,
             q0=0.1077, q1=-0.8682, wig=0.0097)
    t_true = phase_plane_time(p)
    assert t_true is not None
    r = solve(system(p), path(p, 400))
    assert r.success, r.message
    assert abs(r.t_f - t_true) / t_true <= 1e-4
