"""Example 384 against the cycloid, computed here from eq. 14.110-14.114."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ftsolver.brachistochrone import solve_brachistochrone


def cycloid_time(dx, drop, g):
    """x = r(b - sin b), y = r(1 - cos b), t = b sqrt(r/g), through (dx, drop)."""
    b = brentq(lambda b: (b - math.sin(b)) - dx / drop * (1 - math.cos(b)), 1e-3, 2 * math.pi - 1e-3)
    r = drop / (1 - math.cos(b))
    return b * math.sqrt(r / g)


@pytest.mark.parametrize("xb", [1.0, 2.0])
def test_example_384_within_0_02_percent_and_never_below(xb):
    T = cycloid_time(xb, 1.0, 10.0)
    res = solve_brachistochrone((0.0, 1.0), (xb, 0.0), g=10.0, segments=100)
    assert res.success, res.message
    assert res.t_f >= T * (1 - 1e-12)
    assert (res.t_f - T) / T <= 2e-4


def test_uniform_grid_converges_to_the_cycloid_from_above():
    T = cycloid_time(1.0, 1.0, 10.0)
    errs = [solve_brachistochrone(end=(1.0, 0.0), segments=n, grid="uniform").t_f - T for n in (25, 50, 100)]
    assert all(e > 0 for e in errs)
    assert errs[0] > errs[1] > errs[2]


def test_coulomb_rotated_cycloid_is_a_lower_bound():
    """With the normal force m g cos(slope) the energy is that of gravity g sqrt(1+mu^2)
    along (-mu, -1): the rotated cycloid is optimal over all curves in that model.  It
    starts with a short arc moving backwards in x (where real friction would not give
    energy back), so the monotone-in-x optimum lies slightly above it."""
    mu = 0.1
    ge = 10.0 * math.hypot(1, mu)
    n = np.array([-mu, -1.0]) / math.hypot(1, mu)
    along = np.array([-n[1], n[0]])
    d = np.array([1.0, -1.0])
    T = cycloid_time(d @ along, d @ n, ge)
    res = solve_brachistochrone(end=(1.0, 0.0), segments=200, mu=mu)
    assert res.success
    assert T <= res.t_f <= T * (1 + 5e-4)
    assert res.t_f > solve_brachistochrone(end=(1.0, 0.0), segments=200).t_f


def bead_time_on_polyline(x, y, g, mu, c1, c2):
    """Integrate the bead along the polyline with solve_ivp, segment by segment."""
    t, v = 0.0, 0.0
    for k in range(len(x) - 1):
        L = math.hypot(x[k + 1] - x[k], y[k + 1] - y[k])
        gt = g * (-(y[k + 1] - y[k]) - mu * abs(x[k + 1] - x[k])) / L
        end = lambda t_, s: s[0] - L
        end.terminal = True
        sol = solve_ivp(lambda t_, s: [s[1], gt - c1 * s[1] - c2 * s[1] ** 2], (0, 10), [0.0, v],
                        events=end, rtol=1e-11, atol=1e-13)
        t += sol.t_events[0][0]
        v = sol.y_events[0][0][1]
    return t


def test_drag_times_match_an_independent_integration():
    res = solve_brachistochrone(end=(1.0, 0.0), segments=40, drag_linear=0.5, drag_quadratic=0.3, mu=0.05)
    assert res.success, res.message
    T = bead_time_on_polyline(res.x, res.y, 10.0, 0.05, 0.5, 0.3)
    assert res.t_f == pytest.approx(T, rel=1e-5)
    free = solve_brachistochrone(end=(1.0, 0.0), segments=40, mu=0.05)
    assert res.t_f > free.t_f
    # the drag-free optimum's path, run with drag, is slower than the drag optimum
    assert bead_time_on_polyline(free.x, free.y, 10.0, 0.05, 0.5, 0.3) > res.t_f


def _stalls(x, y, g, mu, c1, c2):
    """Does the bead stop somewhere on the polyline (solve_ivp, segment by segment)?"""
    v = 0.0
    for k in range(len(x) - 1):
        L = math.hypot(x[k + 1] - x[k], y[k + 1] - y[k])
        gt = g * (-(y[k + 1] - y[k]) - mu * abs(x[k + 1] - x[k])) / L
        end = lambda t_, s: s[0] - L  # noqa: E731
        end.terminal = True
        stop = lambda t_, s: s[1]  # noqa: E731
        stop.terminal, stop.direction = True, -1
        sol = solve_ivp(lambda t_, s: [s[1], gt - c1 * s[1] - c2 * s[1] ** 2], (0, 100), [0.0, v],
                        events=[end, stop], rtol=1e-10, atol=1e-13)
        if sol.t_events[0].size == 0 or (v == 0.0 and gt <= 0):
            return True
        v = sol.y_events[0][0][1]
    return False


@pytest.mark.parametrize("end,mu,c1,c2", [
    ((1.02234419, 0.84220142), 0.06338361604153069, 0.3673465661737432, 0.25891845605222213),  # workspace seed 10005
])
def test_shallow_ends_with_drag_are_solved_and_beat_the_chord(end, mu, c1, c2):
    """Where the drag-free optimum dips so deep that drag stops the bead on it, the solver
    starts nearer the chord (always admissible: steeper than friction): it finds a path, its
    time matches solve_ivp along it, and it is no slower than the straight chute."""
    free = solve_brachistochrone(end=end, segments=100, mu=mu)
    assert _stalls(free.x, free.y, 10.0, mu, c1, c2)  # the case: the drag-free path fails under drag
    res = solve_brachistochrone(end=end, segments=100, mu=mu, drag_linear=c1, drag_quadratic=c2)
    assert res.success, res.message
    assert res.t_f == pytest.approx(bead_time_on_polyline(res.x, res.y, 10.0, mu, c1, c2), rel=1e-5)
    chord = bead_time_on_polyline([0.0, end[0]], [1.0, end[1]], 10.0, mu, c1, c2)
    assert res.t_f <= chord * (1 + 1e-9)


HARD_DRAG = ((2.29297722, 0.68304468), 0.10166072400255786, 0.37361169110468356, 0.41155116086442717)  # seed 1023


def test_a_diverging_drag_integration_is_never_a_time():
    """Workspace seed 1023 (a shallow end, strong drag): the optimizer used to wander where the
    segments' RK4 trials diverged and returned t_f = -4.6 s ("admissible").  Such segments are
    now inadmissible: every time is positive and finite."""
    end, mu, c1, c2 = HARD_DRAG
    res = solve_brachistochrone(end=end, segments=100, mu=mu, drag_linear=c1, drag_quadratic=c2)
    assert res.t_f > 0 and np.all(np.isfinite(res.tau)) and np.all(res.tau > 0)


def test_the_hard_drag_instance_agrees_with_solve_ivp_and_converges():
    """Workspace seed 1023: the optimum cruises near the terminal speed below the end and
    climbs to it at the last moment.  The objective used to take two Newton steps per
    segment; unconverged on the last, steep climb, it under-estimated the time there, and
    the optimizer settled where solve_ivp stops the bead (t_f 4.054 / 4.062 / 4.153 s at
    80 / 100 / 120 segments).  Each path must be one the bead really finishes, in the time
    solve_ivp gives, and refining the grid must agree."""
    end, mu, c1, c2 = HARD_DRAG
    times = []
    for n in (80, 100, 120):
        res = solve_brachistochrone(end=end, segments=n, mu=mu, drag_linear=c1, drag_quadratic=c2)
        assert res.success, res.message
        assert not _stalls(res.x, res.y, 10.0, mu, c1, c2)
        assert res.t_f == pytest.approx(bead_time_on_polyline(res.x, res.y, 10.0, mu, c1, c2), rel=1e-6)
        times.append(res.t_f)
    assert max(times) / min(times) - 1.0 < 2e-3
    chord = bead_time_on_polyline([0.0, end[0]], [1.0, end[1]], 10.0, mu, c1, c2)
    assert max(times) < chord


def test_unreachable_end_is_reported():
    res = solve_brachistochrone(end=(3.0, 0.5), mu=0.3)
    assert not res.success and math.isinf(res.t_f)
    assert "not reachable" in res.message
    with pytest.raises(ValueError, match="right of start"):
        solve_brachistochrone(end=(-1.0, 0.0))
    with pytest.raises(ValueError, match="g=-10.0 must be positive"):
        solve_brachistochrone(g=-10.0)


def test_state_follows_the_path():
    res = solve_brachistochrone(end=(1.0, 0.0), segments=50)
    s = res.state(res.t)
    np.testing.assert_allclose(s[:, 0], res.x, atol=1e-12)
    np.testing.assert_allclose(s[:, 1], res.y, atol=1e-12)
    # energy: v^2 = 2 g (y_A - y) all along, also between nodes
    mid = res.state(0.5 * (res.t[1:] + res.t[:-1]))
    np.testing.assert_allclose(mid[:, 2] ** 2, 20.0 * (1.0 - mid[:, 1]), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("drag", [(0.0, 0.0, 0.0), (0.1, 0.2, 0.1)])
def test_adjoint_gradient_equals_finite_differences(drag):
    from ftsolver.brachistochrone import _grid, _segment_times, _time_and_gradient

    mu, c1, c2 = drag
    x = _grid(0.0, 2.0, 20, "graded")
    Y = 1.0 - 0.5 * x - 0.3 * np.sin(np.pi * x / 2)
    T, grad = _time_and_gradient(x, Y, 1.0, 10.0, mu, c1, c2, 1e-30)
    fd = []
    for j in range(1, len(Y) - 1):
        e = 1e-6
        Yp, Ym = Y.copy(), Y.copy()
        Yp[j] += e
        Ym[j] -= e
        fd.append((_segment_times(x, Yp, 1.0, 10.0, mu, c1, c2)[0].sum()
                   - _segment_times(x, Ym, 1.0, 10.0, mu, c1, c2)[0].sum()) / (2 * e))
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-7)


def test_bad_optimizer_settings_and_an_early_stop_say_so():
    with pytest.raises(ValueError, match="maxiter=-1 must be an integer >= 1"):
        solve_brachistochrone(maxiter=-1)
    with pytest.raises(ValueError, match="tol=0"):
        solve_brachistochrone(tol=0)
    res = solve_brachistochrone(end=(1.0, 0.0), segments=100, maxiter=3)
    assert not res.success and math.isfinite(res.t_f)
    assert "upper bound of the optimum" in res.message


def test_a_line_search_ending_at_the_rounding_level_is_convergence():
    """The bead's workspace instance of reset seed 30136 (found by playing the oracle on 150
    unseen instances): L-BFGS-B's line search gave up at the optimum ("ABNORMAL", a Newton
    step would take 4.7e-17 of the time off), and the result said "stopped before converging"
    with the right time, so the env had no optimum.  Such an end now counts as converged;
    the time agrees with a run at a looser tolerance that converges, and an early stop far
    from the optimum still says so (above)."""
    args = ((0.0, 1.0), (1.0952872937753144, -0.8041302469981241), 10.0, 100, 0.14582820764118232,
            0.03090320556790549, 0.014292655977229285)
    res = solve_brachistochrone(*args)
    assert res.success, res.message
    ref = solve_brachistochrone(*args, tol=1e-12)
    assert ref.success and abs(res.t_f - ref.t_f) <= 1e-12 * ref.t_f


def test_random_drag_problems_are_paths_the_bead_finishes_in_the_time_solve_ivp_gives():
    """Instances drawn here from the workspace family (end, mu, c1, c2 at random): every one
    is solved, its path is one the bead really finishes (solve_ivp with a stop event, no
    shared code), in the time solve_ivp gives, and no slower than the straight chute."""
    from ftsolver.problems import random_bead

    rng = np.random.default_rng(2026)
    for _ in range(8):
        p = random_bead(rng)
        end, mu, c1, c2 = p["b"], p["mu"], p["drag_linear"], p["drag_quadratic"]
        res = solve_brachistochrone(end=end, segments=40, mu=mu, drag_linear=c1, drag_quadratic=c2)
        assert res.success, (p, res.message)
        assert not _stalls(res.x, res.y, 10.0, mu, c1, c2), p
        assert res.t_f == pytest.approx(bead_time_on_polyline(res.x, res.y, 10.0, mu, c1, c2), rel=1e-6), p
        chord = bead_time_on_polyline([0.0, end[0]], [1.0, end[1]], 10.0, mu, c1, c2)
        assert res.t_f <= chord * (1 + 1e-9), p


def test_the_chute_motion_in_closed_form_is_the_ode_solution():
    """``forward_motion`` (the exact solution of vd = gt - c1 v - c2 v^2 that the planner's
    segments use) against solve_ivp on random draws: every branch (real roots, complex roots,
    linear drag only, no drag) and the edge cases where a careless formula cancels digits
    (c2 tiny next to c1, a discriminant near zero, steps short next to the time scale); and
    its complex-step derivatives against central differences on both branches."""
    from scipy.integrate import solve_ivp

    from ftsolver.bead import forward_motion

    rng = np.random.default_rng(7)
    cases = []
    for _ in range(160):
        c1 = float(rng.choice([0.0, rng.uniform(0.0, 1.0), 1e-4]))
        c2 = float(rng.choice([0.0, rng.uniform(0.0, 1.0), 1e-9, 1e-5]))
        cases.append((rng.uniform(0.05, 5.0), rng.uniform(-10.0, 10.0), c1, c2,
                      float(rng.choice([1e-4, 1e-3, 1e-2, 0.1, 0.5]))))
    # weak drag, where the closed forms' terms (terminal speeds far above the bead's) cancel
    # (from rest without linear drag, the series of the solution has only odd powers)
    cases += [(v0, gt, c1, c2, t) for v0 in (0.0, 1.0) for gt in (9.7, -3.0) for c1, c2 in
              ((0.0, 1.1e-6), (1e-4, 1e-9), (0.2, 1e-9), (1e-5, 0.0), (0.0, 0.77)) for t in (1e-3, 0.035, 0.15)]
    # near a zero discriminant c1^2 + 4 gt c2, from both sides
    cases += [(1.0, -0.25 * 0.3 ** 2 / 0.2 * (1.0 + e), 0.3, 0.2, 0.2) for e in (1e-12, -1e-12, 1e-6, -1e-6)]
    checked = 0
    for v0, gt, c1, c2, t in cases:
        sol = solve_ivp(lambda _, y: [y[1], gt - c1 * y[1] - c2 * y[1] * y[1]], (0.0, t), [0.0, v0],
                        method="DOP853", rtol=1e-13, atol=1e-15)
        s_ref, v_ref = sol.y[:, -1]
        if v_ref <= 0.01 * v0 or v_ref <= 0.0:  # stopped (or nearly) within t: not forward motion
            continue
        if v0 == 0.0 and gt <= 0.0:  # never starts
            continue
        s, v = forward_motion(v0, t, gt, c1, c2)
        assert abs(s - s_ref) <= 1e-11 * abs(s_ref) and abs(v - v_ref) <= 1e-11 * abs(v_ref), \
            (v0, gt, c1, c2, t, s, s_ref, v, v_ref)
        checked += 1
    assert checked > 120
    for v0, gt, c1, c2, t in [(1.3, -4.0, 0.3, 0.7, 0.2), (1.3, 4.0, 0.3, 0.7, 0.2), (0.8, 2.0, 0.5, 1e-6, 0.05)]:
        for d in np.eye(3):  # derivatives in v0, t, gt by complex step vs central differences
            h = 1e-30
            cs = np.imag(forward_motion(v0 + 1j * h * d[0], t + 1j * h * d[1], gt + 1j * h * d[2], c1, c2)) / h
            e = 1e-6
            fd = (np.array(forward_motion(v0 + e * d[0], t + e * d[1], gt + e * d[2], c1, c2))
                  - np.array(forward_motion(v0 - e * d[0], t - e * d[1], gt - e * d[2], c1, c2))) / (2 * e)
            assert np.allclose(cs, fd, rtol=1e-7, atol=1e-9), (v0, gt, c1, c2, t, d, cs, fd)


def test_substeps_is_deprecated_and_warns():
    """The drag segments are solved in closed form: ``substeps`` changes nothing, and says so."""
    with pytest.warns(DeprecationWarning, match="substeps"):
        r = solve_brachistochrone(segments=20, drag_linear=0.2, substeps=8)
    assert r.success and r.t_f == solve_brachistochrone(segments=20, drag_linear=0.2).t_f


@pytest.mark.parametrize("end,mu,c1,c2,segments", [
    ((2.9492733609462762, -0.70697734969588), 0.0, 0.0, 1.11557369559302e-06, 20),  # weak drag
    ((2.263314361364084, 0.55831270727065), 0.0, 0.0, 1.2529598285579602e-06, 200),
    ((0.347650001454343, 0.8322458305473437), 0.3687767694906941, 0.0, 0.771280233767279, 200),  # from rest, c1 = 0
    ((2.1831134238943206, -1.1058750434468165), 0.0, 0.0, 8.57649528780777e-05, 60),
])
def test_random_drag_problems_found_by_fuzzing_are_solved_exactly(end, mu, c1, c2, segments):
    """Draws where the first closed forms lost digits (a weak drag: terminal speeds far above
    the bead's; from rest without linear drag: an odd series whose zero terms ended the sum
    early) and the plain optimizer stopped short: each is solved, and its time is the
    bead's along the returned path by solve_ivp."""
    res = solve_brachistochrone((0.0, 1.0), end, 9.81, segments, mu, c1, c2)
    assert res.success, res.message
    assert res.t_f == pytest.approx(bead_time_on_polyline(res.x, res.y, 9.81, mu, c1, c2), rel=1e-9)
