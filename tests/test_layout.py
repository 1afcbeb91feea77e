"""The code's layout: units of one job each, imports one way, no private names across packages."""

import ast
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGES = ("ftsolver", "envs", "baselines")
MAX_LINES = 85  # "about 80": a function longer than this says why in its docstring
REASON = re.compile(r"One compiled kernel, not split|One function, not split")


def _modules(packages):
    """``(package, path relative to the repo, parsed module)`` of every Python file of ``packages``."""
    for pkg in packages:
        for dirpath, _, files in os.walk(os.path.join(ROOT, pkg)):
            for f in sorted(f for f in files if f.endswith(".py")):
                path = os.path.join(dirpath, f)
                with open(path, encoding="utf-8") as fh:
                    yield pkg, os.path.relpath(path, ROOT), ast.parse(fh.read())


def _functions():
    for _, path, tree in _modules(PACKAGES):
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield path, node


def test_no_function_is_longer_than_about_80_lines_without_saying_why():
    long = [f"{path}:{n.lineno} {n.name} ({n.end_lineno - n.lineno + 1} lines)" for path, n in _functions()
            if n.end_lineno - n.lineno + 1 > MAX_LINES and not REASON.search(ast.get_docstring(n) or "")]
    assert not long, long


def test_no_package_imports_another_packages_private_module_or_name():
    bad = []
    for pkg, path, tree in _modules(PACKAGES + ("benchmarks",)):
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                top = node.module.split(".")[0]
                if top in PACKAGES and top != pkg:
                    private = [p for p in node.module.split(".")[1:] if p.startswith("_")]
                    names = [a.name for a in node.names if a.name.startswith("_")]
                    if private or names:
                        bad.append(f"{path}:{node.lineno} from {node.module} import "
                                   f"{', '.join(a.name for a in node.names)}")
            elif isinstance(node, ast.Import):
                for a in node.names:
                    parts = a.name.split(".")
                    if parts[0] in PACKAGES and parts[0] != pkg and any(p.startswith("_") for p in parts[1:]):
                        bad.append(f"{path}:{node.lineno} import {a.name}")
    assert not bad, bad


def test_imports_go_one_way():
    """ftsolver <- envs <- baselines: ftsolver imports neither, envs not baselines."""
    order = {"ftsolver": 0, "envs": 1, "baselines": 2}
    bad = []
    for pkg, path, tree in _modules(tuple(order)):
        for node in ast.walk(tree):
            mods = ([node.module] if isinstance(node, ast.ImportFrom) and node.module and node.level == 0
                    else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            bad += [f"{path}:{node.lineno} imports {m}" for m in mods
                    if m.split(".")[0] in order and order[m.split(".")[0]] > order[pkg]]
    assert not bad, bad
