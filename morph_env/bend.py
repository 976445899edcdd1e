"""Bend-v0: a planar bending block driven to a target bending angle and locked."""
from __future__ import annotations

from functools import partial

import numpy as np

from solver import scenes
from solver._validate import check_choice

from .base import MorphEnv
from .presets import CONTROL_INTERVAL_S, MATERIALS, SECTION_LAW
from .tasks import BendTask


class BendEnv(MorphEnv):
    """
    ## Description
    A bending block (paper Fig. 4): ``Lh`` columns x ``Lv`` layers of 20 mm x 10 mm
    unit cells, each a PAA gel core in an SMP frame, clamped at its base. Raising the
    bath pH of a zone swells its gels; the column with more swelling elongates more and
    the block bends in the x-z plane. Cooling the SMP below its glass transition locks
    the shape. The goal: reach a target bending angle and lock it there.

    ## Action Space
    ``Box(-1, 1, (2 * n_zones,), float32)``. Zones are (segment, column) groups: with
    the defaults 2 columns x 2 segments = 4 zones, so 8 actions.

    | index | meaning | maps to |
    |-------|---------|---------|
    | 0 .. n_zones-1 | bath pH setpoint of zone k | pH_range, default 2 .. 8 |
    | n_zones .. 2 n_zones-1 | temperature setpoint of zone k | T_range_K, default 295 .. 360 K |

    Optional rate limits (``max_dpH_per_step``, ``max_dT_K_per_step``). Between actions
    the physics advances ``control_interval_s`` (default 4 h): first-order gel swelling
    kinetics with tau = R^2 / D (36 h for the 16 mm cores), instantaneous zone heating
    (``tau_thermal_s`` to lag it), Prony/WLF relaxation of the SMP.

    ## Observation Space
    ``Box(-10, 10, (n,), float32)`` (or a ``Dict`` of the same parts with
    ``obs_mode="dict"``), all entries clipped to [-10, 10]:

    | part | size | meaning |
    |------|------|---------|
    | curvature | 2 n_el | bending curvatures (1/mm) x block length, per element |
    | tip_position | 3 | tip position / block length |
    | tip_tangent | 3 | unit tip tangent |
    | gel_swelling | n_zones | 5 x (linear swelling vs reference - 1), the gel state |
    | bath_pH | n_zones | applied pH mapped to [-1, 1] |
    | temperature | n_zones | zone temperature mapped to [-1, 1] |
    | smp_log_modulus | n_zones | log10(E_SMP / MPa) - 2: the stiffness state |
    | target | 1 | target angle / max reachable angle |
    | time | 1 | step / time_horizon_steps (40) mapped to [-1, 1] |

    ## Rewards
    ``reward_tracking`` = -|phi - phi*| / phi_max; ``reward_stimulus`` = -0.02 x mean
    normalised (pH above pH_min, T above T_min); ``reward_success`` = +10 on success.
    A solver failure gives -10 and truncates. Every term is in ``info``.

    ## Starting State
    Straight, stress-free, gel at the reference pH 2, SMP rubbery at T_max (360 K).
    Target phi* ~ U(0.2, 0.9) x phi_max x sign, phi_max the angle reached with one
    column fully actuated (either side: the sign is drawn too), from ``self.np_random``.

    ## Episode End
    Terminated on success: |phi - phi*| <= max(1 deg, 3 % of phi_max) with every zone
    at least 10 K below Tg (locked). Truncated at ``max_episode_steps`` (TimeLimit, 40)
    or on a solver failure (``info["solver_failure"] = 1``).

    ## Arguments
    ``Lh=2, Lv=20, xi_t_mm=0.5, n_segments=2, material="actuator" | "paper",
    control_interval_s=14400, pH_range=(2, 8), T_range_K=(295, 360),
    max_dpH_per_step=inf, max_dT_K_per_step=inf, tau_gel_s=None (R^2/D),
    tau_thermal_s=0, stimulus_cost=0.02, obs_mode="box" | "dict", render_mode=None |
    "rgb_array" | "human", time_horizon_steps=40`` (normaliser of the time
    observation; the episode length is the TimeLimit's ``max_episode_steps``, 40),
    ``section_law="compliant" | "confined"`` (the ROM's section law, targets included:
    "compliant", the default, lets the cores expand against their walls and is the law
    checked against the full FEM (README, "ROM vs full model"); "confined" holds each
    gel core at its reference lateral stretch, bends 71-92 % more than the FEM and
    steps 1.2-2.2 x as fast). The ROM's Newton tolerance is
    ``morph_env.presets.NEWTON_TOL`` (1e-9, tip within 0.2 um of a tight solve).

    Default material preset ``"actuator"`` (validation gel Nv 0.10 + liu SMP, see
    ``morph_env.presets``): phi_max 43.6 deg with one column actuated (78.6 deg with
    the confined law). The paper set
    (``material="paper"``) bends by well under 1 deg and is refused (ValueError) by
    the task as uncontrollable.

    ## Version History
    * v0: initial version. Before any release its default ``section_law`` changed from
      "confined" to "compliant" (the FEM-checked law; pass ``section_law="confined"``
      for the earlier physics).
    """

    def __init__(self, *, Lh: int = 2, Lv: int = 20, xi_t_mm: float = 0.5, n_segments: int = 2,
                 material: str = "actuator", control_interval_s: float = CONTROL_INTERVAL_S,
                 **kwargs):
        check_choice("material", material, tuple(MATERIALS))
        scene = scenes.bending_block(Lh, Lv, xi_t_mm, zones="segment", n_segments=n_segments,
                                     **MATERIALS[material])
        super().__init__(scene, partial(_bend_task, Lh=Lh), control_interval_s=control_interval_s, **kwargs)

    def task_info(self):
        return {"bending_angle_deg": float(self.task.angle(self.core)[0])}

    def render_target(self):
        phi = np.radians(self.core.targets[0, 0])
        L = self.scene.length_mm
        x0 = 0.5 * (self.scene.Lh - 1) * self.scene.D_mm
        # the target drawn as a constant-curvature arc of the block's length
        s = np.linspace(0.0, L, 30)
        k = phi / L
        if abs(k) < 1e-12:
            pts = np.stack([np.full_like(s, x0), 0 * s, s], 1)
        else:
            pts = np.stack([x0 + (1 - np.cos(k * s)) / k, 0 * s, np.sin(k * s) / k], 1)
        return {"target_points": pts, "target_tangent": np.array([np.sin(phi), 0, np.cos(phi)])}


def _bend_task(scene, ranges, section_law=SECTION_LAW, *, Lh):
    return SignedBendTask(scene, ranges, Lh=Lh, section_law=section_law)


class SignedBendTask(BendTask):
    """Bend target on either side: phi_max from actuating the first or last column."""

    def __init__(self, scene, ranges, Lh, section_law=SECTION_LAW, **kw):
        from .tasks import equilibrium_shapes, signed_plane_angle_deg
        nz = scene.n_zones
        pats = np.full((2, nz), ranges.pH_min)
        for c in scene.cells:
            if c.column == 0:
                pats[0, c.zone] = ranges.pH_max
            if c.column == Lh - 1:
                pats[1, c.zone] = ranges.pH_max
        m, ok = equilibrium_shapes(scene, pats, ranges.T_max_K, section_law=section_law)
        phis = signed_plane_angle_deg(m.tip_tangent()[:, 0], scene.plane)
        self.plane = scene.plane
        self.phis = phis
        self.phi_max = float(np.min(np.abs(phis)))
        if not ok.all() or self.phi_max < 1.0:
            raise ValueError(f"the scene bends only {self.phi_max:.3f} deg with one column "
                             "actuated; choose a material preset with larger deformation")
        self.lo, self.hi = 0.2, 0.9
        self.tol = max(1.0, 0.03 * self.phi_max)

    def sample_target(self, rng):
        side = self.phis[rng.integers(2)]
        return np.array([np.sign(side) * self.phi_max * rng.uniform(self.lo, self.hi)])
