"""Gymnasium environments for bounded-force, rest-to-rest, minimum-time tasks.

Importing this package registers:

* ``ftgym/SlidingMass-v0``   (:class:`envs.sliding_mass.SlidingMassEnv`)
* ``ftgym/TwoLinkLine-v0``   (:class:`envs.two_link.TwoLinkLineEnv`)
* ``ftgym/Brachistochrone-v0`` (:class:`envs.brachistochrone.BrachistochroneEnv`)
* ``ftgym/RobotPath-v0``     (:class:`envs.robot_path.RobotPathEnv`: a URDF arm; not among
  ``ENV_IDS``, the benchmark's three)

``gym.make("envs:ftgym/SlidingMass-v0")`` imports and registers in one go;
``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` gives the
native batched version (:mod:`envs.vector`), ``baselines.vec_env.SB3VecEnv`` adapts it to SB3.  Every env
knows its optimum: ``env.unwrapped.optimal()`` (ftsolver).
"""

import os as _os

from gymnasium.envs.registration import register, registry

import ftsolver as _ftsolver

# the envs' compiled steps call ftsolver's model kernels: their numba caches go stale with either
_ftsolver.drop_stale_kernel_caches(_os.path.dirname(_os.path.abspath(__file__)),
                                   _os.path.dirname(_os.path.abspath(_ftsolver.__file__)))

ENV_IDS = ("ftgym/SlidingMass-v0", "ftgym/TwoLinkLine-v0", "ftgym/Brachistochrone-v0")

_SPECS = {
    "ftgym/SlidingMass-v0": ("envs.sliding_mass:SlidingMassEnv", "envs.vector:SlidingMassVectorEnv", 500),
    "ftgym/TwoLinkLine-v0": ("envs.two_link:TwoLinkLineEnv", "envs.vector:TwoLinkLineVectorEnv", 400),
    "ftgym/Brachistochrone-v0": ("envs.brachistochrone:BrachistochroneEnv", "envs.vector:BrachistochroneVectorEnv", 300),
}

for _id, (_entry, _vec, _steps) in _SPECS.items():
    if _id not in registry:
        register(id=_id, entry_point=_entry, vector_entry_point=_vec, max_episode_steps=_steps)

# a URDF arm on a joint-space line (not among ENV_IDS, the benchmark's three)
if "ftgym/RobotPath-v0" not in registry:
    register(id="ftgym/RobotPath-v0", entry_point="envs.robot_path:RobotPathEnv",
             vector_entry_point="envs.vector:RobotPathVectorEnv", max_episode_steps=600)

from .wrappers import ActionNoise  # noqa: E402

__all__ = ["ENV_IDS", "ActionNoise"]
