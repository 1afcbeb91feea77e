"""The clairvoyant lower bound on the sliding mass under action noise (baselines.noise_bound):
its motions replayed through the env itself, its count against the solver's continuous
optimum, and the oracle never below it on the same noise path."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from baselines import OraclePolicy
from baselines.evaluate import run_episode
from baselines.noise_bound import ClairvoyantMass, noise_path
from envs.wrappers import ActionNoise

ENV = "ftgym/SlidingMass-v0"
SIGMA = 0.05


def _instance(preset, seed):
    env = gym.make(ENV, task_distribution=preset)
    env.reset(seed=seed)
    return env, ClairvoyantMass(env)


def _replay(env_id, preset, seed, actions, sigma):
    """Steps of the env (noisy if sigma) under the given actions: the step that first arrives, or None."""
    env = gym.make(env_id, task_distribution=preset)
    if sigma:
        env = ActionNoise(env, sigma)
    env.reset(seed=seed)
    for t, a in enumerate(actions):
        *_, term, trunc, info = env.step(np.array([a], np.float32))
        if term:
            return t + 1 if info["is_success"] else None
        if trunc:
            return None
    return None


def _actions(cv, u, forces, noise):
    """The actions whose noisy application is the given env-frame forces (None where a force
    was the relaxation's balancing one, beyond what the actuator gives)."""
    lo, hi = u.system.force_limits
    a = 2.0 * (np.asarray(forces) - lo) / (hi - lo) - 1.0 - noise[:len(forces)]
    return None if np.any(np.abs(a) > 1.0 + 1e-6) else np.clip(a, -1.0, 1.0)


SEEDS = [("chapter", s) for s in np.random.default_rng(41).integers(0, 10**6, 4)] + \
        [("workspace", s) for s in np.random.default_rng(42).integers(0, 10**6, 4)]


@pytest.mark.parametrize("preset,seed", SEEDS)
def test_clean_count_is_a_real_motion_and_brackets_the_continuous_optimum(preset, seed):
    env, cv = _instance(preset, int(seed))
    u = env.unwrapped
    t_opt = u.optimal().t_f
    lowest = max(2, int(0.985 * t_opt / u.dt))  # ruled out by the continuous optimum
    f_lo, f_hi = cv.force_bounds(np.zeros(cv.max_steps))
    assert cv.feasible(lowest, f_lo, f_hi) is None
    N0, forces = cv.steps(np.zeros(cv.max_steps), start=lowest)
    # the programme's motion (with a little room in the goal set for the float32 actions), played
    # by the env's own step from the actions: it arrives at its step count, one of N0's or the next
    Ns, fs = cv.steps(np.zeros(cv.max_steps), start=N0, shrink=0.02)
    assert Ns in (N0, N0 + 1)
    acts = _actions(cv, u, cv.env_forces(fs), np.zeros(cv.max_steps))
    assert acts is not None  # clean, every force is the actuator's
    assert _replay(ENV, preset, int(seed), acts, 0.0) == Ns
    # no step count is shorter (the search went up from an infeasible one)
    assert cv.feasible(N0 - 1, f_lo, f_hi) is None
    # the solver's continuous optimum: piecewise-constant forces do no better than any force,
    # except for what stopping at the tolerance saves (< 1 %, the env docstring), and the clean
    # oracle's discrete motion is one of the programme's
    assert N0 * u.dt >= 0.99 * t_opt - 1e-9
    clean = run_episode(env, OraclePolicy(env), seed=int(seed))
    assert clean["is_success"] and N0 <= round(clean["time"] / u.dt)


@pytest.mark.parametrize("preset,seed", SEEDS[::2])
def test_noisy_count_replays_through_the_wrapper_and_the_oracle_never_beats_it(preset, seed):
    seed = int(seed)
    env, cv = _instance(preset, seed)
    u = env.unwrapped
    N0, _ = cv.steps(np.zeros(cv.max_steps), start=max(2, int(0.985 * u.optimal().t_f / u.dt)))
    noise = noise_path(seed, SIGMA, cv.max_steps)
    N, forces = cv.steps(noise, start=N0)
    assert N >= N0  # noise only narrows the applied range
    Ns, fs = cv.steps(noise, start=N, shrink=0.02)
    acts = _actions(cv, u, cv.env_forces(fs), noise)
    if acts is not None:  # the wrapper draws exactly that path: the motion arrives at its step
        assert _replay(ENV, preset, seed, acts, SIGMA) == Ns
    noisy = ActionNoise(gym.make(ENV, task_distribution=preset), SIGMA)
    ep = run_episode(noisy, OraclePolicy(noisy), seed=seed)
    assert ep["is_success"] and round(ep["time"] / u.dt) >= N


def test_noise_path_is_the_wrappers():
    env = ActionNoise(gym.make(ENV), SIGMA)
    env.reset(seed=7)
    drawn = np.array([env.action(np.array([0.0], np.float32))[0] for _ in range(30)], float)
    np.testing.assert_allclose(drawn, np.clip(noise_path(7, SIGMA, 30), -1, 1), atol=1e-7)


def test_bad_input():
    with pytest.raises(ValueError, match="a SlidingMass env"):
        ClairvoyantMass(gym.make("ftgym/Brachistochrone-v0"))
    env = gym.make(ENV)
    env.reset(seed=0)
    env.step(np.array([1.0], np.float32))
    with pytest.raises(ValueError, match="reset it"):
        ClairvoyantMass(env)
    env.reset(seed=0)
    cv = ClairvoyantMass(env)
    with pytest.raises(ValueError, match="one per step"):
        cv.steps(np.zeros(3))
    with pytest.raises(ValueError, match="NaN or inf"):
        cv.steps(np.full(cv.max_steps, np.nan))
    with pytest.raises(ValueError, match="shrink=1.5"):
        cv.steps(np.zeros(cv.max_steps), shrink=1.5)
    pm = gym.make(ENV, physics="pymunk")
    pm.reset(seed=0)
    with pytest.raises(ValueError, match="physics='analytic'"):
        ClairvoyantMass(pm)
