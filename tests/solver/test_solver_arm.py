"""The 2R arm and the generic n-DOF entry, against toppra (an independent method)."""

import numpy as np
import pytest

from ftsolver import InverseDynamicsSystem, TwoLinkArm, polar_line, polar_manipulator, solve
from ftsolver.solver import VERIFY_TOL

toppra_ref = pytest.importorskip("ftsolver.toppra_ref")
pytest.importorskip("toppra")

LINES = {
    "Y=1.5": ((1.0, 1.5), (-1.0, 1.5)),  # Example 385
    "Y=0": ((1.9, 0.0), (0.5, 0.0)),  # Example 386
}


@pytest.fixture(scope="module")
def converged():
    arm = TwoLinkArm()
    return {(name, el): solve(arm, arm.line(a, b, el, 3200)).t_f
            for name, (a, b) in LINES.items() for el in ("up", "down")}


@pytest.mark.parametrize("name", LINES)
@pytest.mark.parametrize("elbow", ["up", "down"])
def test_agrees_with_toppra_at_a_fine_grid(name, elbow, converged):
    arm = TwoLinkArm()
    a, b = LINES[name]
    t_toppra = toppra_ref.toppra_time(arm, toppra_ref.arm_line_path(arm, a, b, elbow), 3001)
    assert abs(converged[name, elbow] - t_toppra) / t_toppra < 1e-3


@pytest.mark.parametrize("name", LINES)
@pytest.mark.parametrize("elbow", ["up", "down"])
def test_200_segments_within_0_1_percent_of_converged(name, elbow, converged, unsat):
    arm = TwoLinkArm()
    res = solve(arm, arm.line(*LINES[name], elbow, 200))
    assert res.success, res.message
    assert abs(res.t_f - converged[name, elbow]) / converged[name, elbow] < 1e-3
    lim = arm.limits
    w = lim[:, 1] - lim[:, 0]
    assert np.all(res.forces <= lim[:, 1] + 1e-9 * w) and np.all(res.forces >= lim[:, 0] - 1e-9 * w)
    # at least one actuator saturated on every segment except where the pattern switches
    switch_nodes = {sw.node for sw in res.switches} | {sw.node - 1 for sw in res.switches}
    assert set(unsat(res)) <= switch_nodes


def test_example_386_has_three_switches_and_385_one():
    arm = TwoLinkArm()
    for elbow in ("up", "down"):
        assert len(solve(arm, arm.line(*LINES["Y=0"], elbow)).switches) == 3
        assert len(solve(arm, arm.line(*LINES["Y=1.5"], elbow)).switches) == 1


def test_mirror_symmetry_of_the_horizontal_line():
    """X -> -X with the elbow flipped and time reversed maps the Y=1.5 motion onto
    itself: both branches take the same time (gravity is along -Y).  The discrete scheme
    runs forward in time on both, so the mirror images are discretized differently where
    bounds get tightened between collocation points (fractions 1e-7 of a range): the
    times agree to 1e-8, not to rounding (3.5e-9 measured at 300 segments)."""
    arm = TwoLinkArm()
    up = solve(arm, arm.line(*LINES["Y=1.5"], "up", 300)).t_f
    down = solve(arm, arm.line(*LINES["Y=1.5"], "down", 300)).t_f
    assert up == pytest.approx(down, rel=1e-8)


def test_node_forces_are_the_inverse_dynamics_of_the_motion():
    """The constraint rows reproduce M qdd + h(q, qd) of the played motion: the node
    forces equal control(t) just after each node time, and between the collocation
    points (41 per segment) no bound is exceeded by more than the certificate allows."""
    arm = TwoLinkArm(m1=1.5, m2=0.5, l1=1.0, l2=0.7)
    res = solve(arm, arm.line((1.2, 0.9), (-0.6, 1.1), "down", 150))
    assert res.success, res.message
    f = res.control(res.t[:-1] + 1e-12 * res.t_f)
    np.testing.assert_allclose(f, res.forces[:-1], rtol=1e-6, atol=1e-6 * 100)
    fine = res.verify(41)
    assert fine.passed and fine.max_violation <= VERIFY_TOL


def test_generic_entry_reproduces_the_arm():
    arm = TwoLinkArm()
    generic = InverseDynamicsSystem(arm.inverse_dynamics, arm.torque_limits)
    path = arm.line(*LINES["Y=0"], "up", 200)
    # the probed terms equal the closed form's to rounding ...
    from ftsolver.solver import PathGeometry, _point_terms, _unit_grid

    pts = PathGeometry(path).points(_unit_grid(9))
    for x, y in zip(_point_terms(generic, *pts), _point_terms(arm, *pts)):
        assert np.abs(x - y).max() <= 1e-13 * (np.abs(y).max() + 1.0)
    # ... and the times to what rounding can flip: a bound is tightened where the forces bulge
    # past it by more than 1e-7 of the range between the collocation points (by twice the bulge),
    # so a bulge at that threshold moves t_f by ~1e-8 either way (1.5e-8 on this graded line)
    assert solve(generic, path).t_f == pytest.approx(solve(arm, path).t_f, rel=1e-7)
    uniform = arm.line(*LINES["Y=0"], "up", 200, grid="uniform")  # no bulge near the threshold
    assert solve(generic, uniform).t_f == pytest.approx(solve(arm, uniform).t_f, rel=1e-12)

    def scalar_only(q, qd, qdd):  # not vectorized: called node by node
        assert np.ndim(q) == 1
        return arm.inverse_dynamics(q, qd, qdd)

    slow = InverseDynamicsSystem(scalar_only, arm.torque_limits)
    assert solve(slow, uniform).t_f == pytest.approx(solve(arm, uniform).t_f, rel=1e-12)


def test_polar_manipulator_exercise_13(unsat):
    res = solve(polar_manipulator(), polar_line((1.5, 1.0), (-1.0, 0.5), 200))
    assert res.success, res.message
    assert len(unsat(res)) <= 2 * len(res.switches)
    fine = solve(polar_manipulator(), polar_line((1.5, 1.0), (-1.0, 0.5), 1600)).t_f
    assert abs(res.t_f - fine) / fine < 1e-3


def test_non_mechanical_velocity_dependence_is_rejected():
    def cubic_drag(q, qd, qdd):
        return qdd + qd**3

    sys_ = InverseDynamicsSystem(cubic_drag, [(-1.0, 1.0)])
    with pytest.raises(ValueError, match="not of the mechanical form"):
        solve(sys_, np.linspace(0, 1, 20))
