"""What a robot's path needs beyond the chapter's: splines whose knots get nodes (the
certificate's smooth force model holds on every segment), the motion sampled at a
controller's rate, and the arm's joints selected from a URDF with the rest locked."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from ftsolver import TwoLinkArm, solve
from ftsolver.systems import Path


def _splines(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield CubicSpline([0, 1 / 3, 2 / 3, 1], rng.uniform([-1.0, 0.3], [1.0, 2.5], size=(4, 2)),
                          bc_type="clamped")


@pytest.mark.slow
def test_a_knot_inside_a_segment_gets_a_node_and_the_motion_is_certified_between_the_points():
    """On random 2R splines through four configurations at 400 segments (knots at 1/3 and
    2/3, inside segments), played at 65 points per segment: with the knots declared, no bound
    exceeded by more than 1e-6 of its range; without, the solve refuses the geometry and
    names the segment of the knot (the certificate's 5 points per segment would miss what
    happens there)."""
    arm = TwoLinkArm()
    certified = 0
    for cs in _splines(12, seed=2027):
        s = np.linspace(0.0, 1.0, 401)
        geo = lambda t, cs=cs: (cs(t), cs(t, 1), cs(t, 2))  # noqa: E731
        with pytest.raises(ValueError, match="not smooth inside segment") as err:
            solve(arm, Path(cs(s), s, geometry=geo))
        near = float(str(err.value).split("near s = ")[1].split(")")[0])
        assert min(abs(near - 1 / 3), abs(near - 2 / 3)) < 1 / 400
        r = solve(arm, Path.from_spline(cs, 400))
        if not r.success:
            continue
        v = r.verify(65)
        assert v.passed and v.max_violation <= 1e-6, v
        assert np.min(np.abs(r.s[:, None] - np.array([1 / 3, 2 / 3])), axis=0).max() < 1e-15  # nodes at the knots
        np.testing.assert_array_equal(r.s[r.node_index], s)  # the given nodes kept
        # the same geometry with its knots declared by hand: the same motion
        hand = solve(arm, Path(cs(s), s, geometry=geo, breaks=(1 / 3, 2 / 3)))
        assert hand.t_f == pytest.approx(r.t_f, rel=1e-12)
        certified += 1
    assert certified >= 8


def test_breaks_are_checked():
    cs = next(_splines(1, seed=1))
    s = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match="pass them with geometry"):
        Path(cs(s), s, breaks=(0.5,))
    geo = lambda t: (cs(t), cs(t, 1), cs(t, 2))  # noqa: E731
    with pytest.raises(ValueError, match="strictly inside the path"):
        Path(cs(s), s, geometry=geo, breaks=(1.0,))
    with pytest.raises(ValueError, match="breaks="):
        Path(cs(s), s, geometry=geo, breaks=("a",))
    with pytest.raises(ValueError, match="the chapter stencil keeps its nodes"):
        solve(TwoLinkArm(), Path(cs(s), s, geometry=geo, breaks=(0.55,)), stencil="chapter")
    with pytest.raises(ValueError, match="a scipy CubicSpline"):
        Path.from_spline(lambda t: t, 10)
    assert Path.from_spline(cs, 10).breaks == (1 / 3, 2 / 3)


def test_sample_gives_the_motion_at_a_controllers_rate():
    """``Result.sample(dt)``: the samples' velocities are the time derivative of their
    positions (central differences of a 0.1 ms sampling), their accelerations that of the
    velocities away from the nodes, the forces the inverse dynamics, the last sample the end."""
    arm = TwoLinkArm()
    r = solve(arm, arm.line((1.9, 0.0), (0.5, 0.0), segments=200))
    smp = r.sample(1e-4)
    t, q, qd, qdd = smp["t"], smp["q"], smp["qd"], smp["qdd"]
    assert t[0] == 0.0 and t[-1] == r.t_f and np.all(np.diff(t) > 0) and np.diff(t)[:-1] == pytest.approx(1e-4)
    np.testing.assert_allclose(q[-1], r.path.nodes[-1], atol=1e-12)
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-9)
    fd = (q[2:-1] - q[:-3]) / (t[2:-1] - t[:-3])[:, None]
    assert np.max(np.abs(fd - qd[1:-2])) < 1e-3 * np.max(np.abs(qd))
    acc = (qd[2:-1] - qd[:-3]) / (t[2:-1] - t[:-3])[:, None]
    err = np.abs(acc - qdd[1:-2]).max(axis=1)
    assert np.median(err) < 1e-3 * np.max(np.abs(qdd))  # qdd jumps at the nodes, as the bang-bang does
    np.testing.assert_allclose(smp["forces"], arm.inverse_dynamics(q, qd, qdd), rtol=1e-9, atol=1e-9)
    lim = arm.limits
    assert np.all(smp["forces"] >= lim[:, 0] - 1e-6 * (lim[:, 1] - lim[:, 0]))
    assert np.all(smp["forces"] <= lim[:, 1] + 1e-6 * (lim[:, 1] - lim[:, 0]))
    for bad in (0, -1e-3, float("nan"), "0.01", True):
        with pytest.raises(ValueError, match="dt="):
            r.sample(bad)
    with pytest.raises(ValueError, match="more than 10\\^7"):
        r.sample(1e-9)


def test_urdf_joints_select_the_arm_and_lock_the_rest():
    """``from_urdf(joints=..., lock=...)``: the reduced robot's mass matrix and bias forces
    are those of the whole robot's selected rows and columns, with the locked joint held at
    its position (checked at random states); unknown names and a locked moving joint refused."""
    pytest.importorskip("pinocchio")
    from ftsolver import from_urdf

    full = from_urdf()
    rng = np.random.default_rng(77)
    for _ in range(5):
        q1 = rng.uniform(-3, 3)
        red = from_urdf(joints=["joint2", "joint3"], lock={"joint1": q1})
        assert red.n_dof == 2 and np.array_equal(red.limits, full.limits[1:])
        q, qd = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        qf, qdf = np.array([q1, *q]), np.array([0.0, *qd])
        np.testing.assert_allclose(red.mass_matrix(q), full.mass_matrix(qf)[1:, 1:], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(red.bias_forces(q, qd), full.bias_forces(qf, qdf)[1:], rtol=1e-12, atol=1e-12)
    assert from_urdf(lock={"joint3": 0.0}).n_dof == 2  # joints default to the unlocked ones
    with pytest.raises(ValueError, match="no joint named \\['elbow'\\]"):
        from_urdf(joints=["joint1", "elbow"])
    with pytest.raises(ValueError, match="lock="):
        from_urdf(joints=["joint1", "joint2"], lock={"joint2": 0.1})
    with pytest.raises(ValueError, match="joints="):
        from_urdf(joints="joint1")


def test_a_path_standing_still_at_its_rests_converges_at_second_order():
    """A clamped spline (q' = 0 at both ends: the joints stand still there whatever the path
    speed) gets nodes graded towards its rests, as a damped path does: against toppra
    converged, the time's error falls by more than 3 from 200 to 400 segments and is below
    1e-4 at 400 (on equally spaced nodes it was first order: 2.4e-3, 1.2e-3, 5.7e-4)."""
    pytest.importorskip("toppra")
    from ftsolver.toppra_ref import converged_time, geometry_path

    arm = TwoLinkArm()
    rng = np.random.default_rng(2027)
    cs = CubicSpline([0, 1 / 3, 2 / 3, 1], rng.uniform([-1.0, 0.3], [1.0, 2.5], size=(4, 2)), bc_type="clamped")
    ref = converged_time(arm, geometry_path(Path.from_spline(cs, 10).geometry, 2), (2000, 4000))
    err = []
    for n in (200, 400):
        r = solve(arm, Path.from_spline(cs, n))
        assert r.success and r.segments > n  # graded: nodes added next to both rests
        err.append(abs(r.t_f - ref) / ref)
    assert err[1] < 1e-4 and err[0] / err[1] > 3.0, err


def _hidden(kind, rng, n):
    """A user's geometry, smooth but for one point s* inside (0, 1) that it does not declare:
    a spline knot (q''' jumps), a jump of q'', or a corner (q' jumps)."""
    s_star = float(rng.uniform(0.05, 0.95))
    a, b, c, d = rng.normal(size=(4, n))

    def geo(t):
        t = np.asarray(t, float)[:, None]
        u = np.maximum(t - s_star, 0.0)
        q = a + b * t + c * np.sin(2.0 * t)
        qs = b + 2.0 * c * np.cos(2.0 * t)
        qss = -4.0 * c * np.sin(2.0 * t)
        if kind == "knot":
            q, qs, qss = q + d * u**3, qs + 3 * d * u**2, qss + 6 * d * u
        elif kind == "jump":
            q, qs, qss = q + d * u**2, qs + 2 * d * u, qss + 2 * d * (t > s_star)
        else:  # corner
            q, qs = q + d * u, qs + d * (t > s_star)
        return q, qs, qss

    return geo, s_star


@pytest.mark.parametrize("kind", ["knot", "jump", "corner"])
def test_an_undeclared_break_of_any_kind_is_found_where_it_is(kind):
    from ftsolver.systems import undeclared_break

    rng = np.random.default_rng(sum(map(ord, kind)))
    for trial in range(20):
        n = int(rng.integers(1, 8))
        geo, s_star = _hidden(kind, rng, n)
        m = int(rng.choice([20, 100, 400, 3000]))
        s = np.linspace(0.0, 1.0, m + 1)
        if np.min(np.abs(s - s_star)) < 1e-3 / m:  # on a node: nothing hidden
            continue
        path = Path(geo(s)[0], s, geometry=geo)
        found = undeclared_break(path)
        assert found is not None, (trial, m, s_star)
        assert s[found[0]] <= s_star <= s[found[0] + 1], (found, s_star)
        # declared, it is no longer hidden
        assert undeclared_break(Path(geo(s)[0], s, geometry=geo, breaks=(s_star,))) is None


def test_smooth_geometries_are_not_taken_for_broken():
    """Random smooth user geometries (sums of sines up to 40 rad over the path, polynomials,
    the 2R arm's exact line near a singular pose handed over as a plain function) at 10 to
    100000 segments: no false alarm."""
    from ftsolver.systems import undeclared_break

    rng = np.random.default_rng(11)
    for trial in range(30):
        n = int(rng.integers(1, 8))
        A, w, phi = rng.normal(size=(3, 4, n))
        w = w * rng.uniform(1, 10)
        geo = lambda t, A=A, w=w, phi=phi: (  # noqa: E731
            np.einsum("kn,pkn->pn", A, np.sin(w * t[:, None, None] + phi)),
            np.einsum("kn,pkn->pn", A * w, np.cos(w * t[:, None, None] + phi)),
            np.einsum("kn,pkn->pn", -A * w * w, np.sin(w * t[:, None, None] + phi)))
        for m in (10, 200, 5000) + ((100_000,) if trial < 2 else ()):
            s = np.linspace(0.0, 1.0, m + 1)
            assert undeclared_break(Path(geo(s)[0], s, geometry=geo)) is None, (trial, m)
    arm = TwoLinkArm()
    line = arm.line((0.3, 0.2), (1.9, 0.05), segments=400)  # near the stretched-out pose
    plain = lambda t: line.geometry(t)  # noqa: E731  (no smooth_between_breaks attribute)
    assert undeclared_break(Path(line.nodes, line.s, geometry=plain)) is None
    assert solve(arm, Path(line.nodes, line.s, geometry=plain)).t_f == solve(arm, line).t_f
