"""Stimulus protocols: a sequence of steps, each holding pH and temperature per zone.

The default is the paper's Table 1: pH 2 -> 8 in unit steps at 360 K, then 295 K.
Step durations are ours (the paper's simulation is quasi-static): long enough that
the gel reaches swelling equilibrium and the rubbery SMP relaxes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import check_array, check_scalar

PH_RANGE = (0.0, 14.0)
T_RANGE_K = (200.0, 450.0)


@dataclass(frozen=True)
class Step:
    """pH and temperature setpoints (scalars or one value per zone) held for duration_s."""

    pH: tuple[float, ...] | float
    T_K: tuple[float, ...] | float
    duration_s: float = 3600.0
    tip_force_N: tuple[float, float, float] | None = None

    def pH_per_zone(self, n_zones: int) -> np.ndarray:
        return _per_zone("pH", self.pH, n_zones, PH_RANGE)

    def T_per_zone(self, n_zones: int) -> np.ndarray:
        return _per_zone("T_K", self.T_K, n_zones, T_RANGE_K)


def _per_zone(name, value, n, rng):
    arr = check_array(name, value, *rng)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} has shape {arr.shape}; expected a scalar or ({n},) per zone")
    return arr.copy()


@dataclass(frozen=True)
class Protocol:
    steps: tuple[Step, ...]

    def __post_init__(self):
        if len(self.steps) == 0:
            raise ValueError("steps=() is empty; a protocol needs at least one step")
        for i, s in enumerate(self.steps):
            check_scalar(f"steps[{i}].duration_s", s.duration_s, 0.0, 1e9)


def table1(step_duration_s: float = 3600.0) -> Protocol:
    """Paper Table 1: pH 2 (initial) -> 3 ... 8 at 360 K, then cool to 295 K at pH 8."""
    steps = [Step(pH=float(p), T_K=360.0, duration_s=step_duration_s) for p in range(3, 9)]
    steps.append(Step(pH=8.0, T_K=295.0, duration_s=step_duration_s))
    return Protocol(tuple(steps))


def lock_and_unload(step_duration_s: float = 3600.0) -> Protocol:
    """Table 1, then back to pH 2 at 295 K: the locked shape should largely persist."""
    base = table1(step_duration_s).steps
    return Protocol(base + (Step(pH=2.0, T_K=295.0, duration_s=step_duration_s),))
