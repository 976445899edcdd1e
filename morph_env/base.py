"""Common Gymnasium plumbing of the morph_env environments (spaces, reset, step, render)."""
from __future__ import annotations

import numpy as np
import gymnasium as gym
from gymnasium import spaces

from solver._validate import check_choice, check_int, check_scalar
from solver.rom.model import SECTION_LAWS

from .core import OBS_CLIP, OBS_ORDER, EnvCore
from .presets import SECTION_LAW
from .stimulus import StimulusRanges


class MorphEnv(gym.Env):
    """Base class: a scene, a task and the ROM stepped one control interval per step."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 4}

    def __init__(self, scene, task_factory, *, control_interval_s: float,
                 pH_range=(2.0, 8.0), T_range_K=(295.0, 360.0), max_dpH_per_step=np.inf,
                 max_dT_K_per_step=np.inf, tau_gel_s=None, tau_thermal_s=0.0,
                 stimulus_cost=0.02, obs_mode="box", time_horizon_steps=40,
                 render_mode=None, elements_per_unit=1, section_law=SECTION_LAW):
        check_choice("obs_mode", obs_mode, ("box", "dict"))
        check_choice("render_mode", render_mode, (None, "rgb_array", "human"))
        check_scalar("control_interval_s", control_interval_s, 0.0, 1e8, lo_open=True)
        # the time observation counts steps against a fixed horizon; episode length
        # itself is the TimeLimit wrapper's (max_episode_steps of gym.make)
        self.time_horizon_steps = check_int("time_horizon_steps", time_horizon_steps, 1, 10**7)
        self.ranges = StimulusRanges(float(pH_range[0]), float(pH_range[1]),
                                     float(T_range_K[0]), float(T_range_K[1]),
                                     float(max_dpH_per_step), float(max_dT_K_per_step))
        self.scene = scene
        self.section_law = check_choice("section_law", section_law, SECTION_LAWS)
        self.task = task_factory(scene, self.ranges, self.section_law)
        self.core = EnvCore(scene, self.task, batch_size=1,
                            control_interval_s=control_interval_s, ranges=self.ranges,
                            tau_gel_s=tau_gel_s, tau_thermal_s=tau_thermal_s,
                            elements_per_unit=elements_per_unit, stimulus_cost=stimulus_cost,
                            time_horizon_steps=self.time_horizon_steps,
                            section_law=self.section_law)
        self.obs_mode = obs_mode
        self.render_mode = render_mode
        nz = scene.n_zones
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2 * nz,), dtype=np.float32)
        self._obs_sizes = dict(self.core.sizes)
        if obs_mode == "dict":
            self.observation_space = spaces.Dict({
                k: spaces.Box(-OBS_CLIP, OBS_CLIP, shape=(n,), dtype=np.float32)
                for k, n in self._obs_sizes.items()})
        else:
            n = sum(self._obs_sizes.values())
            self.observation_space = spaces.Box(-OBS_CLIP, OBS_CLIP, shape=(n,), dtype=np.float32)
        self._limits = None
        # (R, Lv, n_zones) averaging weights: each rod segment (layer) shows the mean
        # stimulus of its cells' zones when drawn
        R = max(1, len(scene.fingers))
        self._seg_w = np.zeros((R, scene.Lv, nz))
        for cl in scene.cells:
            self._seg_w[cl.finger, cl.layer, cl.zone] += 1.0
        self._seg_w /= np.maximum(self._seg_w.sum(axis=2, keepdims=True), 1.0)

    # ------------------------------------------------------------------ helpers
    def _obs(self):
        if self.obs_mode == "dict":
            parts = self.core.observation()
            return {k: parts[k][0] for k in OBS_ORDER}
        return self.core.observation_array()[0].astype(np.float32)

    def _info(self, terms=None, status=None):
        c = self.core
        info = {"pH": c.pH[0].copy(), "T_K": c.T[0].copy(), "target": c.targets[0].copy(),
                "locked": bool(c._locked[0]), "time_s": float(c.model._t[0]),
                "tip_position_mm": c.tip[0].copy()}
        info.update(self.task_info())
        if terms is not None:
            info.update({k: float(v[0]) for k, v in terms.items()})
        if status is not None:
            info["solver_converged"] = bool(status[0])
            info["solver_iterations"] = int(c._iters[0])
        return info

    def task_info(self) -> dict:
        return {}

    # ------------------------------------------------------------------ API
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.core.reset(np.array([0]), [self.np_random])
        return self._obs(), self._info()

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(1, -1)
        if a.shape[1] != self.action_space.shape[0]:
            raise ValueError(f"action has {a.shape[1]} entries; expected "
                             f"{self.action_space.shape[0]} (pH then T per zone)")
        reward, success, failed, terms, status = self.core.step(a, np.array([True]))
        terminated = bool(success[0])
        truncated = bool(failed[0])
        info = self._info(terms, status)
        info["is_success"] = terminated
        if truncated:
            info["solver_failure_message"] = ("the ROM step did not converge after cut-backs; "
                                              "state kept at the last converged step")
        if self.render_mode == "human":
            self.render()
        return self._obs(), float(reward[0]), terminated, truncated, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from .render import render_frame, show_frame
        frame = render_frame(**self.render_args())
        if self.render_mode == "human":
            show_frame(frame)
            return None
        return frame

    def render_args(self) -> dict:
        c, r, m = self.core, self.ranges, self.core.model
        cl = np.stack([m.centerline_mm(rod)[0] for rod in range(m.n_rods)])
        pH_n = (c.pH[0] - r.pH_min) / (r.pH_max - r.pH_min)
        if self._limits is None:
            from .render import fixed_limits
            sc = self.scene
            reach = sc.length_mm + (max(np.linalg.norm(f.base_mm) for f in sc.fingers)
                                    if sc.fingers else 0.0)
            base = (0.0, 0.0, 0.0) if sc.fingers else (0.5 * (sc.Lh - 1) * sc.D_mm, 0.0, 0.0)
            self._limits = fixed_limits(reach, base_mm=base, width_mm=sc.D_mm * sc.Lh)
        out = dict(centerlines=cl, width_mm=self.scene.D_mm * self.scene.Lh,
                   limits_mm=self._limits,
                   zone_values=np.clip(self._seg_w @ pH_n, 0.0, 1.0),
                   temperatures_K=self._seg_w @ c.T[0],
                   title=self.spec.id if self.spec is not None else type(self).__name__)
        out.update(self.render_target())
        return out

    def render_target(self) -> dict:
        return {}
