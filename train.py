"""Train PPO on an ftgym env and measure it against the optimum.

    python train.py --env ftgym/SlidingMass-v0 [--timesteps N] [--seed S] [--n-envs K]
                    [--config FILE] [--out DIR] [--resume] [--env-kwargs mu=0.3 ...]

Reads the env's hyperparameters from ``baselines/hyperparams/ppo.yml`` (rl-zoo format),
trains on the native vector env (one process, batched physics) with observation
normalization and the potential-based shaping the YAML asks for, evaluates
periodically (deterministic, with the success rate), checkpoints (with the VecNormalize
statistics) so that ``--resume`` continues an interrupted run, and ends with the
comparison: every evaluation episode against its own optimum, written to
``DIR/report.json`` with figures, and printed as a table.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import glob
import json
import os
import re
import sys
import time
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Args:
    env: str = field(default="ftgym/SlidingMass-v0", metadata={"help": "registered env id"})
    timesteps: int | None = field(default=None, metadata={"help": "total env steps (default: n_timesteps of the YAML)"})
    seed: int = field(default=0, metadata={"help": "seed of the training, the envs and the network"})
    n_envs: int | None = field(default=None, metadata={"help": "parallel sub-envs (default: the YAML's n_envs)"})
    config: str = field(default=os.path.join("baselines", "hyperparams", "ppo.yml"),
                        metadata={"help": "hyperparameter file (rl-baselines3-zoo format)"})
    out: str | None = field(default=None, metadata={"help": "run folder (default runs/<env>__ppo__<seed>__<time>)"})
    resume: bool = field(default=False, metadata={"help": "continue from the last checkpoint in --out"})
    env_kwargs: dict = field(default_factory=dict, metadata={"help": "env constructor arguments, as key=value"})
    train_env_kwargs: dict = field(default_factory=dict, metadata={
        "help": "extra env arguments for training only, as key=value (e.g. looser pos_tol/vel_tol: a "
                "curriculum); evaluation and the report use --env-kwargs alone"})
    eval_freq: int = field(default=20_000, metadata={"help": "env steps between periodic evaluations"})
    eval_episodes: int = field(default=5, metadata={"help": "episodes per evaluation and in the final report"})
    random_instances: int = field(default=20, metadata={"help": "seeded random instances in the final report (randomized envs)"})
    checkpoint_freq: int = field(default=50_000, metadata={"help": "env steps between checkpoints"})
    progress: bool = field(default=True, metadata={"help": "show a progress bar"})
    tensorboard: bool = field(default=True, metadata={"help": "write TensorBoard logs to <out>/tb"})


def parse_args(argv=None) -> Args:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    for f in dataclasses.fields(Args):
        name = "--" + f.name.replace("_", "-")
        default = f.default if f.default is not dataclasses.MISSING else None
        if f.type in ("bool", bool):
            ap.add_argument(name, action=argparse.BooleanOptionalAction, default=default, help=f.metadata["help"])
        elif f.name in ("env_kwargs", "train_env_kwargs"):
            ap.add_argument(name, nargs="*", default=[], metavar="KEY=VALUE", help=f.metadata["help"])
        else:
            typ = int if "int" in str(f.type) else str
            ap.add_argument(name, type=typ, default=default, help=f.metadata["help"])
    ns = vars(ap.parse_args(argv))
    for name in ("env_kwargs", "train_env_kwargs"):
        kw = {}
        for item in ns[name]:
            if "=" not in item:
                ap.error(f"--{name.replace('_', '-')} {item!r}: use key=value")
            k, v = item.split("=", 1)
            try:
                kw[k] = ast.literal_eval(v)
            except (ValueError, SyntaxError):
                kw[k] = v
        ns[name] = kw
    return Args(**ns)


def load_hyperparams(path: str, env_id: str) -> dict:
    import yaml

    with open(path) as fh:
        allh = yaml.safe_load(fh)
    if env_id not in allh:
        raise ValueError(f"{path} has no hyperparameters for {env_id!r}; add a section for it.")
    return dict(allh[env_id])


def make_env(env_id: str, n_envs: int, seed: int, env_kwargs: dict, shaping: float, gamma: float,
             normalize: dict | None, training: bool = True, shaping_kind: str = "l1", log_feats: bool = False):
    """The wrapper stack, top to bottom: VecNormalize(VecPotentialShaping(VecMonitor(
    SB3VecEnv(native vector env)))).  Path control of the arm has no native vector env:
    DummyVecEnv of Monitor-wrapped single envs there."""
    import gymnasium as gym
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

    import envs  # noqa: F401
    from baselines.shaping import GOAL_DIMS, GOAL_TOL, VecLogFeatures, VecPotentialShaping
    from envs.vector import SB3VecEnv

    try:
        venv = SB3VecEnv(gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs))
        venv = VecMonitor(venv, info_keywords=("is_success",))
    except ValueError:
        venv = DummyVecEnv([lambda i=i: Monitor(gym.make(env_id, **env_kwargs), info_keywords=("is_success",))
                            for i in range(n_envs)])
    venv.seed(seed)
    if shaping:
        venv = VecPotentialShaping(venv, GOAL_DIMS[env_id], shaping, gamma=1.0, kind=shaping_kind,
                                   tol=GOAL_TOL[env_id])
    if log_feats:
        venv = VecLogFeatures(venv, GOAL_DIMS[env_id], GOAL_TOL[env_id])
    if normalize:
        venv = VecNormalize(venv, gamma=gamma, training=training, **normalize)
    return venv


def _checkpoints(folder):
    found = []
    for p in glob.glob(os.path.join(folder, "checkpoints", "ppo_*_steps.zip")):
        m = re.search(r"ppo_(\d+)_steps\.zip$", p)
        if m:
            found.append((int(m.group(1)), p))
    return sorted(found)


def _save_atomic(model, venv, folder):
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, ".model.tmp.zip")
    model.save(tmp)
    os.replace(tmp, os.path.join(folder, "model.zip"))
    from stable_baselines3.common.vec_env import VecNormalize

    if isinstance(venv, VecNormalize):
        tmp = os.path.join(folder, ".vecnormalize.tmp.pkl")
        venv.save(tmp)
        os.replace(tmp, os.path.join(folder, "vecnormalize.pkl"))


def main(args: Args) -> dict:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from baselines.evaluate import evaluate, plot_episode, table
    from baselines.policies import TrainedPolicy
    from ftsolver._io import write_json_atomic

    torch.set_num_threads(1)
    hp = load_hyperparams(args.config, args.env)
    yaml_envs, yaml_steps = hp.pop("n_envs", 8), hp.pop("n_timesteps", 1e5)
    n_envs = args.n_envs or int(yaml_envs)
    total = int(args.timesteps or float(yaml_steps))
    shaping = float(hp.pop("shaping", 0.0))
    shaping_kind = str(hp.pop("shaping_kind", "l1"))
    use_log_features = bool(hp.pop("log_features", False))
    normalize = hp.pop("normalize", False)
    normalize = ast.literal_eval(normalize) if isinstance(normalize, str) else ({} if normalize else None)
    policy = hp.pop("policy", "MlpPolicy")
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = eval(hp["policy_kwargs"], {"dict": dict})  # the zoo's convention
    gamma = float(hp.get("gamma", 0.99))
    out = args.out or os.path.join("runs", f"{args.env.replace('/', '_')}__ppo__{args.seed}__{int(time.time())}")
    os.makedirs(out, exist_ok=True)
    write_json_atomic(os.path.join(out, "args.json"), dataclasses.asdict(args))
    with open(os.path.join(out, "env_kwargs.json"), "w") as fh:
        json.dump(args.env_kwargs, fh)
    with open(os.path.join(out, "policy.json"), "w") as fh:  # what predict() must do to raw observations
        json.dump({"env": args.env, "log_features": use_log_features}, fh)

    train_kwargs = {**args.env_kwargs, **args.train_env_kwargs}
    venv = make_env(args.env, n_envs, args.seed, train_kwargs, shaping, gamma, normalize, shaping_kind=shaping_kind,
                    log_feats=use_log_features)
    t_start = time.time()
    done_steps = 0
    ckpts = _checkpoints(out) if args.resume else []
    if args.resume and not ckpts:
        print(f"--resume: no checkpoint in {out}/checkpoints, starting afresh", file=sys.stderr)
    if ckpts:
        done_steps, path = ckpts[-1]
        vn = os.path.join(os.path.dirname(path), f"ppo_vecnormalize_{done_steps}_steps.pkl")
        if normalize and os.path.exists(vn):
            venv = VecNormalize.load(vn, venv.venv)
        model = PPO.load(path, env=venv, device="cpu")
        print(f"resumed from {path} ({model.num_timesteps} steps)")
    else:
        model = PPO(policy, venv, seed=args.seed, device="cpu", verbose=0,
                    tensorboard_log=os.path.join(out, "tb") if args.tensorboard else None, **hp)

    # the same wrapper stack as training (SB3 syncs the statistics layer by layer)
    eval_env = make_env(args.env, 1, args.seed + 10_000, train_kwargs, shaping, gamma, normalize, training=False,
                        shaping_kind=shaping_kind, log_feats=use_log_features)
    if isinstance(eval_env, VecNormalize):
        eval_env.norm_reward = False
    callbacks = CallbackList([
        EvalCallback(eval_env, n_eval_episodes=args.eval_episodes, eval_freq=max(1, args.eval_freq // n_envs),
                     deterministic=True, best_model_save_path=None, log_path=os.path.join(out, "eval"), verbose=0),
        CheckpointCallback(save_freq=max(1, args.checkpoint_freq // n_envs), save_path=os.path.join(out, "checkpoints"),
                           name_prefix="ppo", save_vecnormalize=True),
    ])
    remaining = max(0, total - model.num_timesteps)
    if remaining:
        model.learn(remaining, callback=callbacks, progress_bar=args.progress, reset_num_timesteps=not ckpts,
                    tb_log_name="ppo")
    wall = time.time() - t_start
    _save_atomic(model, venv, out)

    obs_rms = venv.obs_rms if isinstance(venv, VecNormalize) else None
    trained = TrainedPolicy(model, None if obs_rms is None else obs_rms.mean, None if obs_rms is None else obs_rms.var,
                            getattr(venv, "clip_obs", 10.0), getattr(venv, "epsilon", 1e-8), args.env_kwargs,
                            args.env if use_log_features else None)
    randomized = bool(args.env_kwargs.get("randomize") or args.env_kwargs.get("task_distribution"))
    ev = evaluate(lambda env: trained, args.env, args.env_kwargs, args.eval_episodes,
                  args.random_instances if randomized else 0)
    first = ev["episodes"][0]
    plot_episode(ev["default_env"], first, os.path.join(out, "episode.png"),
                 title=f"PPO on {args.env}: {first['time']:.4f} s vs optimal {first['t_opt']:.4f} s")
    first.pop("trace", None)
    report = {
        "env": args.env, "env_kwargs": args.env_kwargs, "seed": args.seed,
        "training_steps": int(model.num_timesteps), "wall_time_s": wall,
        "steps_per_s": (model.num_timesteps - done_steps) / wall if wall > 0 else None,
        "t_opt": first["t_opt"], "success_rate": ev["summary"]["default"]["success_rate"],
        "summary": ev["summary"], "episodes": ev["episodes"],
        "hyperparameters": {**hp, "n_envs": n_envs, "shaping": shaping, "shaping_kind": shaping_kind,
                            "log_features": use_log_features, "normalize": normalize, "policy": policy,
                            "policy_kwargs": str(hp.get("policy_kwargs"))},
    }
    write_json_atomic(os.path.join(out, "report.json"), report)
    print(table(ev["summary"], "PPO"))
    print(f"{model.num_timesteps} steps in {wall:.0f} s; report and figures in {out}/")
    return report


if __name__ == "__main__":
    main(parse_args())
