"""Batched episode logic shared by the single envs and the vector env.

One ``EnvCore`` steps B copies of a scene through one ``RomModel`` call per control
step. A single env is the B = 1 case of the same code, which is why the vector env
matches N single envs step for step.
"""
from __future__ import annotations

import numpy as np

from solver.materials.smp_params import get_smp_preset
from solver.rom import RomModel

from .stimulus import StimulusRanges, action_to_stimulus

OBS_CLIP = 10.0          # every observation entry is clipped to [-OBS_CLIP, OBS_CLIP]
FAILURE_PENALTY = 10.0   # reward on a step whose solver failed (the episode is truncated)


class EnvCore:
    """Holds the model, the per-copy stimulus, targets and step counters."""

    def __init__(self, scene, task, *, batch_size: int, control_interval_s: float,
                 ranges: StimulusRanges, tau_gel_s: float | None, tau_thermal_s: float,
                 elements_per_unit: int = 1, stimulus_cost: float = 0.02):
        self.scene = scene
        self.task = task
        self.B = batch_size
        self.dt = float(control_interval_s)
        self.ranges = ranges
        self.nz = scene.n_zones
        self.stimulus_cost = float(stimulus_cost)
        self.model = RomModel(scene, batch_size=batch_size, equilibrium=False,
                              tau_gel_s=tau_gel_s, tau_thermal_s=tau_thermal_s,
                              elements_per_unit=elements_per_unit, T0_K=ranges.T_max_K)
        self.smp = get_smp_preset(scene.smp)
        self.pH = np.full((self.B, self.nz), float(scene.ref_pH))
        self.T = np.full((self.B, self.nz), ranges.T_max_K)
        self.targets = np.zeros((self.B, task.target_dim))
        self.steps = np.zeros(self.B, dtype=np.int64)
        self.zone_of_cell = scene.zone_of_cell()

    # ------------------------------------------------------------------ episode
    def reset(self, idx, rngs) -> None:
        """Start copies ``idx`` (array of indices) straight, rubbery, at the reference pH;
        draw each one's target from its own generator ``rngs[i]``."""
        idx = np.asarray(idx, dtype=np.int64)
        if idx.size == 0:
            return
        self.model.reset(indices=idx, T_K=self.ranges.T_max_K)
        self.pH[idx] = float(self.scene.ref_pH)
        self.T[idx] = self.ranges.T_max_K
        self.steps[idx] = 0
        for i in idx:
            self.targets[i] = self.task.sample_target(rngs[i])

    def step(self, actions: np.ndarray, active: np.ndarray):
        """Advance active copies by one control interval. Returns (reward, success,
        failed, terms) with (B,) arrays and a dict of (B,) reward terms."""
        pH, T = action_to_stimulus(actions, self.nz, self.ranges, self.pH, self.T)
        pH = np.clip(pH, 0.0, 14.0)
        status = self.model.step(pH, T, self.dt, active=active)
        failed = active & ~status.converged
        ok = active & status.converged
        self.pH[ok] = pH[ok]
        self.T[ok] = T[ok]
        self.steps[active] += 1
        terms, success = self.task.evaluate(self)
        spent = self.stimulus_spent()
        terms["reward_stimulus"] = -self.stimulus_cost * spent
        reward = sum(terms.values())
        reward = np.where(failed, -FAILURE_PENALTY, reward)
        terms["solver_failure"] = failed.astype(np.float64)
        return reward, success & ok, failed, terms, status

    # ------------------------------------------------------------------ state
    def stimulus_spent(self) -> np.ndarray:
        """Mean normalised stimulus above the resting bath (low pH, cold), in [0, 1]."""
        r = self.ranges
        u_pH = (self.pH - r.pH_min) / (r.pH_max - r.pH_min)
        u_T = (self.T - r.T_min_K) / (r.T_max_K - r.T_min_K)
        return 0.5 * (np.clip(u_pH, 0, 1).mean(axis=1) + np.clip(u_T, 0, 1).mean(axis=1))

    def locked(self) -> np.ndarray:
        """(B,) every zone at least 10 K below the SMP's glass transition."""
        return np.all(self.T <= self.smp.Tg_K - 10.0, axis=1)

    def zone_mean(self, per_cell: np.ndarray) -> np.ndarray:
        """(B, n_cells) -> (B, n_zones) mean over each zone's cells."""
        out = np.zeros((per_cell.shape[0], self.nz))
        cnt = np.bincount(self.zone_of_cell, minlength=self.nz).astype(float)
        for z in range(self.nz):
            out[:, z] = per_cell[:, self.zone_of_cell == z].mean(axis=1) if cnt[z] else 0.0
        return out

    def observation(self, max_steps: int) -> dict[str, np.ndarray]:
        """Named observation parts, each (B, k) and normalised to O(1)."""
        m, r, L = self.model, self.ranges, self.scene.length_mm
        kappa = m.curvature_per_mm()                         # (B, R, n_el, 3)
        kap = (kappa[..., :2] * L).reshape(self.B, -1)       # bending curvatures x L
        tip = (m.tip_position_mm() / L).reshape(self.B, -1)
        tan = m.tip_tangent().reshape(self.B, -1)
        swell = self.zone_mean(m.gel_swelling_ratio()) - 1.0
        T_n = 2.0 * (self.T - r.T_min_K) / (r.T_max_K - r.T_min_K) - 1.0
        pH_n = 2.0 * (self.pH - r.pH_min) / (r.pH_max - r.pH_min) - 1.0
        E = np.log10(np.maximum(m.smp_modulus_MPa(), 1e-6)) - 2.0
        parts = {
            "curvature": kap, "tip_position": tip, "tip_tangent": tan,
            "gel_swelling": swell * 5.0, "bath_pH": pH_n, "temperature": T_n,
            "smp_log_modulus": E, "target": self.task.target_obs(self.targets),
            "time": (self.steps / max(max_steps, 1))[:, None] * 2.0 - 1.0,
        }
        for k, v in parts.items():
            parts[k] = np.clip(np.nan_to_num(v, nan=0.0, posinf=OBS_CLIP, neginf=-OBS_CLIP),
                               -OBS_CLIP, OBS_CLIP).astype(np.float32)
        return parts
