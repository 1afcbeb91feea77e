"""Helpers shared by the benchmark scripts: where results go, how they are written."""

from __future__ import annotations

import os
import platform
import shlex
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "results")


def command() -> str:
    """The exact command that produced a result, run from the repo root: a benchmark of this
    package as ``python -m benchmarks NAME ARGS`` (however it was started), anything else as
    ``python SCRIPT ARGS``."""
    script = os.path.relpath(os.path.abspath(sys.argv[0]), ROOT)
    head, name = os.path.split(script)
    if head == "benchmarks" and name.endswith(".py") and name not in ("__main__.py", "__init__.py"):
        run = ["-m", "benchmarks", name[:-3]]
    else:
        run = [script]
    return " ".join([".venv/bin/python", *run, *map(shlex.quote, sys.argv[1:])])


def machine() -> dict:
    import numpy

    return {"python": platform.python_version(), "numpy": numpy.__version__,
            "machine": platform.machine(), "cpu": cpu_model(), "cpus": os.cpu_count(),
            "date": time.strftime("%Y-%m-%d %H:%M:%S")}


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo; else platform.processor()): timings and their
    ratios to a peer move between CPUs (toppra ran 1.6x slower on an AMD EPYC than on the
    machine before it)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def mass_closed_form(m) -> float:
    """The sliding mass's optimal time, rest to rest with one switch (no damping, no spring):
    accelerate with (hi - mu m g) / m, brake with (|lo| + mu m g) / m.  The benchmarks'
    reference, independent of the solver."""
    import math

    lo, hi = m.force_limits
    a1 = (hi - m.mu * m.mass * m.g) / m.mass
    a2 = (-lo + m.mu * m.mass * m.g) / m.mass
    v = math.sqrt(2 * m.distance / (1 / a1 + 1 / a2))
    return v / a1 + v / a2


def log_command(out: str, stage: str, wall_s: float, **extra) -> None:
    """Append this invocation to ``out/history.json`` (atomically): the command, its stage,
    its wall time, its date and ``extra``.  The leaderboard's statistics read it back to say
    which commands made the runs they score."""
    from ftsolver.io import write_json_atomic

    hist = read_history(out)
    hist.append({"command": command(), "stage": stage, "wall_time_s": round(float(wall_s), 1),
                 "date": time.strftime("%Y-%m-%d %H:%M:%S"), **extra})
    write_json_atomic(os.path.join(out, "history.json"), hist)


def read_history(out: str) -> list:
    """``out/history.json``'s entries (see :func:`log_command`), [] when there is none."""
    import json

    path = os.path.join(out, "history.json")
    if not os.path.exists(path):
        return []
    with open(path) as fh:
        return json.load(fh)
