"""Joint velocity, joint acceleration and tool-speed limits: closed forms on the sliding mass,
toppra's own constraints on real arms' URDF files, an independent tool-speed bound through
Pinocchio's frame Jacobian, and refusals."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from ftsolver import SlidingMass, from_urdf, solve
from ftsolver.systems import Path

DATA = os.path.join(os.path.dirname(os.path.dirname(__file__)), "data", "urdf")


def _mass(m=2.0, F=10.0, D=5.0):
    return SlidingMass(mass=m, force_limits=(-F, F), distance=D)


@pytest.mark.parametrize("v, A", [(1.5, None), (None, 2.0), (1.5, 2.0), (3.0, 4.0), (100.0, None)])
def test_the_mass_with_speed_and_acceleration_limits_meets_the_closed_form(v, A):
    m, F, D = 2.0, 10.0, 5.0
    a = min(F / m, A if A is not None else math.inf)  # the acceleration the motion can use
    v_peak = math.sqrt(a * D)  # bang-bang's top speed
    t_exact = 2 * math.sqrt(D / a) if v is None or v >= v_peak else D / v + v / a
    res = solve(_mass(m, F, D), segments=400, velocity_limits=v, acceleration_limits=A)
    assert res.success, res.message
    assert abs(res.t_f - t_exact) <= 2e-6 * t_exact, (res.t_f, t_exact)
    assert res.verification.passed
    if v is not None or A is not None:
        margins = res.verification.margins
        assert set(margins) == {"force"} | ({"velocity"} if v is not None else set()) | \
            ({"acceleration"} if A is not None else set())
        assert all(val <= 1e-6 for val in margins.values())
        # the motion at a controller's rate keeps the limits, and the forces are the actuator's
        traj = res.sample(1e-3)
        assert traj["forces"].shape == traj["q"].shape
        if v is not None:
            assert np.abs(traj["qd"]).max() <= v * (1 + 1e-6)
        if A is not None:
            assert np.abs(traj["qdd"]).max() <= A * (1 + 1e-6)
        assert np.abs(traj["forces"]).max() <= F * (1 + 1e-6)


def test_rows_are_named_and_a_speed_limit_is_no_row_where_it_is_inf():
    res = solve(_mass(), segments=100, velocity_limits=[np.inf], acceleration_limits=3.0)
    assert res.row_names == ("force 0", "acceleration 0")
    assert res.forces.shape[1] == res.limits.shape[0] == 2
    assert solve(_mass(), segments=100).row_names == ("force 0",)


@pytest.mark.parametrize("bad", ["fast", [1.0, 2.0], [0.0], [-1.0], [np.nan], [True], {"a": 1}, [1e-300]])
def test_bad_limits_are_refused_by_name(bad):
    with pytest.raises(ValueError, match="velocity_limits"):
        solve(_mass(), segments=50, velocity_limits=bad)
    if not isinstance(bad, str):
        with pytest.raises(ValueError, match="acceleration_limits"):
            solve(_mass(), segments=50, acceleration_limits=bad)


def test_limits_with_the_chapter_stencil_and_a_tool_speed_without_frames_are_refused():
    with pytest.raises(ValueError, match="chapter stencil"):
        solve(_mass(), segments=50, stencil="chapter", velocity_limits=1.0)
    with pytest.raises(ValueError, match="frames"):
        solve(_mass(), segments=50, tool_speed=("tool", 1.0))
    for bad in (("tool",), ("tool", -1.0), ("tool", np.inf), ("tool", 1e-300), "tool"):
        with pytest.raises(ValueError, match="tool_speed"):
            solve(_mass(), segments=50, tool_speed=bad)


pin = pytest.importorskip("pinocchio")
ARMS = {"ur5": None, "panda": [f"panda_joint{i}" for i in range(1, 8)], "kinova_j2s6s200": None, "xarm7": None}


def _arm(name, **kw):
    return from_urdf(os.path.join(DATA, f"{name}.urdf"), joints=ARMS[name], **kw)


def _line(a, b, segments=200):
    n = a.size
    geo = lambda s: (a + (b - a) * s[:, None], np.broadcast_to(b - a, (s.size, n)), np.zeros((s.size, n)))  # noqa: E731
    return Path(np.linspace(a, b, segments + 1), np.linspace(0, 1, segments + 1), geometry=geo), geo


def test_from_urdf_reads_the_velocity_limits_and_solve_applies_them():
    robot = _arm("ur5")
    assert np.allclose(robot.velocity_limits, [3.15, 3.15, 3.15, 3.2, 3.2, 3.2])
    assert _arm("ur5", velocity_limits=None).velocity_limits is None
    assert np.allclose(_arm("ur5", velocity_limits=2.0).velocity_limits, 2.0)
    with pytest.raises(ValueError, match="velocity_limits"):
        _arm("ur5", velocity_limits="fast")
    path, _ = _line(np.zeros(6), np.full(6, 2.0))
    limited, free = solve(robot, path), solve(robot, path, velocity_limits=None)
    assert limited.success and free.success and limited.t_f > free.t_f
    assert limited.row_names[6:] == tuple(f"velocity {k}" for k in range(6))
    assert np.abs(limited.sample(1e-3)["qd"]).max() <= 3.2 * (1 + 1e-6)
    # a URDF velocity of 0 means none given (the Kinova's gripper-side joint writes 0)
    kinova = _arm("kinova_j2s6s200")
    assert np.all(np.isfinite(kinova.velocity_limits) | (kinova.velocity_limits == np.inf))


@pytest.mark.parametrize("name", sorted(ARMS))
def test_velocity_and_acceleration_limits_agree_with_toppras_constraints(name):
    from scipy.interpolate import CubicSpline

    toppra_ref = pytest.importorskip("ftsolver.toppra_ref")
    robot = _arm(name)
    n = robot.n_dof
    rng = np.random.default_rng(sum(map(ord, name)) + 77)
    checked = 0
    for kind, limits in (("line", "va"), ("line", "v"), ("spline", "a")):
        if kind == "line":
            path, geo = _line(*rng.uniform(-1.2, 1.2, (2, n)))
        else:
            path = Path.from_spline(CubicSpline([0, 0.5, 1], rng.uniform(-1.0, 1.0, (3, n)), bc_type="natural"), 200)
            geo = path.geometry
        vel = robot.velocity_limits if "v" in limits else None
        acc = rng.uniform(2.0, 20.0, n) if "a" in limits else None
        res = solve(robot, path, velocity_limits=vel, acceleration_limits=acc)
        conv = toppra_ref.converged_time(robot, toppra_ref.geometry_path(geo, n), velocity_limits=vel,
                                         acceleration_limits=acc)
        assert res.success == math.isfinite(conv)
        if not res.success:
            continue
        assert res.verification.passed and max(res.verification.margins.values()) <= 1e-6
        assert abs(res.t_f - conv) <= 1e-3 * conv, (kind, limits, res.t_f, conv)
        checked += 1
    assert checked >= 2


def _frame_speed_bound(robot, frame, geo, v):
    """toppra's varying joint velocity bound that says the same as ``|tool velocity| <= v``:
    on one joint that moves, ``|q_k' sd| <= v |q_k'| / |J(q) q'|``, with the frame's Jacobian
    from Pinocchio."""
    import toppra.constraint as constraint

    model, data = robot.model, robot.data
    fid = model.getFrameId(frame)

    def bounds(s):
        q, qs, _ = (x[0] for x in geo(np.atleast_1d(float(s))))
        cfg = robot.configuration(q)
        J = pin.computeFrameJacobian(model, data, cfg, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        k = int(np.argmax(np.abs(qs)))
        b = np.full((q.size, 2), [-1e12, 1e12])
        w = v * abs(qs[k]) / max(np.linalg.norm(J @ qs), 1e-300)
        b[k] = (-w, w)
        return b

    return constraint.JointVelocityConstraintVarying(bounds)


@pytest.mark.parametrize("name, frame", [("ur5", "tool0"), ("xarm7", "link_eef")])
def test_a_tool_speed_limit_agrees_with_toppra_given_pinocchios_frame_jacobian(name, frame):
    toppra_ref = pytest.importorskip("ftsolver.toppra_ref")
    import toppra.algorithm as algo

    robot = _arm(name)
    n = robot.n_dof
    rng = np.random.default_rng(sum(map(ord, name)) + 5)
    path, geo = _line(*rng.uniform(-1.0, 1.0, (2, n)))
    v = 0.4
    res = solve(robot, path, velocity_limits=None, tool_speed=(frame, v))
    assert res.success and res.verification.passed
    assert res.verification.margins["tool speed"] <= 1e-6 and res.row_names[-1] == "tool speed"
    times = []
    for N in (1000, 2000):
        ss = np.linspace(0, 1, N)
        inst = algo.TOPPRA([toppra_ref.fast_torque_constraint(robot), _frame_speed_bound(robot, frame, geo, v)],
                           toppra_ref.geometry_path(geo, n), gridpoints=ss, solver_wrapper="seidel")
        inst.compute_parameterization(0.0, 0.0)
        sd = inst.problem_data.sd_vec
        times.append(float(np.sum(2.0 * np.diff(ss) / (sd[:-1] + sd[1:]))))
    conv = 2 * times[1] - times[0]
    assert abs(res.t_f - conv) <= 1e-3 * conv, (res.t_f, conv)
    # and the tool's speed along the sampled motion, through Pinocchio's own kinematics
    traj = res.sample(2e-3)
    fid = robot.model.getFrameId(frame)
    speeds = []
    for q, qd in zip(traj["q"], traj["qd"]):
        cfg = robot.configuration(q)
        J = pin.computeFrameJacobian(robot.model, robot.data, cfg, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        speeds.append(np.linalg.norm(J @ qd))
    assert max(speeds) <= v * (1 + 1e-5) and max(speeds) >= 0.99 * v


def test_a_tool_speed_names_the_frames_it_knows():
    robot = _arm("ur5")
    path, _ = _line(np.zeros(6), np.full(6, 0.5))
    with pytest.raises(ValueError, match="no frame named 'flange9'"):
        solve(robot, path, tool_speed=("flange9", 1.0))
    with pytest.raises(ValueError, match="fixed to the robot's base"):
        solve(robot, path, tool_speed=("base_link", 1.0))
