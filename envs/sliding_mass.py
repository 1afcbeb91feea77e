"""ftgym/SlidingMass-v0: a mass pushed rest to rest along a line in minimum time."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ftsolver.checks import flag, floats
from ftsolver import SlidingMass, solve
from ftsolver.mass import linear_model, propagate, step_mass, step_mass_with  # the model, the solver's own
from ftsolver.problems import random_sliding_mass

from .base import (COARSE_SEGMENTS, OBS_BOUND, MinimumTimeEnv, check_fixed_instance, draw_workspace_instance, box, check_ranges, corners, ghost_color, positive, resolve_preset,
                   sample_uniform)

RANDOM_RANGES = {"distance": (2.0, 10.0), "mu": (0.0, 0.5), "damping": (0.0, 0.5)}


# the transition's instance row (envs.base): mass, damping, stiffness, friction force, force
# limits, distance, tolerances, the observation's scales
_M, _C, _K, _FR, _LO, _HI, _D, _PTOL, _VTOL, _LS, _VS = range(11)


@njit(cache=True)
def mass_evaluate(S, P, O, R):
    """The mass's observation and success on every row (envs.base): at the distance within
    ``pos_tol`` with the speed within ``vel_tol``; it never fails.  ``R[i, 1:3] = (success, 0)``."""
    for i in range(S.shape[0]):
        x, v = S[i, 0], S[i, 1]
        R[i, 1] = abs(x - P[i, _D]) <= P[i, _PTOL] and abs(v) <= P[i, _VTOL]
        R[i, 2] = 0.0
        O[i, 0], O[i, 1] = (x - P[i, _D]) / P[i, _LS], v / P[i, _VS]


@njit(cache=True)
def mass_transition(S, P, A, dt, O, R):
    """The mass's step on every row (envs.base): the action mapped onto the row's force
    limits, the model's exact step with stick-slip (``ftsolver.mass.step_mass``), then
    :func:`mass_evaluate`.  ``R[i] = (dt, success, 0, force)``.  The step's propagator is
    computed once for a run of rows of the same mass, damping and stiffness."""
    m, c, k = np.nan, np.nan, np.nan
    prop = propagate(1.0, 0.0, 0.0, dt)
    for i in range(S.shape[0]):
        if P[i, _M] != m or P[i, _C] != c or P[i, _K] != k:
            m, c, k = P[i, _M], P[i, _C], P[i, _K]
            prop = propagate(m, c, k, dt)
        f = P[i, _LO] + 0.5 * (A[i, 0] + 1.0) * (P[i, _HI] - P[i, _LO])
        S[i, 0], S[i, 1] = step_mass_with(S[i, 0], S[i, 1], f, dt, m, P[i, _FR], k, c, prop)
        R[i, 0] = dt
        R[i, 3] = f
    mass_evaluate(S, P, O, R)


class SlidingMassEnv(MinimumTimeEnv):
    """
    ## Description
    A point mass on a straight line (Example 380 of the chapter, Exercises 7-10) must
    move from rest at ``x = 0`` to rest at ``x = distance`` in minimum time under a
    bounded force.  ``m xdd = f - mu m g sign(xd) - c xd - k x``; at rest Coulomb
    friction holds the mass while ``|f - k x| <= mu m g``.  The optimum is bang-bang
    with one switch; ``env.unwrapped.optimal()`` returns it (ftsolver).

    ## Action Space
    ``Box(-1, 1, (1,), float32)``, mapped linearly onto ``[f_low, f_high]`` [N] (so -1 is
    the lower limit even when the limits are asymmetric), held over the step.
    Out-of-range actions are clipped; NaN or inf raises ``ValueError``.

    ## Observation Space
    ``Box(-50, 50, float32)`` (values clipped to it):

    | index | observation | unit |
    |---|---|---|
    | 0 | (x - distance) / L | - |
    | 1 | xd / V | - |
    | 2.. | with ``randomize`` or ``observe_params``: distance / L, mu, damping / 0.5 | - |
    | 5.. | with the ``"workspace"`` preset also: mass / 5, f_low / (20 m), f_high / (20 m), stiffness / (2 m) | - |

    with ``L = max |distance|`` of the task distribution and ``V = sqrt(L f_high / m)``.

    ## Rewards
    ``-dt`` per step (the return is minus the elapsed time in seconds).  No shaping.

    ## Starting State
    At rest at ``x = 0``.

    ## Episode End
    Terminated (success) when ``|x - distance| <= pos_tol`` and ``|xd| <= vel_tol``;
    defaults ``pos_tol = 5e-5 |distance|``, ``vel_tol = 1e-3 sqrt(|distance| f_high / m)``:
    from inside that set the goal is at most ``0.0152 sqrt(|distance| m / f_high)`` away
    for a frictionless mass, 0.76 % of its optimal time (friction only shortens the
    braking), so stopping at the tolerance saves less than 1 %.  Truncated by
    ``TimeLimit`` (500 steps).

    ## Arguments
    ``mass, force_limits, distance, mu, damping, stiffness, g`` (see
    ``ftsolver.SlidingMass``), ``physics`` (``"analytic"``: exact stepping with
    stick-slip events, default; ``"pymunk"``: a box on a rough floor in the pymunk
    engine, the independent check, see ``envs.pymunk_backend``), ``dt`` (0.02 s: 100 steps for the default optimum of
    2 s), ``randomize`` / ``task_distribution`` (an instance drawn per ``reset``:
    ``"chapter"`` = ``randomize=True``, the ranges ``RANDOM_RANGES`` around Example 380;
    ``"workspace"``: mass in [0.5, 5] kg, force limits ``-m a_lo`` / ``m a_hi`` with
    accelerations in [5, 20] m/s^2, distance of either sign with |distance| in [1, 10] m,
    mu in [0, 0.5], damping ``m [0, 1]``, stiffness ``m [0, 2]`` (kept where a mass stopped short can
    start again: ``k |d| <= 0.8 (f_push - mu m g)``), infeasible draws rejected and those whose
    optimum (coarse solve) takes more than half of ``max_time`` (``envs.base.TIME_FIT``),
    L = 10 m and V = sqrt(200) m/s (``ftsolver.problems.random_sliding_mass``); or a dict of
    ranges, checked at its corners when the env is made), ``observe_params`` (the instance's parameters in the
    observation without randomizing: a randomized agent on a fixed instance), ``pos_tol``, ``vel_tol``, ``goal_scale`` (multiplies both tolerances: the stages
    of a training curriculum; 1 is the task), ``render_mode``.

    >>> import gymnasium as gym, envs
    >>> env = gym.make("ftgym/SlidingMass-v0")
    >>> obs, info = env.reset(seed=0)
    >>> round(env.unwrapped.optimal().t_f, 6)
    2.0

    ## Version History
    * v0: initial version.
    """

    def __init__(self, mass=1.0, force_limits=(-10.0, 10.0), distance=10.0, mu=0.0, damping=0.0,
                 stiffness=0.0, g=9.81, dt=0.02, randomize=False, task_distribution=None, observe_params=False,
                 pos_tol=None, vel_tol=None, max_time=10.0, physics="analytic", goal_scale=1.0, render_mode=None):
        super().__init__(dt, max_time, render_mode)
        self.goal_scale = self._check_goal_scale(goal_scale)
        if physics not in ("analytic", "pymunk"):
            raise ValueError(f'physics={physics!r}: use "analytic" (exact) or "pymunk" (independent engine).')
        self.physics = physics
        self._pm = None
        self._base = dict(mass=mass, force_limits=tuple(floats("force_limits", force_limits, (2,),
                                                              "the (low, high) force bounds [N]").tolist()),
                          distance=distance, mu=mu,
                          damping=damping, stiffness=stiffness, g=g)
        self.system = SlidingMass(**self._base)  # validates the parameters
        self.preset, ranges = resolve_preset(randomize, task_distribution, RANDOM_RANGES)
        self.randomize = self.preset is not None
        self.task_distribution = check_ranges("task_distribution", ranges,
                                              ("distance", "mu", "damping", "stiffness", "mass"))
        for c in corners(self.task_distribution):  # every instance the distribution can draw is valid
            try:
                SlidingMass(**{**self._base, **c})
            except ValueError as exc:
                raise ValueError(f"task_distribution={task_distribution!r} draws invalid instances, e.g. {c}: "
                                 f"{exc}") from None
        self._pos_tol_arg = None if pos_tol is None else positive("pos_tol", pos_tol, "m")
        self._vel_tol_arg = None if vel_tol is None else positive("vel_tol", vel_tol, "m/s")
        if self.preset == "workspace":  # the family's scales: |distance| <= 10 m, accelerations <= 20 m/s^2
            self.L, self.V = 10.0, math.sqrt(10.0 * 20.0)
        else:
            self.L = max([abs(distance)] + [abs(v) for v in self.task_distribution.get("distance", ())])
            self.V = math.sqrt(self.L * self.system.force_limits[1] / self.system.mass)
        self.observe_params = self.randomize or flag("observe_params", observe_params)
        n_obs = 2 + len(self.param_observation()) if self.observe_params else 2
        self.observation_space = box([-OBS_BOUND] * n_obs, [OBS_BOUND] * n_obs)
        self.action_space = box([-1.0], [1.0])
        self._custom = False
        self._set_instance(self.system)
        self.state = np.zeros(2)
        self._xv = (0.0, 0.0)
        if self.preset is None:
            check_fixed_instance(self)

    # ------------------------------------------------------------------ instance
    def _set_instance(self, system: SlidingMass):
        self.system = system
        self.actuator_limits = system.limits  # (1, 2): the force bounds
        self.distance = system.distance
        self._m, self._c, self._k, self._fr = linear_model(system)
        d = abs(system.distance)
        self.pos_tol = self.goal_scale * (self._pos_tol_arg if self._pos_tol_arg is not None else 5e-5 * d)
        self.vel_tol = self.goal_scale * (self._vel_tol_arg if self._vel_tol_arg is not None
                                          else 1e-3 * math.sqrt(d * system.force_limits[1] / system.mass))
        self._optimal = None
        self._param_obs = np.array(self.param_observation(), float)
        self._instance_key = object()

    def reset(self, *, seed=None, options=None):
        options = self._start(seed, options, ("params",))
        params = dict(self._base)
        custom = False
        if self.preset == "workspace" and "params" not in options:
            def draw():
                self._set_instance(SlidingMass(**{**params, **random_sliding_mass(self.np_random)}))

            # reject the family's infeasible corners (a spring too stiff to push against) and the
            # draws whose optimum does not fit in the time limit
            draw_workspace_instance(self, draw, self._holds_statically, self._time_bound)
            self._custom = True
        elif self.preset == "workspace":
            params.update(random_sliding_mass(self.np_random))
            custom = True
        elif self.randomize:
            params.update(sample_uniform(self.np_random, self.task_distribution))
            custom = True
        if "params" in options:
            extra = set(options["params"]) - set(params)
            if extra:
                raise ValueError(f"reset(options={{'params': ...}}): unknown parameter(s) {sorted(extra)}; "
                                 f"choose from {sorted(params)}.")
            params.update(options["params"])
            custom = True
        if (custom or self._custom) and not (self.preset == "workspace" and "params" not in options):
            self._set_instance(SlidingMass(**params))
            self._custom = custom
        self.state = np.zeros(2)
        self._xv = (0.0, 0.0)
        self.time = 0.0
        if self.physics == "pymunk":
            from .pymunk_backend import PymunkMass

            self._pm = PymunkMass(self.system)
        return self._obs(), self._info(False)

    def _holds_statically(self) -> bool:
        """Can the push hold the mass at rest anywhere on the way, against the spring and
        static friction (``k |d| < f_push - mu m g``)?  Then a slow enough motion is feasible,
        so the rest-to-rest problem has an optimum: the workspace preset's test of a draw
        (no solve; tests/envs/test_envs.py checks it against the solver on random draws)."""
        s = self.system
        push = s.force_limits[1] if s.distance > 0 else -s.force_limits[0]
        return bool(s.stiffness * abs(s.distance) < push - s.mu * s.mass * s.g)

    def _time_bound(self) -> float:
        """An upper bound of the optimal time [s]: the optimum on a coarse grid."""
        res = solve(self.system, segments=COARSE_SEGMENTS, halve_bulges=False)  # as in TwoLinkLine._time_bound
        return res.t_f if res.success else math.inf

    # ------------------------------------------------------------------ the transition (envs.base)
    transition = staticmethod(mass_transition)
    extra_size = 1  # the force

    def state_row(self):
        return np.array(self._xv)

    def _set_state_row(self, row):
        x, v = float(row[0]), float(row[1])
        if (x - x) or (v - v):  # NaN (true) for NaN or inf, 0.0 (false) for a finite number
            raise self.not_finite(row)
        self._xv = (x, v)
        self.state = np.array(self._xv)

    def param_row(self):
        lo, hi = self.system.force_limits
        return np.array([self._m, self._c, self._k, self._fr, lo, hi, self.distance, self.pos_tol, self.vel_tol,
                         self.L, self.V], float)

    def _evaluate(self):
        O, R = np.empty((1, 2)), np.zeros((1, 3 + self.extra_size))
        mass_evaluate(self.state_row()[None, :], self._instance_row(), O, R)
        return O[0], bool(R[0, 1])

    # ------------------------------------------------------------------ dynamics
    def simulate(self, state, force, dt):
        """The env's integrator on an arbitrary state (used by the oracle's prediction)."""
        return np.array(step_mass(float(state[0]), float(state[1]), float(force), dt,
                                  self._m, self._fr, self._k, self._c))

    def _step(self, action):
        a = self._unit_action(action, 1)
        if self._pm is None:
            obs, reward, success, _, extra = self._advance(a)
            f = float(extra[0])
        else:  # the independent engine
            lo, hi = self.system.force_limits
            f = lo + 0.5 * (a[0] + 1.0) * (hi - lo)
            self._set_state_row(np.array(self._pm.step(f, self.dt), float))
            self.time += self.dt
            base, success = self._evaluate()
            obs, reward = self._obs_from(base), -self.dt
        if self.render_mode == "human":
            self.render()
        return obs, reward, bool(success), False, self._info(success, f)

    def param_observation(self) -> list:
        """The instance's parameters as observed (``observe_params``): distance / L, mu,
        damping / 0.5; with the ``"workspace"`` preset also mass / 5, the force limits as
        accelerations over 20 m/s^2 and the stiffness over 2 m."""
        s = self.system
        o = [s.distance / self.L, s.mu, s.damping / 0.5]
        if self.preset == "workspace":
            lo, hi = s.force_limits
            o += [s.mass / 5.0, lo / (20.0 * s.mass), hi / (20.0 * s.mass), s.stiffness / (2.0 * s.mass)]
        return o

    def _obs(self):
        return self._obs_from(self._evaluate()[0])

    def _info(self, success, force=0.0):
        return {"time": self.time, "is_success": bool(success), "x": self._xv[0], "xd": self._xv[1],
                "force": float(force)}

    goal_dims = 2  # (x - distance) / L, xd / V
    position_dims = 1

    @property
    def goal_tolerances(self) -> np.ndarray:
        return np.array([self.pos_tol / self.L, self.vel_tol / self.V])

    def final_errors(self) -> dict:
        return {"position_error": float(self._xv[0] - self.distance), "velocity_error": float(self._xv[1])}

    def _solve_optimal(self):
        return solve(self.system, segments=400)

    # ------------------------------------------------------------------ drawing
    def _draw(self, pygame, surf, W, H):
        d = self.distance
        lo, hi = min(0.0, d), max(0.0, d)
        span = (hi - lo) or 1.0
        X = lambda x: int(40 + (W - 80) * (x - lo) / span)
        yg = int(0.7 * H)
        pygame.draw.line(surf, (0, 0, 0), (20, yg), (W - 20, yg), 2)
        pygame.draw.line(surf, (0, 160, 0), (X(d), yg - 60), (X(d), yg + 10), 3)
        try:
            ref = self.optimal()
            xr = float(ref.state(min(self.time, ref.t_f))[0][0]) if ref.success else None
        except Exception:  # pragma: no cover - drawing never breaks an episode
            xr = None
        pygame.draw.rect(surf, (200, 60, 60), pygame.Rect(X(self.state[0]) - 15, yg - 30, 30, 30))
        if xr is not None:  # the ghost on top, as an outline: visible where it coincides
            pygame.draw.rect(surf, ghost_color(), pygame.Rect(X(xr) - 15, yg - 30, 30, 30), 3)
