"""Every URDF of the ``example-robot-data`` package through ``ftsolver.from_urdf``: which load,
which are refused and why, and for those that load, the mass matrices and bias forces
against Pinocchio's own parse of the same file at random states (the checks must not change
a valid robot).

    .venv/bin/pip install example-robot-data     # 414 MB of robots and meshes: not a dependency
    .venv/bin/python -m benchmarks urdf_files

Writes ``results/urdf_files.md`` and ``.json``.
"""

from __future__ import annotations

import glob
import importlib.metadata
import os
import warnings

import numpy as np

from benchmarks._common import RESULTS, command, machine
from ftsolver.io import write_json_atomic, write_text_atomic


def robots_folder() -> str:
    files = importlib.metadata.files("example-robot-data") or []
    for f in files:
        p = str(f.locate())
        if p.endswith(".urdf") and "/robots/" in p:
            return p[: p.index("/robots/") + len("/robots")]
    raise SystemExit("example-robot-data has no URDF files here: pip install example-robot-data")


def main():
    import pinocchio as pin

    from ftsolver import from_urdf

    root = robots_folder()
    version = importlib.metadata.version("example-robot-data")
    rng = np.random.default_rng(20261225)
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True)):
        rel = os.path.relpath(path, root)
        row = {"file": rel}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                robot = from_urdf(path)
            except ValueError as exc:
                row["refused"] = str(exc).split(".urdf: ")[-1] if ".urdf: " in str(exc) else str(exc)
                if "repair_inertia=True" in str(exc):
                    try:
                        row["with_repair"] = f"{from_urdf(path, repair_inertia=True).n_dof} joints"
                    except ValueError as again:
                        row["with_repair"] = "then: " + str(again)[:80]
                rows.append(row)
                continue
        theirs = pin.buildModelFromUrdf(path)
        ours = {robot.model.names[j] for j in range(1, robot.model.njoints)}
        locked = [j for j in range(1, theirs.njoints) if theirs.names[j] not in ours]  # mimic joints
        if locked:  # Pinocchio's own parse, with the same joints locked at their neutral position
            theirs = pin.buildReducedModel(theirs, locked, pin.neutral(theirs))
        data = theirs.createData()
        worst_m = worst_h = 0.0
        for _ in range(3):
            q = rng.uniform(-1.0, 1.0, robot.n_dof)
            qd = rng.uniform(-1.0, 1.0, robot.n_dof)
            cfg = robot.configuration(q)  # the same configuration for Pinocchio's model
            M = pin.crba(theirs, data, cfg)
            M = np.triu(M) + np.triu(M, 1).T
            h = pin.rnea(theirs, data, cfg, qd, np.zeros(robot.n_dof))
            worst_m = max(worst_m, float(np.abs(robot.mass_matrix(q) - M).max()))
            worst_h = max(worst_h, float(np.abs(robot.bias_forces(q, qd) - h).max()))
        row.update(dof=robot.n_dof, mass_matrix_diff=worst_m, bias_diff=worst_h, compiled=robot.tree is not None,
                   locked_mimic=len(locked))
        rows.append(row)
    loaded = [r for r in rows if "dof" in r]
    lines = ["# Real URDF files through `ftsolver.from_urdf`", "", f"Command: `{command()}`  ",
             f"example-robot-data {version}, Pinocchio {pin.__version__}; {machine()['cpus']} CPUs.", "",
             f"{len(loaded)} of {len(rows)} files load; on every one, the mass matrix and the bias forces at 3 random "
             f"states differ from Pinocchio's own parse of the file by at most "
             f"{max(r['mass_matrix_diff'] for r in loaded):.1e} and {max(r['bias_diff'] for r in loaded):.1e}. "
             "The refused ones, and why:", "",
             "| file | reason | with repair_inertia=True |", "|---|---|---|"]
    for r in rows:
        if "refused" in r:
            lines.append(f"| {r['file']} | {r['refused'][:160]} | "
                         f"{r.get('with_repair', '-')} |")
    lines += ["", "`bias forces by`: ftsolver's compiled Newton-Euler dynamics (`ftsolver.rigid_body`) or Pinocchio's per-state "
              "RNEA (a joint kind the compiled one does not take, or a joint that moves no mass); `mimic joints "
              "locked`: `<mimic>` joints, locked at their neutral position, and so in Pinocchio's parse compared.", "",
              "| file | joints | max mass-matrix difference | max bias-force difference | bias forces by | "
              "mimic joints locked |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['file']} | {r['dof']} | {r['mass_matrix_diff']:.1e} | {r['bias_diff']:.1e} | "
              f"{'compiled' if r['compiled'] else 'Pinocchio'} | {r['locked_mimic']} |" for r in loaded]
    write_text_atomic(os.path.join(RESULTS, "urdf_files.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(RESULTS, "urdf_files.json"), {"command": command(), "version": version,
                                                                 "rows": rows})
    print("\n".join(lines[:12]))


if __name__ == "__main__":
    main()
