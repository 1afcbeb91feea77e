"""ftgym/RobotPath-v0: Gymnasium's and SB3's checkers, the physics against Pinocchio's ABA
integrated by scipy, path control's interval against Pinocchio's RNEA and CRBA, the oracle
against the solver's optimum, the goal set, refusals."""

from __future__ import annotations

import os

import gymnasium as gym
import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

import envs  # noqa: E402,F401
from envs.robot_path import RobotPathEnv  # noqa: E402

DATA = os.path.join(os.path.dirname(os.path.dirname(__file__)), "data", "urdf")


@pytest.mark.parametrize("control", ["torque", "path"])
def test_the_checkers_pass(control):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = gym.make("ftgym/RobotPath-v0", control=control)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check(env, warn=True)


def test_the_physics_is_pinocchios_forward_dynamics():
    """20 steps of random torques: the env's RK4 on its compiled dynamics against scipy's
    solve_ivp on Pinocchio's ABA (an implementation and an integrator of their own)."""
    from scipy.integrate import solve_ivp

    env = RobotPathEnv(urdf=os.path.join(DATA, "ur5.urdf"), start=np.zeros(6), end=np.full(6, 0.6), substeps=8)
    env.reset(seed=0)
    model, data, sys = env.system.model, env.system.data, env.system
    rng = np.random.default_rng(1)
    q, qd = env.q_start.copy(), np.zeros(6)
    for _ in range(20):
        a = rng.uniform(-1, 1, 6)
        tau = env.action_to_force(a, env.actuator_limits)

        def f(_t, y, tau=tau):
            return np.concatenate([y[6:], pin.aba(model, data, sys.configuration(y[:6]), y[6:], tau)])

        ref = solve_ivp(f, (0.0, env.dt), np.concatenate([q, qd]), rtol=1e-12, atol=1e-12, method="DOP853").y[:, -1]
        q, qd = env.simulate_torque(q, qd, a, env.dt)
        assert np.abs(q - ref[:6]).max() <= 1e-9 and np.abs(qd - ref[6:]).max() <= 1e-7
        q, qd = ref[:6], ref[6:]


def test_path_controls_interval_is_that_of_pinocchios_model():
    env = RobotPathEnv(control="path")
    model, data, sys = env.system.model, env.system.data, env.system
    rng = np.random.default_rng(2)
    for _ in range(10):
        s, sd = rng.uniform(0, 1), rng.uniform(0, 2)
        q = env.q_start + s * env.dq
        cfg = sys.configuration(q)
        M = pin.crba(model, data, cfg)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.rnea(model, data, cfg, np.zeros(3), np.zeros(3))
        b = pin.rnea(model, data, cfg, env.dq, np.zeros(3)) - g
        lo, hi = env.sdd_interval(s, sd)
        for sdd, inside in ((lo, True), (hi, True), (lo - 1e-6 * abs(lo) - 1e-9, False), (hi + 1e-6 * abs(hi) + 1e-9, False)):
            f = M @ env.dq * sdd + b * sd * sd + g
            ok = np.all(f >= env.actuator_limits[:, 0] - 1e-9) and np.all(f <= env.actuator_limits[:, 1] + 1e-9)
            assert ok == inside, (s, sd, sdd, f)




@pytest.mark.parametrize("control, physics", [("path", "analytic"), ("torque", "analytic"), ("torque", "mujoco")])
def test_the_oracle_arrives_within_two_steps_of_the_optimum(control, physics):
    """The default line and 30 chapter lines (10 with MuJoCo): every episode arrives, within
    t_opt + 2 dt (and never more than a step early: the goal set's share of the motion).  In
    torque control the oracle brings the arm back onto the line at every step."""
    from baselines import OraclePolicy

    if physics == "mujoco":
        pytest.importorskip("mujoco")
    cases = [(None, 0)] + [("chapter", seed) for seed in range(100, 110 if physics == "mujoco" else 130)]
    for preset, seed in cases:
        env = gym.make("ftgym/RobotPath-v0", control=control, task_distribution=preset, physics=physics)
        policy = OraclePolicy(env)
        obs, _ = env.reset(seed=seed)
        u = env.unwrapped
        t_opt = u.optimal().t_f
        while True:
            a, _ = policy.predict(obs)
            obs, r, term, trunc, info = env.step(a)
            if term or trunc:
                break
        assert info["is_success"], (preset, seed)
        assert -1.0 * u.dt <= info["time"] - t_opt <= 2.0 * u.dt, (preset, seed, info["time"], t_opt)


def test_the_oracle_on_a_real_arm():
    from baselines import OraclePolicy

    env = gym.make("ftgym/RobotPath-v0", urdf=os.path.join(DATA, "xarm7.urdf"), start=np.zeros(7),
                   end=np.array([0.8, -0.4, 0.5, 0.9, -0.6, 0.7, 1.0]), control="path")
    policy = OraclePolicy(env)
    obs, _ = env.reset(seed=0)
    t_opt = env.unwrapped.optimal().t_f
    while True:
        a, _ = policy.predict(obs)
        obs, r, term, trunc, info = env.step(a)
        if term or trunc:
            break
    assert info["is_success"] and info["time"] - t_opt <= 2 * env.unwrapped.dt


def test_the_goal_set_saves_less_than_one_percent_of_the_optimal_time():
    """The optimal motion, sampled at 0.1 ms, enters the goal set (every joint within pos_tol of
    the end, every rate within vel_tol) less than 1 % of t_f before its end."""
    for preset, seed in [(None, 0)] + [("chapter", s) for s in range(5)]:
        env = RobotPathEnv(task_distribution=preset)
        env.reset(seed=seed)
        res = env.optimal()
        traj = res.sample(1e-4)
        inside = (np.abs(traj["q"] - env.q_goal).max(1) <= env.pos_tol) & (np.abs(traj["qd"]).max(1) <= env.vel_tol)
        first = traj["t"][np.argmax(inside & np.flip(np.cumprod(np.flip(inside))).astype(bool))]
        assert res.t_f - first < 0.01 * res.t_f, (preset, seed, res.t_f, first)


def test_leaving_the_tube_fails_with_the_penalty():
    env = gym.make("ftgym/RobotPath-v0")
    env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(np.array([1.0, -1.0, 1.0]))  # far off the line's direction
        total += r
        steps += 1
        if term or trunc:
            break
    u = env.unwrapped
    assert term and not info["is_success"]
    assert u._tube_distance(u.q) > u.tube
    assert total == pytest.approx(-u.max_time, abs=1e-9)


@pytest.mark.parametrize("kw, match", [
    ({"control": "joint"}, "control="),
    ({"task_distribution": "random"}, "task_distribution="),
    ({"task_distribution": "chapter", "urdf": os.path.join(DATA, "ur5.urdf")}, "Exercise 14's arm"),
    ({"urdf": os.path.join(DATA, "ur5.urdf")}, "start= and end="),
    ({"start": [0.0, 1.0]}, "start="),
    ({"start": [0.0, 1.0, -1.0], "end": [0.0, 1.0, -1.0]}, "zero-length"),
    ({"render_mode": "png"}, "render_mode="),
    ({"dt": 0.0}, "dt="),
    ({"tube": -1.0}, "tube="),
    ({"max_time": 0.2}, "max_time"),
])
def test_bad_arguments_are_refused_by_name(kw, match):
    with pytest.raises(ValueError, match=match):
        RobotPathEnv(**kw)


def test_bad_actions_are_refused():
    env = RobotPathEnv()
    env.reset(seed=0)
    for bad in ([np.nan, 0, 0], [0, 0], "go"):
        with pytest.raises(ValueError):
            env.step(bad)


@pytest.mark.parametrize("urdf, start, end", [
    (None, None, None),
    (os.path.join(DATA, "ur5.urdf"), np.zeros(6), np.full(6, 0.6)),
    (os.path.join(DATA, "xarm7.urdf"), np.zeros(7), np.array([0.8, -0.4, 0.5, 0.9, -0.6, 0.7, 1.0])),
])
def test_mujoco_and_the_analytic_physics_agree_along_the_optimal_motion(urdf, start, end):
    """The optimum's torques, averaged over each step, played in torque mode by both physics:
    the states agree to 1e-8 rad and 1e-7 rad/s all along (the arms' inertias are the same but
    for Exercise 14's thin bars, raised to 1e-9 of their largest moment for MuJoCo)."""
    pytest.importorskip("mujoco")
    kw = {} if urdf is None else {"urdf": urdf, "start": start, "end": end}
    an, mj = RobotPathEnv(**kw), RobotPathEnv(physics="mujoco", **kw)
    assert _play_the_optimum_in_both(an, mj, seed=0) > 20


def _play_the_optimum_in_both(an, mj, seed):
    """Reset both envs with ``seed`` and play the optimum's torques, averaged over each step, in
    both: their states within 1e-8 rad and 1e-7 rad/s all along.  Returns the steps played."""
    an.reset(seed=seed)
    mj.reset(seed=seed)
    res = an.optimal()
    steps = int(res.t_f / an.dt)
    for k in range(steps):
        tau = res.control(np.linspace(k * an.dt, (k + 1) * an.dt, 9)).mean(0)
        a = an.force_to_action(tau, an.actuator_limits)
        an.step(a)
        mj.step(a)
        assert np.abs(an.q - mj.q).max() <= 1e-8 and np.abs(an.qd - mj.qd).max() <= 1e-7, (seed, k)
    return steps


@pytest.mark.parametrize("urdf, kw", [(None, {}), (os.path.join(DATA, "ur5.urdf"), {"start": np.zeros(6),
                                                                                   "end": np.full(6, 0.5)})])
def test_mujoco_and_the_analytic_physics_agree_with_a_payload(urdf, kw):
    """The workspace preset on both physics: the same draws (lines and payloads), and the
    optimum's averaged torques played by both keep their states within 1e-8 rad and 1e-7 rad/s
    (MuJoCo's tool body given the point mass by the parallel-axis theorem, rediagonalized)."""
    pytest.importorskip("mujoco")
    kw = {"task_distribution": "workspace", **({} if urdf is None else {"urdf": urdf, **kw})}
    an, mj = RobotPathEnv(**kw), RobotPathEnv(physics="mujoco", **kw)
    for seed in (3, 4, 5):
        assert _play_the_optimum_in_both(an, mj, seed) > 20
        assert an.payload == mj.payload > 0.0 and np.array_equal(an.q_goal, mj.q_goal)
    # without a payload MuJoCo's body is the compiled one again, bit for bit
    body = int(mj._mj[0].jnt_bodyid[mj.tool[0] - 1])
    mj._set_payload(0.0)
    fresh = RobotPathEnv(physics="mujoco", **{k: v for k, v in kw.items() if k != "task_distribution"})._mj[0]
    assert np.array_equal(mj._mj[0].body_inertia[body], fresh.body_inertia[body])
    assert np.array_equal(mj._mj[0].body_ipos[body], fresh.body_ipos[body])


def test_mujoco_physics_refusals():
    pytest.importorskip("mujoco")
    with pytest.raises(ValueError, match="use control=\"torque\""):
        RobotPathEnv(physics="mujoco", control="path")
    with pytest.raises(ValueError, match="takes the URDF whole"):
        RobotPathEnv(physics="mujoco", urdf=os.path.join(DATA, "panda.urdf"), joints=[f"panda_joint{i}" for i in range(1, 8)],
                     start=np.zeros(7), end=np.full(7, 0.3))
    with pytest.raises(ValueError, match="physics="):
        RobotPathEnv(physics="bullet")


@pytest.mark.parametrize("kw", [{}, {"task_distribution": "chapter"}, {"physics": "mujoco"}])
def test_the_observation_is_the_state_after_the_step(kw):
    if kw.get("physics") == "mujoco":
        pytest.importorskip("mujoco")
    env = RobotPathEnv(**kw)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs, *_ = env.step(rng.uniform(-0.2, 0.2, env.n).astype(np.float32))
        np.testing.assert_array_equal(obs, env._observation())
        assert obs.shape == env.observation_space.shape and obs.dtype == np.float32


@pytest.mark.parametrize("urdf, kw", [(None, {}), (os.path.join(DATA, "ur5.urdf"), {"start": np.zeros(6), "end": np.full(6, 0.5)})])
@pytest.mark.parametrize("control", ["path", "torque"])
def test_the_oracle_on_the_workspace_preset(urdf, kw, control):
    """Random lines across the joint limits with random payloads: every episode arrives within
    t_opt + 2 dt, and never earlier than the goal set's 1 % of the optimum allows."""
    from baselines import OraclePolicy

    env = gym.make("ftgym/RobotPath-v0", control=control, task_distribution="workspace",
                   **({} if urdf is None else {"urdf": urdf, **kw}))
    policy = OraclePolicy(env)
    payloads = []
    for seed in range(200, 210):
        obs, _ = env.reset(seed=seed)
        u = env.unwrapped
        t_opt = u.optimal().t_f
        payloads.append(u.payload)
        assert obs[-1] == pytest.approx(u.payload / 2.0, rel=1e-6)  # observed
        while True:
            a, _ = policy.predict(obs)
            obs, r, term, trunc, info = env.step(a)
            if term or trunc:
                break
        assert info["is_success"], seed
        assert -0.01 * t_opt <= info["time"] - t_opt <= 2.0 * u.dt, (seed, info["time"], t_opt)
    assert max(payloads) - min(payloads) > 1.0  # drawn across the range


def test_a_payload_is_the_urdf_with_a_payload_link():
    """The workspace preset's payload (a point mass added to the tool's body) against the URDF
    given a massive fixed link at the tool frame, read by from_urdf: the same dynamics."""
    import xml.etree.ElementTree as ET

    from ftsolver import from_urdf
    from ftsolver.articulated import URDF_PATH

    env = RobotPathEnv(task_distribution="workspace")
    env._set_payload(1.3)
    root = ET.parse(URDF_PATH).getroot()
    link = ET.SubElement(root, "link", name="payload")
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "mass", value="1.3")
    ET.SubElement(inertial, "inertia", ixx="0", ixy="0", ixz="0", iyy="0", iyz="0", izz="0")
    joint = ET.SubElement(root, "joint", name="payload_joint", type="fixed")
    ET.SubElement(joint, "parent", link="tip")
    ET.SubElement(joint, "child", link="payload")
    ET.SubElement(joint, "origin", xyz="0 0 0", rpy="0 0 0")
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"payload_arm_{os.getpid()}.urdf")
    ET.ElementTree(root).write(path)
    try:
        ref = from_urdf(path, force_limits=env.actuator_limits, velocity_limits=None)
    finally:
        os.remove(path)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.normal(size=(3, 50, 3))
    np.testing.assert_allclose(env.system.inverse_dynamics(q, qd, qdd), ref.inverse_dynamics(q, qd, qdd),
                               rtol=1e-12, atol=1e-10)
    env._set_payload(0.0)
    assert np.abs(env.system.inverse_dynamics(q, qd, qdd) - ref.inverse_dynamics(q, qd, qdd)).max() > 1.0


@pytest.mark.parametrize("kw, match", [
    ({"task_distribution": "workspace", "payload": (2.0, 1.0)}, "payload="),
    ({"task_distribution": "workspace", "payload": (-1.0, 1.0)}, "payload="),
    ({"tool": "flange"}, "tool="),
    ({"tool": "base"}, "fixed to the base"),
])
def test_workspace_refusals(kw, match):
    with pytest.raises(ValueError, match=match):
        RobotPathEnv(**kw)


def test_it_renders_the_arm_and_its_ghost():
    pytest.importorskip("pygame")
    env = gym.make("ftgym/RobotPath-v0", control="path", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(40):
        env.step(np.array([1.0], np.float32))
    later = env.render()
    assert first.shape == later.shape == (400, 600, 3) and first.dtype == np.uint8
    assert (first != later).any()  # the arm moved
    env.close()


W4 = np.array([[1.1, 0.8, 0.5], [0.3, 1.1, -0.2], [-0.4, 0.9, -1.0], [-1.0, 1.0, 0.35]])


def test_a_spline_paths_forces_are_pinocchios_along_scipys_spline():
    """A path through waypoints: its point, tangent and curvature are scipy's spline's, and the
    forces ``a sdd + b sd^2 + c`` at random states are Pinocchio's RNEA along it (an
    implementation of its own), at knots and between them; path mode's interval brackets them."""
    from scipy.interpolate import CubicSpline

    env = RobotPathEnv(waypoints=W4, control="path")
    cs = CubicSpline(np.linspace(0, 1, 4), W4)
    model, data, sys = env.system.model, env.system.data, env.system
    rng = np.random.default_rng(3)
    for s in [0.0, 1 / 3, 2 / 3, 1.0, *rng.uniform(0, 1, 12)]:
        q, qs, qss = env.path_point(s)
        np.testing.assert_allclose(q, cs(s), atol=1e-12)
        np.testing.assert_allclose(qs, cs(s, 1), atol=1e-11)
        np.testing.assert_allclose(qss, cs(s, 2), atol=1e-10)
        sd, sdd = rng.uniform(0, 2), rng.uniform(-3, 3)
        a, b, c = env.path_forces(s)
        ref = pin.rnea(model, data, sys.configuration(q), sd * qs, sdd * qs + sd * sd * qss)
        np.testing.assert_allclose(a * sdd + b * sd * sd + c, ref, rtol=1e-11, atol=1e-9)
        lo, hi = env.sdd_interval(s, sd)
        if lo <= hi:
            for x in (lo, hi):
                f = a * x + b * sd * sd + c
                assert np.all(f >= env.actuator_limits[:, 0] - 1e-7) and np.all(f <= env.actuator_limits[:, 1] + 1e-7)
    # the optimum is the solver's on the same spline (its knots declared as breaks)
    res = env.optimal()
    assert res.success and res.verify().passed
    assert set(np.round(env.path().breaks, 12)) == {round(1 / 3, 12), round(2 / 3, 12)}


@pytest.mark.parametrize("control", ["path", "torque"])
@pytest.mark.parametrize("kw", [{"waypoints": W4}, {"task_distribution": "chapter", "waypoints": 4},
                                {"task_distribution": "workspace", "waypoints": 3}])
def test_the_oracle_arrives_on_spline_paths(control, kw):
    """Splines through waypoints, fixed and drawn by the presets: the oracle arrives within
    t_opt + 2 dt and never earlier than the goal set's 1 % allows; the checkers pass."""
    from gymnasium.utils.env_checker import check_env

    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make("ftgym/RobotPath-v0", control=control, **kw)
    check_env(env.unwrapped)
    pol = OraclePolicy(env)
    seeds = range(1) if "task_distribution" not in kw else range(300, 306)
    for seed in seeds:
        ep = run_episode(env, pol, seed=seed)
        assert ep["is_success"], seed
        assert -0.01 * ep["t_opt"] <= ep["time"] - ep["t_opt"] <= 2.0 * env.unwrapped.dt + 1e-9, (seed, ep["time"],
                                                                                                 ep["t_opt"])
    if "task_distribution" in kw:
        u = env.unwrapped
        assert u.waypoints.shape == (kw["waypoints"], 3)
        assert env.observation_space.shape == (2 * 3 + (2 if control == "path" else 0) + kw["waypoints"] * 3 + 1,)


def test_spline_paths_batch_and_refuse_bad_waypoints():
    n = 3
    kw = {"task_distribution": "chapter", "waypoints": 4}
    venv = gym.make_vec("ftgym/RobotPath-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw)
    singles = [gym.make("ftgym/RobotPath-v0", **kw) for _ in range(n)]
    obs, _ = venv.reset(seed=8)
    assert np.array_equal(obs, np.stack([s.reset(seed=8 + i)[0] for i, s in enumerate(singles)]))
    rng = np.random.default_rng(0)
    done, ends = [False] * n, 0
    for _ in range(80):
        a = rng.uniform(-1, 1, venv.action_space.shape)
        o, r, te, tr, _ = venv.step(a)
        for i, s in enumerate(singles):
            if done[i]:  # the vector env's NEXT_STEP autoreset
                assert np.array_equal(o[i], s.reset()[0]) and r[i] == 0.0
                done[i] = False
                continue
            oi, ri, tei, tri, _ = s.step(a[i])
            assert np.array_equal(o[i], oi) and r[i] == ri and te[i] == tei
            done[i] = tei or tri
            ends += done[i]
    assert ends >= 2
    for bad, match in (({"waypoints": W4[:, :2]}, "waypoints of shape"), ({"waypoints": 4}, "a count is for"),
                       ({"waypoints": W4, "start": W4[0]}, "leave start and end out"),
                       ({"task_distribution": "chapter", "waypoints": 1}, "waypoints=1"),
                       ({"waypoints": np.zeros((3, 3))}, "zero-length")):
        with pytest.raises(ValueError, match=match):
            RobotPathEnv(**bad)


def test_a_path_step_past_every_bound_fails_where_it_was():
    """A path-mode step that overflows (a path speed far beyond any the forces admit, as an
    extreme fraction of a wide interval can throw the state where the joints barely move):
    ``ok`` False, the episode fails, and the state and observation stay finite: where the step
    started."""
    env = RobotPathEnv(waypoints=W4, control="path")
    env.reset(seed=0)
    s, sd, ok = env.simulate_path(0.5, 1e200, -1.0, env.dt)
    assert not ok and not (np.isfinite(s) and np.isfinite(sd))
    env.s, env.sd = 0.5, 1e200
    obs, r, term, trunc, info = env.step(np.array([-1.0], np.float32))
    assert term and not info["is_success"] and r == pytest.approx(-(env.max_time - env.time) - env.dt)
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
    assert (env.s, env.sd) == (0.5, 1e200)
