"""ftgym/RobotPath-v0: a URDF arm moving rest to rest along a joint-space path, its optimum
known from the solver.

The dynamics are the solver's own model of the URDF, compiled (``ftsolver.rigid_body``: the
recursive Newton-Euler passes over Pinocchio's model, held equal to Pinocchio by the
solver's tests), integrated by RK4 in one compiled call per step.
"""

from __future__ import annotations

import math

import numpy as np

from ftsolver import Path, from_urdf, solve
from numba import njit
from ftsolver.rigid_body import articulated_body, newton_euler, newton_euler_at_rest, placements
from ftsolver.articulated import URDF_PATH, ArticulatedArm
from ftsolver.checks import floats

from .base import OBS_BOUND, MinimumTimeEnv, box, count, draw_workspace_instance, positive

SEGMENTS = 400
MAX_WAYPOINTS = 32  # configurations a path goes through
TUBE_POINTS = 32  # the tube's polyline: points per piece of a spline path
"""Segments of the solve that gives an instance's optimum."""

# Exercise 14's arm: its data's |Q2| <= 100 N m cannot hold links 2 and 3 against gravity at its
# P2, so the env, like the solver's demo, gives it these limits (the URDF's effort: 180, 100, 50)
EXERCISE_LIMITS = ((-180.0, 180.0), (-300.0, 300.0), (-150.0, 150.0))

# the chapter preset: joint ranges of the random lines' ends (elbow up: q3 < 0)
CHAPTER_RANGES = {"q1": (-math.pi, math.pi), "q2": (0.2, 1.4), "q3": (-2.2, -0.4)}


@njit(cache=True)
def robot_rk4(q, qd, tau, dt, nsub, parent, kind, axis, rot, trans, mass, com, inertia, gravity, armature):
    """RK4 with ``nsub`` sub-steps of the arm under constant joint forces ``tau`` (joint
    order), the accelerations by the articulated-body algorithm: the state ``(q, qd)`` after
    ``dt``, new arrays."""
    nj = q.shape[0]
    R, t = np.empty((nj, 3, 3)), np.empty((nj, 3))
    X, IA = np.empty((nj, 6, 6)), np.empty((nj, 6, 6))
    pA, v, c, U, acc = np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    D, u, tmp6, tmp66 = np.empty(nj), np.empty(nj), np.empty(6), np.empty((6, 6))
    a0 = -gravity
    k1, k2, k3, k4 = np.empty(nj), np.empty(nj), np.empty(nj), np.empty(nj)
    y, yd = q.copy(), qd.copy()
    h = dt / nsub
    for _ in range(nsub):
        placements(y, kind, axis, rot, trans, R, t)
        articulated_body(R, t, parent, kind, axis, mass, com, inertia, armature, yd, tau, a0, X, IA, pA, v, c, U, D, u,
                         acc, tmp6, tmp66, k1)
        y2, yd2 = y + 0.5 * h * yd, yd + 0.5 * h * k1
        placements(y2, kind, axis, rot, trans, R, t)
        articulated_body(R, t, parent, kind, axis, mass, com, inertia, armature, yd2, tau, a0, X, IA, pA, v, c, U, D,
                         u, acc, tmp6, tmp66, k2)
        y3, yd3 = y + 0.5 * h * (yd + 0.5 * h * k1), yd + 0.5 * h * k2
        placements(y3, kind, axis, rot, trans, R, t)
        articulated_body(R, t, parent, kind, axis, mass, com, inertia, armature, yd3, tau, a0, X, IA, pA, v, c, U, D,
                         u, acc, tmp6, tmp66, k3)
        y4, yd4 = y + h * (yd + 0.5 * h * k2), yd + h * k3
        placements(y4, kind, axis, rot, trans, R, t)
        articulated_body(R, t, parent, kind, axis, mass, com, inertia, armature, yd4, tau, a0, X, IA, pA, v, c, U, D,
                         u, acc, tmp6, tmp66, k4)
        y = y + h * (yd + h / 6.0 * (k1 + k2 + k3))
        yd = yd + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y, yd


@njit(cache=True)
def segment_distance(q, qa, dq):
    """The largest joint's distance from ``q`` to the segment ``qa + s dq``, s in [0, 1], at the
    segment's point nearest in the metric that weighs every joint alike."""
    num = 0.0
    den = 0.0
    for k in range(q.shape[0]):
        num += (q[k] - qa[k]) * dq[k]
        den += dq[k] * dq[k]
    w = min(max(num / den, 0.0), 1.0)
    d = 0.0
    for k in range(q.shape[0]):
        d = max(d, abs(q[k] - qa[k] - w * dq[k]))
    return d


@njit(cache=True)
def tube_distance(q, P):
    """The largest joint's distance from ``q`` to the polyline ``P`` (points, shape (K, n)): the
    least :func:`segment_distance` over its segments (a line: its two ends; a spline: its
    points at 32 per piece)."""
    best = math.inf
    for j in range(P.shape[0] - 1):
        best = min(best, segment_distance(q, P[j], P[j + 1] - P[j]))
    return best


@njit(cache=True)
def path_point(s, X, C):
    """The path at ``s``: ``(q, q', q'')`` of the piecewise cubic with the breaks ``X`` (m + 1)
    and the coefficients ``C`` (m, 4, n; ``q = C0 + u C1 + u^2 C2 + u^3 C3``, ``u = s - X_i``
    on piece i), the end pieces extended beyond ``[X_0, X_m]``.  A line is one piece
    ``(q_start, end - start, 0, 0)``."""
    m = C.shape[0]
    i = 0
    while i < m - 1 and s >= X[i + 1]:
        i += 1
    u = s - X[i]
    q = C[i, 0] + u * (C[i, 1] + u * (C[i, 2] + u * C[i, 3]))
    qs = C[i, 1] + u * (2.0 * C[i, 2] + 3.0 * u * C[i, 3])
    qss = 2.0 * C[i, 2] + 6.0 * u * C[i, 3]
    return q, qs, qss


@njit(cache=True)
def torque_transition(q, qd, a, lo, hi, dt, nsub, P, qg, tube, pos_tol, vel_tol, parent, kind, axis, rot,
                      trans, mass, com, inertia, gravity, armature):
    """Torque mode's step in one call: the actions (clipped) onto the limits, :func:`robot_rk4`,
    then ``(q, qd, torques, observation, failed, success, finite)``: failed where the arm left
    the tube around the polyline ``P`` (:func:`tube_distance`), success at the goal within the
    tolerances, the observation's joint part, finite False where an action or the state is NaN
    or inf (the caller raises)."""
    n = q.shape[0]
    tau = np.empty(n)
    obs = np.empty(2 * n)
    for k in range(n):
        if not math.isfinite(a[k]):  # the caller raises
            return q, qd, tau, obs, False, False, False
        tau[k] = lo[k] + 0.5 * (min(max(a[k], -1.0), 1.0) + 1.0) * (hi[k] - lo[k])
    y, yd = robot_rk4(q, qd, tau, dt, nsub, parent, kind, axis, rot, trans, mass, com, inertia, gravity, armature)
    failed = tube_distance(y, P) > tube
    success = not failed
    finite = True
    for k in range(n):
        if abs(y[k] - qg[k]) > pos_tol or abs(yd[k]) > vel_tol:
            success = False
        if not (math.isfinite(y[k]) and math.isfinite(yd[k])):
            finite = False
        obs[k] = (y[k] - qg[k]) / math.pi
        obs[n + k] = yd[k] / 10.0
    return y, yd, tau, obs, failed, success, finite


@njit(cache=True)
def path_terms(s, X, C, parent, kind, axis, rot, trans, mass, com, inertia, gravity, armature):
    """The forces along the path (:func:`path_point`) at ``s``: ``(a, b, c)`` with
    ``force = a sdd + b sd^2 + c`` (``a = M q'``, ``b = M q'' + C(q, q') q'``, ``c = g(q)``)."""
    nj = C.shape[2]
    R, t = np.empty((nj, 3, 3)), np.empty((nj, 3))
    vel, acc, frc = np.empty((nj, 6)), np.empty((nj, 6)), np.empty((nj, 6))
    a, b, c = np.empty(nj), np.empty(nj), np.empty(nj)
    q, qs, qss = path_point(s, X, C)
    placements(q, kind, axis, rot, trans, R, t)
    zero = np.zeros(nj)
    newton_euler_at_rest(R, t, parent, kind, axis, mass, com, inertia, zero, -gravity, acc, frc, c)
    newton_euler_at_rest(R, t, parent, kind, axis, mass, com, inertia, qs, np.zeros(3), acc, frc, a)
    newton_euler(R, t, parent, kind, axis, mass, com, inertia, qs, qss, np.zeros(3), vel, acc, frc, b)
    for k in range(nj):
        a[k] += armature[k] * qs[k]
        b[k] += armature[k] * qss[k]
    return a, b, c


@njit(cache=True)
def path_sdd_interval(s, sd, X, C, lo, hi, parent, kind, axis, rot, trans, mass, com, inertia, gravity, armature):
    """The path accelerations at ``(s, sd)`` for which every joint force lies within its
    limits: ``(lowest, highest)`` (lowest > highest: none)."""
    a, b, c = path_terms(s, X, C, parent, kind, axis, rot, trans, mass, com, inertia, gravity, armature)
    lo_s, hi_s = -1e300, 1e300
    for k in range(a.shape[0]):
        rest = b[k] * sd * sd + c[k]
        if a[k] > 0:
            lo_s = max(lo_s, (lo[k] - rest) / a[k])
            hi_s = min(hi_s, (hi[k] - rest) / a[k])
        elif a[k] < 0:
            lo_s = max(lo_s, (hi[k] - rest) / a[k])
            hi_s = min(hi_s, (lo[k] - rest) / a[k])
        elif not lo[k] <= rest <= hi[k]:
            lo_s, hi_s = 1.0, -1.0
    return lo_s, hi_s


@njit(cache=True)
def path_step(s, sd, frac, dt, nsub, X, C, lo, hi, parent, kind, axis, rot, trans, mass, com, inertia,
              gravity, armature):
    """RK4 on ``(s, sd)`` with ``sdd = lo + frac (hi - lo)`` of the admissible interval at every
    stage: ``(s, sd, ok)``, ok False where an interval was empty or the step overflowed (where
    the joints barely move along the path, the interval is wide, and an extreme fraction of it
    throws the state past any bound)."""
    h = dt / nsub
    ok = True
    for _ in range(nsub):
        m = (X, C, lo, hi, parent, kind, axis, rot, trans, mass, com, inertia, gravity, armature)
        l1, h1 = path_sdd_interval(s, sd, *m)
        k1 = l1 + frac * (h1 - l1)
        l2, h2 = path_sdd_interval(s + 0.5 * h * sd, sd + 0.5 * h * k1, *m)
        k2 = l2 + frac * (h2 - l2)
        l3, h3 = path_sdd_interval(s + 0.5 * h * (sd + 0.5 * h * k1), sd + 0.5 * h * k2, *m)
        k3 = l3 + frac * (h3 - l3)
        l4, h4 = path_sdd_interval(s + h * (sd + 0.5 * h * k2), sd + h * k3, *m)
        k4 = l4 + frac * (h4 - l4)
        if not (l1 <= h1 and l2 <= h2 and l3 <= h3 and l4 <= h4):  # (NaN too: an overflow)
            ok = False
        s += h * (sd + h / 6.0 * (k1 + k2 + k3))
        sd += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    if not (math.isfinite(s) and math.isfinite(sd)):  # a step past any bound: the state is lost
        ok = False
    return s, sd, ok


def mujoco_model(urdf_text: str, timestep: float):
    """MuJoCo's compile of the URDF for the dynamics alone: visual and collision elements
    dropped (no meshes are needed, no contacts are modelled), the inertial element of a
    massless link dropped, a principal moment of inertia of zero (a thin bar's about its axis,
    which MuJoCo refuses) raised to 1e-9 of the body's largest, joint ranges, damping, friction and armature off (Pinocchio's model, the
    solver's, has none of them), RK4 with ``timestep``."""
    import xml.etree.ElementTree as ET

    import mujoco

    root = ET.fromstring(urdf_text)
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
        for inertial in link.findall("inertial"):
            mass = inertial.find("mass")
            if mass is not None and float(mass.get("value", 0.0)) == 0.0:
                link.remove(inertial)  # a massless frame (a tool flange's): none for MuJoCo either
        for inertia in link.iter("inertia"):
            keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            c = {k: float(inertia.get(k, 0.0)) for k in keys}
            I = np.array([[c["ixx"], c["ixy"], c["ixz"]], [c["ixy"], c["iyy"], c["iyz"]], [c["ixz"], c["iyz"], c["izz"]]])
            w, v = np.linalg.eigh(I)
            floor = 1e-9 * max(float(w[-1]), 1e-12)
            if w[0] < floor:
                J = (v * np.maximum(w, floor)) @ v.T
                for k, (i, j) in zip(keys, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
                    inertia.set(k, repr(float(J[i, j])))
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    model.jnt_limited[:] = 0
    model.dof_damping[:] = 0.0
    model.dof_frictionloss[:] = 0.0
    model.dof_armature[:] = 0.0
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    model.opt.integrator = int(mujoco.mjtIntegrator.mjINT_RK4)
    model.opt.timestep = float(timestep)
    return model


def mujoco_point_mass(model, body: int, base: tuple, mass: float, point) -> None:
    """Body ``body`` of the MuJoCo ``model`` as its ``base`` inertial (``(mass, ipos, iquat,
    inertia)``, MuJoCo's: the mass, the centre of mass and the principal axes in the body's
    frame, the principal moments) with a point mass ``mass`` at ``point`` (the body's frame)
    added: the combined centre of mass, and the inertia about it by the parallel-axis theorem,
    diagonalized again into principal axes and moments.  In place; derived constants
    recomputed (``mj_setConst``)."""
    import mujoco

    m0, c0, q0, d0 = base
    p = np.asarray(point, float)
    M = m0 + mass
    c = (m0 * c0 + mass * p) / M
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, q0)
    R = R.reshape(3, 3)

    def shift(m, r):  # a mass m at r from the new centre: its inertia about the centre
        return m * (float(r @ r) * np.eye(3) - np.outer(r, r))

    I = R @ np.diag(d0) @ R.T + shift(m0, c0 - c) + shift(mass, p - c)
    w, V = np.linalg.eigh(0.5 * (I + I.T))
    if np.linalg.det(V) < 0:  # a rotation, not a reflection
        V[:, 0] = -V[:, 0]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(V).reshape(-1))
    model.body_mass[body] = M
    model.body_ipos[body] = c
    model.body_iquat[body] = quat
    model.body_inertia[body] = np.maximum(w, 1e-9 * max(float(w[-1]), 1e-12))
    mujoco.mj_setConst(model, mujoco.MjData(model))


class RobotPathEnv(MinimumTimeEnv):
    """
    ## Description
    A robot arm from a URDF file (default: Exercise 14's articulated RRR arm,
    ``ftsolver/data/articulated_arm.urdf``) moves rest to rest along a path in joint space, the
    straight line from ``start`` to ``end`` or the cubic spline through ``waypoints`` (not-a-knot,
    the knots equally spaced in the path parameter), as fast as its joint force limits allow (the URDF's
    ``effort``; for the default arm |Q1| <= 180, |Q2| <= 300, |Q3| <= 150 N m, the solver
    demo's: the exercise's |Q2| <= 100 cannot hold the arm against gravity at its P2).  Every instance's optimum is the solver's (``optimal()``: ``ftsolver.solve`` at 400
    segments on the same model, the joint forces alone).  The model is the URDF's through
    Pinocchio's parse; the dynamics are compiled recursive Newton-Euler passes over it
    (``ftsolver.rigid_body``: the articulated-body algorithm, equal to Pinocchio's ABA to
    rounding), integrated by RK4.

    ## Action Space
    ``control="torque"`` (default): ``Box(-1, 1, (n,))``, one per joint, mapped linearly onto
    its force limits.  ``control="path"``: ``Box(-1, 1, (1,))``, the path acceleration as a
    fraction of the interval that the force limits admit at the current state (-1 the
    strongest braking, +1 the strongest acceleration): the arm stays exactly on the line.
    Clipped; NaN raises ``ValueError``.

    ## Observation Space
    ``Box(-50, 50, float32)``: the joints minus their goal values over pi (n), the joint rates
    over 10 rad/s (n); in path mode also the path parameter minus 1 and its rate over 5 /s;
    with ``observe_params`` (on with a task distribution) the path's configurations over pi (k n:
    a line's start and end, a spline's k waypoints) and the payload over the highest of its
    range (1).

    | index | observation | unit |
    |---|---|---|
    | 0 .. n-1 | ``q - q_goal`` | pi rad |
    | n .. 2n-1 | ``qd`` | 10 rad/s |
    | 2n, 2n+1 | path mode: ``s - 1``, ``sd`` | 1, 5 /s |
    | then | with ``observe_params``: the path's k configurations (k n), the payload (1) | pi rad; the payload range's top |

    ## Rewards
    ``-dt`` per step; a failure ends the episode with the penalty ``-(max_time - time)``.

    ## Starting State
    At rest at ``start``.

    ## Episode End
    Terminated with success when every joint is within ``pos_tol`` (1e-3 rad) of ``end`` and
    every joint rate within ``vel_tol`` (0.05 rad/s).  Terminated with failure when the arm
    leaves the tube of joint-space radius ``tube`` (0.05 rad, the largest joint's distance)
    around the path (torque mode; a spline's tube is around its polyline of 32 points per
    piece), or, in path mode, runs above the velocity limit (no admissible force keeps it on the
    path) or past either end by more than ``tube`` over the largest joint rate ``q'`` there.  Truncated by ``TimeLimit`` (600 steps, 3 s at dt 0.005).

    ## Arguments
    ``urdf`` (path of the URDF file), ``joints`` / ``lock`` (``ftsolver.from_urdf``'s: the
    joints that move, the others held), ``force_limits`` ((low, high) per joint), ``start``, ``end`` (joint positions, default Exercise
    14's P1 = (1.1, 0.8, 0.5) and P2 = (-1, 1, 0.35) elbow up, for the default arm; else
    required), ``waypoints`` (a spline path: the configurations it passes, shape (k, n), k from 2
    to 32, in place of ``start`` and ``end``; with a task distribution an integer k, the number
    of configurations each draw has, 2 by default: a line), ``control``, ``dt`` (0.005 s), ``substeps`` (RK4 sub-steps per step, 4),
    ``tube``, ``pos_tol``, ``vel_tol``, ``task_distribution`` (``"chapter"``: the default arm's
    lines between random elbow-up configurations, ``q1`` in [-pi, pi], ``q2`` in [0.2, 1.4],
    ``q3`` in [-2.2, -0.4] rad, draws whose optimum fails or takes more than half of
    ``max_time`` rejected; ``"workspace"``, any arm: start and end uniform across the URDF's
    joint limits (+-pi where they are wider than a turn), a point payload at ``tool`` (a frame,
    default the model's last) uniform in ``payload`` (0 to 2 kg), draws rejected where the
    limits cannot hold a pose of the line at rest or the optimum takes more than half of
    ``max_time``), ``observe_params``, ``max_time`` (3 s), ``goal_scale`` (multiplies
    ``pos_tol`` and ``vel_tol``), ``render_mode`` (``"rgb_array"`` or ``"human"``, pygame: the
    arm from the front and from above, the optimal motion as a ghost), ``physics``
    (``"analytic"``, default, or ``"mujoco"``: the
    MuJoCo engine's compile of the same URDF, its RK4 at ``dt / substeps``, torque control only,
    the whole URDF, the workspace preset's payload given to the tool's body
    (:func:`mujoco_point_mass`); see :func:`mujoco_model` for what is switched off; ``pip
    install "ftgym[mujoco]"``).

    >>> import gymnasium as gym, envs
    >>> env = gym.make("ftgym/RobotPath-v0")
    >>> obs, info = env.reset(seed=0)
    >>> round(env.unwrapped.optimal().t_f, 3)
    0.749

    ``gym.make_vec("ftgym/RobotPath-v0", num_envs=N, vectorization_mode="vector_entry_point")``
    is the native batched version on the analytic physics (:class:`envs.vector.RobotPathVectorEnv`:
    one compiled call steps every row with the single env's own step function).

    ## Version History
    * v0: joint-space lines and splines through waypoints, analytic and MuJoCo physics, torque
      and path control, the chapter and workspace presets, the native vector env.
    """

    def __init__(self, urdf=None, joints=None, lock=None, force_limits=None, start=None, end=None, control="torque",
                 dt=0.005, waypoints=None,
                 substeps=4, tube=0.05, pos_tol=1e-3, vel_tol=0.05, task_distribution=None, observe_params=False,
                 max_time=3.0, goal_scale=1.0, physics="analytic", payload=(0.0, 2.0), tool=None, render_mode=None):
        super().__init__(dt, max_time, render_mode)
        self.goal_scale = self._check_goal_scale(goal_scale)
        if control not in ("torque", "path"):
            raise ValueError(f'control={control!r}: use "torque" or "path".')
        self.control = control
        self.substeps = count("substeps", substeps, 1, 1000, "(RK4 sub-steps per step)")
        self.urdf = URDF_PATH if urdf is None else urdf
        if force_limits is None and urdf is None:
            force_limits = EXERCISE_LIMITS
        self.system = from_urdf(self.urdf, force_limits=force_limits, joints=joints, lock=lock, velocity_limits=None)
        if self.system.tree is None:
            raise ValueError(f"urdf={self.urdf!r}: a joint of a kind the compiled dynamics do not take (revolute, "
                             "continuous and prismatic joints only) or one that moves no mass.")
        tree = self.system.tree
        if not np.array_equal(tree.vidx, np.arange(tree.n)):
            raise ValueError(f"urdf={self.urdf!r}: joints of several coordinates; one per joint only.")
        self._base_system, self._force_limits = self.system, force_limits
        self._use_system(self.system)
        self.n = n = self.system.n_dof
        if physics not in ("analytic", "mujoco"):
            raise ValueError(f'physics={physics!r}: "analytic" (RK4 on the solver\'s model) or "mujoco" (the MuJoCo '
                             "engine on the same URDF).")
        self.physics = physics
        self._mj = self._mj_body = None  # MuJoCo's model and data; the tool body's inertial as compiled
        if physics == "mujoco" and control != "torque":
            raise ValueError('physics="mujoco" simulates joint forces: use control="torque" (path control keeps the '
                             "arm on the line exactly, through the analytic model).")
        if physics == "mujoco":
            self._mj = self._make_mujoco(joints, lock)
        self.actuator_limits = self.system.limits
        self._lo = np.ascontiguousarray(self.actuator_limits[:, 0])
        self._hi = np.ascontiguousarray(self.actuator_limits[:, 1])
        self.tube = positive("tube", tube, "rad")
        self.pos_tol = self.goal_scale * positive("pos_tol", pos_tol, "rad")
        self.vel_tol = self.goal_scale * positive("vel_tol", vel_tol, "rad/s")
        default_arm = urdf is None and joints is None and lock is None
        if task_distribution not in (None, "chapter", "workspace"):
            raise ValueError(f"task_distribution={task_distribution!r}: 'chapter', 'workspace' (or None: the fixed "
                             "line).")
        if task_distribution == "chapter" and not default_arm:
            raise ValueError("task_distribution='chapter' is Exercise 14's arm: leave urdf, joints and lock out.")
        self.preset = task_distribution
        pl = floats("payload", payload, (2,), "the (lowest, highest) payload at the tool [kg]")
        if not 0.0 <= pl[0] <= pl[1]:
            raise ValueError(f"payload={payload!r}: a range (low, high) with 0 <= low <= high [kg].")
        self.payload_range = (float(pl[0]), float(pl[1]))
        self.payload = 0.0
        self.tool = self._tool_frame(tool)
        self._base = self._given_points(waypoints, start, end, default_arm)
        self.observe_params = self.preset is not None or bool(observe_params)
        self.goal_dims = self.position_dims = n
        n_obs = 2 * n + (2 if control == "path" else 0) + (self.n_points * n + 1 if self.observe_params else 0)
        self.observation_space = box([-OBS_BOUND] * n_obs, [OBS_BOUND] * n_obs)
        self.action_space = box([-1.0] * (n if control == "torque" else 1), [1.0] * (n if control == "torque" else 1))
        self._set_instance(self._base)
        self.q, self.qd = self.q_start.copy(), np.zeros(n)
        self.s = self.sd = 0.0
        if self.preset is None:
            res = self.optimal()
            if not res.success:
                raise ValueError(f"this path has no admissible motion: {res.message}")
            if res.t_f > self.max_time:
                raise ValueError(f"the optimum of this path takes {res.t_f:.4g} s, more than max_time={max_time!r}; "
                                 "raise max_time.")

    def _given_points(self, waypoints, start, end, default_arm):
        """The configurations of the path given (a line's start and end, or the waypoints; with
        a preset the first instance, before the draws replace it), and ``n_points`` (k)."""
        n = self.n
        if isinstance(waypoints, (int, np.integer)) and not isinstance(waypoints, bool):
            self.n_points = count("waypoints", waypoints, 2, MAX_WAYPOINTS, "(configurations a preset draws per path)")
            if self.preset is None:
                raise ValueError(f"waypoints={waypoints!r}: a count is for a task_distribution's draws; for a fixed "
                                 "path pass the configurations, an array of shape (k, n).")
            points = None
        elif waypoints is not None:
            if start is not None or end is not None:
                raise ValueError("waypoints= holds the path's start and end: leave start and end out.")
            points = np.asarray(floats("waypoints", waypoints, None, "joint configurations, shape (k, n)"), float)
            if points.ndim != 2 or points.shape[1] != n or not 2 <= points.shape[0] <= MAX_WAYPOINTS:
                raise ValueError(f"waypoints of shape {points.shape}: (k, {n}) with 2 <= k <= {MAX_WAYPOINTS}.")
            self.n_points = points.shape[0]
        else:
            self.n_points, points = 2, None
        if points is None:
            if start is None or end is None:
                if not default_arm:
                    raise ValueError("start= and end= (joint positions) are needed for an arm of your own.")
                line = ArticulatedArm().line((1.1, 0.8, 0.5), (-1.0, 1.0, 0.35), "up", segments=2, grid="uniform")
                start = line.nodes[0] if start is None else start
                end = line.nodes[-1] if end is None else end
            points = np.stack([floats("start", start, (n,), f"{n} joint positions [rad or m]"),
                               floats("end", end, (n,), f"{n} joint positions [rad or m]")])
            if self.n_points > 2 and self.preset is not None:  # the preset's draws replace it at reset
                points = np.concatenate([points[:1], np.linspace(points[0], points[1], self.n_points)[1:-1],
                                         points[1:]])
        return points

    def _make_mujoco(self, joints, lock):
        try:
            import mujoco
        except ImportError as exc:  # pragma: no cover
            raise ImportError('physics="mujoco" needs MuJoCo: pip install "ftgym[mujoco]"') from exc
        if joints is not None or lock is not None:
            raise ValueError('physics="mujoco" takes the URDF whole: leave joints and lock out.')
        with open(self.urdf, encoding="utf-8") as fh:
            text = fh.read()
        model = mujoco_model(text, self.dt / self.substeps)
        names = [model.joint(i).name for i in range(model.njnt)]
        ours = [self.system.model.names[j] for j in range(1, self.system.model.njoints)]
        if names != ours or model.nq != self.n or model.nv != self.n:
            raise ValueError(f"MuJoCo's compile of {self.urdf!r} has the joints {names}, Pinocchio's {ours}: "
                             'physics="mujoco" needs the same joints in the same order.')
        return model, mujoco.MjData(model)

    def _mujoco_payload(self, mass: float) -> None:
        """The payload on MuJoCo's model: a point mass ``mass`` at the tool, in the body of the
        tool's joint (:func:`mujoco_point_mass`; 0: the body as compiled)."""
        model = self._mj[0]
        j, point, _ = self.tool
        body = int(model.jnt_bodyid[j - 1])  # MuJoCo's joints in Pinocchio's order (checked when made)
        if self._mj_body is None:
            self._mj_body = (float(model.body_mass[body]), model.body_ipos[body].copy(), model.body_iquat[body].copy(),
                             model.body_inertia[body].copy())
        if mass == 0.0:  # the body as compiled, exactly
            import mujoco

            m0, c0, q0, d0 = self._mj_body
            model.body_mass[body], model.body_ipos[body], model.body_iquat[body], model.body_inertia[body] = m0, c0, q0, d0
            mujoco.mj_setConst(model, mujoco.MjData(model))
            return
        mujoco_point_mass(model, body, self._mj_body, mass, point)

    def _mujoco_step(self, q, qd, tau):
        import mujoco

        model, data = self._mj
        data.qpos[:], data.qvel[:], data.qfrc_applied[:] = q, qd, tau
        data.time = 0.0
        for _ in range(self.substeps):
            mujoco.mj_step(model, data)
        return data.qpos.copy(), data.qvel.copy()

    # ------------------------------------------------------------------ instances
    def _set_instance(self, points):
        """The path through the configurations ``points`` (k, n): the line from the first to the
        last for k = 2, else the cubic spline through them (not-a-knot; knots equally spaced in
        ``s``), as the kernels' piecewise cubic (``_X``, ``_C``) and the tube's polyline
        (``_P``)."""
        points = np.array(points, float)
        self.waypoints = points
        self.q_start, self.q_goal = points[0].copy(), points[-1].copy()
        self.dq = self.q_goal - self.q_start  # the chord (a line's direction)
        if not np.abs(np.diff(points, axis=0)).max() > 0:
            raise ValueError("the path's configurations coincide: a zero-length path.")
        if len(points) == 2:
            if not np.abs(self.dq).max() > 0:
                raise ValueError("start and end coincide: a zero-length line.")
            self._spline = None
            self._X = np.array([0.0, 1.0])
            self._C = np.ascontiguousarray(np.stack([self.q_start, self.dq, np.zeros(self.n), np.zeros(self.n)])[None])
            self._P = np.ascontiguousarray(np.stack([self.q_start, self.q_goal]))
        else:
            from scipy.interpolate import CubicSpline

            cs = CubicSpline(np.linspace(0.0, 1.0, len(points)), points)
            self._spline = cs
            self._X = np.ascontiguousarray(cs.x, float)
            self._C = np.ascontiguousarray(np.transpose(cs.c[::-1], (1, 0, 2)), float)  # (m, 4, n), lowest power first
            self._P = np.ascontiguousarray(cs(np.linspace(0.0, 1.0, TUBE_POINTS * (len(points) - 1) + 1)))
        # how far past its ends (in s) path mode may run: the tube over the joints' largest rate there
        ends = [path_point(e, self._X, self._C)[1] for e in (0.0, 1.0)]
        self._reach = tuple(self.tube / float(np.abs(qs).max()) if np.abs(qs).max() > 0 else math.inf for qs in ends)
        self._optimal = None
        self._param_obs = np.concatenate([*(points / math.pi), [self.payload / max(self.payload_range[1], 1e-9)]])

    def path_point(self, s: float):
        """The path at ``s``: ``(q, q', q'')`` (joint positions and their derivatives in ``s``)."""
        return path_point(float(s), self._X, self._C)

    def path_forces(self, s: float):
        """The joint forces along the path at ``s``: ``(a, b, c)`` with ``force = a sdd + b sd^2
        + c`` (the model's, with the payload)."""
        return path_terms(float(s), self._X, self._C, *self._model)

    def project(self, q, qd) -> tuple[float, float]:
        """The path state ``(s, sd)`` nearest the joint state ``(q, qd)``: for a line the
        projection onto it, for a spline the nearest point of its polyline refined by Newton's
        method on the distance, and the rate along the tangent there."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        if self._spline is None:
            d2 = float(np.dot(self.dq, self.dq))
            return float(np.dot(q - self.q_start, self.dq)) / d2, float(np.dot(qd, self.dq)) / d2
        P = self._P
        grid = np.linspace(0.0, 1.0, len(P))
        j = int(np.argmin(np.linalg.norm(P - q, axis=1)))
        s = float(grid[j])
        for _ in range(4):  # minimize |q(s) - q|^2
            p, ps, pss = path_point(s, self._X, self._C)
            g, h = float(np.dot(p - q, ps)), float(np.dot(ps, ps) + np.dot(p - q, pss))
            if h <= 0.0:
                break
            s = min(max(s - g / h, grid[max(j - 1, 0)]), grid[min(j + 1, len(grid) - 1)])
        _, ps, _ = path_point(s, self._X, self._C)
        return s, float(np.dot(qd, ps)) / float(np.dot(ps, ps))

    def path(self, segments: int = SEGMENTS) -> Path:
        """The instance's path (a line or the spline) as the solver's, with its exact geometry."""
        a, d = self.q_start, self.dq
        s = np.linspace(0.0, 1.0, segments + 1)

        def geometry(t):
            t = np.asarray(t, float)
            return a + d * t[:, None], np.broadcast_to(d, (t.size, d.size)).copy(), np.zeros((t.size, d.size))

        geometry.smooth_between_breaks = True  # a line
        if self._spline is not None:
            return Path.from_spline(self._spline, segments)
        return Path(a + d * s[:, None], s, geometry=geometry)

    def _solve_optimal(self):
        return solve(self.system, self.path(), velocity_limits=None)

    def _draw_chapter(self):
        """A random elbow-up line of Exercise 14's arm that the limits can move (rejection)."""
        for _ in range(200):
            ends = [np.array([self.np_random.uniform(*CHAPTER_RANGES[k]) for k in ("q1", "q2", "q3")])
                    for _ in range(self.n_points)]
            if np.abs(ends[-1] - ends[0]).max() < 0.2:
                continue
            self._set_instance(ends)
            res = self.optimal()
            if res.success and res.t_f <= 0.5 * self.max_time:
                return
        raise ValueError("no admissible chapter line in 200 draws; raise max_time.")

    def _tool_frame(self, tool):
        """``(parent joint index, point in its frame)`` of the tool frame (default: the model's
        last frame), where a payload sits."""
        model = self.system.model
        if tool is None:
            fr = model.frames[len(model.frames) - 1]
        else:
            if not isinstance(tool, str) or not model.existFrame(tool):
                raise ValueError(f"tool={tool!r}: a frame of the robot, e.g. {[f.name for f in model.frames][-5:]}.")
            fr = model.frames[model.getFrameId(tool)]
        if int(fr.parentJoint) == 0:
            raise ValueError(f"tool={fr.name!r} is fixed to the base: a payload there moves nothing.")
        return int(fr.parentJoint), np.array(fr.placement.translation, float), fr.name

    def _use_system(self, system):
        self.system = system
        tree = system.tree
        self._model = (tree.parent, tree.kind, tree.axis, tree.rot, tree.trans, tree.mass, tree.com, tree.inertia,
                       tree.gravity, tree.armature)

    def _set_payload(self, mass: float):
        """The arm with a point mass ``mass`` [kg] at the tool (0: the URDF's own)."""
        import pinocchio as pin

        from ftsolver.articulated import PinocchioSystem

        self.payload = float(mass)
        if self._mj is not None:
            self._mujoco_payload(float(mass))
        if mass == 0.0:
            self._use_system(self._base_system)
            return
        base = self._base_system
        model = pin.Model(base.model)
        j, point, _ = self.tool
        model.inertias[j] = model.inertias[j] + pin.Inertia(float(mass), point, np.zeros((3, 3)))
        self._use_system(PinocchioSystem(model, force_limits=base.limits, name=base.name, velocity_limits=None))

    def _joint_ranges(self):
        """Each joint's position range for the workspace draws: the URDF's limits, +-pi where
        they are wider than a turn or not given."""
        model = self._base_system.model
        lo, hi = np.asarray(model.lowerPositionLimit, float), np.asarray(model.upperPositionLimit, float)
        if lo.shape != (self.n,):  # continuous joints hold (cos, sin): no limits
            lo, hi = np.full(self.n, -math.pi), np.full(self.n, math.pi)
        wide = ~(np.isfinite(lo) & np.isfinite(hi)) | (hi - lo > 2 * math.pi)
        return np.where(wide, -math.pi, lo), np.where(wide, math.pi, hi)

    def _holds_statically(self, margin: float = 1e-3) -> bool:
        """Can the arm hold every pose of the line at rest, each force inside its limits by
        ``margin`` of the range (then a slow enough motion is feasible)?"""
        s = np.linspace(0.0, 1.0, 101)
        q = self.q_start + s[:, None] * self.dq if self._spline is None else self._spline(s)
        g = self.system.tree.inverse_dynamics(q, np.zeros_like(q), np.zeros_like(q))
        lo, hi = self.actuator_limits[:, 0], self.actuator_limits[:, 1]
        m = margin * (hi - lo)
        return bool(np.all(g > lo + m) and np.all(g < hi - m))

    def _draw_workspace(self):
        """Random start and end across the joint ranges and a random payload, kept where the
        limits hold every pose at rest and the optimum takes at most half of ``max_time``
        (``envs.base.draw_workspace_instance``, the other envs' rejection loop)."""
        lo, hi = self._joint_ranges()
        drawn = {"far": False}

        def draw():
            self._set_payload(self.np_random.uniform(*self.payload_range) if self.payload_range[1] > 0 else 0.0)
            ends = [self.np_random.uniform(lo, hi) for _ in range(self.n_points)]
            drawn["far"] = bool(np.abs(ends[-1] - ends[0]).max() >= 0.2)
            if drawn["far"]:
                self._set_instance(ends)

        def time_bound():
            res = self.optimal()
            return res.t_f if res.success else math.inf

        draw_workspace_instance(self, draw, lambda: drawn["far"] and self._holds_statically(), time_bound)

    def reset(self, *, seed=None, options=None):
        self._start(seed, options, ())
        if self.preset == "chapter":
            self._draw_chapter()
        elif self.preset == "workspace":
            self._draw_workspace()
        self.q, self.qd = self.q_start.copy(), np.zeros(self.n)
        self.s = self.sd = 0.0
        self.time = 0.0
        return self._observation(), self._info(False)

    # ------------------------------------------------------------------ physics
    def sdd_interval(self, s: float, sd: float) -> tuple[float, float]:
        """Path mode's admissible path accelerations at ``(s, sd)``."""
        return path_sdd_interval(float(s), float(sd), self._X, self._C, self._lo, self._hi, *self._model)

    def simulate_path(self, s: float, sd: float, a: float, dt: float):
        """One path-mode step from ``(s, sd)`` under the action ``a``: ``(s, sd, ok)``."""
        return path_step(float(s), float(sd), 0.5 * (float(a) + 1.0), float(dt), self.substeps, self._X, self._C,
                         self._lo, self._hi, *self._model)

    def simulate_torque(self, q, qd, a, dt: float):
        """One torque-mode step from ``(q, qd)`` under the actions ``a``: ``(q, qd)`` (the
        analytic physics; the env's own step uses its ``physics``)."""
        tau = self.action_to_force(np.clip(np.asarray(a, float), -1.0, 1.0), self.actuator_limits)
        return robot_rk4(np.asarray(q, float), np.asarray(qd, float), np.ascontiguousarray(tau), float(dt),
                         self.substeps, *self._model)

    @property
    def path_state(self) -> tuple[float, float]:
        """Path mode's ``(s, sd)``."""
        return self.s, self.sd

    @property
    def state(self) -> np.ndarray:
        """The physical state ``(q, qd)``, shape (2 n,)."""
        return np.concatenate([self.q, self.qd])

    def _tube_distance(self, q) -> float:
        """The largest joint's distance from ``q`` to the path (:func:`tube_distance`)."""
        return float(tube_distance(np.asarray(q, float), self._P))

    def _step(self, action):
        info_extra = {}
        failed = False
        success = obs = None
        if self.control == "torque" and self._mj is None:
            if type(action) is np.ndarray and action.shape == (self.n,) and action.dtype.kind == "f":
                a = action.astype(float)  # (the kernel clips it and reports NaN or inf)
            else:
                a = np.asarray(self._unit_action(action, self.n), float)
            q, qd, tau, obs, failed, success, finite = torque_transition(
                self.q, self.qd, a, self._lo, self._hi, self.dt, self.substeps, self._P, self.q_goal,
                self.tube, self.pos_tol, self.vel_tol, *self._model)
            if not finite:
                if not np.all(np.isfinite(a)):
                    self._unit_action(action, self.n)  # raises, naming the action
                raise self.not_finite(np.concatenate([q, qd]))
            self.q, self.qd = q, qd
            info_extra["torques"] = tau
            if self.observe_params:
                obs = None  # (the parameters appended by _observation)
        elif self.control == "torque":
            a = self._unit_action(action, self.n)
            tau = self.action_to_force(np.asarray(a, float), self.actuator_limits)
            q, qd = self._mujoco_step(self.q, self.qd, tau)
            if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
                raise self.not_finite(np.concatenate([q, qd]))
            failed = tube_distance(q, self._P) > self.tube
            self.q, self.qd = q, qd
            info_extra["torques"] = tau
        else:
            a = self._unit_action(action, 1)
            lo_s, hi_s = self.sdd_interval(self.s, self.sd)
            if lo_s <= hi_s:  # the forces as the step starts (the HUD's bars)
                A, B, C = self.path_forces(self.s)
                info_extra["torques"] = A * (lo_s + 0.5 * (float(a[0]) + 1.0) * (hi_s - lo_s)) + B * self.sd ** 2 + C
            s, sd, ok = self.simulate_path(self.s, self.sd, float(a[0]), self.dt)
            if not (math.isfinite(s) and math.isfinite(sd)):  # (ok is False) the episode fails where it was
                s, sd = self.s, self.sd
            self.s, self.sd = s, sd
            q, qs, _ = self.path_point(s)
            self.q, self.qd = q, sd * qs
            failed = (not ok) or s < -self._reach[0] or s > 1.0 + self._reach[1]
        self.time += self.dt
        if success is None:
            success = (not failed) and bool(np.abs(self.q - self.q_goal).max() <= self.pos_tol
                                            and np.abs(self.qd).max() <= self.vel_tol)
        success, failed = bool(success), bool(failed)
        reward = -self.dt - ((self.max_time - self.time) if failed else 0.0)
        info = self._info(success)
        info.update(info_extra)
        if obs is None:
            obs = self._observation()
        else:
            obs = obs.astype(np.float32)
            obs.clip(-OBS_BOUND, OBS_BOUND, out=obs)
        return obs, reward, success or failed, False, info

    def _observation(self) -> np.ndarray:
        parts = [(self.q - self.q_goal) / math.pi, self.qd / 10.0]
        if self.control == "path":
            parts.append(np.array([self.s - 1.0, self.sd / 5.0]))
        return self._obs_from(np.concatenate(parts))

    def _info(self, success: bool) -> dict:
        return {"time": self.time, "is_success": bool(success), "q": self.q.copy(), "qd": self.qd.copy()}

    # ------------------------------------------------------------------ drawing
    def joint_positions(self, q) -> np.ndarray:
        """The origins of the base and of every joint's frame and of the tool at ``q``, shape
        (n + 2, 3), in the base frame (Pinocchio's forward kinematics)."""
        import pinocchio as pin

        model, data = self.system.model, self.system.data
        pin.forwardKinematics(model, data, self.system.configuration(np.asarray(q, float)))
        pts = [np.zeros(3)] + [np.array(data.oMi[j].translation) for j in range(1, model.njoints)]
        j, point, _ = self.tool
        pts.append(np.array(data.oMi[j].act(point)))
        return np.array(pts)

    def _draw(self, pygame, surf, W, H):
        """The arm from the front (X right, Z up) and from above (X right, Y up), side by side;
        the optimal motion's pose at the same time as a ghost; the line's end pose in green."""
        from .base import ghost_color

        poses = [(self.joint_positions(self.q_goal), (0, 160, 0), 2), (self.joint_positions(self.q), (200, 60, 60), 5)]
        try:  # the ghost on top, thin: visible where it coincides
            ref = self.optimal()
            if ref.success:
                poses.append((self.joint_positions(ref.state(min(self.time, ref.t_f))[0]), ghost_color(), 2))
        except Exception:  # pragma: no cover - drawing never breaks an episode
            pass
        reach = max(float(np.abs(p).max()) for p, _, _ in poses) * 1.1 + 1e-9
        top = 120  # below the HUD
        scale = min(W / 2, H - top) / (2 * reach)
        if not pygame.font.get_init():
            pygame.font.init()
        font = pygame.font.Font(None, 18)
        for panel, ((a, b), name) in enumerate((((0, 2), "front (X, Z)"), ((0, 1), "top (X, Y)"))):
            cx, cy = int(W / 4 + panel * W / 2), int(top + (H - top) / 2)
            surf.blit(font.render(name, True, (120, 120, 120)), (cx - 35, top - 14))
            pygame.draw.line(surf, (200, 200, 200), (cx - int(scale * reach), cy), (cx + int(scale * reach), cy), 1)
            for pts, color, width in poses:
                xy = [(int(cx + scale * p[a]), int(cy - scale * p[b])) for p in pts]
                pygame.draw.lines(surf, color, False, xy, width)
                if width > 2:
                    for c in xy[1:-1]:
                        pygame.draw.circle(surf, (40, 40, 40), c, 4)

    # ------------------------------------------------------------------ the base class's interface
    @property
    def goal_tolerances(self) -> np.ndarray:
        return np.full(self.n, self.pos_tol / math.pi)

    def final_errors(self) -> dict:
        return {"position_error": float(np.abs(self.q - self.q_goal).max()),
                "velocity_error": float(np.abs(self.qd).max())}


# ---------------------------------------------------------------------- the batched steps
@njit(cache=True)
def torque_rows(Q, QD, A, LO, HI, dt, nsub, P, QG, TUBE, PTOL, VTOL, parent, kind, axis, rot, trans, MASS, COM,
                INERTIA, gravity, armature, OBS, FAILED, SUCCESS):
    """Torque mode's step on every row of a batch, each by :func:`torque_transition` (the single
    env's step) with its own instance (the tube's polyline ``P[i]``) and payload (``MASS``,
    ``COM``, ``INERTIA`` per row): ``Q, QD`` advanced in place, ``OBS`` the joint part of the
    observations.  Returns the first row whose state became NaN or inf, -1 if none (the actions
    are finite: the caller checks)."""
    bad = -1
    for i in range(Q.shape[0]):
        q, qd, _, obs, failed, success, finite = torque_transition(
            Q[i], QD[i], A[i], LO[i], HI[i], dt, nsub, P[i], QG[i], TUBE[i], PTOL[i], VTOL[i], parent, kind,
            axis, rot, trans, MASS[i], COM[i], INERTIA[i], gravity, armature)
        Q[i], QD[i], OBS[i] = q, qd, obs
        FAILED[i], SUCCESS[i] = failed, success
        if not finite and bad < 0:
            bad = i
    return bad


@njit(cache=True)
def path_rows(SS, A, dt, nsub, X, C, QG, REACH, LO, HI, PTOL, VTOL, parent, kind, axis, rot, trans, MASS, COM, INERTIA,
              gravity, armature, OBS, FAILED, SUCCESS):
    """Path mode's step on every row, each by :func:`path_step` as the single env steps:
    ``SS`` (rows of ``(s, sd)``) advanced in place, ``OBS`` the observations before the
    parameters (``(q - q_goal) / pi, qd / 10, s - 1, sd / 5``), failed where an interval was
    empty or ``s`` ran past an end by more than its reach (``REACH[i]``: the start's, the end's),
    success at the goal within the tolerances."""
    n = QG.shape[1]
    for i in range(SS.shape[0]):
        s, sd, ok = path_step(SS[i, 0], SS[i, 1], 0.5 * (A[i, 0] + 1.0), dt, nsub, X[i], C[i], LO[i], HI[i],
                              parent, kind, axis, rot, trans, MASS[i], COM[i], INERTIA[i], gravity, armature)
        if not (math.isfinite(s) and math.isfinite(sd)):  # (ok is False) as the single env: where it was
            s, sd = SS[i, 0], SS[i, 1]
        SS[i, 0], SS[i, 1] = s, sd
        failed = (not ok) or s < -REACH[i, 0] or s > 1.0 + REACH[i, 1]
        success = not failed
        q, qs, _ = path_point(s, X[i], C[i])
        for k in range(n):
            qd = sd * qs[k]
            if abs(q[k] - QG[i, k]) > PTOL[i] or abs(qd) > VTOL[i]:
                success = False
            OBS[i, k] = (q[k] - QG[i, k]) / math.pi
            OBS[i, n + k] = qd / 10.0
        OBS[i, 2 * n] = s - 1.0
        OBS[i, 2 * n + 1] = sd / 5.0
        FAILED[i], SUCCESS[i] = failed, success
