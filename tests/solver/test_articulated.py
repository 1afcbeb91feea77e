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


def _planar_2r_urdf(m1, m2, l1, l2, effort, kind):
    """A planar 2R arm with point masses at the link tips (TwoLinkArm's model) as a URDF, in the
    X-Z plane (Pinocchio's gravity is -Z: the joint axes along -Y turn X towards +Z), with a
    fixed tool flange at the tip."""
    lim = (f'<limit effort="{effort}" velocity="10"/>' if kind == "continuous"
           else f'<limit lower="-10" upper="10" effort="{effort}" velocity="10"/>')
    zero = 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'
    return f'''<?xml version="1.0"?>
<robot name="planar2r">
  <link name="base"/>
  <link name="link1"><inertial><origin xyz="{l1} 0 0"/><mass value="{m1}"/><inertia {zero}/></inertial></link>
  <link name="link2"><inertial><origin xyz="{l2} 0 0"/><mass value="{m2}"/><inertia {zero}/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="{kind}"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 -1 0"/>{lim}</joint>
  <joint name="elbow" type="{kind}"><parent link="link1"/><child link="link2"/>
    <origin xyz="{l1} 0 0"/><axis xyz="0 -1 0"/>{lim}</joint>
  <joint name="flange" type="fixed"><parent link="link2"/><child link="tool"/><origin xyz="{l2} 0 0"/></joint>
</robot>'''


@pytest.mark.parametrize("kind", ["continuous", "revolute"])
def test_a_urdf_of_the_2r_arm_equals_the_hand_derived_model(tmp_path, kind):
    """A user's URDF of Example 385's arm (random masses and lengths; continuous joints, which
    Pinocchio holds as (cos q, sin q), or revolute ones; a fixed tool joint): Pinocchio's RNEA
    equals TwoLinkArm's Lagrangian model to 1e-12 of the forces, and the two solves agree."""
    from ftsolver import TwoLinkArm

    rng = np.random.default_rng(11 if kind == "continuous" else 12)
    m1, m2, l1, l2 = rng.uniform(0.5, 2.0, 4)
    effort = float(rng.uniform(40, 120))
    f = tmp_path / "planar2r.urdf"
    f.write_text(_planar_2r_urdf(m1, m2, l1, l2, effort, kind))
    robot = from_urdf(str(f))
    arm = TwoLinkArm(m1, m2, l1, l2, ((-effort, effort), (-effort, effort)))
    assert robot.n_dof == 2
    np.testing.assert_allclose(robot.limits, arm.limits)
    q, qd, qdd = (rng.uniform(-4, 4, (200, 2)) for _ in range(3))
    f_arm = arm.inverse_dynamics(q, qd, qdd)
    assert np.abs(robot.inverse_dynamics(q, qd, qdd) - f_arm).max() <= 1e-12 * np.abs(f_arm).max()
    # a chord of the circle halfway between the inner and the outer reach, 50 degrees wide:
    # it stays 0.9 of that radius from the base, clear of both singular circles
    r = 0.5 * (abs(l1 - l2) + l1 + l2)
    path = arm.line((r * math.cos(0.35), r * math.sin(0.35)), (r * math.cos(1.22), r * math.sin(1.22)), "up", 200)
    a, b = solve(arm, path), solve(robot, path)
    assert a.success and b.success, (a.message, b.message)
    assert abs(a.t_f - b.t_f) <= 1e-6 * a.t_f  # as the RRR arm and its URDF (the passes round to ~1e-9)


def test_a_urdf_joint_of_several_degrees_of_freedom_is_refused(tmp_path):
    f = tmp_path / "floating.urdf"
    f.write_text('''<?xml version="1.0"?>
<robot name="floater">
  <link name="world"/>
  <link name="body"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="float" type="floating"><parent link="world"/><child link="body"/></joint>
</robot>''')
    with pytest.raises(ValueError, match="more than one degree of freedom"):
        from_urdf(str(f))
