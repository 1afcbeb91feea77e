"""The code's layout: units of one job each, imports one way, no private names across packages."""

import ast
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGES = ("ftsolver", "envs", "baselines")
MAX_LINES = 85  # "about 80": a function longer than this says why in its docstring
REASON = re.compile(r"One compiled kernel, not split|One function, not split")


def _functions():
    for pkg in PACKAGES:
        for dirpath, _, files in os.walk(os.path.join(ROOT, pkg)):
            for f in files:
                if f.endswith(".py"):
                    path = os.path.join(dirpath, f)
                    with open(path, encoding="utf-8") as fh:
                        tree = ast.parse(fh.read())
                    for node in ast.walk(tree):
                        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                            yield os.path.relpath(path, ROOT), node


def test_no_function_is_longer_than_about_80_lines_without_saying_why():
    long = [f"{path}:{n.lineno} {n.name} ({n.end_lineno - n.lineno + 1} lines)" for path, n in _functions()
            if n.end_lineno - n.lineno + 1 > MAX_LINES and not REASON.search(ast.get_docstring(n) or "")]
    assert not long, long


def test_no_package_imports_another_packages_private_module_or_name():
    bad = []
    for pkg in PACKAGES + ("benchmarks",):
        for dirpath, _, files in os.walk(os.path.join(ROOT, pkg)):
            for f in (f for f in files if f.endswith(".py")):
                path = os.path.join(dirpath, f)
                with open(path, encoding="utf-8") as fh:
                    tree = ast.parse(fh.read())
                for node in ast.walk(tree):
                    if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                        top = node.module.split(".")[0]
                        if top in PACKAGES and top != pkg:
                            private = [p for p in node.module.split(".")[1:] if p.startswith("_")]
                            names = [a.name for a in node.names if a.name.startswith("_")]
                            if private or names:
                                bad.append(f"{os.path.relpath(path, ROOT)}:{node.lineno} from {node.module} "
                                           f"import {', '.join(a.name for a in node.names)}")
                    elif isinstance(node, ast.Import):
                        for a in node.names:
                            parts = a.name.split(".")
                            if parts[0] in PACKAGES and parts[0] != pkg and any(p.startswith("_") for p in parts[1:]):
                                bad.append(f"{os.path.relpath(path, ROOT)}:{node.lineno} import {a.name}")
    assert not bad, bad


def test_imports_go_one_way():
    """ftsolver <- envs <- baselines: ftsolver imports neither, envs not baselines."""
    order = {"ftsolver": 0, "envs": 1, "baselines": 2}
    bad = []
    for pkg, rank in order.items():
        for dirpath, _, files in os.walk(os.path.join(ROOT, pkg)):
            for f in (f for f in files if f.endswith(".py")):
                path = os.path.join(dirpath, f)
                with open(path, encoding="utf-8") as fh:
                    tree = ast.parse(fh.read())
                for node in ast.walk(tree):
                    mods = ([node.module] if isinstance(node, ast.ImportFrom) and node.module and node.level == 0
                            else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
                    for m in mods:
                        top = m.split(".")[0]
                        if top in order and order[top] > rank:
                            bad.append(f"{os.path.relpath(path, ROOT)}:{node.lineno} imports {m}")
    assert not bad, bad
