"""The environments: API checks, physics against independent integrations, and the
oracle replay (the env and the solver agree)."""

import math
import os
import pickle
import warnings

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import envs
from envs.base import TIME_FIT
from baselines import OraclePolicy, SwitchingCurvePolicy

IDS = list(envs.ENV_IDS)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("render_mode", [None, "rgb_array", "human"])
def test_gymnasium_check_env_without_warnings(env_id, render_mode):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, render_mode=render_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id):
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id).unwrapped, warn=True)


def test_make_with_module_prefix():
    env = gym.make("envs:ftgym/SlidingMass-v0")
    assert env.spec.max_episode_steps == 500


@pytest.mark.parametrize("env_id", IDS)
def test_determinism_under_a_seed_and_pickling(env_id):
    def rollout(env, seed):
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(30):
            obs, r, te, tr, _ = env.step(env.action_space.sample())
            out.append(obs)
            if te or tr:
                break
        return np.array(out)

    kw = {"randomize": True}
    a = rollout(gym.make(env_id, **kw), 3)
    b = rollout(gym.make(env_id, **kw), 3)
    np.testing.assert_array_equal(a, b)
    env = gym.make(env_id, **kw)
    env.reset(seed=5)
    env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    act = env.action_space.sample()
    np.testing.assert_array_equal(env.step(act)[0], clone.step(act)[0])


@pytest.mark.parametrize("env_id", IDS)
def test_bad_actions(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    n = env.action_space.shape[0]
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.full(n, np.nan))
    obs, *_ = env.step(np.full(n, 7.0))  # clipped, not an error
    assert env.observation_space.contains(obs)


def test_rgb_array_shows_something():
    env = gym.make("ftgym/TwoLinkLine-v0", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (400, 600, 3) and img.std() > 5


@pytest.mark.parametrize("env_id", IDS)
def test_frames_show_the_time_and_each_actuators_share_of_its_range(env_id):
    """The HUD: elapsed time and t_opt as text (top left), one bar per actuator (top right)
    filled from its middle towards the used share of the range: right for +1, left for -1,
    red when saturated, blue inside."""
    env = gym.make(env_id, render_mode="rgb_array")
    u = env.unwrapped
    n = u.actuator_limits.shape[0]
    bars = {}
    for a in (1.0, -1.0, 0.5):
        env.reset(seed=0)
        env.step(np.full(env.action_space.shape, a, np.float32))
        bars[a] = env.render()[11:19, 600 - 190:600 - 40]  # the first actuator's bar, inside its outline
    left, right = slice(5, 70), slice(80, 145)
    red = lambda img: (img[..., 0] > 150) & (img[..., 1] < 80)  # noqa: E731
    blue = lambda img: (img[..., 2] > 150) & (img[..., 0] < 100)  # noqa: E731
    assert red(bars[1.0][:, right]).mean() > 0.9 and red(bars[1.0][:, left]).mean() < 0.05
    assert red(bars[-1.0][:, left]).mean() > 0.9 and red(bars[-1.0][:, right]).mean() < 0.05
    if env_id != "ftgym/Brachistochrone-v0":  # the bead's heading action is the share itself
        assert blue(bars[0.5][:, 80:110]).mean() > 0.9 and blue(bars[0.5][:, 120:145]).mean() < 0.05
    img = env.render()
    assert img[5:25, 10:250].std() > 20  # the time line
    assert n == 1 or env.render()[29:37, 600 - 190:600 - 40].std() > 20  # the second bar


def test_action_maps_onto_asymmetric_limits():
    env = gym.make("ftgym/SlidingMass-v0", force_limits=(-4.0, 10.0)).unwrapped
    env.reset(seed=0)
    *_, info = env.step([-1.0])
    assert info["force"] == -4.0
    *_, info = env.step([0.0])
    assert info["force"] == 3.0


# ---------------------------------------------------------------- physics
def mass_ode(m, c, k, mu, g, f):
    def rhs(t, y):
        x, v = y
        return [v, (f - c * v - k * x - mu * m * g * np.sign(v)) / m]
    return rhs


def test_mass_physics_matches_solve_ivp_with_stick_slip():
    """An open-loop force sequence that pushes, brakes to a stop, and holds below the
    friction: the exact stepping against solve_ivp with events for the stops."""
    kw = dict(mass=1.5, force_limits=(-10.0, 10.0), mu=0.3, damping=0.4, stiffness=0.8)
    env = gym.make("ftgym/SlidingMass-v0", **kw).unwrapped
    env.reset(seed=0)
    forces = [10.0] * 40 + [-10.0] * 30 + [2.0] * 20 + [-8.0] * 10
    y = np.zeros(2)
    for f in forces:
        env.step(env.force_to_action([f], env.actuator_limits))
        # reference: integrate with a stop event; at rest, stick while |f - kx| <= mu m g
        t0, t_end = 0.0, env.dt
        for _ in range(5):
            if y[1] == 0.0 and abs(f - kw["stiffness"] * y[0]) <= kw["mu"] * kw["mass"] * 9.81:
                break
            if y[1] == 0.0:
                y = y + np.array([0.0, 1e-14 * np.sign(f - kw["stiffness"] * y[0])])
            stop = lambda t, s: s[1]
            stop.terminal = True
            sol = solve_ivp(mass_ode(kw["mass"], kw["damping"], kw["stiffness"], kw["mu"], 9.81, f),
                            (t0, t_end), y, rtol=1e-12, atol=1e-13, events=stop)
            y = sol.y[:, -1].copy()
            if sol.status == 1:
                y[1] = 0.0
                t0 = sol.t[-1]
            else:
                break
        np.testing.assert_allclose(env.state, y, rtol=1e-6, atol=1e-8)


def arm_lagrangian_rhs(m1, m2, l1, l2, g, tau):
    """2R tip masses, equations derived here from L = T - V (mass matrix, Coriolis by
    Christoffel symbols written out by hand), independent of ftsolver.systems."""
    def rhs(t, y):
        th, ph, thd, phd = y
        c2, s2 = math.cos(ph), math.sin(ph)
        M11 = (m1 + m2) * l1**2 + m2 * l2**2 + 2 * m2 * l1 * l2 * c2
        M12 = m2 * l2**2 + m2 * l1 * l2 * c2
        M22 = m2 * l2**2
        # dT/dq terms: dM11/dph = -2 m2 l1 l2 s2, dM12/dph = -m2 l1 l2 s2
        c_th = -2 * m2 * l1 * l2 * s2 * thd * phd - m2 * l1 * l2 * s2 * phd**2
        c_ph = m2 * l1 * l2 * s2 * thd**2
        # V = g (m1 l1 sin th + m2 (l1 sin th + l2 sin(th+ph)))
        g_th = g * ((m1 + m2) * l1 * math.cos(th) + m2 * l2 * math.cos(th + ph))
        g_ph = g * m2 * l2 * math.cos(th + ph)
        rhs_ = np.array([tau[0] - c_th - g_th, tau[1] - c_ph - g_ph])
        acc = np.linalg.solve([[M11, M12], [M12, M22]], rhs_)
        return [thd, phd, acc[0], acc[1]]
    return rhs


def test_arm_physics_matches_solve_ivp():
    env = gym.make("ftgym/TwoLinkLine-v0", line_tol=10.0).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    y = env.state.copy()
    for _ in range(60):
        a = rng.uniform(-1, 1, 2)
        tau = env.action_to_force(a, env.actuator_limits)
        env.step(a)
        y = solve_ivp(arm_lagrangian_rhs(1, 1, 1, 1, 9.81, tau), (0, env.dt), y, rtol=1e-12, atol=1e-12).y[:, -1]
        np.testing.assert_allclose(env.state, y, rtol=1e-6, atol=1e-7)


def test_bead_physics_matches_solve_ivp():
    env = gym.make("ftgym/Brachistochrone-v0", mu=0.1, drag_linear=0.3, drag_quadratic=0.2).unwrapped
    env.reset(seed=0)
    for a in [-0.9] * 10 + [-0.3] * 10:
        x0, y0, v0 = env.state
        env.step([a])
        h = a * math.pi / 2
        rhs = lambda t, s: [s[1], -10 * math.sin(h) - 0.1 * 10 * math.cos(h) * np.sign(s[1]) - 0.3 * s[1] - 0.2 * s[1] * abs(s[1])]
        sol = solve_ivp(rhs, (0, env.dt), [0.0, abs(v0)], rtol=1e-12, atol=1e-13)
        s, v = sol.y[:, -1]
        np.testing.assert_allclose(env.state, [x0 + s * math.cos(h), y0 + s * math.sin(h), v], rtol=1e-6, atol=1e-8)


# ---------------------------------------------------------------- the oracle
def play(env, policy, seed=0):
    obs, _ = env.reset(seed=seed)
    while True:
        a, _ = policy.predict(obs)
        obs, r, te, tr, info = env.step(a)
        if te or tr:
            return info


@pytest.mark.parametrize(
    "env_id,kw",
    [
        ("ftgym/SlidingMass-v0", {}),
        ("ftgym/SlidingMass-v0", {"mu": 0.3}),
        ("ftgym/SlidingMass-v0", {"mu": 0.2, "damping": 0.3, "stiffness": 0.5, "force_limits": (-8.0, 10.0)}),
        ("ftgym/TwoLinkLine-v0", {}),
        ("ftgym/TwoLinkLine-v0", {"start": (1.9, 0.0), "end": (0.5, 0.0), "elbow": "down"}),
        ("ftgym/TwoLinkLine-v0", {"control": "path"}),
        ("ftgym/TwoLinkLine-v0", {"control": "path", "start": (1.9, 0.0), "end": (0.5, 0.0)}),
        ("ftgym/Brachistochrone-v0", {}),
    ],
)
def test_oracle_replay_reaches_the_goal_near_the_optimal_time(env_id, kw):
    env = gym.make(env_id, **kw)
    info = play(env, OraclePolicy(env))
    u = env.unwrapped
    t_opt = u.optimal().t_f
    assert info["is_success"]
    assert info["time"] <= 1.02 * t_opt + 2 * u.dt
    assert info["time"] >= 0.99 * t_opt  # the tolerance set saves less than 1 %


@pytest.mark.parametrize("env_id,kw", [("ftgym/SlidingMass-v0", {}), ("ftgym/TwoLinkLine-v0", {}),
                                       ("ftgym/TwoLinkLine-v0", {"control": "path"}),
                                       ("ftgym/Brachistochrone-v0", {})])
def test_oracle_replay_on_randomized_instances(env_id, kw):
    env = gym.make(env_id, randomize=True, **kw)
    pol = OraclePolicy(env)
    for seed in range(4):
        info = play(env, pol, seed)
        t_opt = env.unwrapped.optimal().t_f
        assert info["is_success"], seed
        assert info["time"] <= 1.02 * t_opt + 2 * env.unwrapped.dt, seed


def test_switching_curve_law():
    for mu in (0.0, 0.3):
        env = gym.make("ftgym/SlidingMass-v0", mu=mu)
        info = play(env, SwitchingCurvePolicy(env))
        t_opt = env.unwrapped.optimal().t_f
        assert info["is_success"] and info["time"] <= 1.02 * t_opt + 2 * env.unwrapped.dt


def test_mass_tolerance_saves_less_than_one_percent():
    """From any state in the tolerance set the frictionless goal is reachable within
    the documented 0.76 % of t_f: double-integrator time-to-go, derived here."""
    env = gym.make("ftgym/SlidingMass-v0").unwrapped
    env.reset(seed=0)
    a = 10.0
    worst = 0.0
    for e in np.linspace(-env.pos_tol, env.pos_tol, 21):
        for v in np.linspace(-env.vel_tol, env.vel_tol, 21):
            # time-optimal bang-bang to the origin from (e, v): T = v/a + 2 sqrt(e/a + v^2/(2a^2)) (one side)
            T = min(t for t in (
                (-v / a + 2 * math.sqrt(max(-e / a + v * v / (2 * a * a), 0.0))) if -e / a + v * v / (2 * a * a) >= 0 else math.inf,
                (v / a + 2 * math.sqrt(max(e / a + v * v / (2 * a * a), 0.0))) if e / a + v * v / (2 * a * a) >= 0 else math.inf,
            ) if t >= 0)
            worst = max(worst, T)
    assert worst / env.optimal().t_f < 0.01


def test_two_link_tolerance_entered_late_on_the_optimum():
    env = gym.make("ftgym/TwoLinkLine-v0").unwrapped
    env.reset(seed=0)
    ref = env.optimal()
    t = np.linspace(0, ref.t_f, 20001)
    q, qd = ref.state(t)
    tip = env.arm.forward_kinematics(q)
    inside = (np.linalg.norm(tip - env.end, axis=1) <= env.pos_tol) & (np.abs(qd).max(axis=1) <= env.vel_tol)
    t_enter = t[np.argmax(inside)]
    assert (ref.t_f - t_enter) / ref.t_f < 0.01


def test_bad_env_arguments():
    with pytest.raises(ValueError, match="dt=-1"):
        gym.make("ftgym/SlidingMass-v0", dt=-1)
    with pytest.raises(ValueError, match="control='joint'"):
        gym.make("ftgym/TwoLinkLine-v0", control="joint")
    with pytest.raises(ValueError, match="outside the workspace"):
        gym.make("ftgym/TwoLinkLine-v0", start=(3.0, 0.0))
    with pytest.raises(ValueError, match="not reachable"):
        gym.make("ftgym/Brachistochrone-v0", b=(1.0, 2.0))
    with pytest.raises(ValueError, match="unknown parameter 'color'"):
        gym.make("ftgym/SlidingMass-v0", task_distribution={"color": (0, 1)})


# ---------------------------------------------------------------- pymunk: independent physics
@pytest.mark.parametrize("kw", [{}, {"mu": 0.3}, {"mu": 0.2, "damping": 0.4, "stiffness": 0.8}])
def test_pymunk_mass_agrees_with_the_analytic_physics(kw):
    """Same open-loop force sequence; pymunk's contact friction vs the exact stepping:
    within 1e-3 of the travelled distance (measured: 6e-5 without friction, 4e-4 with)."""
    a = gym.make("ftgym/SlidingMass-v0", **kw).unwrapped
    b = gym.make("ftgym/SlidingMass-v0", physics="pymunk", **kw).unwrapped
    a.reset(seed=0)
    b.reset(seed=0)
    with warnings.catch_warnings():  # the physics runs on past the goal on purpose
        warnings.filterwarnings("ignore", message=".*already returned terminated")
        for f in [10.0] * 50 + [-10.0] * 50 + [3.0] * 20:
            act = a.force_to_action([f], a.actuator_limits)
            a.step(act)
            b.step(act)
    scale = 10.0
    assert abs(a.state[0] - b.state[0]) < 1e-3 * scale
    assert abs(a.state[1] - b.state[1]) < 1e-3 * math.sqrt(scale * 10.0)


def test_pymunk_arm_agrees_with_the_analytic_physics():
    a = gym.make("ftgym/TwoLinkLine-v0", line_tol=10.0).unwrapped
    b = gym.make("ftgym/TwoLinkLine-v0", line_tol=10.0, physics="pymunk").unwrapped
    a.reset(seed=0)
    b.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(80):  # 0.4 s of random torques
        act = rng.uniform(-1, 1, 2)
        a.step(act)
        b.step(act)
        assert np.max(np.abs(a.state - b.state)) < 2e-3  # rad, rad/s (measured 7e-4)


def test_oracle_in_the_pymunk_arm_still_reaches_the_goal():
    env = gym.make("ftgym/TwoLinkLine-v0", physics="pymunk")
    info = play(env, OraclePolicy(env))
    assert info["is_success"]
    assert info["time"] <= 1.05 * env.unwrapped.optimal().t_f + 4 * env.unwrapped.dt


def test_pymunk_bead_on_the_optimal_curve_arrives_at_t_f():
    """A frictionless ball (radius 1 mm) released on static segments along the solver's
    optimal path reaches x_B within 0.5 % of t_f (measured 0.18 %: pymunk loses a little
    speed at every corner), and beats the straight chute."""
    import pymunk
    from ftsolver.brachistochrone import solve_brachistochrone

    def ride(x, y, r=1e-3, dt=1e-5):
        sp = pymunk.Space()
        sp.gravity = (0.0, -10.0)
        sp.collision_slop = 1e-5  # the default 0.1 would be 10 cm here
        for i in range(len(x) - 1):
            seg = pymunk.Segment(sp.static_body, (x[i], y[i]), (x[i + 1], y[i + 1]), 0.0)
            seg.friction = seg.elasticity = 0.0
            sp.add(seg)
        d = np.array([x[1] - x[0], y[1] - y[0]])
        n = np.array([-d[1], d[0]]) / np.linalg.norm(d)
        n = n if n[1] > 0 else -n
        body = pymunk.Body(1e-3, pymunk.moment_for_circle(1e-3, 0, r))
        body.position = tuple(np.array([x[0], y[0]]) + r * n)
        c = pymunk.Circle(body, r)
        c.friction = c.elasticity = 0.0
        sp.add(body, c)
        t = 0.0
        while body.position.x < x[-1] and t < 3.0:
            sp.step(dt)
            t += dt
        return t

    res = solve_brachistochrone(end=(1.0, 0.0), segments=100)
    t = ride(res.x, res.y)
    assert abs(t - res.t_f) / res.t_f < 5e-3
    straight = ride(np.linspace(0, 1, 11), np.linspace(1, 0, 11))
    assert straight > t


@pytest.mark.parametrize("env_id,kw", [("ftgym/SlidingMass-v0", {"physics": "pymunk"}),
                                       ("ftgym/TwoLinkLine-v0", {"physics": "pymunk"})])
def test_pymunk_backends_pass_the_checker(env_id, kw):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, **kw).unwrapped)


def test_record_video(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("ftgym/SlidingMass-v0", render_mode="rgb_array"), str(tmp_path / "videos"),
                      episode_trigger=lambda ep: True, disable_logger=True)
    pol = OraclePolicy(env)
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        obs, r, te, tr, _ = env.step(pol.predict(obs)[0])
        if te or tr:
            break
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def test_docstring_examples_run():
    import doctest

    import envs.brachistochrone
    import envs.robot_path
    import envs.sliding_mass
    import envs.two_link
    import ftsolver

    for mod in (ftsolver, envs.sliding_mass, envs.two_link, envs.brachistochrone, envs.robot_path):
        failed, attempted = doctest.testmod(mod, verbose=False)
        assert failed == 0 and attempted > 0, mod.__name__


@pytest.mark.parametrize("env_id", envs.ENV_IDS)
def test_goal_scale_multiplies_the_tolerances(env_id):
    e1, e10 = gym.make(env_id).unwrapped, gym.make(env_id, goal_scale=10).unwrapped
    for name in ("pos_tol", "vel_tol"):
        if hasattr(e1, name):
            assert getattr(e10, name) == pytest.approx(10 * getattr(e1, name), rel=1e-12)
    for bad in (0, -1.0, float("nan"), "2"):
        with pytest.raises(ValueError, match="goal_scale"):
            gym.make(env_id, goal_scale=bad)


@pytest.mark.parametrize("c", [0.0, 1e-9, 1e-3, 0.4, 5.0])
def test_mass_propagator_closed_form_equals_expm(c):
    """Without a spring the env propagates in closed form: the same numbers as the matrix
    exponential, and the closed-form zero-velocity time is where the velocity vanishes."""
    from scipy.linalg import expm

    from ftsolver.mass import Propagator as _Propagator

    prop = _Propagator(1.3, c, 0.0)
    assert prop.closed_form
    for t in (1e-7, 0.013, 0.02, 0.7):
        E = expm(prop.A * t)
        ref = (E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2])
        np.testing.assert_allclose(prop(t), ref, rtol=1e-12, atol=1e-15)
    v, u = 0.8, -2.5
    t0 = prop.zero_velocity_time(v, u)
    q = prop(t0)
    assert abs(q[3] * v + q[5] * u) < 1e-12
    assert prop.zero_velocity_time(v, 2.5) is None


@pytest.mark.parametrize("k,c", [(1e-8, 0.0), (0.5, 0.0), (2.0, 0.4), (50.0, 5.0), (1e3, 1e2)])
def test_mass_propagator_with_a_spring_equals_expm(k, c):
    """With a spring the propagator is a compiled Taylor series with squaring: the matrix
    exponential's numbers (scipy's expm, no shared code) over steps from 1e-7 s to 2 s."""
    from scipy.linalg import expm

    from ftsolver.mass import propagate

    m = 1.7
    A = np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, 1.0], [0.0, 0.0, 0.0]])
    for t in (1e-7, 0.013, 0.02, 0.7, 2.0):
        E = expm(A * t)
        ref = np.array([E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2]])
        got = np.array(propagate(m, c, k, t))
        np.testing.assert_allclose(got[:4], ref[:4], rtol=1e-11, atol=1e-13 * np.abs(ref[:4]).max())
        np.testing.assert_allclose(got[4:], ref[4:], rtol=1e-11, atol=1e-13 * np.abs(ref[4:]).max())


def test_path_mode_reports_the_commanded_torques():
    """Path control: info["torques"] are the joint torques of the commanded path
    acceleration; at a = +-1 (the extreme admissible ones) an actuator is saturated."""
    env = gym.make("ftgym/TwoLinkLine-v0", control="path")
    env.reset(seed=0)
    for a in (1.0, 1.0, 0.0, -1.0):
        *_, info = env.step(np.array([a]))
        tau = np.asarray(info["torques"])
        assert np.all(np.abs(tau) <= 100.0 + 1e-6)
        if abs(a) == 1.0:
            assert np.max(np.abs(tau)) == pytest.approx(100.0, abs=1e-6)
        else:
            assert np.max(np.abs(tau)) < 100.0 - 1e-3


def test_path_mode_cannot_arrive_past_the_end_of_the_line():
    """Path control models the line and the tube of torque mode past its ends (line_tol):
    a tip that runs past the end is shown where it is, and further than line_tol fails.
    Before, the geometry was clamped to s = 1: an agent that overshot by 0.67 m and crept
    back was shown at the goal and scored a success (35 of the 43 shipped workspace_path
    arrivals, 97 of 99 chapter_path ones)."""
    env = gym.make("ftgym/TwoLinkLine-v0", control="path")
    u = env.unwrapped
    env.reset(seed=0)
    s0, s1 = u.path_range
    assert s0 == pytest.approx(-u.line_tol / u.length) and s1 == pytest.approx(1 + u.line_tol / u.length)
    u.s, u.sd = 0.98, 0.5  # near the end, then through it at a constant path speed
    while True:
        lo, hi = u.sdd_interval(*u.path_state)
        _, _, te, tr, info = env.step(np.array([2.0 * (-lo / (hi - lo)) - 1.0]))  # sdd = 0
        s = u.path_state[0]
        assert u.path_state[1] == pytest.approx(0.5, rel=0.02)  # held (float32 action, sdd varies in a step)
        if s > 1.0 and not te:  # past the end, inside the tube: the tip is really there
            tip = u.arm.forward_kinematics(u.state[:2])
            np.testing.assert_allclose(tip, u.start + s * (u.end - u.start), atol=1e-9)
        if te or tr:
            break
    assert info["failed"] and not info["is_success"] and u.path_state[0] > s1
    # an end at the rim of the workspace: the line is not extended past it (the chapter preset
    # draws such ends; extending them raised "outside the workspace" on reset)
    rim = gym.make("ftgym/TwoLinkLine-v0", control="path", start=(1.99, 0.0), end=(0.5, 0.0)).unwrapped
    rim.reset(seed=0)
    assert rim.path_range[0] == 0.0 and rim.path_range[1] > 1.0
    for seed in range(40):
        ch = gym.make("ftgym/TwoLinkLine-v0", control="path", task_distribution="chapter").unwrapped
        ch.reset(seed=seed)
        assert ch.path_range[0] <= 0.0 < 1.0 <= ch.path_range[1] and np.all(np.isfinite(ch._tab))
    # coming to rest past the end inside the tube is not an arrival either
    env.reset(seed=0)
    u.s, u.sd = 1.0 + 0.5 * u.line_tol / u.length, 0.0
    _, _, te, _, info = env.step(np.array([0.5]))
    tip = u.arm.forward_kinematics(u.state[:2])
    assert np.linalg.norm(tip - u.end) > 10 * u.pos_tol and not info["is_success"]


def test_path_mode_observes_its_action_range():
    """observe_bounds=True (path control): two more entries, sign(x) log(1 + |x|) of the lowest
    and highest admissible path acceleration at the state the observation is of, before the
    observed parameters; the env passes Gymnasium's checker (torque mode's bounds: see
    test_torque_mode_observes_the_path_accelerations_its_limits_admit)."""
    from gymnasium.utils.env_checker import check_env

    env = gym.make("ftgym/TwoLinkLine-v0", control="path", task_distribution="workspace", observe_bounds=True)
    plain = gym.make("ftgym/TwoLinkLine-v0", control="path", task_distribution="workspace")
    u = env.unwrapped
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 2
    obs, _ = env.reset(seed=3)
    ref, _ = plain.reset(seed=3)
    for a in (1.0, 1.0, 0.3, -0.5):
        lo, hi = u.sdd_interval(*u.path_state)
        want = np.float32([np.sign(lo) * np.log1p(abs(lo)), np.sign(hi) * np.log1p(abs(hi))])
        np.testing.assert_allclose(obs[8:10], want, rtol=1e-6)
        np.testing.assert_array_equal(np.delete(obs, [8, 9]), ref)
        obs, *_ = env.step(np.array([a]))
        ref, *_ = plain.step(np.array([a]))
    with pytest.raises(ValueError, match="observe_bounds=1"):
        gym.make("ftgym/TwoLinkLine-v0", control="path", observe_bounds=1)
    check_env(gym.make("ftgym/TwoLinkLine-v0", control="path", observe_bounds=True).unwrapped)


@pytest.mark.parametrize("seed", range(6))
def test_path_mode_state_is_the_path_state_on_random_instances(seed):
    """On random workspace instances, under random actions that also brake to rest and run
    through the end: after every step the joint state is the path state's, the tip at
    start + s (end - start) and its velocity (end - start) sd, the commanded torques inside
    the limits, and an arrival is at the end."""
    rng = np.random.default_rng(seed)
    env = gym.make("ftgym/TwoLinkLine-v0", control="path", task_distribution="workspace")
    u = env.unwrapped
    env.reset(seed=900 + seed)
    d = u.end - u.start
    lim = u.actuator_limits
    plan = rng.uniform(-1, 1, 400) * (rng.uniform(size=400) < 0.7) + (rng.uniform(size=400) >= 0.7)
    for a in plan:
        _, _, te, tr, info = env.step(np.array([a]))
        s, sd = u.path_state
        q, qd = u.state[:2], u.state[2:]
        if not info["failed"]:
            np.testing.assert_allclose(u.arm.forward_kinematics(q), u.start + s * d, atol=1e-9)
            np.testing.assert_allclose(u.arm.jacobian(q) @ qd, d * sd, atol=1e-8 * (1 + abs(sd)))
        tau = np.asarray(info["torques"])
        assert np.all(tau >= lim[:, 0] - 1e-6 * np.ptp(lim, 1)) and np.all(tau <= lim[:, 1] + 1e-6 * np.ptp(lim, 1))
        if info["is_success"]:
            assert np.linalg.norm(u.arm.forward_kinematics(q) - u.end) <= u.pos_tol
            assert abs(s - 1.0) * u.length <= u.pos_tol + 1e-12
        if te or tr:
            break


@pytest.mark.parametrize("seed", [14, 19, 51])
def test_path_mode_joint_state_stays_on_the_branch_of_its_goal(seed):
    """Workspace reset seeds whose line takes theta across +-pi (the nodes' theta, unwrapped
    from the start, leaves (-pi, pi]): the joint state of path control follows the nodes'
    branch, so the observed joint errors (units of pi) shrink to zero at the goal as in torque
    mode.  It was 2 pi off on 12 of 200 workspace instances: the tip arrived while the
    observation said 2 pi away."""
    env = gym.make("ftgym/TwoLinkLine-v0", control="path", task_distribution="workspace")
    u = env.unwrapped
    env.reset(seed=seed)
    th_nodes = u.path.nodes[:, 0]
    assert np.abs(th_nodes).max() > np.pi  # the line crosses the branch cut of atan2
    from baselines.oracle import OraclePolicy

    oracle = OraclePolicy(env)
    obs, _ = env.reset(seed=seed)
    for _ in range(400):
        a, _ = oracle.predict(obs)
        obs, _, te, tr, info = env.step(a)
        s, _ = u.path_state
        assert abs(u.state[0] - np.interp(s, u.path.s, th_nodes)) < 0.05, (s, u.state[0])
        if te or tr:
            break
    assert info["is_success"]
    assert np.all(np.abs(obs[2:4]) < 1e-2)  # joint errors / pi at the goal


# ------------------------------------------------------------------ settings that make no sense
@pytest.mark.parametrize("env_id,kw,match", [
    ("ftgym/SlidingMass-v0", {"max_time": -1}, "max_time=-1 must be a finite number > 0"),
    ("ftgym/SlidingMass-v0", {"max_time": 0}, "max_time=0 must be"),
    ("ftgym/SlidingMass-v0", {"max_time": float("nan")}, "max_time=nan must be"),
    ("ftgym/SlidingMass-v0", {"dt": True}, "dt=True must be"),
    ("ftgym/SlidingMass-v0", {"dt": 1e6}, "fewer than 2 steps"),
    ("ftgym/SlidingMass-v0", {"pos_tol": -1.0}, "pos_tol=-1.0 must be"),
    ("ftgym/SlidingMass-v0", {"vel_tol": float("nan")}, "vel_tol=nan must be"),
    ("ftgym/SlidingMass-v0", {"pos_tol": 0}, "pos_tol=0 must be"),
    ("ftgym/TwoLinkLine-v0", {"line_tol": -1}, "line_tol=-1 must be"),
    ("ftgym/TwoLinkLine-v0", {"vel_tol": 0}, "vel_tol=0 must be"),
    ("ftgym/Brachistochrone-v0", {"pos_tol": float("nan")}, "pos_tol=nan must be"),
    ("ftgym/SlidingMass-v0", {"task_distribution": {"mass": (-1, 1)}}, "draws invalid instances"),
    ("ftgym/TwoLinkLine-v0", {"task_distribution": {"y": (0.0, 3.0)}}, "draws invalid lines"),
    ("ftgym/TwoLinkLine-v0", {"start": (3, 0)}, "start=\\(3, 0\\), end=.*outside the workspace"),
    ("ftgym/Brachistochrone-v0", {"task_distribution": {"by": (-1.0, 2.0)}}, "draws invalid instances"),
    # fixed instances that no episode can finish (made silently before, every episode failed)
    ("ftgym/TwoLinkLine-v0", {"torque_limits": ((-1, 1), (-1, 1))},
     "no admissible motion .*holding the system at rest alone needs actuator 0 = 11.18"),
    ("ftgym/TwoLinkLine-v0", {"torque_limits": ((-25, 25), (-25, 25)), "max_time": 1.0},
     "optimum of this instance takes 1.204 s, more than max_time=1.0"),
    ("ftgym/SlidingMass-v0", {"mass": 1e12}, "optimum of this instance takes 2e\\+06 s, more than max_time=10.0"),
    ("ftgym/Brachistochrone-v0", {"b": (30.0, 0.0)}, "optimum of this instance takes 3.90. s, more than max_time=3.0"),
])
def test_bad_settings_raise_when_the_env_is_made(env_id, kw, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kw)


def test_numpy_scalars_are_accepted():
    env = gym.make("ftgym/SlidingMass-v0", dt=np.float32(0.02), pos_tol=np.float64(1e-3))
    assert env.unwrapped.dt == pytest.approx(0.02)


@pytest.mark.parametrize("env_id,options,match", [
    ("ftgym/SlidingMass-v0", {"parms": {}}, "unknown key"),
    ("ftgym/SlidingMass-v0", {"params": {"mas": 2.0}}, "unknown parameter"),
    ("ftgym/SlidingMass-v0", {"params": {"mass": float("nan")}}, "mass=nan"),
    ("ftgym/TwoLinkLine-v0", {"params": {"m1": float("nan")}}, "m1=nan"),
    ("ftgym/TwoLinkLine-v0", {"linee": 1}, "unknown key"),
    ("ftgym/Brachistochrone-v0", {"params": {"mu": -1.0}}, "mu=-1.0"),
    ("ftgym/Brachistochrone-v0", {"params": {"g": float("nan")}}, "g=nan"),
])
def test_bad_reset_options_raise(env_id, options, match):
    env = gym.make(env_id)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


def test_reset_params_apply_to_the_episode_and_then_revert():
    env = gym.make("ftgym/TwoLinkLine-v0")
    env.reset(seed=0, options={"params": {"m2": 2.0}})
    t_heavy = env.unwrapped.optimal().t_f
    env.reset(seed=0)
    assert env.unwrapped.arm.m2 == 1.0 and env.unwrapped.optimal().t_f < t_heavy
    bead = gym.make("ftgym/Brachistochrone-v0")
    bead.reset(seed=0, options={"params": {"mu": 0.1}})
    t_mu = bead.unwrapped.optimal().t_f
    bead.reset(seed=0)
    assert bead.unwrapped.optimal().t_f < t_mu


def test_stepping_after_termination_warns():
    env = gym.make("ftgym/SlidingMass-v0", pos_tol=20.0, vel_tol=100.0).unwrapped  # reached at once
    env.reset(seed=0)
    _, _, terminated, _, _ = env.step(np.zeros(1))
    assert terminated
    with pytest.warns(UserWarning, match="already returned terminated"):
        env.step(np.zeros(1))


@pytest.mark.parametrize("env_id", ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0"])
def test_vector_envs_require_actions_of_shape_num_envs_by_action(env_id):
    venv = gym.make_vec(env_id, num_envs=8, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    k = venv.single_action_space.shape[0]
    venv.step(np.zeros((8, k)))
    with pytest.raises(ValueError, match=r"expected \(8, %d\)" % k):
        venv.step(np.zeros((k, 8)) if k > 1 else np.zeros((4, 2)))


# ------------------------------------------------------------------ task presets
@pytest.mark.parametrize("env_id", IDS)
def test_the_workspace_preset_draws_feasible_instances_it_observes(env_id):
    """20 instances of task_distribution="workspace": each has its optimum, the observation
    holds the instance's parameters (distinct instances, distinct observations) and fits
    the space."""
    env = gym.make(env_id, task_distribution="workspace")
    u = env.unwrapped
    seen = set()
    n_goal = u.goal_dims
    for seed in range(20 if env_id != "ftgym/Brachistochrone-v0" else 6):  # the bead with drag: 1-2 s a solve
        obs, _ = env.reset(seed=seed)
        assert env.observation_space.contains(obs)
        res = u.optimal()
        assert res.success, res.message
        params = tuple(np.round(u.param_observation(), 9))
        assert tuple(np.round(obs[-len(params):], 5)) == tuple(np.round(np.float32(params), 5))
        seen.add(params)
    assert len(seen) == (20 if env_id != "ftgym/Brachistochrone-v0" else 6) and n_goal >= 2


def test_every_workspace_bead_reaches_b_down_its_chord_and_resets_fast(monkeypatch):
    """The bead's workspace reset solves no optimum: B is reachable down the straight chute A-B
    on every instance.  Checked here with solve_ivp on the chord (its own equation, not the
    env's step): from rest, the bead covers |AB| in finite time on 200 random instances; and no
    reset calls the path planner (a reset is a draw, not a solve: it took 2.6 s when it was)."""
    from scipy.integrate import solve_ivp

    import envs.brachistochrone as bead_env

    env = gym.make("ftgym/Brachistochrone-v0", task_distribution="workspace")
    u = env.unwrapped
    for seed in range(200):
        with monkeypatch.context() as mp:
            mp.setattr(bead_env, "solve_brachistochrone", _no_call("the bead's reset solved its optimum"))
            env.reset(seed=seed)
        (ax, ay), (bx, by) = u.a, u.b
        L = math.hypot(bx - ax, by - ay)
        sin, cos = (ay - by) / L, (bx - ax) / L  # the chord descends at this angle
        g, mu, c1, c2 = u.g, u.mu, u.c1, u.c2

        def f(t, z):
            return [z[1], g * sin - mu * g * cos - c1 * z[1] - c2 * z[1] ** 2]

        arrive = lambda t, z: z[0] - L  # noqa: E731
        arrive.terminal = True
        stall = lambda t, z: z[1]  # noqa: E731  (the bead stops: its speed falls through zero)
        stall.terminal, stall.direction = True, -1
        sol = solve_ivp(f, (0, 100), [0.0, 0.0], events=[arrive, stall], rtol=1e-9, atol=1e-12)
        assert sol.t_events[0].size == 1, (seed, u.b, mu, c1, c2)
        # the chute time the reset keeps a draw by (an upper bound of the optimum) is this one,
        # and fits in half the time limit
        assert u._time_bound() == pytest.approx(sol.t_events[0][0], rel=1e-6)
        assert sol.t_events[0][0] <= TIME_FIT * u.max_time


def _no_call(what):
    def refuse(*args, **kwargs):
        raise AssertionError(what)

    return refuse


@pytest.mark.parametrize("env_id", ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0"])
def test_workspace_draws_that_hold_statically_have_their_optimum(env_id, monkeypatch):
    """The workspace reset accepts a draw when it can be held at rest all the way (the mass:
    the push beats the spring and static friction; the arm: every pose of the line within the
    torque limits) and its coarse optimum (24 segments, ~2 ms) fits in half the time limit: on
    60 draws the solver finds each one's optimum at full resolution, whose certificate (its
    motion through the inverse dynamics) passes, and that optimum fits too (arm held-out seed
    10016 took 2.08 s of a 2 s limit before).  No full solve in the reset (17 and 12 ms
    before); the reset's solves are the coarse ones alone."""
    import importlib

    from envs.base import COARSE_SEGMENTS

    module = importlib.import_module(gym.spec(env_id).entry_point.split(":")[0])
    env = gym.make(env_id, task_distribution="workspace")
    u = env.unwrapped
    for seed in range(60):
        segments = []

        def counting(system, path=None, _solve=module.solve, **kw):
            segments.append(path.segments if path is not None else kw.get("segments"))
            return _solve(system, path, **kw)

        with monkeypatch.context() as mp:
            mp.setattr(module, "solve", counting)
            env.reset(seed=seed)
        assert segments and all(n == COARSE_SEGMENTS for n in segments), (seed, segments)
        assert u._holds_statically()
        res = u.optimal()
        assert res.success and res.verify().passed, (seed, res.message)
        assert res.t_f <= TIME_FIT * u.max_time, seed
    assert gym.make(env_id, task_distribution="workspace").reset(seed=10016)  # the case that did not fit


@pytest.mark.parametrize("env_id", IDS)
def test_a_time_limit_too_short_for_every_workspace_draw_is_an_error(env_id):
    env = gym.make(env_id, task_distribution="workspace", max_time=0.04, dt=0.005 if "Mass" not in env_id else 0.01)
    with pytest.raises(ValueError, match="max_time=0.04: in 200 draws"):
        env.reset(seed=0)


@pytest.mark.parametrize("env_id", IDS)
def test_the_chapter_preset_is_randomize(env_id):
    a, b = gym.make(env_id, task_distribution="chapter"), gym.make(env_id, randomize=True)
    np.testing.assert_array_equal(a.reset(seed=3)[0], b.reset(seed=3)[0])
    with pytest.raises(ValueError, match="one of \\['chapter', 'workspace'\\]"):
        gym.make(env_id, task_distribution="everything")


def test_action_noise_is_seeded_clipped_and_validated():
    from envs.wrappers import ActionNoise

    def run(seed):
        env = ActionNoise(gym.make("ftgym/TwoLinkLine-v0"), sigma=0.05)
        env.reset(seed=seed)
        return [env.action(np.array([0.95, -0.2], np.float32)) for _ in range(50)]

    a, b = run(3), run(3)
    np.testing.assert_array_equal(a, b)
    arr = np.array(a)
    assert arr.max() <= 1.0 and arr.min() >= -1.0
    assert 0.05 < np.std(arr[:, 1]) < 0.15  # 5 % of the range [-1, 1]: a standard deviation of 0.1
    # a command beyond the range is clipped before the noise: 5.0 is noisy exactly as 1.0 is
    # (before, 5.0 + noise arrived as 1.0 every time: a saturated actuator without its noise)
    def run_mass(a):
        env = ActionNoise(gym.make("ftgym/SlidingMass-v0"), sigma=0.05)
        env.reset(seed=11)
        return np.array([env.action(np.array([a], np.float32)) for _ in range(200)])

    far, edge = run_mass(5.0), run_mass(1.0)
    np.testing.assert_array_equal(far, edge)
    assert 0.3 < np.mean(far < 1.0) < 0.7
    with pytest.raises(ValueError, match="sigma=-0.1"):
        ActionNoise(gym.make("ftgym/SlidingMass-v0"), sigma=-0.1)
    with pytest.raises(ValueError, match="needs Box\\(-1, 1\\) actions"):
        ActionNoise(gym.make("CartPole-v1"))


def test_the_arm_observes_the_tip_in_the_line_frame():
    """observe_line=True appends the tip's along and across errors and rates in the line's
    frame (torque mode), checked here against forward kinematics and a central difference of
    the tip along the joint rates, at random states of random workspace lines."""
    rng = np.random.default_rng(5)
    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace", observe_line=True)
    plain = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace")
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 4
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        u = env.unwrapped
        np.testing.assert_allclose(obs[6:10], [-1.0, 0.0, 0.0, 0.0], atol=1e-6)  # at rest at the start
        np.testing.assert_array_equal(np.delete(obs, range(6, 10)), plain.reset(seed=seed)[0])
        for _ in range(3):
            u.state = np.r_[u.q_start + rng.normal(0, 0.05, 2), rng.normal(0, 2.0, 2)]
            o = np.asarray(u._obs(), float)
            fk = u.arm.forward_kinematics
            q, qd = u.state[:2], u.state[2:]
            tip, eps = fk(q), 1e-6
            v = (fk(q + eps * qd) - fk(q - eps * qd)) / (2 * eps)
            d = (u.end - u.start) / u.length
            n = np.array([-d[1], d[0]])
            want = [(tip - u.end) @ d / u.length, (tip - u.start) @ n / u.line_tol,
                    v @ d / (5 * u.length), v @ n * 0.05 / u.line_tol]
            np.testing.assert_allclose(o[6:10], np.clip(want, -50, 50), rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match='observe_line=True is for control="torque"'):
        gym.make("ftgym/TwoLinkLine-v0", control="path", observe_line=True)
    with pytest.raises(ValueError, match="observe_line='yes'"):
        gym.make("ftgym/TwoLinkLine-v0", observe_line="yes")


@pytest.mark.parametrize("kw", [{}, {"task_distribution": "workspace"}, {"control": "path"},
                                {"task_distribution": "workspace", "control": "path"}])
def test_exploring_starts_are_states_of_a_feasible_motion_along_the_line(kw):
    """``exploring_starts=1``: every reset puts the tip on the line, moving along it towards the
    end, at a state from which the rest of the line can still be braked to rest: the solver's
    moving-start solve on the remaining segment succeeds, in less time than the whole line
    takes.  Two of them are played to the goal by the closed-loop oracle within that time."""
    from ftsolver import solve

    env = gym.make("ftgym/TwoLinkLine-v0", exploring_starts=1.0, **kw)
    u = env.unwrapped
    fast = 0
    for seed in range(8):
        obs, info = env.reset(seed=500 + seed)
        assert info["exploring_start"]
        q, qd = u.state[:2], u.state[2:]
        d = (u.end - u.start) / u.length
        tip = u.arm.forward_kinematics(q)
        along = float((tip - u.start) @ d) / u.length
        assert 0.0 <= along <= 1.0
        assert abs(cross2(d, tip - u.start)) < 1e-9  # on the line
        v = u.arm.jacobian(q) @ qd
        assert abs(cross2(d, v)) <= 1e-9 * (1.0 + np.linalg.norm(v)) and float(v @ d) >= 0.0
        speed = float(v @ d) / u.length  # the path speed of the line's s in [0, 1]
        if kw.get("control") == "path":
            assert u.path_state == pytest.approx((along, speed), abs=1e-9)
        rest = solve(u.arm, u.arm.line(tip, u.end, u.elbow, 400), start_speed=speed / (1.0 - along))
        assert rest.success, (seed, rest.message)
        assert rest.t_f < u.optimal().t_f
        fast += speed > 0.5
        if seed < 2:
            info = play_on(env, OraclePolicy(env), obs)
            assert info["is_success"] and info["time"] <= rest.t_f + 2 * u.dt, seed
    assert fast >= 3  # most starts are moving, not crawling


def cross2(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def play_on(env, policy, obs):
    """Play from the state the env is in."""
    while True:
        a, _ = policy.predict(obs)
        obs, r, te, tr, info = env.step(a)
        if te or tr:
            return info


def test_exploring_starts_share_and_their_absence():
    """A share p of the resets explores (p = 0.5: 200 resets on a fixed instance, within 4.5
    standard deviations); with p = 0 the resets are the plain env's, the same to the bit; bad
    values are refused with the value named."""
    env = gym.make("ftgym/TwoLinkLine-v0", exploring_starts=0.5)
    n = sum(env.reset(seed=s)[1]["exploring_start"] for s in range(200))
    assert abs(n - 100) <= 32
    plain, zero = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace"), gym.make(
        "ftgym/TwoLinkLine-v0", task_distribution="workspace", exploring_starts=0.0)
    for s in range(3):
        o1, i1 = plain.reset(seed=s)
        o2, i2 = zero.reset(seed=s)
        np.testing.assert_array_equal(o1, o2)
        assert "exploring_start" not in i2
    for bad in (-0.1, 1.5, float("nan"), True, "half"):
        with pytest.raises(ValueError, match="exploring_starts="):
            gym.make("ftgym/TwoLinkLine-v0", exploring_starts=bad)
    with pytest.raises(ValueError, match='physics="pymunk" starts it at rest'):
        gym.make("ftgym/TwoLinkLine-v0", exploring_starts=0.5, physics="pymunk")


def test_exploring_starts_reuse_a_drawn_instance_a_few_times():
    """On a random preset an unseeded exploring reset keeps the last episode's instance (a cheap
    reset: no draw, no solve), at most EXPLORE_REUSES times per drawn instance; a seeded reset
    always draws, so that it stays a function of its seed."""
    from envs.two_link import EXPLORE_REUSES

    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace", exploring_starts=1.0)
    u = env.unwrapped
    line = lambda: (*u.start, *u.end, u.arm.m1)  # noqa: E731
    env.reset(seed=3)
    lines = [line()]
    for _ in range(2 * (EXPLORE_REUSES + 1)):
        assert env.reset()[1]["exploring_start"]
        lines.append(line())
    k = EXPLORE_REUSES + 1
    assert len({lines[i] for i in range(k)}) == 1 and lines[k] != lines[0]
    assert len({lines[i] for i in range(k, 2 * k)}) == 1 and lines[2 * k] != lines[k]
    again = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace", exploring_starts=1.0)
    for s in (3, 4):
        np.testing.assert_array_equal(env.reset(seed=s)[0], again.reset(seed=s)[0])


def test_torque_mode_observes_the_path_accelerations_its_limits_admit():
    """``observe_bounds`` in torque mode: the last two base entries are the interval of path
    accelerations along the line that the torque limits admit at the current pose and
    along-line speed.  Off the line (after random torques), at either end of the interval the
    inverse dynamics of the motion along the line's direction (q' = J^-1 d, q'' by finite
    differences of that field) puts one torque on its bound and keeps both within; on the line
    (exploring starts) it equals path control's table-based ``sdd_interval`` at (s, sd)."""
    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace", observe_line=True, observe_bounds=True,
                   exploring_starts=1.0)
    u = env.unwrapped
    rng = np.random.default_rng(4)
    unlog = lambda y: math.copysign(math.expm1(abs(float(y))), float(y))  # noqa: E731
    checked = 0
    for seed in range(6):
        obs, _ = env.reset(seed=900 + seed)
        lo, hi = (unlog(y) for y in obs[u._n_base - 2:u._n_base])
        want = u.sdd_interval(u.s, u.sd)
        assert (lo, hi) == pytest.approx(want, rel=1e-5, abs=1e-5)
        for _ in range(3):  # off the line a little
            obs, _, te, tr, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
            if te or tr:
                break
            lo, hi = (unlog(y) for y in obs[u._n_base - 2:u._n_base])
            q, qd = u.state[:2], u.state[2:]
            d = u.end - u.start
            field = lambda q_: np.linalg.solve(u.arm.jacobian(q_), d)  # noqa: E731
            qs = field(q)
            eps = 1e-6
            qss = (field(q + eps * qs) - field(q - eps * qs)) / (2 * eps)
            sd = float(u.arm.jacobian(q) @ qd @ d) / float(d @ d)
            lim = u.actuator_limits
            for sdd in (lo, hi):
                tau = u.arm.inverse_dynamics(q, qs * sd, qs * sdd + qss * sd * sd)
                span = lim[:, 1] - lim[:, 0]
                slack = np.minimum(tau - lim[:, 0], lim[:, 1] - tau) / span
                assert slack.min() == pytest.approx(0.0, abs=2e-4)  # one torque on its bound
                assert np.all(slack > -2e-4)
            checked += 1
    assert checked >= 6
    assert gym.make("ftgym/TwoLinkLine-v0", observe_bounds=True).observation_space.shape == (8,)
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make("ftgym/TwoLinkLine-v0", observe_bounds=True, observe_line=True).unwrapped)
