"""Write the documentation's results page, ``docs/results.md``, from the committed results,
and splice its headline table into README.md between the headline markers.

    .venv/bin/python -m benchmarks update_docs

Reads ``results/`` (its Markdown tables and JSON files) and the shipped agents'
``evaluation.json``; no number of the page or of the README's headline is typed by hand.
Figures are linked through ``docs/data``, a link to ``results/``.
"""

from __future__ import annotations

import json
import os
import re

import numpy as np

from benchmarks._common import RESULTS, ROOT

from ftsolver.io import write_text_atomic

START, END = "<!-- headline:start -->", "<!-- headline:end -->"
PAGE = os.path.join(ROOT, "docs", "results.md")


def _section(name: str, title: str) -> list:
    """``### title`` and the body of ``results/<name>.md`` (without its heading line), if it exists."""
    path = os.path.join(RESULTS, name + ".md")
    if not os.path.exists(path):
        return []
    with open(path) as fh:
        body = fh.read().split("\n", 2)[2].strip()
    # the file's own sub-headings ("## ...") sit under this "##" on the page
    body = re.sub(r"^(#+) ", lambda m: "#" * (len(m.group(1)) + 1) + " ", body, flags=re.M)
    # its figures, relative to its folder under results/, through docs/data
    folder = os.path.dirname(name)
    body = re.sub(r"!\[([^\]]*)\]\((?!https?:|data/)([^)]+)\)",
                  lambda m: f"![{m.group(1)}](data/{os.path.normpath(os.path.join(folder, m.group(2)))})", body)
    return ["", f"## {title}", "", body]


def _target_words(preset) -> str:
    """The generalist target of a task preset (``None``: a specialist), from
    :data:`baselines.evaluate.TARGETS`: ``">= 0.95, <= 1.10"``, ``"<= 1.03"``."""
    from baselines.evaluate import TARGETS

    lo, hi = TARGETS[preset]
    return f"<= {hi:g}" if preset is None else f">= {lo:.2f}, <= {hi:.2f}"


def meets(preset: str | None, summary: dict) -> bool:
    """The generalist target for a shipped agent's summary (:func:`baselines.evaluate.meets_target`)."""
    from baselines.evaluate import meets_target

    return meets_target(preset, summary)


def _targets_table(cells: dict) -> list:
    """One row per generalist target: the best shipped agent for it and whether it is met."""
    from baselines.evaluate import rank_key

    rows = []
    order = [("specialist", None), ("chapter", "chapter"), ("workspace", "workspace")]
    for env_id in sorted({k[0] for k in cells}):
        for name, preset in order:
            cands = cells.get((env_id, name), [])
            if not cands:
                continue
            best = max(cands, key=lambda c: rank_key(preset, c["summary"]))
            sm = best["summary"]
            target = _target_words(preset) + (" on the default instance" if preset is None
                                              else " on 100 test instances")
            mr = "-" if sm["mean_ratio"] is None else f"{sm['mean_ratio']:.4f}"
            rows.append(f"| {env_id} | {name} | {target} | {best['label']} | {sm['success_rate']:.2f} | {mr} | "
                        f"{'met' if meets(preset, sm) else '**missed**'} |")
    return ["", "## Agents against their targets (from the shipped agents below)", "",
            "| env | agent | target (success, mean time/t_opt) | best shipped | success | mean time/t_opt | |",
            "|---|---|---|---|---:|---:|---|", *rows, "",
            "Best shipped: over every algorithm and action space (the arm's path control counts), trained "
            "in at most 30 minutes each."]


def _oracle_env_targets() -> list:
    """The oracle's and the envs' targets, each against the committed result that measures it
    (benchmark, oracle_noise, noise_bound, env_speed); [] if one of those is missing."""
    import json

    def load(name):
        path = os.path.join(RESULTS, name + ".json")
        return json.load(open(path)) if os.path.exists(path) else None

    bench, noise, bound, speed = (load(n) for n in ("benchmark", "oracle_noise", "noise_bound", "env_speed"))
    if None in (bench, noise, bound, speed):
        return []
    verdict = lambda ok: "met" if ok else "**missed**"  # noqa: E731
    short = lambda env, kw: env.split("/")[-1] + ("" if kw in ("{}", {}) else f" {kw}")  # noqa: E731
    rows = []
    for r in bench["rows"]:
        if r["policy"] == "oracle" and r["instances"] in ("chapter", "workspace"):
            rows.append(f"| clean: success 100 %, every episode <= t_opt + 2 dt | {short(r['env'], r['kwargs'])} | "
                        f"{r['instances']} | success {r['success_rate']:.2f}, within {r['within_2dt']:.2f} | "
                        f"{verdict(r['success_rate'] == 1.0 and r['within_2dt'] == 1.0)} |")
    for r in noise["rows"]:
        if r["oracle"] != "{}":
            continue
        extra, ok = "", r["success_noisy"] == 1.0 and r["mean_loss"] <= 0.03
        if r["env"].endswith("SlidingMass-v0") and r["preset"] in bound["summary"]:
            b = bound["summary"][r["preset"]]
            extra = (f"; lower bound for every policy {100 * b['bound_loss']:+.2f} % "
                     f"[{100 * b['bound_ci'][0]:+.2f}, {100 * b['bound_ci'][1]:+.2f}]"
                     + (": out of reach" if b["target_infeasible"] else ""))
        rows.append(f"| 5 % action noise: success 100 %, mean loss <= 3 % | {short(r['env'], r['kwargs'])} | "
                    f"{r['preset']} | success {r['success_noisy']:.2f}, loss {100 * r['mean_loss']:+.2f} %{extra} | "
                    f"{verdict(ok)} |")
    for r in speed["rows"]:
        if "ratio" in r:
            rows.append(f"| single env at least its Gymnasium peer | {short(r['env'], '{}')} | - | "
                        f"{r['ratio']:.2f}x {r['peer']} | {verdict(r['ratio'] >= 1.0)} |")
        elif "speedup_1024" in r:
            rows.append(f"| native vector env >= 20x per env at 1024 | {short(r['env'], '{}')} | - | "
                        f"{r['speedup_1024']:.1f}x | {verdict(r['speedup_1024'] >= 20.0)} |")
    return ["", "## The oracle and the envs against their targets (from `results/benchmark.md`, `oracle_noise.md`, "
            "`noise_bound.md`, `env_speed.md`)", "", "| target | env | preset | measured | |", "|---|---|---|---|---|", *rows]


def _ppo_sections():
    """The shipped agents (their evaluation.json and report.json), the study, the profile."""
    from baselines.evaluate import instance_kwargs
    from baselines.policies import shipped_agents

    out = []
    rows = []
    cells = {}  # (env, specialist | chapter | workspace) -> candidates for the targets table
    for ag in shipped_agents():
        ev_path = os.path.join(ag["folder"], "evaluation.json")
        if not os.path.exists(ev_path):
            continue
        ev = json.load(open(ev_path))
        rep_path = os.path.join(ag["folder"], "report.json")
        rep = json.load(open(rep_path)) if os.path.exists(rep_path) else {}
        env_id, variant, algo = ag["env"], ag["variant"], ag["algo"].upper()
        own = {k: v for k, v in instance_kwargs(rep.get("env_kwargs", {})).items() if k != "observe_params"}
        own_label = ", ".join(f"{k}={v}" for k, v in own.items()) or "default"
        preset = (rep.get("env_kwargs") or {}).get("task_distribution")
        if preset:
            label = f"the {preset} preset"
        elif variant == "random":
            label = "randomized instances"
        else:
            label = f"instance {own_label}"
        generalist = bool(preset) or variant == "random"
        for case, summ in ev.get("cases", {"default": ev["summary"]}).items():
            for kind, s in summ.items():
                mr = "-" if s["mean_ratio"] is None else f"{s['mean_ratio']:.3f}"
                wr = "-" if s["worst_ratio"] is None else f"{s['worst_ratio']:.3f}"
                steps = rep.get("training_steps")
                wall = rep.get("wall_time_s")
                played = ("test" if preset else kind) if kind == "random" else kind
                own_case = case == "default" and kind == "default" and not generalist
                if preset:
                    target = _target_words(preset) if preset in ("chapter", "workspace") else "-"
                else:
                    target = _target_words(None) if own_case else "-"
                within = wall is None or wall <= 30.5 * 60
                if within and ((preset and case == "default" and kind == "random") or own_case) and \
                        (preset or not own) and preset in (None, "chapter", "workspace"):
                    ctl = f", {own_label}" if own and preset else ""
                    cells.setdefault((env_id, preset or "specialist"), []).append(
                        {"summary": s, "label": f"{algo}{ctl}"})
                rows.append(f"| {env_id} | {algo} | {label} | {own_label if case == 'default' else case} | {played} | "
                            f"{s['episodes']} | {s['success_rate']:.2f} | {mr} | {wr} | {target} | "
                            f"{'-' if steps is None else f'{steps / 1e6:.2f}M'} | "
                            f"{'-' if wall is None else f'{wall / 60:.1f} min'} | {rep.get('model', '-')} |")
    if rows:
        out += _targets_table(cells)
        out += ["", "## Shipped agents (from `baselines/trained/*/evaluation.json`)", "",
                "| env | algorithm | trained on | played on | instances | episodes | success | mean time/t_opt | worst | target | steps | wall | shipped model |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|", *rows,
                "", "`wall`: the whole training run, measured while other trainings shared the two cores; "
                "`shipped model`: the run's best on the task (evaluated every `--eval-freq` steps) or its last. "
                "The preset agents were chosen among the runs of the leaderboard and of `sweeps/generalists*.yaml` "
                "(`python -m benchmarks leaderboard --out DIR --spec SWEEP --stage ship`; each agent's train.sh says which) "
                "and are played here on the first 100 instances of the test split (`baselines.protocol`; "
                "`python -m baselines.evaluate --env ENV --variant PRESET --algo ALGO`), which no choice read. "
                "(Those choices were made on the instances then held out, reset seeds 10000 and up, before the "
                "protocol split validation from test: the test numbers here are the first on instances nobody "
                "chose on.)"]
    for name, title in (("ppo_study", "What makes PPO good here (from `results/ppo_study.md`)"),
                        ("ppo_seeds", "The shipped recipes over training seeds (from `results/ppo_seeds.md`)"),
                        ("train_profile", "PPO training throughput (from `results/train_profile.md`)")):
        out += _section(name, title)
    return out


def headline(sections: list | None = None) -> list:
    """The README's headline: the solver against toppra (the 2R arm at 200 segments, real URDF
    arms per arm and path kind) and the best shipped agent of every target (its table read
    from ``sections``, :func:`_ppo_sections`' lines, made here where not given)."""
    out = ["| solver, against toppra's fastest configuration | time, ftsolver [ms] | toppra / ftsolver | "
           "relative error of t_f |", "|---|---:|---:|---:|"]
    speed = json.load(open(os.path.join(RESULTS, "speed.json")))
    r = next(r for r in speed["rows"] if r["N"] == 200)
    out.append(f"| 2R arm (Example 385), 200 segments, toppra at equal N | {1e3 * r['ftsolver_s']:.2f} | "
               f"{r['speedup_equal_N']:.2f}x | {r['ftsolver_rel_error']:+.1e} (toppra {r['toppra_rel_error']:+.1e}) |")
    urdf = json.load(open(os.path.join(RESULTS, "urdf_speed.json")))
    groups: dict = {}
    for r in urdf["rows"]:
        if "skipped" in r:
            continue
        groups.setdefault((r.get("family", "torque"), r["kind"]), []).append(r)
    arms = sorted({r["arm"] for r in urdf["rows"]})
    for (family, kind), rows in groups.items():
        t = float(np.median([r["ftsolver_s"] for r in rows]))
        q = [r["ratio"] for r in rows]
        e = max(abs(r["rel_error"]) for r in rows)
        limits = "torques alone" if family == "torque" else "torques, URDF joint speeds, joint accelerations"
        out.append(f"| {len(arms)} URDF arms ({', '.join(arms)}), {len(rows)} random {kind}s, 200 segments, {limits} "
                   f"| {1e3 * t:.1f} (median) | {min(q):.2f}-{max(q):.2f}x (median {np.median(q):.2f}x) | "
                   f"<= {e:.1e} against toppra converged |")
    out += ["", "(`results/speed.md`, `results/urdf_speed.md`: below 1x toppra is the faster.)", ""]
    lines = _ppo_sections() if sections is None else sections
    i = next(k for k, ln in enumerate(lines) if ln.startswith("## Agents against their targets"))
    table = []
    for ln in lines[i + 2:]:
        if not ln.startswith("|"):
            break
        table.append(ln)
    return out + table + ["", "(The shipped agents on the first 100 instances of the test split, "
                          "`docs/results.md`.)"]


def main():
    out = []
    demo = json.load(open(os.path.join(RESULTS, "demo", "demo.json")))
    out += ["## The book's examples (`make demo`)", "",
            "| problem | t_f [s] | solved |", "|---|---|---|"]
    out += [f"| {k} | {v['t_f']:.6f} | {'yes' if v['success'] else 'no: ' + v.get('message', '')} |"
            for k, v in demo["solver"].items()]
    out += ["", "## The environments played by `OraclePolicy` (`make demo`)", "",
            "| env (default instance) | time [s] | t_opt [s] | time / t_opt |", "|---|---|---|---|"]
    out += [f"| {k} | {v['time']:.4f} | {v['t_opt']:.4f} | {v['ratio']:.4f} |" for k, v in demo["oracle_envs"].items()]
    conv = json.load(open(os.path.join(RESULTS, "convergence.json")))
    Ns = conv["segments"]
    i200 = Ns.index(200)
    out += ["", "## Accuracy at 200 segments (from `results/convergence.md`)", "",
            "| example | reference | default (segment) | chapter stencil (eq. 14.77) |", "|---|---|---|---|"]
    for name, r in conv["cases"].items():
        st = r["stencils"]
        if "segment" in st:
            out.append(f"| {name} | {r['reference_kind'].split(' (')[0]} | {st['segment']['rel_error'][i200]:+.1e} "
                       f"| {st['chapter']['rel_error'][i200]:+.1e} |")
        else:
            g = st["graded grid"]
            u = st["uniform grid"]
            k = g["N"].index(100)
            out.append(f"| {name}, 100 segments | {r['reference_kind'].split(' (')[0]} | {g['rel_error'][k]:+.1e} (graded grid) "
                       f"| {u['rel_error'][k]:+.1e} (uniform grid) |")
    out += _oracle_env_targets()
    for name, title in (
            ("speed", "Speed and accuracy against toppra's fastest configuration (from `results/speed.md`)"),
            ("oracle_truth", "Is the oracle exact beyond the chapter? (from `results/oracle_truth.md`)"),
            ("oracle_truth_seed20261222/oracle_truth", "The same on a fresh draw, seed 20261222 (from "
             "`results/oracle_truth_seed20261222/oracle_truth.md`)"),
            ("oracle_truth_seed7022/oracle_truth", "A third draw, seed 7022, after the halving of large bulges (from "
             "`results/oracle_truth_seed7022/oracle_truth.md`)"),
            ("oracle_truth_seed20261224/oracle_truth", "A fourth draw, seed 20261224, after the passes' warm start "
             "(from `results/oracle_truth_seed20261224/oracle_truth.md`)"),
            ("urdf_speed", "Real URDF arms against toppra (from `results/urdf_speed.md`)"),
            ("urdf_convergence", "Convergence on real URDF arms (from `results/urdf_convergence.md`)"),
            ("urdf_files", "Every URDF of example-robot-data through `from_urdf` (from `results/urdf_files.md`)"),
            ("brachistochrone_cost", "Brachistochrone cost (from `results/brachistochrone_cost.md`)"),
            ("leaderboard", "Leaderboard: PPO, SAC and TD3 generalists against the optimum (from `results/leaderboard.md`)"),
            ("failure_modes", "How the shipped generalists fail (from `results/failure_modes.md`)"),
            ("benchmark", "Policies against the optimum (from `results/benchmark.md`)"),
            ("oracle_unseen", "The closed-loop oracle on instances nobody tuned it on (from `results/oracle_unseen.md`)"),
            ("oracle_noise", "The oracle under action noise (from `results/oracle_noise.md`)"),
            ("noise_floor", "What the last step allows under action noise (from `results/noise_floor.md`)"),
            ("noise_bound", "The mass under action noise: a lower bound for every policy (from `results/noise_bound.md`)"),
            ("noise_bound_goal10", "The same with goal tolerances ten times wider (from `results/noise_bound_goal10.md`)")):
        out += _section(name, title)
        if name == "leaderboard" and os.path.exists(os.path.join(RESULTS, "leaderboard_profiles.png")):
            out += ["", "![performance profiles](data/leaderboard_profiles.png)"]
    sections = _ppo_sections()  # every shipped agent's files, read once for the page and the headline
    out += sections
    out += _section("jax_speed", "Training on JAX against SB3 (from `results/jax_speed.md`)")
    import glob

    for f in sorted(glob.glob(os.path.join(RESULTS, "jax_curves_*.md"))):
        name = os.path.splitext(os.path.basename(f))[0]
        env = name[len("jax_curves_"):]
        out += _section(name, f"Learning alike on both backends: {env} (from `results/{name}.md`)")
    out += _section("env_speed", "Environment speed (from `results/env_speed.md`)")
    out += _section("robot_oracle", "RobotPath-v0: the oracle against the optimum (from `results/robot_oracle.md`)")
    out += _section("robot_env_speed", "RobotPath-v0's speed (from `results/robot_env_speed.md`)")
    page = ["# Results", "",
            "Every table on this page is generated from the committed files under `results/` (and the shipped "
            "agents' `evaluation.json`) by `benchmarks/update_docs.py`; each file names the command that made it.",
            "", "## Headline (as in the README)", "", *headline(sections), *out]
    write_text_atomic(PAGE, "\n".join(page).rstrip() + "\n")
    readme_path = os.path.join(ROOT, "README.md")
    text = open(readme_path).read()
    block = START + "\n" + "\n".join(headline(sections)) + "\n" + END
    text = re.sub(re.escape(START) + ".*?" + re.escape(END), lambda m: block, text, flags=re.S)
    write_text_atomic(readme_path, text)
    print("docs/results.md written, README.md's headline updated")


if __name__ == "__main__":
    main()
