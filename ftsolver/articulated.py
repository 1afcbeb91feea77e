"""Exercise 14's articulated (RRR) arm, derived by hand, and any robot from a URDF.

Geometry (our reading of the missing Figure 5.22, the standard articulated arm): joint 1
about the vertical Z axis at the base; the shoulder joint 2 at height ``d1`` about a
horizontal axis; the elbow joint 3 parallel to it; ``d2 = 0``.  ``q2`` is the elevation of
link 2 above the horizontal plane, ``q3`` the angle of link 3 relative to link 2.  Links 2
and 3 are thin uniform bars (``m l^2 / 12`` about their centres, none about their own
axis); link 1 is a thin vertical bar on the Z axis (it turns about its own axis: no
inertia, no dynamics).  Gravity along -Z.

With ``c2 = cos q2``, ``c23 = cos(q2 + q3)`` (and ``s``), the Lagrangian of the two bars gives

    M11 = (m2 l2^2 / 3) c2^2 + m3 (l2 c2 + l3 c23 / 2)^2 + (m3 l3^2 / 12) c23^2,  M12 = M13 = 0
    M22 = m2 l2^2 / 3 + m3 (l2^2 + l3^2 / 3 + l2 l3 c3),  M23 = m3 (l3^2 / 3 + l2 l3 c3 / 2),
    M33 = m3 l3^2 / 3
    Q1 = M11 q1'' + q1' (dM11/dq2 q2' + dM11/dq3 q3')
    Q2 = M22 q2'' + M23 q3'' - dM11/dq2 q1'^2 / 2 - h (2 q2' q3' + q3'^2) + g (m2 l2 c2 / 2 + m3 (l2 c2 + l3 c23 / 2))
    Q3 = M23 q2'' + M33 q3'' - dM11/dq3 q1'^2 / 2 + h q2'^2 + g m3 l3 c23 / 2,   h = m3 l2 l3 s3 / 2

The same arm ships as ``ftsolver/data/articulated_arm.urdf``; :func:`from_urdf` reads it (or
any URDF) through Pinocchio's RNEA and CRBA, and the tests check that the two agree.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from .rigid_body import tree_dynamics
from .checks import floats
from .systems import (MechanicalSystem, Path, TwoLinkArm, _check_arm, _check_grid, _check_limits, _check_segments,
                      _min_sin, joint_graded_s)

__all__ = ["ArticulatedArm", "from_urdf", "URDF_PATH", "PinocchioSystem"]

URDF_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "articulated_arm.urdf")


@dataclass(frozen=True)
class ArticulatedArm(MechanicalSystem):
    """Exercise 14's RRR arm (module docstring); the defaults are the exercise's data.

    :param d1: shoulder height [m].  :param l2, l3: link lengths [m].
    :param m1, m2, m3: link masses [kg] (``m1`` has no effect: link 1 turns about its axis).
    :param torque_limits: ((low, high),) * 3 [N m]; default |Q1| <= 180, |Q2| <= 100, |Q3| <= 50.
    :param g: gravitational acceleration [m/s^2] along -Z.
    """

    d1: float = 1.0
    l2: float = 1.0
    l3: float = 1.0
    m1: float = 25.0
    m2: float = 12.0
    m3: float = 8.0
    torque_limits: tuple = ((-180.0, 180.0), (-100.0, 100.0), (-50.0, 50.0))
    g: float = 9.81
    n_dof: int = field(default=3, init=False, repr=False)

    def __post_init__(self):
        _check_arm(self, ("d1", "l2", "l3", "m1", "m2", "m3"))

    @property
    def limits(self) -> np.ndarray:
        return np.array(self.torque_limits, float)

    def _m11(self, q2, q3):
        m2, m3, l2, l3 = self.m2, self.m3, self.l2, self.l3
        c2, s2 = np.cos(q2), np.sin(q2)
        c23, s23 = np.cos(q2 + q3), np.sin(q2 + q3)
        rho = l2 * c2 + 0.5 * l3 * c23
        M11 = (m2 * l2**2 / 3) * c2**2 + m3 * rho**2 + (m3 * l3**2 / 12) * c23**2
        dM2 = -(2 * m2 * l2**2 / 3) * c2 * s2 + 2 * m3 * rho * (-l2 * s2 - 0.5 * l3 * s23) \
            - (m3 * l3**2 / 6) * c23 * s23
        dM3 = 2 * m3 * rho * (-0.5 * l3 * s23) - (m3 * l3**2 / 6) * c23 * s23
        return M11, dM2, dM3

    def mass_matrix(self, q):
        q = np.asarray(q, float)
        M11, _, _ = self._m11(q[..., 1], q[..., 2])
        m3, l2, l3 = self.m3, self.l2, self.l3
        c3 = np.cos(q[..., 2])
        M22 = self.m2 * l2**2 / 3 + m3 * (l2**2 + l3**2 / 3 + l2 * l3 * c3)
        M23 = m3 * (l3**2 / 3 + 0.5 * l2 * l3 * c3)
        M33 = m3 * l3**2 / 3 + 0 * c3
        z = 0 * c3
        return np.stack([np.stack([M11, z, z], -1), np.stack([z, M22, M23], -1),
                         np.stack([z, M23, M33], -1)], -2)

    def bias_forces(self, q, qd):
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        q2, q3 = q[..., 1], q[..., 2]
        w1, w2, w3 = qd[..., 0], qd[..., 1], qd[..., 2]
        _, dM2, dM3 = self._m11(q2, q3)
        m2, m3, l2, l3, g = self.m2, self.m3, self.l2, self.l3, self.g
        h = 0.5 * m3 * l2 * l3 * np.sin(q3)
        c2, c23 = np.cos(q2), np.cos(q2 + q3)
        Q1 = w1 * (dM2 * w2 + dM3 * w3)
        Q2 = -0.5 * dM2 * w1**2 - h * (2 * w2 * w3 + w3**2) + g * (0.5 * m2 * l2 * c2 + m3 * (l2 * c2 + 0.5 * l3 * c23))
        Q3 = -0.5 * dM3 * w1**2 + h * w2**2 + g * 0.5 * m3 * l3 * c23
        return np.stack([Q1, Q2, Q3], -1)

    # ---- kinematics
    def forward_kinematics(self, q) -> np.ndarray:
        """Tip (X, Y, Z), shape (..., 3)."""
        q = np.asarray(q, float)
        rho = self.l2 * np.cos(q[..., 1]) + self.l3 * np.cos(q[..., 1] + q[..., 2])
        z = self.d1 + self.l2 * np.sin(q[..., 1]) + self.l3 * np.sin(q[..., 1] + q[..., 2])
        return np.stack([rho * np.cos(q[..., 0]), rho * np.sin(q[..., 0]), z], -1)

    def _planar(self):
        return TwoLinkArm(l1=self.l2, l2=self.l3)

    def line(self, p1, p2, elbow: str = "up", segments: int = 200, min_sin: float = 1e-3,
             grid: str = "graded") -> Path:
        """Straight line from ``p1`` to ``p2`` (each (X, Y, Z)), with its exact geometry;
        ``grid="graded"`` spaces the nodes denser where the joints move fast
        (:func:`~ftsolver.systems.joint_graded_s`), ``"uniform"`` equally along the line.
        ``elbow="up"``: the elbow above the line from the shoulder to the tip.  The line must
        stay off the Z axis (where q1 is undefined) and inside the reach
        ``|l2 - l3| < distance from the shoulder < l2 + l3``."""
        a = floats("p1", p1, (3,), "a point (X, Y, Z)")
        b = floats("p2", p2, (3,), "a point (X, Y, Z)")
        min_sin = _min_sin("min_sin", min_sin)
        if np.allclose(a, b):
            raise ValueError("p1 and p2 coincide: a zero-length path.")
        segments = _check_segments(segments)
        s = np.linspace(0.0, 1.0, segments + 1)
        geo = _ArticulatedLine(self, a, b, elbow)
        rho = np.hypot(*(a[:2] + (b - a)[:2] * s[:, None]).T)
        if rho.min() < 1e-3 * (self.l2 + self.l3):
            raise ValueError("the line passes over the base axis (X = Y = 0), where joint 1 is undefined.")
        # the reach, in the arm's own terms: the distance from the shoulder (0, 0, d1)
        for name, p in (("p1", a), ("p2", b)):
            r = math.hypot(math.hypot(p[0], p[1]), p[2] - self.d1)
            if not abs(self.l2 - self.l3) < r < self.l2 + self.l3:
                raise ValueError(f"{name}={tuple(float(c) for c in p)} is {r:.4g} m from the shoulder (0, 0, "
                                 f"{self.d1:g}); the arm reaches from {abs(self.l2 - self.l3):g} to "
                                 f"{self.l2 + self.l3:g} m: move it inside.")
        _check_grid(grid)
        q = geo.nodes(s, min_sin)
        geo.s, geo.q = s, q
        if grid == "graded":
            s_g = joint_graded_s(s, *geo(s)[1:])
            if s_g is not s:  # the same line's nodes at the graded parameters
                q = geo.nodes(s_g, min_sin)
                geo.s, geo.q, s = s_g, q, s_g
        return Path.from_nodes(q, s, cartesian=self.forward_kinematics(q), geometry=geo)

    def default_path(self, segments: int, grid: str = "graded") -> Path:
        """Exercise 14's line P1 = (1.1, 0.8, 0.5) -> P2 = (-1, 1, 0.35), elbow up
        (``grid="uniform"``: equally spaced nodes)."""
        return self.line((1.1, 0.8, 0.5), (-1.0, 1.0, 0.35), "up", segments, grid=grid)


class _ArticulatedLine:
    """Exact joint geometry of a straight line for the RRR arm: q1 as for the polar line in
    the horizontal plane, (q2, q3) as the planar 2R (l2, l3) reaching (rho, Z - d1)."""

    smooth_between_breaks = True

    def __init__(self, arm, a, b, elbow):
        self.arm, self.a, self.d, self.elbow = arm, a, b - a, elbow
        self.s = self.q = None

    def _parts(self, s):
        X = self.a + self.d * s[:, None]
        dxy = self.d[:2]
        rho = np.hypot(X[:, 0], X[:, 1])
        q1 = np.arctan2(X[:, 1], X[:, 0])
        rs = (X[:, :2] @ dxy) / rho
        q1s = (X[:, 0] * dxy[1] - X[:, 1] * dxy[0]) / rho**2
        q1ss = -2 * rs * q1s / rho
        rss = rho * q1s**2
        plane = np.stack([rho, X[:, 2] - self.arm.d1], -1)
        dplane = np.stack([rs, np.full_like(rs, self.d[2])], -1)
        ddplane = np.stack([rss, np.zeros_like(rss)], -1)
        return q1, q1s, q1ss, plane, dplane, ddplane

    def nodes(self, s, min_sin):
        q1, _, _, plane, _, _ = self._parts(s)
        p = self.arm._planar()
        q23 = p.inverse_kinematics(plane, self.elbow)
        sp = np.abs(np.sin(q23[:, 1]))
        if np.any(sp < min_sin):
            i = int(np.argmin(sp))
            raise ValueError(f"the line passes through a singular pose at s={s[i]:.4g} (arm stretched out "
                             "or folded): keep it inside the reach.")
        return np.stack([np.unwrap(q1), q23[:, 0], q23[:, 1]], -1)

    def __call__(self, s):
        s = np.asarray(s, float)
        q1, q1s, q1ss, plane, dplane, ddplane = self._parts(s)
        near = None if self.q is None else np.stack([np.interp(s, self.s, self.q[:, 1]),
                                                     np.interp(s, self.s, self.q[:, 2])], -1)
        q23, q23s, q23ss = self.arm._planar().cartesian_geometry(plane, dplane, ddplane, self.elbow, near)
        if self.q is not None:
            q1 = q1 + 2 * np.pi * np.round((np.interp(s, self.s, self.q[:, 0]) - q1) / (2 * np.pi))
        return (np.concatenate([q1[:, None], q23], -1), np.concatenate([q1s[:, None], q23s], -1),
                np.concatenate([q1ss[:, None], q23ss], -1))


# --------------------------------------------------------------------------- URDF
class PinocchioSystem(MechanicalSystem):
    """A fully actuated robot from Pinocchio: ``M`` by CRBA, ``h(q, qd)`` by RNEA with zero
    acceleration (gravity included).  Joints of one degree of freedom: revolute, prismatic and
    continuous (an unbounded revolute joint, which Pinocchio holds as ``(cos q, sin q)``: ``q``
    here is its angle, mapped by ``pinocchio.integrate`` from the neutral pose).  Fixed joints
    are merged into their links by Pinocchio.

    :param model: a ``pinocchio.Model``.
    :param force_limits: (low, high) per joint; default ``(-effort, effort)`` from the model.
    :param velocity_limits: ``"model"`` (default): the model's ``velocityLimit`` (a URDF's
        ``velocity`` attributes), a joint whose value is 0, not finite or above 1e100 unbounded
        (several URDF files write 0 for "not given", Pinocchio the largest double); None:
        none; or one bound per joint.
        :func:`ftsolver.solve` applies them unless told otherwise (its ``velocity_limits``).
    """

    def __init__(self, model, force_limits=None, name: str = "urdf", velocity_limits="model"):
        import pinocchio as pin

        multi = [(model.names[j], model.joints[j].shortname()) for j in range(1, model.njoints)
                 if model.joints[j].nv != 1]
        if multi:
            raise ValueError(f"joints {multi} have more than one degree of freedom (free, planar or "
                             "spherical joints); give the robot joints of one degree of freedom each "
                             "(revolute, prismatic or continuous).")
        self._pin = pin
        self.model = model
        self.data = model.createData()
        # continuous joints (nq 2, nv 1) take their angle through integrate from the neutral pose
        self._neutral = pin.neutral(model) if model.nq != model.nv else None
        self.n_dof = int(model.nv)
        self.name = name
        if force_limits is None:
            eff = np.asarray(model.effortLimit, float)
            if not np.all(np.isfinite(eff)) or np.any(eff <= 0):
                raise ValueError(f"the URDF's effort limits {eff.tolist()} are not all positive and finite: "
                                 "pass force_limits=((low, high), ...).")
            force_limits = np.stack([-eff, eff], -1)
        self._limits = _check_limits("force_limits", force_limits)
        if self._limits.shape[0] != self.n_dof:
            raise ValueError(f"force_limits has {self._limits.shape[0]} pairs for {self.n_dof} joints.")
        # the compiled dynamics (ftsolver.rigid_body), where every joint is of a kind it knows and
        # every joint moves a body with mass or inertia (else the mass matrix is singular and
        # the solver's probing of the model says so)
        tree = tree_dynamics(model)
        self._tree = tree if tree is not None and _every_joint_loaded(model) else None
        if isinstance(velocity_limits, str) and velocity_limits == "model":
            v = np.asarray(model.velocityLimit, float)
            # 0 is how several URDF files say "not given", the largest double how Pinocchio does
            v = np.where(np.isfinite(v) & (v > 0) & (v < 1e100), v, np.inf)
            velocity_limits = None if np.all(np.isinf(v)) else v
        elif velocity_limits is not None:
            from .limits import _per_joint

            velocity_limits = _per_joint("velocity_limits", velocity_limits, self.n_dof, "in joint units per second")
        #: joint velocity bounds (inf: none), or None; :func:`ftsolver.solve` applies them by default
        self.velocity_limits = velocity_limits

    @property
    def limits(self) -> np.ndarray:
        return self._limits.copy()

    @property
    def tree(self):
        """The compiled dynamics (:class:`ftsolver.rigid_body.TreeDynamics`) the solver uses for
        this robot, or None where Pinocchio's per-state calls are used instead (a joint kind the
        compiled passes do not take, or a joint that moves no mass)."""
        return self._tree

    def mass_matrix(self, q):
        q = np.asarray(q, float)
        flat = q.reshape(-1, self.n_dof)
        out = np.empty((flat.shape[0], self.n_dof, self.n_dof))
        crba, model, data, config = self._pin.crba, self.model, self.data, self.configuration
        for i, qi in enumerate(flat):
            out[i] = crba(model, data, config(qi))
        # CRBA fills the upper triangle: mirrored once for all points (np.triu on each point's
        # matrix cost 12 of the 13.7 us a point took, 2000 points of the 3-joint arm)
        lo = np.tril_indices(self.n_dof, -1)
        out[:, lo[0], lo[1]] = out[:, lo[1], lo[0]]
        return out.reshape(q.shape + (self.n_dof,))

    def bias_forces(self, q, qd):
        q = np.asarray(q, float)
        qd = np.broadcast_to(np.asarray(qd, float), q.shape)
        if self._tree is not None:
            return self._tree.inverse_dynamics(q, qd, np.zeros(q.shape))
        fq, fv = q.reshape(-1, self.n_dof), qd.reshape(-1, self.n_dof)
        z = np.zeros(self.n_dof)
        out = np.array([self._pin.rnea(self.model, self.data, self.configuration(a), b, z) for a, b in zip(fq, fv)])
        return out.reshape(q.shape)

    def inverse_dynamics(self, q, qd, qdd):
        if self._tree is None:
            return super().inverse_dynamics(q, qd, qdd)
        return self._tree.inverse_dynamics(q, qd, qdd)

    def path_terms(self, q, qs, qss):
        """The path's dynamics terms in one compiled call (:mod:`ftsolver.rigid_body`, held equal to
        Pinocchio's RNEA and CRBA by the tests), or None where it does not apply."""
        if self._tree is None:
            return None
        a, b, c = self._tree.path_terms(q, qs, qss)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(np.isfinite(c))):
            return None  # the probing of the model names the point
        return a, b, np.zeros(a.shape), c

    def point_velocity_fn(self, frame: str):
        """``fn(q, qd)``: the velocity of ``frame``'s origin at the rows of ``q, qd`` (each
        (P, n)), shape (P, 3) (in the frame of its joint; its length is the speed)."""
        model = self.model
        if not isinstance(frame, str) or not model.existFrame(frame):
            names = [f.name for f in model.frames][:40]
            raise ValueError(f"tool_speed: no frame named {frame!r} in the robot; its frames include {names}.")
        fr = model.frames[model.getFrameId(frame)]
        joint = int(fr.parentJoint)
        if joint == 0:
            raise ValueError(f"tool_speed: frame {frame!r} is fixed to the robot's base: it does not move.")
        point = np.array(fr.placement.translation, float)
        if self._tree is not None:
            tree = self._tree
            return lambda q, qd: tree.point_velocity(q, qd, joint - 1, point)
        pin, data = self._pin, self.data

        def speed(q, qd):  # Pinocchio's per-state calls: the joint's velocity, moved to the point
            out = np.empty((q.shape[0], 3))
            for r, (a, b) in enumerate(zip(q, qd)):
                pin.forwardKinematics(model, data, self.configuration(a), b)
                v = data.v[joint]
                out[r] = v.linear + np.cross(v.angular, point)
            return out

        return speed

    def configuration(self, q):
        """Pinocchio's configuration of the joint coordinates ``q`` (one per degree of freedom)."""
        if self._neutral is None:
            return q
        return self._pin.integrate(self.model, self._neutral, q)

    def default_path(self, segments: int, grid: str = "graded") -> Path:
        raise NotImplementedError


def _every_joint_loaded(model) -> bool:
    """Whether every joint's subtree has a body with mass or rotational inertia."""
    loaded = np.array([model.inertias[j].mass > 0 or np.abs(model.inertias[j].inertia).max() > 0
                       for j in range(model.njoints)])
    for j in range(model.njoints - 1, 0, -1):
        loaded[model.parents[j]] |= loaded[j]
    return bool(loaded[1:].all())


#: the largest URDF read (a robot's description is kB; its meshes are separate files)
URDF_MAX_BYTES = 16 * 2**20


def check_urdf(text: str, where: str = "URDF", repair_inertia: bool = False) -> str:
    """What Pinocchio's URDF parser would drop with a line on stderr, refused here with the
    link's name: every ``<inertial>``'s mass finite and >= 0 (a massless frame may say 0) and
    its inertia finite and positive semi-definite, to rounding (an eigenvalue above
    ``-(1e-9 max|I| + 1e-15)``); no document type or entity declarations (a URDF needs none;
    they are how XML bombs and unexpanded values get in).  Returns the text to build from:
    ``text`` itself, or with ``repair_inertia`` every indefinite inertia replaced by its
    nearest positive semi-definite matrix (its negative eigenvalues set to 0), with a warning
    naming the links (real files carry a few: Tiago's antenna links, 1e-6 kg)."""
    import xml.etree.ElementTree as ET

    head = text[:4096].upper()
    if "<!DOCTYPE" in head or "<!ENTITY" in text.upper():
        raise ValueError(f"{where}: a document type or entity declaration: a URDF has none, and they are "
                         "refused (XML entity expansion); write the values out.")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ValueError(f"{where} is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise ValueError(f"{where}: its root element is <{root.tag}>, a URDF's is <robot>.")

    def number(el, attr, link, what):
        raw = el.get(attr)
        try:
            v = float(raw)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: link {link!r}: {what} {attr}={raw!r} is not a number.") from None
        if not math.isfinite(v):
            raise ValueError(f"{where}: link {link!r}: {what} {attr}={raw!r} is not finite.")
        return v

    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    repaired = []
    for link in root.iter("link"):
        name = link.get("name", "?")
        for inertial in link.findall("inertial"):
            mass_el = inertial.find("mass")
            if mass_el is None:
                raise ValueError(f"{where}: link {name!r}: <inertial> without <mass value=...>.")
            m = number(mass_el, "value", name, "mass")
            if m < 0:
                raise ValueError(f"{where}: link {name!r}: mass {m:g} is negative.")
            inertia = inertial.find("inertia")
            if inertia is None:
                continue
            c = {k: number(inertia, k, name, "inertia") if inertia.get(k) is not None else 0.0 for k in keys}
            inertia_matrix = np.array([[c["ixx"], c["ixy"], c["ixz"]], [c["ixy"], c["iyy"], c["iyz"]],
                                       [c["ixz"], c["iyz"], c["izz"]]])
            eig, vec = np.linalg.eigh(inertia_matrix)
            if eig[0] >= -(1e-9 * float(np.abs(inertia_matrix).max()) + 1e-15):
                continue
            if not repair_inertia:
                raise ValueError(f"{where}: link {name!r}: its inertia has a negative eigenvalue ({eig[0]:.3g}): "
                                 "not a physical body; pass repair_inertia=True to load it with the nearest "
                                 "positive semi-definite inertia.")
            fixed = (vec * np.maximum(eig, 0.0)) @ vec.T
            for k, (i, j) in zip(keys, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
                inertia.set(k, repr(float(fixed[i, j])))
            repaired.append(f"{name} ({eig[0]:.3g})")
    if not repaired:
        return text
    import warnings

    warnings.warn(f"{where}: indefinite inertias replaced by the nearest positive semi-definite ones: "
                  f"{', '.join(repaired)}", stacklevel=3)
    return ET.tostring(root, encoding="unicode")


def from_urdf(path: str = URDF_PATH, force_limits=None, joints=None, lock=None,
              repair_inertia: bool = False, velocity_limits="urdf") -> PinocchioSystem:
    """A :class:`PinocchioSystem` from a URDF file (Pinocchio, ``pip install pin``): its
    RNEA as the inverse dynamics, the limits from the URDF's ``effort`` by default.  The
    default file is Exercise 14's arm.

    :param joints: the names of the joints that move (the arm's), in the URDF's order; the
        others are locked (a gripper's fingers, a mimic joint, a mobile base's wheels).
        Default: every joint but the mimic joints (``<mimic>``: their position follows another
        joint's, which is not modelled), which are locked with a warning; a mimic joint named
        here is refused.
    :param lock: ``{name: position}`` of locked joints (default: their neutral position,
        0 for revolute and prismatic joints); their bodies' masses still load the arm.
    :param repair_inertia: load a link whose inertia is not positive semi-definite with the
        nearest one that is, with a warning, instead of refusing the file (:func:`check_urdf`).
    :param velocity_limits: ``"urdf"`` (default): the joints' ``velocity`` attributes (0:
        none for that joint), which :func:`ftsolver.solve` then applies; None: none; or one
        bound per joint (:class:`PinocchioSystem`).

    The file is read once, bounded (a regular file of at most :data:`URDF_MAX_BYTES`),
    checked by :func:`check_urdf`, and the same text handed to Pinocchio."""
    try:
        import pinocchio as pin
    except ImportError as exc:  # pragma: no cover
        raise ImportError("from_urdf needs Pinocchio: pip install pin") from exc
    from .io import read_bytes

    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path={path!r}: the URDF file's path, a string.")
    if not os.path.exists(path):
        raise ValueError(f"no URDF at {path!r}")
    # a link to a URDF is followed (the user named it), but what it points at must be a regular file
    data = read_bytes(os.path.realpath(path), URDF_MAX_BYTES, what="URDF")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"URDF {path} is not UTF-8 text ({exc.reason} at byte {exc.start}).") from None
    if not isinstance(repair_inertia, bool):
        raise ValueError(f"repair_inertia={repair_inertia!r}: True or False.")
    text = check_urdf(text, f"URDF {path}", repair_inertia)
    try:
        model = pin.buildModelFromXML(text)
    except (RuntimeError, ValueError) as exc:
        raise ValueError(f"URDF {path}: Pinocchio cannot build it: {str(exc).strip()[:300]}") from None
    if model.nv == 0:
        raise ValueError(f"URDF {path}: the robot has no movable joint (only fixed ones): nothing to move.")
    mimic = _mimic_joints(text)
    if mimic:
        named = [j for j in (joints or []) if j in mimic] if not isinstance(joints, str) else []
        if named:
            j = named[0]
            raise ValueError(f"URDF {path}: joint {j!r} mimics {mimic[j]!r} (its position follows that joint's): it has "
                             "no actuator of its own to bound; leave it out of joints= (it is then locked, at lock= or "
                             "its neutral position).")
        if joints is None:
            import warnings

            names = [model.names[j] for j in range(1, model.njoints)]
            joints = [n for n in names if n not in mimic and n not in (lock or {})]
            warnings.warn(f"URDF {path}: the mimic joints {sorted(mimic)} are locked (at lock= or their neutral "
                          "position): their coupling to the joints they follow is not modelled; pass joints=[...] "
                          "to choose the joints that move.", stacklevel=2)
    model = _select_joints(pin, model, joints, lock, f"URDF {path}")
    if isinstance(velocity_limits, str):
        if velocity_limits != "urdf":
            raise ValueError(f"velocity_limits={velocity_limits!r}: 'urdf' (the file's), None, or one bound per joint.")
        velocity_limits = "model"
    return PinocchioSystem(model, force_limits, name=os.path.basename(path), velocity_limits=velocity_limits)


def _mimic_joints(text: str) -> dict:
    """``{joint: joint it mimics}`` of a URDF's ``<mimic>`` elements (the text is checked)."""
    import xml.etree.ElementTree as ET

    out = {}
    for joint in ET.fromstring(text).iter("joint"):
        m = joint.find("mimic")
        if m is not None and joint.get("name"):
            out[joint.get("name")] = m.get("joint", "?")
    return out


def _select_joints(pin, model, joints, lock, where: str):
    """``model`` with every joint but ``joints`` locked at ``lock`` (or neutral)."""
    names = [model.names[j] for j in range(1, model.njoints)]
    if joints is None and not lock:
        return model
    if joints is None:
        joints = [n for n in names if n not in (lock or {})]
    if isinstance(joints, str) or not all(isinstance(j, str) for j in joints):
        raise ValueError(f"joints={joints!r}: a list of joint names, from {names}.")
    unknown = [j for j in list(joints) + list(lock or {}) if j not in names]
    if unknown:
        raise ValueError(f"{where}: no joint named {unknown}; its joints are {names}.")
    if not joints:
        raise ValueError("joints=[]: name at least one joint that moves.")
    if not isinstance(lock or {}, dict) or set(lock or {}) & set(joints):
        raise ValueError(f"lock={lock!r}: {{name: position}} of joints not among joints={list(joints)}.")
    q_ref = pin.neutral(model)
    for name, value in (lock or {}).items():
        j = model.getJointId(name)
        if model.joints[j].nq != 1:
            raise ValueError(f"lock[{name!r}]: a joint of {model.joints[j].nq} coordinates; only joints of one "
                             "coordinate take a position here (the others lock at their neutral position).")
        q_ref[model.joints[j].idx_q] = float(floats(f"lock[{name!r}]", value, (), "a joint position"))
    locked = [model.getJointId(n) for n in names if n not in joints]
    return pin.buildReducedModel(model, locked, q_ref) if locked else model
