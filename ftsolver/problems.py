"""Random problems across the whole workspace: for property tests, benchmarks and tasks.

Every draw is reproducible from a ``numpy.random.Generator`` and documented by the
returned ``spec`` (plain data, enough to rebuild the problem with :func:`build`).

Ranges (2R arm, :func:`random_two_link`):

=====================  ==========================================================
masses ``m1, m2``      [0.5, 2] kg
lengths ``l1, l2``     [0.5, 1.5] m
torque limits          low in [-150, -40] N m, high in [40, 150] N m, per joint
path                   a straight line or a circular arc inside the annulus
                       ``|l1 - l2| + 0.1 (l1 + l2) <= r <= 0.9 (l1 + l2)`` (away from
                       the folded and the stretched-out poses), elbow up or down
=====================  ==========================================================

A draw whose limits cannot hold the arm against gravity somewhere on the path is a valid
infeasible problem: :func:`ftsolver.solve` must say so (``success=False``).

:func:`random_two_link_wide` draws far wider (for fuzzing the oracle beyond those ranges):

=====================  ==========================================================
masses ``m1, m2``      [0.05, 20] kg, log-uniform
lengths ``l1, l2``     [0.2, 3] m
gravity ``g``          0, 9.81 or uniform in [0, 20] m/s^2 (a third each)
torque limits          ``S u`` with ``u`` in [0.2, 2] per side and joint, ``S`` the
                       scale ``(m1 + m2)(l1 + l2) max(g, 1)`` times [0.5, 30] (log-uniform)
path                   a line (three in ten short: 1e-3 to 1e-1 of the reach) or an
                       arc of radius 0.02-0.8 of the reach over 0.1-6 rad, inside the
                       annulus with a margin of 0.02-0.1 of the reach
=====================  ==========================================================
"""

from __future__ import annotations

import math

import numpy as np

from .systems import TwoLinkArm, polar_line, polar_manipulator

__all__ = ["random_two_link", "random_two_link_wide", "random_polar", "random_articulated", "random_sliding_mass", "random_bead", "build"]


def _inside(arm_l, xy, margin=0.1):
    l1, l2 = arm_l
    r = np.hypot(xy[..., 0], xy[..., 1])
    return np.all(r >= abs(l1 - l2) + margin * (l1 + l2)) and np.all(r <= (1 - margin) * (l1 + l2))


def random_two_link(rng: np.random.Generator, kind: str | None = None, max_tries: int = 1000) -> dict:
    """A random 2R problem: ``spec`` with the arm's parameters and the path (see the module
    docstring for the ranges).  ``kind``: ``"line"``, ``"arc"`` or None (either)."""
    s = np.linspace(0.0, 1.0, 201)
    for _ in range(max_tries):
        m1, m2 = rng.uniform(0.5, 2.0, 2)
        l1, l2 = rng.uniform(0.5, 1.5, 2)
        lim = [[-rng.uniform(40, 150), rng.uniform(40, 150)] for _ in range(2)]
        elbow = "up" if rng.random() < 0.5 else "down"
        k = kind or ("line" if rng.random() < 0.5 else "arc")
        R = l1 + l2
        if k == "line":
            a, b = rng.uniform(-R, R, (2, 2))
            if np.linalg.norm(b - a) < 0.2 * R:
                continue
            xy = a + (b - a) * s[:, None]
            path = {"kind": "line", "start": a.tolist(), "end": b.tolist()}
        else:
            c = rng.uniform(-0.6 * R, 0.6 * R, 2)
            rad = rng.uniform(0.1, 0.8) * R
            a0 = rng.uniform(-math.pi, math.pi)
            da = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 2.5)
            if rad * abs(da) < 0.2 * R:
                continue
            ang = a0 + da * s
            xy = c + rad * np.stack([np.cos(ang), np.sin(ang)], -1)
            path = {"kind": "arc", "center": c.tolist(), "radius": float(rad), "angle0": float(a0),
                    "angle1": float(a0 + da)}
        if not _inside((l1, l2), xy):
            continue
        return {"system": "two_link", "m1": float(m1), "m2": float(m2), "l1": float(l1), "l2": float(l2),
                "torque_limits": lim, "elbow": elbow, "path": path}
    raise RuntimeError("no admissible random path found")  # pragma: no cover


def random_two_link_wide(rng: np.random.Generator, kind: str | None = None, max_tries: int = 10000) -> dict:
    """A random 2R problem over the wide ranges of the module docstring (the same ``spec``
    as :func:`random_two_link`, plus ``g``)."""
    s = np.linspace(0.0, 1.0, 301)
    for _ in range(max_tries):
        m1, m2 = (float(v) for v in np.exp(rng.uniform(math.log(0.05), math.log(20.0), 2)))
        l1, l2 = (float(v) for v in rng.uniform(0.2, 3.0, 2))
        g = float((0.0, 9.81, rng.uniform(0.0, 20.0))[int(rng.integers(3))])
        scale = (m1 + m2) * (l1 + l2) * max(g, 1.0) * math.exp(rng.uniform(math.log(0.5), math.log(30.0)))
        lim = [[-float(scale * rng.uniform(0.2, 2.0)), float(scale * rng.uniform(0.2, 2.0))] for _ in range(2)]
        R = l1 + l2
        margin = float(rng.uniform(0.02, 0.1))
        elbow = "up" if rng.random() < 0.5 else "down"
        k = kind or ("line" if rng.random() < 0.5 else "arc")
        if k == "line":
            a, b = rng.uniform(-R, R, (2, 2))
            if rng.random() < 0.3:  # a short move
                b = a + rng.normal(size=2) * R * 10.0 ** rng.uniform(-3.0, -1.0)
            xy = a + (b - a) * s[:, None]
            path = {"kind": "line", "start": a.tolist(), "end": b.tolist()}
        else:
            c = rng.uniform(-0.6 * R, 0.6 * R, 2)
            rad = float(rng.uniform(0.02, 0.8) * R)
            a0 = float(rng.uniform(-math.pi, math.pi))
            da = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.1, 6.0))
            ang = a0 + da * s
            xy = c + rad * np.stack([np.cos(ang), np.sin(ang)], -1)
            path = {"kind": "arc", "center": c.tolist(), "radius": rad, "angle0": a0, "angle1": a0 + da}
        if not _inside((l1, l2), xy, margin):
            continue
        # the margin keeps |sin phi| >= 0.04 on the path, far above the 1e-3 that the arm's
        # paths reject as singular
        return {"system": "two_link", "m1": m1, "m2": m2, "l1": l1, "l2": l2, "g": g,
                "torque_limits": lim, "elbow": elbow, "path": path}
    raise RuntimeError("no admissible random path found")  # pragma: no cover


def random_polar(rng: np.random.Generator) -> dict:
    """A random polar RP problem (Exercise 13's manipulator): masses in [1, 6] kg, the
    line anywhere in 0.3 m <= r <= 2 m, limits in [60, 150] N m and [40, 120] N."""
    for _ in range(1000):
        a, b = rng.uniform(-2.0, 2.0, (2, 2))
        s = np.linspace(0, 1, 201)[:, None]
        r = np.hypot(*(a + (b - a) * s).T)
        if np.linalg.norm(b - a) < 0.4 or r.min() < 0.3 or r.max() > 2.0:
            continue
        return {"system": "polar", "m1": float(rng.uniform(1, 6)), "m2": float(rng.uniform(1, 6)),
                "torque_limit": float(rng.uniform(60, 150)), "force_limit": float(rng.uniform(40, 120)),
                "path": {"kind": "line", "start": a.tolist(), "end": b.tolist()}}
    raise RuntimeError("no admissible random path found")  # pragma: no cover


def random_articulated(rng: np.random.Generator) -> dict:
    """A random straight line for Exercise 14's RRR arm (:class:`~ftsolver.ArticulatedArm`):
    link lengths ``l2, l3`` in [0.6, 1.4] m, masses ``m2, m3`` in [4, 16] kg, shoulder height 1 m,
    torque limits low in [-400, -150], [-600, -250], [-300, -100] N m and high in the mirrored
    ranges (per joint: strong enough to hold most poses), elbow up or down; the line longer than
    a fifth of the reach, its tip at least 0.3 m from the base's axis and the elbow never within
    0.1 rad (in sine) of folded or stretched out."""
    from .articulated import ArticulatedArm

    for _ in range(1000):
        l2, l3 = (float(v) for v in rng.uniform(0.6, 1.4, 2))
        m2, m3 = (float(v) for v in rng.uniform(4.0, 16.0, 2))
        lim = [[-float(rng.uniform(lo, hi)), float(rng.uniform(lo, hi))] for lo, hi in ((150, 400), (250, 600), (100, 300))]
        elbow = "up" if rng.random() < 0.5 else "down"
        R = l2 + l3
        a, b = rng.uniform(-0.75 * R, 0.75 * R, (2, 3)) + np.array([0.0, 0.0, 1.0])
        if np.linalg.norm(b - a) < 0.2 * R:
            continue
        arm = ArticulatedArm(l2=l2, l3=l3, m2=m2, m3=m3, torque_limits=tuple(map(tuple, lim)))
        try:
            path = arm.line(a, b, elbow, 100)
        except ValueError:
            continue
        d = np.linalg.norm(arm.forward_kinematics(path.nodes)[:, :2], axis=1)
        if d.min() > 0.3 and np.abs(np.sin(path.nodes[:, 2])).min() > 0.1:
            return {"system": "articulated", "l2": l2, "l3": l3, "m2": m2, "m3": m3, "torque_limits": lim,
                    "elbow": elbow, "path": {"kind": "line", "start": a.tolist(), "end": b.tolist()}}
    raise RuntimeError("no admissible random path found")  # pragma: no cover


def build(spec: dict, segments: int = 400):
    """``(system, path)`` of a spec from :func:`random_two_link`, :func:`random_polar` or
    :func:`random_articulated`."""
    p = spec["path"]
    if spec["system"] == "two_link":
        arm = TwoLinkArm(spec["m1"], spec["m2"], spec["l1"], spec["l2"], tuple(map(tuple, spec["torque_limits"])),
                         spec.get("g", 9.81))
        if p["kind"] == "line":
            return arm, arm.line(p["start"], p["end"], spec["elbow"], segments)
        return arm, arm.arc(p["center"], p["radius"], p["angle0"], p["angle1"], spec["elbow"], segments)
    if spec["system"] == "polar":
        sys_ = polar_manipulator(spec["m1"], spec["m2"], 0.5, spec["torque_limit"], spec["force_limit"])
        return sys_, polar_line(p["start"], p["end"], segments)
    if spec["system"] == "articulated":
        from .articulated import ArticulatedArm

        arm = ArticulatedArm(l2=spec["l2"], l3=spec["l3"], m2=spec["m2"], m3=spec["m3"],
                             torque_limits=tuple(map(tuple, spec["torque_limits"])))
        return arm, arm.line(p["start"], p["end"], spec["elbow"], segments)
    raise ValueError(f"spec system {spec['system']!r}: 'two_link', 'polar' or 'articulated'.")


def random_sliding_mass(rng: np.random.Generator) -> dict:
    """The ``"workspace"`` task family of the mass, as :class:`~ftsolver.SlidingMass` keyword
    arguments: mass in [0.5, 5] kg; force limits ``-m a_lo`` and ``m a_hi`` with ``a_lo``,
    ``a_hi`` in [5, 20] m/s^2 (asymmetric); distance of either sign, |distance| in
    [1, 10] m; mu in [0, 0.5]; damping ``m c`` with c in [0, 1] 1/s; stiffness ``m k`` with
    k in [0, 2] 1/s^2, redrawn until the spring at the goal leaves a fifth of the push's margin
    over friction (``k |d| <= 0.8 (a_push - mu g) m``): a mass that stops short of the goal
    can still start again towards it.  (The push always beats friction: 5 > 0.5 g.)"""
    m = float(rng.uniform(0.5, 5.0))
    a_lo, a_hi = (float(a) for a in rng.uniform(5.0, 20.0, 2))
    d = float(rng.uniform(1.0, 10.0)) * (1.0 if rng.random() < 0.5 else -1.0)
    mu = float(rng.uniform(0.0, 0.5))
    push = a_hi if d > 0 else a_lo
    for _ in range(1000):
        k = float(rng.uniform(0.0, 2.0))
        if k * abs(d) <= 0.8 * (push - mu * 9.81):
            break
    return {"mass": m, "force_limits": (-m * a_lo, m * a_hi), "distance": d, "mu": mu,
            "damping": m * float(rng.uniform(0.0, 1.0)), "stiffness": m * k}


def random_bead(rng: np.random.Generator, a=(0.0, 1.0)) -> dict:
    """The ``"workspace"`` task family of the bead: B with x in [0.3, 2.5] m right of A(0, 1)
    and y in [-1.5, 0.9] m, below the line that friction allows (``y_B < y_A - mu x_B``, with
    a margin of 0.05 m); mu in [0, 0.3]; drag c1 in [0, 0.5] 1/s, c2 in [0, 0.5] 1/m."""
    for _ in range(1000):
        mu = float(rng.uniform(0.0, 0.3))
        bx, by = float(rng.uniform(0.3, 2.5)), float(rng.uniform(-1.5, 0.9))
        if by < a[1] - mu * (bx - a[0]) - 0.05:
            return {"b": (bx, by), "mu": mu, "drag_linear": float(rng.uniform(0.0, 0.5)),
                    "drag_quadratic": float(rng.uniform(0.0, 0.5))}
    raise RuntimeError("no reachable end point drawn")  # pragma: no cover
