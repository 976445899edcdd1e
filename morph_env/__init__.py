"""Gymnasium environments of shape-morphing gel/SMP structures over the numba ROM.

``import morph_env`` registers ``morph_env/Bend-v0``, ``morph_env/Curl-v0`` and
``morph_env/Grasp-v0`` (each with a ``vector_entry_point`` for batched stepping).
"""
from gymnasium.envs.registration import register, registry

from .bend import BendEnv
from .curl import CurlEnv
from .grasp import GraspEnv

__all__ = ["BendEnv", "CurlEnv", "GraspEnv"]

for _name, _cls in (("Bend", "BendEnv"), ("Curl", "CurlEnv"), ("Grasp", "GraspEnv")):
    _id = f"morph_env/{_name}-v0"
    if _id not in registry:
        register(id=_id, entry_point=f"morph_env.{_name.lower()}:{_cls}",
                 vector_entry_point=f"morph_env.vector:{_cls[:-3]}VectorEnv",
                 max_episode_steps=40)
