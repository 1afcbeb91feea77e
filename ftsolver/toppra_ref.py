"""An independent reference: the same problems solved by toppra (TOPP-RA).

toppra is a test/benchmark dependency only (``pip install ftgym[bench]``); this module
imports it lazily.  The path handed to toppra is the exact inverse-kinematics curve with
analytic first and second derivatives, so toppra sees the same path and the same limits
as :func:`ftsolver.solve` without sharing any of its discretization.
"""

from __future__ import annotations

import math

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


def geometry_path(path, n_dof: int, s_range=(0.0, 1.0)):
    """toppra geometric path from a geometry callable ``s -> (q, q', q'')`` (e.g. a
    :class:`~ftsolver.systems.Path`'s exact geometry)."""
    toppra = _import_toppra()

    class GeometryPath(toppra.interpolator.AbstractGeometricPath):
        def __call__(self, s, order=0):
            s = np.asarray(s, float)
            out = path(np.atleast_1d(s))[order]
            return out[0] if s.ndim == 0 else out

        @property
        def dof(self):
            return n_dof

        @property
        def path_interval(self):
            return np.array(s_range, float)

    return GeometryPath()


def fast_torque_constraint(system, scheme: str = "interpolation"):
    """toppra's fastest configuration for actuator bounds: a ``LinearConstraint`` whose
    parameters ``a = M q'``, ``b = M q'' + C(q, q') q'``, ``c = g(q)`` are computed for all
    gridpoints at once in numpy (no per-gridpoint Python callback), bounds shared by all
    gridpoints (``identical``).  Systems without velocity-linear forces only (the 2R arm,
    the polar RP, the articulated arm)."""
    _import_toppra()
    from toppra.constraint import DiscretizationType
    from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate

    lim = np.asarray(system.limits, float)
    n = lim.shape[0]

    class FastTorque(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.identical = True
            self.discretization_type = (DiscretizationType.Interpolation if scheme == "interpolation"
                                        else DiscretizationType.Collocation)
            self.F = np.vstack([np.eye(n), -np.eye(n)])
            self.g = np.concatenate([lim[:, 1], -lim[:, 0]])

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            q, qs, qss = path(gridpoints), path(gridpoints, 1), path(gridpoints, 2)
            M = np.asarray(system.mass_matrix(q), float)
            c = np.asarray(system.bias_forces(q, np.zeros_like(q)), float)
            a = np.einsum("nij,nj->ni", M, qs)
            b = np.einsum("nij,nj->ni", M, qss) + np.asarray(system.bias_forces(q, qs), float) - c
            c = c + np.asarray(system.coulomb(q), float) * np.sign(qs)
            if self.discretization_type == DiscretizationType.Collocation:
                return a, b, c, self.F, self.g, None, None
            return canlinear_colloc_to_interpolate(a, b, c, self.F, self.g, None, None, gridpoints,
                                                   identical=True)

    return FastTorque()


def kinematic_constraints(velocity_limits=None, acceleration_limits=None, scheme: str = "interpolation"):
    """toppra's own joint velocity and acceleration constraints for ``|qd_k| <= v_k`` and
    ``|qdd_k| <= a_k`` (each (n,) or None; inf: none for that joint)."""
    _import_toppra()
    import toppra.constraint as constraint

    out = []
    if velocity_limits is not None:
        v = np.asarray(velocity_limits, float)
        v = np.where(np.isfinite(v), v, 1e12)  # (toppra wants finite bounds: one no motion reaches)
        out.append(constraint.JointVelocityConstraint(np.stack([-v, v], -1)))
    if acceleration_limits is not None:
        a = np.asarray(acceleration_limits, float)
        a = np.where(np.isfinite(a), a, 1e12)
        disc = (constraint.DiscretizationType.Interpolation if scheme == "interpolation"
                else constraint.DiscretizationType.Collocation)
        out.append(constraint.JointAccelerationConstraint(np.stack([-a, a], -1), disc))
    return out


def toppra_fast_time(system, tpath, gridpoints: int, scheme: str = "interpolation",
                     s_range=(0.0, 1.0), sd_start: float = 0.0, sd_end: float = 0.0,
                     velocity_limits=None, acceleration_limits=None) -> float:
    """Minimum time of toppra's fastest configuration (:func:`fast_torque_constraint`,
    seidel), with ``gridpoints`` points, from path speed ``sd_start`` to ``sd_end``, with
    toppra's joint velocity and acceleration constraints where given
    (:func:`kinematic_constraints`); inf if toppra fails (an infeasible start speed among
    others)."""
    _import_toppra()
    import toppra.algorithm as algo

    ss = np.linspace(s_range[0], s_range[1], gridpoints)
    cons = [fast_torque_constraint(system, scheme), *kinematic_constraints(velocity_limits, acceleration_limits, scheme)]
    inst = algo.TOPPRA(cons, tpath, gridpoints=ss, solver_wrapper="seidel")
    try:
        inst.compute_parameterization(float(sd_start), float(sd_end))
    except Exception:  # toppra raises on some infeasible boundary conditions
        return float("inf")
    sd = inst.problem_data.sd_vec
    if sd is None or not np.all(np.isfinite(sd)):
        return float("inf")
    return float(np.sum(2.0 * np.diff(ss) / (sd[:-1] + sd[1:])))


def converged_time(system, tpath, gridpoints=(1000, 2000), s_range=(0.0, 1.0), sd_start: float = 0.0,
                   sd_end: float = 0.0, velocity_limits=None, acceleration_limits=None) -> float:
    """toppra's time extrapolated to zero spacing: its interpolation scheme is first order,
    so ``2 t(2N) - t(N)`` (Richardson)."""
    t1, t2 = (toppra_fast_time(system, tpath, g, "interpolation", s_range, sd_start, sd_end, velocity_limits,
                               acceleration_limits) for g in gridpoints)
    return 2.0 * t2 - t1 if math.isfinite(t1) and math.isfinite(t2) else float("inf")


def toppra_time(system, path, gridpoints: int, scheme: str = "interpolation") -> float:
    """Minimum time that toppra finds with ``gridpoints`` points (N+1), in seconds.

    The time is that of toppra's own discrete solution (constant path acceleration per
    stage): ``sum 2 ds / (sd_i + sd_{i+1})``.  Returns ``inf`` if toppra fails.
    """
    _import_toppra()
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
    inst.compute_parameterization(0.0, 0.0)
    sd = inst.problem_data.sd_vec
    if sd is None or not np.all(np.isfinite(sd)):
        return float("inf")
    return float(np.sum(2.0 * np.diff(ss) / (sd[:-1] + sd[1:])))
