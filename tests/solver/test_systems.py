"""The models against a Lagrangian derived here, numerically, from the energies."""

import math

import numpy as np
import pytest

from ftsolver import Path, SlidingMass, TwoLinkArm, polar_manipulator
from ftsolver.systems import polar_line


def lagrange_forces(T, V, q, qd, qdd, h=1e-5):
    """Generalized forces d/dt dL/dqd - dL/dq for L = T(q, qd) - V(q), by central
    differences (independent of the models' closed forms)."""
    n = len(q)
    L = lambda q_, qd_: T(q_, qd_) - V(q_)

    def dL_dqd(q_, qd_):
        return np.array([(L(q_, qd_ + h * e) - L(q_, qd_ - h * e)) / (2 * h) for e in np.eye(n)])

    # total time derivative of dL/dqd along (q, qd, qdd)
    dt = 1e-5
    ddt = (dL_dqd(q + dt * qd, qd + dt * qdd) - dL_dqd(q - dt * qd, qd - dt * qdd)) / (2 * dt)
    dLdq = np.array([(L(q + h * e, qd) - L(q - h * e, qd)) / (2 * h) for e in np.eye(n)])
    return ddt - dLdq


def test_two_link_arm_matches_lagrangian_of_tip_masses():
    arm = TwoLinkArm(m1=1.3, m2=0.7, l1=0.9, l2=1.1, g=9.81)

    def pos(q):
        p1 = arm.l1 * np.array([math.cos(q[0]), math.sin(q[0])])
        p2 = p1 + arm.l2 * np.array([math.cos(q[0] + q[1]), math.sin(q[0] + q[1])])
        return p1, p2

    def T(q, qd):
        # tip velocities from planar rigid-body kinematics (omega x r), not from M(q)
        w1, w12 = qd[0], qd[0] + qd[1]
        v1 = arm.l1 * w1 * np.array([-math.sin(q[0]), math.cos(q[0])])
        v2 = v1 + arm.l2 * w12 * np.array([-math.sin(q[0] + q[1]), math.cos(q[0] + q[1])])
        return 0.5 * arm.m1 * v1 @ v1 + 0.5 * arm.m2 * v2 @ v2

    def V(q):
        p1, p2 = pos(q)
        return arm.g * (arm.m1 * p1[1] + arm.m2 * p2[1])

    rng = np.random.default_rng(0)
    for _ in range(5):
        q, qd, qdd = rng.normal(size=(3, 2))
        ref = lagrange_forces(T, V, q, qd, qdd)
        np.testing.assert_allclose(arm.inverse_dynamics(q, qd, qdd), ref, rtol=1e-4, atol=1e-4)


def test_polar_manipulator_matches_lagrangian():
    sys_ = polar_manipulator(m1=5.0, m2=3.0, l1=0.5)

    def T(q, qd):
        th, r = q
        thd, rd = qd
        return 0.5 * 5.0 * (0.5 * thd) ** 2 + 0.5 * 3.0 * (rd**2 + (r * thd) ** 2)

    def V(q):
        return 9.81 * (5.0 * 0.5 + 3.0 * q[1]) * math.sin(q[0])

    rng = np.random.default_rng(1)
    for _ in range(5):
        q = np.array([rng.normal(), 1.0 + rng.random()])
        qd, qdd = rng.normal(size=(2, 2))
        np.testing.assert_allclose(sys_.inverse_dynamics(q, qd, qdd), lagrange_forces(T, V, q, qd, qdd),
                                   rtol=1e-4, atol=1e-4)


def test_forward_dynamics_inverts_inverse_dynamics():
    arm = TwoLinkArm()
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.normal(size=(3, 7, 2))
    f = arm.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(arm.forward_dynamics(q, qd, f), qdd, atol=1e-10)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_inverse_kinematics_round_trip_and_branch(elbow):
    arm = TwoLinkArm(l1=1.0, l2=0.8)
    xy = np.array([[1.2, 0.4], [-0.5, 1.1], [0.3, -1.4]])
    q = arm.inverse_kinematics(xy, elbow)
    np.testing.assert_allclose(arm.forward_kinematics(q), xy, atol=1e-12)
    assert np.all(np.sign(q[:, 1]) == (-1 if elbow == "up" else 1))
    # "up": the elbow lies to the left of the base-to-tip direction
    e = arm.elbow_position(q)
    cross = xy[:, 0] * e[:, 1] - xy[:, 1] * e[:, 0]
    assert np.all(np.sign(cross) == (1 if elbow == "up" else -1))


def test_bad_input_raises_with_the_value_and_the_fix():
    with pytest.raises(ValueError, match=r"mass=-1.0 must be positive"):
        SlidingMass(mass=-1.0)
    with pytest.raises(ValueError, match=r"does not exceed the friction"):
        SlidingMass(force_limits=(-10, 10), mu=1.2)
    with pytest.raises(ValueError, match=r"mu=nan is not finite"):
        SlidingMass(mu=float("nan"))
    with pytest.raises(ValueError, match=r"distance=0 is a zero-length path"):
        SlidingMass(distance=0.0)
    with pytest.raises(ValueError, match=r"low bound must be below the high bound"):
        SlidingMass(force_limits=(10, -10))
    with pytest.raises(ValueError, match=r"must bracket zero"):
        SlidingMass(force_limits=(1, 10))
    arm = TwoLinkArm()
    with pytest.raises(ValueError, match=r"outside the workspace"):
        arm.line((1.0, 1.5), (2.5, 0.0))
    with pytest.raises(ValueError, match=r"singular pose"):
        arm.line((2.0, 0.0), (0.5, 0.0))  # starts stretched out
    with pytest.raises(ValueError, match=r"zero-length"):
        arm.line((1.0, 1.0), (1.0, 1.0))
    with pytest.raises(ValueError, match=r'elbow=.sideways.: use "up" or "down"'):
        arm.inverse_kinematics([1.0, 1.0], "sideways")
    with pytest.raises(ValueError, match=r"coincide"):
        Path.from_nodes([0.0, 1.0, 1.0, 2.0])
    with pytest.raises(ValueError, match=r"NaN or inf"):
        Path.from_nodes([0.0, np.nan, 2.0])
    with pytest.raises(ValueError, match=r"segments=3.5 must be an integer"):
        SlidingMass().default_path(3.5)


def test_waypoint_path_rests_only_where_the_direction_reverses():
    m = SlidingMass()
    p = m.waypoint_path([0.0, 10.0, 5.0], 150)
    assert p.rest == (100,)
    assert p.nodes[100, 0] == 10.0
    p2 = m.waypoint_path([0.0, 4.0, 10.0], 100)
    assert p2.rest == ()


def test_polar_line_is_the_cartesian_line():
    p = polar_line((1.5, 1.0), (-1.0, 0.5), 50)
    th, r = p.nodes[:, 0], p.nodes[:, 1]
    np.testing.assert_allclose(np.stack([r * np.cos(th), r * np.sin(th)], -1), p.cartesian, atol=1e-12)


def test_atomic_writes_get_the_usual_permissions(tmp_path):
    import os
    import stat

    from ftsolver.io import write_json_atomic

    mask = os.umask(0o022)
    try:
        write_json_atomic(tmp_path / "a.json", {"x": 1})
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "a.json").stat().st_mode) == 0o644


def test_imports_go_one_way():
    """ftsolver <- envs <- baselines <- scripts: no module of a lower layer imports a higher
    one (nor stable-baselines3 below baselines)."""
    import ast
    import os

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    forbidden = {"ftsolver": ("envs", "baselines", "stable_baselines3", "train", "demo"),
                 "envs": ("baselines", "stable_baselines3", "train", "demo")}
    for pkg, bad in forbidden.items():
        for dirpath, _, files in os.walk(os.path.join(root, pkg)):
            for f in files:
                if not f.endswith(".py"):
                    continue
                tree = ast.parse(open(os.path.join(dirpath, f)).read())
                for node in ast.walk(tree):
                    names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                        [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
                    for n in names:
                        assert n.split(".")[0] not in bad, f"{pkg}/{f} imports {n}"


def test_the_arms_closed_form_path_terms_equal_the_generic_ones_and_its_geometry_the_ik():
    """The 2R's closed forms used by the solver (path terms from two calls of its equations,
    the 2x2 Jacobian solves of cartesian_geometry) against the generic route (mass matrix
    and bias forces probed by the solver, with its checks) and against finite differences
    of the inverse kinematics."""
    from ftsolver.solver import _point_terms

    class Generic(TwoLinkArm):  # the same equations, no closed form: the solver probes them
        def path_terms(self, q, qs, qss):
            return None

    rng = np.random.default_rng(5)
    for _ in range(5):
        p = dict(m1=rng.uniform(0.5, 2), m2=rng.uniform(0.5, 2), l1=rng.uniform(0.5, 1.5), l2=rng.uniform(0.5, 1.5))
        arm, gen = TwoLinkArm(**p), Generic(**p)
        q, qs, qss = rng.normal(size=(3, 50, 2))
        for x, y in zip(_point_terms(arm, q, qs, qss), _point_terms(gen, q, qs, qss)):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)
        r = 0.5 * (abs(arm.l1 - arm.l2) + arm.l1 + arm.l2)
        a, b = r * np.array([math.cos(0.3), math.sin(0.3)]), r * np.array([math.cos(0.9), math.sin(0.9)])
        s = np.linspace(0.2, 0.8, 7)
        for elbow in ("up", "down"):
            q0, q1, q2 = arm.line_geometry(a, b, s, elbow)
            e = 1e-5
            qp, qm = (arm.line_geometry(a, b, s + d, elbow)[0] for d in (e, -e))
            np.testing.assert_allclose(q1, (qp - qm) / (2 * e), rtol=1e-6, atol=1e-6)
            np.testing.assert_allclose(q2, (qp - 2 * q0 + qm) / e**2, rtol=1e-3, atol=1e-3)
