import json
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run([sys.executable, "-m", "ftsolver", *args], capture_output=True, text=True, timeout=300)


def test_mass_json():
    p = run("mass", "--mu", "0.3", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["success"] and abs(out["t_f"] - 2.0926782539) < 1e-4
    assert out["switches"][0]["bound"] == "low"


def test_arm_prints_switches_and_plots(tmp_path):
    png = tmp_path / "arm.png"
    p = run("arm", "--start", "1.9", "0", "--end", "0.5", "0", "--plot", str(png))
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("switch at") == 3
    assert png.stat().st_size > 10_000


def test_brachistochrone_cli():
    p = run("brachistochrone", "--end", "2", "0", "--json")
    assert p.returncode == 0, p.stderr
    assert abs(json.loads(p.stdout)["t_f"] - 0.79787) < 2e-4


def test_bad_input_exits_2_with_the_message():
    p = run("mass", "--mass", "-1")
    assert p.returncode == 2
    assert "mass=-1.0 must be positive" in p.stderr


@pytest.mark.slow
def test_top_level_demo_writes_both_tables(tmp_path):
    import os

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = subprocess.run([sys.executable, "demo.py", "--out", str(tmp_path)], cwd=root, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    out = json.loads((tmp_path / "demo.json").read_text())
    assert out["solver"]["Example 385 2R, Y=1.5, elbow up"]["success"]
    assert not out["solver"]["Exercise 14 articulated RRR, the exercise's limits"]["success"]
    assert all(r["ratio"] < 1.05 for r in out["oracle_envs"].values())
