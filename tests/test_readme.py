"""The README's generated tables against what generates them."""

import importlib.util
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _update_readme():
    spec = importlib.util.spec_from_file_location("update_readme", os.path.join(ROOT, "benchmarks", "update_readme.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_targets_are_judged_as_issue_10_states_them():
    from baselines.evaluate import meets_target as meets
    assert meets("chapter", {"success_rate": 0.95, "mean_ratio": 1.10})
    assert not meets("chapter", {"success_rate": 0.94, "mean_ratio": 1.00})
    assert not meets("chapter", {"success_rate": 1.00, "mean_ratio": 1.1001})
    assert meets("workspace", {"success_rate": 0.90, "mean_ratio": 1.15})
    assert not meets("workspace", {"success_rate": 0.89, "mean_ratio": 1.0})
    assert meets(None, {"success_rate": 1.0, "mean_ratio": 1.03})
    assert not meets(None, {"success_rate": 0.8, "mean_ratio": 1.0})
    assert not meets("chapter", {"success_rate": 0.0, "mean_ratio": None})
    assert _update_readme().meets("workspace", {"success_rate": 0.9, "mean_ratio": 1.15})


def test_the_readmes_agent_tables_are_those_of_the_shipped_agents():
    """A shipped agent changed without ``benchmarks/update_readme.py`` leaves the README stale."""
    lines = _update_readme()._ppo_sections()
    readme = open(os.path.join(ROOT, "README.md")).read()
    table = [ln for ln in lines if ln.startswith("| ftgym/")]
    assert len(table) > 20
    missing = [ln for ln in table if ln not in readme]
    assert not missing, missing[:3]


def test_the_readmes_issue_9_glance_is_that_of_the_results():
    """Issue 9's targets at a glance, from the committed results: a result regenerated without
    ``benchmarks/update_readme.py`` leaves the README stale; and each verdict is the target's."""
    lines = _update_readme()._issue9_glance()
    readme = open(os.path.join(ROOT, "README.md")).read()
    table = [ln for ln in lines if ln.startswith("| ") and not ln.startswith("| target")]
    assert len(table) >= 20
    missing = [ln for ln in table if ln not in readme]
    assert not missing, missing[:3]
    for ln in table:  # a loss above 3 % or a success below 1.00 is never called met
        if "mean loss <= 3 %" in ln and ln.endswith("| met |"):
            assert "success 1.00" in ln and "loss +" in ln and float(ln.split("loss +")[1].split(" %")[0]) <= 3.0
