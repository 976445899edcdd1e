"""Curl-v0: a curling block driven to a target 3D tip pose and locked."""
from __future__ import annotations

import numpy as np

from solver import scenes
from solver._validate import check_choice

from .base import MorphEnv
from .presets import CONTROL_INTERVAL_S, MATERIALS
from .tasks import CurlTask


class CurlEnv(MorphEnv):
    """
    ## Description
    A curling block (paper Fig. 6): gel cores that are asymmetric cone frustums (top
    diameter larger by ``xi_d_mm``, the extra gel on the +y side) in ``Lh`` columns of
    diameters differing by ``xi_t_mm``. Swelling one column bends the block in x,
    the frustum asymmetry bends it in y: together, local pH and temperature per zone
    give 3D curled poses (Simo-Reissner rod ROM). Reach a target tip pose and lock it.

    ## Action Space
    ``Box(-1, 1, (2 * n_zones,), float32)``: pH setpoints of the zones, then their
    temperatures, mapped to ``pH_range`` (2 .. 8) and ``T_range_K`` (295 .. 360 K).
    Zones are (segment, column) groups: 2 columns x 2 segments = 4 zones by default.

    ## Observation Space
    ``Box(-10, 10, (n,), float32)`` (``Dict`` with ``obs_mode="dict"``), parts as in
    ``BendEnv`` (curvature, tip_position, tip_tangent, gel_swelling, bath_pH,
    temperature, smp_log_modulus, target, time), with a 6-entry target: the target
    tip position / block length (3) and unit tip tangent (3).

    ## Rewards
    ``reward_position`` = -|p - p*| / L; ``reward_orientation`` = -(1 - t . t*) / 2;
    ``reward_stimulus`` = -0.02 x mean normalised stimulus; ``reward_success`` = +10.
    Solver failure: -10 and truncation. Every term is in ``info``.

    ## Starting State
    Straight, stress-free, pH 2, 360 K (rubbery). The target is drawn with
    ``self.np_random`` from a library of 64 equilibrium poses of this very structure
    under random zone pH patterns (computed once at construction, fixed seed), so
    every target is reachable.

    ## Episode End
    Terminated on success: |p - p*| <= 0.05 L, tip tangent within 10 deg, all zones
    locked (<= Tg - 10 K). Truncated by TimeLimit (40 steps) or a solver failure.

    ## Arguments
    ``Lv=10, xi_d_mm=1.0, Lh=2, xi_t_mm=0.5, n_segments=2, target_kind="pose" |
    "ring" | "s_shape"`` (the ring and S-shape kinds use those scenes, paper Fig. 8,
    with one zone per segment), ``n_targets=64, material="actuator" | "paper"``, and
    the common ``control_interval_s`` (4 h), ``pH_range``, ``T_range_K``, rate
    limits, ``tau_gel_s``, ``tau_thermal_s``, ``stimulus_cost``, ``obs_mode``,
    ``render_mode``, ``time_horizon_steps``, ``section_law`` (see ``BendEnv``).

    ## Version History
    * v0: initial version. Before any release its default ``section_law`` changed from
      "confined" to "compliant" (the FEM-checked law; pass ``section_law="confined"``
      for the earlier physics).
    """

    def __init__(self, *, Lv: int = 10, xi_d_mm: float = 1.0, Lh: int = 2, xi_t_mm: float = 0.5,
                 n_segments: int = 2, target_kind: str = "pose", n_targets: int = 64,
                 material: str = "actuator", control_interval_s: float = CONTROL_INTERVAL_S,
                 **kwargs):
        check_choice("material", material, tuple(MATERIALS))
        check_choice("target_kind", target_kind, ("pose", "ring", "s_shape"))
        mat = MATERIALS[material]
        if target_kind == "pose":
            scene = scenes.curling_block(Lv, xi_d_mm, Lh=Lh, xi_t_mm=xi_t_mm, zones="segment",
                                         n_segments=n_segments, **mat)
        elif target_kind == "ring":
            scene = scenes.ring(Lv, xi_d_mm, zones="segment", n_segments=n_segments, **mat)
        else:
            scene = scenes.s_shape(max(Lv, 2), xi_d_mm, zones="segment",
                                   n_segments=n_segments, **mat)
        super().__init__(scene, lambda s, r, law: CurlTask(s, r, n_targets=n_targets, section_law=law),
                         control_interval_s=control_interval_s, **kwargs)

    def task_info(self):
        d, c = self.task.errors(self.core) if self.core.steps[0] == 0 else self.task.last_errors
        return {"tip_error_mm": float(d[0] * self.task.L),
                "tip_angle_error_deg": float(np.degrees(np.arccos(c[0])))}

    def render_target(self):
        t = self.core.targets[0]
        return {"target_points": (t[:3] * self.task.L)[None], "target_tangent": t[3:]}
