"""Grasp-v0: curling fingers close on an object, lock and hold it against a pull."""
from __future__ import annotations

from solver import scenes
from solver._validate import check_choice

from .base import MorphEnv
from .presets import CONTROL_INTERVAL_S, MATERIALS
from .tasks import GraspTask


class GraspEnv(MorphEnv):
    """
    ## Description
    A gripper of ``n_fingers`` (2-4) curling fingers (single curling columns of
    asymmetric frustum cores) hanging from a palm around a rigid object (cylinder or
    sphere). Raising pH curls the fingers inward onto the object (penalty contact,
    friction coefficient ``friction``); cooling locks them; a pull on the object is
    then resisted by friction. Close, lock, hold, with little stimulus.

    ## Action Space
    ``Box(-1, 1, (2 * n_zones,), float32)``: pH then temperature setpoints per zone
    (pH 2 .. 8, 295 .. 360 K). Zones: per finger x ``n_segments`` (default 1 per finger).

    ## Observation Space
    ``Box(-10, 10, (n,), float32)`` (``Dict`` with ``obs_mode="dict"``): the
    ``BendEnv`` parts for all fingers (curvatures of every finger element, each
    finger's tip position / finger length and tip tangent) plus the gel, pH,
    temperature and SMP stiffness per zone, the pull force target (1) and time.

    ## Rewards
    ``reward_enclose`` = fraction of fingers touching the object; ``reward_contact`` =
    min(1, mu sum N / F_pull) (friction capacity against the pull);
    ``reward_hold`` = +2 while holding (locked, all fingers touching, capacity >=
    pull); ``reward_stimulus`` = -0.02 x mean normalised stimulus;
    ``reward_success`` = +10 when holding. Solver failure: -10 and truncation.

    ## Starting State
    Fingers straight and open, pH 2, 360 K; the object on the palm's axis half a
    finger length below the palm.

    ## Episode End
    Terminated when the object is held (the pull is applied once every zone is
    locked). Truncated by TimeLimit (40 steps) or a solver failure.

    ## Arguments
    ``n_fingers=3, Lv=12, xi_d_mm=1.0, object_shape="cylinder" | "sphere",
    object_radius_mm=25, base_radius_mm=40, friction=0.3, pull_force_N=0.3,
    n_segments=1, material="actuator" | "paper"`` (12 layers: under the compliant law
    the tips of 8-layer fingers stop 2 mm short of the default object, 36.9 against
    35.0 mm from the axis at full actuation) and the common arguments of
    ``BendEnv``.

    ## Version History
    * v0: initial version. Before any release its default ``section_law`` changed from
      "confined" to "compliant" (the FEM-checked law; pass ``section_law="confined"``
      for the earlier physics).
    """

    def __init__(self, *, n_fingers: int = 3, Lv: int = 12, xi_d_mm: float = 1.0,
                 object_shape: str = "cylinder", object_radius_mm: float = 25.0,
                 base_radius_mm: float = 40.0, friction: float = 0.3,
                 pull_force_N: float = 0.3, n_segments: int = 1, material: str = "actuator",
                 control_interval_s: float = CONTROL_INTERVAL_S, **kwargs):
        check_choice("material", material, tuple(MATERIALS))
        scene = scenes.gripper(n_fingers, Lv, xi_d_mm, object_shape=object_shape,
                               object_radius_mm=object_radius_mm,
                               base_radius_mm=base_radius_mm, friction=friction,
                               zones="segment", n_segments=n_segments, **MATERIALS[material])
        super().__init__(scene, lambda s, r, law: GraspTask(s, r, pull_force_N=pull_force_N),
                         control_interval_s=control_interval_s, **kwargs)

    def task_info(self):
        fc = self.core.model.contact_force_N()[0]
        return {"contact_force_N": fc.copy(), "friction_capacity_N": float(self.task.mu * fc.sum())}

    def render_target(self):
        o = self.scene.obj
        return {"obj": {"shape": o.shape, "center_mm": o.center_mm, "radius_mm": o.radius_mm,
                        "axis": o.axis}}
