"""Compiled recursive Newton-Euler dynamics of a tree of one-degree-of-freedom joints, read
from a ``pinocchio.Model``, evaluated for many states in one call.

Pinocchio's own ``rnea`` and ``crba`` take one state per call; from Python each call costs
1-2 us on top of the arithmetic, and a solve needs the dynamics at some 1600 points of the
path, three times.  :class:`TreeDynamics` holds the model as arrays (each joint's placement in
its parent, its axis, its body's inertia) and evaluates, in one compiled loop over the
points, the inverse dynamics ``M(q) qdd + C(q, qd) qd + g(q)``, the path's three dynamics
terms ``(M q', M q'' + C(q, q') q', g)``, the forward dynamics and a point's velocity
(Featherstone's RNEA, body frames, gravity as an acceleration of the base).  It is an
implementation of its own, not Pinocchio's, held equal to Pinocchio's ``rnea``, ``crba`` and
``aba`` by the tests (real arms' URDF files, and random trees with every supported joint
kind).  The compiled building blocks (:func:`placements`, :func:`newton_euler`,
:func:`newton_euler_at_rest`, :func:`articulated_body`) are public for compiled callers of
their own: ``ftgym/RobotPath-v0``'s step.

Supported joints: revolute (about x, y, z or any axis), continuous (unbounded revolute, its
angle the coordinate), prismatic (along x, y, z or any axis).  :func:`tree_dynamics` returns
None for a model with any other joint (helical, mimic, ...), and the caller keeps
Pinocchio's per-state calls.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

REVOLUTE, PRISMATIC = 0, 1

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _joint_kind(joint):
    """``(kind, axis)`` of a Pinocchio joint model, or None for a kind not supported here."""
    name = joint.shortname()
    for prefix, kind in (("JointModelR", REVOLUTE), ("JointModelRUB", REVOLUTE), ("JointModelP", PRISMATIC)):
        tail = name[len(prefix):]
        if name.startswith(prefix) and tail in _AXES:
            return kind, np.array(_AXES[tail])
    if name in ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned",
                "JointModelPrismaticUnaligned"):
        axis = getattr(joint.extract(), "axis", None)
        if axis is None:
            return None
        axis = np.asarray(axis, float)
        # an axis of another length than 1 (a URDF's never is: the parser normalizes it) is left
        # to Pinocchio, whose RNEA and CRBA then disagree with each other
        if not abs(float(np.linalg.norm(axis)) - 1.0) <= 1e-12:
            return None
        return (PRISMATIC if "Prismatic" in name else REVOLUTE), axis
    return None


class TreeDynamics:
    """The model's joints and bodies as arrays, and batched dynamics over them.

    :param model: a ``pinocchio.Model`` whose joints all have one degree of freedom, of the
        kinds in the module docstring (build through :func:`tree_dynamics`, which checks).
    """

    def __init__(self, model, kinds):
        nj = model.njoints - 1
        self.n = int(model.nv)
        self.parent = np.array([model.parents[j] - 1 for j in range(1, nj + 1)], np.int64)
        self.vidx = np.array([model.joints[j].idx_v for j in range(1, nj + 1)], np.int64)
        self.kind = np.array([k for k, _ in kinds], np.int64)
        self.axis = np.ascontiguousarray([a for _, a in kinds], float)
        self.rot = np.ascontiguousarray([model.jointPlacements[j].rotation for j in range(1, nj + 1)], float)
        self.trans = np.ascontiguousarray([model.jointPlacements[j].translation for j in range(1, nj + 1)], float)
        self.mass = np.array([model.inertias[j].mass for j in range(1, nj + 1)], float)
        self.com = np.ascontiguousarray([model.inertias[j].lever for j in range(1, nj + 1)], float)
        self.inertia = np.ascontiguousarray([model.inertias[j].inertia for j in range(1, nj + 1)], float)
        self.gravity = np.ascontiguousarray(model.gravity.linear, float)
        self.armature = np.ascontiguousarray(model.armature, float)

    def _arrays(self):
        return (self.parent, self.vidx, self.kind, self.axis, self.rot, self.trans, self.mass, self.com,
                self.inertia, self.gravity, self.armature)

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """``M(q) qdd + C(q, qd) qd + g(q)`` at the rows of ``q, qd, qdd`` (each (..., n))."""
        q, qd, qdd = (np.asarray(a, float) for a in (q, qd, qdd))
        shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
        q, qd, qdd = (np.ascontiguousarray(np.broadcast_to(a, shape).reshape(-1, self.n)) for a in (q, qd, qdd))
        out = np.empty(q.shape)
        _inverse_dynamics_kernel(q, qd, qdd, *self._arrays(), out)
        return out.reshape(shape)

    def path_terms(self, q, qs, qss):
        """``(M q', M q'' + C(q, q') q', g(q))`` at the rows of ``q, q', q''`` (each (P, n))."""
        q, qs, qss = (np.ascontiguousarray(a, float) for a in (q, qs, qss))
        a, b, c = np.empty(q.shape), np.empty(q.shape), np.empty(q.shape)
        _path_terms_kernel(q, qs, qss, *self._arrays(), a, b, c)
        return a, b, c


    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """The accelerations ``M(q)^-1 (tau - C(q, qd) qd - g(q))`` at the rows of ``q, qd, tau``
        (each (..., n)), by the articulated-body algorithm (:func:`articulated_body`)."""
        q, qd, tau = (np.asarray(a, float) for a in (q, qd, tau))
        shape = np.broadcast_shapes(q.shape, qd.shape, tau.shape)
        q, qd, tau = (np.ascontiguousarray(np.broadcast_to(a, shape).reshape(-1, self.n)) for a in (q, qd, tau))
        out = np.empty(q.shape)
        _aba_kernel(q, qd, tau, *self._arrays(), out)
        return out.reshape(shape)

    def point_velocity(self, q, qd, body: int, point) -> np.ndarray:
        """The velocity of ``point`` (fixed in the frame of Pinocchio's joint ``body + 1``) at
        the rows of ``q, qd`` (each (P, n)), in that frame: shape (P, 3)."""
        q, qd = (np.ascontiguousarray(a, float) for a in (q, qd))
        out = np.empty((q.shape[0], 3))
        _point_velocity_kernel(q, qd, int(body), np.ascontiguousarray(point, float), self.parent, self.vidx,
                               self.kind, self.axis, self.rot, self.trans, out)
        return out


def tree_dynamics(model):
    """A :class:`TreeDynamics` of ``model``, or None if a joint is of a kind not supported."""
    kinds = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        k = _joint_kind(joint) if joint.nv == 1 else None
        if k is None:
            return None
        kinds.append(k)
    return TreeDynamics(model, kinds)


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _rt(R, x, y, z):
    """``R^T (x, y, z)``: a vector of the parent's frame in the body's."""
    return (R[0, 0] * x + R[1, 0] * y + R[2, 0] * z, R[0, 1] * x + R[1, 1] * y + R[2, 1] * z,
            R[0, 2] * x + R[1, 2] * y + R[2, 2] * z)


@njit(cache=True)
def _r(R, x, y, z):
    """``R (x, y, z)``: a vector of the body's frame in the parent's."""
    return (R[0, 0] * x + R[0, 1] * y + R[0, 2] * z, R[1, 0] * x + R[1, 1] * y + R[1, 2] * z,
            R[2, 0] * x + R[2, 1] * y + R[2, 2] * z)


@njit(cache=True)
def _inertia_times(m, hx, hy, hz, I, vx, vy, vz, wx, wy, wz):
    """The spatial inertia of a body (mass ``m`` at ``h``, rotational inertia ``I`` about it)
    times the motion ``(v, w)`` at the body's origin: ``(p, L)`` with ``p = m (v + w x h)`` and
    ``L = I w + h x p`` (linear part first)."""
    cx, cy, cz = _cross(wx, wy, wz, hx, hy, hz)
    px, py, pz = m * (vx + cx), m * (vy + cy), m * (vz + cz)
    cx, cy, cz = _cross(hx, hy, hz, px, py, pz)
    return (px, py, pz, I[0, 0] * wx + I[0, 1] * wy + I[0, 2] * wz + cx, I[1, 0] * wx + I[1, 1] * wy + I[1, 2] * wz + cy,
            I[2, 0] * wx + I[2, 1] * wy + I[2, 2] * wz + cz)


@njit(cache=True)
def placements(qp, kind, axis, rot, trans, R, t):
    """Each body's rotation ``R[k]`` and translation ``t[k]`` in its parent's frame at the
    coordinates ``qp`` (one per joint, in the joints' order)."""
    for k in range(kind.shape[0]):
        x = qp[k]
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        if kind[k] == 0:  # R = Rp Rodrigues(axis, x)
            c, s = np.cos(x), np.sin(x)
            v = 1.0 - c
            J00, J01, J02 = c + ux * ux * v, ux * uy * v - uz * s, ux * uz * v + uy * s
            J10, J11, J12 = uy * ux * v + uz * s, c + uy * uy * v, uy * uz * v - ux * s
            J20, J21, J22 = uz * ux * v - uy * s, uz * uy * v + ux * s, c + uz * uz * v
            for i in range(3):
                r0, r1, r2 = rot[k, i, 0], rot[k, i, 1], rot[k, i, 2]
                R[k, i, 0] = r0 * J00 + r1 * J10 + r2 * J20
                R[k, i, 1] = r0 * J01 + r1 * J11 + r2 * J21
                R[k, i, 2] = r0 * J02 + r1 * J12 + r2 * J22
                t[k, i] = trans[k, i]
        else:  # R = Rp, t = tp + Rp axis x
            for i in range(3):
                R[k, i, 0] = rot[k, i, 0]
                R[k, i, 1] = rot[k, i, 1]
                R[k, i, 2] = rot[k, i, 2]
                t[k, i] = trans[k, i] + x * (rot[k, i, 0] * ux + rot[k, i, 1] * uy + rot[k, i, 2] * uz)


@njit(cache=True)
def newton_euler(R, t, parent, kind, axis, mass, com, inertia, qdp, qddp, a0, vel, acc, frc, tau):
    """One Newton-Euler pass at the placements ``R, t``: joint rates ``qdp`` (None-like: all
    zero when ``vel`` is False), accelerations ``qddp``, base acceleration ``a0`` (minus
    gravity, or zero); the joint forces into ``tau`` (one per joint, the joints' order).
    ``acc``, ``frc``: work arrays (nj, 6) (linear part first); ``vel`` too, or unused."""
    nj = kind.shape[0]
    for k in range(nj):
        p = parent[k]
        if p < 0:
            wx, wy, wz, vx, vy, vz = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            ax, ay, az = a0[0], a0[1], a0[2]
            alx, aly, alz = 0.0, 0.0, 0.0
        else:
            wx, wy, wz = vel[p, 3], vel[p, 4], vel[p, 5]
            vx, vy, vz = vel[p, 0], vel[p, 1], vel[p, 2]
            ax, ay, az = acc[p, 0], acc[p, 1], acc[p, 2]
            alx, aly, alz = acc[p, 3], acc[p, 4], acc[p, 5]
        tx, ty, tz = t[k, 0], t[k, 1], t[k, 2]
        # the parent's motion at this body's origin, then in this body's frame (R transposed)
        cx, cy, cz = _cross(wx, wy, wz, tx, ty, tz)
        vx, vy, vz = vx + cx, vy + cy, vz + cz
        cx, cy, cz = _cross(alx, aly, alz, tx, ty, tz)
        ax, ay, az = ax + cx, ay + cy, az + cz
        Rk = R[k]
        bw0, bw1, bw2 = _rt(Rk, wx, wy, wz)
        bv0, bv1, bv2 = _rt(Rk, vx, vy, vz)
        ba0, ba1, ba2 = _rt(Rk, ax, ay, az)
        bl0, bl1, bl2 = _rt(Rk, alx, aly, alz)
        ux, uy, uz = axis[k, 0], axis[k, 1], axis[k, 2]
        qd, qdd = qdp[k], qddp[k]
        if kind[k] == 0:  # revolute: S = (0, u); a += S qdd + v x (S qd)
            sx, sy, sz = ux * qd, uy * qd, uz * qd
            c1x, c1y, c1z = _cross(bv0, bv1, bv2, sx, sy, sz)
            c2x, c2y, c2z = _cross(bw0, bw1, bw2, sx, sy, sz)
            ba0, ba1, ba2 = ba0 + c1x, ba1 + c1y, ba2 + c1z
            bl0, bl1, bl2 = bl0 + c2x + ux * qdd, bl1 + c2y + uy * qdd, bl2 + c2z + uz * qdd
            bw0, bw1, bw2 = bw0 + sx, bw1 + sy, bw2 + sz
        else:  # prismatic: S = (u, 0)
            sx, sy, sz = ux * qd, uy * qd, uz * qd
            c1x, c1y, c1z = _cross(bw0, bw1, bw2, sx, sy, sz)
            ba0, ba1, ba2 = ba0 + c1x + ux * qdd, ba1 + c1y + uy * qdd, ba2 + c1z + uz * qdd
            bv0, bv1, bv2 = bv0 + sx, bv1 + sy, bv2 + sz
        vel[k, 0], vel[k, 1], vel[k, 2], vel[k, 3], vel[k, 4], vel[k, 5] = bv0, bv1, bv2, bw0, bw1, bw2
        acc[k, 0], acc[k, 1], acc[k, 2], acc[k, 3], acc[k, 4], acc[k, 5] = ba0, ba1, ba2, bl0, bl1, bl2
        # f = I a + v x* (I v), the inertia at the body's centre of mass com with mass m
        m = mass[k]
        hx, hy, hz = com[k, 0], com[k, 1], com[k, 2]
        I = inertia[k]
        # linear momentum m (v + w x c) and angular momentum Ic w + c x p about the origin
        px, py, pz, Lx, Ly, Lz = _inertia_times(m, hx, hy, hz, I, bv0, bv1, bv2, bw0, bw1, bw2)
        # the same of the acceleration
        fx, fy, fz, nx, ny, nz = _inertia_times(m, hx, hy, hz, I, ba0, ba1, ba2, bl0, bl1, bl2)
        # + v x* (p, L) = (w x p, w x L + v x p)
        cx, cy, cz = _cross(bw0, bw1, bw2, px, py, pz)
        fx, fy, fz = fx + cx, fy + cy, fz + cz
        cx, cy, cz = _cross(bw0, bw1, bw2, Lx, Ly, Lz)
        dx, dy, dz = _cross(bv0, bv1, bv2, px, py, pz)
        nx, ny, nz = nx + cx + dx, ny + cy + dy, nz + cz + dz
        frc[k, 0], frc[k, 1], frc[k, 2], frc[k, 3], frc[k, 4], frc[k, 5] = fx, fy, fz, nx, ny, nz
    _backward(R, t, parent, kind, axis, frc, tau)


@njit(cache=True)
def _backward(R, t, parent, kind, axis, frc, tau):
    """The backward pass: each body's force ``frc[k]`` projected on its joint's axis into
    ``tau[k]`` and added, in its parent's frame, to the parent's."""
    for k in range(kind.shape[0] - 1, -1, -1):
        fx, fy, fz, nx, ny, nz = frc[k, 0], frc[k, 1], frc[k, 2], frc[k, 3], frc[k, 4], frc[k, 5]
        if kind[k] == 0:
            tau[k] = axis[k, 0] * nx + axis[k, 1] * ny + axis[k, 2] * nz
        else:
            tau[k] = axis[k, 0] * fx + axis[k, 1] * fy + axis[k, 2] * fz
        p = parent[k]
        if p >= 0:  # the force in the parent's frame, about its origin
            Rk = R[k]
            gx, gy, gz = _r(Rk, fx, fy, fz)
            mx, my, mz = _r(Rk, nx, ny, nz)
            cx, cy, cz = _cross(t[k, 0], t[k, 1], t[k, 2], gx, gy, gz)
            frc[p, 0] += gx
            frc[p, 1] += gy
            frc[p, 2] += gz
            frc[p, 3] += mx + cx
            frc[p, 4] += my + cy
            frc[p, 5] += mz + cz


@njit(cache=True)
def _inverse_dynamics_kernel(q, qd, qdd, parent, vidx, kind, axis, rot, trans, mass, com, inertia, gravity,
                             armature, out):
    nj = kind.shape[0]
    R, t = np.empty((nj, 3, 3)), np.empty((nj, 3))
    vel, acc, frc = np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    qp, qdp, qddp, tau = np.empty(nj), np.empty(nj), np.empty(nj), np.empty(nj)
    a0 = -gravity
    for r in range(q.shape[0]):
        for k in range(nj):
            qp[k], qdp[k], qddp[k] = q[r, vidx[k]], qd[r, vidx[k]], qdd[r, vidx[k]]
        placements(qp, kind, axis, rot, trans, R, t)
        newton_euler(R, t, parent, kind, axis, mass, com, inertia, qdp, qddp, a0, vel, acc, frc, tau)
        for k in range(nj):
            out[r, vidx[k]] = tau[k] + armature[vidx[k]] * qddp[k]


@njit(cache=True)
def newton_euler_at_rest(R, t, parent, kind, axis, mass, com, inertia, qddp, a0, acc, frc, tau):
    """:func:`newton_euler` with every joint rate zero (no velocity products): ``M qdd`` plus the
    forces of the base acceleration ``a0``."""
    nj = kind.shape[0]
    for k in range(nj):
        p = parent[k]
        if p < 0:
            ax, ay, az = a0[0], a0[1], a0[2]
            alx, aly, alz = 0.0, 0.0, 0.0
        else:
            ax, ay, az = acc[p, 0], acc[p, 1], acc[p, 2]
            alx, aly, alz = acc[p, 3], acc[p, 4], acc[p, 5]
        cx, cy, cz = _cross(alx, aly, alz, t[k, 0], t[k, 1], t[k, 2])
        ax, ay, az = ax + cx, ay + cy, az + cz
        Rk = R[k]
        ba0, ba1, ba2 = _rt(Rk, ax, ay, az)
        bl0, bl1, bl2 = _rt(Rk, alx, aly, alz)
        qdd = qddp[k]
        if kind[k] == 0:
            bl0, bl1, bl2 = bl0 + axis[k, 0] * qdd, bl1 + axis[k, 1] * qdd, bl2 + axis[k, 2] * qdd
        else:
            ba0, ba1, ba2 = ba0 + axis[k, 0] * qdd, ba1 + axis[k, 1] * qdd, ba2 + axis[k, 2] * qdd
        acc[k, 0], acc[k, 1], acc[k, 2], acc[k, 3], acc[k, 4], acc[k, 5] = ba0, ba1, ba2, bl0, bl1, bl2
        m = mass[k]
        hx, hy, hz = com[k, 0], com[k, 1], com[k, 2]
        I = inertia[k]
        f = _inertia_times(m, hx, hy, hz, I, ba0, ba1, ba2, bl0, bl1, bl2)
        frc[k, 0], frc[k, 1], frc[k, 2], frc[k, 3], frc[k, 4], frc[k, 5] = f
    _backward(R, t, parent, kind, axis, frc, tau)


@njit(cache=True)
def _path_terms_kernel(q, qs, qss, parent, vidx, kind, axis, rot, trans, mass, com, inertia, gravity, armature,
                       a, b, c):
    nj = kind.shape[0]
    n = q.shape[1]
    R, t = np.empty((nj, 3, 3)), np.empty((nj, 3))
    vel, acc, frc = np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    qp, qsp, qssp, zero, tau = np.empty(nj), np.empty(nj), np.empty(nj), np.zeros(nj), np.empty(nj)
    a0 = -gravity
    z3 = np.zeros(3)
    for r in range(q.shape[0]):
        if r > 0:  # a point equal to the one before (a segment's end is the next one's start)
            same = True
            for k in range(n):
                if q[r, k] != q[r - 1, k] or qs[r, k] != qs[r - 1, k] or qss[r, k] != qss[r - 1, k]:
                    same = False
                    break
            if same:
                for k in range(n):
                    a[r, k], b[r, k], c[r, k] = a[r - 1, k], b[r - 1, k], c[r - 1, k]
                continue
        for k in range(nj):
            qp[k], qsp[k], qssp[k] = q[r, vidx[k]], qs[r, vidx[k]], qss[r, vidx[k]]
        placements(qp, kind, axis, rot, trans, R, t)
        newton_euler_at_rest(R, t, parent, kind, axis, mass, com, inertia, zero, a0, acc, frc, tau)
        for k in range(nj):
            c[r, vidx[k]] = tau[k]
        newton_euler_at_rest(R, t, parent, kind, axis, mass, com, inertia, qsp, z3, acc, frc, tau)
        for k in range(nj):
            a[r, vidx[k]] = tau[k] + armature[vidx[k]] * qsp[k]
        newton_euler(R, t, parent, kind, axis, mass, com, inertia, qsp, qssp, z3, vel, acc, frc, tau)
        for k in range(nj):
            b[r, vidx[k]] = tau[k] + armature[vidx[k]] * qssp[k]


@njit(cache=True)
def _point_velocity_kernel(q, qd, body, point, parent, vidx, kind, axis, rot, trans, out):
    """The velocity of ``point`` (fixed in the frame of joint ``body``) at the rows of ``q, qd``,
    in that frame (its length is the speed): the forward pass of :func:`newton_euler` alone."""
    nj = kind.shape[0]
    R, t = np.empty((nj, 3, 3)), np.empty((nj, 3))
    vel = np.empty((nj, 6))
    qp = np.empty(nj)
    for r in range(q.shape[0]):
        for k in range(nj):
            qp[k] = q[r, vidx[k]]
        placements(qp, kind, axis, rot, trans, R, t)
        for k in range(body + 1):
            p = parent[k]
            if p < 0:
                wx, wy, wz, vx, vy, vz = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            else:
                wx, wy, wz = vel[p, 3], vel[p, 4], vel[p, 5]
                vx, vy, vz = vel[p, 0], vel[p, 1], vel[p, 2]
            cx, cy, cz = _cross(wx, wy, wz, t[k, 0], t[k, 1], t[k, 2])
            vx, vy, vz = vx + cx, vy + cy, vz + cz
            Rk = R[k]
            bw0, bw1, bw2 = _rt(Rk, wx, wy, wz)
            bv0, bv1, bv2 = _rt(Rk, vx, vy, vz)
            qdk = qd[r, vidx[k]]
            if kind[k] == 0:
                bw0, bw1, bw2 = bw0 + axis[k, 0] * qdk, bw1 + axis[k, 1] * qdk, bw2 + axis[k, 2] * qdk
            else:
                bv0, bv1, bv2 = bv0 + axis[k, 0] * qdk, bv1 + axis[k, 1] * qdk, bv2 + axis[k, 2] * qdk
            vel[k, 0], vel[k, 1], vel[k, 2], vel[k, 3], vel[k, 4], vel[k, 5] = bv0, bv1, bv2, bw0, bw1, bw2
        cx, cy, cz = _cross(vel[body, 3], vel[body, 4], vel[body, 5], point[0], point[1], point[2])
        out[r, 0] = vel[body, 0] + cx
        out[r, 1] = vel[body, 1] + cy
        out[r, 2] = vel[body, 2] + cz


@njit(cache=True)
def _motion_transform(R, t, X):
    """``X`` (6, 6): motion vectors (linear part first) from the parent's frame to the body's,
    the body at rotation ``R`` and origin ``t`` in the parent's: ``v_b = R^T (v + w x t)``,
    ``w_b = R^T w``."""
    for i in range(6):
        for j in range(6):
            X[i, j] = 0.0
    for i in range(3):
        for j in range(3):
            X[i, j] = R[j, i]
            X[3 + i, 3 + j] = R[j, i]
    # -R^T [t]x in the upper right block: column j of [t]x is t x e_j
    tx = ((0.0, -t[2], t[1]), (t[2], 0.0, -t[0]), (-t[1], t[0], 0.0))
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += R[k, i] * tx[k][j]
            X[i, 3 + j] = -s


@njit(cache=True)
def _body_inertia(m, c, Ic, I):
    """The spatial inertia (6, 6) at the body's origin (linear part first) of mass ``m`` at
    ``c`` with rotational inertia ``Ic`` about ``c``: ``[[m E, -m [c]x], [m [c]x, Ic - m [c]x [c]x]]``."""
    cx = ((0.0, -c[2], c[1]), (c[2], 0.0, -c[0]), (-c[1], c[0], 0.0))
    for i in range(3):
        for j in range(3):
            I[i, j] = m if i == j else 0.0
            I[i, 3 + j] = -m * cx[i][j]
            I[3 + i, j] = m * cx[i][j]
            s = 0.0
            for k in range(3):
                s += cx[i][k] * cx[k][j]
            I[3 + i, 3 + j] = Ic[i, j] - m * s


@njit(cache=True)
def _crm(v, m, out):
    """``out = v x m`` (motion cross product, linear part first)."""
    out[0] = v[4] * m[2] - v[5] * m[1] + v[1] * m[5] - v[2] * m[4]
    out[1] = v[5] * m[0] - v[3] * m[2] + v[2] * m[3] - v[0] * m[5]
    out[2] = v[3] * m[1] - v[4] * m[0] + v[0] * m[4] - v[1] * m[3]
    out[3] = v[4] * m[5] - v[5] * m[4]
    out[4] = v[5] * m[3] - v[3] * m[5]
    out[5] = v[3] * m[4] - v[4] * m[3]


@njit(cache=True)
def _crf(v, f, out):
    """``out = v x* f`` (force cross product, linear part first)."""
    out[0] = v[4] * f[2] - v[5] * f[1]
    out[1] = v[5] * f[0] - v[3] * f[2]
    out[2] = v[3] * f[1] - v[4] * f[0]
    out[3] = v[4] * f[5] - v[5] * f[4] + v[1] * f[2] - v[2] * f[1]
    out[4] = v[5] * f[3] - v[3] * f[5] + v[2] * f[0] - v[0] * f[2]
    out[5] = v[3] * f[4] - v[4] * f[3] + v[0] * f[1] - v[1] * f[0]


@njit(cache=True)
def articulated_body(R, t, parent, kind, axis, mass, com, inertia, armature, qd, tau, a0, X, IA, pA, v, c, U, D, u,
                     acc, tmp6, tmp66, out):
    """Featherstone's articulated-body algorithm at the placements ``R, t`` (joint order):
    ``qdd`` of the forces ``tau`` at the rates ``qd`` into ``out``, the base accelerating at
    ``a0`` (minus gravity).  The other arguments are work space: ``X``, ``IA`` (nj, 6, 6),
    ``pA``, ``v``, ``c``, ``U``, ``acc`` (nj, 6), ``D``, ``u`` (nj,), ``tmp6`` (6,), ``tmp66``
    (6, 6).  O(nj) where the Newton-Euler columns of the mass matrix are O(nj^2).

    One compiled kernel, not split: the algorithm's three sweeps (outward velocities,
    inward articulated inertias, outward accelerations) share their work space, and each
    sweep is a loop over the joints marked by a comment."""
    nj = kind.shape[0]
    S = np.zeros(6)
    for k in range(nj):  # velocities, velocity-product accelerations, the bodies' inertias and bias forces
        _motion_transform(R[k], t[k], X[k])
        p = parent[k]
        for i in range(6):
            s = 0.0
            if p >= 0:
                for j in range(6):
                    s += X[k, i, j] * v[p, j]
            v[k, i] = s
        off = 3 if kind[k] == 0 else 0
        for i in range(6):
            S[i] = 0.0
        for i in range(3):
            S[off + i] = axis[k, i]
        for i in range(6):
            v[k, i] += S[i] * qd[k]
            tmp6[i] = S[i] * qd[k]
        _crm(v[k], tmp6, c[k])
        _body_inertia(mass[k], com[k], inertia[k], IA[k])
        for i in range(6):
            s = 0.0
            for j in range(6):
                s += IA[k, i, j] * v[k, j]
            tmp6[i] = s
        _crf(v[k], tmp6, pA[k])
    for k in range(nj - 1, -1, -1):  # the articulated inertias, leaves to root
        off = 3 if kind[k] == 0 else 0
        for i in range(6):
            s = 0.0
            for j in range(3):
                s += IA[k, i, off + j] * axis[k, j]
            U[k, i] = s
        d = armature[k]
        uu = tau[k]
        for j in range(3):
            d += axis[k, j] * U[k, off + j]
            uu -= axis[k, j] * pA[k, off + j]
        D[k], u[k] = d, uu
        p = parent[k]
        if p < 0:
            continue
        # Ia = IA - U U^T / D, pa = pA + Ia c + U u / D; the parent gets X^T Ia X and X^T pa
        for i in range(6):
            for j in range(6):
                IA[k, i, j] -= U[k, i] * U[k, j] / d
        for i in range(6):
            s = pA[k, i] + U[k, i] * uu / d
            for j in range(6):
                s += IA[k, i, j] * c[k, j]
            tmp6[i] = s
        for i in range(6):
            s = 0.0
            for j in range(6):
                s += X[k, j, i] * tmp6[j]
            pA[p, i] += s
        for i in range(6):  # tmp66 = Ia X
            for j in range(6):
                s = 0.0
                for l in range(6):
                    s += IA[k, i, l] * X[k, l, j]
                tmp66[i, j] = s
        for i in range(6):  # IA_p += X^T tmp66
            for j in range(6):
                s = 0.0
                for l in range(6):
                    s += X[k, l, i] * tmp66[l, j]
                IA[p, i, j] += s
    for k in range(nj):  # the accelerations, root to leaves
        p = parent[k]
        for i in range(6):
            s = c[k, i]
            if p >= 0:
                for j in range(6):
                    s += X[k, i, j] * acc[p, j]
            else:
                for j in range(3):
                    s += X[k, i, j] * a0[j]
            acc[k, i] = s
        off = 3 if kind[k] == 0 else 0
        s = u[k]
        for i in range(6):
            s -= U[k, i] * acc[k, i]
        qdd = s / D[k]
        out[k] = qdd
        for j in range(3):
            acc[k, off + j] += axis[k, j] * qdd


@njit(cache=True)
def _aba_kernel(q, qd, tau, parent, vidx, kind, axis, rot, trans, mass, com, inertia, gravity, armature, out):
    nj = kind.shape[0]
    R, t = np.empty((nj, 3, 3)), np.empty((nj, 3))
    X, IA = np.empty((nj, 6, 6)), np.empty((nj, 6, 6))
    pA, v, c, U, acc = np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    D, u, tmp6, tmp66 = np.empty(nj), np.empty(nj), np.empty(6), np.empty((6, 6))
    qp, qdp, taup, arm, res = np.empty(nj), np.empty(nj), np.empty(nj), np.empty(nj), np.empty(nj)
    for k in range(nj):
        arm[k] = armature[vidx[k]]
    a0 = -gravity
    for r in range(q.shape[0]):
        for k in range(nj):
            qp[k], qdp[k], taup[k] = q[r, vidx[k]], qd[r, vidx[k]], tau[r, vidx[k]]
        placements(qp, kind, axis, rot, trans, R, t)
        articulated_body(R, t, parent, kind, axis, mass, com, inertia, arm, qdp, taup, a0, X, IA, pA, v, c, U, D, u,
                         acc, tmp6, tmp66, res)
        for k in range(nj):
            out[r, vidx[k]] = res[k]
