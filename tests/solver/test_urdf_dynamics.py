"""The compiled rigid-body dynamics of URDF robots (``ftsolver.rigid_body``) against Pinocchio's
own RNEA and CRBA: on real arms' URDF files (``tests/data/urdf``, from example-robot-data)
and on random kinematic trees with every joint kind it supports; and the solver on real arms
with it against the solver on Pinocchio's per-state calls and against toppra."""

from __future__ import annotations

import os

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from ftsolver import from_urdf, solve  # noqa: E402
from ftsolver.articulated import PinocchioSystem  # noqa: E402
from ftsolver.systems import Path  # noqa: E402

DATA = os.path.join(os.path.dirname(os.path.dirname(__file__)), "data", "urdf")
ARMS = {"ur5": None, "panda": [f"panda_joint{i}" for i in range(1, 8)], "kinova_j2s6s200": None, "xarm7": None}


def _arm(name, joints="arm"):
    return from_urdf(os.path.join(DATA, f"{name}.urdf"), joints=ARMS[name] if joints == "arm" else joints)


def _reference(system, q, qd, qdd):
    """Pinocchio's RNEA and CRBA, one state per call: (tau, M)."""
    model, data = system.model, system.data
    tau = np.array([pin.rnea(model, data, system.configuration(a), b, c) for a, b, c in zip(q, qd, qdd)])
    M = np.array([pin.crba(model, data, system.configuration(a)) for a in q])
    M = np.triu(M) + np.swapaxes(np.triu(M, 1), -1, -2)
    return tau, M


def _check_equal(system, rng, P=200, spread=3.0):
    n = system.n_dof
    q, qd, qdd = rng.uniform(-spread, spread, (3, P, n))
    tau, M = _reference(system, q, qd, qdd)
    g, _ = _reference(system, q, 0 * qd, 0 * qdd)
    scale = np.abs(tau).max() + np.abs(g).max() + np.abs(M).max() * (1 + spread**2)
    got = system.inverse_dynamics(q, qd, qdd)
    assert np.abs(got - tau).max() <= 1e-13 * scale
    assert np.abs(system.bias_forces(q, qd) - (tau - np.einsum("pij,pj->pi", M, qdd))).max() <= 1e-13 * scale
    a, b, e, c = system.path_terms(q, qd, qdd)
    h = tau - np.einsum("pij,pj->pi", M, qdd)  # M qdd removed: C(q, qd) qd + g
    assert np.abs(a - np.einsum("pij,pj->pi", M, qd)).max() <= 1e-13 * scale
    assert np.abs(b - (np.einsum("pij,pj->pi", M, qdd) + h - g)).max() <= 1e-13 * scale
    assert np.abs(c - g).max() <= 1e-13 * scale
    assert not e.any()
    # the forward dynamics (articulated-body algorithm) against Pinocchio's ABA
    model, data = system.model, system.data
    aba = np.array([pin.aba(model, data, system.configuration(a_), b_, t_) for a_, b_, t_ in zip(q, qd, tau)])
    assert np.abs(system.tree.forward_dynamics(q, qd, tau) - aba).max() <= 1e-11 * (np.abs(aba).max() + 1.0)
    assert np.abs(aba - qdd).max() <= 1e-8 * (np.abs(qdd).max() + 1.0)  # (the forces were qdd's)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_real_arms_dynamics_equal_pinocchios(name):
    system = _arm(name)
    assert system.tree is not None  # the compiled dynamics are the ones checked
    _check_equal(system, np.random.default_rng(sum(map(ord, name))))


def test_the_whole_panda_with_its_prismatic_fingers_equals_pinocchio():
    with pytest.warns(UserWarning, match="mimic"):
        system = _arm("panda", joints=None)
    kinds = {system.model.joints[j].shortname() for j in range(1, system.model.njoints)}
    assert any(k.startswith("JointModelP") for k in kinds), kinds
    _check_equal(system, np.random.default_rng(7), spread=0.04 * 25)


def _random_rotation(rng):
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def _unit(u):
    return u / np.linalg.norm(u)


def _random_tree(rng, nj):
    """A pinocchio.Model of ``nj`` joints of random supported kinds, each on a random earlier
    body (a branching tree, in depth-first order), random placements, inertias, armature and
    gravity."""
    model = pin.Model()
    model.gravity.linear = rng.normal(size=3) * 5
    makers = [pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ, pin.JointModelPX, pin.JointModelPY,
              pin.JointModelPZ, pin.JointModelRUBX, pin.JointModelRUBY, pin.JointModelRUBZ,
              lambda: pin.JointModelRevoluteUnaligned(_unit(rng.normal(size=3))),
              lambda: pin.JointModelPrismaticUnaligned(_unit(rng.normal(size=3)))]
    spine = [0]  # the last joint and its ancestors: Pinocchio's algorithms need a depth-first order
    for j in range(nj):
        parent = spine[int(rng.integers(len(spine)))]
        spine = spine[: spine.index(parent) + 1] + [j + 1]
        place = pin.SE3(_random_rotation(rng), rng.normal(size=3) * 0.4)
        joint = makers[int(rng.integers(len(makers)))]()
        jid = model.addJoint(parent, joint, place, f"j{j}")
        A = rng.normal(size=(3, 3)) * 0.3
        inertia = pin.Inertia(float(rng.uniform(0.1, 5.0)), rng.normal(size=3) * 0.3, A @ A.T + 0.01 * np.eye(3))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
    model.armature = rng.uniform(0.0, 0.5, model.nv)
    return model


@pytest.mark.parametrize("seed", range(6))
def test_random_trees_of_every_joint_kind_equal_pinocchio(seed):
    rng = np.random.default_rng(1000 + seed)
    model = _random_tree(rng, int(rng.integers(1, 9)))
    system = PinocchioSystem(model, force_limits=[(-100.0, 100.0)] * model.nv)
    assert system.tree is not None
    _check_equal(system, rng)


def test_a_joint_kind_it_does_not_know_keeps_pinocchios_calls():
    rng = np.random.default_rng(3)
    model = _random_tree(rng, 3)
    jid = model.addJoint(model.njoints - 1, pin.JointModelHZ(0.1), pin.SE3.Identity(), "helical")
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    jid = model.addJoint(jid, pin.JointModelRevoluteUnboundedUnaligned(), pin.SE3.Random(), "unbounded")
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    system = PinocchioSystem(model, force_limits=[(-100.0, 100.0)] * model.nv)
    assert system.tree is None and system.path_terms(*rng.normal(size=(3, 5, model.nv))) is None
    q, qd, qdd = rng.normal(size=(3, 4, model.nv))
    tau, _ = _reference(system, q, qd, qdd)
    assert np.allclose(system.inverse_dynamics(q, qd, qdd), tau, rtol=1e-12, atol=1e-12)
    # an axis not of length 1 (a URDF's always is): left to Pinocchio
    model = _random_tree(rng, 2)
    jid = model.addJoint(model.njoints - 1, pin.JointModelRevoluteUnaligned(np.array([0.0, 3.0, 4.0])),
                         pin.SE3.Random(), "long")
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    assert PinocchioSystem(model, force_limits=[(-1.0, 1.0)] * model.nv).tree is None


def test_a_massless_joint_is_left_to_the_solvers_check():
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    model.appendBodyToJoint(j1, pin.Inertia(2.0, np.array([0.3, 0, 0]), np.eye(3) * 0.1), pin.SE3.Identity())
    model.addJoint(j1, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.6, 0, 0])), "j2")  # moves nothing
    system = PinocchioSystem(model, force_limits=[(-10.0, 10.0)] * 2)
    assert system.tree is None
    with pytest.raises(ValueError, match="not positive definite"):
        solve(system, Path(np.linspace([0.0, 0.0], [1.0, 0.5], 21)))


def _line(a, b, segments=200):
    n = a.size
    geo = lambda s: (a + (b - a) * s[:, None], np.broadcast_to(b - a, (s.size, n)), np.zeros((s.size, n)))  # noqa: E731
    nodes = np.linspace(a, b, segments + 1)
    return Path(nodes, np.linspace(0, 1, segments + 1), geometry=geo), geo


@pytest.mark.parametrize("name", sorted(ARMS))
def test_solves_on_real_arms_equal_those_on_pinocchios_calls_and_toppra(name):
    from scipy.interpolate import CubicSpline

    toppra_ref = pytest.importorskip("ftsolver.toppra_ref")
    system = _arm(name)
    slow = _arm(name)
    object.__setattr__(slow, "_tree", None)  # the same robot through Pinocchio's per-state calls
    n = system.n_dof
    rng = np.random.default_rng(sum(map(ord, name)) + 1)
    solved = 0
    for kind in ("line", "spline", "line", "spline"):
        if kind == "line":
            path, geo = _line(*rng.uniform(-1.2, 1.2, (2, n)))
        else:
            path = Path.from_spline(CubicSpline([0, 1 / 3, 2 / 3, 1], rng.uniform(-1.2, 1.2, (4, n)),
                                                bc_type="clamped"), 200)
            geo = path.geometry
        fast, ref = solve(system, path, velocity_limits=None), solve(slow, path, velocity_limits=None)
        assert fast.success == ref.success
        if not fast.success:
            continue
        assert fast.verification.passed
        assert abs(fast.t_f - ref.t_f) <= 1e-9 * ref.t_f
        conv = toppra_ref.converged_time(system, toppra_ref.geometry_path(geo, n))
        assert abs(fast.t_f - conv) <= 1e-3 * conv, (kind, fast.t_f, conv)
        solved += 1
    assert solved >= 2


def test_a_mimic_joint_is_locked_with_a_warning_and_refused_as_a_moving_joint():
    with pytest.warns(UserWarning, match="mimic joints \\['panda_finger_joint2'\\] are locked"):
        whole = from_urdf(os.path.join(DATA, "panda.urdf"))
    names = [whole.model.names[j] for j in range(1, whole.model.njoints)]
    assert "panda_finger_joint2" not in names and "panda_finger_joint1" in names and whole.n_dof == 8
    with pytest.raises(ValueError, match="'panda_finger_joint2' mimics 'panda_finger_joint1'"):
        from_urdf(os.path.join(DATA, "panda.urdf"), joints=["panda_joint1", "panda_finger_joint2"])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the arm's joints chosen: the fingers are locked, nothing to say
        assert _arm("panda").n_dof == 7
