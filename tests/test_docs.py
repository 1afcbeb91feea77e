"""The README and the documentation site: the quickstarts run as printed, the generated tables
are those of what generates them, and the site builds without a warning."""

import importlib.util
import os
import re
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _update_docs():
    return importlib.import_module("benchmarks.update_docs")


def _read(*parts):
    with open(os.path.join(ROOT, *parts)) as f:
        return f.read()


def test_the_readme_is_short():
    assert len(_read("README.md").splitlines()) <= 250


def _python_blocks(text):
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.slow
@pytest.mark.parametrize("k", [0, 1])
def test_the_readmes_quickstarts_run(k, tmp_path):
    """Each Python block of the README, run as printed in a fresh interpreter."""
    pytest.importorskip("pinocchio")
    blocks = _python_blocks(_read("README.md"))
    assert len(blocks) == 2
    p = subprocess.run([sys.executable, "-c", blocks[k]], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    out = p.stdout.split()
    assert out[0] == "True", p.stdout  # the solve certified / the oracle arrived
    assert float(out[1]) > 0


def test_the_solver_pages_examples_run(tmp_path):
    """The Python blocks of docs/solver.md, run from the repository's root; the URDF robot's
    prints that its solve was certified first."""
    pytest.importorskip("pinocchio")
    blocks = _python_blocks(_read("docs", "solver.md"))
    assert blocks
    for block in blocks:
        # in a scratch folder (a block may write a figure), the repository's files by their path
        code = block.replace('"tests/data/', '"' + os.path.join(ROOT, "tests", "data", ""))
        p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-2000:]
        if "from_urdf" in block:
            assert p.stdout.split()[0] == "True", p.stdout


def test_the_index_page_has_the_readmes_quickstarts():
    assert _python_blocks(_read("docs", "index.md")) == _python_blocks(_read("README.md"))


def test_targets_are_judged_as_stated():
    from baselines.evaluate import meets_target as meets
    assert meets("chapter", {"success_rate": 0.95, "mean_ratio": 1.10})
    assert not meets("chapter", {"success_rate": 0.94, "mean_ratio": 1.00})
    assert not meets("chapter", {"success_rate": 1.00, "mean_ratio": 1.1001})
    assert meets("workspace", {"success_rate": 0.90, "mean_ratio": 1.15})
    assert not meets("workspace", {"success_rate": 0.89, "mean_ratio": 1.0})
    assert meets(None, {"success_rate": 1.0, "mean_ratio": 1.03})
    assert not meets(None, {"success_rate": 0.8, "mean_ratio": 1.0})
    assert not meets("chapter", {"success_rate": 0.0, "mean_ratio": None})
    assert _update_docs().meets("workspace", {"success_rate": 0.9, "mean_ratio": 1.15})


def test_the_results_page_and_headline_are_those_of_the_results():
    """A shipped agent or a result changed without ``benchmarks/update_docs.py`` leaves the page
    or the README's headline stale."""
    mod = _update_docs()
    page, readme = _read("docs", "results.md"), _read("README.md")
    agents = [ln for ln in mod._ppo_sections() if ln.startswith("| ftgym/")]
    assert len(agents) > 20
    assert not [ln for ln in agents if ln not in page]
    head = [ln for ln in mod.headline() if ln.startswith("| ")]
    assert len(head) >= 10
    assert not [ln for ln in head if ln not in readme], "README's headline is stale"


def test_the_oracle_and_env_targets_are_those_of_the_results():
    lines = _update_docs()._oracle_env_targets()
    page = _read("docs", "results.md")
    table = [ln for ln in lines if ln.startswith("| ") and not ln.startswith("| target")]
    assert len(table) >= 20
    missing = [ln for ln in table if ln not in page]
    assert not missing, missing[:3]
    for ln in table:  # a loss above 3 % or a success below 1.00 is never called met
        if "mean loss <= 3 %" in ln and ln.endswith("| met |"):
            assert "success 1.00" in ln and "loss +" in ln and float(ln.split("loss +")[1].split(" %")[0]) <= 3.0


def test_no_work_item_numbers_in_the_docs():
    for name in ["README.md"] + [os.path.join("docs", f) for f in os.listdir(os.path.join(ROOT, "docs"))
                                 if f.endswith(".md")]:
        text = _read(name)
        assert not re.search(r"\b[Ii]ssue \d+", text), name


@pytest.mark.slow
def test_the_site_builds_strictly(tmp_path):
    """``mkdocs build --strict``: every page, link and docstring the API page renders."""
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    exe = shutil.which("mkdocs", path=os.path.dirname(sys.executable)) or shutil.which("mkdocs")
    p = subprocess.run([exe, "build", "--strict", "--site-dir", str(tmp_path / "site")], cwd=ROOT,
                       capture_output=True, text=True, timeout=600, env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert p.returncode == 0, p.stderr[-3000:]
    assert (tmp_path / "site" / "results" / "index.html").exists()
