"""The benchmarks package: ``python -m benchmarks NAME`` runs a benchmark, ``python -m
benchmarks`` lists them, and every result names the command in that form."""

import os
import re
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "benchmarks")
NAMES = sorted(f[:-3] for f in os.listdir(BENCH) if f.endswith(".py") and not f.startswith("_"))


def test_the_listing_names_every_benchmark(capsys):
    from benchmarks.__main__ import main

    assert main([]) == 0
    out = capsys.readouterr().out
    listed = re.findall(r"^  (\w+)  ", out, flags=re.M)
    assert listed == NAMES and len(NAMES) > 20


def test_an_unknown_benchmark_is_refused_with_the_listing_named():
    from benchmarks.__main__ import main

    with pytest.raises(SystemExit, match="no benchmark named 'nope'.*python -m benchmarks"):
        main(["nope"])
    with pytest.raises(SystemExit, match="no benchmark named '_common'"):
        main(["_common"])


def test_a_benchmark_runs_through_the_package_and_names_its_command(tmp_path):
    p = subprocess.run([sys.executable, "-m", "benchmarks", "oracle_unseen", "--help"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and "--instances" in p.stdout, p.stderr
    code = ("import sys; from benchmarks import _common; "
            "sys.argv = ['benchmarks/urdf_speed.py', '--problems', '2']; print(_common.command()); "
            "sys.argv = ['train.py', '--env', 'x y']; print(_common.command())")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.stdout.splitlines() == [".venv/bin/python -m benchmarks urdf_speed --problems 2",
                                     ".venv/bin/python train.py --env 'x y'"], p.stderr


def test_no_benchmark_edits_sys_path_or_imports_a_sibling_by_its_bare_name():
    for name in NAMES + ["_common", "__main__"]:
        with open(os.path.join(BENCH, name + ".py"), encoding="utf-8") as fh:
            src = fh.read()
        assert "sys.path" not in src, name
        bare = re.findall(rf"^\s*(?:from|import) ({'|'.join(NAMES + ['_common'])})\b", src, flags=re.M)
        assert not bare, (name, bare)


def test_the_committed_results_name_their_commands_in_the_package_form():
    stale = []
    for dirpath, _, files in os.walk(os.path.join(ROOT, "results")):
        for f in files:
            if f.endswith((".md", ".json", ".txt")):
                with open(os.path.join(dirpath, f), encoding="utf-8") as fh:
                    if re.search(r"python benchmarks/\w+\.py", fh.read()):
                        stale.append(os.path.relpath(os.path.join(dirpath, f), ROOT))
    assert not stale
