"""Map normalised actions in [-1, 1] to physical stimuli, with optional rate limits.

Pure array functions (no env state) so the single and the vector envs share them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver._validate import check_scalar


@dataclass(frozen=True)
class StimulusRanges:
    """Physical ranges the action box maps onto, and optional rate limits.

    pH_min/pH_max: bath pH per zone (unitless, within 0..14).
    T_min_K/T_max_K: zone temperature, K.
    max_dpH_per_step / max_dT_K_per_step: largest change per control step (inf: none).
    """

    pH_min: float = 2.0
    pH_max: float = 8.0
    T_min_K: float = 295.0
    T_max_K: float = 360.0
    max_dpH_per_step: float = np.inf
    max_dT_K_per_step: float = np.inf

    def __post_init__(self):
        check_scalar("pH_min", self.pH_min, 0.0, 14.0)
        check_scalar("pH_max", self.pH_max, self.pH_min, 14.0, lo_open=True)
        check_scalar("T_min_K", self.T_min_K, 200.0, 450.0)
        check_scalar("T_max_K", self.T_max_K, self.T_min_K, 450.0, lo_open=True)
        if not self.max_dpH_per_step > 0:
            raise ValueError(f"max_dpH_per_step={self.max_dpH_per_step!r} must be > 0")
        if not self.max_dT_K_per_step > 0:
            raise ValueError(f"max_dT_K_per_step={self.max_dT_K_per_step!r} must be > 0")


def action_to_stimulus(action: np.ndarray, n_zones: int, r: StimulusRanges,
                       prev_pH: np.ndarray, prev_T: np.ndarray):
    """Split ``action`` (..., 2 n_zones) into pH and T setpoints, clip, rate-limit.

    The first n_zones entries are pH, the next n_zones temperatures; -1 maps to the
    range's low end and +1 to its high end. Non-finite entries are treated as 0.
    """
    a = np.nan_to_num(np.asarray(action, dtype=np.float64), nan=0.0, posinf=1.0, neginf=-1.0)
    a = np.clip(a, -1.0, 1.0)
    u_pH, u_T = a[..., :n_zones], a[..., n_zones:2 * n_zones]
    pH = r.pH_min + 0.5 * (u_pH + 1.0) * (r.pH_max - r.pH_min)
    T = r.T_min_K + 0.5 * (u_T + 1.0) * (r.T_max_K - r.T_min_K)
    pH = prev_pH + np.clip(pH - prev_pH, -r.max_dpH_per_step, r.max_dpH_per_step)
    T = prev_T + np.clip(T - prev_T, -r.max_dT_K_per_step, r.max_dT_K_per_step)
    return pH, T


def stimulus_to_action(pH: np.ndarray, T: np.ndarray, r: StimulusRanges) -> np.ndarray:
    """Inverse map (for scripted policies): physical setpoints -> action in [-1, 1]."""
    u_pH = 2.0 * (np.asarray(pH) - r.pH_min) / (r.pH_max - r.pH_min) - 1.0
    u_T = 2.0 * (np.asarray(T) - r.T_min_K) / (r.T_max_K - r.T_min_K) - 1.0
    return np.clip(np.concatenate([u_pH, u_T], axis=-1), -1.0, 1.0).astype(np.float32)
