"""An independent reference: the same problems solved by toppra (TOPP-RA).

toppra is a test/benchmark dependency only (``pip install ftgym[bench]``); this module
imports it lazily.  The path handed to toppra is the exact inverse-kinematics curve with
analytic first and second derivatives, so toppra sees the same path and the same limits
as :func:`ftsolver.solve` without sharing any of its discretization.
"""

from __future__ import annotations

import numpy as np

from .systems import TwoLinkArm


def _import_toppra():
    try:
        import toppra  # noqa: F401
    except ImportError as exc:  # pragma: no cover
        raise ImportError("toppra is needed for the reference: pip install 'ftgym[bench]'") from exc
    import toppra

    return toppra


def arm_line_path(arm: TwoLinkArm, start, end, elbow: str = "up"):
    """toppra geometric path of the straight line ``start -> end`` in joint space."""
    toppra = _import_toppra()
    a = np.asarray(start, float)
    b = np.asarray(end, float)

    class LinePath(toppra.interpolator.AbstractGeometricPath):
        def __call__(self, s, order=0):
            return arm.line_geometry(a, b, s, elbow)[order]

        @property
        def dof(self):
            return 2

        @property
        def path_interval(self):
            return np.array([0.0, 1.0])

    return LinePath()


def toppra_time(system, path, gridpoints: int, scheme: str = "interpolation") -> float:
    """Minimum time that toppra finds with ``gridpoints`` points (N+1), in seconds.

    The time is that of toppra's own discrete solution (constant path acceleration per
    stage): ``sum 2 ds / (sd_i + sd_{i+1})``.  Returns ``inf`` if toppra fails.
    """
    toppra = _import_toppra()
    import toppra.constraint as constraint
    import toppra.algorithm as algo

    lim = np.asarray(system.limits, float)
    disc = {
        "interpolation": constraint.DiscretizationType.Interpolation,
        "collocation": constraint.DiscretizationType.Collocation,
    }[scheme]

    def inv_dyn(q, qd, qdd):
        return system.inverse_dynamics(q, qd, qdd)

    cons = constraint.JointTorqueConstraint(inv_dyn, lim, np.zeros(system.n_dof), disc)
    ss = np.linspace(0.0, 1.0, gridpoints)
    inst = algo.TOPPRA([cons], path, gridpoints=ss, solver_wrapper="seidel")
    data = inst.compute_parameterization(0.0, 0.0, return_data=True)
    sd = inst.problem_data.sd_vec
    if sd is None or not np.all(np.isfinite(sd)):
        return float("inf")
    return float(np.sum(2.0 * np.diff(ss) / (sd[:-1] + sd[1:])))
