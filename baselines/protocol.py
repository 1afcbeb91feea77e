"""The evaluation protocol: which instances serve which purpose, and how agents rank.

Every env with a task preset draws one instance per ``reset(seed=k)`` (its parameters, its
start, its optimum), so an instance is named by its reset seed.  The seeds are split here and
nowhere else:

============  ==========================  ====================================================
split         reset seeds                 read by
============  ==========================  ====================================================
``train``     0 to 999,999                the training envs (a run of seed ``r`` seeds the
                                          sub-envs of its curriculum stage ``k`` from ``r + k``;
                                          each then draws its instances from its own stream)
``validation`` 1,000,000 to 1,999,999     every choice: a run's model selection (the best
                                          model, the curriculum's advance, best against last),
                                          a sweep's trial scores, which run a leaderboard ships
``test``      2,000,000 to 2,999,999      reporting only: the leaderboard's cells and the
                                          final evaluation of a shipped agent
============  ==========================  ====================================================

Instance ``j`` of a split is ``reset(seed=first_seed + j)`` (:func:`seeds`).  A training env
seeded from the train range draws its first instance from that seed and the rest from the
seed's own random stream, which no seed of the other splits shares.  Every result file says
which split it read (``"split"``).

Ranking (:func:`rank_key`) is one rule for all of them: meeting the preset's target first,
then the success rate, then the mean time over the optimum.
"""

from __future__ import annotations

import gymnasium as gym

SPLITS = {"train": range(0, 1_000_000), "validation": range(1_000_000, 2_000_000),
          "test": range(2_000_000, 3_000_000)}

#: targets per task preset: (least success rate, largest mean time / t_opt) on 100 test
#: instances; None: a specialist on its own default instance
TARGETS = {"chapter": (0.95, 1.10), "workspace": (0.90, 1.15), None: (1.0, 1.03)}


def _split(name: str) -> range:
    if name not in SPLITS:
        raise ValueError(f"split={name!r}: one of {list(SPLITS)}.")
    return SPLITS[name]


def seeds(split: str, n: int, first: int = 0) -> list[int]:
    """The reset seeds of instances ``first .. first + n - 1`` of ``split``."""
    r = _split(split)
    if isinstance(n, bool) or not isinstance(n, int) or n < 0 or first < 0 or first + n > len(r):
        raise ValueError(f"instances {first}..{first + n - 1} of split {split!r}: it has {len(r)}.")
    return [r.start + first + i for i in range(n)]


def first_seed(split: str) -> int:
    return _split(split).start


def split_of(seed: int) -> str:
    """The split a reset seed belongs to."""
    for name, r in SPLITS.items():
        if seed in r:
            return name
    ranges = ", ".join(f"{k}: {v.start}-{v.stop - 1}" for k, v in SPLITS.items())
    raise ValueError(f"reset seed {seed} lies in no split ({ranges}).")


def train_seed(seed: int, span: int = 1) -> int:
    """``seed``, the reset seed of a training vector env whose ``span`` sub-envs take
    ``seed .. seed + span - 1``, refused where any of them would leave the train split."""
    if split_of(int(seed)) != "train" or split_of(int(seed) + int(span) - 1) != "train":
        raise ValueError(f"seed={seed}: a run's training envs take reset seeds {seed} to {seed + span - 1}, which "
                         f"must lie in the train split (0 to {SPLITS['train'].stop - 1}); pass a smaller --seed.")
    return int(seed)


def train_pool(seed: int, n: int) -> list[int]:
    """The reset seeds of the ``n`` training instances of a run of seed ``seed`` that trains on a
    fixed pool (the JAX backend, :mod:`baselines.jax_training`): instances ``seed * n`` to
    ``seed * n + n - 1`` of the train split, wrapped so that they stay inside it."""
    size = len(SPLITS["train"])
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= size:
        raise ValueError(f"a training pool of {n!r} instances: 1 to {size}.")
    return seeds("train", n, (int(seed) * n) % (size - n + 1))


class SeedCycle(gym.Wrapper):
    """An env whose resets without a seed go through ``seeds`` in turn: the fixed instances of
    a model-selection env (SB3's EvalCallback resets without a seed)."""

    def __init__(self, env, seeds):
        super().__init__(env)
        self.seeds = list(seeds)
        if not self.seeds:
            raise ValueError("SeedCycle needs at least one seed.")
        self._next = 0

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seed = self.seeds[self._next % len(self.seeds)]
            self._next += 1
        return self.env.reset(seed=seed, options=options)


def meets_target(preset: str | None, summary: dict) -> bool:
    """Whether an evaluation ``summary`` (``success_rate``, ``mean_ratio``) meets the target of
    ``preset`` (``"chapter"``, ``"workspace"``; ``None`` for a specialist); a preset without a
    target (a dict of ranges) meets none."""
    if not (preset is None or isinstance(preset, str)) or preset not in TARGETS:
        return False
    lo, hi = TARGETS[preset]
    mr = summary.get("mean_ratio")
    return mr is not None and summary.get("success_rate", 0.0) >= lo and mr <= hi


def rank_key(preset: str | None, summary: dict) -> tuple:
    """How agents of a preset rank (model selection, shipping, tables): meeting its target
    first (99 of 100 at 1.07 meets the chapter target, 100 at 1.15 does not), then the
    success rate, then the mean time / t_opt; but where the target is missed and the success
    target met, the time comes before the success rate (99 of 100 at 1.116 before 100 at
    1.177: both above the chapter's 95 %, the first nearer its 1.10)."""
    mr = summary.get("mean_ratio")
    time = -(mr if mr is not None else float("inf"))
    success = summary["success_rate"]
    if meets_target(preset, summary):
        return 2, success, time
    known = preset is None or (isinstance(preset, str) and preset in TARGETS)
    if known and success >= TARGETS[preset][0]:
        return 1, time, success
    return 0, success, time
