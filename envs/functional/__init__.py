"""The three environments as pure JAX functions (gymnax's interface), for training on JAX.

``make(env_id, **env_kwargs)`` returns ``(env, params)``: ``env.reset(key, params)`` and
``env.step(key, state, action, params)`` are pure, jit- and vmap-able, and auto-reset as in
gymnax; ``params`` holds the instances the env draws from (a pool, see :func:`make`).  Each
env is an independent JAX implementation of its Gymnasium env's physics, observation,
success, failure and reward (``envs.functional.mass``, ``.two_link``, ``.bead``), over the
same instance rows (the Gymnasium env's ``param_row()``); ``tests/envs/test_functional.py`` holds
the two equal step for step in float64.  Run with ``jax.config.update("jax_enable_x64",
True)`` for that precision (the default float32 steps the same equations at single
precision).

Needs the ``jax`` extra: ``pip install 'ftgym[jax]'``.
"""

from __future__ import annotations

from .env import FunctionalEnv, Instances, State, make, instances

__all__ = ["FunctionalEnv", "Instances", "State", "make", "instances"]
