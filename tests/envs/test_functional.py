"""The JAX envs (envs.functional) equal the numba envs step for step, float64, to rounding.

Two levels: the transition of one row on random states, actions and instances drawn here
(friction, damping, spring on and off; every observation option of the arm; friction and
drag of the bead), and whole episodes of random actions through the Gymnasium env and the
JAX env on the same instances (rewards, terminations, truncations, observations, states).
"""

import math

import numpy as np
import pytest

jax = pytest.importorskip("jax")
jax.config.update("jax_enable_x64", True)
import gymnasium as gym  # noqa: E402
import jax.numpy as jnp  # noqa: E402

import envs  # noqa: E402,F401
from envs import functional as F  # noqa: E402
from envs.functional import bead as jbead, mass as jmass, two_link as jarm  # noqa: E402
from envs.brachistochrone import bead_transition  # noqa: E402
from envs.sliding_mass import mass_transition  # noqa: E402
from envs.two_link import arm_transition  # noqa: E402


def _rows(transition, S, P, A, dt, n_obs, n_r):
    S = S.copy()
    O, R = np.empty((len(S), n_obs)), np.zeros((len(S), n_r))
    transition(S, P, A, dt, O, R)
    return S, O, R


def _close(a, b, rtol, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    err = np.abs(a - b) / (1.0 + np.abs(b))
    assert np.all(err <= rtol), f"{what}: worst {err.max():.3g} at {np.unravel_index(err.argmax(), err.shape)}"


def test_mass_transition_equals_numba():
    rng = np.random.default_rng(7)
    n = 3000
    on = lambda p: rng.random(n) < p  # noqa: E731
    m = rng.uniform(0.3, 5, n)
    c, k = on(0.5) * rng.uniform(0, 2, n) * m, on(0.5) * np.exp(rng.uniform(-2, 3.7, n)) * m  # k/m up to 40: stiff springs swing
    fr = on(0.7) * rng.uniform(0, 0.5, n) * 9.81 * m
    lo, hi = -rng.uniform(2, 20, n) * m, rng.uniform(2, 20, n) * m
    d = rng.uniform(-10, 10, n)
    P = np.stack([m, c, k, fr, lo, hi, d, 1e-3 * np.ones(n), 1e-2 * np.ones(n), 10 * np.ones(n), 14 * np.ones(n)], 1)
    # states at rest (stick or break away), moving slowly (stops within the step), moving fast
    S = np.stack([rng.uniform(-10, 10, n), rng.choice([0.0, 1.0, 1.0], n) * rng.normal(0, 1, n) ** 3], 1)
    A = rng.uniform(-1.2, 1.2, (n, 1)).clip(-1, 1)
    for dt in (0.02, 0.3, 3.0):  # 3 s: a spring swings the mass through several stops in one step
        S1, O1, R1 = _rows(mass_transition, S, P, A, dt, 2, 4)
        step = jax.jit(jax.vmap(lambda s, p, a: jmass.transition(s, p, a, dt, True)))
        S2, O2, R2 = step(jnp.asarray(S), jnp.asarray(P), jnp.asarray(A))
        # both locate each stop to 1e-12 dt (their root tolerance), a few stops a step at 3 s
        tol = 1e-11 if dt < 1 else 1e-10
        _close(S2, S1, tol, f"state dt={dt}")
        _close(O2, O1, tol, f"observation dt={dt}")
        assert np.array_equal(np.asarray(R2[1]), R1[:, 1].astype(bool))
        _close(R2[3], R1[:, 3], 1e-14, "force")
        # the events were exercised: some rows stopped, some stuck
        assert (S1[:, 1] == 0).sum() > 100 and ((S1[:, 1] == 0) & (S[:, 1] != 0)).sum() > 20


def test_mass_without_spring_needs_no_expm():
    rng = np.random.default_rng(8)
    n = 500
    m = rng.uniform(0.3, 5, n)
    P = np.stack([m, rng.uniform(0, 2, n) * m, np.zeros(n), rng.uniform(0, 0.5, n) * 9.81 * m, -10 * m, 10 * m,
                  5 * np.ones(n), 1e-3 * np.ones(n), 1e-2 * np.ones(n), 10 * np.ones(n), 14 * np.ones(n)], 1)
    S = np.stack([rng.uniform(-10, 10, n), rng.normal(0, 2, n)], 1)
    A = rng.uniform(-1, 1, (n, 1))
    S1, _, _ = _rows(mass_transition, S, P, A, 0.02, 2, 4)
    S2, _, _ = jax.vmap(lambda s, p, a: jmass.transition(s, p, a, 0.02, False))(S, P, A)
    _close(S2, S1, 1e-13, "state")


def _arm_rows(rng, n, bounds):
    m1, m2 = rng.uniform(0.5, 2, n), rng.uniform(0.5, 2, n)
    l1, l2 = rng.uniform(0.5, 1.5, n), rng.uniform(0.5, 1.5, n)
    lo0, lo1 = -rng.uniform(40, 150, n), -rng.uniform(40, 150, n)
    hi0, hi1 = rng.uniform(40, 150, n), rng.uniform(40, 150, n)
    ab = rng.uniform(-1.5, 1.5, (n, 4))
    L = np.hypot(ab[:, 2] - ab[:, 0], ab[:, 3] - ab[:, 1])
    P = np.stack([m1, m2, l1, l2, 9.81 * np.ones(n), lo0, hi0, lo1, hi1, ab[:, 0], ab[:, 1], ab[:, 2], ab[:, 3],
                  rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), L, 0.05 * np.ones(n), 1e-3 * np.ones(n),
                  0.05 * np.ones(n), 4 * np.ones(n), float(bounds) * np.ones(n)], 1)
    S = np.stack([rng.uniform(-3, 3, n), rng.uniform(0.2, 2.9, n) * rng.choice([-1, 1], n),
                  rng.normal(0, 3, n), rng.normal(0, 3, n)], 1)
    return S, P, rng.uniform(-1, 1, (n, 2))


@pytest.mark.parametrize("line,bounds", [(False, False), (True, False), (False, True), (True, True)])
def test_arm_transition_equals_numba(line, bounds):
    rng = np.random.default_rng(11 + 2 * line + bounds)
    S, P, A = _arm_rows(rng, 2000, bounds)
    n_obs = (10 if line else 6) + (2 if bounds else 0)
    S1, O1, R1 = _rows(arm_transition, S, P, A, 0.005, n_obs, 7)
    step = jax.jit(jax.vmap(lambda s, p, a: jarm.transition(s, p, a, 0.005, 4, line, bounds)))
    S2, O2, R2 = step(S, P, A)
    _close(S2, S1, 1e-12, "state")
    _close(O2, O1, 1e-9, "observation")  # the bounds' signed logs of accelerations ~1e3
    assert np.array_equal(np.asarray(R2[2]), R1[:, 2].astype(bool)), "failure"
    assert np.array_equal(np.asarray(R2[1]), R1[:, 1].astype(bool)), "success"
    _close(np.stack(R2[3:]), R1[:, 3:].T, 1e-12, "tip and torques")
    assert 0 < R1[:, 2].sum() < len(S), "both sides of the tube were drawn"


@pytest.mark.parametrize("drag,compiled", [(False, False), (False, True), (True, True)])
def test_bead_transition_equals_numba(drag, compiled):
    """Rows with and without drag; ``compiled`` the static flag (False: the drag-free motion and
    the closed-form arrival alone; True: both motions, chosen per row)."""
    rng = np.random.default_rng(21 + drag)
    n = 3000
    bx, by = rng.uniform(0.3, 2.5, n), rng.uniform(-1.5, 0.9, n)
    dist = np.hypot(bx, by - 1.0)
    P = np.stack([10 * np.ones(n), (rng.random(n) < 0.6) * rng.uniform(0, 0.3, n),
                  drag * rng.uniform(0, 0.5, n), drag * rng.uniform(0, 0.5, n), bx, by, dist,
                  np.sqrt(20 * dist), 5e-3 * np.ones(n)], 1)
    # near B (success inside the step) and far from it; at rest and moving
    near = rng.random(n) < 0.3
    x = np.where(near, bx - rng.uniform(0, 0.06, n), rng.uniform(0, 2.5, n))
    y = np.where(near, by + rng.uniform(-0.03, 0.03, n), rng.uniform(-1.5, 1.0, n))
    S = np.stack([x, y, (rng.random(n) < 0.8) * rng.uniform(0, 5, n)], 1)
    A = rng.uniform(-1, 1, (n, 1))
    S1, O1, R1 = _rows(bead_transition, S, P, A, 0.01, 3, 4)
    S2, O2, R2 = jax.jit(jax.vmap(lambda s, p, a: jbead.transition(s, p, a, 0.01, compiled)))(S, P, A)
    _close(S2, S1, 1e-12, "state")
    _close(O2, O1, 1e-12, "observation")
    assert np.array_equal(np.asarray(R2[1]), R1[:, 1].astype(bool)), "success"
    assert np.array_equal(np.asarray(R2[2]), R1[:, 2].astype(bool)), "failure"
    _close(R2[0], R1[:, 0], 1e-12, "elapsed")
    assert R1[:, 1].sum() > 20, "arrivals within the step were drawn"


@pytest.mark.parametrize("dt,drag", [(0.01, False), (0.4, False), (0.01, True), (0.4, True)])
def test_bead_arrivals_of_every_kind(dt, drag):
    """B placed on the step's own chord: arrivals on the way down, decelerating uphill to a
    stop, sliding back from rest, held by friction (no motion: no arrival but at the start), and
    with B at the start; the arrival time (closed form without drag, bisection with it) equals
    the numba env's bisection."""
    from ftsolver.bead import bead_step

    rng = np.random.default_rng(5 + int(100 * dt) + drag)
    n = 3000
    mu = (rng.random(n) < 0.7) * rng.uniform(0, 0.5, n)
    c1, c2 = drag * rng.uniform(0, 0.5, n), drag * rng.uniform(0, 0.5, n)
    h = rng.uniform(-1, 1, n) * np.pi / 2
    v0 = (rng.random(n) < 0.6) * rng.uniform(0, 4, n)
    x0, y0 = rng.uniform(0, 1, n), rng.uniform(0, 1, n)
    w = np.where(rng.random(n) < 0.05, 0.0, rng.uniform(0, 1, n))
    bx, by = np.empty(n), np.empty(n)
    for i in range(n):
        x1, y1, _, _ = bead_step(x0[i], y0[i], v0[i], h[i], dt, 10.0, mu[i], c1[i], c2[i])
        bx[i], by[i] = x0[i] + w[i] * (x1 - x0[i]), y0[i] + w[i] * (y1 - y0[i])
    dist = np.hypot(bx, by - 1.0) + 0.1
    P = np.stack([10 * np.ones(n), mu, c1, c2, bx, by, dist, np.sqrt(20 * dist),
                  1e-3 * np.ones(n)], 1)
    S = np.stack([x0, y0, v0], 1)
    A = (h / (np.pi / 2))[:, None]
    S1, _, R1 = _rows(bead_transition, S, P, A, dt, 3, 4)
    S2, _, R2 = jax.jit(jax.vmap(lambda s, p, a: jbead.transition(s, p, a, dt, drag)))(S, P, A)
    _close(S2, S1, 1e-12, "state")
    assert np.array_equal(np.asarray(R2[1]), R1[:, 1].astype(bool)), "success"
    ok = R1[:, 1].astype(bool)
    assert ok.mean() > 0.9
    _close(np.asarray(R2[0])[ok] / dt, R1[ok, 0] / dt, 1e-13, "elapsed")
    back = ok & (S1[:, 2] < 0)
    assert back.sum() > 50, "slides back down the chute were drawn"
    if not drag and dt > 0.1:  # (RK4 with drag stops nowhere exactly)
        assert (ok & (v0 > 0) & (np.abs(S1[:, 2]) < 1e-12)).sum() > 20, "stops within the step"


CASES = [
    ("ftgym/SlidingMass-v0", {}),
    ("ftgym/SlidingMass-v0", {"mu": 0.3, "damping": 0.2, "stiffness": 0.5, "distance": 4.0}),
    ("ftgym/SlidingMass-v0", {"task_distribution": "workspace"}),
    ("ftgym/SlidingMass-v0", {"task_distribution": "chapter"}),
    ("ftgym/TwoLinkLine-v0", {}),
    ("ftgym/TwoLinkLine-v0", {"observe_line": True, "observe_bounds": True, "task_distribution": "workspace"}),
    ("ftgym/TwoLinkLine-v0", {"task_distribution": "chapter", "substeps": 2}),
    ("ftgym/TwoLinkLine-v0", {"control": "path"}),
    ("ftgym/TwoLinkLine-v0", {"control": "path", "observe_bounds": True, "task_distribution": "workspace"}),
    ("ftgym/TwoLinkLine-v0", {"control": "path", "start": (1.9, 0.0), "end": (0.5, 0.0)}),
    ("ftgym/Brachistochrone-v0", {}),
    ("ftgym/Brachistochrone-v0", {"mu": 0.1, "drag_linear": 0.3, "drag_quadratic": 0.2}),
    ("ftgym/Brachistochrone-v0", {"task_distribution": "workspace"}),
]


def _policy(rng, n_act, kind):
    """Random actions with a bias that drifts: episodes that reach the goal, fail and time out."""
    bias = rng.uniform(-1, 1, n_act)
    return lambda t: np.clip(bias + 0.7 * rng.normal(size=n_act) if kind != "bead" else
                             bias * 0.5 - 0.3 + 0.2 * rng.normal(size=n_act), -1, 1)


@pytest.mark.parametrize("env_id,kw", CASES)
def test_episodes_equal_gymnasium(env_id, kw):
    seeds = [3, 50, 401]
    env, params = F.make(env_id, seeds=seeds, **kw)
    step = jax.jit(env.step_env)
    g = gym.make(env_id, **kw)
    rng = np.random.default_rng(5)
    kinds = set()
    for i, seed in enumerate(seeds):
        obs_g, _ = g.reset(seed=seed)
        obs_j, st = env.reset_to(i, params)
        _close(obs_j, obs_g, 1e-6, "reset observation")
        act = _policy(rng, env.n_act, env.kind)
        for t in range(2000):
            a = act(t).astype(np.float32)
            obs_g, r_g, term, trunc, info = g.step(a)
            obs_j, st, r_j, done, inf = step(jax.random.PRNGKey(0), st, jnp.asarray(a), params)
            _close(obs_j, obs_g, 2e-6, f"observation, step {t}")
            u = g.unwrapped
            want = u.path_state if getattr(u, "control", "torque") == "path" else u.state_row()
            _close(st.s, want, 1e-9, f"state, step {t}")
            assert math.isclose(float(r_j), r_g, rel_tol=1e-9, abs_tol=1e-12), (t, float(r_j), r_g)
            assert bool(done) == (term or trunc) and bool(inf["truncated"]) == trunc, t
            if term or trunc:
                kinds.add("success" if info.get("is_success") else "truncated" if trunc else "failure")
                break
    assert kinds, "episodes ended"


def test_pool_draws_instances_uniformly_and_autoresets():
    env, params = F.make("ftgym/SlidingMass-v0", seeds=range(8), task_distribution="chapter")
    assert params.instances.size == 8
    keys = jax.random.split(jax.random.PRNGKey(0), 4000)
    _, st = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    counts = np.bincount(np.asarray(st.index), minlength=8)
    assert counts.min() > 400, counts
    # an episode that ends restarts at rest on a drawn instance (gymnax's auto-reset)
    obs, st = env.reset(jax.random.PRNGKey(1), params)
    for _ in range(600):
        obs, st, r, done, info = env.step(jax.random.PRNGKey(2), st, jnp.ones(1), params)
        if bool(done):
            break
    assert bool(done) and int(st.time) == 0 and float(st.t) == 0.0 and float(st.s[1]) == 0.0


def test_goal_scale_and_bad_arguments():
    env, params = F.make("ftgym/SlidingMass-v0")
    P = np.asarray(env._row(params.replace(goal_scale=10.0), 0))
    P0 = np.asarray(params.instances.P[0])
    assert P[7] == 10 * P0[7] and P[8] == 10 * P0[8] and P[6] == P0[6]
    with pytest.raises(ValueError, match="physics='pymunk'"):
        F.make("ftgym/SlidingMass-v0", physics="pymunk")
    with pytest.raises(ValueError, match="env_id"):
        F.make("CartPole-v1")
    with pytest.raises(ValueError, match="exploring_starts"):
        F.make("ftgym/TwoLinkLine-v0", exploring_starts=0.5)
    with pytest.raises(ValueError, match="holds 1 to 4096"):  # checked before a seed is read
        F.make("ftgym/TwoLinkLine-v0", control="path", seeds=range(10**12))
    with pytest.raises(ValueError, match="holds 1 to"):
        F.make("ftgym/SlidingMass-v0", seeds=[])
