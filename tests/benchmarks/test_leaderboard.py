"""benchmarks/leaderboard.py's statistics on runs made up here, checked against direct
computations (no training): the IQM, mean and success of a cell, their intervals, the
performance profile and the probability of improvement."""

import json
import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TEST0 = 2_000_000  # the test split's first seed (baselines.protocol)
pytest.importorskip("rliable")


def _episodes(ratios, success, t_opt=2.0, max_time=10.0):
    return [{"seed": TEST0 + i, "instance": "random", "time": r * t_opt if ok else max_time, "t_opt": t_opt,
             "dt": 0.01, "max_time": max_time, "ratio": r if ok else None, "is_success": bool(ok)}
            for i, (r, ok) in enumerate(zip(ratios, success))]


@pytest.fixture
def board(tmp_path):
    from baselines.evaluate import summarize
    from baselines.sweep import trial_key, write_optima

    spec = {"env": ["ftgym/SlidingMass-v0"], "algo": ["ppo", "sac"], "seeds": [0, 1, 2, 3, 4],
            "env_kwargs": {"task_distribution": {"grid": ["chapter"]}, "observe_params": True},
            "evaluation": {"validation": 8}, "time_budget": 10}
    kw = {"task_distribution": "chapter", "observe_params": True}
    rng = np.random.default_rng(0)
    write_optima(str(tmp_path), "ftgym/SlidingMass-v0", kw, "test", {TEST0 + i: 2.0 for i in range(8)},
                 {TEST0 + i: [0.1 * i] for i in range(8)}, {"oracle": _episodes([1.0] * 8, [True] * 8)})
    truth, summary = {}, []
    for algo, base in (("ppo", 1.02), ("sac", 1.30)):
        for seed in range(5):
            ratios = base + 0.02 * seed + rng.uniform(0, 0.05, 8)
            success = [True] * 8 if algo == "ppo" else [i != seed for i in range(8)]  # sac misses one each
            cfg = {"env": "ftgym/SlidingMass-v0", "algo": algo, "seed": seed, "timesteps": None, "time_budget": 10,
                   "env_kwargs": kw, "train_env_kwargs": {}, "hp": {}}
            run = tmp_path / "runs" / trial_key(cfg)
            run.mkdir(parents=True)
            eps = _episodes(ratios, success)
            for split in ("validation", "test"):  # the same made-up scores on both: the stats read test.json
                (run / f"{split}.json").write_text(json.dumps({"split": split, "episodes": eps,
                                                               "summary": summarize(eps)}))
            summary.append({"settings": cfg, "status": "done", "run": str(run), "training_steps": 1000,
                            "wall_time_s": 10.0})
            truth[(algo, seed)] = np.where(success, ratios, 5.0)  # failures at max_time / t_opt
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    return tmp_path, spec, truth


def test_cell_statistics_match_direct_computation(board):
    from scipy import stats as sps

    from benchmarks import leaderboard

    out, spec, truth = board
    st = leaderboard.statistics(str(out), spec)
    rows = {r["algo"]: r for r in st["rows"]}
    for algo in ("ppo", "sac"):
        R = np.stack([truth[(algo, s)] for s in range(5)])
        r = rows[algo]
        assert r["seeds"] == 5 and r["episodes"] == 40
        assert r["mean"][0] == pytest.approx(R.mean(), rel=1e-12)
        assert r["iqm"][0] == pytest.approx(sps.trim_mean(R.ravel(), 0.25), rel=1e-12)
        for k in ("mean", "iqm", "success"):
            lo, hi = r[k][1], r[k][2]
            assert lo <= r[k][0] <= hi
    assert rows["ppo"]["success"][:3] == (1.0, 1.0, 1.0)
    assert rows["sac"]["success"][0] == pytest.approx(1 - 5 / 40)  # one miss per seed (seeds 0-4 < 8)
    assert rows["ppo"]["target_met"] and not rows["sac"]["target_met"]  # mean 1.085 vs 1.37 (and 88 % success)
    # ppo is faster on every seed: P(PPO < SAC) = 1
    assert st["probability_of_improvement"]["ppo,sac"][0] == pytest.approx(1.0)
    # the profile of time / t_opt <= x: none at x = 1, all of PPO by 1.25, SAC's failures never
    prof = st["profiles"]["ppo"]
    x = np.array(prof["x"])
    assert prof["fraction"][0] == 0.0 and prof["fraction"][int(np.searchsorted(x, 1.25))] == 1.0
    assert max(st["profiles"]["sac"]["fraction"]) == pytest.approx(35 / 40)
    assert st["oracle"][0]["mean"] == pytest.approx(1.0)


def test_results_files_and_figures(board, tmp_path):
    from benchmarks import leaderboard

    out, spec, _ = board
    st = leaderboard.statistics(str(out), spec)
    st["time_budget"] = 10
    res = tmp_path / "results"
    leaderboard.write_results(st, spec, "made up", 60.0, str(res))
    md = (res / "leaderboard.md").read_text()
    assert "| SlidingMass-v0 | chapter | PPO | 5 |" in md and "oracle (closed loop)" in md
    assert json.loads((res / "leaderboard.json").read_text())["command"] == "made up"
    for name in ("leaderboard_profiles.png", "leaderboard_cells.png"):
        assert (res / name).stat().st_size > 10_000
    assert "10 s of training on stable-baselines3" in md
    # budgets in env steps per algorithm, on the JAX backend: the header says so
    st["time_budget"] = None
    leaderboard.write_results(st, {**spec, "backend": "jax", "timesteps": {"ppo": 5_000_000, "sac": 10**6}}, "x",
                              60.0, str(res))
    md = (res / "leaderboard.md").read_text()
    assert "PPO 5,000,000, SAC 1,000,000 env steps on the JAX backend" in md


def test_ship_copies_each_cells_chosen_run_in_the_safe_format(board, tmp_path):
    """``--stage ship``: per cell the seed best on its own model-selection instances (the
    report, of the validation split), loadable by TrainedPolicy, with its test episodes as its
    evaluation."""
    from benchmarks import leaderboard
    from baselines.training import Args, main

    out, spec, _ = board
    summary = json.loads((out / "summary.json").read_text())
    # two real (tiny) runs stand in for the PPO cell's seeds 0 and 1; seed 1 selects better
    for e in summary:
        if e["settings"]["algo"] == "ppo" and e["settings"]["seed"] in (0, 1):
            held = {n: (tmp_path / e["run"] / n).read_text() for n in ("validation.json", "test.json")}  # --force clears them
            main(Args(env="ftgym/SlidingMass-v0", timesteps=256, out=e["run"], hp={"n_steps": 16, "curriculum": [1]},
                      env_kwargs=dict(e["settings"]["env_kwargs"]), eval_freq=10_000, eval_episodes=1,
                      random_instances=1, checkpoint_freq=10_000, progress=False, tensorboard=False, force=True))
            rep = json.loads((tmp_path / e["run"] / "report.json").read_text())
            rep["summary"]["random"] = {"success_rate": 0.5 if e["settings"]["seed"] == 1 else 0.2,
                                        "mean_ratio": 1.3, "episodes": 1, "worst_ratio": 1.3}
            (tmp_path / e["run"] / "report.json").write_text(json.dumps(rep))
            for n, text in held.items():  # its validation and test episodes, as the sweep and the score stage's
                (tmp_path / e["run"] / n).write_text(text)
            # the sweep's overrides (a list value has spaces: one shell word all the same)
            e["settings"]["hp"] = {"gamma": 0.99, "curriculum": [3, 1]} if e["settings"]["seed"] == 1 else {}
        elif e["settings"]["algo"] == "ppo":
            e["status"] = "error"
    (out / "summary.json").write_text(json.dumps(summary))
    spec = {**spec, "evaluation": {"validation": 8, "eval_freq": 1, "eval_episodes": 1, "random_instances": 1,
                                   "checkpoint_freq": 1}}
    shipped = leaderboard.ship(str(out), spec, trained_dir=str(tmp_path / "trained"))
    assert [os.path.basename(p) for p in shipped] == ["ftgym__SlidingMass-v0__chapter"]  # sac has no report
    dest = tmp_path / "trained" / "ftgym__SlidingMass-v0__chapter"
    sh = (dest / "train.sh").read_text()
    assert "--seed 1 " in sh and "--hp gamma=0.99 " in sh  # the command that made it, overrides included
    import shlex

    from baselines.training import parse_args

    cmd = shlex.split(sh.split("set -euo pipefail\n", 1)[1].replace("\\\n", " "))
    assert cmd[:2] == [".venv/bin/python", "train.py"]
    again = parse_args(cmd[2:])  # the command parses back to the run's settings
    assert again.hp == {"gamma": 0.99, "curriculum": [3, 1]} and again.seed == 1
    assert again.env_kwargs == summary_settings_env_kwargs(summary)
    from baselines.policies import TrainedPolicy

    TrainedPolicy.load(str(dest))
    assert json.loads((dest / "evaluation.json").read_text())["summary"]["random"]["episodes"] == 8
    assert not list(dest.rglob("*.pkl")) and not list(dest.rglob("*.zip"))
    ev = json.loads((dest / "evaluation.json").read_text())
    assert ev["split"] == "test" and ev["validation"]["episodes"] == 8
    # a shipped agent better on the test instances alone is replaced: shipping never reads them
    ev["summary"]["random"].update(success_rate=1.0, mean_ratio=1.01)
    (dest / "evaluation.json").write_text(json.dumps(ev))
    assert leaderboard.ship(str(out), spec, trained_dir=str(tmp_path / "trained")) == [str(dest)]
    # one better on the validation instances (as if from a longer sweep) is kept
    ev = json.loads((dest / "evaluation.json").read_text())
    ev["validation"].update(success_rate=1.0, mean_ratio=1.01)
    (dest / "evaluation.json").write_text(json.dumps(ev))
    assert leaderboard.ship(str(out), spec, trained_dir=str(tmp_path / "trained")) == []
    assert json.loads((dest / "evaluation.json").read_text())["validation"]["mean_ratio"] == 1.01


def test_an_interrupted_sweep_is_summarized_from_its_run_folders(board):
    """No summary.json (the sweep was stopped): the statistics read the finished runs."""
    from benchmarks import leaderboard

    out, spec, truth = board
    summary = json.loads((out / "summary.json").read_text())
    for e in summary:
        run = out / "runs" / os.path.basename(e["run"])
        (run / "args.json").write_text(json.dumps(e["settings"]))
        if e["settings"]["algo"] == "ppo":
            (run / "report.json").write_text(json.dumps({"summary": {"random": {"success_rate": 1.0, "mean_ratio": 1.1}},
                                                         "training_steps": 1000, "wall_time_s": 10.0}))
    os.remove(out / "summary.json")
    st = leaderboard.statistics(str(out), spec)
    rows = {r["algo"]: r for r in st["rows"]}
    assert rows["ppo"]["seeds"] == 5 and rows["sac"]["seeds"] == 0  # sac's runs never finished
    R = np.stack([truth[("ppo", s)] for s in range(5)])
    assert rows["ppo"]["mean"][0] == pytest.approx(R.mean(), rel=1e-12)
    assert {e["status"] for e in json.loads((out / "summary.json").read_text())} == {"done", "unfinished"}


def test_changed_instances_are_solved_again_and_their_runs_rescored(tmp_path):
    """After an env's task preset changes, the oracle stage re-solves only the held-out
    instances the env no longer draws, and the score stage plays every run on the test instances and
    replays it on the validation instances that changed."""
    from benchmarks import leaderboard
    from baselines.sweep import optima_path
    from baselines.training import Args, main

    env_id, kw = "ftgym/SlidingMass-v0", {"task_distribution": "chapter", "observe_params": True}
    out = str(tmp_path)
    for split in ("validation", "test"):
        assert leaderboard._oracle_cell((env_id, kw, 3, out, split))[3].endswith(" s")
    path = optima_path(out, env_id, kw, "test")
    d = json.loads(open(path).read())
    assert leaderboard._oracle_cell((env_id, kw, 3, out, "test"))[3] == "kept"
    k = str(TEST0 + 1)
    true_t = d["t_opt"][k]
    d["params"][k][0] += 0.5  # as if solved on another draw
    d["t_opt"][k] = 99.0
    d["oracle"][0]["time"] = 1234.5  # a marker: an unchanged instance's episode is kept, not replayed
    open(path, "w").write(json.dumps(d))
    assert leaderboard._oracle_cell((env_id, kw, 3, out, "test"))[3].startswith("1 of 3 instances changed")
    d2 = json.loads(open(path).read())
    assert d2["t_opt"][k] == pytest.approx(true_t) and d2["oracle"][0]["time"] == 1234.5

    run = tmp_path / "runs" / "a_run"
    main(Args(env=env_id, timesteps=256, out=str(run), hp={"n_steps": 16, "curriculum": [1]}, env_kwargs=dict(kw),
              eval_freq=10_000, eval_episodes=1, random_instances=1, checkpoint_freq=10_000, progress=False,
              tensorboard=False))
    eps = [e | {"seed": e["seed"] - TEST0 + 1_000_000} for e in _episodes([1.1, 1.2, 1.3], [True] * 3, t_opt=2.0)]
    (run / "validation.json").write_text(json.dumps({"env": env_id, "env_kwargs": kw, "episodes": eps}))
    spec = {"evaluation": {"validation": 3}}
    leaderboard.stage_score(spec, out)  # validation scored against other optima: again; test: scored
    val = json.loads((run / "validation.json").read_text())
    vopt = json.loads(open(optima_path(out, env_id, kw, "validation")).read())["t_opt"]
    assert [e["t_opt"] for e in val["episodes"]] == pytest.approx([vopt[str(1_000_000 + i)] for i in range(3)])
    test = json.loads((run / "test.json").read_text())
    assert test["split"] == "test" and [e["seed"] for e in test["episodes"]] == [TEST0 + i for i in range(3)]
    assert [e["t_opt"] for e in test["episodes"]] == pytest.approx([d2["t_opt"][str(TEST0 + i)] for i in range(3)])
    mtimes = [os.path.getmtime(run / n) for n in ("validation.json", "test.json")]
    leaderboard.stage_score(spec, out)  # current now: kept
    assert [os.path.getmtime(run / n) for n in ("validation.json", "test.json")] == mtimes


def summary_settings_env_kwargs(summary):
    return next(e["settings"]["env_kwargs"] for e in summary if e["settings"]["algo"] == "ppo"
                and e["settings"]["seed"] == 1)


def test_ship_specialists_ships_an_off_policy_run_with_its_command_and_evaluation(tmp_path, monkeypatch):
    """``benchmarks/ship_specialists.py``: a finished SAC run on the default instance becomes
    ``<env>__sac`` (loadable by ``load_trained(env, algo="sac")`` without unpickling), with a
    ``train.sh`` that names the algorithm and the sweep's budget and an evaluation written by
    ``python -m baselines.evaluate --env ENV --algo sac``; a worse run does not replace it."""
    from benchmarks import ship_specialists

    import baselines.policies as policies
    from baselines.training import Args, main

    monkeypatch.setattr(policies, "TRAINED_DIR", str(tmp_path / "trained"))
    spec = tmp_path / "spec.yaml"
    spec.write_text("name: tiny\nenv: ftgym/SlidingMass-v0\nalgo: sac\nseeds: [0]\ntimesteps: 400\ntime_budget: 60\n"
                    "env_kwargs: {}\nevaluation: {eval_freq: 100000, eval_episodes: 1, random_instances: 0, validation: 0, "
                    "checkpoint_freq: 100000}\n")
    run = tmp_path / "out" / "runs" / "SlidingMass-v0__sac__s0__x"
    main(Args(env="ftgym/SlidingMass-v0", algo="sac", timesteps=400, time_budget=60, out=str(run),
              hp={"learning_starts": 100, "curriculum": [1]}, eval_freq=100_000, eval_episodes=1, random_instances=0,
              checkpoint_freq=100_000, progress=False, tensorboard=False))
    ship_specialists.main(["--out", str(tmp_path / "out"), "--spec", str(spec)])
    dest = tmp_path / "trained" / "ftgym__SlidingMass-v0__sac"
    sh = (dest / "train.sh").read_text()
    # the run's own settings (args.json), quoted for the shell
    assert "--algo sac" in sh and "--timesteps 400 --time-budget 60 --hp learning_starts=100 'curriculum=[1]'" in sh
    ev = json.loads((dest / "evaluation.json").read_text())
    assert ev["command"].endswith("--algo sac") and ev["summary"]["default"]["episodes"] == 5
    assert type(policies.load_trained("ftgym/SlidingMass-v0", algo="sac").model).__name__ == "SACPolicy"
    assert not list(dest.rglob("*.pkl")) and not list(dest.rglob("*.zip"))
    # a run worse on its instance than the shipped agent leaves it in place
    ev["summary"]["default"].update(success_rate=1.0, mean_ratio=1.0)
    (dest / "evaluation.json").write_text(json.dumps(ev))
    ship_specialists.main(["--out", str(tmp_path / "out"), "--spec", str(spec)])
    assert json.loads((dest / "evaluation.json").read_text())["summary"]["default"]["mean_ratio"] == 1.0


def test_ship_specialists_writes_a_fine_tunings_recipe_in_two_steps(tmp_path, monkeypatch):
    """A run started from an agent (``--init``, a sweep's ``init:``) that replaces that very
    agent gets a train.sh that first retrains the agent it started from (its own train.sh into
    runs/<name>__init) and then fine-tunes from that run's chosen model."""
    import shutil

    from benchmarks import ship_specialists

    import baselines.policies as policies
    from baselines.training import Args, main

    monkeypatch.setattr(policies, "TRAINED_DIR", str(tmp_path / "trained"))
    start = tmp_path / "trained" / "ftgym__SlidingMass-v0"
    shutil.copytree(os.path.join(ROOT, "baselines", "trained", "ftgym__SlidingMass-v0"), start)
    (start / "evaluation.json").unlink()  # nothing to beat: it ships
    spec = tmp_path / "spec.yaml"
    spec.write_text(f"name: ft\nenv: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\ntimesteps: 256\ninit: {start}\n"
                    "env_kwargs: {}\nevaluation: {eval_freq: 100000, eval_episodes: 1, random_instances: 0, validation: 0, "
                    "checkpoint_freq: 100000}\n")
    run = tmp_path / "out" / "runs" / "SlidingMass-v0__ppo__s0__x"
    main(Args(env="ftgym/SlidingMass-v0", timesteps=256, out=str(run), init=str(start),
              hp={"n_steps": 16, "curriculum": [1], "learning_rate": 0.0}, eval_freq=100_000, eval_episodes=1,
              random_instances=0, checkpoint_freq=100_000, progress=False, tensorboard=False))
    ship_specialists.main(["--out", str(tmp_path / "out"), "--spec", str(spec)])
    sh = (start / "train.sh").read_text()
    first = sh.index("--out runs/ftgym__SlidingMass-v0__init")
    second = sh.index("--init runs/ftgym__SlidingMass-v0__init/best")  # the starting run's best model
    assert sh.startswith("#!/usr/bin/env bash\nset -euo pipefail\n") and first < second
    assert str(start) not in sh.split("# 2. The fine-tuning:")[1]


def test_the_header_cites_every_command_of_the_runs_history(board, tmp_path, monkeypatch):
    """``history.json`` (appended by the leaderboard's stages and by
    ``leaderboard_rerun_slow.py``) becomes the header's list of commands and the json's
    ``retrained`` runs: nothing of it is written by hand."""
    from benchmarks import _common
    from benchmarks import leaderboard

    out, spec, _ = board
    monkeypatch.setattr(sys, "argv", [os.path.join(ROOT, "benchmarks", "leaderboard.py"), "--time-budget", "10"])
    _common.log_command(str(out), "all", 600.0)
    monkeypatch.setattr(sys, "argv", [os.path.join(ROOT, "benchmarks", "leaderboard_rerun_slow.py")])
    _common.log_command(str(out), "rerun_slow", 120.0, fraction=0.75, runs_total=10,
                        retrained=[{"run": "b", "steps_per_s": 1.0, "cell_median": 2.0},
                                   {"run": "a", "steps_per_s": 1.0, "cell_median": 2.0}])
    hist = _common.read_history(str(out))
    assert [h["stage"] for h in hist] == ["all", "rerun_slow"]
    assert hist[0]["command"] == ".venv/bin/python -m benchmarks leaderboard --time-budget 10"
    st = leaderboard.statistics(str(out), spec)
    st["time_budget"] = 10
    res = tmp_path / "results"
    leaderboard.write_results(st, spec, "the stats", 720.0, str(res), history=hist)
    head = (res / "leaderboard.md").read_text().splitlines()[2]
    assert head.startswith("Commands: `.venv/bin/python -m benchmarks leaderboard --time-budget 10` (10 min), "
                           "then `.venv/bin/python -m benchmarks leaderboard_rerun_slow` (2 min; 2 of the 10 runs")
    assert head.endswith("then `the stats`.  ")
    js = json.loads((res / "leaderboard.json").read_text())
    assert js["retrained"] == ["a", "b"] and js["commands"][-1] == "the stats" and len(js["commands"]) == 3
    assert _common.read_history(str(tmp_path / "nowhere")) == []


def test_the_statistics_repeat_exactly(board):
    """The bootstrap is seeded, numpy's global generator included (rliable's stratified
    bootstrap draws from it whatever random_state says), and that generator is left as found."""
    from benchmarks import leaderboard

    out, spec, _ = board
    np.random.seed(123)
    a = leaderboard.statistics(str(out), spec)
    after = np.random.random()
    np.random.seed(7)
    b = leaderboard.statistics(str(out), spec)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    np.random.seed(123)
    assert np.random.random() == after  # the caller's stream is untouched


def test_a_path_control_run_ships_under_its_own_variant():
    """The arm's path-control generalists have another action space: they ship next to the
    torque agents of the same preset, never over them."""
    from benchmarks import leaderboard

    assert leaderboard.ship_variant("chapter", {"env_kwargs": {"task_distribution": "chapter"}}) == "chapter"
    assert leaderboard.ship_variant("workspace", {"env_kwargs": {"control": "path"}}) == "workspace_path"
    assert leaderboard.ship_variant("workspace", {"env_kwargs": {"control": "torque"}}) == "workspace"


def test_ship_ranks_meeting_the_target_first():
    """99 of 100 at 1.07 meets the chapter target (>= 0.95, <= 1.10) and 100 at 1.15 does not:
    shipping prefers the first (it ranked by success alone and kept the second)."""
    from benchmarks import leaderboard

    from baselines.evaluate import meets_target

    near = {"success_rate": 0.99, "mean_ratio": 1.07}
    slow = {"success_rate": 1.00, "mean_ratio": 1.15}
    assert leaderboard._rank("chapter", near) > leaderboard._rank("chapter", slow)
    # where both meet it (the workspace target allows 1.15), the success rate decides
    assert leaderboard._rank("workspace", slow) > leaderboard._rank("workspace", near)
    # where neither meets it but both meet its success rate, the time decides (99 at 1.116
    # before 100 at 1.177 on the chapter preset); where neither meets that, the success rate
    assert leaderboard._rank("chapter", {"success_rate": 0.99, "mean_ratio": 1.116}) > \
        leaderboard._rank("chapter", {"success_rate": 1.0, "mean_ratio": 1.177})
    assert leaderboard._rank("chapter", {"success_rate": 0.94, "mean_ratio": 1.05}) < \
        leaderboard._rank("chapter", {"success_rate": 0.95, "mean_ratio": 1.5})
    far = {"success_rate": 0.5, "mean_ratio": 1.0}
    assert leaderboard._rank("chapter", {"success_rate": 0.6, "mean_ratio": 2.0}) > leaderboard._rank("chapter", far)
    assert not meets_target({"mu": (0, 1)}, near) and not meets_target("chapter", {"success_rate": 1.0,
                                                                                    "mean_ratio": None})


def test_the_statistics_are_recomputed_from_the_committed_scores_alone(board, tmp_path_factory):
    """``--stage stats`` writes every episode's score (``leaderboard_scores.json``); from that
    file alone, the runs gone, ``--stage stats --scores FILE`` gives the same numbers."""
    import shutil

    from benchmarks import leaderboard

    out, spec, _ = board
    results = tmp_path_factory.mktemp("results")
    spec_path = tmp_path_factory.mktemp("spec") / "lb.yaml"
    import yaml

    spec_path.write_text(yaml.safe_dump({"name": "lb", "env": spec["env"], "algo": spec["algo"],
                                         "seeds": spec["seeds"], "env_kwargs": spec["env_kwargs"],
                                         "evaluation": spec["evaluation"], "time_budget": spec["time_budget"]}))
    leaderboard.main(["--out", str(out), "--spec", str(spec_path), "--stage", "stats", "--results", str(results)])
    first = json.loads((results / "leaderboard.json").read_text())
    scores = json.loads((results / "leaderboard_scores.json").read_text())
    assert scores["split"] == "test" and len(scores["cells"]) == 2 and len(scores["cells"]["ftgym/SlidingMass-v0|chapter|ppo"]) == 5
    shutil.rmtree(out / "runs")
    again = tmp_path_factory.mktemp("again")
    leaderboard.main(["--out", str(out), "--spec", str(spec_path), "--stage", "stats", "--results", str(again),
                      "--scores", str(results / "leaderboard_scores.json")])
    second = json.loads((again / "leaderboard.json").read_text())
    for key in ("rows", "oracle", "overall", "probability_of_improvement", "profiles"):
        assert second[key] == first[key], key


def test_an_unfinished_sweep_leaves_the_statistics_alone(board, tmp_path_factory, monkeypatch):
    """``--stage all`` after an interrupted sweep (runs without a report) scores what finished
    but writes no leaderboard: a partial one must not replace the committed files."""
    from benchmarks import leaderboard
    import yaml

    import baselines.sweep as sweep

    out, spec, _ = board
    results = tmp_path_factory.mktemp("results")
    (results / "leaderboard.md").write_text("the committed leaderboard\n")
    spec_path = tmp_path_factory.mktemp("spec") / "lb.yaml"
    spec_path.write_text(yaml.safe_dump({"name": "lb", "env": spec["env"], "algo": spec["algo"],
                                         "seeds": spec["seeds"], "env_kwargs": spec["env_kwargs"],
                                         "evaluation": spec["evaluation"], "time_budget": spec["time_budget"]}))
    entries = json.loads((out / "summary.json").read_text())  # the made-up runs have no report.json
    monkeypatch.setattr(sweep, "run_sweep", lambda *a, **k: entries)
    monkeypatch.setattr(leaderboard, "stage_oracle", lambda *a, **k: None)
    monkeypatch.setattr(leaderboard, "stage_score", lambda *a, **k: None)
    code = leaderboard.main(["--out", str(out), "--spec", str(spec_path), "--results", str(results)])
    assert code == 3
    assert (results / "leaderboard.md").read_text() == "the committed leaderboard\n"
    assert not (results / "leaderboard_scores.json").exists()
    # with every run finished, the same command writes the leaderboard
    for e in entries:
        (out / "runs" / os.path.basename(e["run"]) / "report.json").write_text("{}")
    assert leaderboard.main(["--out", str(out), "--spec", str(spec_path), "--results", str(results)]) in (0, None)
    assert (results / "leaderboard_scores.json").exists() and "committed" not in (results / "leaderboard.md").read_text()


def test_a_partial_board_says_so_and_skips_trials_not_started(board, tmp_path):
    """The statistics of a sweep still running: its unstarted trials (Tune's entries without
    settings) skipped, the header saying how many of the runs are in, the recompute command
    naming the results folder it was written to."""
    from benchmarks import leaderboard

    out, spec, _ = board
    summary = json.loads((out / "summary.json").read_text())
    kept = [e for e in summary if not (e["settings"]["algo"] == "sac" and e["settings"]["seed"] >= 3)]
    blank = {"env": None, "algo": None, "seed": None, "env_kwargs": None}
    (out / "summary.json").write_text(json.dumps(kept + [{"settings": blank, "status": "done", "run": None}] * 2))
    st = leaderboard.statistics(str(out), spec)
    assert {r["algo"]: r["seeds"] for r in st["rows"]} == {"ppo": 5, "sac": 3}
    res = tmp_path / "partial"
    leaderboard.write_results(st, spec, "made up", 60.0, str(res))
    md = (res / "leaderboard.md").read_text()
    assert "**Partial: 8 of the sweep's 10 runs are finished and scored**" in md
    assert f"--results {os.path.relpath(res, ROOT)}`" in md
    full = leaderboard.statistics(str(out), spec)  # (the same runs) and a complete board: no such line
    full["rows"] = [{**r, "seeds": 5} for r in full["rows"]]
    leaderboard.write_results(full, spec, "made up", 60.0, str(res))
    assert "Partial" not in (res / "leaderboard.md").read_text()
