"""Joint velocity and acceleration limits, and a tool-speed limit, as bounds beside the
actuators' forces.

Along a path ``q(s)`` with path speed ``sd`` (``x = sd^2``) and acceleration ``sdd``, each of
these is of the form the solver's passes take for a force, ``a sdd + b x + c`` between two
bounds:

===================  ============  ==============  =====  ======================
bound                ``a``         ``b``           ``c``  bounds
===================  ============  ==============  =====  ======================
joint velocity k     0             ``q_k'^2``      0      ``(-v_k^2, v_k^2)``
joint acceleration   ``q_k'``      ``q_k''``       0      ``(lo_k, hi_k)``
tool speed           0             ``|J q'|^2``    0      ``(-v^2, v^2)``
===================  ============  ==============  =====  ======================

(``qd_k = q_k' sd``, so ``qd_k^2 <= v_k^2`` is ``q_k'^2 x <= v_k^2``; ``qdd = q' sdd + q'' x``;
the tool's velocity is ``J(q) q' sd``.)  So they are exact in the same passes, and the
certificate plays them as it plays the forces: :class:`Limited` is the system whose "forces"
are the actuators' followed by one row per limited joint velocity (its square), joint
acceleration and the tool's speed (squared), computed from the motion itself.
"""

from __future__ import annotations

import numpy as np

from .checks import floats
from .systems import MechanicalSystem

__all__ = ["Limited", "limited"]


def _per_joint(name, value, n, hint):
    """(n,) positive bounds, inf where a joint has none; None if none at all."""
    if value is None:
        return None
    bad = ValueError(f"{name}={value!r}: one bound > 0 per joint ({n}), or one for all (inf: none for that "
                     f"joint), {hint}.")
    if isinstance(value, (str, bytes, dict, set)):
        raise bad
    raw = np.asarray(value, dtype=object)
    if any(isinstance(x, (str, bytes, bool, np.bool_, dict, set)) or x is None for x in raw.ravel()):
        raise bad
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise bad from None
    v = np.broadcast_to(v, (n,)).copy() if v.ndim == 0 else v
    if v.shape != (n,) or np.any(np.isnan(v)) or np.any(v <= 0):
        raise bad
    if np.any(v < 1e-100):
        raise ValueError(f"{name}={value!r}: a bound below 1e-100 (its square leaves double precision); express "
                         "the problem in units in which the bounds lie within about 1e-100 to 1e100.")
    v = np.where(v > 1e100, np.inf, v)  # (no motion reaches it; its square would overflow)
    return None if np.all(np.isinf(v)) else v


class Limited(MechanicalSystem):
    """``system`` with joint velocity, joint acceleration and tool-speed bounds as further rows
    beside its actuators' forces (module docstring).  :func:`ftsolver.solve` builds it from
    its ``velocity_limits``, ``acceleration_limits`` and ``tool_speed`` arguments.

    :param system: the system whose actuators' forces are bounded.
    :param velocity: ``|qd_k| <= velocity[k]`` (inf: no bound on joint k).
    :param acceleration: ``|qdd_k| <= acceleration[k]``.
    :param tool: ``(speed_fn, v_max)``: ``speed_fn(q, qs)`` the tool's velocity per unit
        path speed, shape (P, 3), for ``|tool velocity| <= v_max``.
    """

    def __init__(self, system: MechanicalSystem, velocity=None, acceleration=None, tool=None):
        self.base = system
        self.n_dof = system.n_dof
        n = system.n_dof
        self._vel = np.nonzero(np.isfinite(velocity))[0] if velocity is not None else np.zeros(0, np.int64)
        self._vmax = velocity[self._vel] if velocity is not None else np.zeros(0)
        self._acc = np.nonzero(np.isfinite(acceleration))[0] if acceleration is not None else np.zeros(0, np.int64)
        self._amax = acceleration[self._acc] if acceleration is not None else np.zeros(0)
        self._tool = tool
        rows = [np.asarray(system.limits, float)]
        names = [f"force {k}" for k in range(n)]
        rows.append(np.stack([-self._vmax**2, self._vmax**2], -1).reshape(-1, 2))
        names += [f"velocity {k}" for k in self._vel]
        rows.append(np.stack([-self._amax, self._amax], -1).reshape(-1, 2))
        names += [f"acceleration {k}" for k in self._acc]
        if tool is not None:
            rows.append(np.array([[-tool[1] ** 2, tool[1] ** 2]]))
            names.append("tool speed")
        self._limits = np.concatenate(rows)
        self.row_names = tuple(names)
        self.n_forces = n
        self.name = getattr(system, "name", type(system).__name__)

    @property
    def limits(self) -> np.ndarray:
        return self._limits.copy()

    def row_kinds(self) -> np.ndarray:
        """Per row: 0 force, 1 joint velocity, 2 joint acceleration, 3 tool speed."""
        return np.concatenate([np.zeros(self.n_forces, np.int64), np.full(self._vel.size, 1),
                               np.full(self._acc.size, 2), np.full(int(self._tool is not None), 3)])

    # the model is the base system's
    def mass_matrix(self, q):
        return self.base.mass_matrix(q)

    def bias_forces(self, q, qd):
        return self.base.bias_forces(q, qd)

    def coulomb(self, q):
        return self.base.coulomb(q)

    def forward_dynamics(self, q, qd, f):
        return self.base.forward_dynamics(q, qd, f)

    def default_path(self, segments: int, grid: str = "graded"):
        return self.base.default_path(segments, grid)

    def actuator_forces(self, q, qd, qdd) -> np.ndarray:
        """The base system's inverse dynamics: its actuators' forces alone."""
        return self.base.inverse_dynamics(q, qd, qdd)

    def _kinematic_rows(self, q, v, acc):
        """The rows after the forces for velocities ``v`` and accelerations ``acc``."""
        out = [v[..., self._vel] ** 2, acc[..., self._acc]]
        if self._tool is not None:
            w = np.asarray(self._tool[0](q.reshape(-1, self.n_dof), v.reshape(-1, self.n_dof)), float)
            out.append(np.sum(w * w, -1).reshape(q.shape[:-1] + (1,)))
        return out

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        q, qd, qdd = (np.asarray(a, float) for a in (q, qd, qdd))
        f = np.asarray(self.base.inverse_dynamics(q, qd, qdd), float)
        q, qd, qdd = np.broadcast_arrays(q, qd, qdd)
        return np.concatenate([f, *self._kinematic_rows(q, qd, qdd)], -1)

    def path_terms(self, q, qs, qss):
        from .solver import _point_terms  # the base system's terms, with the checks of its model

        a, b, e, c = _point_terms(self.base, q, qs, qss)
        P = q.shape[0]
        kin_b = self._kinematic_rows(q, qs, qss)  # b: q'^2, q'' and |J q'|^2 ...
        kin_a = [np.zeros((P, self._vel.size)), qs[:, self._acc]]  # a: 0, q' and 0
        if self._tool is not None:
            kin_a.append(np.zeros((P, 1)))
        zero = np.zeros((P, self._limits.shape[0] - self.n_forces))
        return (np.concatenate([a, *kin_a], -1), np.concatenate([b, *kin_b], -1),
                np.concatenate([e, zero], -1), np.concatenate([c, zero], -1))


def limited(system, velocity_limits="system", acceleration_limits=None, tool_speed=None) -> MechanicalSystem:
    """``system`` itself, or a :class:`Limited` with the bounds given (see :func:`ftsolver.solve`)."""
    if isinstance(system, Limited):
        raise ValueError("the system already carries its velocity and acceleration limits; pass the base system.")
    n = system.n_dof
    if isinstance(velocity_limits, str):
        if velocity_limits != "system":
            raise ValueError(f"velocity_limits={velocity_limits!r}: 'system' (the system's own, e.g. a URDF's), "
                             "None, or one bound per joint.")
        velocity_limits = getattr(system, "velocity_limits", None)
    vel = _per_joint("velocity_limits", velocity_limits, n, "in joint units per second")
    acc = _per_joint("acceleration_limits", acceleration_limits, n, "in joint units per second squared")
    tool = None
    if tool_speed is not None:
        if not (isinstance(tool_speed, tuple) and len(tool_speed) == 2):
            raise ValueError(f"tool_speed={tool_speed!r}: (frame name, largest speed in m/s).")
        frame, v = tool_speed
        v = float(floats("tool_speed", v, (), "the tool's largest speed in m/s"))
        if not (np.isfinite(v) and 1e-100 <= v <= 1e100):
            raise ValueError(f"tool_speed={tool_speed!r}: the speed must be a number from 1e-100 to 1e100 m/s.")
        speed_fn = getattr(system, "point_velocity_fn", None)
        if speed_fn is None:
            raise ValueError(f"tool_speed: {type(system).__name__} has no frames; a tool-speed limit needs a robot "
                             "from a URDF (ftsolver.from_urdf).")
        tool = (speed_fn(frame), v)
    if vel is None and acc is None and tool is None:
        return system
    return Limited(system, vel, acc, tool)
