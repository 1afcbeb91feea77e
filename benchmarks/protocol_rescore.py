"""Where the shipped generalists' numbers moved when the protocol moved them from the
instances then held out (reset seeds 10000 and up, also read by the shipping choices) to the
test split (baselines.protocol), which no choice read.

    .venv/bin/python -m benchmarks protocol_rescore --before COMMIT

Reads each generalist's ``evaluation.json`` as committed in ``COMMIT`` (the held-out scores)
and as it is now (re-scored by ``python -m baselines.evaluate --env ENV --variant PRESET
--algo ALGO``, 100 test instances); writes ``results/protocol_rescore.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import subprocess

from benchmarks._common import RESULTS, ROOT, command
from ftsolver.io import read_json, write_json_atomic, write_text_atomic


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="the commit whose evaluation.json files hold the held-out scores")
    args = ap.parse_args(argv)
    from baselines.protocol import meets_target

    rows = []
    for path in sorted(glob.glob(os.path.join(ROOT, "baselines", "trained", "*", "evaluation.json"))):
        new = read_json(path)
        if new.get("split") != "test":
            continue
        rel = os.path.relpath(path, ROOT)
        old = json.loads(subprocess.run(["git", "show", f"{args.before}:{rel}"], cwd=ROOT, capture_output=True,
                                        text=True, check=True).stdout)
        name = os.path.basename(os.path.dirname(path))
        preset = "workspace" if "__workspace" in name else "chapter"
        o, n = old["summary"]["random"], new["summary"]["random"]
        rows.append({"agent": name, "preset": preset, "held_out": o, "test": n,
                     "target_met_held_out": meets_target(preset, o), "target_met_test": meets_target(preset, n)})

    def fmt(x):
        return "-" if x is None else f"{x:.3f}"

    lines = ["# The shipped generalists, re-scored on the test split", "",
             f"Command: `{command()}`", "",
             "Before: 100 instances then held out (reset seeds 10000 and up), on which shipping had compared "
             f"agents (commit {args.before}).  After: the first 100 instances of the test split "
             "(`baselines.protocol`, reset seeds 2,000,000 and up), which no training, model selection, sweep "
             "or shipping choice read.", "",
             "| agent | held-out success | held-out mean t/t_opt | test success | test mean t/t_opt | "
             "target met (held-out / test) |", "|---|---|---|---|---|---|"]
    for r in rows:
        o, n = r["held_out"], r["test"]
        lines.append(f"| {r['agent']} | {o['success_rate']:.2f} | {fmt(o['mean_ratio'])} | {n['success_rate']:.2f} | "
                     f"{fmt(n['mean_ratio'])} | {'yes' if r['target_met_held_out'] else 'no'} / "
                     f"{'yes' if r['target_met_test'] else 'no'} |")
    write_text_atomic(os.path.join(RESULTS, "protocol_rescore.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(RESULTS, "protocol_rescore.json"),
                      {"command": command(), "before": args.before, "rows": rows})
    print("\n".join(lines))


if __name__ == "__main__":
    main()
