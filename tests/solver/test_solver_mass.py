"""The sliding mass against closed forms and against shooting with solve_ivp."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ftsolver import SlidingMass, solve


def bang_bang_closed_form(m, lo, hi, L, mu=0.0, g=9.81):
    """Rest-to-rest with one switch: accelerate with (hi - mu m g)/m, brake with
    (|lo| + mu m g)/m.  Returns (t_f, t_switch)."""
    a1 = (hi - mu * m * g) / m
    a2 = (-lo + mu * m * g) / m
    vmax = math.sqrt(2 * L / (1 / a1 + 1 / a2))
    return vmax / a1 + vmax / a2, vmax / a1


@pytest.mark.parametrize(
    "kw",
    [
        dict(),
        dict(mu=0.1), dict(mu=0.3), dict(mu=0.5),
        dict(force_limits=(-8.0, 10.0)), dict(force_limits=(-10.0, 8.0)),  # Exercise 7
        dict(mass=2.0, force_limits=(-20.0, 15.0), distance=3.0, mu=0.2),
    ],
)
def test_closed_form_within_1e_4_at_200_segments(kw):
    m = SlidingMass(**kw)
    res = solve(m, segments=200)
    assert res.success, res.message
    T, ts = bang_bang_closed_form(m.mass, *m.force_limits, m.distance, m.mu, m.g)
    assert abs(res.t_f - T) / T <= 1e-4
    assert len(res.switches) == 1
    assert abs(res.switches[0].time - ts) / T <= 1e-3
    assert res.switches[0].bound == "low"


def test_negative_distance_mirrors():
    a = solve(SlidingMass(distance=-10.0, force_limits=(-10.0, 8.0)))
    b = solve(SlidingMass(distance=10.0, force_limits=(-8.0, 10.0)))
    assert a.t_f == pytest.approx(b.t_f, rel=1e-12)


def shooting(m):
    """Bang-bang with one switch, integrated by solve_ivp; the switch time is found by
    brentq so that the mass stops at ``distance``.  Returns (t_f, t_switch)."""
    lo, hi = m.force_limits

    def rhs(f):
        def r(t, y):
            x, v = y
            return [v, (f - m.damping * v - m.stiffness * x - m.mu * m.mass * m.g * np.sign(v)) / m.mass]
        return r

    stop = lambda t, y: y[1]
    stop.terminal, stop.direction = True, -1

    def run(ts):
        a = solve_ivp(rhs(hi), (0, ts), [0.0, 0.0], rtol=1e-12, atol=1e-12)
        b = solve_ivp(rhs(lo), (ts, ts + 50), a.y[:, -1], rtol=1e-12, atol=1e-12, events=stop)
        return b.y_events[0][0][0], b.t_events[0][0]

    ts = brentq(lambda ts: run(ts)[0] - m.distance, 1e-3, 10.0, xtol=1e-14)
    return run(ts)[1], ts


@pytest.mark.parametrize(
    "kw",
    [
        dict(mass=2.0, force_limits=(-20.0, 20.0), damping=0.1),  # Exercise 9a
        dict(mass=2.0, force_limits=(-20.0, 20.0), damping=0.1, mu=0.2),  # Exercise 9b
        dict(force_limits=(-100.0, 100.0), mu=0.1, stiffness=2.0),  # Exercise 10a
        dict(force_limits=(-100.0, 100.0), mu=0.5, stiffness=5.0),  # Exercise 10b
        dict(force_limits=(-10.0, 12.0), damping=1.5, stiffness=0.4),
    ],
)
def test_damping_and_spring_against_shooting(kw):
    m = SlidingMass(**kw)
    res = solve(m, segments=200)
    assert res.success, res.message
    T, ts = shooting(m)
    assert abs(res.t_f - T) / T <= 1e-4
    assert abs(res.switches[0].time - ts) / T <= 1e-3


@pytest.mark.parametrize("kw", [dict(mu=0.3), dict(mass=2.0, force_limits=(-20.0, 20.0), damping=0.1, mu=0.2),
                                dict(force_limits=(-8.0, 10.0))])
def test_pontryagin_summary_holds_at_every_node(kw, unsat):
    """Forces within limits (1e-7 relative, the certificate's tenth) and saturated
    everywhere but at the switch."""
    m = SlidingMass(**kw)
    res = solve(m, segments=200)
    lo, hi = m.force_limits
    assert np.all(res.forces <= hi + 1e-7 * (hi - lo))
    assert np.all(res.forces >= lo - 1e-7 * (hi - lo))
    # the only segment on no bound is the one the force switches in
    switch_nodes = {sw.node - 1 for sw in res.switches}
    assert set(unsat(res)) <= switch_nodes
    assert len(unsat(res)) <= 1


def test_frictionless_is_exact_and_chapter_stencil_is_not():
    """The printed stencil (14.77) undershoots the optimum by about 5 %, and its
    motion is faster than the force limit allows: the certificate says so."""
    m = SlidingMass()
    assert solve(m, segments=200).t_f == pytest.approx(2.0, rel=1e-7)
    printed = solve(m, segments=200, stencil="chapter")
    assert not printed.success
    assert "The printed equations" in printed.message and "exceeds its bound" in printed.message
    assert printed.verification.max_violation > 0.01
    assert 0.03 < (2.0 - printed.t_f) / 2.0 < 0.07


@pytest.mark.parametrize("segments", [10_000, 100_000, 1_000_000])
def test_frictionless_stays_exact_on_fine_grids(segments):
    """Fine grids converge, not drift: the closed form 2 s to 1e-9 up to a million segments.
    Where rounding leaves no admissible kappa on a segment, the forward pass once took the
    midpoint of the two crossed bounds; a middle collocation row whose kappa coefficient is
    rounding (the graded path's q'' ~ 1e-12) bounds kappa by rounding over rounding, and the
    midpoint swung the forces at the segment's ends (8.7e-5 of the range at 10^4 segments),
    which the bulge check tightened as real: 7.5e-8 slow at 10^4 segments, 1.5e-4 at 10^5
    (with 3426 nodes added), and at 3 10^5 and 10^6 success=False, "no path speed ... can
    still be brought to the end", on a feasible problem."""
    r = solve(SlidingMass(), segments=segments)
    assert r.success, r.message
    assert abs(r.t_f / 2.0 - 1.0) < 1e-9
    assert "nodes added" not in r.message  # nothing bulges on the mass: its forces are linear in s


def test_open_loop_replay_of_the_control_reaches_the_goal():
    """Play ``control(t)`` into solve_ivp (no code shared with the solver's stencil):
    the mass must end near rest at the goal."""
    m = SlidingMass(mu=0.3)
    res = solve(m, segments=400)

    def rhs(t, y):
        f = res.control(t)[0]
        v = y[1]
        fr = m.mu * m.mass * m.g * (np.sign(v) if v != 0 else np.sign(f))
        return [v, (f - fr) / m.mass]

    sw = [s.time for s in res.switches]
    y = [0.0, 0.0]
    for a, b in zip([0.0] + sw, sw + [res.t_f]):
        y = solve_ivp(rhs, (a, b), y, rtol=1e-11, atol=1e-11, max_step=1e-3).y[:, -1]
    assert y[0] == pytest.approx(m.distance, abs=2e-3 * m.distance)
    assert abs(y[1]) < 0.02 * math.sqrt(2 * 10 * m.distance)
    x, v = res.state(res.t_f)
    assert x[0] == pytest.approx(m.distance) and abs(v[0]) < 1e-12


def test_reversal_path_is_two_rest_to_rest_legs():
    """Exercise 8: 0 -> 10 m, stop, back to 5 m; |f| <= 20 N, m = 2 kg."""
    for mu in (0.0, 0.2):
        m = SlidingMass(mass=2.0, force_limits=(-20.0, 20.0), mu=mu)
        res = solve(m, m.waypoint_path([0.0, 10.0, 5.0], 300))
        assert res.success, res.message
        T1, _ = bang_bang_closed_form(2.0, -20.0, 20.0, 10.0, mu)
        T2, _ = bang_bang_closed_form(2.0, -20.0, 20.0, 5.0, mu)
        assert res.t_f == pytest.approx(T1 + T2, rel=1e-4)
        rest = res.path.rest[0]
        assert res.t[rest] == pytest.approx(T1, rel=1e-4)
        assert len(res.switches) == 2


def test_spring_too_strong_is_infeasible_not_nan():
    m = SlidingMass(force_limits=(-10.0, 10.0), stiffness=5.0)  # k l = 50 N > 10 N
    res = solve(m)
    assert not res.success
    assert res.t_f == math.inf
    assert "start speed 0 is too slow" in res.message
    with pytest.raises(RuntimeError, match="no motion"):
        res.control(0.1)


def test_bad_solver_input():
    with pytest.raises(ValueError, match="stencil='central'"):
        solve(SlidingMass(), stencil="central")
    with pytest.raises(ValueError, match="2 coordinates per node"):
        solve(SlidingMass(), np.zeros((5, 2)) + np.arange(5)[:, None])
    with pytest.raises(ValueError, match="segments=1 is too few"):
        solve(SlidingMass(), segments=1)


def test_pure_python_fallback_matches_the_compiled_kernel():
    """FTSOLVER_DISABLE_JIT=1 runs the same kernels' source without numba."""
    import json
    import os
    import subprocess
    import sys

    code = ("import json; from ftsolver import SlidingMass, solve; "
            "from ftsolver import _jit as K; "
            "r = solve(SlidingMass(mu=0.3, damping=0.2), segments=40); "
            "print(json.dumps([K.HAVE_NUMBA, r.t_f]))")
    env = dict(os.environ, FTSOLVER_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    have_numba, t_py = json.loads(out.stdout)
    assert have_numba is False
    assert t_py == pytest.approx(solve(SlidingMass(mu=0.3, damping=0.2), segments=40).t_f, rel=1e-12)


def test_a_mass_beyond_double_precision_is_refused_by_name():
    """A mass of 1.6e308 kg (a fuzzer's draw): M q' overflows, the speed scale is 0; a
    ValueError that says so, not a ZeroDivisionError from the passes."""
    import pytest

    from ftsolver import SlidingMass, solve

    with pytest.raises(ValueError, match="leave double precision"):
        solve(SlidingMass(mass=1.5865058047830049e308), segments=24)
