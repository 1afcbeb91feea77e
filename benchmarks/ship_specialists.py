"""Ship the specialists of a sweep on the default instances (``sweeps/specialists_offpolicy.yaml``):
each finished run's chosen model as ``baselines/trained/<env>[__<algo>]`` (``load_trained(env,
algo=algo)``) with its report, the command that trained it (``train.sh``) and its evaluation
(``python -m baselines.evaluate --env ENV --algo ALGO``: ``evaluation.json``, ``episode.png``).
A shipped agent is replaced only by one at least as good on its instance (success, then mean
time / t_opt).

    .venv/bin/python -m benchmarks ship_specialists --out runs/specialists_offpolicy [--spec SWEEP]
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil

from benchmarks._common import ROOT
from ftsolver.io import read_json


def _key(summary):
    s = summary.get("default") or {}
    return (s.get("success_rate") or 0.0, -(s.get("mean_ratio") or float("inf")))


def _prepend_init_recipe(script, init, name):
    """Make ``script`` (a fine-tuning's train.sh, whose ``--init`` names the agent it started
    from) reproducible on its own: first the starting agent's own train.sh into
    ``runs/<name>__init``, then the fine-tuning from that run's chosen model (its ``best/`` where
    the starting agent was its run's best model), since the starting agent's folder may be the
    one this agent replaces."""
    with open(os.path.join(init, "train.sh")) as fh:
        base = "\n".join(ln for ln in fh.read().splitlines() if not ln.startswith("#!") and ln != "set -euo pipefail")
    chosen = str(read_json(os.path.join(init, "report.json")).get("model", "last"))
    first = f"runs/{name}__init"
    base, n = re.subn(r'--out "\$\{1:-[^}"]*\}"', f"--out {first}", base)
    if n != 1:
        raise ValueError(f"{init}/train.sh: no single --out \"${{1:-...}}\" to redirect; write the recipe by hand.")
    with open(script) as fh:
        body = "\n".join(ln for ln in fh.read().splitlines()[1:] if ln != "set -euo pipefail")
    body = body.replace(f"--init {init}", f"--init {first}" + ("/best" if chosen.startswith("best") else ""))
    with open(script, "w") as fh:
        fh.write("#!/usr/bin/env bash\nset -euo pipefail\n"
                 f"# 1. The agent this one was fine-tuned from ({os.path.relpath(init, ROOT)} when it was), "
                 f"trained into {first}:\n{base}\n# 2. The fine-tuning:\n{body}\n")


def main(argv=None):
    from baselines.agent_io import META, WEIGHTS
    from baselines.evaluate import main as evaluate_main
    from baselines.policies import trained_folder
    from baselines.sweep import load_spec

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="the sweep's output folder")
    ap.add_argument("--spec", default=os.path.join(ROOT, "sweeps", "specialists_offpolicy.yaml"))
    args = ap.parse_args(argv)
    spec = load_spec(args.spec)
    ev = spec["evaluation"]
    for run in sorted(os.listdir(os.path.join(args.out, "runs"))):
        folder = os.path.join(args.out, "runs", run)
        rep_path = os.path.join(folder, "report.json")
        if not os.path.exists(rep_path):
            print(f"skipped {run}: not finished")
            continue
        rep = read_json(rep_path)
        if rep.get("env_kwargs"):
            print(f"skipped {run}: not a specialist of the default instance")
            continue
        env_id, algo = rep["env"], rep["algo"]
        dest = trained_folder(env_id, None, algo)
        old = os.path.join(dest, "evaluation.json")
        if os.path.exists(old):
            if _key(read_json(old)["summary"]) > _key(rep["summary"]):
                print(f"kept {os.path.relpath(dest, ROOT)}: better than {run}")
                continue
        tmp = dest + ".tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        os.makedirs(tmp)
        for name in (WEIGHTS, META, "env_kwargs.json", "report.json"):
            shutil.copyfile(os.path.join(folder, name), os.path.join(tmp, name))
        targs = read_json(os.path.join(folder, "args.json"))  # the trial's own settings (a grid's point, not the grid)
        hp = " ".join(shlex.quote(f"{k}={v!r}" if isinstance(v, str) else f"{k}={v}") for k, v in targs["hp"].items())
        steps = targs.get("timesteps")
        budget = ((f"{steps} steps" if steps else "the YAML's steps")
                  + (f" or\n# {targs['time_budget']:g} s of training, whichever ended first" if targs.get("time_budget") else ""))
        with open(os.path.join(tmp, "train.sh"), "w") as fh:
            fh.write(
                "#!/usr/bin/env bash\n"
                f"# The command that produced this agent (run from the repository root): {algo.upper()} with the\n"
                f"# settings of baselines/hyperparams/{algo}.yml + ftgym.yml on the default instance, "
                f"{budget} ({rep['training_steps']} steps here, on one core\n# while another training shared the machine); "
                f"the shipped model is the run's {rep.get('model', 'last')}\n# (sweep {spec.get('name')}).  "
                "Evaluation (evaluation.json, episode.png): .venv/bin/python -m baselines.evaluate "
                f"--env {env_id} --algo {algo}\n"
                "set -euo pipefail\n"
                f".venv/bin/python train.py --env {env_id} --algo {algo} --seed {rep['seed']}"
                + (f" --timesteps {steps}" if steps else "")
                + (f" --time-budget {targs['time_budget']:g}" if targs.get("time_budget") else "")
                + (f" --hp {hp}" if hp else "") + (f" --init {targs['init']}" if targs.get("init") else "") +
                f" \\\n  --eval-freq {ev['eval_freq']} --eval-episodes {ev['eval_episodes']} "
                f"--checkpoint-freq {ev['checkpoint_freq']} --no-progress --out \"${{1:-runs/{os.path.basename(dest)}}}\"\n")
        if targs.get("init"):  # a warm start: the recipe of the agent it started from comes first
            _prepend_init_recipe(os.path.join(tmp, "train.sh"), targs["init"], os.path.basename(dest))
        shutil.rmtree(dest, ignore_errors=True)
        os.replace(tmp, dest)
        evaluate_main(["--env", env_id, "--algo", algo])
        print(f"shipped {os.path.relpath(dest, ROOT)} from {run}")


if __name__ == "__main__":
    main()
