"""The evaluation protocol (baselines.protocol): the splits are disjoint and defined in one
place, training and model selection never draw a test instance, and one ranking rule."""

import glob
import io
import os
import tokenize

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_splits_are_disjoint_and_named():
    from baselines import protocol

    ranges = list(protocol.SPLITS.values())
    assert all(a.stop <= b.start for a, b in zip(ranges[:-1], ranges[1:]))
    assert protocol.seeds("test", 3) == [2_000_000, 2_000_001, 2_000_002]
    assert protocol.split_of(protocol.seeds("validation", 1)[0]) == "validation"
    with pytest.raises(ValueError, match="split='heldout'"):
        protocol.seeds("heldout", 1)
    with pytest.raises(ValueError, match="must lie in the train split"):
        protocol.train_seed(999_999, 8)
    assert protocol.train_seed(3, 8) == 3


def _seed_arithmetic(path):
    """Lines of code (strings and comments left out) that name a seed and hold a number of
    100 or more: seeds defined outside the protocol."""
    src = open(path).read()
    by_line = {}
    for t in tokenize.generate_tokens(io.StringIO(src).readline):
        if t.type in (tokenize.NAME, tokenize.NUMBER):
            by_line.setdefault(t.start[0], []).append(t)
    hits = []
    for ln, toks in by_line.items():
        names = [t.string for t in toks if t.type == tokenize.NAME]
        if "default_rng" in names:  # a numpy stream of noise or of random problems, not an env instance
            continue
        if any("seed" in n.lower() for n in names) and any(
                abs(int(t.string.replace("_", ""), 0)) >= 100 for t in toks
                if t.type == tokenize.NUMBER and t.string.replace("_", "").isdigit()):
            hits.append(f"{os.path.relpath(path, ROOT)}:{ln}: {src.splitlines()[ln - 1].strip()}")
        if any(n in ("HELDOUT_SEED", "random_seed") for n in names):
            hits.append(f"{os.path.relpath(path, ROOT)}:{ln}: {src.splitlines()[ln - 1].strip()}")
    return hits


def test_no_seed_arithmetic_outside_the_protocol():
    files = [f for pat in ("baselines/*.py", "envs/*.py", "benchmarks/*.py", "train.py", "demo.py")
             for f in glob.glob(os.path.join(ROOT, pat)) if not f.endswith(os.path.join("baselines", "protocol.py"))]
    assert len(files) > 30
    stray = [h for f in files for h in _seed_arithmetic(f)]
    assert not stray, "\n".join(stray)
    # the scan finds what it looks for
    probe = os.path.join(ROOT, "tests", "_probe_seed.py")
    try:
        with open(probe, "w") as fh:
            fh.write("def f(args):\n    return make(args.seed + 10_000)\n")
        assert len(_seed_arithmetic(probe)) == 1
    finally:
        os.remove(probe)


def _record_instances(monkeypatch):
    """Every instance any ftgym env of this process sets, as its parameter observation."""
    import envs.brachistochrone as b
    import envs.sliding_mass as m
    import envs.two_link as t

    seen = []
    for cls in (m.SlidingMassEnv, t.TwoLinkLineEnv, b.BrachistochroneEnv):
        orig = cls._set_instance

        def hooked(self, *a, _orig=orig, **k):
            out = _orig(self, *a, **k)
            seen.append(np.array(self.param_observation(), float))
            return out

        monkeypatch.setattr(cls, "_set_instance", hooked)
    return seen


@pytest.mark.slow
def test_training_and_model_selection_never_draw_a_test_instance(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    import envs  # noqa: F401
    from baselines import protocol
    from baselines.training import Args, main

    kw = {"task_distribution": "chapter", "observe_params": True}

    def params(seeds):
        env = gym.make("ftgym/SlidingMass-v0", **kw).unwrapped
        out = []
        for sd in seeds:
            env.reset(seed=sd)
            out.append(np.array(env.param_observation(), float))
        return np.array(out)

    test = params(protocol.seeds("test", 200))
    validation = params(protocol.seeds("validation", 3))
    seen = _record_instances(monkeypatch)
    main(Args(env="ftgym/SlidingMass-v0", timesteps=1024, out=str(tmp_path / "run"), env_kwargs=kw,
              eval_freq=256, eval_episodes=3, random_instances=3, checkpoint_freq=100_000, progress=False,
              tensorboard=False, hp={"n_steps": 32, "n_envs": 4, "curriculum": [3, 1]}))
    seen = np.array(seen)
    assert len(seen) > 30  # training episodes, model selection and the final evaluation

    def contains(pool, x):
        return bool(np.any(np.all(np.isclose(pool, x, rtol=1e-12, atol=0.0), axis=1)))

    assert not any(contains(seen, x) for x in test)
    assert all(contains(seen, x) for x in validation)  # the recorder sees the model selection


def test_one_ranking_rule():
    from baselines import evaluate, protocol

    assert evaluate.rank_key is protocol.rank_key and evaluate.TARGETS is protocol.TARGETS
    met = {"success_rate": 0.99, "mean_ratio": 1.07}
    faster_but_missed = {"success_rate": 0.94, "mean_ratio": 1.01}
    assert protocol.rank_key("chapter", met) > protocol.rank_key("chapter", faster_but_missed)


def test_the_random_variant_loads_the_chapter_agent_with_a_warning():
    pytest.importorskip("stable_baselines3")
    from baselines.policies import load_trained

    with pytest.warns(DeprecationWarning, match='variant="chapter"'):
        pol = load_trained("ftgym/SlidingMass-v0", "random")
    assert pol.env_kwargs.get("task_distribution") == "chapter"
