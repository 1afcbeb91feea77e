"""The compiled fast paths against the routes they replace: the arm's geometry, path terms
and inverse dynamics against numpy on the same model functions, and the reachability
projection (with the previous segment's active pairs as a hint) against scipy's LP."""

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from ftsolver import TwoLinkArm
from ftsolver import _reach


def _random_arm(rng):
    return TwoLinkArm(m1=rng.uniform(0.3, 3), m2=rng.uniform(0.3, 3), l1=rng.uniform(0.4, 1.6),
                      l2=rng.uniform(0.4, 1.6), g=rng.uniform(0, 12))


@pytest.mark.parametrize("seed", range(4))
def test_compiled_arm_geometry_and_dynamics_equal_the_numpy_route(seed):
    rng = np.random.default_rng(seed)
    arm = _random_arm(rng)
    lo, hi = abs(arm.l1 - arm.l2), arm.l1 + arm.l2
    r = rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo), 300)
    a = rng.uniform(-math.pi, math.pi, 300)
    xy = np.stack([r * np.cos(a), r * np.sin(a)], -1)
    dxy, ddxy = rng.normal(size=(2, 300, 2))
    for elbow in ("up", "down"):
        q_np, qs_np, qss_np = arm.cartesian_geometry(xy, dxy, ddxy, elbow)  # numpy (no branch given)
        near = q_np + 2 * np.pi * rng.integers(-2, 3, size=(300, 1)) * np.array([1.0, 0.0])
        q, qs, qss = arm.cartesian_geometry(xy, dxy, ddxy, elbow, near)  # compiled
        np.testing.assert_allclose(q, near, rtol=0, atol=1e-12)  # the branch asked for
        np.testing.assert_allclose(qs, qs_np, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(qss, qss_np, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(arm.forward_kinematics(q), xy, rtol=0, atol=1e-12)
    q, qd, qdd = rng.normal(size=(3, 200, 2))
    compiled = arm.inverse_dynamics(q, qd, qdd)
    numpy_route = arm.inverse_dynamics(q[None], qd[None], qdd[None])[0]  # 3-d input: numpy
    np.testing.assert_allclose(compiled, numpy_route, rtol=1e-13, atol=1e-12)


def _lp_interval(rows, ylo, yhi, xlo0, xhi0):
    """min and max of x over {alpha x + beta y <= gamma, ylo <= y <= yhi, xlo0 <= x <= xhi0}
    by scipy's HiGHS (None when empty)."""
    A, b = rows[:, :2], rows[:, 2]
    bounds = [(xlo0, xhi0), (ylo, yhi)]
    out = []
    for sign in (1.0, -1.0):
        res = linprog([sign, 0.0], A_ub=A, b_ub=b, bounds=bounds, method="highs")
        if res.status == 2:
            return None
        assert res.status == 0, res.message
        out.append(res.x[0])
    return out


def test_projection_with_any_hint_equals_the_lp():
    """The pairs remembered from the previous call are only a candidate: right, wrong or
    out of range, the interval is the LP's."""
    rng = np.random.default_rng(0)
    checked = 0
    for trial in range(400):
        n = int(rng.integers(4, 30))
        # a polytope around a random point, so that most draws are non-empty
        x0, y0 = rng.uniform(0, 5, 2)
        rows = np.empty((n, 3))
        rows[:, :2] = rng.normal(size=(n, 2))
        rows[:, 2] = rows[:, 0] * x0 + rows[:, 1] * y0 + rng.uniform(-0.2, 2.0, n)
        ylo, yhi = y0 - rng.uniform(0, 3), y0 + rng.uniform(0, 3)
        ref = _lp_interval(rows, ylo, yhi, 0.0, 50.0)
        bounds = np.empty((4, n + 2))
        results = []
        for hint in (np.full(4, n + 2, np.int64), rng.integers(0, n + 2, 4).astype(np.int64)):
            results.append(_reach._project(rows, n, ylo, yhi, 0.0, 50.0, bounds, hint))
            results.append(_reach._project(rows, n, ylo, yhi, 0.0, 50.0, bounds, hint))  # hint now right
        for lo, hi in results:
            if ref is None:
                assert lo > hi + 1e-12 or abs(lo - hi) < 1e-9
            else:
                checked += 1
                assert lo == pytest.approx(ref[0], abs=1e-7) and hi == pytest.approx(ref[1], abs=1e-7)
    assert checked > 400  # most draws were feasible: the test compared intervals


@pytest.mark.parametrize("seed", range(3))
def test_backward_sets_are_the_lp_projections_on_random_problems(seed):
    """Every controllable set of the backward pass (hints and all) against scipy's LP:
    the range of x_i over the segment's polytope in (x_i, x_{i+1}, kappa_i) with x_{i+1}
    in the next set, on a random 2R problem."""
    from ftsolver import solver as S
    from ftsolver.problems import build, random_two_link
    from ftsolver.systems import PathGeometry

    arm, path = build(random_two_link(np.random.default_rng(seed)), segments=60)
    m, J = path.segments, 3
    g = PathGeometry(path)
    th = np.linspace(0.0, 1.0, J)
    T = tuple(np.ascontiguousarray(t.reshape(m, J, -1)) for t in S._point_terms(arm, *g.points(th)))
    lim, h = np.ascontiguousarray(arm.limits), np.diff(path.s)
    rows = np.empty((m, 2 * J * 2 + J - 2, 4))
    S._rows_kernel(*T, lim, h, th, np.zeros((m, J)), False, np.zeros((m, 2, 2)), 1.0, rows)
    lo, hi = np.zeros(m + 1), np.full(m + 1, np.inf)
    hi[m] = 0.0
    Kmin, Kmax = np.empty(m + 1), np.empty(m + 1)
    assert _reach.backward(rows, lo, hi, Kmin, Kmax)[0] == _reach.OK
    for i in range(m):
        A, b = rows[i, :, :3], rows[i, :, 3]
        box = [(0.0, None), (Kmin[i + 1], Kmax[i + 1]), (None, None)]
        ends = [linprog([sgn, 0, 0], A_ub=A, b_ub=b, bounds=box, method="highs") for sgn in (1.0, -1.0)]
        assert all(e.status == 0 for e in ends), [e.message for e in ends]
        scale = max(1.0, abs(ends[1].x[0]))
        assert Kmin[i] == pytest.approx(ends[0].x[0], abs=1e-7 * scale)
        assert Kmax[i] == pytest.approx(ends[1].x[0], abs=1e-7 * scale)


def test_compiled_unwrap_is_numpys():
    from ftsolver.systems import _unwrap

    rng = np.random.default_rng(1)
    for _ in range(20):
        p = np.cumsum(rng.normal(scale=rng.uniform(0.1, 4.0), size=int(rng.integers(1, 300))))
        p = (p + np.pi) % (2 * np.pi) - np.pi  # wrapped
        np.testing.assert_array_equal(_unwrap(p), np.unwrap(p))
    edge = np.array([0.0, np.pi, 0.0, -np.pi, 2 * np.pi, -3 * np.pi])
    np.testing.assert_array_equal(_unwrap(edge), np.unwrap(edge))


def test_the_compiled_switch_scan_visits_the_rows_of_its_numpy_formulation():
    """``_pattern_rows`` (compiled) against the numpy formulation it replaced, on random
    saturation patterns: the segments where some actuator holds a bound and the pattern
    changes, and the segment before each change."""
    from ftsolver.solver import _pattern_rows

    rng = np.random.default_rng(0)
    for _ in range(2000):
        m, n = int(rng.integers(1, 30)), int(rng.integers(1, 4))
        sat = rng.choice(np.array([-1, 0, 0, 1], np.int8), size=(m, n))
        if rng.random() < 0.3:  # long runs of one pattern, as on a real path
            sat = np.repeat(sat[:max(1, m // 5)], 5, axis=0)[:m]
        rows = np.nonzero(np.any(sat != 0, axis=1))[0]
        change = np.ones(rows.size, bool)
        change[1:] = np.any(sat[rows[1:]] != sat[rows[:-1]], axis=1)
        before = np.zeros(rows.size, bool)
        before[:-1] = change[1:]
        np.testing.assert_array_equal(_pattern_rows(np.ascontiguousarray(sat)), rows[change | before])
