"""The solver on general user systems (``InverseDynamicsSystem``) against the phase plane.

A one-actuator system ``tau = I(q) qdd + b qd + k qd^2 + G cos q (+ Coulomb)`` along a path
``q(s)`` has no velocity limit curve (``I q' != 0``), so its time-optimal motion is the
lower envelope of two curves in the phase plane: the largest acceleration forward from the
start and the largest deceleration backward from the end, each integrated here by
``solve_ivp`` and timed by integrating the motion in time to the switch
(:mod:`ftsolver.phase_plane_ref`).  That shares nothing with the solver (no segments, no
linearization, no LP), and it reaches damping (``b``), which toppra cannot hold.  The
systems are drawn at random by the tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ftsolver import SlidingMass, TwoLinkArm, solve
from ftsolver.phase_plane_ref import draw, geometry, path, phase_plane_time, sdd_range, system
from ftsolver.systems import Path, PathGeometry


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
