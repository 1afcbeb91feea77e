"""train.py --backend jax: the exported agents act as they did in JAX, the training env adds
what the SB3 wrappers add, runs report, resume and refuse what they cannot do."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

jax = pytest.importorskip("jax")
pytest.importorskip("rejax")
pytest.importorskip("stable_baselines3")
jax.config.update("jax_enable_x64", True)
import gymnasium as gym  # noqa: E402
import jax.numpy as jnp  # noqa: E402

import envs  # noqa: E402,F401
from baselines import jax_training as jt  # noqa: E402
from baselines.shaping import goal_spec  # noqa: E402
from baselines.training import Setup, load_hyperparams, split_hyperparams  # noqa: E402
from envs import functional  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _agent(algo, env_id="ftgym/SlidingMass-v0", log_feats=True, normalize=True, hp=None):
    fenv, params = functional.make(env_id)
    goal = goal_spec(gym.make(env_id))
    env = jt.training_env(fenv, goal, 1.0, "l1", 1.0, log_feats, None)
    base = {"ppo": {"n_steps": 8, "batch_size": 32, "policy_kwargs": "dict(net_arch=dict(pi=[32, 16], vf=[24]), "
                    "log_std_init=-1.0)"},
            "sac": {"buffer_size": 1000, "learning_starts": 0, "policy_kwargs": "dict(net_arch=[32, 32])"},
            "td3": {"buffer_size": 1000, "learning_starts": 0, "policy_kwargs": "dict(net_arch=[32, 16])"}}[algo]
    cfg = jt.algorithm_config(algo, {**base, **(hp or {})}, 4, 64)
    cfg["normalize_observations"] = normalize
    agent = jt._algorithm_class(algo).create(env=env, env_params=params, **cfg)
    agent = agent.replace(eval_callback=jt._no_evaluation, env=env)
    ts = agent.init_state(jax.random.PRNGKey(3))
    ts = jax.jit(lambda a, t: a.train(train_state=t)[0])(agent, ts)  # a few updates: weights and statistics move
    return env, fenv, params, agent, ts, cfg, goal


@pytest.mark.slow  # compiles a rejax training program
@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_exported_agent_acts_as_in_jax(algo, tmp_path):
    from baselines.agent_io import save_agent
    from baselines.policies import TrainedPolicy

    env, fenv, params, agent, ts, cfg, goal = _agent(algo)
    g = gym.make("ftgym/SlidingMass-v0")
    obs_space = gym.spaces.Box(-np.full(env.n_obs, 50.0, np.float32), np.full(env.n_obs, 50.0, np.float32))
    policy = jt.export_policy(algo, ts, cfg, obs_space, g.action_space)
    spec = {"env": "ftgym/SlidingMass-v0", "log_features": goal, "action_levels": None, "action_repeat": 1,
            "action_gain": 1.0, "normalized": True}
    save_agent(str(tmp_path), policy, algo, jt.normalization(ts, 0.99, True), spec)
    pol = TrainedPolicy.load(str(tmp_path))
    act = jax.jit(jt.deterministic_act(agent, ts))
    rng = np.random.default_rng(0)
    raw = np.concatenate([rng.normal(0, 1, (200, 2)), rng.normal(0, 1e-3, (50, 2))]).astype(np.float32)
    want = np.asarray(act(jax.vmap(env.features)(jnp.asarray(raw))))
    got = np.stack([pol.predict(o)[0] for o in raw])
    # float32 on both sides, by different libraries: XLA's tanh is within 2.3e-7 of the exact one,
    # torch's within 3e-8, and the layers amplify that (seen: 1.9e-5 at most); a weight mapped
    # wrongly (a kernel not transposed, a layer out of order, the log std lost) moves the actions
    # by 1e-2 to 1
    assert np.abs(got - want).max() < 1e-4, np.abs(got - want).max()
    assert np.abs(want).max() > 0 and np.std(want) > 1e-4  # not a constant policy


def test_ppo_networks_start_as_sb3s():
    """SB3's initialization: orthogonal kernels of gain sqrt 2 in the hidden layers, 0.01 on the
    action mean, 1 on the value; zero biases; float32 throughout, log std included (under x64
    a float64 log std drags the policy's losses into float64)."""
    env, fenv, params, agent, _, cfg, _ = _agent("ppo")
    ts = agent.init_state(jax.random.PRNGKey(5))
    actor, critic = ts.actor_ts.params["params"], ts.critic_ts.params["params"]
    layers = [(p, np.sqrt(2.0)) for p in jt._mlp_layers(actor["features"])] + [(jt._dense(actor["action_mean"]), 0.01)]
    crit = jt._mlp_layers(critic)
    layers += [(c, np.sqrt(2.0)) for c in crit[:-1]]
    layers.append((crit[-1], 1.0))
    for (W, b), gain in layers:  # torch layout (out, in): rows or columns orthonormal times the gain
        G = W @ W.T if W.shape[0] <= W.shape[1] else W.T @ W
        np.testing.assert_allclose(G, gain ** 2 * np.eye(len(G)), atol=1e-5 * gain ** 2)
        assert not b.any()
    assert all(leaf.dtype == jnp.float32 for leaf in jax.tree_util.tree_leaves((actor, critic)))


@pytest.mark.slow  # compiles a rejax training program
def test_ppo_iteration_is_rejaxs():
    """The iteration whose update loops carry the networks alone computes rejax's: the same
    random numbers, the same parameters and optimizer states, bit for bit, after two iterations."""
    import rejax

    env, fenv, params, agent, ts, cfg, _ = _agent("ppo")
    ours = jax.jit(lambda a, t: a.train_iteration(a.train_iteration(t)))(agent, ts)
    theirs = jax.jit(lambda a, t: rejax.PPO.train_iteration(a, rejax.PPO.train_iteration(a, t)))(agent, ts)
    a, b = jax.tree_util.tree_leaves(ours), jax.tree_util.tree_leaves(theirs)
    assert len(a) == len(b) > 20
    moved = 0
    for x, y, x0 in zip(a, b, jax.tree_util.tree_leaves(ts)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
        moved += not np.array_equal(np.asarray(x), np.asarray(x0))
    assert moved > 10  # the networks, their optimizers, the rng, the envs moved


def test_training_env_rewards_equal_the_sb3_wrappers():
    """The shaping (l1 and log, gamma_s < 1), the failure's discounted cost and the log features of
    the JAX training env against SB3's wrapper stack on the numba env, step for step."""
    from baselines.training import make_env

    env_id = "ftgym/TwoLinkLine-v0"
    for kind, gs in (("l1", 1.0), ("log", 0.98)):
        fenv, params = functional.make(env_id, seeds=[0])
        goal = goal_spec(gym.make(env_id))
        tenv = jt.training_env(fenv, goal, 0.7, kind, gs, True, 0.99)
        venv = make_env(env_id, 1, 0, {}, 0.7, 0.99, None, training=True, shaping_kind=kind, log_feats=True,
                        shaping_gamma=gs, failure_gamma=0.99)
        o_sb3 = venv.reset()
        o_j, st = tenv.reset_to(0, params)
        assert np.allclose(o_sb3[0], o_j, rtol=1e-6, atol=1e-7)
        step = jax.jit(tenv.step_env)
        rng = np.random.default_rng(1)
        bias = rng.uniform(-1, 1, 2)
        for t in range(400):
            a = np.clip(bias + 0.3 * rng.normal(size=2), -1, 1).astype(np.float32)
            o_sb3, r_sb3, d_sb3, _ = venv.step(a[None])
            o_j, st, r_j, d_j, info = step(jax.random.PRNGKey(0), st, jnp.asarray(a), params)
            assert abs(float(r_j) - float(r_sb3[0])) <= 1e-5 * (1 + abs(float(r_sb3[0]))), (kind, t, r_j, r_sb3)
            assert bool(d_j) == bool(d_sb3[0])
            if d_sb3[0]:
                assert bool(info["failure"]), "the episode failed (the discounted cost was exercised)"
                break
            assert np.allclose(o_sb3[0], o_j, rtol=1e-5, atol=1e-6)
        assert d_sb3[0], "the episode ended"


def test_settings_the_backend_lacks_are_refused():
    hp = load_hyperparams(os.path.join(ROOT, "baselines", "hyperparams", "ppo.yml"), "ftgym/SlidingMass-v0")
    setup, rest = split_hyperparams({**hp, "action_repeat": 2}, "ppo")
    with pytest.raises(ValueError, match="action_repeat=2"):
        jt.check_setup("ppo", rest, setup)
    setup, rest = split_hyperparams(dict(hp), "ppo")
    notes = jt.check_setup("ppo", rest, setup)
    assert notes and "use_sde" in notes[0]
    with pytest.raises(ValueError, match="sde_something"):
        jt.check_setup("ppo", {**rest, "sde_something": 1}, setup)
    with pytest.raises(ValueError, match="ent_coef=0.1"):
        jt.check_setup("sac", {"ent_coef": 0.1}, setup)
    with pytest.raises(ValueError, match="batch_size"):
        jt.algorithm_config("ppo", {"n_steps": 10, "batch_size": 7}, 3, 30)
    assert isinstance(setup, Setup)


@pytest.mark.slow  # compiles a rejax training program
def test_checkpoint_round_trip_and_refusals(tmp_path):
    env, fenv, params, agent, ts, cfg, goal = _agent("sac", log_feats=False)
    folder = str(tmp_path / "step_64")
    jt.save_checkpoint(folder, ts, {"steps": 64, "stage": 0})
    fresh = agent.init_state(jax.random.PRNGKey(9))
    back, place = jt.load_checkpoint(folder, fresh)
    for a, b in zip(jax.tree_util.tree_leaves(ts), jax.tree_util.tree_leaves(back)):
        assert np.array_equal(np.asarray(a), np.asarray(b))
    assert place["steps"] == 64
    # a state of another layout (a PPO's) is refused before anything is read into it
    _, _, _, ppo, pts, _, _ = _agent("ppo", log_feats=False)
    with pytest.raises(ValueError, match="another layout"):
        jt.load_checkpoint(folder, pts)
    # a tensor of the wrong shape under the right name is refused
    from safetensors.numpy import load_file, save_file

    data = load_file(os.path.join(folder, "state.safetensors"))
    key = sorted(data)[0]
    data[key] = np.zeros((3,) + data[key].shape, data[key].dtype)
    save_file(data, os.path.join(folder, "state.safetensors"))
    with pytest.raises(ValueError, match="expected"):
        jt.load_checkpoint(folder, fresh)


def _train(args, cwd):
    env = {**os.environ, "PYTHONPATH": ROOT}
    return subprocess.run([sys.executable, os.path.join(ROOT, "train.py"), "--backend", "jax", "--no-progress",
                           "--no-tensorboard", *args], capture_output=True, text=True, cwd=cwd, env=env, timeout=900)


@pytest.mark.slow
def test_run_reports_resumes_and_ships_a_loadable_agent(tmp_path):
    from baselines.evaluate import run_episode
    from baselines.policies import load_trained

    out = tmp_path / "run"
    common = ["--env", "ftgym/Brachistochrone-v0", "--eval-freq", "4096", "--checkpoint-freq", "4096", "--out",
              str(out), "--hp", "n_steps=64", "curriculum=[3,1]"]
    p = _train(["--timesteps", "8192", *common], tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    rep = json.loads((out / "report.json").read_text())
    assert rep["backend"] == "jax" and rep["training_steps"] == 8192 and rep["compile_s"] > 0
    assert rep["summary"]["default"]["episodes"] == 5 and rep["model"] in ("last", "best at 4096 steps", "best at 8192 steps")
    ev = json.loads((out / "eval" / "evaluations.json").read_text())
    assert ev["split"] == "validation" and ev["timesteps"] == [4096, 8192]
    pol = load_trained("ftgym/Brachistochrone-v0", folder=str(out))
    r = run_episode(gym.make("ftgym/Brachistochrone-v0"), pol, seed=0)
    assert r["time"] > 0
    # an interrupted run (no report yet) resumes from its newest checkpoint and goes on
    (out / "report.json").unlink()
    p = _train(["--timesteps", "12288", "--resume", *common], tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "resumed from" in p.stdout and "step_8192" in p.stdout
    rep = json.loads((out / "report.json").read_text())
    assert rep["training_steps"] == 12288
    assert sorted(os.listdir(out / "checkpoints")) == ["step_12288", "step_4096", "step_8192"]
    # resuming with another backend's settings is refused by name
    (out / "report.json").unlink()
    p = subprocess.run([sys.executable, os.path.join(ROOT, "train.py"), "--backend", "sb3", "--timesteps", "16384",
                        "--resume", "--no-progress", "--no-tensorboard", *common], capture_output=True, text=True,
                       cwd=tmp_path, timeout=300)
    assert p.returncode != 0 and "backend" in p.stderr
