"""Batched episode logic shared by the single envs and the vector env.

One ``EnvCore`` steps B copies of a scene through one ``RomModel`` kernel call per
control step. A single env is the B = 1 case of the same code, which is why the vector
env matches N single envs step for step. The per-step work outside the ROM (action
mapping, observation packing, stimulus cost) runs in the numba kernels of ``_envk``
and ``_observe`` on preallocated arrays.
"""
from __future__ import annotations

import numpy as np

from solver.materials import _smp_kernels as _smpk
from solver.materials.smp_params import get_smp_preset
from solver.rom import RomModel
from solver.rom._gel_fiber import jfree_ln

from . import _envk, _observe
from .presets import NEWTON_TOL, SECTION_LAW
from .stimulus import StimulusRanges

OBS_CLIP = 10.0          # every observation entry is clipped to [-OBS_CLIP, OBS_CLIP]
FAILURE_PENALTY = 10.0   # reward on a step whose solver failed (the episode is truncated)
OBS_ORDER = ("curvature", "tip_position", "tip_tangent", "gel_swelling", "bath_pH",
             "temperature", "smp_log_modulus", "target", "time")


class EnvCore:
    """Holds the model, the per-copy stimulus, targets and step counters."""

    def __init__(self, scene, task, *, batch_size: int, control_interval_s: float,
                 ranges: StimulusRanges, tau_gel_s: float | None, tau_thermal_s: float,
                 elements_per_unit: int = 1, stimulus_cost: float = 0.02,
                 time_horizon_steps: int = 40, parallel: bool = False,
                 section_law: str = SECTION_LAW):
        self.scene, self.task, self.B = scene, task, batch_size
        self.dt = float(control_interval_s)
        self.ranges = ranges
        self.nz = scene.n_zones
        self.stimulus_cost = float(stimulus_cost)
        self.horizon = int(time_horizon_steps)
        m = self.model = RomModel(scene, batch_size=batch_size, equilibrium=False,
                                  tau_gel_s=tau_gel_s, tau_thermal_s=tau_thermal_s,
                                  elements_per_unit=elements_per_unit, T0_K=ranges.T_max_K,
                                  parallel=parallel, section_law=section_law,
                                  newton_tol=NEWTON_TOL)
        self.smp = get_smp_preset(scene.smp)
        B, nz = self.B, self.nz
        self.pH = np.full((B, nz), float(scene.ref_pH))
        self.T = np.full((B, nz), ranges.T_max_K)
        self._pH_new, self._T_new = np.empty((B, nz)), np.empty((B, nz))
        self.targets = np.zeros((B, task.target_dim))
        self.steps = np.zeros(B, dtype=np.int64)
        self.zone_of_cell = scene.zone_of_cell()
        R, n_el = m.n_rods, m.n_el
        self.tip, self.tan = np.zeros((B, R, 3)), np.zeros((B, R, 3))
        self.kap = np.zeros((B, R, n_el, 2))
        self.swell = np.zeros((B, scene.n_cells))
        self._Wz = np.zeros((scene.n_cells, nz))          # cell -> zone mean weights
        self._Wz[np.arange(scene.n_cells), self.zone_of_cell] = 1.0
        self._Wz /= np.maximum(self._Wz.sum(axis=0, keepdims=True), 1.0)
        gp = m.gp
        pH0, dpH = float(gp[12]), float(gp[13])
        self._gel_tab = (pH0, dpH, m.lnJ, float(jfree_ln(float(scene.ref_pH), pH0, dpH, m.lnJ)))
        self._E, self._logE = np.zeros(B * nz), np.zeros(B * nz)
        self._spent, self._locked = np.zeros(B), np.zeros(B, dtype=np.bool_)
        self._dt = np.full(B, self.dt)
        self._F = np.ascontiguousarray(np.broadcast_to(np.asarray(scene.tip_force_N, float), (B, 3)))
        self._conv = np.zeros(B, dtype=np.bool_)
        self._iters = np.zeros(B, dtype=np.int64)
        self._nsub = np.zeros(B, dtype=np.int64)
        self.sizes = _envk.part_sizes(R, n_el, nz, task.target_dim)
        self.obs = np.zeros((B, sum(self.sizes.values())), dtype=np.float64)
        self.refresh()

    # ------------------------------------------------------------------ episode
    def reset(self, idx, rngs) -> None:
        """Start copies ``idx`` straight, rubbery, at the reference pH; draw each one's
        target from its own generator ``rngs[i]``."""
        idx = np.asarray(idx, dtype=np.int64)
        if idx.size == 0:
            return
        self.model.reset(indices=idx, T_K=self.ranges.T_max_K)
        self.pH[idx] = float(self.scene.ref_pH)
        self.T[idx] = self.ranges.T_max_K
        self.steps[idx] = 0
        for i in idx:
            self.targets[i] = self.task.sample_target(rngs[i])
        self.refresh()

    def refresh(self) -> None:
        """Read the model's raw state into tip, tan, kap, swell and the stimulus state."""
        m, s = self.model, self.model.sec
        if m.kernel == "planar":
            _observe.planar_state(m._Q, m.iu, s.Le, s.rod_rot, s.rod_origin, s.axis_offset,
                                  self.tip, self.tan, self.kap)
        else:
            _observe.rod3d_state(m._X, m._q, s.Le, s.rod_rot, s.rod_origin, s.axis_offset,
                                 self.tip, self.tan, self.kap)
        pH0, dpH, lnJ, ref = self._gel_tab
        _observe.swelling_ratio(m._pH, pH0, dpH, lnJ, ref, self.swell)
        r = self.ranges
        _envk.stimulus_state(self.pH, self.T, r.pH_min, r.pH_max, r.T_min_K, r.T_max_K,
                             self.smp.Tg_K - 10.0, self._spent, self._locked)

    def step(self, actions: np.ndarray, active: np.ndarray):
        """Advance active copies by one control interval. Returns (reward, success,
        failed, terms, converged) with (B,) arrays and a dict of (B,) reward terms."""
        r = self.ranges
        a = np.ascontiguousarray(actions, dtype=np.float64)
        _envk.map_actions(a, self.nz, r.pH_min, r.pH_max, r.T_min_K, r.T_max_K,
                          r.max_dpH_per_step, r.max_dT_K_per_step, self.pH, self.T,
                          self._pH_new, self._T_new)
        act = active if active.dtype == np.bool_ else np.asarray(active, dtype=np.bool_)
        self._conv[:] = False
        # inputs are valid by construction, so call the kernel without re-validating
        self.model._run(self._pH_new, self._T_new, self._dt, self._F, act, self._conv,
                        self._iters, self._nsub)
        conv = self._conv | ~act
        failed = act & ~conv
        ok = act & conv
        np.copyto(self.pH, self._pH_new, where=ok[:, None])
        np.copyto(self.T, self._T_new, where=ok[:, None])
        self.steps += act
        self.refresh()
        terms, success = self.task.evaluate(self)
        terms["reward_stimulus"] = -self.stimulus_cost * self._spent
        reward = sum(terms.values())
        if failed.any():
            reward = np.where(failed, -FAILURE_PENALTY, reward)
        terms["solver_failure"] = failed.astype(np.float64)
        return reward, success & ok, failed, terms, conv

    # ------------------------------------------------------------------ state
    def stimulus_spent(self) -> np.ndarray:
        """(B,) mean normalised stimulus above the resting bath (low pH, cold), 0..1."""
        return self._spent.copy()

    def locked(self) -> np.ndarray:
        """(B,) every zone at least 10 K below the SMP's glass transition."""
        return self._locked.copy()

    def observation_array(self) -> np.ndarray:
        """(B, n) float64 observation, parts in ``OBS_ORDER``, clipped to +-OBS_CLIP."""
        r, m, p = self.ranges, self.model, self.smp
        _smpk.effective_modulus_many(self.T.reshape(-1), p.Tg_K, p.C1, p.C2_K, p.E_inf_MPa,
                                     m.pE, m.ptau, p.t_obs_s, self._E)
        _envk.log_moduli(self._E, self._logE)
        tobs = np.ascontiguousarray(self.task.target_obs(self.targets), dtype=np.float64)
        _envk.pack_observation(self.kap, self.tip, self.tan, self.swell, self._Wz, self.pH,
                               self.T, self._logE, tobs, self.steps, self.horizon,
                               self.scene.length_mm, r.pH_min, r.pH_max, r.T_min_K, r.T_max_K,
                               OBS_CLIP, self.obs)
        return self.obs

    def observation(self) -> dict[str, np.ndarray]:
        """Named observation parts, each (B, k) float32."""
        full = self.observation_array().astype(np.float32)
        out, k = {}, 0
        for name in OBS_ORDER:
            n = self.sizes[name]
            out[name] = full[:, k:k + n]
            k += n
        return out
