"""train.py end to end (tiny budgets), --resume, and the shipped agents."""

import json
import math
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
pytest.importorskip("stable_baselines3")


def run_train(*args):
    """``train.py ARGS`` in this process (``training.cli``, what train.py runs), its output
    captured: ``(returncode, stdout, stderr)`` as a subprocess's.  The command line itself is
    run as a subprocess by the tests of its exit codes."""
    import contextlib
    import io
    from types import SimpleNamespace

    from baselines.training import cli

    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli(["--no-progress", "--no-tensorboard", *args])
    finally:
        os.chdir(cwd)
    p = SimpleNamespace(returncode=rc, stdout=out.getvalue(), stderr=err.getvalue())
    assert p.returncode == 0, p.stderr[-3000:]
    return p


def train_py(*args, timeout=600):
    """``train.py ARGS`` as a subprocess: the command line itself, its exit code and messages."""
    return subprocess.run([sys.executable, "train.py", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def interrupt(out):
    """Make a finished run folder look interrupted after its last checkpoint: what a run killed
    before its final evaluation leaves (a finished run is never resumed: it is finished)."""
    for name in ("report.json", "agent.json", "policy.safetensors", "episode.png"):
        if (out / name).exists():
            os.remove(out / name)


@pytest.mark.slow
def test_smoke_writes_report_and_plots(tmp_path):
    out = tmp_path / "run"
    p = run_train("--env", "ftgym/SlidingMass-v0", "--timesteps", "3000", "--out", str(out),
                  "--eval-freq", "2000", "--eval-episodes", "2", "--env-kwargs", "mu=0.3")
    rep = json.loads((out / "report.json").read_text())
    assert rep["t_opt"] == pytest.approx(2.0926782, rel=1e-4)
    assert "success_rate" in rep and rep["training_steps"] >= 3000
    assert rep["env_kwargs"] == {"mu": 0.3}
    assert (out / "episode.png").stat().st_size > 10_000
    # the safe format only: weights as tensors, the rest as JSON; no pickle anywhere
    assert (out / "policy.safetensors").exists() and (out / "agent.json").exists()
    assert not list(out.rglob("*.pkl")) and not list(out.rglob("*.zip"))
    meta = json.loads((out / "agent.json").read_text())
    assert meta["normalization"]["obs_rms"] is not None and meta["spec"]["normalized"]
    assert "PPO default" in p.stdout


@pytest.mark.slow
def test_the_robot_env_trains_and_its_agent_acts_in_it(tmp_path):
    """RobotPath-v0 through train.py (on its native vector env): the report against its
    optimum, and the agent loads and acts in a fresh env."""
    pytest.importorskip("pinocchio")
    import envs  # noqa: F401  (registers the ftgym ids)
    from baselines import load_trained

    out = tmp_path / "run"
    run_train("--env", "ftgym/RobotPath-v0", "--timesteps", "4096", "--out", str(out), "--eval-freq", "4096",
              "--eval-episodes", "1", "--env-kwargs", "control=path")
    rep = json.loads((out / "report.json").read_text())
    assert rep["t_opt"] == pytest.approx(0.7489814, rel=1e-4)
    assert rep["env_kwargs"] == {"control": "path"}
    env = gym.make("ftgym/RobotPath-v0", control="path")
    agent = load_trained("ftgym/RobotPath-v0", folder=str(out))
    obs, _ = env.reset(seed=0)
    a, _ = agent.predict(obs, deterministic=True)
    assert env.action_space.contains(np.asarray(a, np.float32).reshape(env.action_space.shape))


@pytest.mark.slow
def test_resume_continues_from_the_last_checkpoint(tmp_path):
    out = tmp_path / "run"
    common = ["--env", "ftgym/SlidingMass-v0", "--out", str(out), "--checkpoint-freq", "2048",
              "--eval-freq", "100000", "--eval-episodes", "1"]
    run_train(*common, "--timesteps", "4096")
    interrupt(out)
    ck = out / "checkpoints"
    for n in (2048, 4096):
        assert {p.name for p in (ck / f"step_{n}").iterdir()} == {
            "policy.safetensors", "agent.json", "optimizer.pt", "state.json"}
    again = train_py("--no-progress", "--no-tensorboard", *common, "--timesteps", "8192")
    assert again.returncode != 0 and "pass --resume to continue it" in again.stderr  # nothing overwritten
    # a truncated newest checkpoint: --resume says so and falls back to the previous one
    w = ck / "step_4096" / "policy.safetensors"
    w.write_bytes(w.read_bytes()[:100])
    p = run_train(*common, "--timesteps", "8192", "--resume")
    assert "step_4096 is unreadable" in p.stderr and "trying the previous one" in p.stderr
    assert "resumed from" in p.stdout and "(2048 steps" in p.stdout
    rep = json.loads((out / "report.json").read_text())
    assert rep["training_steps"] == 8192


@pytest.mark.slow
def test_a_finished_run_is_not_overwritten_without_force(tmp_path):
    out = tmp_path / "run"
    common = ["--env", "ftgym/SlidingMass-v0", "--out", str(out), "--eval-freq", "100000",
              "--eval-episodes", "1", "--checkpoint-freq", "100000"]
    run_train(*common, "--timesteps", "2048")
    before = (out / "report.json").read_text()
    again = train_py("--no-progress", "--no-tensorboard", *common, "--timesteps", "2048")
    assert again.returncode != 0 and "--force to replace it" in again.stderr
    assert (out / "report.json").read_text() == before
    run_train(*common, "--timesteps", "2048", "--force", "--seed", "1")
    assert json.loads((out / "report.json").read_text())["seed"] == 1


@pytest.mark.parametrize("flag,value", [("--timesteps", "0"), ("--timesteps", "-5"), ("--checkpoint-freq", "-1"),
                                        ("--eval-freq", "0"), ("--n-envs", "-2")])
def test_numeric_options_are_validated(flag, value):
    p = train_py(flag, value, timeout=120)
    assert p.returncode == 2 and f"{flag} {value}: must be >= " in p.stderr


def test_args_help_lists_every_field():
    p = train_py("--help", timeout=120)
    for flag in ("--env", "--algo", "--timesteps", "--seed", "--n-envs", "--config", "--out", "--resume",
                 "--env-kwargs", "--force", "--time-budget"):
        assert flag in p.stdout
    assert "(default:" not in p.stdout  # the help texts say their defaults once, themselves


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_hyperparameters_cover_every_env(algo):
    import yaml

    import envs

    hp = yaml.safe_load(open(os.path.join(ROOT, "baselines", "hyperparams", f"{algo}.yml")))
    assert set(envs.ENV_IDS) <= set(hp)


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_zoo_file_holds_only_what_the_zoo_and_the_algorithm_accept(algo):
    """rl_zoo3 consumes a few keys itself and passes the rest to PPO/SAC/TD3(...): every one
    of them must be an argument of the algorithm (ftgym's extras live in ftgym.yml)."""
    import inspect

    import stable_baselines3
    import yaml

    cls = getattr(stable_baselines3, algo.upper())
    zoo_keys = {"n_envs", "n_timesteps", "normalize", "policy", "env_wrapper", "frame_stack", "callback",
                "vec_env_wrapper", "normalize_kwargs", "noise_type", "noise_std"}
    args = set(inspect.signature(cls.__init__).parameters)
    for env_id, h in yaml.safe_load(open(os.path.join(ROOT, "baselines", "hyperparams", f"{algo}.yml"))).items():
        unknown = set(h) - zoo_keys - args
        assert not unknown, (env_id, unknown)
    extras = yaml.safe_load(open(os.path.join(ROOT, "baselines", "hyperparams", "ftgym.yml")))
    for env_id, h in extras.items():
        assert not (set(h) & args), env_id


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_algorithms_train_resume_and_load_safely(tmp_path, algo):
    """SAC and TD3 through the same library: checkpoints hold the replay buffer as arrays
    (``allow_pickle=False``) and the optimizers as tensors; --resume continues; the shipped
    folder loads through the safe format as the algorithm's own policy class."""
    import numpy as np

    import envs  # noqa: F401
    from baselines.policies import TrainedPolicy

    out = tmp_path / "run"
    common = ["--algo", algo, "--env", "ftgym/TwoLinkLine-v0", "--out", str(out), "--checkpoint-freq", "1000",
              "--eval-freq", "100000", "--eval-episodes", "1", "--n-envs", "4", "--hp", "learning_starts=200",
              "curriculum=[1]"]
    run_train(*common, "--timesteps", "1200")
    ck = out / "checkpoints" / "step_1000"
    assert {p.name for p in ck.iterdir()} == {"policy.safetensors", "agent.json", "optimizer.pt", "state.json",
                                               "replay.npz"}
    with np.load(ck / "replay.npz", allow_pickle=False) as z:
        # SB3 calls the callbacks before it stores the step's transitions: 249 of the 250 vector steps
        obs_dim = gym.make("ftgym/TwoLinkLine-v0").observation_space.shape[0]
        assert z["observations"].shape == (249, 4, obs_dim) and int(z["pos"]) == 249
    interrupt(out)
    p = run_train(*common, "--timesteps", "2000", "--resume")
    assert "resumed from" in p.stdout and "step_1000 (1000 steps" in p.stdout
    rep = json.loads((out / "report.json").read_text())
    assert rep["algo"] == algo and rep["training_steps"] == 2000
    assert f"{algo.upper()} default" in p.stdout
    pol = TrainedPolicy.load(str(out))
    assert type(pol.model).__name__ == {"sac": "SACPolicy", "td3": "TD3Policy"}[algo]
    env = gym.make("ftgym/TwoLinkLine-v0")
    obs, _ = env.reset(seed=0)
    a, _ = pol.predict(obs)
    assert a.shape == env.action_space.shape and np.all(np.abs(a) <= 1)
    assert not list(out.rglob("*.pkl")) and not list(out.rglob("*.zip"))


@pytest.mark.slow
def test_time_budget_stops_training_and_still_ships(tmp_path):
    out = tmp_path / "run"
    run_train("--env", "ftgym/SlidingMass-v0", "--timesteps", "10000000", "--time-budget", "4", "--out", str(out),
              "--eval-freq", "100000", "--eval-episodes", "1", "--checkpoint-freq", "100000")
    rep = json.loads((out / "report.json").read_text())
    assert rep["stopped_by_time_budget"] and rep["time_budget_s"] == 4
    # stopped by the budget, not the steps: the training time reached it
    assert 0 < rep["training_steps"] < 10_000_000 and rep["wall_time_s"] >= 4.0
    assert (out / "policy.safetensors").exists()


@pytest.mark.parametrize("extra,message", [
    (["--algo", "sac", "--hp", "action_levels=2"], "needs discrete actions"),
    (["--algo", "ppo", "--hp", "noise_type=normal"], "noise_type is an off-policy setting"),
    (["--algo", "td3", "--hp", "n_epochs=3"], "TD3 does not take these settings"),
    (["--algo", "a2c"], "invalid choice"),
    (["--time-budget", "0"], "--time-budget 0.0: must be > 0"),
    (["--hp", "gamma=0.99x"], "gamma='0.99x': need a number in (0, 1]"),
    (["--hp", "gamma=1.5"], "gamma=1.5: need a number in (0, 1]"),
    (["--hp", "batch_size=0.5"], "batch_size=0.5: need an integer >= 1"),
    (["--hp", "n_steps=1"], "n_steps=1: need an integer >= 2"),
    (["--env-kwargs", "mu=abc"], "mu='abc' is not a number"),
    (["--env-kwargs", "nokey=1"], "unexpected keyword argument 'nokey'; ftgym/SlidingMass-v0 takes ['mass',"),
    (["--hp", "stall_end=-2"], "stall_end=-2: the decisions at an unchanged state"),
    (["--env", "ftgym/TwoLinkLine-v0", "--env-kwargs", "control=path", "--hp", "stall_end=10"],
     "stall_end=10 needs a native vector env"),
    (["--hp", "failure_cost=cheap"], 'failure_cost=\'cheap\': need a number in (0, 1] or "lump" or "discounted"'),
])
def test_algorithm_settings_are_checked(tmp_path, capsys, extra, message):
    """The command line's refusals, in process (``training.cli``: exit code 2 and the message)."""
    from baselines.training import cli

    try:
        rc = cli(["--timesteps", "100", "--out", str(tmp_path / "r"), *extra])
    except SystemExit as exc:  # argparse's own refusals
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2 and message in err, err[-2000:]


@pytest.mark.slow
def test_train_py_exits_2_with_the_message():
    p = train_py("--timesteps", "100", "--hp", "gamma=1.5", timeout=120)
    assert p.returncode == 2 and "gamma=1.5: need a number in (0, 1]" in p.stderr, p.stderr[-2000:]


@pytest.mark.parametrize("kind", ["l1", "log"])
def test_potential_shaping_telescopes(kind):
    """With gamma = 1 the shaped return of every episode is the plain one plus
    Phi(s_T) - Phi(s_0): the optimal policy of the undiscounted return is unchanged (of the
    discounted one only with shaping_gamma matched, the next test)."""
    import numpy as np

    import envs  # noqa: F401

    from baselines.shaping import VecPotentialShaping, goal_spec
    from baselines.vec_env import SB3VecEnv

    env_id = "ftgym/SlidingMass-v0"
    venv = SB3VecEnv(gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=30))
    goal = goal_spec(gym.make(env_id))
    shaped = VecPotentialShaping(venv, goal["goal_dims"], 0.7, 1.0, kind, goal["tol"])
    obs = shaped.reset()
    phi0 = shaped._potential(obs)
    plain_ret, shaped_ret = np.zeros(2), np.zeros(2)
    rng = np.random.default_rng(0)
    for _ in range(30):
        a = rng.uniform(-1, 1, (2, 1))
        obs, r, done, infos = shaped.step(a)
        shaped_ret += r
        plain_ret += -venv.venv.dt
    assert done.all()
    phiT = np.array([shaped._potential(i["terminal_observation"][None])[0] for i in infos])
    np.testing.assert_allclose(shaped_ret - plain_ret, phiT - phi0, rtol=1e-5, atol=1e-5)


def test_log_features_resolve_the_goal_tolerance():
    import numpy as np

    from baselines.shaping import log_features

    obs = np.array([[1e-4, -2e-3, 0.5], [0.0, 0.0, 0.5]], np.float32)
    f = log_features(obs, 2, [5e-5, 1e-3])
    assert f.shape == (2, 5)
    np.testing.assert_allclose(f[:, :3], obs)
    np.testing.assert_allclose(f[0, 3:], [np.log1p(2.0), -np.log1p(2.0)], rtol=1e-6)
    assert np.all(f[1, 3:] == 0)


class _Nudged:
    """A shipped policy seeing every observation scaled by ``1 + eps``: a probe of how much an
    episode's outcome hangs on float rounding."""

    def __init__(self, pol, eps):
        self.pol, self.eps = pol, eps

    def predict(self, observation, **kw):
        return self.pol.predict(np.asarray(observation) * (1.0 + self.eps), **kw)

    def __getattr__(self, name):
        return getattr(self.pol, name)


def _replays_or_is_chaotic(run, pol, claimed_time, rel):
    """True if the replay (``run(policy) -> episode``) matches ``claimed_time`` to ``rel``, or
    else if the episode is chaotic at float32 level: observations nudged by +-1e-6 change its
    time.  A policy that hovers near the goal (the mass's ``random`` agent dithers 30 steps in
    stick-slip) lands on a step the network's float32 rounding decides, and that rounding
    differs between CPUs (on an AMD EPYC it arrived at 1.90 x t_opt, on the machine that wrote
    its evaluation.json at 2.95); a changed loader, env or weights still fails on every
    episode that is not chaotic."""
    ep = run(pol)
    if ep["time"] == pytest.approx(claimed_time, rel=rel):
        return True
    return any(run(_Nudged(pol, e))["time"] != pytest.approx(ep["time"], rel=rel) for e in (1e-6, -1e-6))


def test_shipped_agents_reach_the_goal():
    """The agent of every env (load_trained(env_id)) reaches the goal on the default instance,
    and every shipped agent plays as its evaluation.json claims: the specialists and the
    0.1-style variants their default instance, the generalists (a task preset, any algorithm)
    their first three test episodes, to the same time."""
    from baselines import protocol
    from baselines.evaluate import evaluate
    from baselines.policies import load_trained, shipped_agents

    import envs

    agents = shipped_agents()
    assert set(envs.ENV_IDS) <= {a["env"] for a in agents if a["variant"] is None and a["algo"] == "ppo"}
    for a in agents:
        pol = load_trained(a["env"], variant=a["variant"], algo=a["algo"])
        claimed = json.load(open(os.path.join(a["folder"], "evaluation.json")))
        if "default" in claimed["summary"]:
            run = lambda p: evaluate(lambda env: p, a["env"], p.env_kwargs, episodes=1,  # noqa: E731
                                     record_first=False)["episodes"][0]
            ep = run(pol)
            c = claimed["summary"]["default"]
            if a["variant"] is None and a["algo"] == "ppo":  # the agent load_trained(env_id) returns must arrive
                assert ep["is_success"], a
            if c["success_rate"] == 1.0:
                # the same episode: its time is a whole number of steps (another episode
                # differs by dt / t_opt ~ 1e-2), read as recorded, not through the ratio to
                # t_opt: the solver's t_opt moves at its discretization error (1e-5) when its
                # grid does (the graded nodes did)
                claimed_time = next(e["time"] for e in claimed["episodes"] if e.get("instance") == "default")
                assert _replays_or_is_chaotic(run, pol, claimed_time, 1e-7), (a, ep["time"], claimed_time)
            else:
                assert not ep["is_success"] or _replays_or_is_chaotic(run, pol, math.inf, 1e-7), a
        else:  # a generalist: its first held-out episodes, replayed as the leaderboard played them
            want = sorted(claimed["episodes"], key=lambda e: e["seed"])[:3]
            assert claimed["split"] == "test" and want[0]["seed"] == protocol.first_seed("test")
            for w in want:
                j = w["seed"] - protocol.first_seed("test")
                run = lambda p, w=w, j=j: evaluate(lambda env: p, a["env"], p.env_kwargs, 0, 1,  # noqa: E731
                                                   record_first=False, split="test", first=j,
                                                   optima={w["seed"]: w["t_opt"]})["episodes"][0]
                # the bead's time is a crossing interpolated inside a step: it carries the
                # float32 network's rounding, which differs between CPUs (2.8e-9 on an AMD EPYC
                # against the machine that wrote the file); a different action in any step
                # moves it by more than 1e-4
                assert _replays_or_is_chaotic(run, pol, w["time"], 1e-6), (a, w)


def test_load_trained_without_an_agent_says_how_to_train_one(tmp_path):
    from baselines.policies import load_trained

    with pytest.raises(FileNotFoundError, match="train one with `python train.py --env ftgym/Brachistochrone-v0"):
        load_trained("ftgym/Brachistochrone-v0", folder=str(tmp_path))
    # the signature: load_trained(env_id, variant=None, algo="ppo"), the folder by keyword
    with pytest.raises(FileNotFoundError, match="variant='nope', algo='sac'"):
        load_trained("ftgym/Brachistochrone-v0", "nope", "sac")
    with pytest.raises(ValueError, match="algo='a2c': one of"):
        load_trained("ftgym/Brachistochrone-v0", None, "a2c")
    p = subprocess.run([sys.executable, "-m", "baselines.evaluate", "--env", "ftgym/SlidingMass-v0", "--variant", "nope"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.startswith("error: no trained agent") and "Traceback" not in p.stderr


def test_an_agent_of_ones_own_is_scored_in_its_folder(tmp_path):
    """``baselines.evaluate --agent FOLDER``: the folder's agent against the optimum, the
    evaluation written into that folder (its training figure kept), the shipped one untouched;
    --variant/--algo with --agent refused."""
    import shutil

    shipped = os.path.join(ROOT, "baselines", "trained", "ftgym__SlidingMass-v0")
    own = tmp_path / "mine"
    shutil.copytree(shipped, own)
    (own / "evaluation.json").unlink()
    before = {f: os.path.getmtime(os.path.join(shipped, f)) for f in os.listdir(shipped)}
    figure = (own / "episode.png").read_bytes()
    p = subprocess.run([sys.executable, "-m", "baselines.evaluate", "--env", "ftgym/SlidingMass-v0", "--agent", str(own),
                        "--episodes", "1"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    ev = json.loads((own / "evaluation.json").read_text())
    assert ev["command"].endswith(f"--agent {own}") and ev["summary"]["default"]["episodes"] == 1
    assert ev["summary"]["default"]["success_rate"] == 1.0 and "PPO" in p.stdout
    assert (own / "evaluation_episode.png").exists() and (own / "episode.png").read_bytes() == figure
    assert {f: os.path.getmtime(os.path.join(shipped, f)) for f in os.listdir(shipped)} == before
    p = subprocess.run([sys.executable, "-m", "baselines.evaluate", "--env", "ftgym/SlidingMass-v0", "--agent", str(own),
                        "--algo", "sac"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "--agent names the agent" in p.stderr


@pytest.mark.slow
def test_curriculum_advances_on_success_and_resumes_in_its_stage(tmp_path):
    """curriculum=[1000, 1] on the bead: a goal set 5 m wide is reached at once, so the
    first stage ends at its first evaluation and the rest of the budget trains on the
    task; --resume continues in stage 2."""
    out = tmp_path / "run"
    common = ["--env", "ftgym/Brachistochrone-v0", "--out", str(out), "--eval-freq", "2048", "--eval-episodes", "1",
              "--checkpoint-freq", "2048", "--hp", "curriculum=[1000,1]", "n_envs=4"]
    p = run_train(*common, "--timesteps", "8192")
    assert "curriculum stage 1/2: goal scale 1000" in p.stdout and "curriculum stage 2/2" in p.stdout
    rep = json.loads((out / "report.json").read_text())
    first = rep["curriculum"]["stages"][0]
    assert first["reached"] and first["end_step"] <= 4096
    assert rep["training_steps"] >= 8192
    assert rep["model"] == "last" or rep["model"].startswith("best at")
    interrupt(out)
    p = run_train(*common, "--timesteps", "12288", "--resume")
    assert "curriculum stage 2/2" in p.stdout and "stage 1/2" not in p.stdout.split("resumed from")[1]


@pytest.mark.slow
def test_discrete_levels_and_action_repeat_are_played_as_trained(tmp_path):
    """A policy trained with action_levels=3, action_repeat=2 outputs Box actions in
    {-1, 0, 1} on the unmodified env and changes them only every second step."""
    import numpy as np

    import envs  # noqa: F401
    from baselines.policies import TrainedPolicy

    out = tmp_path / "run"
    run_train("--env", "ftgym/SlidingMass-v0", "--timesteps", "4096", "--out", str(out), "--eval-freq", "100000",
              "--eval-episodes", "1", "--hp", "action_levels=3", "action_repeat=2", "use_sde=False")
    assert json.loads((out / "agent.json").read_text())["spec"]["action_levels"] == 3
    pol = TrainedPolicy.load(str(out))
    env = gym.make("ftgym/SlidingMass-v0")
    obs, _ = env.reset(seed=0)
    pol.reset()
    acts = []
    for _ in range(20):
        a, _ = pol.predict(obs)
        acts.append(float(np.asarray(a).reshape(-1)[0]))
        obs, *_ = env.step(a)
    assert set(acts) <= {-1.0, 0.0, 1.0}
    assert all(acts[2 * i] == acts[2 * i + 1] for i in range(10))
    calls = []
    pol.model.predict = lambda o, **kw: (calls.append(1), (np.array([2]), None))[1]
    pol.reset()
    for _ in range(6):
        assert pol.predict(obs)[0].tolist() == [1.0]
    assert len(calls) == 3


@pytest.mark.slow
def test_action_gain_is_played_as_trained(tmp_path):
    """A policy trained with action_gain=4 is played with the same gain: its action on the
    unmodified env is clip(4 m, -1, 1) of the network's mean m, in training (the VecEnv
    layer) and in ``TrainedPolicy.predict`` alike; the gain is validated and refused with
    discrete levels."""
    import numpy as np

    import envs  # noqa: F401
    from baselines.actions import VecActionGain
    from baselines.policies import TrainedPolicy
    from baselines.training import make_env, split_hyperparams

    out = tmp_path / "run"
    run_train("--env", "ftgym/SlidingMass-v0", "--timesteps", "2048", "--out", str(out), "--eval-freq", "100000",
              "--eval-episodes", "1", "--hp", "action_gain=4", "use_sde=False")
    assert json.loads((out / "agent.json").read_text())["spec"]["action_gain"] == 4.0
    pol = TrainedPolicy.load(str(out))
    env = gym.make("ftgym/SlidingMass-v0")
    obs, _ = env.reset(seed=0)
    raw, _ = pol.model.predict(pol.normalize(obs), deterministic=True)
    np.testing.assert_allclose(pol.predict(obs)[0], np.clip(4.0 * np.asarray(raw), -1, 1), rtol=1e-6)
    pol.model.predict = lambda o, **kw: (np.array([0.1]), None)
    np.testing.assert_allclose(pol.predict(obs)[0], [0.4], rtol=1e-6)
    pol.model.predict = lambda o, **kw: (np.array([-0.3]), None)
    assert pol.predict(obs)[0].tolist() == [-1.0]

    venv = make_env("ftgym/SlidingMass-v0", 1, 0, {}, 0.0, 0.99, None, action_gain=4.0)
    assert isinstance(venv, VecActionGain)
    sent = []
    inner_step = venv.venv.step_async
    venv.venv.step_async = lambda a: (sent.append(np.array(a)), inner_step(a))
    venv.reset()
    venv.step(np.array([[0.2]], np.float32))
    np.testing.assert_allclose(sent[0], [[0.8]], rtol=1e-6)
    for bad in (0.5, float("nan"), True, "x"):
        with pytest.raises(ValueError, match="action_gain="):
            split_hyperparams({"action_gain": bad}, "ppo")
    with pytest.raises(ValueError, match="drop one of them"):
        split_hyperparams({"action_gain": 4, "action_levels": 3}, "ppo")


def test_matched_shaping_telescopes_in_the_discounted_return():
    """shaping_gamma = the algorithm's gamma: over an episode the discounted shaped return is
    the env's own minus Phi(s_0) plus gamma^T Phi(s_T), whatever the actions (Ng et al.'s
    invariance); with the default shaping_gamma = 1 it is not (the difference is a
    per-step cost on the goal errors)."""
    import numpy as np

    import envs  # noqa: F401
    from baselines import training as train
    from baselines.training import split_hyperparams

    env_id, g = "ftgym/SlidingMass-v0", 0.98
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (600, 1, 1)).astype(np.float32)  # the time limit: 500 steps
    acts[:60] = 1.0  # move, then dither: the episode runs to the time limit or arrives

    def returns(shaping, sg):
        venv = train.make_env(env_id, 1, 0, {}, shaping, g, None, shaping_gamma=sg)
        obs = venv.reset()
        phi0 = venv._potential(obs)[0] if shaping else 0.0
        total, t = 0.0, 0
        for a in acts:
            obs, r, done, infos = venv.step(a)
            total += g**t * float(r[0])
            t += 1
            if done[0]:
                last = infos[0]["terminal_observation"][None]
                return total, phi0, (venv._potential(last)[0] if shaping else 0.0), t
        raise AssertionError("the episode did not end")

    raw, _, _, T = returns(0.0, 1.0)
    shaped, phi0, phiT, T2 = returns(1.0, g)
    assert T2 == T
    assert shaped == pytest.approx(raw - phi0 + g**T * phiT, rel=1e-5, abs=1e-6)
    unmatched, phi0, phiT, _ = returns(1.0, 1.0)
    assert abs(unmatched - (raw - phi0 + g**T * phiT)) > 1e-3
    assert split_hyperparams({"shaping_gamma": "matched"}, "ppo")[0].shaping_gamma == "matched"
    for bad in (0.0, 1.5, "0.9", True, float("nan")):
        with pytest.raises(ValueError, match="shaping_gamma="):
            split_hyperparams({"shaping_gamma": bad}, "ppo")


def test_position_only_shaping_ignores_the_rates():
    """shaping_kind="position": the potential is the l1 norm of the position errors alone,
    so a step that only changes the velocity is not shaped."""
    import numpy as np

    from baselines import training as train

    env_id = "ftgym/SlidingMass-v0"
    venv = train.make_env(env_id, 2, 0, {}, 1.0, 0.995, None, shaping_kind="position")
    assert venv.k == gym.make(env_id).unwrapped.position_dims == 1
    obs = np.array([[-0.5, 0.9], [-0.5, -0.2]], np.float32)
    np.testing.assert_allclose(venv._potential(obs), [-0.5, -0.5])


def test_loading_an_agent_never_unpickles(tmp_path):
    """A crafted agent folder: pickle payloads in model.zip and vecnormalize.pkl (the 0.1
    format) and next to a valid safe agent.  Loading refuses the first and ignores the
    payloads in the second; the payload never runs."""
    import pickle
    import shutil
    import zipfile

    from baselines.policies import TRAINED_DIR, load_trained

    marker = tmp_path / "pwned"

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    evil = tmp_path / "evil"
    evil.mkdir()
    (evil / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload()))
    with zipfile.ZipFile(evil / "model.zip", "w") as z:
        z.writestr("data", pickle.dumps(Payload()))
    with pytest.raises(FileNotFoundError, match="pickle-based format of ftgym 0.1"):
        load_trained("ftgym/SlidingMass-v0", folder=str(evil))
    good = tmp_path / "good"
    shutil.copytree(os.path.join(TRAINED_DIR, "ftgym__SlidingMass-v0"), good)
    shutil.copy(evil / "vecnormalize.pkl", good / "vecnormalize.pkl")
    shutil.copy(evil / "model.zip", good / "model.zip")
    pol = load_trained("ftgym/SlidingMass-v0", folder=str(good))
    env = gym.make("ftgym/SlidingMass-v0")
    obs, _ = env.reset(seed=0)
    pol.predict(obs)
    assert not marker.exists()
    # a safetensors file is parsed as tensors: a pickle in its place is an error, not a call
    shutil.copy(evil / "vecnormalize.pkl", good / "policy.safetensors")
    with pytest.raises(Exception):
        load_trained("ftgym/SlidingMass-v0", folder=str(good))
    assert not marker.exists()


def test_policy_kwargs_are_parsed_without_eval(tmp_path):
    import torch.nn as nn

    from baselines.agent_io import parse_policy_kwargs

    assert parse_policy_kwargs("dict(net_arch=[64, 64], activation_fn=nn.Tanh, log_std_init=-1.0)") == {
        "net_arch": [64, 64], "activation_fn": nn.Tanh, "log_std_init": -1.0}
    assert parse_policy_kwargs("dict(net_arch=dict(pi=[32], vf=[32]))") == {"net_arch": {"pi": [32], "vf": [32]}}
    marker = tmp_path / "x"
    for bad in (f"__import__('os').system('touch {marker}') or dict()", "dict(a=open('f'))",
                "dict(activation_fn=nn.Module)", "[1, 2]"):
        with pytest.raises(ValueError):
            parse_policy_kwargs(bad)
    p = train_py("--timesteps", "10", "--out", str(tmp_path / "r"), "--hp",
                 f"policy_kwargs=__import__('os').system('touch {marker}') or dict()", timeout=300)
    assert p.returncode != 0 and "is not allowed" in p.stderr
    assert not marker.exists()


@pytest.mark.parametrize("env_id", ["ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0"])
def test_goal_tolerances_follow_the_env(env_id):
    """Shaping and log features read the env's public goal interface: change an env's
    tolerance and they follow (0.1 kept a table keyed by env name that did not)."""
    from baselines.shaping import goal_spec

    base = goal_spec(gym.make(env_id))
    tight = goal_spec(gym.make(env_id, pos_tol=1e-4))
    assert base["goal_dims"] == len(base["tol"]) and tight["tol"][0] < base["tol"][0]
    import envs  # noqa: F401

    u = gym.make(env_id).unwrapped
    u.reset(seed=0)
    errs = u.final_errors()
    assert set(errs) == {"position_error", "velocity_error"} and errs["position_error"] != 0.0
    with pytest.warns(DeprecationWarning, match="actuator_limits"):
        assert (u.torque_limits == u.actuator_limits).all()


@pytest.mark.slow
def test_init_starts_from_an_agent_and_refuses_one_that_does_not_fit(tmp_path):
    """--init puts a shipped agent's policy into the new run (a warm start, read in the safe
    format): with learning_rate 0 the trained weights are the agent's, to the bit.  An agent of
    another env (another network) or another algorithm is refused with the reason."""
    from safetensors.torch import load_file

    agent = os.path.join(ROOT, "baselines", "trained", "ftgym__SlidingMass-v0")
    out = tmp_path / "run"
    p = run_train("--env", "ftgym/SlidingMass-v0", "--timesteps", "2048", "--out", str(out), "--init", agent,
                  "--eval-freq", "100000", "--eval-episodes", "1", "--checkpoint-freq", "100000",
                  "--hp", "learning_rate=0.0", "curriculum=[1]")
    assert "initialized from" in p.stdout
    mine, theirs = load_file(str(out / "policy.safetensors")), load_file(os.path.join(agent, "policy.safetensors"))
    assert set(mine) == set(theirs) and all(bool((mine[k] == theirs[k]).all()) for k in mine)
    for algo, other, words in (("ppo", "ftgym__TwoLinkLine-v0", "would see other observations"),
                               ("ppo", "ftgym__SlidingMass-v0__chapter", "network does not fit"),
                               ("sac", "ftgym__SlidingMass-v0", "a ppo agent")):
        bad = train_py("--no-progress", "--no-tensorboard", "--env", "ftgym/SlidingMass-v0", "--algo", algo,
                       "--timesteps", "256", "--out", str(tmp_path / f"bad_{algo}"),
                       "--init", os.path.join(ROOT, "baselines", "trained", other))
        assert bad.returncode == 2 and words in bad.stderr, bad.stderr[-2000:]


def test_curriculum_kwargs_loosen_the_arms_tube_with_the_goal_and_not_in_the_task():
    """curriculum_kwargs=[line_tol]: a stage of goal scale 10 trains in a tube ten times the
    task's (from env_kwargs, else the env's default), scale 1 is the task unchanged, and
    the vector env the training runs on gets the same tube; a name the env has not as a
    positive number is refused with the name."""
    from baselines.training import curriculum_bases, make_env, split_hyperparams, stage_env_kwargs

    setup, _ = split_hyperparams({"curriculum": [10, 1], "curriculum_kwargs": ["line_tol"]})
    assert setup.curriculum_kwargs == ("line_tol",)
    bases = curriculum_bases("ftgym/TwoLinkLine-v0", {}, setup.curriculum_kwargs)
    assert bases == {"line_tol": 0.05}
    assert curriculum_bases("ftgym/TwoLinkLine-v0", {"line_tol": 0.02}, ["line_tol"]) == {"line_tol": 0.02}
    kw = stage_env_kwargs({"task_distribution": "chapter"}, 10.0, bases)
    assert kw == {"task_distribution": "chapter", "goal_scale": 10.0, "line_tol": 0.5}
    assert stage_env_kwargs({"task_distribution": "chapter"}, 1.0, bases) == {"task_distribution": "chapter"}
    venv = make_env("ftgym/TwoLinkLine-v0", 2, 0, kw, 1.0, 0.98, None)
    native = venv
    while hasattr(native, "venv"):  # down the SB3 wrappers to the batched env
        native = native.venv
    assert {e.line_tol for e in native.envs} == {0.5}  # each sub-env's parameter row, the batch's physics
    with pytest.raises(ValueError, match="'elbow'"):
        curriculum_bases("ftgym/TwoLinkLine-v0", {}, ["elbow"])
    for given in ("line_tol", "[line_tol]", "['line_tol']"):  # as --hp writes them
        assert split_hyperparams({"curriculum_kwargs": given})[0].curriculum_kwargs == ("line_tol",)
    for bad in ([3], "[line tol]"):
        with pytest.raises(ValueError, match="curriculum_kwargs"):
            split_hyperparams({"curriculum_kwargs": bad})


def _nan_after(monkeypatch, n_updates):
    """PPO whose parameters turn NaN after its n-th update: a diverged run."""
    import torch
    from stable_baselines3 import PPO

    orig, calls = PPO.train, {"n": 0}

    def train(self):
        orig(self)
        calls["n"] += 1
        if calls["n"] == n_updates:
            with torch.no_grad():
                for p in self.policy.parameters():
                    p.fill_(float("nan"))

    monkeypatch.setattr(PPO, "train", train)


@pytest.mark.slow
def test_a_diverged_run_ends_with_its_best_model(tmp_path, monkeypatch):
    """NaN parameters make torch refuse the policy's distribution: the run stops there, says
    so in its report and ships the best model it kept, finite; with none kept, a clear error."""
    import torch

    from baselines.policies import TrainedPolicy
    from baselines.training import Args, main

    _nan_after(monkeypatch, 3)
    kw = dict(env="ftgym/SlidingMass-v0", timesteps=50_000, hp={"n_steps": 16, "curriculum": [1]},
              eval_episodes=1, random_instances=0, checkpoint_freq=100_000, progress=False, tensorboard=False)
    out = tmp_path / "run"
    rep = main(Args(out=str(out), eval_freq=256, **kw))
    assert rep["diverged"]["env_steps"] == 3 * 16 * 16 and "distribution" in rep["diverged"]["error"]
    assert rep["model"].startswith("best at") and rep["training_steps"] < 50_000
    pol = TrainedPolicy.load(str(out))
    assert all(bool(torch.isfinite(p).all()) for p in pol.model.parameters())
    _nan_after(monkeypatch, 1)
    with pytest.raises(RuntimeError, match="diverged at 256 env steps .* before any model was kept"):
        main(Args(out=str(tmp_path / "early"), eval_freq=100_000, **kw))


@pytest.mark.slow
def test_the_learning_rate_anneals_with_the_runs_progress(tmp_path):
    """``lr_anneal=[start, final]``: the learning rate of SB3's next update is the YAML's
    until ``start`` of the run, then falls on a line to ``final`` of it at the end; the
    optimizer receives it; bad settings are errors naming the fix; a run records it."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    import envs  # noqa: F401
    from baselines.training import Args, _lr_anneal, main, split_hyperparams

    setup, hp = split_hyperparams({"lr_anneal": "[0.5, 0.1]", "learning_rate": 1e-3}, "ppo")
    assert setup.lr_anneal == (0.5, 0.1) and "lr_anneal" not in hp
    progress = {"p": 0.0}
    model = PPO("MlpPolicy", gym.make("ftgym/SlidingMass-v0"), n_steps=32, batch_size=32, n_epochs=1,
                learning_rate=1e-3, device="cpu", seed=0)
    cb = _lr_anneal(setup, 1e-3, lambda m: progress["p"])
    for p, want in ((0.2, 1e-3), (0.75, 1e-3 * (1 - 0.45)), (1.0, 1e-4)):
        progress["p"] = p
        model.learn(32, callback=cb, reset_num_timesteps=False)
        lrs = {g["lr"] for g in model.policy.optimizer.param_groups}
        assert len(lrs) == 1 and lrs.pop() == pytest.approx(want), (p, lrs)
    for bad, message in (([1.0, 0.1], "start must lie in"), ([0.0, 2.0], "final in \\[0, 1\\]"),
                         ("abc", "give \\[start, final\\]")):
        with pytest.raises(ValueError, match=message):
            split_hyperparams({"lr_anneal": bad}, "ppo")
    with pytest.raises(ValueError, match="scales a constant learning rate"):
        split_hyperparams({"lr_anneal": [0.0, 0.1], "learning_rate": "lin_3e-4"}, "ppo")
    rep = main(Args(env="ftgym/SlidingMass-v0", out=str(tmp_path / "run"), timesteps=2 * 16 * 16,
                    hp={"n_steps": 16, "curriculum": [1], "lr_anneal": [0.0, 0.0]}, eval_freq=100_000,
                    eval_episodes=1, random_instances=0, checkpoint_freq=100_000, progress=False,
                    tensorboard=False))
    assert rep["hyperparameters"]["lr_anneal"] == [0.0, 0.0]


@pytest.mark.slow
def test_exploration_anneals_late_in_the_run(tmp_path):
    """``explore_anneal=[start, final]``: PPO's log std is capped on a line from its initial
    value at ``start`` to ``final`` at the end of the run (with gSDE too: the mass's default);
    TD3's action noise follows the same line from ``noise_std``."""
    from safetensors.numpy import load_file
    from stable_baselines3.common.noise import NormalActionNoise, VectorizedActionNoise

    from baselines.training import Args, Setup, _anneal, anneal_value, main, split_hyperparams

    assert anneal_value(0.3, 0.5, -1.0, -4.0) == -1.0
    assert anneal_value(0.75, 0.5, -1.0, -4.0) == pytest.approx(-2.5)
    assert anneal_value(1.2, 0.5, -1.0, -4.0) == -4.0
    kw = dict(env="ftgym/SlidingMass-v0", timesteps=4 * 16 * 16, eval_freq=100_000, eval_episodes=1,
              random_instances=0, checkpoint_freq=100_000, progress=False, tensorboard=False)
    stds = {}
    for name, extra in (("plain", {}), ("annealed", {"explore_anneal": [0.0, -4.0]})):
        rep = main(Args(out=str(tmp_path / name), hp={"n_steps": 16, "curriculum": [1], **extra}, **kw))
        assert rep["model"] == "last"
        stds[name] = load_file(str(tmp_path / name / "policy.safetensors"))["log_std"]
    # 4 rollouts, at progress 0, 1/4, 1/2, 3/4: the last one capped at -1 + (-4 + 1) * 3/4 = -3.25;
    # one update after it moves a parameter by about 10 Adam steps of 3e-4
    assert stds["annealed"].max() < -3.2
    assert np.all(np.abs(stds["plain"] + 1.0) < 0.1)

    setup, _ = split_hyperparams({"noise_type": "normal", "noise_std": 0.2, "explore_anneal": "[0.5, 0.02]"}, "td3")
    assert setup.explore_anneal == (0.5, 0.02) and isinstance(setup, Setup)
    noise = VectorizedActionNoise(NormalActionNoise(np.zeros(2), 0.2 * np.ones(2)), 3)
    progress = {"p": 0.4}
    cb = _anneal("td3", setup, lambda m: progress["p"])
    cb.model = type("M", (), {"action_noise": noise})()
    for p, want in ((0.4, 0.2), (0.75, 0.11), (1.0, 0.02)):
        progress["p"] = p
        cb.on_rollout_start()
        assert all(np.allclose(n._sigma, want) for n in noise.noises), (p, want)
    for bad, message in (([1.0, -3.0], "start must lie in"), ("abc", "give \\[start, final\\]")):
        with pytest.raises(ValueError, match=message):
            split_hyperparams({"explore_anneal": bad}, "ppo")
    with pytest.raises(ValueError, match="anneals the action noise"):
        split_hyperparams({"explore_anneal": [0.5, 0.01]}, "sac")
    with pytest.raises(ValueError, match="the actions are discrete"):
        split_hyperparams({"explore_anneal": [0.5, -3.0], "action_levels": 2}, "ppo")
    with pytest.raises(ValueError, match="standard deviation, >= 0"):
        split_hyperparams({"noise_type": "normal", "explore_anneal": [0.5, -1.0]}, "td3")


def test_the_sb3_members_ftgym_reads_exist_in_the_installed_release():
    """baselines.sb3_compat reads members of SB3 that are not its public API: each exists, with
    the meaning used, in the installed release (an upgrade that moves one fails here)."""
    import stable_baselines3 as sb3
    from stable_baselines3 import PPO, SAC

    from baselines import sb3_compat

    sb3_compat.check_version(sb3.__version__)
    for algo in (PPO, SAC):
        model = algo("MlpPolicy", "Pendulum-v1", device="cpu", **({"n_steps": 64} if algo is PPO else {}))
        dicts, tensors = sb3_compat.torch_save_params(model)
        assert "policy" in dicts and all(isinstance(n, str) for n in [*dicts, *tensors])
        assert sb3_compat.gradient_updates(model) == 0
        sb3_compat.set_gradient_updates(model, 7)
        assert sb3_compat.gradient_updates(model) == 7
        params = sb3_compat.constructor_parameters(model.policy)
        assert {"observation_space", "action_space", "net_arch"} <= set(params)
    with pytest.raises(ImportError, match="stable-baselines3>=2.3,<3"):
        sb3_compat.check_version("3.1.0")
