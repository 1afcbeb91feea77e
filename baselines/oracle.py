"""Policies that know the optimum: the solver's control with feedback, and the
switching-curve law of Example 371 for the mass.  All have SB3's ``predict``."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq
from scipy.special import erfinv

from ftsolver.systems import two_link_tip, two_link_tip_velocity


# RobotPath's path-control oracle aims this fraction below the optimal phase curve
_ROBOT_BELOW = 1e-3


def _land_on_curve(sim, y, curve, goal):
    """The largest action in [-1, 1] whose one-step prediction lands on the optimal
    phase curve ``pd = curve(p)``; +1 if the curve is out of reach from below (or
    reached by +1 itself: the accelerating arc), -1 if out of reach from above."""

    def gap(a):
        p1, pd1 = sim(y, a)
        return pd1 - curve(min(p1, goal))

    g_hi = gap(1.0)
    if g_hi <= 1e-6 * (abs(y[1]) + 1e-9) + 1e-12:
        return 1.0
    prev = 1.0
    for a in np.linspace(0.75, -1.0, 8):  # the first crossing from the top
        if gap(a) <= 0.0:
            return brentq(gap, a, prev, xtol=1e-12)
        prev = a
    return -1.0


def _deadbeat(sim, y, target, scale, a0, steps=2, iterations=4, full=False):
    """Actions for ``steps`` steps that bring the state to ``target`` at their end
    (projected Gauss-Newton on the env's own integrator, least squares when there are
    more unknowns than states); returns the first step's (all of them, flattened, with
    ``full=True``).  ``a0`` holds all steps' actions, flattened."""
    target = np.asarray(target, float)
    a = np.array(a0, float)
    n = a.size // steps

    def F(av):
        yy = y
        for k in range(steps):
            yy = sim(yy, av[k * n:(k + 1) * n])
        return (yy - target) / scale

    for _ in range(iterations):
        r = F(a)
        J = np.empty((r.size, a.size))
        for j in range(a.size):
            d = np.zeros(a.size)
            d[j] = 1e-7 if a[j] < 1 - 1e-7 else -1e-7
            J[:, j] = (F(a + d) - r) / d[j]
        step, *_ = np.linalg.lstsq(J, -r, rcond=None)
        a = np.clip(a + step, -1.0, 1.0)
    return a if full else a[:n]


# under noise the arm's feedback stays below the phase curve by this many times the action noise's
# standard deviation (action units), as a fraction of the path speed (_ArmController._aim); the
# values tried are in the experiment log (docs/experiment-log.md, "The oracle under action noise")
_BELOW = 0.4
# under noise path control also keeps below the final braking curve with the lowest admissible
# acceleration pulled in by this many times the noise, a share of the admissible interval
# (_ArmController._noisy_braking; the experiment log has the values tried)
_BRAKE_RESERVE = 0.5
# standard normal quantiles at the midpoints of 32 equal-probability bins: the action noise's
# draws for the expected success of a landing (deterministic, so the policy is)
_Z = math.sqrt(2.0) * erfinv(2.0 * (np.arange(32) + 0.5) / 32 - 1.0)
_PAIR = np.random.default_rng(0).permutation(32)  # a second component's quantiles, paired off (a Latin square)


def _land_in_goal_set(sim, y, goal, tol, margin=0.99, noise=0.0):
    """A one-step action (scalar, in [-1, 1]) whose prediction ends inside the goal set
    ``|p - goal| <= pos_tol, |pd| <= vel_tol`` (``tol``), by ``margin``; None if there is none.
    The set is a box: aiming at it is what arrives a step earlier than the exact deadbeat onto
    the goal at rest, which static friction and the step's own quantization can defeat.

    With ``noise`` (the standard deviation of the action noise, in action units, as estimated
    from the episode so far) the action that arrives with the highest probability under that
    noise (clipped to [-1, 1] as the env clips), on 32 quantiles of it; None if it never does."""
    from scipy.optimize import minimize_scalar

    def measure(a):
        p1, pd1 = sim(y, float(a))
        return max(abs(p1 - goal) / tol[0], abs(pd1) / tol[1])

    if noise > 0.0:
        grid = np.linspace(-1.0, 1.0, 81)
        hit = np.array([np.mean([measure(np.float32(min(max(a + noise * z, -1.0), 1.0))) <= margin for z in _Z])
                        for a in grid])
        if hit.max() <= 0.0:
            return None
        # among the most likely, the one nearest the middle of that plateau
        best = np.flatnonzero(hit >= hit.max() - 1e-12)
        return float(grid[best[len(best) // 2]])
    grid = np.linspace(-1.0, 1.0, 41)
    vals = [measure(a) for a in grid]
    k = int(np.argmin(vals))
    best_a, best = float(grid[k]), vals[k]
    if best > margin:
        r = minimize_scalar(measure, bounds=(grid[max(k - 1, 0)], grid[min(k + 1, 40)]), method="bounded",
                            options={"xatol": 1e-9})
        if r.fun < best:
            best_a, best = float(r.x), float(r.fun)
    return best_a if measure(np.float32(best_a)) <= margin else None


def _path_sims(u):
    """Path control's one-step predictions by the env's own integrator, ``(s, sd) -> (s, sd)``:
    as they are, and with a step that leaves the admissible set counted as far too fast."""

    def sim(y, a):
        return np.array(u.simulate_path(float(y[0]), float(y[1]), a, u.dt)[:2])

    def sim_safe(y, a):
        s1, sd1, ok = u.simulate_path(float(y[0]), float(y[1]), a, u.dt)
        return np.array([s1 if math.isfinite(s1) else float(y[0]), sd1 if ok else 1e30])

    return sim, sim_safe


def _admissible_sd(step):
    """The path speed of a ``simulate_path`` step, NaN where it left the admissible set."""
    return step[1] if step[2] else math.nan


def _nearest_root(f, a0, n=21):
    """The root of ``f`` on [-1, 1] nearest ``a0``: brentq in the sign change of a grid (with
    ``a0`` on it) nearest ``a0``; NaN values of ``f`` break the grid.  None if there is none."""
    a = np.unique(np.r_[np.linspace(-1.0, 1.0, n), np.clip(a0, -1.0, 1.0)])
    r = np.array([f(x) for x in a])
    best = None
    for i in range(len(a) - 1):
        if not (np.isfinite(r[i]) and np.isfinite(r[i + 1])):
            continue
        if r[i] == 0.0:
            root = a[i]
        elif r[i + 1] == 0.0:
            root = a[i + 1]
        elif (r[i] < 0.0) != (r[i + 1] < 0.0):
            root = brentq(f, a[i], a[i + 1], xtol=1e-10)
        else:
            continue
        if best is None or abs(root - a0) < abs(best - a0):
            best = root
    if best is not None and (best <= -1.0 or best >= 1.0):
        return None  # at a bound: the applied action may have been clipped there
    return None if best is None else float(best)


def _mirrored_mass_step(u, sgn):
    """The mass env's one-step prediction in the frame mirrored so that the motion runs
    towards +: ``sim(y, a)`` with state ``y`` and action ``a`` both mirrored (``a`` maps to
    ``sgn * a`` in the env)."""
    lim = u.actuator_limits

    def sim(y, a):
        f = u.action_to_force([a if sgn > 0 else -a], lim)[0]
        x1, v1 = u.simulate([sgn * y[0], sgn * y[1]], f, u.dt)
        return np.array([sgn * x1, sgn * v1])

    return sim


def _mass_deadbeat(sim, y, goal, tol, longest=8):
    """The first action of the shortest deadbeat (2 to ``longest`` steps) onto the goal at rest
    whose play ends inside the goal set; the two-step one if none does.  A short deadbeat from
    a state a disturbance has pushed off (past the goal, say) asks for more than the limits,
    and clipped it overshoots again: the longer ones stay inside them."""
    scale = np.array(tol, float)
    first = None
    toward = 1.0 if goal > y[0] else -1.0
    for h in range(2, longest + 1):
        # from rest in static friction the Jacobian is zero: start also from pushes that break away
        for a0 in (np.zeros(h), *(np.r_[s * toward, np.full(h - 1, -s * toward)] for s in (0.5, 1.0))):
            acts = _deadbeat(lambda y_, a_: sim(y_, a_[0]), y, [goal, 0.0], scale, a0, steps=h,
                             iterations=6, full=True)
            yy = y
            for a in acts:
                yy = sim(yy, float(np.float32(a)))
            if abs(yy[0] - goal) <= 0.99 * tol[0] and abs(yy[1]) <= 0.99 * tol[1]:
                return float(acts[0])
            if first is None:
                first = float(acts[0])
    return first


def _mass_feedback(u, curve, noise=0.0):
    """The mass's phase-plane feedback onto ``curve`` (``pd*(p)`` in the frame where the motion
    runs towards +), shared by the oracle (the solver's curve) and the switching-curve law (the
    analytic one): land on the curve every step; near the goal and slow enough to stop within
    two steps, one step into the goal set if there is one, else the two-step deadbeat onto the
    goal at rest.  Returns the env's action (unmirrored)."""
    sgn = 1.0 if u.distance > 0 else -1.0
    goal = abs(u.distance)
    sim = _mirrored_mass_step(u, sgn)
    y = np.array([sgn * u.state[0], sgn * u.state[1]])
    # slow enough to stop within two steps of full braking, played through the env's own model
    # (a bound from the brake and friction alone, without the spring and the damping that
    # brake too, came two steps late on a stiff spring: 2.2 steps over t_opt, workspace seed 50080)
    if goal - y[0] < 0.05 * goal and sim(sim(y, -1.0), -1.0)[1] <= 0.0:
        a = _land_in_goal_set(sim, y, goal, (u.pos_tol, u.vel_tol), noise=noise)
        if a is None:  # not in one step: the shortest deadbeat onto the goal at rest that lands
            a = _mass_deadbeat(sim, y, goal, (u.pos_tol, u.vel_tol))
    else:
        a = _land_on_curve(sim, y, curve, goal)
        if sim(y, a)[1] == 0.0 and y[1] == 0.0:  # would stay stuck in static friction: push
            a = 1.0
    return a if sgn > 0 else -a


# the action-noise draws the automatic reserve waits for (the braking comes later; an
# estimate from 8 draws is within about 25 %, and half of it is the reserve)
_NOISE_DRAWS = 8
_DEADBEAT_SCALE = np.array([1e-3, 1e-3, 0.05, 0.05])  # the arm's terminal deadbeat: angles, rates


def _target_of(u):
    """The arm's terminal state: the goal's joint angles at rest."""
    return np.concatenate([u.q_goal, [0.0, 0.0]])


_LANDING_STEPS = 12  # the bead's noise-aware approach to B starts this many steps out


# the torque mode's step lands this fraction of the path speed below the plan's phase curve
# (about the plans' own discretization error: the next plan, on its own nodes, then still
# finds the state stoppable; 1e-4 lost a step on workspace seed 110239)
_LAND_BELOW = 1e-5


def _plan_speed(res, p):
    """The path speed of the solver's motion ``res`` at path coordinate ``p`` (held at the
    ends): the segment's own quadratic in sd^2.  Linear interpolation of sd between the nodes
    lies below the curve where it is concave (sd ~ sqrt(s) from a rest), and a step aimed at
    it braked for nothing (workspace seed 110239 lost 2 steps in the first ten)."""
    s = res.s
    if p >= s[-1]:
        return float(res.sd[-1])
    p = max(p, float(s[0]))
    i = min(int(np.searchsorted(s, p, side="right")) - 1, len(s) - 2)
    th = (p - s[i]) / (s[i + 1] - s[i])
    x = (1.0 - th) * res.sd[i] ** 2 + th * res.sd[i + 1] ** 2 + res.kappa[i] * th * (1.0 - th)
    return math.sqrt(max(x, 0.0))


def _along_line(u, y):
    """``(s, sd)`` of the arm's tip at joint state ``y`` projected onto the env's line (``s``:
    0 at the start, 1 at the end) and of its velocity along it.  On floats through the model's
    :func:`~ftsolver.systems.two_link_tip` and :func:`~ftsolver.systems.two_link_tip_velocity`
    (the torque mode's step calls it some twenty times: the arrays of ``forward_kinematics``
    and ``jacobian`` took a third of the closed-loop oracle's time)."""
    (x0, y0), (x1, y1) = u.start, u.end
    dx, dy = float(x1 - x0), float(y1 - y0)
    L2 = dx * dx + dy * dy
    th, ph, thd, phd = (float(v) for v in y[:4])
    l1, l2 = u.arm.l1, u.arm.l2
    X, Y = two_link_tip(th, ph, l1, l2)
    vx, vy = two_link_tip_velocity(th, ph, thd, phd, l1, l2)
    return (float((X - x0) * dx + (Y - y0) * dy) / L2, float(vx * dx + vy * dy) / L2)


def pulled_in(arm, margin):
    """The arm with every torque limit pulled in by ``margin`` of its range (itself if 0): the
    plans of a reserve for noisy actuators (and the noise benchmark's clipped-mean floor)."""
    if not margin:
        return arm
    lim, w = arm.limits, np.diff(arm.limits, axis=1)[:, 0]
    return replace(arm, torque_limits=tuple((float(lo + margin * r), float(hi - margin * r))
                                            for (lo, hi), r in zip(lim, w)))


def _pd_share_and_sdd_range(tau0, Bn, A, lim):
    """``(lam, lo, hi)``: the share ``lam`` of the PD's torques ``Bn`` (1 where it fits, else
    scaled down by bisection until some ``sdd`` keeps every torque ``tau0 + lam Bn + A sdd``
    inside its limits ``lim``) and the range of those ``sdd``; above the limits even without the
    PD, the middle of the violation (``lo == hi``)."""

    def interval(lam):  # the sdd keeping every torque inside its limits with lam of the PD
        b = tau0 + lam * Bn
        lo_, hi_ = -np.inf, np.inf
        for k in range(2):
            if abs(A[k]) < 1e-12:
                if not lim[k, 0] <= b[k] <= lim[k, 1]:
                    return np.inf, -np.inf
                continue
            r = sorted(((lim[k, 0] - b[k]) / A[k], (lim[k, 1] - b[k]) / A[k]))
            lo_, hi_ = max(lo_, r[0]), min(hi_, r[1])
        return lo_, hi_

    def fits(lam):
        lo_, hi_ = interval(lam)
        return lo_ <= hi_

    lam = 1.0
    lo, hi = interval(lam)
    if lo > hi:  # the PD scaled down until some sdd fits (bisection on its share)
        a_, b_ = 0.0, 1.0
        if fits(0.0):
            for _ in range(30):
                mid = 0.5 * (a_ + b_)
                a_, b_ = (mid, b_) if fits(mid) else (a_, mid)
        lam = a_
        lo, hi = interval(lam)
        if lo > hi:  # above the limits even without the PD: the middle of the violation
            lo = hi = 0.5 * (lo + hi)
    return lam, lo, hi


class _PhaseCurve:
    """The optimum as a phase-plane curve pd*(p) of the path coordinate p (increasing),
    interpolated in pd^2 (exact for the constant-acceleration arcs of a bang-bang)."""

    def __init__(self, p_nodes, pd_nodes):
        order = np.argsort(p_nodes)
        self.p = np.asarray(p_nodes, float)[order]
        self.pd2 = np.maximum(np.asarray(pd_nodes, float)[order], 0.0) ** 2

    def __call__(self, p):
        return math.sqrt(float(np.interp(p, self.p, self.pd2)))


class _Controller:
    """What the oracle's controllers share: the settings (``replan``, the reserve ``margin``,
    ``auto``), the optimum's phase curve (cached per optimum), and the action noise as seen
    from the steps it sent (each step's applied action recovered from the observed state
    through the env's own step).  A subclass per system plays ``act(u)``, ``u`` the env
    (unwrapped)."""

    def __init__(self, env, replan: bool, margin: float, auto: bool):
        self.env, self.replan, self.margin, self.auto = env, replan, margin, auto
        self._key = self._c = None  # the optimum whose phase curve is cached (:meth:`_curve`), the curve
        self._sent, self._noise_draws = None, []  # the last state, action and time sent; the noise draws
        self._reserve = 0.0  # the reserve "auto" has settled on so far

    def _curve(self, u, make):
        ref = u.optimal()
        if self._key is not ref:
            self._key, self._c = ref, make(ref)
        return self._c

    def _noise_sd(self):
        """The RMS of the noise draws (the last 200), 0 below 5 draws or at rounding level."""
        d = np.asarray(self._noise_draws[-200:], float)
        sd = float(np.sqrt(np.mean(d * d))) if d.size >= 5 else 0.0
        return sd if sd > 1e-4 else 0.0

    def _auto_reserve(self, u, noise, current):
        """The automatic reserve: 0 at an episode's start, then half the noise estimate once
        ``_NOISE_DRAWS`` draws are in (fixed from there: one re-plan)."""
        if u.time == 0.0:
            return 0.0
        if current == 0.0 and noise > 0.0 and len(self._noise_draws) >= _NOISE_DRAWS:
            return min(0.5 * noise, 0.25)
        return current

    def _step_sent(self, u):
        """``(state, action)`` sent on the step that led to the current state, else None (a
        second predict on the same state learns nothing); a new episode clears the draws."""
        if u.time == 0.0:
            self._noise_draws, self._sent = [], None
        if self._sent is not None and abs(u.time - self._sent[2] - u.dt) < 1e-9 * max(1.0, u.time):
            return self._sent[0], self._sent[1]
        return None

    def _noise_estimate(self, u, v_of=None, v1=None, moving=True):
        """The action noise's standard deviation (action units) as seen so far this episode:
        each step's applied action recovered from the observed velocity through the env's own
        step (where the mass moved both before and after, and the recovered action is inside
        [-1, 1]: a clipped one tells only a bound), minus the action sent.  0 without noise
        (the model is the env's: the residuals are rounding).  ``v_of(y0, a)`` (path control)
        is NaN where the step would leave the admissible set: the env would have failed the
        episode, so the applied action was not there.  The velocity need not be monotone in
        the action across that edge, so the root is the one nearest the action sent, on a
        grid's sign changes (a root anywhere in [-1, 1] once read 1.3 of noise on a clean run)."""
        sent = self._step_sent(u)
        if sent is not None:
            y0, a0 = sent
            if v_of is None:  # the mass
                lim = u.actuator_limits
                v_of = lambda a: u.simulate(y0, u.action_to_force([a], lim)[0], u.dt)[1]  # noqa: E731
                v1 = float(u.state[1])
                moving = y0[1] != 0.0 and v1 != 0.0
            else:  # path control: v_of(y0, a) given
                v_of = (lambda f: (lambda a: f(y0, a)))(v_of)
            a = _nearest_root(lambda a: v_of(a) - v1, a0) if moving else None
            if a is not None:
                self._noise_draws.append(a - a0)
        return self._noise_sd()



class _MassController(_Controller):
    """SlidingMass: phase-plane feedback onto the optimum's curve ``xd*(x)``, braking with a
    reserve under noise, and the final steps' deadbeat into the goal set.

    The env's view it reads (``env.unwrapped``): ``distance``, ``optimal``, ``state``,
    ``system``, ``time``."""

    def __init__(self, env, replan: bool, margin: float, auto: bool):
        super().__init__(env, replan, margin, auto)
        self._curve_margin = None  # the reserve the cached braking curve was made with

    # ---- the mass: p = x sign(l)
    def act(self, u):
        sgn = 1.0 if u.distance > 0 else -1.0
        noise = self._noise_estimate(u)
        if self.auto:  # the reserve, once the noise has shown itself (and then fixed: one re-solve)
            self._reserve = margin = self._auto_reserve(u, noise, self._reserve)
        else:
            margin = self.margin

        def make(ref):
            if margin:  # the reserve on the braking side only: pushing is saturated anyway
                from ftsolver import solve

                lo, hi = (float(x) for x in u.system.force_limits)
                r = margin * (hi - lo)
                lim = (lo + r, hi) if sgn > 0 else (lo, hi - r)
                ref = solve(replace(u.system, force_limits=lim), segments=400)
                if not ref.success:  # no motion with the reserve: the exact optimum
                    ref = u.optimal()
            return _PhaseCurve(sgn * ref.q[:, 0], sgn * ref.qd[:, 0])

        if self._curve_margin != margin:
            self._key, self._curve_margin = None, margin
        a = _mass_feedback(u, self._curve(u, make), noise if self.auto else 0.0)
        self._sent = (u.state.copy(), float(np.float32(a)), u.time)
        return a



class _ArmController(_Controller):
    """TwoLinkLine: torque mode (the optimal torques averaged over each step, re-planned from the
    state, the terminal deadbeat; with a reserve, tracking through computed torque) and path
    control (phase-plane feedback on ``sd*(s)``, aimed below it under noise).

    The env's view it reads (``env.unwrapped``): ``action_to_force``,
    ``actuator_limits``, ``arm``, ``control``, ``dt``, ``elbow``, ``end``,
    ``extra_size``, ``force_to_action``, ``goal_dims``, ``optimal``, ``param_row``,
    ``path_range``, ``path_state``, ``pos_tol``, ``q_goal``, ``sdd_interval``,
    ``simulate``, ``simulate_path``, ``start``, ``state``, ``state_row``, ``time``,
    ``transition``, ``vel_tol``."""

    def __init__(self, env, replan: bool, margin: float, auto: bool):
        super().__init__(env, replan, margin, auto)
        self._arrive = None  # the committed arrival step (torque mode's terminal phase)
        self._last = None  # the last plan and the time it was made (torque mode)
        self._too_fast = False  # the last re-plan found the arm too fast to stop on the line
        self._track = None  # (margin, phase curve) of the tracking plan (torque mode with a reserve)
        self._reserve_key = None  # the optimum the reserve's plan was made for
        self._edge_key = self._edge = None  # path control: the optimum and its phase curve aimed below
        self._brake_key = self._brake = None  # path control: the optimum and its noisy braking curve

    # ---- the arm: p = s on the line
    def act(self, u):

        curve = self._curve(u, lambda ref: _PhaseCurve(ref.s, ref.sd))

        sim, sim_safe = _path_sims(u)
        if u.control == "path":
            y = np.array(u.path_state)
            noise = self._noise_estimate(u, lambda y0, a: _admissible_sd(u.simulate_path(float(y0[0]), float(y0[1]), a, u.dt)),
                                         float(y[1]), y[1] > 0.0 and y[0] < 1.0 - 1e-3)
            if self.margin and self._reserve_key is not u.optimal():
                # a fixed reserve: the plan with the limits pulled in (under "auto" the aim below
                # the exact optimum's curve spends the reserve instead, see _aim)
                from ftsolver import solve

                self._reserve_key = u.optimal()
                plan = solve(pulled_in(u.arm, self.margin), u.arm.line(u.start, u.end, u.elbow, 400))
                if plan.success:  # else the exact optimum's curve stays
                    self._key, self._c = u.optimal(), _PhaseCurve(plan.s, plan.sd)
                    curve = self._c
            if not (self.auto or self.margin):
                noise = 0.0  # margin=0: the exact optimum, blind to the noise
            lo_s, hi_s = u.sdd_interval(y[0], y[1])
            if y[1] <= 2 * u.dt * max(-lo_s, 1e-9) and 1.0 - y[0] < 0.05:
                # the goal set in path units: the tip within pos_tol of the end, every joint rate
                # (J^-1 (end - start) sd at the end) within vel_tol
                d = u.end - u.start
                rate = float(np.max(np.abs(np.linalg.solve(u.arm.jacobian(u.q_goal), d))))
                tol_s, goal = u.pos_tol / float(np.hypot(*d)), 1.0
                if u.path_range[1] <= 1.0:
                    # the line is not modelled past the end (the rim of the workspace there): a
                    # step past s = 1 fails the episode, though the goal set reaches beyond it, so
                    # the deadbeat aims at the near half of the goal set (chapter seeds 90171 and
                    # 90190 landed 0.16 mm past the end, inside pos_tol, and failed)
                    goal, tol_s = 1.0 - 0.5 * tol_s, 0.5 * tol_s
                a = _mass_deadbeat(sim, y, goal, (tol_s, u.vel_tol / rate))
            else:
                # aim a hair below the optimal curve: where it touches the maximum-velocity
                # curve, landing on it with a held step can cross into the uncontrollable set
                aim = self._aim(u, curve, noise)
                if u.path_range[1] <= 1.0:
                    # no line past the end: the optimum's braking stops exactly at s = 1, and a held
                    # step stops just past it (failed); the braking curve shifted to stop half the
                    # goal tolerance short of the end (a fraction of a step; see the deadbeat below)
                    shift, base = 0.5 * u.pos_tol / float(np.hypot(*(u.end - u.start))), aim
                    aim = lambda p: base(min(p + shift, 1.0))  # noqa: E731
                a = _land_on_curve(sim_safe, y, aim, 1.0)
                # off the edge of admissibility that the root may have found, as the env will
                # see the action (float32)
                while a > -1.0 and not u.simulate_path(y[0], y[1], float(np.float32(a)), u.dt)[2]:
                    a = max(-1.0, a - 0.01)
            self._sent = (y, float(np.float32(a)), u.time)
            return [a]
        noise = self._torque_noise_estimate(u) if self.replan else 0.0
        if self.auto and self.replan:  # the reserve, once the noise has shown itself
            self.margin = self._auto_reserve(u, noise, self.margin)
        if u.time == 0.0:
            self._track = None
        a = np.asarray(self._tracking(u, noise) if self.replan and self.margin else self._torque(u), float)
        self._sent = (u.state.copy(), np.float32(np.clip(a, -1.0, 1.0)).astype(float), u.time)
        return a

    def _aim(self, u, curve, noise, whole=False):
        """The phase curve the arm's feedback lands on: a hair below ``curve`` (where it
        touches the maximum-velocity curve, landing on it with a held step can cross into the
        uncontrollable set).  Under noise also at most ``1 - _BELOW * noise`` of the exact
        optimum's curve (full limits), the edge of what can still be braked where that optimum
        brakes or touches the maximum-velocity curve: above it path control soon has no
        admissible action, and the noise pushes the state above the aim half the time.  With
        ``whole`` (torque mode) ``curve`` itself scaled down by that much: computed torque
        spends part of the range across the line, and above the curve, where it runs close
        to the limits, it left the curve for good."""
        if noise <= 0.0:
            return lambda p: (1.0 - 1e-3) * curve(p)
        f = 1.0 - _BELOW * noise
        if whole:
            return lambda p: (f - 1e-3) * curve(p)
        key = u.optimal()
        if self._edge_key is not key:
            self._edge_key, self._edge = key, _PhaseCurve(key.s, key.sd)
        edge = self._edge
        if _BRAKE_RESERVE:
            brake = self._noisy_braking(u, noise)
            return lambda p: min((1.0 - 1e-3) * curve(p), f * edge(p), brake(p))
        return lambda p: min((1.0 - 1e-3) * curve(p), f * edge(p))

    def _noisy_braking(self, u, noise):
        """Path control's braking curve into the end with the braking pulled in by
        ``_BRAKE_RESERVE`` times the noise (its share of the admissible interval, which the action
        spans): ``sd(s)`` from rest at the near half of the goal set, integrated backwards
        (RK2 in ``sd^2``) at the lowest admissible acceleration pulled in, through stretches
        where even that accelerates (the line's maximum-velocity constraints), while it stays
        admissible and above rest; +inf before that.  A full brake loses ``0.4 noise`` of the
        interval on average to the clipped noise, and where the braking authority is a small
        part of the interval (workspace seeds 2055, 2075: [-6, 27]) the exact optimum's
        braking then ran past the end of the line.  (Clamping the curve to the
        maximum-velocity curve where it crosses it, instead of stopping there, changed no
        episode's outcome on seeds 2000-2099 and 3000-3099 and lost 0.01 points.)"""
        key = (u.optimal(), round(noise, 3))
        if self._brake_key == key:
            return self._brake
        r = _BRAKE_RESERVE * noise
        tol_s = u.pos_tol / float(np.hypot(*(u.end - u.start)))
        s_end = 1.0 - 0.5 * tol_s if u.path_range[1] <= 1.0 else 1.0
        n = 800
        ss, xs = [s_end], [0.0]  # x = sd^2

        def slope(s_, x_):  # d(sd^2)/ds at the pulled-in lowest acceleration (None: inadmissible)
            lo, hi = u.sdd_interval(s_, math.sqrt(max(x_, 0.0)))
            return 2.0 * (lo + r * (hi - lo)) if lo <= hi else None

        h = s_end / n
        s_, x_ = s_end, 0.0
        while s_ > 0.0:
            k1 = slope(s_, x_)
            if k1 is None:
                break
            k2 = slope(s_ - h, x_ - h * k1)
            if k2 is None:
                break
            s_, x_ = s_ - h, x_ - 0.5 * h * (k1 + k2)
            if x_ < 0.0:  # through a stretch that must accelerate, down to rest: no such reserve
                break
            ss.append(s_)
            xs.append(x_)
        s_arr, sd_arr = np.array(ss[::-1]), np.sqrt(np.maximum(xs[::-1], 0.0))
        first = s_arr[0]

        def brake(p):
            return math.inf if p < first else float(np.interp(p, s_arr, sd_arr))

        self._brake_key, self._brake = key, brake
        return brake

    @staticmethod
    def _likely_arrival(u, center, noise):
        """The torque-mode action (of a grid around ``center``, the bounds included) whose step
        ends in the goal set with the highest probability under action noise of standard
        deviation ``noise`` (action units, clipped as the env clips), on 32 paired quantiles of
        it, played through the env's own transition and success test: ``(action, probability)``.
        A saturated component is clipped back to its bound half the time: the grid finds where
        that beats aiming inside."""
        axes = [np.unique(np.clip(np.r_[c + np.linspace(-0.5, 0.5, 11), -1.0, 1.0], -1.0, 1.0)) for c in center]
        cand = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2)
        z = np.stack([_Z, _Z[_PAIR]], 1)
        A = np.clip(cand[:, None, :] + noise * z[None], -1.0, 1.0).astype(np.float32).astype(float).reshape(-1, 2)
        n = A.shape[0]
        S = np.tile(u.state_row(), (n, 1))
        P = np.tile(u.param_row(), (n, 1))
        O, R = np.empty((n, u.goal_dims)), np.zeros((n, 3 + u.extra_size))
        u.transition(S, P, A, u.dt, O, R)
        hit = (R[:, 1] > 0.5).reshape(len(cand), len(_Z)).mean(1)
        k = int(np.argmax(hit))
        return cand[k], float(hit[k])

    def _tracking(self, u, noise=0.0):
        """The torque mode with a reserve (noisy actuators): path control's phase-plane feedback
        played through computed torque.  The tip is projected onto the line, ``(s, sd)`` along it
        and ``(e, ed)`` across; the tip acceleration asked for is ``sdd`` along the line plus a
        critically damped PD of ``e`` across it (natural frequency ``1 / (5 dt)``), the joint
        torques of it are affine in ``sdd`` (the model's inverse dynamics), and ``sdd`` is the one
        whose one-step prediction lands on the phase curve of the plan with the limits pulled in
        by the reserve, within the range that keeps every torque inside its limits (the PD is
        scaled down until there is one).  Near the end, the terminal deadbeat of the joint state
        into the goal set.  Unlike the clock of a plan, this feedback never falls behind: a
        noisy step too slow or too fast is met by the curve at the next one."""
        arm, lim = u.arm, u.actuator_limits
        if self._track is None or self._track[0] != self.margin:
            from ftsolver import solve

            plan = solve(pulled_in(arm, self.margin), arm.line(u.start, u.end, u.elbow, 400))
            ref = plan if plan.success else u.optimal()
            self._track = (self.margin, _PhaseCurve(ref.s, ref.sd))
        curve = self._track[1]
        d = u.end - u.start
        L2 = float(d @ d)
        nrm = np.array([-d[1], d[0]]) / math.sqrt(L2)
        q, qd = u.state[:2].astype(float), u.state[2:].astype(float)
        J = arm.jacobian(q)
        p, v = arm.forward_kinematics(q) - u.start, J @ qd
        s, sd, e, ed = float(p @ d) / L2, float(v @ d) / L2, float(p @ nrm), float(v @ nrm)
        sim_q = lambda y_, a_: u.simulate(y_, u.action_to_force(a_, lim), u.dt)  # noqa: E731
        lo_s, _ = u.sdd_interval(s, max(sd, 0.0))
        if 1.0 - s < 0.05 and sd <= 2 * u.dt * max(-lo_s, 1e-9):  # the end: into the goal set
            return self._tracking_end(u, sim_q, noise)
        # the tip's acceleration at qdd = 0 (J' qd), by a central difference of J along qd
        eps = 1e-6
        jdqd = (arm.jacobian(q + eps * qd) - arm.jacobian(q - eps * qd)) @ qd / (2 * eps)
        Jinv = np.linalg.inv(J)
        tau0 = arm.inverse_dynamics(q, qd, -Jinv @ jdqd)  # sdd = 0, no PD
        h0 = arm.inverse_dynamics(q, qd, np.zeros(2))
        A = arm.inverse_dynamics(q, qd, Jinv @ d) - h0  # per unit sdd
        w = 1.0 / (5.0 * u.dt)
        Bn = arm.inverse_dynamics(q, qd, Jinv @ (nrm * (-w * w * e - 2.0 * w * ed))) - h0  # the PD's torques
        lam, lo, hi = _pd_share_and_sdd_range(tau0, Bn, A, lim)

        aim = self._aim(u, curve, noise, whole=True)

        def gap(x):
            s1, sd1 = s + sd * u.dt + 0.5 * x * u.dt**2, sd + x * u.dt
            return sd1 - aim(min(s1, 1.0))

        if lo == hi or gap(hi) <= 0.0:
            sdd = hi
        elif gap(lo) >= 0.0:
            sdd = lo
        else:
            sdd = brentq(gap, lo, hi, xtol=1e-10)
        tau = np.clip(tau0 + lam * Bn + A * sdd, lim[:, 0], lim[:, 1])
        return u.force_to_action(tau, lim)

    def _tracking_end(self, u, sim_q, noise):
        """:meth:`_tracking` near the end: the terminal deadbeat of the joint state into the
        goal set, over the fewest steps (1 to 5) that arrive; under noise, the one step most
        likely to arrive if any may."""
        target, scale = _target_of(u), _DEADBEAT_SCALE
        guess = np.asarray(self._sent[1] if self._sent is not None else np.zeros(2), float)
        for h in range(1, 6):
            acts = _deadbeat(sim_q, u.state.copy(), target, scale, np.tile(guess, max(h, 2))[:2 * h] if h > 1
                             else guess, steps=h, full=True)
            if h == 1:
                if not self._arm_arrives(u, sim_q, acts, 1):
                    acts = self._into_goal_set(u, sim_q, acts)
                if noise > 0.0:  # the step most likely to arrive under the noise, if any may
                    a, p_hit = self._likely_arrival(u, acts[:2], noise)
                    if p_hit > 0.0:
                        return a
            if self._arm_arrives(u, sim_q, acts, h):
                return acts[:2]
        return _deadbeat(sim_q, u.state.copy(), target, scale, np.tile(guess, 2), steps=2)

    def _torque_noise_estimate(self, u):
        """The torque mode's action noise as seen so far (see :meth:`_noise_estimate`): the
        applied actions recovered from the observed joint rates through the env's own step
        (Newton on the two rates), the components off the bounds."""
        sent = self._step_sent(u)
        if sent is not None:
            y0, a0 = sent
            lim = u.actuator_limits
            rates = lambda a: u.simulate(y0, u.action_to_force(a, lim), u.dt)[2:]  # noqa: E731
            target = u.state[2:].astype(float)
            a = a0.copy()
            for _ in range(4):
                r = rates(a) - target
                J = np.column_stack([(rates(a + e) - rates(a)) / 1e-7 for e in np.eye(2) * 1e-7])
                a = a - np.linalg.solve(J, r)
            if np.max(np.abs(rates(a) - target)) < 1e-9 * (1.0 + np.max(np.abs(target))):
                self._noise_draws.extend(float(x) for x in (a - a0)[np.abs(a) < 1.0])
        return self._noise_sd()

    def _torque(self, u):
        """The torque mode's action (see the class docstring)."""
        # Torque mode: the optimal torques averaged over the step (admissible: the box
        # of limits is convex; the same impulse as the bang-bang within the step), and
        # in the last two steps the deadbeat onto the goal at rest.  The env integrates
        # the solver's own model, so the feedforward alone stays on the optimum to
        # O(dt^2); the terminal feedback removes what is left.
        lim = u.actuator_limits
        if u.time == 0.0:  # a new episode
            self._last = None
            self._arrive = None
        self._too_fast = False
        plan = self._replan(u) if self.replan else None
        if plan is not None:
            ref, t0 = plan, 0.0  # the plan starts now
            self._last = (plan, u.time)
        elif self.replan and self._last is not None and self._last[1] <= u.time:
            ref, t0 = self._last[0], u.time - self._last[1]  # the last plan, by its own clock
        else:
            ref, t0 = u.optimal(), u.time
        # terminal horizon: the steps left to the first step boundary at or after the
        # (re-planned) arrival (at least 2: 4 torques for the 4 joint states), once 3 or
        # fewer remain
        k_goal = math.ceil((ref.t_f - t0) / u.dt + u.time / u.dt - 1e-9)
        step_now = int(round(u.time / u.dt))
        left = k_goal - step_now
        H = max(left, 2)
        terminal = left <= 3 or self._arrive is not None
        # one step before that, the terminal phase is tried as well, and taken where it lands
        # earlier than it would from the next step after the plan's step (a one-step lookahead:
        # workspace seed 30060 slipped by one step from 3 steps out and lands on time from 4;
        # entered at 4 regardless, others slipped instead)
        early = not terminal and left == 4
        terminal = terminal or early
        # the step-averaged optimal torques: of the terminal horizon once it has begun (two
        # steps beyond it, should the commitment slip), else of the next step only (that is
        # all that is played)
        n_ff = (max(H, (self._arrive or 0) - step_now) + 2) if terminal else 1
        ff = [u.force_to_action(ref.control(t0 + (k + (np.arange(32) + 0.5) / 32) * u.dt).mean(axis=0), lim)
              for k in range(n_ff)]
        if not terminal:
            if plan is not None and not self.margin:
                ff[0] = self._onto_plan(u, plan, ff[0])
            if self._too_fast and plan is None and ref.switches is not None and \
                    all(sw.time <= t0 for sw in ref.switches) and float(ref.path_state(t0)[2]) < 0.0:
                ff[0] = self._max_braking(u)  # on the last plan's final braking arc
            return ff[0] if not self.margin else self._line_feedback(u, ff[0])
        # Terminal phase: committed to an arrival step, which only moves earlier (a receding
        # horizon would never close).  Each step takes the shortest horizon whose deadbeat lands
        # inside the goal set (the tip within pos_tol of the end, every joint rate within
        # vel_tol, with a margin); if none lands within the commitment, the exact deadbeat onto
        # it (at least 2 steps: 4 torques for the 4 joint states).
        arrive = self._arrive
        if arrive is None:
            # on the braking arc the continuous stop cannot be held to the next step boundary
            # without overshoot when that boundary comes right after it: then one step later
            slack = k_goal * u.dt - (u.time + ref.t_f - t0)
            arrive = step_now + H + (1 if slack < 0.5 * u.dt else 0)
        committed = max(arrive - step_now, 1)
        sim_q = lambda y_, a_: u.simulate(y_, u.action_to_force(a_, lim), u.dt)  # noqa: E731
        y_now = u.state.copy()
        h, acts = self._landing(u, sim_q, y_now, ff, committed)
        if early:
            # the plan's step first, then the terminal phase one step later: where that lands no
            # later, the plan's step now (the terminal phase starts from the next step as usual)
            y_next = sim_q(y_now, np.float32(np.clip(ff[0], -1.0, 1.0)).astype(float))
            h_next, _ = self._landing(u, sim_q, y_next, ff[1:], max(committed - 1, 1))
            if h is None or (h_next is not None and 1 + h_next <= h):
                return ff[0] if not self.margin else self._line_feedback(u, ff[0])
        if h is not None:
            self._arrive = step_now + h
            return acts[:2]
        # none lands: the exact deadbeat over the commitment
        h = max(committed, 2)
        self._arrive = step_now + h
        return _deadbeat(sim_q, y_now, _target_of(u), _DEADBEAT_SCALE, np.concatenate((ff + [ff[-1]] * h)[:h]), steps=h)

    def _onto_plan(self, u, plan, a):
        """The step-averaged torques ``a`` of the fresh ``plan``, unless the env's own step with
        them ends above the plan's phase curve (the path speed at the new tip projection above
        the plan's there, by more than ``_LAND_BELOW``): then the blend of ``a`` and the largest
        braking (:meth:`_max_braking`) that lands on it (bisection on the share).

        The average is second order in dt, but over the step that holds a switch onto a braking
        arc it can end a little above the braking curve (workspace seed 110184, where the tip
        covers 5 % of the line per step at its fastest: 1.4e-3 of the speed); every later plan then calls the state too fast
        to stop, the braking starts from there and the arm overshoots the end (2.1 steps late;
        70124: 3.6, where re-planning failed on a middle arc as well).  Never faster than the
        plan's curve, the state stays stoppable and the next plan exists."""
        lim = u.actuator_limits
        y0 = u.state.copy()
        s0 = _along_line(u, y0)[0]
        a = np.asarray(a, float)

        def gap(act):  # the step's end speed above the plan's curve (the plan in sub-line units)
            y1 = u.simulate(y0, u.action_to_force(np.float32(np.clip(act, -1.0, 1.0)).astype(float), lim), u.dt)
            s1, sd1 = _along_line(u, y1)
            return sd1 - (1.0 - _LAND_BELOW) * _plan_speed(plan, (s1 - s0) / (1.0 - s0)) * (1.0 - s0)

        if gap(a) <= 0.0:
            return a
        brake = np.asarray(self._max_braking(u), float)
        if gap(brake) > 0.0:
            return brake
        lo, hi = 0.0, 1.0  # the braking's share: lo lands above the curve, hi on or below it
        for _ in range(20):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if gap((1.0 - mid) * a + mid * brake) > 0.0 else (lo, mid)
        return (1.0 - hi) * a + hi * brake

    def _landing(self, u, sim_q, y0, ff, committed):
        """``(h, actions)``: the shortest horizon from state ``y0`` whose deadbeat (from the
        step-averaged torques ``ff``) lands inside the goal set (the tip within pos_tol of
        the end, every joint rate within vel_tol, with a margin), first within the
        commitment, then (it slipped: a disturbance, such as action noise) up to 6 steps
        beyond it (a short horizon can ask for more than the limits, and clipped it
        overshoots); ``(None, None)`` if none does."""
        target = _target_of(u)
        for h in range(1, committed + 1):
            acts = _deadbeat(sim_q, y0.copy(), target, _DEADBEAT_SCALE, np.concatenate(ff[:h]), steps=h, full=True)
            if h == 1 and not self._arm_arrives(u, sim_q, acts, 1, y0=y0):
                acts = self._into_goal_set(u, sim_q, acts, y0=y0)  # 2 torques, 4 states: aim for the box itself
            if self._arm_arrives(u, sim_q, acts, h, y0=y0):
                return h, acts
        h = max(committed, 2)
        for h_long in range(h + 1, h + 7):
            guess = np.concatenate((ff + [ff[-1]] * h_long)[:h_long])
            acts = _deadbeat(sim_q, y0.copy(), target, _DEADBEAT_SCALE, guess, steps=h_long, full=True)
            if self._arm_arrives(u, sim_q, acts, h_long, y0=y0):
                return h_long, acts
        return None, None

    @staticmethod
    def _goal_measure(u, y):
        """max(tip error / pos_tol, largest joint rate / vel_tol): < 1 inside the goal set."""
        tip = u.arm.forward_kinematics(y[:2])
        return max(float(np.hypot(*(tip - u.end))) / u.pos_tol, float(np.max(np.abs(y[2:]))) / u.vel_tol)

    @classmethod
    def _into_goal_set(cls, u, sim_q, a0, y0=None):
        """One step's torques that bring the state (``y0``, default the env's) deepest into
        the goal set (Nelder-Mead on :meth:`_goal_measure`, from the least-squares deadbeat
        ``a0``): the set is a box in (tip error, rates), which least squares on the exact rest
        does not exploit."""
        from scipy.optimize import minimize

        y0 = u.state.copy() if y0 is None else y0.copy()
        f = lambda a: cls._goal_measure(u, sim_q(y0, np.clip(a, -1.0, 1.0)))  # noqa: E731
        r = minimize(f, np.asarray(a0, float), method="Nelder-Mead",
                     options={"xatol": 1e-7, "fatol": 1e-4, "maxiter": 200})
        return np.clip(r.x, -1.0, 1.0) if r.fun < f(a0) else np.asarray(a0, float)

    @classmethod
    def _arm_arrives(cls, u, sim_q, acts, steps, margin=0.99, y0=None):
        """Does playing ``acts`` (flattened, ``steps`` steps, as the env sees them: float32)
        from ``y0`` (default the env's state) end inside the goal set by ``margin``?"""
        y = u.state.copy() if y0 is None else y0.copy()
        n = acts.size // steps
        for k in range(steps):
            y = sim_q(y, np.float32(acts[k * n:(k + 1) * n]).astype(float))
        return cls._goal_measure(u, y) <= margin

    def _line_feedback(self, u, a):
        """``a`` plus the torques of a critically damped PD on the tip's distance to the line
        (natural frequency 1 / (5 dt)), through the Jacobian and the mass matrix."""
        d = (u.end - u.start) / np.linalg.norm(u.end - u.start)
        nrm = np.array([-d[1], d[0]])
        q, qd = u.state[:2], u.state[2:]
        J = u.arm.jacobian(q)
        e = float((u.arm.forward_kinematics(q) - u.start) @ nrm)
        ed = float((J @ qd) @ nrm)
        w = 1.0 / (5.0 * u.dt)
        qdd = np.linalg.solve(J, (-w * w * e - 2.0 * w * ed) * nrm)
        lim = u.actuator_limits
        return u.force_to_action(u.action_to_force(a, lim) + u.arm.mass_matrix(q) @ qdd, lim)

    def _replan(self, u):
        """The optimum from the current state: the tip projected onto the line, the path
        speed of the tip's velocity along it; None where no plan is to be had (at the end,
        moving backwards, too fast to stop, or off the workspace)."""
        from ftsolver import solve

        d = u.end - u.start
        s, sd = _along_line(u, u.state)
        if not (0.0 <= s < 1.0 - 1e-4) or sd < 0.0:
            return None
        n = max(40, int(round(400 * (1.0 - s))))
        # the plan keeps the whole reserve for the line feedback, also where the state is too
        # fast for it (with less of the reserve there, the arm leaves the line more often)
        arm = pulled_in(u.arm, self.margin)
        try:
            # equally spaced at the full line's density: successive plans keep their nodes where
            # the last ones were, so their discretization errors agree step to step (graded
            # nodes move with the sub-line's end: workspace seed 1023 arrived 2.3 steps late)
            path = arm.line(u.start + s * d, u.end, u.elbow, n, grid="uniform")
        except ValueError:
            return None
        res = solve(arm, path, start_speed=sd / (1.0 - s))  # path units of the sub-line
        # "too fast to stop": on a braking arc the state lies on the boundary of the stoppable
        # set, which the solver's discretization (conservative by its own error) puts just
        # inside; the step then brakes as hard as the line allows (_max_braking)
        self._too_fast = (not res.success and res.start_speeds is not None
                          and res.start_speeds[1] < sd / (1.0 - s))
        return res if res.success else None

    def _max_braking(self, u):
        """The torques of the largest deceleration along the line at the current state: the
        lowest path acceleration that every actuator admits (within the plans' limits, less the
        reserve) at the tip's projection onto the line and its path speed (where none does, the
        middle of the two ends), played through the line's path terms, at the middle of the
        step.  The feedback of a braking arc where re-planning says "too fast": playing the last
        plan by its clock there instead drifted ahead through the whole arc (workspace seed
        50149: no plan on 155 of 188 steps, 5.4 steps late); and the braking end of
        :meth:`_onto_plan`'s blend."""
        s0, sd0 = _along_line(u, u.state)
        sd0 = max(sd0, 0.0)
        geometry = u.optimal().path.geometry
        lim = np.asarray(pulled_in(u.arm, self.margin).torque_limits, float)  # the plans' limits (a reserve)

        def braking(s, sd):  # (sdd, torques) of the largest deceleration at (s, sd)
            q, qs, qss = (np.asarray(g, float) for g in geometry(np.array([min(max(s, 0.0), 1.0)])))
            a, b, e, c = (np.asarray(t, float)[0] for t in u.arm.path_terms(q, qs, qss))
            rest = b * sd * sd + e * sd + c
            with np.errstate(divide="ignore", invalid="ignore"):
                lo = np.where(a > 0, (lim[:, 0] - rest) / a, (lim[:, 1] - rest) / a)
                hi = np.where(a > 0, (lim[:, 1] - rest) / a, (lim[:, 0] - rest) / a)
            ok = a != 0.0
            L, U = float(np.max(lo[ok])), float(np.min(hi[ok]))
            sdd = L if L <= U else 0.5 * (L + U)
            return sdd, a * sdd + rest

        # held over the step: the torques at its middle, on the braking arc from the state
        # (at the step's start they brake less than the arc does over the step)
        sdd, _ = braking(s0, sd0)
        h = 0.5 * u.dt
        _, tau = braking(s0 + sd0 * h + 0.5 * sdd * h * h, max(sd0 + sdd * h, 0.0))
        return u.force_to_action(tau, u.actuator_limits)



class _BeadController(_Controller):
    """Brachistochrone: the heading towards the optimal path's point one step ahead; near B
    under heading noise, the zigzag that makes the step passing B start close to it.

    The env's view it reads (``env.unwrapped``): ``b``, ``c1``, ``c2``, ``dt``, ``g``,
    ``max_time``, ``mu``, ``optimal``, ``pos_tol``, ``state``, ``time``."""

    def __init__(self, env, replan: bool, margin: float, auto: bool):
        super().__init__(env, replan, margin, auto)
        self._zig_key, self._zig_side = None, 0.0  # the zigzag's last step (optimum, time) and its side

    # ---- the bead: pursuit of the optimal path one step ahead
    def act(self, u):
        ref = u.optimal()
        x, y, v = u.state
        noise = self._bead_noise_estimate(u) if self.auto else 0.0
        t_ahead = u.time + u.dt
        target = ref.state(min(t_ahead, ref.t_f))[:2] if t_ahead < ref.t_f else u.b
        if not np.all(np.isfinite(target)):  # no optimal path to follow: straight at B
            target = u.b
        if np.hypot(*(u.b - [x, y])) < 1.5 * max(abs(v), 1e-3) * u.dt:
            target = u.b
        h = math.atan2(target[1] - y, target[0] - x)
        if noise > 0.0 and len(self._noise_draws) >= _NOISE_DRAWS:
            h = self._bead_landing(u, h, noise * math.pi / 2)
        a = float(np.clip(h / (math.pi / 2), -1.0, 1.0))
        self._sent = (u.state.copy(), a, u.time)
        return [a]

    def _bead_noise_estimate(self, u):
        """The heading noise as seen so far (action units; see :meth:`_noise_estimate`): the
        applied heading is the direction the bead moved in during the step (a chute is
        straight), where it moved forward and the heading was inside its bounds."""
        sent = self._step_sent(u)
        if sent is not None:
            (x0, y0, _), a0 = sent
            dx, dy = u.state[0] - x0, u.state[1] - y0
            if u.state[2] > 0.0 and math.hypot(dx, dy) > 1e-9:
                a = math.atan2(dy, dx) / (math.pi / 2)
                if abs(a) < 1.0:
                    self._noise_draws.append(a - a0)
        return self._noise_sd()

    def _bead_landing(self, u, h_plan, sigma):
        """Near B under heading noise (standard deviation ``sigma`` [rad]): the heading of this
        step that minimizes the expected arrival time, a failure counted at the time limit.

        The step that passes B misses the goal set (``pos_tol``) when ``d |sin e| > pos_tol``,
        ``d`` its start distance from B and ``e`` its heading error: the last step should
        start close to B.  The bead's speed is set by its height, so the only way to shorten
        ``d`` is to lose progress: a zigzag of ``+-alpha`` about the plan's heading for the
        steps before the last (each loses ``L (1 - cos alpha)``, ``L`` a step's length).  Each
        candidate ``alpha`` (and first side) is played through the env's own bead model with
        the plan's headings, to the step that passes B, and scored by that step's start
        distance (widened by the previous step's lateral noise).  Re-chosen every step; far
        from B (over ``_LANDING_STEPS`` steps) the plan's heading stands."""
        from ftsolver.bead import bead_step

        x, y, v = (float(c) for c in u.state)
        bx, by = float(u.b[0]), float(u.b[1])
        L = max(v, 1e-3) * u.dt
        if math.hypot(bx - x, by - y) > _LANDING_STEPS * L:
            return h_plan
        tol, dt = u.pos_tol, u.dt
        phys = (dt, u.g, u.mu, u.c1, u.c2)
        ref = u.optimal()
        horizon = _LANDING_STEPS + 8
        tt = u.time + dt * np.arange(1, horizon + 1)
        targets = np.array(ref.state(np.minimum(tt, ref.t_f)))[..., :2] if ref.success else None

        def plan_heading(j, xs, ys, vs):  # the oracle's own heading j steps ahead (see _bead)
            if targets is None or tt[j] >= ref.t_f or math.hypot(bx - xs, by - ys) < 1.5 * max(vs, 1e-3) * dt:
                return math.atan2(by - ys, bx - xs)
            return math.atan2(targets[j, 1] - ys, targets[j, 0] - xs)

        def p_hit(d, sd):  # P(|d sin e| <= tol), e ~ N(0, sd)
            return 1.0 if d <= tol else math.erf(math.asin(tol / d) / (sd * math.sqrt(2.0)))

        # a zigzag under way goes on alternating: the last step's side of the plan's heading
        # fixes this one's (re-chosen freely, two steps to the same side steer off the line and
        # lose next to no progress: on chapter seed 2024 the start distance of the last step
        # stayed at 0.96 of a step for ten steps, and it missed)
        key = self._zig_key
        last = self._zig_side if key is not None and key[0] is u.optimal() and abs(key[1] + dt - u.time) < 1e-9 else 0.0
        sides = (1.0, -1.0) if last == 0.0 else (-last,)
        best, best_h = math.inf, h_plan
        for alpha in np.linspace(0.0, 0.5, 26):
            for side in ((1.0,) if alpha == 0.0 else sides):
                xs, ys, vs, t_arr, s_prev, first, result, var_d = x, y, v, u.time, 0.0, None, None, 0.0
                for j in range(horizon):
                    hb = h_plan if j == 0 else plan_heading(j - 1, xs, ys, vs)
                    dist = math.hypot(bx - xs, by - ys)
                    h_direct = math.atan2(by - ys, bx - xs)
                    # the step that would pass B straight at it is the last: no zigzag there
                    x_try, y_try, v_try, s_try = bead_step(xs, ys, vs, h_direct, *phys)
                    if s_try >= dist:
                        if j == 0:
                            first = h_direct if dist < 1.5 * L else hb
                        result = (t_arr + dt * dist / max(s_try, 1e-12), dist, s_try)
                        break
                    h = min(max(hb + side * alpha * (1.0 if j % 2 == 0 else -1.0), -math.pi / 2), math.pi / 2)
                    if j == 0:
                        first = h
                    xs, ys, vs, s_prev = bead_step(xs, ys, vs, h, *phys)
                    # the progress of a step at alpha off the line to B varies by L sin(alpha) e
                    var_d += (s_prev * math.sin(alpha) * sigma) ** 2 + (0.5 * s_prev * sigma * sigma) ** 2
                    t_arr += dt
                    if vs <= 0.0:
                        break
                if result is None:
                    continue
                # the last step's start distance is uncertain by the progress noise: below 0
                # the step before passes B instead, from about a step's length
                t_a, d_nom, s_last = result
                sd_d = math.sqrt(var_d)
                p = 0.0
                for z in _Z:
                    d = d_nom + sd_d * z
                    p += p_hit(math.hypot(d, s_prev * sigma) if d >= 0.0 else s_last + d, sigma)
                score = t_a + (1.0 - p / len(_Z)) * u.max_time
                if score < best:
                    best, best_h = score, first
        dev = best_h - h_plan
        self._zig_key, self._zig_side = (u.optimal(), u.time), (math.copysign(1.0, dev) if abs(dev) > 1e-12 else 0.0)
        return best_h



class _RobotController(_Controller):
    """RobotPath: path control's phase-plane feedback; in torque mode the same from the state
    projected onto the path, played through the joint forces.

    The env's view it reads (``env.unwrapped``): ``actuator_limits``, ``control``, ``dt``,
    ``force_to_action``, ``n``, ``path_forces``, ``path_point``, ``path_state``, ``pos_tol``,
    ``project``, ``q``, ``qd``, ``sdd_interval``, ``simulate_path``, ``simulate_torque``,
    ``vel_tol``."""

    def act(self, u):
        """RobotPath: path control's phase-plane feedback (:meth:`_robot_path`); in torque
        control the same from the state projected onto the path, and the joint forces whose
        one step (the env's own integrator) lands nearest, in position and rate, on the state
        that path control's step would reach (a one-step deadbeat, Gauss-Newton): the arm is
        brought back onto the line at every step."""
        if u.control == "path":
            return [self._robot_path(u, np.array(u.path_state))]
        n = u.n
        y = np.array(u.project(u.q, u.qd))
        a_path = self._robot_path(u, y)
        s1, sd1, _ = u.simulate_path(y[0], y[1], a_path, u.dt)
        q1, qs1, _ = u.path_point(s1)
        target = np.concatenate([q1, sd1 * qs1])
        lo_s, hi_s = u.sdd_interval(y[0], y[1])
        if lo_s <= hi_s:  # the start: the forces path control applies at the start of its step
            A, B, C = u.path_forces(float(y[0]))
            f0 = A * (lo_s + 0.5 * (a_path + 1.0) * (hi_s - lo_s)) + B * y[1] ** 2 + C
            a0 = u.force_to_action(f0, u.actuator_limits)
        else:
            a0 = np.zeros(n)

        def sim(state, a):
            q1, qd1 = u.simulate_torque(state[:n], state[n:], a, u.dt)
            return np.concatenate([q1, qd1])

        scale = np.concatenate([np.full(n, u.pos_tol), np.full(n, u.vel_tol)])
        return _deadbeat(sim, np.concatenate([u.q, u.qd]), target, scale, a0, steps=1, iterations=3)

    def _robot_path(self, u, y):
        """The path-control action at the path state ``y = (s, sd)``: the phase-plane feedback
        onto the optimum's ``sd*(s)`` (the step whose prediction by the env's own integrator
        lands on it, saturated where it is out of reach), and near the end the shortest
        deadbeat into the goal set at rest."""
        curve = self._curve(u, lambda ref: _PhaseCurve(ref.s, ref.sd))

        sim, sim_safe = _path_sims(u)
        lo_s, _ = u.sdd_interval(y[0], y[1])
        big = float(np.abs(u.path_point(1.0)[1]).max())  # the joint that moves most: the goal set in path units
        if y[1] <= 2 * u.dt * max(-lo_s, 1e-9) and 1.0 - y[0] < 0.05:
            return float(_mass_deadbeat(sim, y, 1.0, (u.pos_tol / big, u.vel_tol / big)))
        # a hair below the optimal curve: where it rides the maximum-velocity curve, a step that
        # lands on it from the solver's grid can end just above, where no force brakes enough
        a = _land_on_curve(sim_safe, y, lambda p: (1.0 - _ROBOT_BELOW) * curve(p), 1.0)
        while a > -1.0 and not u.simulate_path(y[0], y[1], float(np.float32(a)), u.dt)[2]:
            a = max(-1.0, a - 0.01)
        return float(a)


class OraclePolicy:
    """Plays the solver's optimal motion with feedback along it (phase-plane feedback).

    The optimum is turned into its phase-plane curve: the path speed as a function of
    the path coordinate (for the mass, ``xd*(x)``; for the arm, ``sd*(s)`` on the line).
    Every step the policy picks the action whose one-step prediction by the env's own
    integrator lands on that curve; where the curve is out of reach it saturates (full
    push below the curve, full braking above it): the optimal bang-bang, with its
    switch found from the state rather than from the clock.  In the last two steps a
    two-step deadbeat brings the system to rest at the goal.  In the arm's torque mode
    it plays the optimal torques averaged over each step, with a terminal deadbeat
    over the last three steps (six torques for the four joint states); the
    brachistochrone bead steers towards the optimal path's point one step ahead.

    It reads the env's physical state and parameters (``env.unwrapped``), so it drives
    that one env; ``predict`` has SB3's signature.

    With ``replan=True`` (default) the arm's torque mode re-plans at every step: the tip
    is projected onto the line, the solver's moving-start solve gives the optimum from
    there at the current path speed (``solve(..., start_speed=...)``), and the policy plays
    its first step's averaged torques, braked just enough that the step does not end above
    the plan's phase curve (:meth:`_onto_plan`); the terminal deadbeat aims at the re-planned
    arrival.  (No PD of the distance to the line on top of it: the torques are saturated, and
    such a correction makes the arm leave the line.)  The phase-plane feedback of the mass
    and of path control already is that re-planning: from a state on the optimal curve the
    optimum is the same curve, from below it full push until it is met.  ``replan=False``
    plays the plan's torques by the clock, open loop, for comparison.

    With a reserve (``margin`` > 0, or ``"auto"`` once the noise has shown itself) the torque
    mode with ``replan`` tracks instead of re-planning (:meth:`_tracking`): path control's
    phase-plane feedback onto the plan with the limits pulled in (aimed a little below it, by
    ``_BELOW`` times the noise), played through computed torque with a PD across the line, and
    near the end the step most likely to arrive under the noise.  The re-planned clock fell
    behind under noise and overshot the end.

    Each system has its controller (``controller``: :class:`_MassController`,
    :class:`_ArmController`, :class:`_BeadController`, :class:`_RobotController`), each
    documenting the attributes of the env it reads.

    :param env: the environment (wrapped or not) that this policy drives.
    :param replan: re-plan from the current state (arm torque mode; see above).
    :param margin: a reserve for noisy actuators, a fraction of each actuator's range.  The
        arm's torque mode (with ``replan``) plans with every torque limit pulled in by it and
        spends the reserve on a feedback of the tip's distance to the line (a critically damped
        PD through the mass matrix, natural frequency ``1 / (5 dt)``).  The mass plans its
        braking with the braking limit pulled in (pushing is saturated either way), path
        control with every limit pulled in, and their phase-plane feedback spends the reserve.
        ``"auto"`` (default): the reserve is half the action noise's standard deviation as the
        policy has seen it this episode (each step's applied action recovered from the observed
        state through the env's own step), fixed once 8 draws have shown it.  Path control
        keeps no reserve in its plan under ``"auto"`` and aims below the exact optimum's curve
        by ``_BELOW`` times the noise instead (:meth:`_aim`; with the plan's limits pulled in
        as well it lost 6.5/8.2 % against 5.7/6.9 %), and below the final braking curve with
        the braking pulled in by half the noise (:meth:`_noisy_braking`: a full brake loses 0.4
        of the noise to clipping on average, and where the braking authority is a small share
        of the interval the exact arc ran past the end).  The mass's final step also maximizes
        the chance of arriving under that noise, and the bead (its goal: to pass within
        ``pos_tol`` of B) zigzags off a little progress near B so that the step that passes B
        starts close to it (:meth:`_bead_landing`).  Without noise the draws are rounding, the
        reserve is 0 and the policy plays the exact optimum.  A number fixes the reserve from
        the first step; ``0`` is the exact optimum, blind to the noise.  Under 5 % action noise
        ``results/oracle_noise.md`` has the numbers, ``"auto"`` against the exact ``0``
        (chapter/workspace presets): success 100 % against 100 % (mass), 100/99 % against
        21/62 % (path control, losing 6.2/7.5 %), 100/100 % against 16/30 % (the arm's torque
        mode, losing 13/15 %; a fixed 0.05: 100/100 %, its plan about 6 % slower clean),
        98/97 % against 87/90 % (the bead, its landing).
    """

    def __init__(self, env, replan: bool = True, margin="auto"):
        if not (margin == "auto" or (isinstance(margin, (int, float)) and not isinstance(margin, bool)
                                     and math.isfinite(margin) and 0.0 <= margin < 0.5)):
            raise ValueError(f"margin={margin!r}: 'auto' or a fraction of each actuator's range in [0, 0.5).")
        if not isinstance(replan, (bool, np.bool_)):
            raise ValueError(f"replan={replan!r}: True (re-plan from the state at every step) or False (play "
                             "the optimum open loop).")
        from envs.brachistochrone import BrachistochroneEnv
        from envs.robot_path import RobotPathEnv
        from envs.sliding_mass import SlidingMassEnv
        from envs.two_link import TwoLinkLineEnv

        controllers = ((SlidingMassEnv, _MassController), (TwoLinkLineEnv, _ArmController),
                       (BrachistochroneEnv, _BeadController), (RobotPathEnv, _RobotController))
        u = getattr(env, "unwrapped", None)
        kind = next((c for e, c in controllers if isinstance(u, e)), None)
        if kind is None:
            raise ValueError(f"OraclePolicy(env={env!r}): the oracle knows the optimum of ftgym's envs only "
                             "(SlidingMass, TwoLinkLine, Brachistochrone, RobotPath), not this one.")
        self.env = env
        self.controller = kind(env, bool(replan), 0.0 if margin == "auto" else float(margin), margin == "auto")

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        a = np.atleast_1d(np.asarray(self.controller.act(self.env.unwrapped), np.float32))
        return (a[None, :] if np.ndim(observation) > 1 else a), state


class SwitchingCurvePolicy:
    """The analytic time-optimal feedback of Example 371, extended to Coulomb friction.

    For ``m xdd = f - mu m g sign(xd)`` with ``f`` in ``[f_lo, f_hi]``: braking from
    speed ``v`` towards the goal at distance ``e`` takes the distance ``v^2 / (2 b)``,
    ``b = (|f_brake| + mu m g) / m``.  Push towards the goal below that switching curve,
    brake on or above it; in the last step play the force that lands on the curve.
    Damping and springs are not part of the law (it is then no longer optimal).
    """

    def __init__(self, env):
        self.env = env

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        u = self.env.unwrapped
        s = u.system
        sgn = 1.0 if s.distance > 0 else -1.0
        b = (abs(u.actuator_limits[0, 0 if sgn > 0 else 1]) + s.mu * s.mass * s.g) / s.mass
        goal = abs(s.distance)
        a = np.array([_mass_feedback(u, lambda p: math.sqrt(max(2.0 * b * (goal - p), 0.0)))], np.float32)
        return (a[None, :] if np.ndim(observation) > 1 else a), state
