"""Native vector envs: identical to the single envs, autoreset, and the SB3 adapter."""

import gymnasium as gym
import numpy as np
import pytest

import envs
from baselines.vec_env import SB3VecEnv


PHYSICS = {"ftgym/SlidingMass-v0": {"mu": 0.2, "damping": 0.3, "stiffness": 0.5},
           "ftgym/TwoLinkLine-v0": {"m2": 1.5, "g": 5.0},
           "ftgym/Brachistochrone-v0": {"mu": 0.1, "drag_linear": 0.2, "drag_quadratic": 0.1}}


@pytest.mark.parametrize("env_id", envs.ENV_IDS)
@pytest.mark.parametrize("kw", [{}, {"randomize": True}, {"task_distribution": "workspace"}, "physics", "observe",
                                "explore", "explore_ws", "bounds"])
def test_vector_env_equals_single_envs_step_for_step(env_id, kw):
    """Step for step: a fixed instance, the chapter's random family, the whole workspace
    (every sub-env its own parameters), friction, damping, spring and drag switched on, the
    arm's line-frame observation on the workspace, the arm's exploring starts (every reset
    a new start, on a fixed instance too: none is cached) and its torque-mode observe_bounds."""
    if kw == "physics":
        kw = PHYSICS[env_id]
    if kw in ("observe", "explore", "explore_ws", "bounds"):
        if env_id != "ftgym/TwoLinkLine-v0":
            pytest.skip("observe_line, exploring_starts and torque-mode observe_bounds are the arm's")
        kw = {"observe": {"task_distribution": "workspace", "observe_line": True},
              "explore": {"exploring_starts": 1.0},
              "explore_ws": {"task_distribution": "workspace", "exploring_starts": 0.7},
              "bounds": {"task_distribution": "workspace", "observe_line": True, "observe_bounds": True}}[kw]
    n = 4
    ve = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", max_episode_steps=40, **kw)
    se = [gym.make(env_id, max_episode_steps=40, **kw) for _ in range(n)]
    obs, _ = ve.reset(seed=7)
    np.testing.assert_array_equal(obs, np.stack([e.reset(seed=7 + i)[0] for i, e in enumerate(se)]))
    rng = np.random.default_rng(1)
    pending = [False] * n
    episodes = 0
    for _ in range(150):
        a = rng.uniform(-1, 1, (n,) + ve.single_action_space.shape).astype(np.float32)
        if env_id == "ftgym/Brachistochrone-v0":
            a = np.clip(a - 0.6, -1, 1)  # steer mostly downhill so that episodes end both ways
        obs, rew, term, trunc, info = ve.step(a)
        for i, e in enumerate(se):
            if pending[i]:  # NEXT_STEP autoreset: this step only resets
                np.testing.assert_array_equal(obs[i], e.reset()[0])
                assert rew[i] == 0 and not term[i] and not trunc[i]
                pending[i] = False
                continue
            o, r, te, tr, inf = e.step(a[i])
            np.testing.assert_allclose(obs[i], o, rtol=0, atol=1e-6)
            assert r == pytest.approx(rew[i], abs=1e-12)
            assert (te, tr) == (bool(term[i]), bool(trunc[i]))
            assert inf["is_success"] == bool(info["is_success"][i])
            if te or tr:
                pending[i] = True
                episodes += 1
    assert episodes > 0


def test_vector_env_rejects_bad_input():
    ve = gym.make_vec("ftgym/SlidingMass-v0", num_envs=2, vectorization_mode="vector_entry_point")
    ve.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or inf"):
        ve.step(np.array([[np.nan], [0.0]]))
    with pytest.raises(ValueError, match='control="torque"'):
        gym.make_vec("ftgym/TwoLinkLine-v0", num_envs=2, vectorization_mode="vector_entry_point", control="path")
    with pytest.raises(ValueError, match="seed=\\[1, 2, 3\\]: one integer, or a list of num_envs=2 seeds"):
        ve.reset(seed=[1, 2, 3])
    for bad in (0, 2.5, True, 10**20):
        with pytest.raises(ValueError, match=f"num_envs={bad} must be an integer in \\[1, 65536\\]"):
            gym.make_vec("ftgym/SlidingMass-v0", num_envs=bad, vectorization_mode="vector_entry_point")


def test_sb3_adapter_trains_ppo_for_a_few_steps():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnv

    venv = SB3VecEnv(gym.make_vec("ftgym/SlidingMass-v0", num_envs=8, vectorization_mode="vector_entry_point",
                                  max_episode_steps=20))
    assert isinstance(venv, VecEnv)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    obs = venv.reset()
    seen_terminal = False
    for _ in range(25):
        obs, rew, done, infos = venv.step(model.predict(obs)[0])
        for d, inf in zip(done, infos):
            if d:
                assert "terminal_observation" in inf and "TimeLimit.truncated" in inf
                seen_terminal = True
    assert seen_terminal


@pytest.mark.parametrize("env_id", envs.ENV_IDS)
def test_action_repeat_holds_the_action_and_ends_episodes_cleanly(env_id):
    """SB3VecEnv(action_repeat=3) against a single env stepped three times per action:
    same observations, summed rewards, episodes ending inside the three steps end there,
    and the next episode starts from its first observation (no stale-action steps)."""
    K, n = 3, 2
    venv = SB3VecEnv(gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                                  max_episode_steps=40), action_repeat=K)
    venv.seed(3)
    obs = venv.reset()
    se = [gym.make(env_id, max_episode_steps=40) for _ in range(n)]
    for i, e in enumerate(se):
        np.testing.assert_array_equal(obs[i], e.reset(seed=3 + i)[0])
    rng = np.random.default_rng(2)
    ends = 0
    for _ in range(60):
        a = rng.uniform(-1, 1, (n,) + venv.action_space.shape).astype(np.float32)
        if env_id == "ftgym/Brachistochrone-v0":
            a = np.clip(a - 0.6, -1, 1)
        obs, rew, done, infos = venv.step(a)
        for i, e in enumerate(se):
            total, k = 0.0, 0
            for k in range(1, K + 1):
                o, r, te, tr, inf = e.step(a[i])
                total += r
                if te or tr:
                    break
            assert rew[i] == pytest.approx(total, abs=1e-6)
            assert done[i] == (te or tr)
            if done[i]:
                ends += 1
                np.testing.assert_allclose(infos[i]["terminal_observation"], o, atol=1e-6)
                assert infos[i]["TimeLimit.truncated"] == tr
                np.testing.assert_array_equal(obs[i], e.reset()[0])
            else:
                np.testing.assert_allclose(obs[i], o, atol=1e-6)
    assert ends > 0
    with pytest.raises(ValueError, match="action_repeat"):
        SB3VecEnv(gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point"), action_repeat=0)


def test_stall_end_ends_a_training_episode_held_at_rest():
    """``SB3VecEnv(stall_end=K)``: a sub-env whose observation has not changed for K decisions
    ends as a failure with what waiting for the time limit would cost; a moving one does not."""
    ve = gym.make_vec("ftgym/SlidingMass-v0", num_envs=2, vectorization_mode="vector_entry_point")
    venv = SB3VecEnv(ve, stall_end=5)
    venv.reset()
    e = ve.envs[0]
    act = np.array([[0.0], [1.0]], np.float32)  # the first stays at rest, the second moves
    for _ in range(4):
        obs, rew, done, infos = venv.step(act)
        assert not done.any() and rew[0] == pytest.approx(-e.dt)
    obs, rew, done, infos = venv.step(act)
    assert done.tolist() == [True, False] and infos[0]["stalled"] and not infos[0]["is_success"]
    assert rew[0] == pytest.approx(-e.dt - (e.max_time - 5 * e.dt))
    assert "stalled" not in infos[1]
    with pytest.raises(ValueError, match="stall_end=-1"):
        SB3VecEnv(ve, stall_end=-1)


@pytest.mark.parametrize("repeat", [1, 3])
def test_failure_gamma_charges_a_failure_what_waiting_costs_under_the_discount(repeat):
    """``SB3VecEnv(failure_gamma=g)``: the arm leaving its tube costs, instead of the env's lump
    ``max_time - time``, the discounted cost of the decisions left, sum_k D g^k over
    ``n = (max_time - time) / D`` of them (D = repeat dt), summed here term by term; the
    steps before the failure are as without it; g = 1 gives the lump."""
    g = 0.98
    plain = SB3VecEnv(gym.make_vec("ftgym/TwoLinkLine-v0", num_envs=2, vectorization_mode="vector_entry_point"),
                      action_repeat=repeat)
    disc = SB3VecEnv(gym.make_vec("ftgym/TwoLinkLine-v0", num_envs=2, vectorization_mode="vector_entry_point"),
                     action_repeat=repeat, failure_gamma=g)
    one = SB3VecEnv(gym.make_vec("ftgym/TwoLinkLine-v0", num_envs=2, vectorization_mode="vector_entry_point"),
                    action_repeat=repeat, failure_gamma=1.0)
    for v in (plain, disc, one):
        v.seed(3)
        v.reset()
    e = plain.venv.envs[0]
    act = np.array([[1.0, -1.0], [1.0, -1.0]], np.float32)  # full torques: off the line within a few steps
    for _ in range(100):
        (_, r0, d0, i0), (_, r1, d1, _), (_, r2, _, _) = (v.step(act) for v in (plain, disc, one))
        if d0[0]:
            break
        np.testing.assert_array_equal(r0, r1)  # before the failure: the same rewards
    assert d0[0] and d1[0] and not i0[0]["is_success"] and not i0[0]["TimeLimit.truncated"]
    t = i0[0]["time"]
    D = repeat * e.dt
    steps_before = r0[0] + (e.max_time - t)  # the failing decision's own time cost
    n = (e.max_time - t) / D
    assert n > 100  # it failed early: the two costs differ a lot
    whole = int(n)
    tail = sum(D * g**k for k in range(whole)) + D * g**whole * (1.0 - g**(n - whole)) / (1.0 - g)
    assert r1[0] == pytest.approx(steps_before - tail, rel=1e-5)
    assert -r1[0] <= D / (1.0 - g) + D < 1.0 < -r0[0]  # at most D / (1 - g) plus the step, against > 1
    assert r2[0] == pytest.approx(r0[0], rel=1e-6)
    with pytest.raises(ValueError, match="failure_gamma=0"):
        SB3VecEnv(plain.venv, failure_gamma=0)


def test_discounted_failure_wraps_a_single_env_the_same_way():
    """``DiscountedFailure`` (path control has no native vector env): the arm's path pushed at
    full acceleration overruns what it can brake from and fails; that step's reward is the
    plain one with the lump replaced by discounted_failure_cost, each wrapper step one decision
    (here with action repeat 2 inside); earlier steps unchanged."""
    from baselines.actions import ActionRepeat
    from baselines.vec_env import DiscountedFailure, discounted_failure_cost

    g = 0.98
    plain = ActionRepeat(gym.make("ftgym/TwoLinkLine-v0", control="path"), 2)
    disc = DiscountedFailure(ActionRepeat(gym.make("ftgym/TwoLinkLine-v0", control="path"), 2), g,
                             2 * plain.unwrapped.dt)
    plain.reset(seed=0)
    disc.reset(seed=0)
    for _ in range(400):
        _, r0, te, tr, info = plain.step(np.array([1.0], np.float32))
        _, r1, te1, _, _ = disc.step(np.array([1.0], np.float32))
        assert te1 == te
        if te or tr:
            break
        assert r1 == r0
    assert te and not info["is_success"]
    u = plain.unwrapped
    lump = u.max_time - u.time
    D = 2 * u.dt
    assert lump > 1.0
    assert r1 == pytest.approx(r0 + lump - discounted_failure_cost(lump, D, g), rel=1e-12)
    assert discounted_failure_cost(lump, D, g) == pytest.approx(
        sum(D * g**k for k in range(int(lump / D))) + D * g**int(lump / D) * (1 - g**(lump / D % 1)) / (1 - g))
    assert discounted_failure_cost(lump, D, 1.0) == lump
    with pytest.raises(ValueError, match="failure_gamma=True"):
        DiscountedFailure(plain, True, D)


def test_failure_cost_names_the_discount_a_failure_is_charged_under():
    """``failure_cost``: "lump" (off), "discounted" (the algorithm's gamma) or a discount of its
    own; the training env's SB3VecEnv gets it as failure_gamma, the evaluation env never."""
    from baselines.training import _failure_gamma, make_env, split_hyperparams

    for value, want in (("lump", None), ("discounted", 0.98), (0.995, 0.995)):
        setup, _ = split_hyperparams({"failure_cost": value, "gamma": 0.98})
        assert _failure_gamma(setup.failure_cost, 0.98) == want
        for training in (True, False):
            venv = make_env("ftgym/TwoLinkLine-v0", 2, 0, {}, 0.0, 0.98, None, training=training,
                            failure_gamma=_failure_gamma(setup.failure_cost, 0.98))
            while not isinstance(venv, SB3VecEnv):
                venv = venv.venv
            assert venv.failure_gamma == (want if training else None)


def test_exploring_starts_go_to_the_training_envs_only(tmp_path, capsys):
    """``exploring_starts`` (a training option): the training envs start a share of their
    episodes on the optimal motion, the evaluation envs always at rest; an env that does not
    take it, or a share outside [0, 1], is refused with the setting named."""
    from baselines.training import make_env, split_hyperparams, training_env_kwargs

    setup, _ = split_hyperparams({"exploring_starts": 1.0})
    assert setup.exploring_starts == 1.0
    assert split_hyperparams({})[0].exploring_starts == 0.0
    for training in (True, False):
        kw = training_env_kwargs({"task_distribution": "workspace"}, setup, training)
        venv = make_env("ftgym/TwoLinkLine-v0", 2, 0, kw, 0.0, 0.98, None, training=training)
        venv.reset()
        moving = [np.abs(e.state[2:]).max() > 0 for e in venv.venv.venv.envs]
        assert all(moving) == training and any(moving) == training
    with pytest.raises(ValueError, match=r"exploring_starts=1\.5: need a number in \[0, 1\]"):
        split_hyperparams({"exploring_starts": 1.5})
    from baselines.training import cli

    out = tmp_path / "run"
    assert cli(["--env", "ftgym/SlidingMass-v0", "--timesteps", "100", "--hp", "exploring_starts=0.5",
                "--out", str(out), "--no-tensorboard"]) == 2
    assert "exploring_starts=0.5: ftgym/SlidingMass-v0 does not take exploring starts" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("env_id, options", [("ftgym/SlidingMass-v0", {"params": {"distance": 3.0}}),
                                             ("ftgym/TwoLinkLine-v0", {"params": {"m2": 1.7}}),
                                             ("ftgym/Brachistochrone-v0", {"b": (1.5, 0.2)})])
def test_an_autoreset_after_reset_options_is_a_plain_reset(env_id, options):
    """After ``reset(options=...)`` a sub-env's autoreset is a plain reset, as a single env's
    (which goes back to the default instance): its observation and the steps after it those of
    the default instance.  Before, a fixed instance's autoreset returned the cached default
    observation but kept the optioned instance's parameters: the mass's next observation said
    distance 3 after the reset's said 10."""
    n, T = 2, 3
    ve = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", max_episode_steps=T)
    se = gym.make(env_id, max_episode_steps=T)
    ve.reset(seed=0)  # the default instance's first observation is cached by a first autoreset
    a = np.zeros((n,) + ve.single_action_space.shape, np.float32)
    for _ in range(T + 1):
        ve.step(a)
    ve.reset(seed=0, options=options)
    for _ in range(T):
        ve.step(a)
    obs, *_ = ve.step(a)  # the autoreset
    o0, _ = se.reset(seed=0)
    np.testing.assert_array_equal(obs[0], o0)
    for _ in range(2):
        obs, *_ = ve.step(a)
        o, *_ = se.step(a[0])
        np.testing.assert_allclose(obs[0], o, rtol=0, atol=1e-6)


def test_the_arms_parallel_transition_is_the_serial_one_to_the_bit(monkeypatch):
    """From ``PARALLEL_ROWS`` sub-envs the arm's native vector env steps its rows' RK4 over the
    cores: the kernel on random rows of workspace instances (rates and actions drawn here), and
    a 256-env rollout of 60 steps with autoresets, each against the serial one, exactly."""
    import envs.vector as vector
    from envs.two_link import arm_transition, arm_transition_parallel

    assert vector.parallel_ok()  # this machine's numba has a thread-safe layer (omp or tbb)
    ve = gym.make_vec("ftgym/TwoLinkLine-v0", num_envs=vector.PARALLEL_ROWS, vectorization_mode="vector_entry_point",
                      task_distribution="workspace", max_episode_steps=25)
    ve.reset(seed=3)
    u = ve.unwrapped
    rng = np.random.default_rng(11)
    S = u.S.copy()
    S[:, 2:] += rng.normal(size=(S.shape[0], 2))
    A = rng.uniform(-1, 1, (S.shape[0], 2))
    out = []
    for f in (arm_transition, arm_transition_parallel):
        S_, O, R = S.copy(), np.empty_like(u._O), np.zeros_like(u._R)
        f(S_, u.P, A, u.dt, O, R)
        out.append((S_, O, R))
    for x, y in zip(*out):
        np.testing.assert_array_equal(x, y)

    def rollout(rows):
        monkeypatch.setattr(vector, "PARALLEL_ROWS", rows)
        v = gym.make_vec("ftgym/TwoLinkLine-v0", num_envs=256, vectorization_mode="vector_entry_point",
                         task_distribution="workspace", max_episode_steps=25)
        trace = [v.reset(seed=5)[0]]
        r = np.random.default_rng(2)
        for _ in range(60):
            obs, rew, term, trunc, _ = v.step(r.uniform(-1, 1, (256, 2)).astype(np.float32))
            trace += [obs, rew, term, trunc]
        return trace

    for x, y in zip(rollout(256), rollout(10**9)):
        np.testing.assert_array_equal(x, y)


def _parallel_ok_in_child(_):
    import envs.vector as vector

    return vector.parallel_ok()


def test_a_forked_child_steps_serially():
    """GNU OpenMP's threads do not survive a fork: a process forked after the parallel
    transition ran never launches it (and so does not hang)."""
    import multiprocessing

    import envs.vector as vector

    assert vector.parallel_ok()
    with multiprocessing.get_context("fork").Pool(1) as pool:
        assert pool.map(_parallel_ok_in_child, [0]) == [False]


@pytest.mark.parametrize("kw", [{}, {"control": "path"}, {"task_distribution": "chapter"},
                                {"task_distribution": "workspace"}, {"task_distribution": "workspace", "control": "path"}])
def test_the_robot_vector_env_equals_single_envs_step_for_step(kw):
    """ftgym/RobotPath-v0 batched: every sub-env its own line (and payload, on the workspace),
    observations, rewards, terminations and truncations equal to the single envs' through
    the autoresets (random actions, and in path mode a full push that leaves the line)."""
    n = 3
    venv = gym.make_vec("ftgym/RobotPath-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw)
    singles = [gym.make("ftgym/RobotPath-v0", **kw) for _ in range(n)]
    obs, _ = venv.reset(seed=40)
    assert np.array_equal(obs, np.stack([s.reset(seed=40 + i)[0] for i, s in enumerate(singles)]))
    if kw.get("task_distribution") == "workspace":
        assert len({float(s.unwrapped.payload) for s in singles}) == n  # each its own payload
    rng = np.random.default_rng(1)
    done, ends = [False] * n, 0
    for t in range(250):
        a = rng.uniform(-1.0, 1.0, venv.action_space.shape)
        if kw.get("control") == "path":
            a[0] = 1.0  # overshoots the end: a failure, then an autoreset
        o, r, te, tr, _ = venv.step(a)
        for i, s in enumerate(singles):
            if done[i]:  # NEXT_STEP autoreset: the first observation, reward 0
                first, _ = s.reset()
                assert np.array_equal(o[i], first) and r[i] == 0.0 and not (te[i] or tr[i]), (t, i)
                done[i] = False
                continue
            oi, ri, tei, tri, _ = s.step(a[i])
            assert np.array_equal(o[i], oi) and r[i] == ri and (te[i], tr[i]) == (tei, tri), (t, i)
            done[i] = tei or tri
            ends += done[i]
    assert ends >= 3


def test_the_robot_vector_env_trains_through_the_sb3_adapter_and_refuses_what_it_lacks():
    from stable_baselines3 import PPO

    venv = gym.make_vec("ftgym/RobotPath-v0", num_envs=4, vectorization_mode="vector_entry_point",
                        task_distribution="chapter")
    model = PPO("MlpPolicy", SB3VecEnv(venv), n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(128)
    assert model.num_timesteps >= 128
    with pytest.raises(ValueError, match="analytic"):
        gym.make_vec("ftgym/RobotPath-v0", num_envs=2, vectorization_mode="vector_entry_point", physics="mujoco")
    with pytest.raises(ValueError, match="NaN or inf"):
        venv.step(np.full(venv.action_space.shape, np.nan))
    with pytest.raises(ValueError, match="expected"):
        venv.step(np.zeros((3, 3)))
