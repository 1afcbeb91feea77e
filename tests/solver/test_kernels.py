"""The compiled fast paths against the routes they replace: the arm's geometry, path terms
and inverse dynamics against numpy on the same model functions, the arm's lines (nodes and
geometry) against their Python route, and the reachability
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


def _python_route_line(arm, a, b, elbow, segments):
    """``arm.line`` through the Python route that its compiled pass replaces (a curve that
    is not one of the module's builtins takes it)."""
    from ftsolver import systems

    line = systems._Line(np.asarray(a, float), np.asarray(b, float))
    return arm._cartesian_path(line, elbow, segments, systems._MIN_SIN_PHI,
                               lambda s: line.curve(np.atleast_1d(np.asarray(s, float))), "graded")


def _outcome(fn):
    try:
        return fn(), None
    except ValueError as exc:
        return None, str(exc)


@pytest.mark.parametrize("seed", range(3))
def test_compiled_lines_equal_their_python_route_to_the_bit(seed):
    """Random arms and end points anywhere in (and beyond) the reach, both elbows, 2-400
    segments: the same nodes, parameters and tip points bit for bit, the same rejections
    with the same message (outside the workspace, through a singular pose), and the same
    geometry between the nodes and past the ends."""
    rng = np.random.default_rng(seed)
    accepted = rejected = 0
    for k in range(300):
        arm = _random_arm(rng)
        reach = arm.l1 + arm.l2
        a, b = rng.uniform(-reach, reach, (2, 2))
        elbow, segments = ("up", "down")[k % 2], int(rng.integers(2, 401))
        fast, err_fast = _outcome(lambda: arm.line(a, b, elbow, segments))
        slow, err_slow = _outcome(lambda: _python_route_line(arm, a, b, elbow, segments))
        assert err_fast == err_slow
        if fast is None:
            rejected += 1
            continue
        accepted += 1
        for x, y in ((fast.nodes, slow.nodes), (fast.s, slow.s), (fast.cartesian, slow.cartesian)):
            np.testing.assert_array_equal(x, y)
        s = np.sort(rng.uniform(-0.05, 1.05, int(rng.integers(1, 1000))))
        g = fast.geometry
        X, dX, ddX = g.curve(s)
        got, err_got = _outcome(lambda: g(s))
        want, err_want = _outcome(lambda: arm._geometry(np.atleast_2d(X), dX, ddX, elbow,
                                                        np.interp(s, g.s, g.q[:, 0])))
        assert err_got == err_want
        for x, y in zip(got or (), want or ()):
            np.testing.assert_array_equal(x, y)
    assert accepted > 50 and rejected > 50  # both kinds drawn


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


# a 2R line where joint 1's speed term crosses zero at s = 0.532 (found by
# benchmarks/node_grading.py: at 6400 segments ftsolver was 19 % slow there, success=True)
ZERO_CROSSING_ARM = dict(m1=2.599250141652701, m2=0.3179433941903363, l1=1.3662510391123304,
                         l2=1.257967606982284, torque_limits=((-171.557679007062, 93.15062068378107),
                                                              (-62.38163204817708, 188.13379662720672)))
ZERO_CROSSING_LINE = ((0.07010277071197546, 0.989707018136722), (0.3917618773796221, 0.8565179071141324), "down")


def test_elimination_where_a_speed_term_crosses_zero_equals_the_polytope():
    """Where an actuator's speed term crosses zero inside a segment, the kappa coefficient of
    its middle collocation row is ~1e-9 of the other rows': divided by it, the eliminated rows were
    1e9 times the rest, and the projection, whose zero tests are relative to a column's largest
    coefficient, took the other actuator's O(1e-2) coefficients for rounding.  On every segment
    of that stretch of the line at 6400 segments, the backward pass's set is the polytope's
    projection (vertex enumeration, which shares nothing with the elimination)."""
    from ftsolver import solver as S
    from ftsolver.systems import PathGeometry

    arm = TwoLinkArm(**ZERO_CROSSING_ARM)
    path = arm.line(*ZERO_CROSSING_LINE, 6400, grid="uniform")
    m, J = path.segments, 3
    th = np.linspace(0.0, 1.0, J)
    T = tuple(np.ascontiguousarray(t.reshape(m, J, -1)) for t in S._point_terms(arm, *PathGeometry(path).points(th)))
    lim, h = np.ascontiguousarray(arm.limits), np.diff(path.s)
    rows = np.empty((m, 2 * J * 2 + J - 2, 4))
    x_s = S._speed_scale(T[0], T[1], lim, h, th)  # the rows as the solver builds them
    S._rows_kernel(*T, lim, h, th, np.zeros((m, J)), False, np.zeros((m, 2, 2)), x_s, rows)
    lo, hi = np.zeros(m + 1), np.full(m + 1, np.inf)
    hi[m] = 0.0
    Kmin, Kmax = np.empty(m + 1), np.empty(m + 1)
    assert _reach.backward(rows, lo, hi, Kmin, Kmax)[0] == _reach.OK
    # the middle point's row of joint 1 (row 2): its kappa coefficient is b / 4 against a / h in
    # the rows at the ends; where b crosses zero it is ~1e-9 of them
    ratio = np.abs(rows[:, 2, 2]) / np.abs(rows[:, :, 2]).max(axis=1)
    cross = int(np.argmin(ratio))
    assert ratio[cross] < 1e-8 and abs(path.s[cross] - 0.532) < 0.01  # the case
    for i in range(cross - 3, cross + 4):
        ref = _vertex_interval(rows[i], Kmin[i + 1], Kmax[i + 1], 0.0, 1e6)
        assert ref is not None
        assert Kmax[i] == pytest.approx(ref[1], rel=1e-7), i
        assert Kmin[i] == pytest.approx(ref[0], abs=1e-7 * ref[1]), i


def test_fine_grids_converge_where_a_speed_term_crosses_zero():
    """The same line end to end: 400 and 6400 segments within 1e-6 of one another, and
    of toppra's converged time (before: 0.292 s up to 5000 segments, 0.347 at 6400, 0.363 at
    12800, every one success=True)."""
    from ftsolver import solve
    from ftsolver.toppra_ref import converged_time, geometry_path

    arm = TwoLinkArm(**ZERO_CROSSING_ARM)
    times = [solve(arm, arm.line(*ZERO_CROSSING_LINE, N, grid=g)).t_f
             for N, g in ((400, "graded"), (6400, "uniform"), (6400, "graded"))]
    ref = converged_time(arm, geometry_path(arm.line(*ZERO_CROSSING_LINE, 50).geometry, 2))
    assert np.ptp(times) < 1e-6 * ref
    assert abs(times[0] / ref - 1.0) < 1e-5  # 400 segments' discretization, 1.3e-6


def test_kappa_where_rounding_leaves_none_violates_no_row_beyond_rounding():
    """A braking segment as the frictionless mass at 10^4 segments had it (fractions of the
    range): the low bound's rows on their bound at both ends and the middle, the middle rows'
    kappa coefficient rounding itself (1e-11 of the others, from the graded path's q'' ~
    1e-12), and the middle row violated by rounding (1e-14).  That row alone bounds kappa by
    rounding over rounding (-7e-5), the end rows put it at 0: no kappa is admissible.  The
    least violating one keeps every row within 1e-12; the midpoint of the crossed bounds,
    taken before, violated the end rows by 5e-4 of the range."""
    from ftsolver._reach import _kappa_max

    c, d = 14.629244, 1.493277e-10
    a = np.array([[-c, c, c], [-c, c, -d], [-c, c, -c], [c, -c, -c], [c, -c, d], [c, -c, c], [-0.5, -0.5, -0.25]])
    x, y = 1.1217, 1.1217 - 0.5 / c
    res = np.array([0.5, 0.5, 0.5, 0.0, -1e-14, 0.0, 1.0])  # the slack of each row at (x, y), kappa = 0
    rows = np.column_stack([a, a[:, 0] * x + a[:, 1] * y + res])
    slack = lambda k: rows[:, 3] - rows[:, 0] * x - rows[:, 1] * y - rows[:, 2] * k  # noqa: E731
    k = _kappa_max(rows, x, y)
    assert slack(k).min() > -1e-12, slack(k)
    # the crossed bounds: the middle low row caps kappa far below where the end rows hold it
    assert slack(0.0)[4] < 0 and (rows[4, 3] - rows[4, 0] * x - rows[4, 1] * y) / d < -1e-5
    assert slack(0.5 * (-1e-14 / d)).min() < -1e-4  # the old midpoint, at about half of that cap


def test_an_arm_line_is_certified_and_converged_at_a_hundred_thousand_segments():
    """Example 385's line at 3200 and 10^5 segments: both certified, within 1e-7 of one
    another (before the least violating kappa: 10^5 segments failed its certificate)."""
    from ftsolver import solve

    arm = TwoLinkArm()
    r1, r2 = (solve(arm, arm.line((1.0, 1.5), (-1.0, 1.5), "up", N)) for N in (3200, 100_000))
    assert r1.success and r2.success, r2.message
    assert abs(r2.t_f / r1.t_f - 1.0) < 1e-7
    assert r2.verification.max_violation < 1e-8


def _vertex_interval(rows, ylo, yhi, xlo, xhi):
    """The range of x over {rows . (x, y, k) <= gamma, y in [ylo, yhi], x in [xlo, xhi]} by
    enumerating the vertices (every triple of active constraints), in plain numpy: scipy's
    HiGHS drops matrix entries below 1e-9, the very coefficients tested here.  None if the
    set is empty or has no vertex (kappa unbounded)."""
    from itertools import combinations

    A = np.vstack([rows[:, :3], [[0, 1, 0], [0, -1, 0], [1, 0, 0], [-1, 0, 0]]])
    g = np.r_[rows[:, 3], yhi, -ylo, xhi, -xlo]
    idx = np.array(list(combinations(range(len(g)), 3)))
    M, b = A[idx], g[idx]
    ok = np.abs(np.linalg.det(M)) > 1e-300
    v = np.linalg.solve(M[ok], b[ok][..., None])[..., 0]
    slack = v @ A.T - g
    tol = 1e-9 * (np.abs(A).sum(1) * (1.0 + np.abs(v).max(1, keepdims=True)) + np.abs(g))
    feas = np.all(slack <= tol, axis=1)
    if not feas.any():
        return None
    x = v[feas, 0]
    return float(x.min()), float(x.max())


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


def test_stale_kernel_caches_are_dropped_when_any_source_changes(tmp_path):
    """numba keys a cache on the function's own file: the caches of a package go when any
    of its sources (or of the packages its kernels call) change, and only then."""
    from ftsolver import drop_stale_kernel_caches

    pkg, dep = tmp_path / "pkg", tmp_path / "dep"
    (pkg / "__pycache__").mkdir(parents=True)
    dep.mkdir()
    (pkg / "a.py").write_text("x = 1\n")
    (dep / "b.py").write_text("y = 1\n")
    cached = [pkg / "__pycache__" / n for n in ("a.f-1.py311.nbi", "a.f-1.py311.1.nbc")]

    def plant():
        for f in cached:
            f.write_bytes(b"compiled")

    plant()
    assert drop_stale_kernel_caches(str(pkg), str(dep))  # no record of the sources: dropped
    assert not any(f.exists() for f in cached)
    plant()
    assert not drop_stale_kernel_caches(str(pkg), str(dep))  # unchanged: kept
    assert all(f.exists() for f in cached)
    (dep / "b.py").write_text("y = 2\n")  # a callee's module changed
    assert drop_stale_kernel_caches(str(pkg), str(dep))
    assert not any(f.exists() for f in cached)
    plant()
    (pkg / "a.py").write_text("x = 2\n")
    assert drop_stale_kernel_caches(str(pkg), str(dep))
    assert not any(f.exists() for f in cached)


def test_a_vertex_is_taken_only_where_it_is_the_lp_optimum():
    """The passes' warm start (:func:`ftsolver._reach._vertex3` and ``_vertex2``) accepts a
    set of active constraints only where its vertex is the optimum: on random polytopes
    in (x, y, kappa) with bounds on x and y, every triple of constraints it accepts gives
    scipy's optimal x (max and min), every pair the forward step accepts scipy's largest y;
    and the optimal vertices found from the LP's point are accepted (the search does not
    come back empty-handed where a vertex is nondegenerate)."""
    rng = np.random.default_rng(3)
    accepted = found = lp_solved = 0
    for trial in range(150):
        n = int(rng.integers(5, 16))
        z0 = rng.uniform(0, 3, 3)
        rows = np.empty((n, 4))
        rows[:, :3] = rng.normal(size=(n, 3))
        rows[:, 3] = rows[:, :3] @ z0 + rng.uniform(0.05, 2.0, n)
        ylo, yhi = z0[1] - rng.uniform(0, 2), z0[1] + rng.uniform(0, 2)
        xlo, xhi = 0.0, (np.inf if trial % 2 else z0[0] + rng.uniform(0, 2))
        box = [(xlo, None if xhi == np.inf else xhi), (ylo, yhi), (None, None)]
        nc = n + 4
        for sgn in (1.0, -1.0):
            ref = linprog([-sgn, 0, 0], A_ub=rows[:, :3], b_ub=rows[:, 3], bounds=box, method="highs")
            if ref.status != 0:
                continue  # unbounded: no vertex may be taken either
            lp_solved += 1
            scale = max(1.0, abs(ref.x[0]))
            for _ in range(60):
                c = rng.choice(nc, 3, replace=False)
                ok, x = _reach._vertex3(rows, ylo, yhi, xlo, xhi, sgn, *map(int, c))
                if ok:
                    accepted += 1
                    assert x == pytest.approx(ref.x[0], abs=1e-9 * scale), (trial, sgn, c)
            hint = np.full(3, -1, np.int64)
            _reach._new_vertex3(rows, ylo, yhi, xlo, xhi, sgn, *ref.x, hint, 0, np.empty(_reach._VCAND, np.int64),
                                np.empty(nc))
            if hint[0] >= 0:
                found += 1
                ok, x = _reach._vertex3(rows, ylo, yhi, xlo, xhi, sgn, *map(int, hint))
                assert ok and x == pytest.approx(ref.x[0], abs=1e-9 * scale)
        # the forward step at a feasible x: the largest y over (y, kappa)
        x = float(z0[0])
        ref = linprog([0, -1, 0], A_ub=rows[:, :3], b_ub=rows[:, 3], bounds=[(x, x), (ylo, yhi), (None, None)],
                      method="highs")
        if ref.status == 0:
            for _ in range(40):
                c = rng.choice(n + 2, 2, replace=False)
                ok, y = _reach._vertex2(rows, x, ylo, yhi, *map(int, c))
                if ok:
                    accepted += 1
                    assert y == pytest.approx(ref.x[1], abs=1e-9 * max(1.0, abs(ref.x[1]))), (trial, c)
    assert lp_solved > 150 and accepted > 100 and found > 0.9 * lp_solved  # the cases were met


@pytest.mark.parametrize("kind", ["two_link", "wide", "polar", "articulated"])
def test_warm_started_passes_equal_the_elimination_and_take_the_vertex_mostly(kind):
    """The passes with the warm start (the previous segment's optimal vertex tried first)
    against the elimination on every segment (``warm=False``), on the rows of random
    problems at 200 segments as the solver builds them: the same controllable sets and
    node speeds to rounding.  And the warm start is what runs: the vertex found on one
    segment is confirmed on the next on most segments (else the speed-up is not there)."""
    from ftsolver import problems as P
    from ftsolver import solver as S
    from ftsolver.systems import PathGeometry

    draw = {"two_link": P.random_two_link, "wide": P.random_two_link_wide, "polar": P.random_polar,
            "articulated": P.random_articulated}[kind]
    rng = np.random.default_rng(17)
    compared = kept = steps = 0
    for _ in range(4):
        system, path = P.build(draw(rng), segments=200)
        m, J, n = path.segments, 3, system.n_dof
        th = np.linspace(0.0, 1.0, J)
        T = tuple(np.ascontiguousarray(t.reshape(m, J, -1)) for t in S._point_terms(system, *PathGeometry(path).points(th)))
        lim, h = np.ascontiguousarray(system.limits), np.diff(path.s)
        x_s = S._speed_scale(T[0], T[1], lim, h, th)
        rows = np.empty((m, 2 * J * n + J - 2, 4))
        S._rows_kernel(*T, lim, h, th, np.zeros((m, J)), False, np.zeros((m, n, 2)), x_s, rows)
        lo, hi = np.zeros(m + 1), np.full(m + 1, np.inf)
        hi[m] = lo[m] = 0.0
        out = []
        for warm in (True, False):
            Kmin, Kmax, X, kap = np.empty(m + 1), np.empty(m + 1), np.empty(m + 1), np.empty(m)
            Kmin[m], Kmax[m] = 0.0, 0.0
            st = _reach.backward_update(rows, lo, hi, Kmin, Kmax, m - 1, -1, warm)[0]
            if st == _reach.OK:
                st = _reach.forward_update(rows, Kmin, Kmax, 0.0, X, kap, 0, m, warm)[0]
            out.append((st, Kmin, Kmax, X))
        (st_w, *warm_), (st_c, *cold) = out
        assert st_w == st_c
        if st_c != _reach.OK:
            continue
        compared += 1
        for a, b in zip(warm_, cold):
            np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-11 * np.abs(b).max())
        # the vertex of max x_i found on segment i + 1 holds on segment i
        Kmin, Kmax = cold[0], cold[1]
        hint = np.full(3, -1, np.int64)
        for i in range(m - 1, -1, -1):
            if hint[0] >= 0:
                steps += 1
                kept += _reach._vertex3(rows[i], Kmin[i + 1], Kmax[i + 1], lo[i], hi[i], 1.0, *map(int, hint))[0]
            ref = linprog([-1, 0, 0], A_ub=rows[i, :, :3], b_ub=rows[i, :, 3],
                          bounds=[(0, None), (Kmin[i + 1], Kmax[i + 1]), (None, None)], method="highs")
            _reach._new_vertex3(rows[i], Kmin[i + 1], Kmax[i + 1], lo[i], hi[i], 1.0, *ref.x, hint, 0,
                                np.empty(_reach._VCAND, np.int64), np.empty(rows.shape[1] + 4))
    assert compared >= 2
    assert kept > 0.8 * steps, (kept, steps)


def test_interpolation_in_order_is_numpys():
    """The arm's check points take the branch hint of theta from :func:`_interp_in_order` (a
    walk from the previous point's interval): numpy's interpolation for points in order, out
    of order and outside the nodes."""
    from ftsolver.systems import _interp_in_order

    rng = np.random.default_rng(4)
    for _ in range(200):
        xp = np.unique(rng.uniform(-1.0, 2.0, int(rng.integers(2, 60))))
        if xp.size < 2:
            continue
        fp = rng.normal(size=xp.size)
        x = np.concatenate([np.sort(rng.uniform(-2.0, 3.0, 40)), rng.uniform(-2.0, 3.0, 20), xp, xp[::-1]])
        np.testing.assert_allclose(_interp_in_order(x, xp, fp), np.interp(x, xp, fp), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(2))
def test_a_repeated_point_gives_the_same_numbers_as_its_first(seed):
    """The arm's compiled geometry, path terms and inverse dynamics reuse a point's result where
    it repeats the point before (a segment's end and the next one's start): to the bit what the
    point gives on its own, on random arms with every point doubled."""
    rng = np.random.default_rng(seed)
    arm = _random_arm(rng)
    r = 0.5 * (abs(arm.l1 - arm.l2) + arm.l1 + arm.l2)  # chords well inside the annulus
    for a_, b_ in (((r * math.cos(0.3), r * math.sin(0.3)), (r * math.cos(1.2), r * math.sin(1.2))),
                   ((0.95 * r, -0.3 * r), (0.95 * r, 0.3 * r))):  # ... and a vertical one: X repeats, Y not
        path = arm.line(a_, b_, "up", 40)
        s = np.sort(rng.uniform(path.s[0], path.s[-1], 50))
        single = path.geometry(s)
        double = path.geometry(np.repeat(s, 2))
        for a, b in zip(single, double):
            np.testing.assert_array_equal(np.repeat(a, 2, axis=0), b)
        X, dX, ddX = path.geometry.curve(s)  # the Python route, point by point
        for a, b in zip(single, arm._geometry(np.atleast_2d(X), dX, ddX, "up", np.interp(s, path.s, path.nodes[:, 0]))):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    terms = arm.path_terms(*single)
    for a, b in zip(terms, arm.path_terms(*double)):
        np.testing.assert_array_equal(np.repeat(a, 2, axis=0), b)
    q, qd = single[0], rng.normal(size=single[0].shape)
    qdd = rng.normal(size=(2 * len(s), 2))  # both sides of a node: the same state, another qdd
    f = arm.inverse_dynamics(np.repeat(q, 2, axis=0), np.repeat(qd, 2, axis=0), qdd)
    for half in (0, 1):
        np.testing.assert_array_equal(f[half::2], arm.inverse_dynamics(q, qd, qdd[half::2]))


def test_a_vertex_is_refused_where_a_row_or_the_point_is_nan():
    """A NaN in the rows (or a vertex at NaN) is never taken for an optimum: the elimination
    decides there."""
    rows = np.array([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0], [0.0, 0.0, -1.0, 1.0]])
    ok, x = _reach._vertex3(rows, -1.0, 1.0, 0.0, np.inf, 1.0, 0, 4, 2)  # x <= 1, y <= 1, kappa <= 1
    assert ok and x == 1.0
    bad = rows.copy()
    bad[3, 0] = np.nan  # an inactive row turned NaN
    assert not _reach._vertex3(bad, -1.0, 1.0, 0.0, np.inf, 1.0, 0, 4, 2)[0]
    assert not _reach._vertex2(bad, 0.5, -1.0, 1.0, 1, 2)[0]
    assert _reach._vertex2(rows, 0.5, -1.0, 1.0, 1, 2) == (True, 1.0)


def test_the_time_into_a_rest_is_exact():
    """A segment that ends at rest (``x1 = 0``): its speed vanishes at the end, the root of
    ``s(t) = h`` is double, and Newton's residual test stopped up to sqrt(1e-15) of the time
    short (2.4e-7 of a random arm's last segment).  Against the quadrature of ``h / sd`` with
    ``theta = 1 - u^2`` (a smooth integrand, shared with nothing in the solver), on random
    segments, with ``kappa`` from 1e-12 of ``x0`` (the series) to nearly ``-x0``."""
    from scipy.integrate import quad

    rng = np.random.default_rng(8)
    worst = 0.0
    for _ in range(400):
        h, x0 = 10 ** rng.uniform(-5, 1), 10 ** rng.uniform(-4, 3)
        k = x0 * rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-12, 0) * (0.999 if rng.random() < 0.5 else 0.5)
        ref = quad(lambda u: 2.0 * h / math.sqrt(x0 + k * (1.0 - u * u)), 0.0, 1.0, epsabs=0.0, epsrel=2e-14)[0]
        worst = max(worst, abs(_reach.segment_time(h, x0, 0.0, k) / ref - 1.0))
    assert worst < 1e-13, worst
    assert _reach.segment_time(1.0, 1.0, 0.0, -1.0) == math.inf  # x = x0 (1 - theta)^2: never arrives


def test_the_time_into_a_near_rest_is_exact():
    """Into a near rest (``x1`` 1e-4 to 1e-8 of ``x0``) the root of ``s(t) = h`` is nearly
    double and ill-conditioned (the old residual test stopped 3.7e-10 of the time off at
    1e-8); the segment is solved backwards, its root at the faster end.  Against scipy's
    quadrature of ``h / sd`` split at the middle, each half with the substitution that removes
    its end's square root."""
    from scipy.integrate import quad

    rng = np.random.default_rng(9)
    worst = 0.0
    for ratio in (1e-4, 1e-6, 1e-8):
        for _ in range(100):
            h, x0 = 10 ** rng.uniform(-4, 0), 10 ** rng.uniform(-2, 2)
            x1 = x0 * ratio * rng.uniform(0.5, 2.0)
            k = (x0 + x1) * rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-6, -0.5)
            t = _reach.segment_time(h, x0, x1, k)
            if t == math.inf:
                continue

            def Q(th):
                return x0 + (x1 - x0 + k) * th - k * th * th

            ref = sum(quad(lambda u, e=e: 2.0 * u * h / math.sqrt(max(Q(e + (1 - 2 * e) * u * u), 1e-300)),
                           0.0, math.sqrt(0.5), epsabs=0.0, epsrel=1e-13, limit=400)[0] for e in (0.0, 1.0))
            worst = max(worst, abs(t / ref - 1.0))
    assert worst < 1e-12, worst


def test_mass_stop_event_with_a_spring_against_exact_arithmetic():
    """``step_mass``'s zero-velocity event with a spring (Newton on the exact velocity, in
    place of a bisection), on random steps that stop and move off again or stick, against
    the same piecewise-linear motion in 40-digit arithmetic (mpmath's matrix exponential and
    root finder).  The bisection it replaced stopped within 1e-12 dt of the root: its median
    error was 2.4e-14; the Newton root's is at rounding."""
    mp = pytest.importorskip("mpmath")
    from ftsolver.mass import step_mass

    mp.mp.dps = 40

    def exact(x, v, f, dt, m, fr, k, c):
        x, v, t_left = mp.mpf(x), mp.mpf(v), mp.mpf(dt)
        A0 = mp.matrix([[0, 1, 0], [-k / m, -c / m, 1], [0, 0, 0]])
        for _ in range(8):
            if v == 0:
                if abs(f - k * x) <= fr:
                    return x, mp.mpf(0)
                s = 1 if f - k * x > 0 else -1
            else:
                s = 1 if v > 0 else -1
            y0 = mp.matrix([x, v, (f - s * fr) / m])
            state = lambda t: mp.expm(A0 * t) * y0  # noqa: E731
            end = state(t_left)
            if end[1] * s > 0:
                return end[0], end[1]
            root = mp.findroot(lambda t: state(t)[1], (mp.mpf("1e-30"), t_left), solver="anderson")
            x, v, t_left = state(root)[0], mp.mpf(0), t_left - root
        return x, v

    rng = np.random.default_rng(2026)
    errors = []
    while len(errors) < 40:
        m, c, k, fr = rng.uniform(0.5, 5), rng.uniform(0, 3), rng.uniform(0.01, 6), rng.uniform(0.1, 20)
        x, v, f = rng.normal() * 3, rng.normal() * 0.1, rng.normal() * 20
        # only steps with an event: the velocity changes sign or stops
        s = 1.0 if v > 0 else -1.0
        x1, v1 = step_mass(x, v, f, 0.02, m, fr, k, c)
        if v1 * s > 0:
            continue
        ex, ev = exact(x, v, f, 0.02, m, fr, k, c)
        errors.append(max(abs(float(ex) - x1), abs(float(ev) - v1)))
    errors = np.array(errors)
    assert np.median(errors) < 5e-15, np.median(errors)
    assert errors.max() < 2e-12, errors.max()
