"""A non-editable install carries what a user needs: the wheel holds the shipped agents, the
hyperparameter files and the solver's data, and installs ftgym-train."""

import os
import shutil
import subprocess
import sys
import zipfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
pytest.importorskip("stable_baselines3")


@pytest.mark.slow
def test_wheel_installs_agents_data_and_the_training_command(tmp_path):
    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "build")
    for d in ("ftsolver", "envs", "baselines"):
        shutil.copytree(os.path.join(ROOT, d), src / d, ignore=ignore)
    for f in ("pyproject.toml", "README.md"):
        shutil.copy(os.path.join(ROOT, f), src / f)
    wheels = tmp_path / "wheels"
    p = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                        "-w", str(wheels), str(src)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    (wheel,) = wheels.glob("ftgym-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for need in ("baselines/hyperparams/ppo.yml", "baselines/hyperparams/ftgym.yml",
                 "baselines/trained/ftgym__SlidingMass-v0/agent.json",
                 "baselines/trained/ftgym__SlidingMass-v0/policy.safetensors",
                 "ftsolver/data/articulated_arm.urdf"):
        assert need in names, need
    target = tmp_path / "site"
    p = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    env = dict(os.environ, PYTHONPATH=str(target))  # the installed copy first, not this checkout
    work = tmp_path / "elsewhere"
    work.mkdir()
    code = ("import baselines, gymnasium as gym, envs; from baselines import load_trained; "
            "from baselines.evaluate import run_episode; "
            f"assert baselines.__file__.startswith({str(target)!r}), baselines.__file__; "
            "pol = load_trained('ftgym/SlidingMass-v0'); "
            "print(run_episode(gym.make('ftgym/SlidingMass-v0', **pol.env_kwargs), pol, seed=0)['is_success'])")
    p = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0 and p.stdout.strip().endswith("True"), p.stderr[-2000:]
    cmd = target / "bin" / "ftgym-train"
    assert cmd.exists()
    p = subprocess.run([str(cmd), "--env", "ftgym/SlidingMass-v0", "--timesteps", "512", "--n-envs", "2",
                        "--out", str(work / "run"), "--eval-freq", "100000", "--eval-episodes", "1",
                        "--no-progress", "--no-tensorboard"], cwd=work, env=env, capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    assert (work / "run" / "report.json").exists() and (work / "run" / "agent.json").exists()
