"""The members of stable-baselines3 that are not its public API, in one place.

SB3 saves and loads an agent with pickle (``model.save`` / ``PPO.load``); ftgym's agent format
(:mod:`baselines.agent_io`) and checkpoints need the same pieces without it: the policy's
constructor arguments, the algorithm's optimizer states and tensors, and its count of
gradient updates.  SB3 exposes them only through these underscored members, which its own
``save`` uses.  They exist, with these meanings, in the releases the ``rl`` extra admits
(``stable-baselines3>=2.3,<3``); ``tests/baselines/test_train.py`` checks each on the installed one, so
an upgrade that moves them fails there, by name, rather than in a user's run.
"""

from __future__ import annotations

#: the releases whose members this module reads (the ``rl`` extra's range)
SUPPORTED = ((2, 3), (3, 0))


def torch_save_params(model) -> tuple[list, list]:
    """``(state-dict attribute names, tensor attribute names)`` that SB3's ``save`` writes
    with ``torch.save``: ``BaseAlgorithm._get_torch_save_params``."""
    return model._get_torch_save_params()


def gradient_updates(model) -> int:
    """The algorithm's count of gradient updates so far (``BaseAlgorithm._n_updates``: its
    logger's ``train/n_updates``, and what an off-policy algorithm's schedule counts)."""
    return int(model._n_updates)


def set_gradient_updates(model, n: int) -> None:
    """Restore that count on a resumed run."""
    model._n_updates = int(n)


def constructor_parameters(policy) -> dict:
    """The arguments the policy was built with (``BasePolicy._get_constructor_parameters``,
    what SB3's ``policy.save`` stores), as a new dict."""
    return dict(policy._get_constructor_parameters())


def check_version(version: str) -> None:
    """Raise ``ImportError`` naming the range where SB3's ``version`` is outside it."""
    parts = tuple(int(p) for p in version.split(".")[:2] if p.isdigit())
    lo, hi = SUPPORTED
    if not lo <= parts < hi:
        raise ImportError(f"stable-baselines3 {version}: ftgym reads members of it that are not public API, "
                          f"checked for {lo[0]}.{lo[1]} <= version < {hi[0]}.{hi[1]}; install "
                          "'stable-baselines3>=2.3,<3'.")
