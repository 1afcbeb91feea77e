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
            s = np.atleast_1d(np.asarray(s, float))
            xy = a + (b - a) * s[:, None]
            q = arm.inverse_kinematics(xy, elbow)
            if order == 0:
                out = q
            else:
                J = arm.jacobian(q)
                qs = np.linalg.solve(J, np.broadcast_to(b - a, xy.shape)[..., None])[..., 0]
                if order == 1:
                    out = qs
                else:
                    th, ph = q[:, 0], q[:, 1]
                    w1, w12 = qs[:, 0], qs[:, 0] + qs[:, 1]
                    l1, l2 = arm.l1, arm.l2
                    c1, s1 = np.cos(th), np.sin(th)
                    c12, s12 = np.cos(th + ph), np.sin(th + ph)
                    Jd = np.stack([
                        np.stack([-l1 * c1 * w1 - l2 * c12 * w12, -l2 * c12 * w12], -1),
                        np.stack([-l1 * s1 * w1 - l2 * s12 * w12, -l2 * s12 * w12], -1),
                    ], -2)
                    rhs = -np.einsum("nij,nj->ni", Jd, qs)
                    out = np.linalg.solve(J, rhs[..., None])[..., 0]
            return out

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
