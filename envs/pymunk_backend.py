"""The "independent physics" option: the same tasks simulated by pymunk (Chipmunk2D).

``physics="pymunk"`` replaces the envs' exact/RK4 integrators by a rigid-body engine
that shares none of their code: the mass is a box on a rough floor (friction from the
contact, the product of the two shapes' coefficients), the 2R arm two bodies with
their masses at the link tips joined by pivot joints, driven by applied joint torques.
Viscous damping and the spring of the mass are applied as forces from the model's
``bias_forces`` (pymunk has no such elements).  Units are SI; pymunk's collision slop
(0.1 by default, "in your units": 10 cm here) is set to 1e-5 m, and every env step is
split into ``substeps`` engine steps.
"""

from __future__ import annotations

import math

import numpy as np


def _pymunk():
    try:
        import pymunk
    except ImportError as exc:  # pragma: no cover
        raise ImportError("physics='pymunk' needs pymunk: pip install pymunk") from exc
    return pymunk


class PymunkMass:
    """A box of mass m on a static floor; the control force acts at its center."""

    def __init__(self, system, substeps: int = 20, iterations: int = 50):
        pm = _pymunk()
        self.system = system
        self.substeps = substeps
        self.space = pm.Space()
        self.space.gravity = (0.0, -system.g)
        self.space.collision_slop = 1e-5
        self.space.iterations = iterations
        floor = pm.Segment(self.space.static_body, (-1e3, 0.0), (1e3, 0.0), 0.0)
        floor.friction = 1.0
        w, h = 0.2, 0.2
        self.body = pm.Body(system.mass, pm.moment_for_box(system.mass, (w, h)))
        self.body.position = (0.0, h / 2)
        box = pm.Poly.create_box(self.body, (w, h), radius=0.0)
        box.friction = system.mu  # combined: mu * 1
        self.space.add(floor, self.body, box)
        self.h = h
        for _ in range(200):  # let the contact settle
            self.space.step(1e-3)
        self.body.position = (0.0, self.body.position.y)
        self.body.velocity = (0.0, 0.0)

    @property
    def state(self):
        return np.array([self.body.position.x, self.body.velocity.x])

    def step(self, f: float, dt: float):
        h = dt / self.substeps
        for _ in range(self.substeps):
            x, v = self.state
            extra = float(self.system.bias_forces(np.array([x]), np.array([v]))[0])
            self.body.apply_force_at_local_point((f - extra, 0.0), (0.0, 0.0))
            self.space.step(h)
        return self.state


class PymunkArm:
    """Two bodies carrying the tip masses, pivots at the base and the elbow."""

    def __init__(self, arm, q0, substeps: int = 20, iterations: int = 50):
        pm = _pymunk()
        self.arm = arm
        self.substeps = substeps
        self.space = pm.Space()
        self.space.gravity = (0.0, -arm.g)
        self.space.iterations = iterations
        th, ph = q0
        elbow = arm.l1 * np.array([math.cos(th), math.sin(th)])
        tip = elbow + arm.l2 * np.array([math.cos(th + ph), math.sin(th + ph)])
        tiny = 1e-9  # point masses: (almost) no inertia about their own center
        self.b1 = pm.Body(arm.m1, tiny)
        self.b1.position = tuple(elbow)
        self.b1.angle = th
        self.b2 = pm.Body(arm.m2, tiny)
        self.b2.position = tuple(tip)
        self.b2.angle = th + ph
        j1 = pm.PivotJoint(self.space.static_body, self.b1, (0.0, 0.0))
        j2 = pm.PivotJoint(self.b1, self.b2, tuple(elbow))
        for j in (j1, j2):
            j.collide_bodies = False
            j.error_bias = 0.0  # no positional drift correction pulls energy in
        self.space.add(self.b1, self.b2, j1, j2)

    @property
    def state(self):
        e = np.array(self.b1.position)
        t = np.array(self.b2.position)
        th = math.atan2(e[1], e[0])
        d = t - e
        ph = math.atan2(d[1], d[0]) - th
        ph = (ph + math.pi) % (2 * math.pi) - math.pi
        ve = np.array(self.b1.velocity)
        vt = np.array(self.b2.velocity)
        thd = (e[0] * ve[1] - e[1] * ve[0]) / (e @ e)
        w2 = (d[0] * (vt - ve)[1] - d[1] * (vt - ve)[0]) / (d @ d)
        return np.array([th, ph, thd, w2 - thd])

    def step(self, tau, dt: float):
        h = dt / self.substeps
        P, Q = float(tau[0]), float(tau[1])
        for _ in range(self.substeps):
            # the joint torques as the forces on the two point masses that do the same
            # virtual work P dtheta + Q dphi: F2 = Q perp(d)/|d|^2 on the tip mass,
            # F1 = (P - Q) perp(e)/|e|^2 - F2 on the elbow mass
            e = np.array(self.b1.position)
            t = np.array(self.b2.position)
            d = t - e
            f2 = Q * np.array([-d[1], d[0]]) / (d @ d)
            f1 = (P - Q) * np.array([-e[1], e[0]]) / (e @ e)
            self.b2.apply_force_at_world_point(tuple(f2), tuple(t))
            self.b1.apply_force_at_world_point(tuple(f1 - f2), tuple(e))
            self.space.step(h)
        return self.state
