"""Inputs a hostile or careless user hands us: files that would freeze, exhaust or run code
in a loader, folders whose finished work a new run would overwrite, and arguments that
would be accepted silently.  Each is refused with a clear error, or handled, and the work
already on disk stays byte-identical."""

import hashlib
import json
import os
import pickle
import re
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHIPPED = os.path.join(ROOT, "baselines", "trained", "ftgym__SlidingMass-v0")


def tree_digest(folder) -> dict:
    """{relative path: sha256} of every file under ``folder`` (links as their target's name)."""
    out = {}
    for root, _, files in os.walk(folder):
        for n in files:
            p = os.path.join(root, n)
            rel = os.path.relpath(p, folder)
            if rel == ".lock":  # a run's lock file: made on first use, never holds work
                continue
            out[rel] = ("link:" + os.readlink(p)) if os.path.islink(p) else hashlib.sha256(
                open(p, "rb").read()).hexdigest()
    return out


# ------------------------------------------------------------------ agent folders
def _agent(tmp_path, name="agent"):
    dest = tmp_path / name
    shutil.copytree(SHIPPED, dest)
    return dest


def _edit_meta(folder, fn):
    meta = json.loads((folder / "agent.json").read_text())
    fn(meta)
    (folder / "agent.json").write_text(json.dumps(meta))


def _hostile_agents(tmp_path):
    """(name, folder, expected message) of agent folders that must be refused."""
    pytest.importorskip("safetensors")
    cases = []

    def add(name, mutate, match):
        f = _agent(tmp_path, name)
        mutate(f)
        cases.append((name, f, match))

    add("wide net", lambda f: _edit_meta(f, lambda m: m["policy"].update(net_arch={"pi": [30000, 30000],
                                                                                     "vf": [30000, 30000]})),
        "an integer in \\[1, 16384\\]")
    add("deep net", lambda f: _edit_meta(f, lambda m: m["policy"].update(net_arch=[3000] * 8)),
        "describes a network of at least .* parameters; policy.safetensors holds")
    add("levels", lambda f: _edit_meta(f, lambda m: m["spec"].update(action_levels=10**9)),
        "spec.action_levels = 1000000000")
    add("repeat", lambda f: _edit_meta(f, lambda m: m["spec"].update(action_repeat=-3)), "spec.action_repeat")
    add("gain", lambda f: _edit_meta(f, lambda m: m["spec"].update(action_gain=float("nan"))), "spec.action_gain")
    add("clip", lambda f: _edit_meta(f, lambda m: m["normalization"].update(clip_obs=-1.0)), "clip_obs")
    add("var", lambda f: _edit_meta(f, lambda m: m["normalization"]["obs_rms"].update(var=[-1.0] * 4)),
        "negative variance")
    add("mean shape", lambda f: _edit_meta(f, lambda m: m["normalization"]["obs_rms"].update(mean=[0.0] * 40)),
        "obs_rms.mean")
    add("box", lambda f: _edit_meta(f, lambda m: m["policy"]["observation_space"].update(shape=[10**6])),
        "Box shape")
    add("unknown arg", lambda f: _edit_meta(f, lambda m: m["policy"].update(features_extractor_class="x")),
        "unknown policy arguments")
    add("activation", lambda f: _edit_meta(f, lambda m: m["policy"].update(activation_fn="os.system")),
        "activation")

    def zero(f):
        os.remove(f / "agent.json")
        os.symlink("/dev/zero", f / "agent.json")

    add("meta -> /dev/zero", zero, "symbolic link outside")

    def fifo(f):
        os.remove(f / "agent.json")
        os.mkfifo(f / "agent.json")

    add("meta FIFO", fifo, "a FIFO, not a regular file")

    def big(f):
        (f / "agent.json").write_text(" " * (2**20 + 10) + "{}")

    add("meta oversized", big, "more than the 1048576")

    def deep(f):
        (f / "agent.json").write_text("[" * 100_000 + "]" * 100_000)

    add("meta nested", deep, "more than the 1048576|nests too deeply")

    def weights_zero(f):
        os.remove(f / "policy.safetensors")
        os.symlink("/dev/zero", f / "policy.safetensors")

    add("weights -> /dev/zero", weights_zero, "symbolic link outside")

    def weights_header(f):
        data = (f / "policy.safetensors").read_bytes()
        (f / "policy.safetensors").write_bytes((2**62).to_bytes(8, "little") + data[8:])

    add("weights header", weights_header, "its header claims")

    def weights_nan(f):
        from safetensors.torch import load_file, save_file

        t = load_file(str(f / "policy.safetensors"))
        t["action_net.bias"][...] = float("nan")
        save_file(t, str(f / "policy.safetensors"))

    add("weights NaN", weights_nan, "hold NaN or inf")

    def weights_shape(f):
        from safetensors.torch import load_file, save_file

        t = load_file(str(f / "policy.safetensors"))
        t["action_net.bias"] = t["action_net.bias"].repeat(3)
        save_file(t, str(f / "policy.safetensors"))

    add("weights shape", weights_shape, "do not belong together")

    def kwargs_fifo(f):
        os.remove(f / "env_kwargs.json")
        os.mkfifo(f / "env_kwargs.json")

    add("env_kwargs FIFO", kwargs_fifo, "a FIFO")
    return cases


def _returns(fn, what, limit_s=120.0):
    """``fn()``'s outcome, run in a thread: a call still running after ``limit_s`` (a FIFO
    opened for reading blocks forever, a multi-GB read takes minutes) fails the test instead of
    hanging it.  A guard against hangs, not a measure of speed."""
    import threading

    box = {}

    def run():
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001  (handed back to the test)
            box["error"] = exc

    th = threading.Thread(target=run, daemon=True)
    th.start()
    th.join(limit_s)
    assert not th.is_alive(), f"{what}: still running after {limit_s:g} s (a hang)"
    if "error" in box:
        raise box["error"]
    return box.get("value")


def test_hostile_agent_folders_are_refused(tmp_path):
    from baselines.policies import TrainedPolicy

    for name, folder, match in _hostile_agents(tmp_path):
        with pytest.raises(ValueError, match=match):
            _returns(lambda: TrainedPolicy.load(str(folder)), name)


@pytest.mark.slow
def test_agent_folders_load_under_a_4_gb_memory_cap(tmp_path):
    """Every hostile folder refused, and a shipped one loaded, in a process whose address
    space is capped at 4 GB (ulimit -v): nothing is allocated before it is checked."""
    pytest.importorskip("safetensors")
    folders = [str(f) for _, f, _ in _hostile_agents(tmp_path)]
    script = textwrap.dedent(f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (4 * 2**30, 4 * 2**30))
        from baselines.policies import TrainedPolicy
        for f in {folders!r}:
            try:
                TrainedPolicy.load(f)
                print("LOADED", f); sys.exit(1)
            except ValueError:
                pass
        TrainedPolicy.load({SHIPPED!r})
        print("refused", {len(folders)}, "loaded 1")
    """)
    p = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-3000:]
    assert p.stdout.split() == ["refused", str(len(folders)), "loaded", "1"], p.stdout


def test_a_link_inside_the_agent_folder_is_followed(tmp_path):
    from baselines.policies import TrainedPolicy

    f = _agent(tmp_path)
    os.rename(f / "agent.json", f / "real.json")
    os.symlink("real.json", f / "agent.json")
    TrainedPolicy.load(str(f))


def test_load_trained_without_the_rl_extra_says_what_to_install():
    code = ("import sys; sys.modules['stable_baselines3'] = None\n"
            "from baselines import load_trained\n"
            "try:\n    load_trained('ftgym/SlidingMass-v0')\n"
            "except ImportError as e:\n    print(e)\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "pip install 'ftgym[rl]'" in p.stdout and "stable_baselines3" in p.stdout


# ------------------------------------------------------------------ bounded reads
def test_bounded_reads_refuse_fifos_devices_links_and_oversized_files(tmp_path):
    from ftsolver.io import read_bytes, read_json

    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(ValueError, match="FIFO"):
        _returns(lambda: read_bytes(tmp_path / "fifo", 100), "a FIFO read")
    with pytest.raises(ValueError, match="a device"):
        read_bytes("/dev/zero", 100, within="/dev")
    (tmp_path / "big").write_bytes(b"x" * 101)
    with pytest.raises(ValueError, match="101 bytes, more than the 100"):
        read_bytes(tmp_path / "big", 100)
    os.symlink(tmp_path / "big", tmp_path / "link")
    with pytest.raises(ValueError, match="symbolic link"):
        read_bytes(tmp_path / "link", 1000)
    assert read_bytes(tmp_path / "link", 1000, within=tmp_path) == b"x" * 101
    (tmp_path / "bad.json").write_text('{"a": ')
    with pytest.raises(ValueError, match="bad.json is not valid JSON"):
        read_json(tmp_path / "bad.json")
    with pytest.raises(FileNotFoundError):
        read_json(tmp_path / "missing.json")


def test_yaml_alias_bombs_and_oversized_files_are_refused(tmp_path):
    pytest.importorskip("yaml")
    from ftsolver.io import read_yaml

    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    (tmp_path / "bomb.yaml").write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match="expands to more than|more than 100 aliases"):
        read_yaml(tmp_path / "bomb.yaml")
    few = "base: &b {lr: 1}\nx: *b\ny: *b\n"
    (tmp_path / "ok.yaml").write_text(few)
    assert read_yaml(tmp_path / "ok.yaml")["y"] == {"lr": 1}
    (tmp_path / "big.yaml").write_text("a: " + "x" * (2**20 + 1))
    with pytest.raises(ValueError, match="more than the"):
        read_yaml(tmp_path / "big.yaml")


def test_strict_json_has_null_for_non_finite_numbers():
    from ftsolver.io import dumps_strict

    text = dumps_strict({"t_f": float("inf"), "x": [float("nan"), 1.0], "y": np.float64("-inf"), "z": np.arange(2)})
    assert json.loads(text) == {"t_f": None, "x": [None, 1.0], "y": None, "z": [0, 1]}


def test_the_cli_prints_strict_json_for_an_infeasible_problem():
    p = subprocess.run([sys.executable, "-m", "ftsolver", "mass", "--stiffness", "5", "--json"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode in (0, 1), p.stderr[-2000:]

    def refuse(c):
        raise AssertionError(f"{c} is not JSON")

    d = json.loads(p.stdout, parse_constant=refuse)
    assert d["success"] is False and d["t_f"] is None


# ------------------------------------------------------------------ run folders
def _args(out, **kw):
    from baselines.training import Args

    base = dict(env="ftgym/SlidingMass-v0", timesteps=2048, out=str(out), eval_freq=100_000, eval_episodes=1,
                random_instances=0, checkpoint_freq=100_000, progress=False, tensorboard=False,
                hp={"n_steps": 64, "curriculum": [1]})
    base.update(kw)
    return Args(**base)


def _folder(tmp_path, kind):
    """An existing --out of ``kind``, its files filled with recognisable bytes."""
    out = tmp_path / kind
    out.mkdir()
    if kind in ("finished", "report only"):
        (out / "report.json").write_text(json.dumps({"seed": 7, "finished": True}))
    if kind == "finished":
        shutil.copy(os.path.join(SHIPPED, "agent.json"), out / "agent.json")
        shutil.copy(os.path.join(SHIPPED, "policy.safetensors"), out / "policy.safetensors")
        (out / "args.json").write_text('{"seed": 7}')
    if kind in ("best only", "finished"):
        shutil.copytree(SHIPPED, out / "best")
    if kind == "checkpoints only":
        (out / "checkpoints" / "step_64").mkdir(parents=True)
        (out / "checkpoints" / "step_64" / "state.json").write_text("{}")
    if kind == "foreign":
        (out / "thesis.tex").write_text("months of work")
    return out


KINDS = ("finished", "report only", "best only", "checkpoints only", "foreign")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("resume", [False, True])
def test_no_run_rewrites_an_existing_folder_without_force(tmp_path, kind, resume):
    """A fresh run or --resume on every kind of existing folder: refused (or, for --resume
    on a finished run, "nothing to do"), and every file byte-identical afterwards."""
    from baselines.training import main

    out = _folder(tmp_path, kind)
    before = tree_digest(out)
    if resume and kind in ("finished", "report only"):
        rep = main(_args(out, resume=True))
        assert rep["seed"] == 7
    elif resume and kind == "checkpoints only":
        with pytest.raises(ValueError, match="none of the 1 checkpoints .* reads back"):
            main(_args(out, resume=True))
    else:
        with pytest.raises(ValueError, match="--force|choose a new"):
            main(_args(out, resume=resume))
    assert tree_digest(out) == before


@pytest.mark.slow
def test_resume_on_a_finished_run_exits_0_and_writes_nothing(tmp_path):
    out = _folder(tmp_path, "finished")
    before = tree_digest(out)
    mtimes = {p: os.stat(os.path.join(out, p)).st_mtime_ns for p in before}
    p = subprocess.run([sys.executable, "train.py", "--env", "ftgym/SlidingMass-v0", "--out", str(out), "--resume",
                        "--no-progress", "--no-tensorboard"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "holds a finished run: nothing to do" in p.stdout
    assert tree_digest(out) == before and not (out / ".lock").exists()
    assert {q: os.stat(os.path.join(out, q)).st_mtime_ns for q in before} == mtimes


def test_run_folder_plans(tmp_path):
    from baselines import run_folder

    assert run_folder.plan(str(tmp_path / "new"), False, False) == "train"
    args_only = tmp_path / "args"
    args_only.mkdir()
    (args_only / "args.json").write_text("{}")
    assert run_folder.plan(str(args_only), True, False) == "train"  # nothing trained was there
    with pytest.raises(ValueError, match="unfinished run"):
        run_folder.plan(str(args_only), False, False)
    best = _folder(tmp_path, "best only")
    with pytest.raises(ValueError, match="no checkpoint to resume from"):
        run_folder.plan(str(best), True, False)
    assert run_folder.plan(str(best), True, True) == "train"
    foreign = _folder(tmp_path, "foreign")
    (foreign / "best").mkdir()
    run_folder.clear(str(foreign))  # --force removes the run's own names only
    assert sorted(os.listdir(foreign)) == ["thesis.tex"]
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="is a file"):
        run_folder.plan(str(tmp_path / "file"), False, False)


def test_a_second_run_on_a_locked_folder_is_refused(tmp_path):
    from baselines.training import main
    from ftsolver.io import FolderLock

    out = tmp_path / "run"
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time
        from ftsolver.io import FolderLock
        lock = FolderLock({str(out)!r}, "a training run").acquire()
        print("held", flush=True)
        time.sleep(60)
    """)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(ValueError, match=f"in use by a training run \\(process {holder.pid}\\)"):
            main(_args(out))
        assert sorted(os.listdir(out)) == [".lock"]
    finally:
        holder.kill()
        holder.wait()
    with FolderLock(out):  # released by the holder's death
        pass


@pytest.mark.slow
def test_a_run_without_matplotlib_writes_its_agent_and_report(tmp_path, monkeypatch, capsys):
    pytest.importorskip("stable_baselines3")
    import ftsolver.plotting as plotting
    from baselines.training import main

    def no_matplotlib():
        raise ImportError("plots need matplotlib: pip install 'ftgym[plot]'")

    monkeypatch.setattr(plotting, "pyplot", no_matplotlib)
    out = tmp_path / "run"
    rep = main(_args(out, timesteps=256))
    assert (out / "report.json").exists() and (out / "agent.json").exists()
    assert not (out / "episode.png").exists() and rep["training_steps"] >= 256
    assert "warning: no episode.png" in capsys.readouterr().err


# ------------------------------------------------------------------ training settings
@pytest.mark.parametrize("hp,match", [
    ({"n_epochs": 10**9}, "n_epochs=1000000000"),
    ({"n_steps": 2**30}, "n_steps="),
    ({"buffer_size": 10**12}, "buffer_size="),
    ({"n_envs": 10**6}, "n_envs="),
    ({"action_levels": 10**9}, "action_levels="),
    ({"policy_kwargs": "dict(net_arch=[30000, 30000])"}, "an integer in \\[1, 16384\\]"),
    ({"policy_kwargs": "dict(net_arch=[8000] * 8)"}, "is not allowed"),
    ({"policy_kwargs": "dict(net_arch=[8000, 8000, 8000])"}, "weights between the hidden layers"),
    ({"n_steps": 2**20, "n_envs": 1024}, "transitions in one rollout"),
])
def test_budget_bombs_in_hyperparameters_are_refused(hp, match):
    from baselines.training import split_hyperparams

    with pytest.raises(ValueError, match=match):
        split_hyperparams(hp, "sac" if "buffer_size" in hp else "ppo")


# ------------------------------------------------------------------ sweeps
def _smoke_spec(tmp_path, extra=""):
    p = tmp_path / "s.yaml"
    p.write_text("name: s\nenv: ftgym/SlidingMass-v0\nalgo: ppo\nseeds: [0]\ntimesteps: 64\n" + extra)
    return str(p)


def test_a_sweep_states_its_trial_count_and_refuses_above_the_cap(tmp_path):
    pytest.importorskip("yaml")
    from baselines.sweep import check_trial_count, load_spec

    path = _smoke_spec(tmp_path, "hp:\n  learning_rate: {grid: [1.0e-4, 3.0e-4, 1.0e-3]}\n"
                                 "  n_epochs: {grid: [5, 10]}\nsamples: 4\n")
    spec = load_spec(path)
    assert check_trial_count(path, spec) == 24
    with pytest.raises(ValueError, match="asks for 24 trials, more than 10: pass --max-trials 24"):
        check_trial_count(path, spec, max_trials=10)
    grid = {"env": ["ftgym/SlidingMass-v0"] * 10, "algo": ["ppo"] * 10, "seeds": list(range(100)), "samples": 100,
            "env_kwargs": {}, "train_env_kwargs": {}, "hp": {"n_epochs": {"grid": [1, 2]}}}
    with pytest.raises(ValueError, match="asks for 2000000 trials"):
        check_trial_count("s.yaml", grid)


@pytest.mark.slow
def test_the_sweep_cli_refuses_an_oversized_grid_before_ray_starts(tmp_path):
    pytest.importorskip("yaml")
    path = _smoke_spec(tmp_path, "hp:\n  n_epochs: {grid: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}\nsamples: 200\n")
    p = subprocess.run([sys.executable, "-m", "baselines.sweep", path, "--out", str(tmp_path / "o"), "--quiet"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "asks for 2000 trials, more than 1000" in p.stderr
    assert not (tmp_path / "o").exists()


def _planted_experiment(tmp_path, marker):
    """DIR/ray/s/ as a downloaded sweep could hold it: a tuner.pkl whose unpickling runs code."""

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    exp = tmp_path / "o" / "ray" / "s"
    exp.mkdir(parents=True)
    (exp / "tuner.pkl").write_bytes(pickle.dumps(Payload()))
    (exp / "experiment_state-2026.json").write_text("{}")
    return exp


def test_a_sweep_never_restores_ray_state_it_did_not_write(tmp_path, monkeypatch):
    pytest.importorskip("ray")
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    from baselines.sweep import run_sweep

    marker = tmp_path / "pwned"
    exp = _planted_experiment(tmp_path, marker)
    before = tree_digest(exp)
    with pytest.raises(ValueError, match="carries no signature of this installation.*--fresh"):
        run_sweep(_smoke_spec(tmp_path), str(tmp_path / "o"))
    assert not marker.exists() and tree_digest(exp) == before
    # signed by another installation (another key): refused too
    from baselines import signing

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "other"))
    signing.sign(str(exp))
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    with pytest.raises(ValueError, match="this installation has no key|not made with this installation's key"):
        run_sweep(_smoke_spec(tmp_path), str(tmp_path / "o"))
    assert not marker.exists()


def test_the_signature_covers_every_file(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    from baselines import signing

    exp = tmp_path / "exp"
    (exp / "trial_0").mkdir(parents=True)
    (exp / "tuner.pkl").write_bytes(b"state")
    (exp / "trial_0" / "params.pkl").write_bytes(b"params")
    assert signing.verify(str(exp)) == "it carries no signature of this installation"
    signing.sign(str(exp))
    assert signing.verify(str(exp)) is None
    assert oct(os.stat(signing.key_path()).st_mode & 0o777) == "0o600"
    (exp / "trial_0" / "params.pkl").write_bytes(b"evil")
    assert "changed after it was signed (trial_0/params.pkl)" in signing.verify(str(exp))
    signing.sign(str(exp))
    (exp / "new.pkl").write_bytes(b"planted")
    assert "new.pkl" in signing.verify(str(exp))
    os.remove(exp / "new.pkl")
    assert signing.verify(str(exp)) is None
    os.symlink("/etc/passwd", exp / "link.pkl")
    assert "link.pkl" in signing.verify(str(exp))
    os.remove(exp / "link.pkl")
    sig = json.loads((exp / signing.SIGNATURE).read_text())
    sig["files"]["tuner.pkl"] = hashlib.sha256(b"evil").hexdigest()
    (exp / signing.SIGNATURE).write_text(json.dumps(sig))
    (exp / "tuner.pkl").write_bytes(b"evil")
    assert signing.verify(str(exp)) == "its signature was not made with this installation's key"


@pytest.mark.slow
def test_fresh_sets_the_untrusted_state_aside_without_unpickling_it(tmp_path, monkeypatch):
    pytest.importorskip("ray")
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    from baselines import signing
    from baselines.sweep import run_sweep

    marker = tmp_path / "pwned"
    exp = _planted_experiment(tmp_path, marker)
    before = tree_digest(exp)
    entries = run_sweep(_smoke_spec(tmp_path), str(tmp_path / "o"), cpus=1, verbose=0, fresh=True)
    assert not marker.exists()
    aside = [p for p in os.listdir(exp.parent) if p.startswith("s.set-aside-")]
    assert len(aside) == 1 and tree_digest(exp.parent / aside[0]) == before  # kept, not deleted
    assert len(entries) == 1 and entries[0]["status"] == "done"
    assert signing.verify(str(exp)) is None  # the new state is this installation's


# ------------------------------------------------------------------ URDF
def _urdf(tmp_path, text):
    p = tmp_path / "robot.urdf"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("value,match", [("nan", "not finite"), ("inf", "not finite"), ("abc", "not a number"),
                                         ("-2", "negative"), ("&m;", "entity|not well-formed")])
def test_a_urdf_link_with_a_bad_mass_is_refused_with_its_name(tmp_path, value, match):
    pytest.importorskip("pinocchio")
    import re

    from ftsolver import from_urdf
    from ftsolver.articulated import URDF_PATH

    text = re.sub(r'<mass value="[^"]*"', f'<mass value="{value}"', open(URDF_PATH).read(), count=2)
    with pytest.raises(ValueError, match=f"link 'link1'.*{match}|{match}"):
        from_urdf(_urdf(tmp_path, text))


def test_urdf_inertia_entities_devices_and_empty_robots_are_refused(tmp_path):
    pytest.importorskip("pinocchio")
    import re

    from ftsolver import from_urdf
    from ftsolver.articulated import URDF_PATH

    src = open(URDF_PATH).read()
    with pytest.raises(ValueError, match="link 'link1': inertia ixx='nan' is not finite"):
        from_urdf(_urdf(tmp_path, re.sub(r'ixx="[^"]*"', 'ixx="nan"', src, count=1)))
    with pytest.raises(ValueError, match="negative eigenvalue"):
        from_urdf(_urdf(tmp_path, re.sub(r'ixx="[^"]*"', 'ixx="-5"', src, count=1)))
    bomb = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>'
            '<robot name="x">&b;</robot>')
    with pytest.raises(ValueError, match="entity declaration"):
        from_urdf(_urdf(tmp_path, bomb))
    with pytest.raises(ValueError, match="no movable joint"):
        from_urdf(_urdf(tmp_path, '<robot name="x"><link name="a"/></robot>'))
    os.symlink("/dev/zero", tmp_path / "zero.urdf")
    with pytest.raises(ValueError, match="a device, not a regular file"):
        from_urdf(str(tmp_path / "zero.urdf"))


def test_the_urdf_check_does_not_change_a_valid_robot():
    pytest.importorskip("pinocchio")
    import pinocchio as pin

    from ftsolver import from_urdf
    from ftsolver.articulated import URDF_PATH

    ours, theirs = from_urdf(URDF_PATH), pin.buildModelFromUrdf(URDF_PATH)
    q = np.array([0.3, -0.4, 0.9])
    np.testing.assert_array_equal(ours.mass_matrix(q), np.triu(pin.crba(theirs, theirs.createData(), q))
                                  + np.triu(pin.crba(theirs, theirs.createData(), q), 1).T)
    assert [i.mass for i in ours.model.inertias] == [i.mass for i in theirs.inertias]


# ------------------------------------------------------------------ silent wrong results
def test_substeps_beyond_a_machine_integer_are_refused():
    import gymnasium as gym

    import envs  # noqa: F401

    for bad in (1e19, 2**63, 1e300, 0, 4.5, True, "4", 10**4):
        with pytest.raises(ValueError, match="substeps=.* must be an integer in \\[1, 1000\\]"):
            gym.make("ftgym/TwoLinkLine-v0", substeps=bad)
    assert gym.make("ftgym/TwoLinkLine-v0", substeps=4.0).unwrapped.substeps == 4


def test_an_episode_of_more_than_1e8_steps_is_refused():
    import gymnasium as gym

    import envs  # noqa: F401

    with pytest.raises(ValueError, match="steps an episode, more than 1e"):
        gym.make("ftgym/SlidingMass-v0", dt=1e-12)


def test_a_path_that_turns_back_without_a_declared_rest_says_so():
    from ftsolver import SlidingMass, solve
    from ftsolver.systems import Path

    q = np.r_[np.arange(0, 10.01, 0.5), np.arange(9.5, 4.99, -0.5)]
    for mu in (0.0, 0.3):
        bad = solve(SlidingMass(mu=mu), Path(q))
        assert not bad.success and re.match(
            r"the path turns back at node 20 \(s = 0.666667, q = \[10.0\]\) without a declared rest.*"
            r"rest=\(20,\).*The passes reported: no path speed", bad.message), bad.message
        assert "static forces exceed them" not in bad.message.split("The passes reported")[0]
    res = solve(SlidingMass(), Path(q, rest=(20,)))
    # with the rest declared: two rest-to-rest legs of 10 m and 5 m, each 2 sqrt(l m / F)
    assert res.success and res.t_f == pytest.approx(2 * np.sqrt(10 / 10) + 2 * np.sqrt(5 / 10), rel=1e-6)
    # a joint that reverses while another moves on is no rest: the 2R arm on a curve
    from ftsolver import TwoLinkArm

    arm = TwoLinkArm()
    assert solve(arm, arm.arc((0.75, 0.5), 0.75, 0.0, 3.1416)).success


@pytest.mark.parametrize("make,match", [
    (lambda: __import__("ftsolver").SlidingMass(force_limits=("-10", "10")), "strings, booleans and None"),
    (lambda: __import__("ftsolver").TwoLinkArm(torque_limits=(("-1", "1"), (-1, 1))), "strings, booleans"),
    (lambda: __import__("ftsolver").SlidingMass(force_limits=(True, 10)), "strings, booleans"),
    (lambda: __import__("ftsolver").solve(__import__("ftsolver").SlidingMass(), start_speed="1"), "start_speed='1'"),
    (lambda: __import__("ftsolver").solve(__import__("ftsolver").SlidingMass()).verify(tol=float("nan")), "tol=nan"),
    (lambda: __import__("ftsolver").solve(__import__("ftsolver").SlidingMass()).verify(tol=-1), "tol=-1"),
    (lambda: __import__("ftsolver").solve(__import__("ftsolver").SlidingMass()).verify(tol="a"), "tol='a'"),
    (lambda: __import__("ftsolver").solve(__import__("ftsolver").SlidingMass()).verify(10**9),
     "points_per_segment=1000000000"),
    (lambda: __import__("ftsolver").TwoLinkArm().cartesian_path(lambda s: (1.5 - s, 0 * s + 0.2), min_sin_phi=-1),
     "min_sin_phi=-1 must lie in \\[0, 1\\)"),
    (lambda: __import__("ftsolver").ArticulatedArm().line((1.1, 0.8, 0.5), (-1, 1, 0.35), min_sin=-0.1),
     "min_sin=-0.1 must lie in \\[0, 1\\)"),
])
def test_arguments_accepted_silently_before_are_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_the_training_command_line_refuses_deep_and_huge_values():
    from baselines.training import parse_args

    for bad in ("x=" + "[" * 6000 + "]" * 6000, "x=" + "1" * 20_000):
        with pytest.raises(SystemExit):
            parse_args(["--hp", bad])
    deep = "[" * 4000 + "]" * 4000  # within the cap: beyond the parser's nesting, kept as text
    assert parse_args(["--hp", "x=" + deep]).hp == {"x": deep}
    assert parse_args(["--hp", "net_arch=[64, 64]", "gamma=0.99", "name=abc"]).hp == {
        "net_arch": [64, 64], "gamma": 0.99, "name": "abc"}


@pytest.mark.slow
def test_a_replay_buffer_larger_than_the_runs_is_refused_before_it_is_read(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    import zipfile

    from baselines.training import Args, main

    out = tmp_path / "run"
    main(Args(algo="sac", env="ftgym/SlidingMass-v0", timesteps=300, out=str(out), eval_freq=100_000,
              eval_episodes=1, random_instances=0, checkpoint_freq=200, progress=False, tensorboard=False,
              hp={"learning_starts": 50, "buffer_size": 1000, "curriculum": [1]}))
    for name in ("report.json", "agent.json", "policy.safetensors", "episode.png"):  # as if interrupted
        if (out / name).exists():
            os.remove(out / name)
    (ck,) = [p for p in (out / "checkpoints").iterdir() if p.name.startswith("step_")]
    import io as _io

    header = _io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f4", "fortran_order": False, "shape": (10**12, 4)})
    hostile = {"a zip bomb": [("observations.npy", b"\0" * (64 * 2**20))],  # 64 MiB of zeros in a few kB
               "a header claiming 16 TB": [("observations.npy", header.getvalue() + b"\0" * 64)]}
    for what, members in hostile.items():
        with zipfile.ZipFile(ck / "replay.npz", "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name, data in members:
                zf.writestr(name, data)
        before = tree_digest(ck)
        with pytest.raises(ValueError, match="none of the 1 checkpoints .* reads back"):
            main(Args(algo="sac", env="ftgym/SlidingMass-v0", timesteps=600, out=str(out), eval_freq=100_000,
                      eval_episodes=1, random_instances=0, checkpoint_freq=200, progress=False, tensorboard=False,
                      resume=True, hp={"learning_starts": 50, "buffer_size": 1000, "curriculum": [1]}))
        err = capsys.readouterr().err
        assert ("more than this run's replay buffer holds" in err if what == "a zip bomb"
                else "claims an array of shape (1000000000000, 4)" in err), (what, err[-500:])
        assert tree_digest(ck) == before


def test_an_indefinite_urdf_inertia_is_refused_or_repaired_on_request(tmp_path):
    """Real files carry some (Tiago's antenna links: off-diagonal terms larger than the
    diagonal, 1e-6 kg): refused with the link's name by default; with repair_inertia=True
    loaded with the nearest positive semi-definite inertia, and a warning naming the link.
    An eigenvalue negative by rounding only (iCub's head: -2.4e-35) is no defect."""
    pytest.importorskip("pinocchio")
    import re
    import warnings

    from ftsolver import from_urdf
    from ftsolver.articulated import URDF_PATH

    src = open(URDF_PATH).read()
    bad = re.sub(r'ixy="[^"]*"', 'ixy="50"', src, count=1)
    with pytest.raises(ValueError, match="link 'link1': its inertia has a negative eigenvalue .* repair_inertia=True"):
        from_urdf(_urdf(tmp_path, bad))
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        robot = from_urdf(_urdf(tmp_path, bad), repair_inertia=True)
    assert any("link1" in str(x.message) and "nearest positive semi-definite" in str(x.message) for x in w)
    for inertia in robot.model.inertias:
        assert np.linalg.eigvalsh(np.asarray(inertia.inertia)).min() >= -1e-12
    rounding = re.sub(r'ixy="[^"]*"', 'ixy="2.4e-35"', re.sub(r'(ixx|iyy|izz)="[^"]*"', r'\1="0"', src, count=3),
                      count=1)
    from_urdf(_urdf(tmp_path, rounding))


def test_integers_past_float_range_are_refused_with_their_name():
    """``math.isfinite(10**400)`` raises OverflowError: every number check says ValueError."""
    import gymnasium as gym

    import envs  # noqa: F401
    from ftsolver.checks import number

    huge = 10**400
    cases = [(lambda: number("g", huge), "g="), (lambda: gym.make("ftgym/TwoLinkLine-v0", substeps=huge), "substeps="),
             (lambda: gym.make("ftgym/SlidingMass-v0", dt=huge), "dt="),
             (lambda: gym.make("ftgym/Brachistochrone-v0", g=huge), "g="),
             (lambda: gym.make("ftgym/SlidingMass-v0", task_distribution={"mass": (1, huge)}), "task_distribution"),
             (lambda: gym.make("ftgym/SlidingMass-v0").unwrapped.step(huge), "action=")]
    for make, match in cases:
        with pytest.raises(ValueError, match=match):
            make()
    with pytest.raises(ValueError, match="need finite \\(low, high\\)"):
        gym.make("ftgym/SlidingMass-v0", task_distribution={"mass": "5"})
