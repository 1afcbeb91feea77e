"""baselines.sweep: the sweep file is validated before Ray starts; a 2-trial sweep runs end to
end on a local Ray, writes summary.json and restores when run again."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
pytest.importorskip("stable_baselines3")


def write(tmp_path, text):
    p = tmp_path / "sweep.yaml"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("text,message", [
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nlr: 3\n", "unknown keys ['lr']"),
    ("env: ftgym/Nope-v0\nalgo: ppo\nseeds: [0]\n", "env 'ftgym/Nope-v0' is not registered"),
    ("env: ftgym/SlidingMass-v0\nalgo: a2c\nseeds: [0]\n", "algo 'a2c'"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\n", "'seeds' is required"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [-1]\n", "non-negative integers"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nhp: {learning_rate: {loguniform: [0, 1]}}\n", "lo > 0"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nhp: {n_steps: {grid: []}}\n", "non-empty list"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nevaluation: {episodes: 3}\n", "unknown evaluation keys"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\ntimesteps: 0\n", "timesteps 0 must be >= 1"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\ninit: no/such/agent\n", "is not an agent folder"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: []\n", "seeds is empty"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nhp: {gamma: {grdi: [0.9]}}\n", "did you mean 'grid'"),
    # what a trial would refuse, refused before Ray starts: the hyperparameters and the env arguments
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nhp: {explore_anneal: {grid: [[0.5, -3], [2, -3]]}}\n",
     "with hp {'explore_anneal': [2, -3]}: explore_anneal=[2, -3]: start must lie in [0, 1)"),
    ("env: ftgym/SlidingMass-v0\nalgo: [td3, ppo]\nseeds: [0]\nhp: {noise_type: normal}\n",
     "ppo with hp {'noise_type': 'normal'}: noise_type is an off-policy setting"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nenv_kwargs: {mu: {uniform: [-0.1, 0.2]}}\n",
     "with env_kwargs {'mu': -0.1}: mu=-0.1 must be >= 0"),
    ("env: ftgym/TwoLinkLine-v0\nalgo: ppo\nseeds: [0]\nenv_kwargs: {contrl: path}\n", "unexpected keyword argument 'contrl'"),
    # budgets per algorithm name every algorithm of the sweep; the backend is one train.py has
    ("env: ftgym/SlidingMass-v0\nalgo: [ppo, sac]\nseeds: [0]\ntimesteps: {ppo: 1000}\n", "one budget per algorithm"),
    ("env: ftgym/SlidingMass-v0\nalgo: [ppo]\nseeds: [0]\ntimesteps: {ppo: 0}\n", "must be >= 1"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nbackend: tf\n", "backend 'tf'"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nbackend: jax\nhp: {action_repeat: 2}\n",
     "--backend jax does not take action_repeat=2"),
    # one env's own arguments name an env of the sweep, are plain values, and go through gym.make
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nenv_kwargs_per_env: {ftgym/TwoLinkLine-v0: {observe_line: true}}\n",
     "names ['ftgym/TwoLinkLine-v0'], which the sweep does not train"),
    ("env: ftgym/TwoLinkLine-v0\nalgo: ppo\nseeds: [0]\nenv_kwargs_per_env: {ftgym/TwoLinkLine-v0: {observe_line: {grid: [true]}}}\n",
     "plain values only"),
    ("env: ftgym/TwoLinkLine-v0\nalgo: ppo\nseeds: [0]\nenv_kwargs: {observe_line: true}\n"
     "env_kwargs_per_env: {ftgym/TwoLinkLine-v0: {observe_line: false}}\n", "which env_kwargs sets for every env"),
    ("env: [ftgym/TwoLinkLine-v0, ftgym/SlidingMass-v0]\nalgo: ppo\nseeds: [0]\n"
     "env_kwargs_per_env: {ftgym/SlidingMass-v0: {observe_line: true}}\n", "unexpected keyword argument 'observe_line'"),
    ("env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\nhyperparams: no/such/folder\n", "is not a folder"),
])
def test_sweep_files_are_validated(tmp_path, text, message):
    from baselines.sweep import load_spec

    with pytest.raises(ValueError, match=None) as exc:
        load_spec(write(tmp_path, text))
    assert message in str(exc.value)


@pytest.mark.parametrize("args,message", [
    (["--cpus", "2", "--address", "auto"], "--cpus 2 sizes the local Ray; with --address auto"),
    (["--cpus", "0"], "--cpus 0: must be >= 1"),
    (["--timesteps", "0"], "--timesteps 0: must be >= 1"),
])
def test_sweep_options_are_validated(tmp_path, capsys, args, message):
    from baselines.sweep import main

    with pytest.raises(SystemExit) as exc:
        main([os.path.join(ROOT, "sweeps", "smoke.yaml"), "--out", str(tmp_path / "o"), *args])
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_search_space_and_trial_keys():
    ray = pytest.importorskip("ray")  # noqa: F841
    from baselines.sweep import param_space, trial_key

    spec = {"env": ["ftgym/SlidingMass-v0"], "algo": ["ppo", "sac"], "seeds": [0, 1], "timesteps": 1000,
            "time_budget": None, "evaluation": {}, "env_kwargs": {"task_distribution": {"grid": ["chapter", "workspace"]}},
            "train_env_kwargs": {}, "hp": {"learning_rate": {"loguniform": [1e-4, 1e-3]}, "n_steps": 64}}
    space = param_space(spec, "/tmp/x", timesteps=500)
    assert space["timesteps"] == 500 and space["algo"] == {"grid_search": ["ppo", "sac"]}
    assert space["env_kwargs"]["task_distribution"] == {"grid_search": ["chapter", "workspace"]}
    assert type(space["hp"]["learning_rate"]).__name__ == "Float" and space["hp"]["n_steps"] == 64
    cfg = {"env": "ftgym/SlidingMass-v0", "algo": "sac", "seed": 1, "timesteps": 500, "time_budget": None,
           "env_kwargs": {"task_distribution": "workspace"}, "train_env_kwargs": {}, "hp": {"n_steps": 64}}
    k = trial_key(cfg)
    assert k.startswith("SlidingMass-v0__workspace__sac__s1__") and k == trial_key(dict(cfg))
    assert trial_key({**cfg, "hp": {"n_steps": 128}}) != k and trial_key({**cfg, "seed": 2}) != k
    # a warm start is a setting of its own; without one the key is what it always was
    assert trial_key({**cfg, "init": "/a/b"}) != k and trial_key({**cfg, "init": None}) == k
    # so is the backend (sb3 keeps the keys of the sweeps before it was a setting)
    assert trial_key({**cfg, "backend": "jax"}) != k and trial_key({**cfg, "backend": "sb3"}) == k
    # a budget per algorithm: each trial takes its algorithm's
    from baselines.sweep import trial_timesteps

    space = param_space({**spec, "timesteps": {"ppo": 3000, "sac": 700}, "backend": "jax"}, "/tmp/x")
    assert space["timesteps"] == {"ppo": 3000, "sac": 700} and space["backend"] == "jax"
    assert trial_timesteps({**cfg, "timesteps": space["timesteps"]}) == 700


def test_per_env_arguments_and_a_recipe_folder(tmp_path, monkeypatch):
    """``env_kwargs_per_env`` reaches its env's trials only (their keys, their arguments);
    ``hyperparams`` is a folder of <algo>.yml files whose contents are part of the trial key."""
    ray = pytest.importorskip("ray")  # noqa: F841
    import shutil

    from baselines.sweep import _config_file, env_kwargs_of, load_spec, param_space, trial_key

    recipes = tmp_path / "recipes"
    shutil.copytree(os.path.join(ROOT, "baselines", "hyperparams"), recipes)
    text = ("env: [ftgym/SlidingMass-v0, ftgym/TwoLinkLine-v0]\nalgo: [ppo, sac]\nseeds: [0]\n"
            "env_kwargs: {task_distribution: chapter, observe_params: true}\n"
            "env_kwargs_per_env: {ftgym/TwoLinkLine-v0: {observe_line: true}}\n"
            f"hyperparams: {recipes}\n")
    spec = load_spec(write(tmp_path, text))
    assert env_kwargs_of(spec, "ftgym/TwoLinkLine-v0") == {"task_distribution": "chapter", "observe_params": True,
                                                            "observe_line": True}
    assert env_kwargs_of(spec, "ftgym/SlidingMass-v0") == {"task_distribution": "chapter", "observe_params": True}
    space = param_space(spec, str(tmp_path / "o"))
    assert space["env_kwargs_per_env"] == spec["env_kwargs_per_env"] and space["hyperparams"] == str(recipes)
    assert _config_file(spec, "sac") == str(recipes / "sac.yml")
    cfg = {"env": "ftgym/TwoLinkLine-v0", "algo": "ppo", "seed": 0, "timesteps": None, "time_budget": None,
           "env_kwargs": {"task_distribution": "chapter", "observe_params": True}, "train_env_kwargs": {}, "hp": {}}
    plain = trial_key(cfg)
    per_env = trial_key({**cfg, "env_kwargs_per_env": spec["env_kwargs_per_env"]})
    assert per_env != plain  # the arm's trials carry observe_line
    # the mass's trials are those of a sweep without it
    mass = {**cfg, "env": "ftgym/SlidingMass-v0"}
    assert trial_key({**mass, "env_kwargs_per_env": spec["env_kwargs_per_env"]}) == trial_key(mass)
    with_recipes = trial_key({**cfg, "hyperparams": str(recipes)})
    assert with_recipes != plain
    (recipes / "ppo.yml").write_text((recipes / "ppo.yml").read_text() + "\n# a changed recipe\n")
    assert trial_key({**cfg, "hyperparams": str(recipes)}) != with_recipes
    # the leaderboard's cells are the envs' own
    from benchmarks.leaderboard import cells

    kws = {e: kw for e, kw, _ in cells(spec)}
    assert kws["ftgym/TwoLinkLine-v0"].get("observe_line") is True and "observe_line" not in kws["ftgym/SlidingMass-v0"]


def test_a_sweeps_init_is_an_absolute_agent_folder(tmp_path, monkeypatch):
    from baselines.sweep import load_spec

    monkeypatch.chdir(ROOT)
    spec = load_spec(write(tmp_path, "env: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\n"
                                     "init: baselines/trained/ftgym__SlidingMass-v0\n"))
    assert spec["init"] == os.path.join(ROOT, "baselines", "trained", "ftgym__SlidingMass-v0")


@pytest.mark.slow
def test_two_trial_sweep_runs_on_a_local_ray_and_restores(tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "baselines.sweep", os.path.join(ROOT, "sweeps", "smoke.yaml"), "--out", str(out),
           "--timesteps", "2048", "--cpus", "2", "--quiet"]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary) == 2 and {e["settings"]["seed"] for e in summary} == {0, 1}
    for e in summary:
        assert e["status"] == "done" and e["settings"]["timesteps"] == 2048
        assert 0.0 <= e["success_rate"] <= 1.0 and e["training_steps"] >= 2048
        rep = json.loads((out / "runs" / os.path.basename(e["run"]) / "report.json").read_text())
        assert rep["training_steps"] == e["training_steps"] and rep["seed"] == e["settings"]["seed"]
        assert (out / "runs" / os.path.basename(e["run"]) / "agent.json").exists()
    # the same command again: the experiment is restored, nothing is trained twice
    before = {e["run"]: os.path.getmtime(os.path.join(e["run"], "report.json")) for e in summary}
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    assert "restoring the interrupted sweep" in p.stderr
    again = json.loads((out / "summary.json").read_text())
    assert [e["run"] for e in again] == [e["run"] for e in summary]
    assert {r: os.path.getmtime(os.path.join(r, "report.json")) for r in before} == before


@pytest.mark.slow
def test_an_interrupted_trial_resumes_from_its_checkpoint(tmp_path):
    """A trial that runs again (Ray restarts errored or unfinished trials) goes on from the
    training run's newest checkpoint in its folder."""
    from baselines.sweep import run_trial, trial_key

    cfg = {"out": str(tmp_path), "env": "ftgym/SlidingMass-v0", "algo": "ppo", "seed": 0, "timesteps": 4096,
           "time_budget": None, "env_kwargs": {}, "train_env_kwargs": {}, "hp": {"n_steps": 64, "curriculum": [1]},
           "evaluation": {"eval_freq": 100000, "eval_episodes": 1, "random_instances": 0, "validation": 1,
                          "checkpoint_freq": 2048}}
    run = tmp_path / "runs" / trial_key(cfg)
    from baselines.training import Args, main

    main(Args(env=cfg["env"], timesteps=2048, out=str(run), hp=dict(cfg["hp"]), eval_freq=100000, eval_episodes=1,
              checkpoint_freq=2048, progress=False, tensorboard=False))
    os.remove(run / "report.json")  # as if the trial had died after its checkpoint at 2048 steps
    m = run_trial(cfg)
    rep = json.loads((run / "report.json").read_text())
    assert rep["training_steps"] == 4096 and m["training_steps"] == 4096
    held = json.loads((run / "validation.json").read_text())
    assert held["episodes"][0]["instance"] == "default" and m["instances"] == "default"


def test_cached_optima_must_belong_to_the_instance_drawn():
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make("ftgym/SlidingMass-v0", task_distribution="workspace")
    env.reset(seed=10_000)
    params, t_opt = env.unwrapped.param_observation(), env.unwrapped.optimal().t_f
    ep = run_episode(env, OraclePolicy(env), seed=10_000, t_opt=t_opt, params=params)
    assert ep["t_opt"] == t_opt and ep["is_success"]
    with pytest.raises(ValueError, match="drew another instance"):
        run_episode(env, OraclePolicy(env), seed=10_001, t_opt=t_opt, params=params)
    with pytest.raises(ValueError, match="t_opt=inf"):
        run_episode(env, OraclePolicy(env), seed=10_000, t_opt=float("inf"))
