"""Paths whose given geometry has knots (a spline through waypoints): the solver puts a node
at every break, so that the certificate's smooth force model holds on every segment."""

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
    exceeded by more than 1e-6 of its range; without, the certificate's 5 points miss what
    happens at the knot (the control: the failure this guards against is real)."""
    arm = TwoLinkArm()
    missed = certified = 0
    for cs in _splines(12, seed=2027):
        s = np.linspace(0.0, 1.0, 401)
        geo = lambda t, cs=cs: (cs(t), cs(t, 1), cs(t, 2))  # noqa: E731
        blind = solve(arm, Path(cs(s), s, geometry=geo))
        r = solve(arm, Path.from_spline(cs, 400))
        assert r.success == blind.success
        if not r.success:
            continue
        v = r.verify(65)
        assert v.passed and v.max_violation <= 1e-6, v
        assert np.min(np.abs(r.s[:, None] - np.array([1 / 3, 2 / 3])), axis=0).max() < 1e-15  # nodes at the knots
        np.testing.assert_array_equal(r.s[r.node_index], s)  # the given nodes kept
        assert r.t_f == pytest.approx(blind.t_f, rel=2e-4)
        certified += 1
        missed += not blind.verify(65).passed
    assert certified >= 8 and missed >= 3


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
