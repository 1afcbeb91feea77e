"""Exercise 14's articulated arm: the hand-derived model against Pinocchio's RNEA on the
shipped URDF (a different code path and a different derivation), and against toppra."""

import math

import numpy as np
import pytest

from ftsolver import solve
from ftsolver.articulated import ArticulatedArm, from_urdf

pin = pytest.importorskip("pinocchio")


def test_hand_derived_dynamics_equal_pinocchio_on_the_urdf():
    arm, robot = ArticulatedArm(), from_urdf()
    rng = np.random.default_rng(7)
    q, qd, qdd = (rng.uniform(-3, 3, (200, 3)) for _ in range(3))
    f_hand, f_pin = arm.inverse_dynamics(q, qd, qdd), robot.inverse_dynamics(q, qd, qdd)
    assert np.abs(f_hand - f_pin).max() <= 1e-9 * np.abs(f_pin).max()
    np.testing.assert_allclose(robot.limits, arm.limits)  # from the URDF's effort


def test_solutions_agree_to_1e_6():
    lim = ((-180.0, 180.0), (-300.0, 300.0), (-150.0, 150.0))
    arm, robot = ArticulatedArm(torque_limits=lim), from_urdf(force_limits=lim)
    path = arm.default_path(200)
    a, b = solve(arm, path), solve(robot, path)
    assert a.success and b.success, (a.message, b.message)
    assert abs(a.t_f - b.t_f) / a.t_f < 1e-6


def test_the_exercise_data_cannot_hold_the_arm_and_says_so():
    """|Q2| <= 100 N m cannot hold links 2 and 3 against gravity at P2: the static torque
    there exceeds the bound, so no motion ends at rest at P2."""
    arm = ArticulatedArm()
    path = arm.default_path(200)
    res = solve(arm, path)
    assert not res.success and res.t_f == math.inf
    assert "static forces exceed them" in res.message
    static = arm.bias_forces(path.nodes[-1], np.zeros(3))
    assert abs(static[1]) > 100.0


def test_end_points_and_elbow():
    arm = ArticulatedArm()
    for elbow in ("up", "down"):
        p = arm.line((1.1, 0.8, 0.5), (-1.0, 1.0, 0.35), elbow, 50)
        np.testing.assert_allclose(arm.forward_kinematics(p.nodes[[0, -1]]), [[1.1, 0.8, 0.5], [-1.0, 1.0, 0.35]],
                                   atol=1e-12)
        # elbow "up": the elbow above the line from the shoulder to the tip
        q = p.nodes[len(p.nodes) // 2]
        elbow_z = arm.d1 + arm.l2 * math.sin(q[1])
        tip = arm.forward_kinematics(q)
        mid_z = 0.5 * (arm.d1 + tip[2])
        assert (elbow_z > mid_z) == (elbow == "up")


@pytest.mark.parametrize("seed", range(3))
def test_random_lines_match_toppra(seed):
    toppra_ref = pytest.importorskip("ftsolver.toppra_ref")
    rng = np.random.default_rng(seed)
    arm = ArticulatedArm(torque_limits=((-250, 250), (-400, 400), (-200, 200)))
    while True:
        a, b = rng.uniform(-1.2, 1.2, (2, 3)) + np.array([0, 0, 1.0])
        try:
            path = arm.line(a, b, "up" if seed % 2 else "down", 400)
        except ValueError:
            continue
        d = np.linalg.norm(arm.forward_kinematics(path.nodes)[:, :2], axis=1)
        if np.linalg.norm(b - a) > 0.5 and d.min() > 0.3 and np.abs(np.sin(path.nodes[:, 2])).min() > 0.1:
            break
    res = solve(arm, path)
    t_ref = toppra_ref.converged_time(arm, toppra_ref.geometry_path(path.geometry, 3))
    assert res.success, res.message
    assert abs(res.t_f - t_ref) / t_ref < 1e-3, (res.t_f, t_ref)


def test_no_bump_between_the_check_points_at_a_switch():
    """A random RRR line (drawn by ftsolver.problems, seed 4242) whose motion, with the bounds
    checked at 9 points per segment only, exceeded actuator 2's bound by 2.9e-6 of its range
    inside the first eighth of the segment after a switch (3.2e-6 at 65 points), every check
    point inside.  The segments next to a switch are now checked 4x as densely, in the passes
    and in the certificate: checked here at 129 points per segment, independently."""
    arm = ArticulatedArm(l2=0.8371237734727046, l3=1.1159353537738164, m2=6.953151018040007,
                         m3=12.554081594812727,
                         torque_limits=((-215.58652910762953, 240.9680749492984),
                                        (-437.4233522661526, 552.8851220890449),
                                        (-211.0841666254265, 241.00066543137893)))
    res = solve(arm, arm.line((1.2500696423060313, 0.4499407332219931, 0.20532880056570857),
                              (0.3150845495443091, 0.6494783147488277, 0.8819796003175426), "down", 100))
    assert res.success and res.verification.switch_segments > 0
    assert res.verify(129).max_violation <= 1e-6
    assert "next to a switch" in res.message
