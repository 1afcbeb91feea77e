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

import numpy as np
import pytest

from ftsolver import SlidingMass, TwoLinkArm, solve
from ftsolver.phase_plane_ref import draw, geometry, path, phase_plane_time, stoppable_speed, system
from ftsolver.systems import Path, PathGeometry


def _cases(seed, n, damped=None, moving=False):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        p = draw(rng, damped)
        v0 = 0.0
        if moving:
            fast = stoppable_speed(p)
            if fast is not None:
                v0 = float(rng.uniform(0.1, 0.9) * fast)  # below stopping in time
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


def _coulomb_arms(n):
    """Random 2R problems with Coulomb friction up to 0.3 of the torque range on both
    joints, on lines and arcs where both joints reverse (q' changes sign along the path)."""
    from ftsolver import InverseDynamicsSystem
    from ftsolver.problems import build, random_two_link

    rng = np.random.default_rng(0)
    out = []
    while len(out) < n:
        spec = random_two_link(rng)
        arm, p = build(spec, 10)
        lim = np.asarray(arm.limits)
        cf = rng.uniform(0, 0.3, 2) * np.minimum(-lim[:, 0], lim[:, 1])
        qs = p.geometry(np.linspace(0.0, 1.0, 2001))[1]
        if all(np.any(np.diff(np.sign(qs[:, k])) != 0) for k in range(2)):
            out.append((spec, InverseDynamicsSystem(arm.inverse_dynamics, arm.torque_limits,
                                                    coulomb_friction=tuple(cf))))
    return out


def test_coulomb_friction_where_joints_reverse():
    """Coulomb friction jumps by twice its magnitude where a joint reverses; inside a
    segment that made the time erratic in N and first order (one of these was 3.2e-3 slow at
    200 segments, 5.1e-4 at 400 and 1.4e-3 at 800).  The solver puts a node at every
    reversal and takes each segment's friction from inside it: second order, and toppra at
    16000 gridpoints (first order, so slower by its own 1e-5-ish error) agrees with the
    3200-segment time."""
    pytest.importorskip("toppra")
    from ftsolver.problems import build
    from ftsolver.toppra_ref import geometry_path, toppra_fast_time

    for spec, arm_system in _coulomb_arms(5):
        r = {N: solve(arm_system, build(spec, N)[1]) for N in (200, 400, 3200)}
        assert all(x.success for x in r.values()), [x.message for x in r.values()]
        assert all(x.node_index is not None for x in r.values())  # the reversals got nodes
        ref = r[3200].t_f
        e200, e400 = ((r[N].t_f - ref) / ref for N in (200, 400))
        assert abs(e200) <= 5e-4 and abs(e400) <= 1e-4, (spec, e200, e400)
        assert abs(e400) <= abs(e200) / 3.0 + 1e-7, (spec, e200, e400)
        tp = toppra_fast_time(arm_system, geometry_path(build(spec, 10)[1].geometry, 2), 16001)
        assert -1e-6 <= (tp - ref) / ref <= 1e-4, (spec, tp, ref)


def test_a_reversal_gets_a_node_and_friction_from_inside():
    """q(s) = sin(pi (s + 0.05)) reverses at s = 0.45, inside a segment of a 7-segment
    path: a node is added there, and the motion is certified on both sides of it.  (The
    reversal is a zero-inertia point too, ``a = I q' = 0``: the segments next to it, whose
    bound bulges by 7.5 % of the range, are halved as well, see ``BULGE_REFINE``.)"""
    from ftsolver import InverseDynamicsSystem

    s = np.linspace(0.0, 1.0, 8)
    geo = lambda s: (np.sin(np.pi * (s + 0.05))[:, None], np.pi * np.cos(np.pi * (s + 0.05))[:, None],  # noqa: E731
                     -np.pi ** 2 * np.sin(np.pi * (s + 0.05))[:, None])
    p = Path(geo(s)[0], s, geometry=geo)
    system = InverseDynamicsSystem(lambda q, qd, qdd: 2.0 * np.asarray(qdd), ((-10.0, 10.0),),
                                   coulomb_friction=(3.0,))
    r = solve(system, p)
    assert r.success, r.message
    (k,) = np.nonzero(np.abs(r.s - 0.45) < 1e-14)[0]
    assert k not in r.node_index
    np.testing.assert_array_equal(r.s[r.node_index], s)  # the given nodes kept
    assert abs(np.cos(np.pi * (r.s[k] + 0.05))) < 1e-14  # q' = 0 there
    # at q' = 0 the force has no hold on sdd (a = I q' = 0): it is I q'' sd^2 + friction, set
    # by the speed; the joint moves up before (friction +3) and down after (-3)
    before = r.control(r.t[k] - 1e-9)[0]
    after = r.control(r.t[k] + 1e-9)[0]
    assert after - before == pytest.approx(-6.0, abs=1e-3), (before, after)
    assert r.verification.passed


def test_every_status_is_named():
    """``Result.status`` is a ``Status``: the passes' codes, the certificate's, and the chapter
    stencil's (20 + its code)."""
    from ftsolver import SlidingMass, Status, solve
    from ftsolver import _chapter_kernel as K
    from ftsolver import _reach as R

    assert [Status.NO_SPEED, Status.START_TOO_FAST, Status.START_TOO_SLOW, Status.LOST_ADMISSIBILITY,
            Status.UNBOUNDED] == [R.FAIL_EMPTY, R.FAIL_START_FAST, R.FAIL_START_SLOW, R.FAIL_FORWARD, R.FAIL_UNBOUNDED]
    assert [Status.CHAPTER_END, Status.CHAPTER_BACKWARD, Status.CHAPTER_START, Status.CHAPTER_FORWARD,
            Status.CHAPTER_CHECK] == [20 + c for c in (K.FAIL_END, K.FAIL_BACKWARD, K.FAIL_START, K.FAIL_FORWARD,
                                                       K.FAIL_CHECK)]
    cases = [(SlidingMass(), {}), (SlidingMass(), {"start_speed": 100.0}), (SlidingMass(stiffness=5.0), {}),
             (SlidingMass(), {"stencil": "chapter"})]
    seen = set()
    for model, kw in cases:
        res = solve(model, segments=50, **kw)
        seen.add(Status(res.status))
        assert (res.status == Status.OK) == res.success
    assert {Status.OK, Status.START_TOO_FAST, Status.START_TOO_SLOW, Status.CERTIFICATE} <= seen
