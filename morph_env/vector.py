"""Batched vector envs: N copies stepped in one numba call, with next-step autoreset.

Sub-env i draws from its own generator seeded ``seed + i`` (as ``SyncVectorEnv``
seeds its sub-envs), so ``BendVectorEnv(num_envs=N).reset(seed=s)`` reproduces N
single ``Bend-v0`` envs reset with seeds s, s+1, ..., step for step.
"""
from __future__ import annotations

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .core import EnvCore


class MorphVectorEnv(VectorEnv):
    """Vector version of a ``MorphEnv`` class (``env_cls``) over one batched ROM."""

    env_cls = None
    metadata = {"render_modes": ["rgb_array"], "render_fps": 4,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, max_episode_steps: int = 40, render_mode=None,
                 parallel: bool = False, **kwargs):
        """``parallel=True`` splits the batch over numba's threads (bit-identical)."""
        proto = self.env_cls(render_mode=None, **kwargs)
        self.proto = proto
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        c = proto.core
        self.core = EnvCore(proto.scene, proto.task, batch_size=self.num_envs,
                            control_interval_s=c.dt, ranges=proto.ranges,
                            tau_gel_s=kwargs.get("tau_gel_s"),
                            tau_thermal_s=kwargs.get("tau_thermal_s", 0.0),
                            elements_per_unit=kwargs.get("elements_per_unit", 1),
                            stimulus_cost=c.stimulus_cost,
                            time_horizon_steps=proto.time_horizon_steps,
                            parallel=parallel, section_law=proto.section_law)
        self.obs_mode = proto.obs_mode
        self.single_action_space = proto.action_space
        self.single_observation_space = proto.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs = [None] * self.num_envs
        self._prev_done = np.zeros(self.num_envs, dtype=bool)

    def _obs(self):
        if self.obs_mode == "dict":
            return self.core.observation()
        return self.core.observation_array().astype(np.float32)

    def reset(self, *, seed=None, options=None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
        self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self.core.reset(np.arange(self.num_envs), self._rngs)
        self._prev_done[:] = False
        return self._obs(), {}

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        redo = np.flatnonzero(self._prev_done)
        active = ~self._prev_done
        reward, success, failed, terms, _status = self.core.step(a, active)
        self.core.reset(redo, self._rngs)
        truncated = (failed | (self.core.steps >= self.max_episode_steps)) & active
        terminated = success & active
        reward = np.where(active, reward, 0.0).astype(np.float64)
        self._prev_done = terminated | truncated
        info = {k: np.where(active, v, 0.0) for k, v in terms.items()}
        info["is_success"] = terminated.copy()
        return self._obs(), reward, terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import render_frame
        frames = []
        for i in range(min(self.num_envs, 4)):
            frames.append(render_frame(**self._render_args(i)))
        return frames

    def _render_args(self, i):
        c, r, m = self.core, self.proto.ranges, self.core.model
        cl = np.stack([m.centerline_mm(rod)[i] for rod in range(m.n_rods)])
        pH_n = (c.pH[i] - r.pH_min) / (r.pH_max - r.pH_min)
        W = self.proto._seg_w
        return dict(centerlines=cl, width_mm=self.proto.scene.D_mm * self.proto.scene.Lh,
                    zone_values=np.clip(W @ pH_n, 0, 1), temperatures_K=W @ c.T[i])


class BendVectorEnv(MorphVectorEnv):
    from .bend import BendEnv as env_cls


class CurlVectorEnv(MorphVectorEnv):
    from .curl import CurlEnv as env_cls


class GraspVectorEnv(MorphVectorEnv):
    from .grasp import GraspEnv as env_cls
