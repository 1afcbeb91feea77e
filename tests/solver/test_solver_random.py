"""Random problems the tests draw themselves, against toppra; moving boundaries against
closed forms; the certificate; bad input and bad models."""

import math

import numpy as np
import pytest

from ftsolver import InverseDynamicsSystem, Path, SlidingMass, TwoLinkArm, polar_manipulator, solve
from ftsolver.problems import build, random_articulated, random_polar, random_two_link, random_two_link_wide
from ftsolver.solver import VERIFY_TOL

toppra_ref = pytest.importorskip("ftsolver.toppra_ref")
pytest.importorskip("toppra")


@pytest.mark.parametrize("seed", range(12))
def test_random_2r_and_polar_problems_match_toppra(seed):
    """Lines and arcs anywhere in the annulus, both elbows, random masses, lengths and
    asymmetric limits (and the polar RP): success and within 1e-3 of toppra's converged
    time (its first-order scheme at 1000 and 2000 gridpoints, Richardson) at 400 segments;
    the certificate holds at 21 points per segment."""
    rng = np.random.default_rng(1000 + seed)
    spec = random_polar(rng) if seed % 4 == 0 else random_two_link(rng, "line" if seed % 2 else "arc")
    system, path = build(spec, 400)
    res = solve(system, path)
    t_ref = toppra_ref.converged_time(system, toppra_ref.geometry_path(path.geometry, 2))
    assert math.isfinite(t_ref), spec
    assert res.success, (spec, res.message)
    assert abs(res.t_f - t_ref) / t_ref < 1e-3, (spec, res.t_f, t_ref)
    fine = res.verify(21)
    assert fine.passed and fine.max_violation <= VERIFY_TOL, fine


@pytest.mark.parametrize("seed", range(8))
def test_wide_random_2r_problems_match_toppra(seed):
    """Far beyond the usual ranges (``random_two_link_wide``: masses 0.05-20 kg, lengths
    0.2-3 m, no or strong gravity, short moves, arcs over up to 6 rad, closer to the singular
    poses), at rest and from a moving start: feasible for both or for neither, and within
    1e-3 of toppra's converged time at 400 segments."""
    rng = np.random.default_rng(4000 + seed)
    system, path = build(random_two_link_wide(rng), 400)
    tpath = toppra_ref.geometry_path(path.geometry, 2)
    res = solve(system, path)
    t_ref = toppra_ref.converged_time(system, tpath)
    assert res.success == math.isfinite(t_ref), (res.message, t_ref)
    if not res.success:
        return
    assert abs(res.t_f - t_ref) / t_ref < 1e-3, (res.t_f, t_ref)
    assert res.verify(21).max_violation <= VERIFY_TOL
    v0 = float(rng.uniform(0.1, 1.3) * res.sd.max())
    moving = solve(system, path, start_speed=v0)
    t_mov = toppra_ref.converged_time(system, tpath, sd_start=v0)
    assert moving.success == math.isfinite(t_mov), (v0, moving.message, t_mov)
    if moving.success:
        assert abs(moving.t_f - t_mov) / t_mov < 1e-3, (v0, moving.t_f, t_mov)


@pytest.mark.parametrize("seed", range(4))
def test_random_rrr_problems_match_toppra(seed):
    """Exercise 14's RRR arm with random lengths, masses and limits on random lines in space
    (``ftsolver.problems.random_articulated``): within 1e-3 of toppra's converged time at 400
    segments where both find a motion, and infeasible for both otherwise."""
    spec = random_articulated(np.random.default_rng(3000 + seed))
    system, path = build(spec, 400)
    res = solve(system, path)
    t_ref = toppra_ref.converged_time(system, toppra_ref.geometry_path(path.geometry, 3))
    assert res.success == math.isfinite(t_ref), (spec, res.message, t_ref)
    if res.success:
        assert abs(res.t_f - t_ref) / t_ref < 1e-3, (spec, res.t_f, t_ref)


def test_the_issue_reproducers_are_no_longer_slow():
    """The four problems where the bracketed sweeps of 0.1 were 0.2-2.5 % slower than
    toppra (m = l = 1, g = 9.81, 400 segments)."""
    cases = [((-0.965, -0.281), (0.6, -0.197), "down", ((-106, 128), (-35, 77))),
             ((-0.847, 0.967), (1.175, -1.188), "up", ((-102, 85), (-36, 93))),
             ((-0.36, -1.437), (0.173, 0.397), "up", ((-127, 146), (-55, 76))),
             ((1.5, 0.5), (0.0, 0.5), "down", ((-100, 100), (-80, 80)))]
    for a, b, elbow, lim in cases:
        arm = TwoLinkArm(torque_limits=lim)
        path = arm.line(a, b, elbow, 400)
        res = solve(arm, path)
        t_ref = toppra_ref.converged_time(arm, toppra_ref.geometry_path(path.geometry, 2))
        assert res.success and abs(res.t_f - t_ref) / t_ref < 1e-3, (a, b, res.t_f, t_ref)


def test_exact_geometry_agrees_with_finite_differences_of_the_inverse_kinematics():
    arm = TwoLinkArm(l1=1.2, l2=0.7)
    s = np.linspace(0.05, 0.95, 7)
    a = np.array([1.5, 0.3])
    b = np.array([-0.4, 1.2])
    ang = 0.3 + 2.1 * s
    curves = {"line": a + (b - a) * s[:, None],
              "arc": np.array([0.2, 0.1]) + 0.9 * np.stack([np.cos(ang), np.sin(ang)], -1)}
    paths = {"line": arm.line(a, b, "down", 50), "arc": arm.arc((0.2, 0.1), 0.9, 0.3, 2.4, "up", 50)}
    for name, path in paths.items():
        q, qs, qss = path.geometry(s)
        np.testing.assert_allclose(arm.forward_kinematics(q), curves[name], atol=1e-12)
        h = 1e-5
        qp, qm = path.geometry(s + h)[0], path.geometry(s - h)[0]
        np.testing.assert_allclose(qs, (qp - qm) / (2 * h), rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(qss, (qp - 2 * q + qm) / h**2, rtol=1e-4, atol=1e-4)


def _moving_mass_time(m, F_acc, F_dec, L, v0, v1):
    """Closed form: accelerate with a1 from v0, brake with a2 to v1 (one switch)."""
    a1, a2 = F_acc / m, F_dec / m
    vmax = math.sqrt((L + v0**2 / (2 * a1) + v1**2 / (2 * a2)) / (1 / (2 * a1) + 1 / (2 * a2)))
    return (vmax - v0) / a1 + (vmax - v1) / a2


@pytest.mark.parametrize("mu", [0.0, 0.3])
@pytest.mark.parametrize("v0,v1", [(3.0, 0.0), (0.0, 4.0), (5.0, 2.0), (9.0, 0.0)])
def test_moving_start_and_end_match_the_closed_form(mu, v0, v1):
    m = SlidingMass(mu=mu)
    fr = mu * m.mass * m.g
    res = solve(m, segments=200, start_speed=v0, end_speed=v1)
    assert res.success, res.message
    T = _moving_mass_time(m.mass, 10 - fr, 10 + fr, 10.0, v0, v1)
    assert abs(res.t_f - T) / T < 1e-4
    assert res.sd[0] == pytest.approx(v0) and res.sd[-1] == pytest.approx(v1)
    x, v = res.state(res.t_f)
    assert x[0] == pytest.approx(10.0) and v[0] == pytest.approx(v1)


def test_a_start_too_fast_to_stop_is_infeasible_with_the_reason():
    m = SlidingMass()  # braking at 10 m/s^2 over 10 m stops from at most sqrt(200) m/s
    ok = solve(m, segments=200, start_speed=math.sqrt(200) * 0.999)
    assert ok.success
    res = solve(m, segments=200, start_speed=math.sqrt(200) * 1.01)
    assert not res.success and res.t_f == math.inf
    assert "too fast to stop" in res.message and "14.14" in res.message
    lo, hi = res.start_speeds  # the same bound as data: the closed form's sqrt(2 a d)
    assert lo == 0.0 and hi == pytest.approx(math.sqrt(200), rel=1e-4)
    assert ok.start_speeds is None and solve(m, segments=200, start_speed=hi * (1 - 1e-3)).success


def test_the_reported_start_bound_is_one_a_solve_certifies():
    """A start too fast (or too slow) reports the speed from which the end can still be
    reached (``start_speeds``, and the message): a solve from exactly that speed succeeds.
    The passes' own bound on node 0 is the untightened one (without a motion nothing is checked
    between the collocation points): on random 2R and RRR arms from three times the rest-to-rest
    peak speed it lay up to 1.1e-4 above what a certified motion allows, and 45 of 60 solves
    from it failed in turn."""
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 8:
        spec = random_two_link(rng) if checked % 3 else random_articulated(rng)
        system, path = build(spec, 200)
        rest = solve(system, path)
        if not rest.success:
            continue
        res = solve(system, path, start_speed=3.0 * float(rest.sd.max()))
        assert not res.success and res.status == 2 and res.start_speeds is not None, (spec, res.message)
        vmax = res.start_speeds[1]
        assert f"at most {vmax:.6g}" in res.message
        assert solve(system, path, start_speed=vmax).success, (spec, vmax)
        checked += 1
    spring = SlidingMass(stiffness=15.0)  # 15 N/m x 10 m outweighs the 10 N: only a fast start arrives
    slow = solve(spring, start_speed=2.0)
    assert not slow.success and "too slow" in slow.message
    assert solve(spring, start_speed=slow.start_speeds[0]).success


def test_no_peak_between_the_check_points():
    """A random 2R arc at 100 segments whose actuator 1 curved so fast next to its bound that
    its peak, 4.7e-6 of the range over it and a tenth of a check spacing wide, lay between two
    check points (the nearest at +2e-8) of the segment after a switch, sampled 4x as densely
    there: the passes now also bound the forces between the checks (the local quartic
    through them and the parabola through its values).  Played here at 65 points per
    segment (257 next to a switch), independently of that estimate."""
    spec = random_two_link(np.random.default_rng(11295), "arc")
    arm, path = build(spec, 100)
    res = solve(arm, path)
    assert res.success, res.message
    fine = res.verify(65)
    assert fine.max_violation <= VERIFY_TOL, fine


@pytest.mark.parametrize("seed", range(6))
def test_coarse_random_problems_keep_their_bounds_between_the_check_points(seed):
    """At 50 segments, where the forces bend most between two check points: every motion of
    random 2R lines and arcs, polar and RRR problems keeps its bounds to the certificate's
    tolerance when played at 65 points per segment (the certificate itself plays 5)."""
    rng = np.random.default_rng(12000 + seed)
    for k in range(4):
        spec = (random_polar(rng), random_articulated(rng), random_two_link(rng, "line"),
                random_two_link(rng, "arc"))[k]
        try:
            system, path = build(spec, 50)
        except ValueError:  # an RRR line through a singular pose
            continue
        res = solve(system, path)
        if not res.success:  # infeasible (the limits cannot hold it): never a failed certificate
            assert res.status != 10, res.message
            continue
        fine = res.verify(65)
        assert fine.max_violation <= VERIFY_TOL, (spec, fine)


def test_the_certificate_reports_a_violation_where_it_is():
    """A motion played faster than solved violates the bounds: verify says which actuator,
    where and by how much."""
    from dataclasses import replace

    arm = TwoLinkArm()
    res = solve(arm, arm.line((1.0, 1.5), (-1.0, 1.5), "up", 100))
    ok = res.verify()
    assert ok.passed and ok.max_violation <= VERIFY_TOL and ok.end_speed_error == 0.0
    fast = replace(res, sd=res.sd * 1.05, t=res.t / 1.05, t_f=res.t_f / 1.05)
    bad = fast.verify()
    assert not bad.passed and bad.max_violation > 0.01
    assert 0 <= bad.segment < 100 and 0.0 <= bad.s <= 1.0 and bad.actuator in (0, 1)
    assert f"actuator {bad.actuator} exceeds its bound" in bad.describe()


# ------------------------------------------------------------------ bad input, bad models
def _line(n=101):
    return np.linspace(0.0, 10.0, n)


@pytest.mark.parametrize("fn,match", [
    (lambda q, qd, qdd: qdd * float("nan"), "NaN or inf"),
    (lambda q, qd, qdd: qdd * float("inf"), "NaN or inf"),
    (lambda q, qd, qdd: None, "None"),
    (lambda q, qd, qdd: 0.0 * qdd, "not positive definite"),
    (lambda q, qd, qdd: qdd**3, "not affine in qdd"),
    # forces rounded to integers: affine at the integer accelerations it was probed at before
    # (success=True, t_f 2.83 s where the staircase allows qdd 5.5, 2.70 s)
    (lambda q, qd, qdd: np.trunc(2.0 * qdd), "not affine in qdd"),
    (lambda q, qd, qdd: qdd + qd**3, "not of the mechanical form"),
    (lambda q, qd, qdd: np.concatenate([qdd, qdd], -1), "shape"),
])
@pytest.mark.filterwarnings("ignore:invalid value encountered in multiply:RuntimeWarning")  # 0 * inf, the model's
def test_bad_model_output_is_caught_where_it_enters(fn, match):
    with pytest.raises(ValueError, match=match):
        solve(InverseDynamicsSystem(fn, ((-10, 10),)), _line())


def test_bad_input_raises_with_the_value():
    with pytest.raises(ValueError, match="NaN or inf"):
        Path(np.array([0.0, np.nan, 2.0]))
    with pytest.raises(ValueError, match="m1=nan is not finite"):
        polar_manipulator(m1=float("nan"))
    with pytest.raises(ValueError, match="m2=-3 must be positive"):
        polar_manipulator(m2=-3)
    with pytest.raises(ValueError, match="segments=7 disagrees with the path, which has 100"):
        solve(SlidingMass(), _line(), segments=7)
    with pytest.raises(ValueError, match="segments='abc'"):
        solve(SlidingMass(), segments="abc")
    # a grid no machine holds is refused at once, not allocated (10^9 segments took the
    # machine's memory before any message)
    with pytest.raises(ValueError, match="segments=1000000000 is more than 10,000,000"):
        solve(SlidingMass(), segments=10**9)
    with pytest.raises(ValueError, match="segments=100000000 is more than"):
        TwoLinkArm().line((1.0, 1.5), (-1.0, 1.5), "up", 10**8)
    with pytest.raises(ValueError, match="the path has 10000001 segments, more than 10,000,000"):
        solve(SlidingMass(), np.linspace(0.0, 10.0, 10**7 + 2))
    assert SlidingMass().waypoint_path([0, 10, 5], 4).segments == 4
    arm = TwoLinkArm()
    with pytest.raises(ValueError, match="use numpy functions"):
        arm.cartesian_path(lambda s: (math.cos(s), math.sin(s)))
    with pytest.raises(ValueError, match="coincide"):
        arm.cartesian_path(lambda s: (1.0, 1.0))
    with pytest.raises(ValueError, match="one \\(low, high\\) pair"):
        SlidingMass(force_limits=((-10, 10), (-10, 10)))
    for bad in (-1.0, float("nan"), True):
        with pytest.raises(ValueError, match="start_speed"):
            solve(SlidingMass(), start_speed=bad)
    with pytest.raises(ValueError, match="no default path"):
        solve(InverseDynamicsSystem(lambda q, qd, qdd: qdd, ((-1, 1),)))
    from ftsolver import ArticulatedArm

    with pytest.raises(ValueError, match="p1=\\(5.0, 0.0, 0.0\\) is 5.099 m from the shoulder .* reaches from 0 to 2 m"):
        ArticulatedArm().line((5, 0, 0), (0.1, 0.1, 0.1))
    with pytest.raises(ValueError, match="force_limits='x' must be a \\(low, high\\) pair of numbers"):
        SlidingMass(force_limits="x")
    res = solve(SlidingMass(), _line())
    for bad in (1, 2.5, True):
        with pytest.raises(ValueError, match=f"points_per_segment={bad}: need an integer, at least 2"):
            res.verify(bad)
    for f in (res.state, res.control, res.path_state):
        with pytest.raises(ValueError, match="a time is NaN"):
            f([0.1, float("nan")])
    for bad, match in ((1, "need an integer >= 2"), (2.5, "need an integer"), (1000, "at most 64 points")):
        with pytest.raises(ValueError, match=f"collocation={bad}: {match}"):
            solve(SlidingMass(), _line(), collocation=bad)


@pytest.mark.parametrize("kw", [dict(mass=1e300), dict(mass=1e-300), dict(distance=1e-200),
                                dict(distance=1e200), dict(force_limits=(-1e-300, 1e-300)),
                                dict(mass=1e300, force_limits=(-1e300, 1e300))])
def test_extreme_scales_are_solved_exactly(kw):
    m = SlidingMass(**kw)
    res = solve(m, segments=50)
    T = 2 * math.sqrt(abs(m.distance) * m.mass / m.force_limits[1])
    assert res.success, res.message
    assert res.t_f == pytest.approx(T, rel=1e-8)


@pytest.mark.parametrize("seed", range(6))
def test_random_2r_problems_from_a_moving_start_match_toppra(seed):
    """The moving-start solve (what the closed-loop oracle re-plans with) on random 2R lines
    and arcs: a start speed drawn up to 1.3 x the rest-to-rest optimum's peak path speed.
    Where ftsolver solves it, toppra (sd_start) agrees within 1e-3; where ftsolver says the
    start is too fast to stop, toppra finds no motion either."""
    rng = np.random.default_rng(2000 + seed)
    spec = random_two_link(rng, "line" if seed % 2 else "arc")
    system, path = build(spec, 400)
    peak = float(np.max(solve(system, path).sd))
    tpath = toppra_ref.geometry_path(path.geometry, 2)
    for frac in (rng.uniform(0.1, 0.6), rng.uniform(0.6, 1.3)):
        v0 = frac * peak
        res = solve(system, path, start_speed=v0)
        t_ref = toppra_ref.converged_time(system, tpath, sd_start=v0)
        if res.success:
            assert abs(res.t_f - t_ref) / t_ref < 1e-3, (spec, v0, res.t_f, t_ref)
            assert res.sd[0] == pytest.approx(v0)
        else:
            assert "too fast" in res.message, res.message
            assert not math.isfinite(toppra_ref.toppra_fast_time(system, tpath, 2000, sd_start=v0)), (spec, v0)


# the RRR line that oracle_truth --seed 4242 drew: its start is near the arm stretched out
# (|q''| there 28 times its median along the line); equally spaced nodes were 1.5e-3 slow at
# 400 segments, with success=True
_NEAR_STRETCHED_RRR = {
    "system": "articulated", "l2": 1.2681826392047595, "l3": 1.096035722099486, "m2": 7.715990591708993,
    "m3": 6.1607797107344675, "elbow": "up",
    "torque_limits": [[-248.72269559825853, 387.3379303630452], [-263.8532688009881, 276.92966035276913],
                      [-165.67865153713146, 261.53462073517267]],
    "path": {"kind": "line", "start": [-1.6655968848972964, -1.5072855555057232, 1.536096291897343],
             "end": [0.6284438249549422, 1.4479708702710175, 1.205944254425315]}}


def test_graded_nodes_keep_a_line_near_a_singular_pose_within_1e_3_of_toppra(monkeypatch):
    """The default grid puts the nodes densest where the joints move fastest: on the RRR
    line above, 400 segments are within 1e-4 of toppra's converged time (at 4000 and 8000
    gridpoints), where equally spaced nodes are not within 1e-3.  Equally spaced nodes get
    there too once the segments whose bound bulged are halved (``BULGE_REFINE``), with
    nodes added; without the halving they stay above 1e-3."""
    import ftsolver.solver as solver_module

    system, path = build(_NEAR_STRETCHED_RRR, 400)
    t_ref = toppra_ref.converged_time(system, toppra_ref.geometry_path(path.geometry, 3), (4000, 8000))
    res = solve(system, path)
    assert res.success, res.message
    assert abs(res.t_f / t_ref - 1) < 1e-4, (res.t_f, t_ref)
    p = _NEAR_STRETCHED_RRR["path"]
    uniform_path = system.line(p["start"], p["end"], "up", 400, grid="uniform")
    uniform = solve(system, uniform_path)
    assert uniform.node_index is not None and abs(uniform.t_f / t_ref - 1) < 1e-3, uniform.t_f
    monkeypatch.setattr(solver_module, "BULGE_REFINE", math.inf)
    unhalved = solve(system, uniform_path)
    assert unhalved.t_f / t_ref - 1 > 1e-3, unhalved.t_f  # what the grading mends
    h = np.diff(path.s)
    # densest at the start, next to the stretched pose, where |q'| is 3.5 times its mean:
    # the weight 1/2 + 3.5/2 there packs the first segment at about 1/2.25 of the mean spacing
    assert h[0] < 0.6 * h.mean() and h[:20].mean() < 0.7 * h.mean(), (h[0], h[:20].mean(), h.mean())


@pytest.mark.parametrize("seed", range(4))
def test_2r_lines_starting_near_stretched_out_match_toppra_graded(seed):
    """2R lines drawn from a start at 97-98.5 % of the reach, inwards: both grids succeed and
    the graded one is within 1e-4 of toppra's converged time at 400 segments (equal spacing
    was up to 1.8e-4 off on such lines; toppra's extrapolation itself is uncertain at ~1e-5,
    so which grid is nearer on a good draw is not asked)."""
    rng = np.random.default_rng(500 + seed)
    arm = TwoLinkArm(1.0, 1.0, 1.0, 0.8, ((-150.0, 150.0), (-80.0, 80.0)))
    while True:
        a0 = rng.uniform(-np.pi, np.pi)
        start = rng.uniform(0.97, 0.985) * 1.8 * np.array([np.cos(a0), np.sin(a0)])
        ang = a0 + np.pi + rng.uniform(-0.6, 0.6)
        end = start + rng.uniform(0.8, 1.5) * np.array([np.cos(ang), np.sin(ang)])
        if 0.3 < np.linalg.norm(end) < 0.97 * 1.8:
            break
    graded, uniform = arm.line(start, end, "up", 400), arm.line(start, end, "up", 400, grid="uniform")
    t_ref = toppra_ref.converged_time(arm, toppra_ref.geometry_path(graded.geometry, 2), (4000, 8000))
    rg, ru = solve(arm, graded), solve(arm, uniform)
    assert rg.success and ru.success, (rg.message, ru.message)
    assert abs(rg.t_f / t_ref - 1) < 1e-4, (rg.t_f, ru.t_f, t_ref)


def test_joint_graded_s_gives_each_segment_an_equal_share_and_falls_back_to_equal_spacing():
    """Each segment holds the same share of the integral of 1/2 + |q'| / (2 mean |q'|) (the
    trapezoidal rule on the given nodes, linear between them), the ends stay, the nodes increase; no joint motion (or NaN) keeps ``s``;
    ``grid`` other than "graded" or "uniform" is refused with the value."""
    from ftsolver.systems import joint_graded_s

    s = np.linspace(0.0, 2.0, 401)
    qs = np.stack([1.0 + 9.0 * np.exp(-((s - 0.3) / 0.1) ** 2), np.zeros_like(s)], -1)
    g = joint_graded_s(s, qs)
    assert g[0] == 0.0 and g[-1] == 2.0 and np.all(np.diff(g) > 0)
    v = qs[:, 0]  # the weight's integral by the trapezoidal rule on the given nodes, linear between
    w = 0.5 + 0.5 * v / (np.trapezoid(v, s) / 2.0)
    W = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(s))])
    shares = np.diff(np.interp(g, s, W))
    assert np.ptp(shares) < 1e-9 * shares.mean(), np.ptp(shares) / shares.mean()
    assert np.diff(g)[np.argmin(np.abs(g[:-1] - 0.3))] < 0.5 * np.diff(g).mean()  # dense at the bump
    assert np.array_equal(joint_graded_s(s, np.zeros_like(qs)), s)
    assert np.array_equal(joint_graded_s(s, np.full_like(qs, np.nan)), s)
    with pytest.raises(ValueError, match="grid='even'"):
        TwoLinkArm().line((1.0, 1.5), (-1.0, 1.5), grid="even")


# A wide 2R arc of the seed-20261222 draw of benchmarks/oracle_truth.py: joint 1 has a zero-inertia
# point ((M q')_1 = 0) at s = 0.99939, inside the last of 400 segments
_ZERO_INERTIA_ARC = {
    "system": "two_link", "m1": 10.295723670331828, "m2": 0.060725327140991034, "l1": 2.5997312021419368,
    "l2": 2.50363760846134, "g": 2.5717698472229866,
    "torque_limits": [[-260.07351907109296, 306.3863005306223], [-286.8720641127285, 250.39855034603937]],
    "elbow": "down", "path": {"kind": "arc", "center": [1.2136523709486928, 2.8796956198633348],
                              "radius": 0.9880702234910144, "angle0": -1.673776151799521,
                              "angle1": -7.454339589377806}}


@pytest.mark.parametrize("start_speed", [0.0, 0.9733962908261766])
def test_a_zero_inertia_point_next_to_the_end_is_resolved(start_speed, monkeypatch):
    """Next to the zero-inertia point the forces bulge between the collocation points far more
    than O(h^2), and tightening the whole last segment's bound by that bulge cost 2.1e-3 of the
    time (2.5e-3 from the moving start).  The segments whose bound is tightened by more than
    ``BULGE_REFINE`` of the range are halved instead: within 1e-3 of toppra at 4000/8000
    gridpoints, the given nodes kept (``node_index``), the message saying so.  Without the
    halving (``halve_bulges=False``, or ``BULGE_REFINE = inf``) the same solve is more than
    1e-3 slow."""
    import ftsolver.solver as solver_module

    system, path = build(_ZERO_INERTIA_ARC, 400)
    t_ref = toppra_ref.converged_time(system, toppra_ref.geometry_path(path.geometry, 2), gridpoints=(4000, 8000),
                                      sd_start=start_speed)
    res = solve(system, path, start_speed=start_speed)
    assert res.success, res.message
    assert abs(res.t_f / t_ref - 1.0) < 1e-3, (res.t_f, t_ref)
    assert res.node_index is not None and len(res.s) > len(path.s)
    np.testing.assert_array_equal(res.s[res.node_index], path.s)
    assert "nodes added where a bound bulged" in res.message
    assert res.path.geometry is path.geometry  # the same exact curve on the new nodes
    assert res.verify(21).max_violation <= VERIFY_TOL
    off = solve(system, path, start_speed=start_speed, halve_bulges=False)
    assert off.success and off.node_index is None
    assert off.t_f / t_ref - 1.0 > 1e-3, (off.t_f, t_ref)
    with pytest.raises(ValueError, match="halve_bulges"):
        solve(system, path, halve_bulges="no")
    monkeypatch.setattr(solver_module, "BULGE_REFINE", math.inf)
    coarse = solve(system, path, start_speed=start_speed)
    assert coarse.success and coarse.node_index is None and coarse.t_f == off.t_f
