"""Splice the committed results into README.md between the results markers.

    .venv/bin/python benchmarks/update_readme.py

Reads results/speed.md, results/convergence.json and results/demo/demo.json; the
README's numbers are never typed by hand.
"""

from __future__ import annotations

import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import RESULTS, ROOT  # noqa: E402

from ftsolver._io import write_text_atomic  # noqa: E402

START, END = "<!-- results:start -->", "<!-- results:end -->"


def main():
    out = []
    demo = json.load(open(os.path.join(RESULTS, "demo", "demo.json")))
    out += ["### The chapter's examples (`make demo`)", "",
            "| problem | t_f [s] | solved |", "|---|---|---|"]
    out += [f"| {k} | {v['t_f']:.6f} | {'yes' if v['success'] else 'no'} |" for k, v in demo["solver"].items()]
    out += ["", "### The environments played by `OraclePolicy` (`make demo`)", "",
            "| env (default instance) | time [s] | t_opt [s] | time / t_opt |", "|---|---|---|---|"]
    out += [f"| {k} | {v['time']:.4f} | {v['t_opt']:.4f} | {v['ratio']:.4f} |" for k, v in demo["oracle_envs"].items()]
    conv = json.load(open(os.path.join(RESULTS, "convergence.json")))
    Ns = conv["segments"]
    i200 = Ns.index(200)
    out += ["", "### Accuracy at 200 segments (from `results/convergence.md`)", "",
            "| example | reference | consistent stencil | chapter stencil (eq. 14.77) |", "|---|---|---|---|"]
    for name, r in conv["cases"].items():
        st = r["stencils"]
        if "consistent" in st:
            out.append(f"| {name} | {r['reference_kind'].split(' (')[0]} | {st['consistent']['rel_error'][i200]:+.1e} "
                       f"| {st['chapter']['rel_error'][i200]:+.1e} |")
        else:
            g = st["graded grid"]
            u = st["uniform grid"]
            k = g["N"].index(100)
            out.append(f"| {name}, 100 segments | {r['reference_kind'].split(' (')[0]} | {g['rel_error'][k]:+.1e} (graded grid) "
                       f"| {u['rel_error'][k]:+.1e} (uniform grid) |")
    speed = open(os.path.join(RESULTS, "speed.md")).read().split("\n", 2)[2].strip()
    out += ["", "### Speed and accuracy against toppra (from `results/speed.md`)", "", speed]
    bench = os.path.join(RESULTS, "benchmark.md")
    if os.path.exists(bench):
        body = open(bench).read().split("\n", 2)[2].strip()
        out += ["", "### Policies against the optimum (from `results/benchmark.md`)", "", body]
    env_speed = os.path.join(RESULTS, "env_speed.md")
    if os.path.exists(env_speed):
        out += ["", "### Environment speed (from `results/env_speed.md`)", "",
                open(env_speed).read().split("\n", 2)[2].strip()]
    readme_path = os.path.join(ROOT, "README.md")
    text = open(readme_path).read()
    block = START + "\n" + "\n".join(out) + "\n" + END
    text = re.sub(re.escape(START) + ".*?" + re.escape(END), lambda m: block, text, flags=re.S)
    write_text_atomic(readme_path, text)
    print("README.md results updated")


if __name__ == "__main__":
    main()
