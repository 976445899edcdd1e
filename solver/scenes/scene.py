"""Scene description: the geometry, materials and loads of one structure (frozen).

Geometry reading (stated once, used by every model): a *unit cell* is a gel core in
an SMP wall, height ``h_mm`` along z. Cells stack along z into columns (``layer``)
and sit side by side along x (``column``) at pitch ``D_mm``; neighbouring cells are
tied (shared faces: gel on gel and wall on wall between layers, wall on wall between
columns). The gel core is a generalised frustum: a circle of diameter ``d_bottom_mm``
centred at ``offset_bottom_mm`` on the cell's bottom face and one of ``d_top_mm`` at
``offset_top_mm`` on its top face, interpolated linearly in z. A single unit has a
circular outer wall (a ring); blocks have square cells (the rings fused into a frame).

Units: mm, N, K, s. pH is unitless.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..materials.gel_params import PAA_PAPER, GelParams


@dataclass(frozen=True)
class Cell:
    """One unit cell. ``zone`` is the stimulus zone (pH/T actuated together)."""

    column: int
    layer: int
    d_bottom_mm: float
    d_top_mm: float
    offset_bottom_mm: tuple[float, float] = (0.0, 0.0)
    offset_top_mm: tuple[float, float] = (0.0, 0.0)
    zone: int = 0
    finger: int = 0


@dataclass(frozen=True)
class RigidObject:
    """An object to grasp: ``shape`` 'cylinder' (axis along ``axis``) or 'sphere'."""

    shape: str
    center_mm: tuple[float, float, float]
    radius_mm: float
    axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    friction: float = 0.0
    penalty_N_per_mm: float = 50.0


@dataclass(frozen=True)
class Finger:
    """Base frame of one finger of a gripper: its clamped face sits at ``base_mm`` and
    its local (x, y, z) axes are the columns of ``rotation`` (local z = finger axis)."""

    base_mm: tuple[float, float, float]
    rotation: tuple[tuple[float, float, float], ...]


@dataclass(frozen=True)
class Scene:
    """A structure to simulate. Build it with the functions of ``solver.scenes``."""

    kind: str
    cells: tuple[Cell, ...]
    Lh: int
    Lv: int
    D_mm: float = 20.0
    h_mm: float = 10.0
    outer: str = "square"
    gel: GelParams = PAA_PAPER
    smp: str = "pla"
    ref_pH: float = 2.0
    tip_force_N: tuple[float, float, float] = (0.0, 0.0, 0.0)
    fingers: tuple[Finger, ...] = ()
    obj: RigidObject | None = None
    plane: str | None = None
    notes: str = field(default="", compare=False)

    @property
    def planar(self) -> bool:
        """True when the deformation stays in one plane (``plane`` 'xz' or 'yz')."""
        return self.plane is not None

    @property
    def n_cells(self) -> int:
        return len(self.cells)

    @property
    def n_zones(self) -> int:
        return 1 + max(c.zone for c in self.cells)

    @property
    def length_mm(self) -> float:
        return self.Lv * self.h_mm

    def zone_of_cell(self) -> np.ndarray:
        return np.array([c.zone for c in self.cells], dtype=np.int64)

    def gel_diameters_mm(self) -> np.ndarray:
        """(n_cells, 2) bottom and top gel diameters."""
        return np.array([[c.d_bottom_mm, c.d_top_mm] for c in self.cells])
