"""The common result of every model (ROM or full FEM) run on a scene."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Result:
    """Final shape and per-step history of one simulation. Units: mm, deg, s.

    ``bending_angle_deg`` is the rotation of the tip's tangent (the free end face's
    normal) from the undeformed axis +z; ``centerline_mm`` (n, 3) holds the section
    centroids at the layer interfaces (n = Lv + 1) in the deformed state.
    ``history`` maps names to arrays with one row per completed step: ``time_s``,
    ``pH`` and ``T_K`` (per zone), ``bending_angle_deg``, ``tip_position_mm``,
    ``converged``, ``iterations``.
    """

    model: str
    bending_angle_deg: float
    tip_position_mm: np.ndarray
    centerline_mm: np.ndarray
    wall_time_s: float
    converged: bool = True
    message: str = ""
    history: dict = field(default_factory=dict)
    extras: dict = field(default_factory=dict)

    def summary(self) -> str:
        tip = ", ".join(f"{v:.3f}" for v in self.tip_position_mm)
        return (f"[{self.model}] bending angle {self.bending_angle_deg:.3f} deg, tip ({tip}) mm, "
                f"{self.wall_time_s:.3f} s, {'converged' if self.converged else self.message}")


def tip_angle_deg(tangent) -> float:
    """Angle between a tip tangent and +z, degrees."""
    t = np.asarray(tangent, dtype=float)
    c = t[2] / max(np.linalg.norm(t), 1e-300)
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
