"""A training run's folder: what state it is in, and what a new invocation may do to it.

A folder is *fresh* (missing or empty), *finished* (it holds ``report.json``), *interrupted*
(it holds some of a run's files but no report: checkpoints, a best model, the agent, the
arguments) or *foreign* (it holds files no run writes).  :func:`plan` decides, before
anything is written:

=================  ======================  ==========================  ==========================
folder             (no flag)               ``--resume``                ``--force``
=================  ======================  ==========================  ==========================
fresh              train                   train                       train
finished           refused                 "finished", nothing written  the run's files replaced
interrupted,       refused                 resume from the newest       the run's files replaced
with checkpoints                           readable checkpoint
interrupted,       refused                 refused: nothing to resume   the run's files replaced
best model only                            from, the best model kept
interrupted,       refused                 train (nothing trained       the run's files replaced
arguments only                             was there)
foreign            refused                 refused                     train beside those files
=================  ======================  ==========================  ==========================

``--force`` removes only the names a run writes (:data:`RUN_ENTRIES`), never other files.
While a run trains, :class:`ftsolver.io.FolderLock` holds ``.lock`` in the folder, so a
second run on the same folder is refused instead of writing there too.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass

from ftsolver.io import FolderLock

#: every name a training run writes into its folder
RUN_ENTRIES = ("report.json", "agent.json", "policy.safetensors", "args.json", "env_kwargs.json", "checkpoints",
               "best", "eval", "tb", "episode.png",
               "validation.json", "test.json", "heldout.json", "evaluation.json",
               "train.sh")  # written beside a run by sweeps, the leaderboard and shipping
#: of those, the ones that hold trained work
TRAINED = ("report.json", "agent.json", "policy.safetensors", "checkpoints", "best")
IGNORED = (FolderLock.NAME,)


@dataclass(frozen=True)
class FolderState:
    path: str
    entries: tuple  # the run's own names present
    foreign: tuple  # other names present

    @property
    def fresh(self) -> bool:
        return not self.entries and not self.foreign

    @property
    def finished(self) -> bool:
        return "report.json" in self.entries

    @property
    def trained(self) -> bool:
        return any(n in self.entries for n in TRAINED)

    @property
    def checkpointed(self) -> bool:
        ck = os.path.join(self.path, "checkpoints")
        return os.path.isdir(ck) and any(n.startswith("step_") for n in os.listdir(ck))


def state(path: str) -> FolderState:
    """What ``path`` holds (a missing folder is fresh)."""
    if not os.path.lexists(path):
        return FolderState(path, (), ())
    if not os.path.isdir(path):
        raise ValueError(f"--out {path} is a file, not a folder: choose a folder for the run.")
    names = set(os.listdir(path)) - set(IGNORED)
    return FolderState(path, tuple(n for n in RUN_ENTRIES if n in names),
                       tuple(sorted(n for n in names if n not in RUN_ENTRIES and not n.startswith(".tmp-"))))


def plan(path: str, resume: bool, force: bool) -> str:
    """``"train"``, ``"resume"`` or ``"finished"`` for a run into ``path`` (see the module's
    table); raises ``ValueError`` with what to do where the folder's work would be lost."""
    s = state(path)
    if s.fresh:
        return "train"
    if force:
        return "train"
    if s.foreign and not s.entries:
        raise ValueError(f"--out {path} holds files that are not a training run's ({', '.join(s.foreign[:5])}): "
                         "choose a new or empty folder (or pass --force to train beside them).")
    held = ", ".join(s.entries)
    if s.finished:
        if resume:
            return "finished"
        raise ValueError(f"--out {path} holds a finished run ({held}): choose a new --out, or pass --force to "
                         "replace it.")
    if not resume:
        raise ValueError(f"--out {path} holds an earlier, unfinished run ({held}): pass --resume to continue it, "
                         "--force to replace it, or choose a new --out.")
    if s.checkpointed:
        return "resume"
    if s.trained:
        raise ValueError(f"--resume: {path} holds an interrupted run ({held}) with no checkpoint to resume from; "
                         "pass --force to start it afresh (its best model is then replaced), or copy best/ away.")
    return "train"  # only the arguments of a run that trained nothing


def clear(path: str) -> None:
    """Remove the run's own entries from ``path`` (for ``--force``); other files stay."""
    for n in state(path).entries:
        p = os.path.join(path, n)
        if os.path.isdir(p) and not os.path.islink(p):
            shutil.rmtree(p)
        else:
            os.remove(p)
