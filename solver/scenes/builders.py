"""Builders for the paper's units and blocks; each validates its inputs.

Defaults follow the paper: outer diameter / cell pitch 20 mm, unit height 10 mm,
bending gel diameters d_i = d0 + i xi_t across the Lh columns. Where the paper is
silent we choose and say so: the base gel diameter d0 = 16 mm; a curling unit's gel is
an *asymmetric* frustum whose top face is xi_d wider than its bottom and shifted by
xi_d/2 toward +y (its -y generatrix stays vertical), so the front (+y) side holds more
gel than the back: the reading of "differential swelling on the front and back sides".
"""
from __future__ import annotations

import math

import numpy as np

from .._validate import check_choice, check_int, check_scalar
from ..materials.gel_params import PAA_PAPER, GelParams
from .scene import Cell, Finger, RigidObject, Scene

MIN_WALL_MM = 0.25
ZONE_LAYOUTS = ("cell", "layer", "column", "single", "finger", "segment")
#: zone layouts: one zone per cell, per layer, per column, one for all, per finger, or
#: "segment": per (finger, group of Lv / n_segments consecutive layers, column)


def _check_cell_fits(cell: Cell, D_mm: float, name: str) -> None:
    for face, d, off in (("bottom", cell.d_bottom_mm, cell.offset_bottom_mm),
                         ("top", cell.d_top_mm, cell.offset_top_mm)):
        check_scalar(f"{name} (gel diameter at the {face} face, mm)", d, 0.0, math.inf,
                     lo_open=True)
        reach = 0.5 * d + math.hypot(*off)
        lim = 0.5 * D_mm - MIN_WALL_MM
        if reach > lim:
            raise ValueError(
                f"{name}: the gel (diameter {d:g} mm, offset {off}) at the {face} face reaches "
                f"{reach:g} mm from the cell centre; it must stay within {lim:g} mm "
                f"(outer size {D_mm:g} mm minus a {MIN_WALL_MM} mm minimum wall)")


def _zone(layout: str, column: int, layer: int, Lh: int, finger: int = 0, Lv: int = 1,
          n_segments: int = 1) -> int:
    if layout == "segment":
        seg = layer * n_segments // Lv
        return (finger * n_segments + seg) * Lh + column
    if layout == "cell":
        return finger * Lh * Lv + layer * Lh + column
    if layout == "layer":
        return finger * Lv + layer
    if layout == "column":
        return column
    if layout == "finger":
        return finger
    return 0


def _common(D_mm, h_mm, gel, smp, ref_pH):
    check_scalar("D_mm", D_mm, 1.0, 1000.0)
    check_scalar("h_mm", h_mm, 0.1, 1000.0)
    check_scalar("ref_pH", ref_pH, 0.0, 14.0)
    if not isinstance(gel, GelParams):
        raise ValueError(f"gel={gel!r} must be a GelParams")
    from ..materials.smp import get_smp_preset
    get_smp_preset(smp)   # validates the name / params


def unit(d_mm: float = 17.0, *, d_top_mm: float | None = None, D_mm: float = 20.0,
         h_mm: float = 10.0, offset_mm=(0.0, 0.0), offset_top_mm=None, outer: str = "circle",
         gel: GelParams = PAA_PAPER, smp="pla", ref_pH: float = 2.0) -> Scene:
    """One gel core (cylinder, or frustum with ``d_top_mm``) in an SMP ring."""
    _common(D_mm, h_mm, gel, smp, ref_pH)
    check_choice("outer", outer, ("circle", "square"))
    d_top = d_mm if d_top_mm is None else d_top_mm
    off_t = offset_mm if offset_top_mm is None else offset_top_mm
    cell = Cell(0, 0, float(d_mm), float(d_top), tuple(map(float, offset_mm)),
                tuple(map(float, off_t)))
    _check_cell_fits(cell, D_mm, "d_mm")
    return Scene("unit", (cell,), 1, 1, D_mm, h_mm, outer, gel, smp, ref_pH)


def bending_block(Lh: int = 3, Lv: int = 20, xi_t_mm: float = 0.5, *, d0_mm: float = 16.0,
                  D_mm: float = 20.0, h_mm: float = 10.0, zones: str = "layer",
                  n_segments: int = 1, gel: GelParams = PAA_PAPER, smp="pla",
                  ref_pH: float = 2.0) -> Scene:
    """Lh columns x Lv layers; gel diameter d_i = d0 + i xi_t in column i (Eq. 16)."""
    Lh, Lv = check_int("Lh", Lh, 1, 50), check_int("Lv", Lv, 1, 500)
    check_scalar("xi_t_mm", xi_t_mm, 0.0, D_mm)
    check_choice("zones", zones, ZONE_LAYOUTS)
    _common(D_mm, h_mm, gel, smp, ref_pH)
    cells = []
    for j in range(Lv):
        for i in range(Lh):
            d = d0_mm + i * xi_t_mm
            c = Cell(i, j, d, d, zone=_zone(zones, i, j, Lh, Lv=Lv,
                                            n_segments=_nseg(n_segments, Lv)))
            _check_cell_fits(c, D_mm, f"d0_mm + {i}*xi_t_mm")
            cells.append(c)
    return Scene("bending", tuple(cells), Lh, Lv, D_mm, h_mm, "square", gel, smp, ref_pH,
                 plane="xz")


def _nseg(n_segments, Lv):
    return check_int("n_segments", n_segments, 1, Lv)


def _curl_cells(Lh, Lv, xi_t_mm, xi_d_mm, d0_mm, D_mm, zones, reverse_from=None, finger=0,
                n_segments=1):
    cells = []
    for j in range(Lv):
        sign = -1.0 if (reverse_from is not None and j >= reverse_from) else 1.0
        for i in range(Lh):
            d = d0_mm + i * xi_t_mm
            c = Cell(i, j, d, d + xi_d_mm, (0.0, 0.0), (0.0, sign * 0.5 * xi_d_mm),
                     zone=_zone(zones, i, j, Lh, finger, Lv, n_segments), finger=finger)
            _check_cell_fits(c, D_mm, f"d0_mm + {i}*xi_t_mm (+ xi_d_mm on top)")
            cells.append(c)
    return cells


def curling_block(Lv: int = 10, xi_d_mm: float = 0.5, *, Lh: int = 3, xi_t_mm: float = 0.5,
                  d0_mm: float = 16.0, D_mm: float = 20.0, h_mm: float = 10.0,
                  zones: str = "layer", n_segments: int = 1, gel: GelParams = PAA_PAPER,
                  smp="pla", ref_pH: float = 2.0) -> Scene:
    """Bending block of asymmetric frustum cores (Eq. 17): bends in x (xi_t) and y (xi_d)."""
    Lh, Lv = check_int("Lh", Lh, 1, 50), check_int("Lv", Lv, 1, 500)
    check_scalar("xi_d_mm", xi_d_mm, 0.0, D_mm)
    check_scalar("xi_t_mm", xi_t_mm, 0.0, D_mm)
    check_choice("zones", zones, ZONE_LAYOUTS)
    _common(D_mm, h_mm, gel, smp, ref_pH)
    cells = _curl_cells(Lh, Lv, xi_t_mm, xi_d_mm, d0_mm, D_mm, zones,
                        n_segments=_nseg(n_segments, Lv))
    plane = "yz" if (Lh == 1 or xi_t_mm == 0.0) else None
    return Scene("curling", tuple(cells), Lh, Lv, D_mm, h_mm, "square", gel, smp, ref_pH,
                 plane=plane)


def ring(Lv: int = 40, xi_d_mm: float = 1.0, *, d0_mm: float = 16.0, D_mm: float = 20.0,
         h_mm: float = 10.0, zones: str = "layer", gel: GelParams = PAA_PAPER, smp="pla",
         ref_pH: float = 2.0) -> Scene:
    """A single curling column long enough to close into a ring (Fig. 8a)."""
    s = curling_block(Lv, xi_d_mm, Lh=1, xi_t_mm=0.0, d0_mm=d0_mm, D_mm=D_mm, h_mm=h_mm,
                      zones=zones, gel=gel, smp=smp, ref_pH=ref_pH)
    return Scene("ring", s.cells, 1, s.Lv, D_mm, h_mm, "square", gel, smp, ref_pH, plane="yz")


def s_shape(Lv: int = 20, xi_d_mm: float = 1.0, *, d0_mm: float = 16.0, D_mm: float = 20.0,
            h_mm: float = 10.0, zones: str = "layer", gel: GelParams = PAA_PAPER, smp="pla",
            ref_pH: float = 2.0) -> Scene:
    """A curling column whose upper half has its frustums reversed (Fig. 8b)."""
    Lv = check_int("Lv", Lv, 2, 500)
    check_scalar("xi_d_mm", xi_d_mm, 0.0, D_mm)
    check_choice("zones", zones, ZONE_LAYOUTS)
    _common(D_mm, h_mm, gel, smp, ref_pH)
    cells = _curl_cells(1, Lv, 0.0, xi_d_mm, d0_mm, D_mm, zones, reverse_from=Lv // 2)
    return Scene("s_shape", tuple(cells), 1, Lv, D_mm, h_mm, "square", gel, smp, ref_pH,
                 plane="yz")


def elongation_block(Lv: int = 4, xi_d_mm: float = 0.3, *, d_e_mm: float = 9.8,
                     link_mm: float = 28.0, h_mm: float = 10.0, zones: str = "layer",
                     gel: GelParams = PAA_PAPER, smp="pla", ref_pH: float = 2.0) -> Scene:
    """Two mirrored columns of frustum cores linked by the SMP frame (Fig. 9).

    Our reading: cells of pitch ``link_mm`` (28 mm), bottom gel diameter d_e' = 9.8 mm,
    top d_e' + xi_d, the wider side of each core facing outward (+x / -x).
    """
    Lv = check_int("Lv", Lv, 1, 500)
    check_scalar("xi_d_mm", xi_d_mm, 0.0, link_mm)
    check_choice("zones", zones, ZONE_LAYOUTS)
    _common(link_mm, h_mm, gel, smp, ref_pH)
    cells = []
    for j in range(Lv):
        for i, sx in ((0, -1.0), (1, 1.0)):
            c = Cell(i, j, d_e_mm, d_e_mm + xi_d_mm, (0.0, 0.0), (sx * 0.5 * xi_d_mm, 0.0),
                     zone=_zone(zones, i, j, 2, Lv=Lv))
            _check_cell_fits(c, link_mm, "d_e_mm (+ xi_d_mm on top)")
            cells.append(c)
    return Scene("elongation", tuple(cells), 2, Lv, link_mm, h_mm, "square", gel, smp, ref_pH,
                 plane="xz")


def gripper(n_fingers: int = 3, Lv: int = 8, xi_d_mm: float = 1.0, *,
            object_shape: str = "cylinder", object_radius_mm: float = 25.0,
            base_radius_mm: float = 40.0, friction: float = 0.3, d0_mm: float = 16.0,
            D_mm: float = 20.0, h_mm: float = 10.0, zones: str = "layer",
            n_segments: int = 1, gel: GelParams = PAA_PAPER, smp="pla",
            ref_pH: float = 2.0) -> Scene:
    """2-4 curling fingers hanging from a palm (z = 0, pointing -z) around an object.

    Each finger is one curling column; its local -y axis points at the palm's axis so
    it curls inward. The object sits on the palm's axis, its centre half a finger below
    the palm: a sphere, or a cylinder coaxial with the palm (axis z, like a bottle
    grasped from above), so the open fingers never start inside it.
    """
    n_fingers = check_int("n_fingers", n_fingers, 2, 4)
    Lv = check_int("Lv", Lv, 1, 200)
    check_scalar("xi_d_mm", xi_d_mm, 0.0, D_mm)
    check_choice("object_shape", object_shape, ("cylinder", "sphere"))
    check_scalar("object_radius_mm", object_radius_mm, 0.0, 1000.0, lo_open=True)
    check_scalar("base_radius_mm", base_radius_mm, 0.0, 1000.0, lo_open=True)
    check_scalar("friction", friction, 0.0, 10.0)
    check_choice("zones", zones, ZONE_LAYOUTS)
    _common(D_mm, h_mm, gel, smp, ref_pH)
    if object_radius_mm + 0.5 * D_mm >= base_radius_mm:
        raise ValueError(
            f"object_radius_mm={object_radius_mm} leaves no room: fingers at base_radius_mm="
            f"{base_radius_mm} of width {D_mm} need object_radius_mm < {base_radius_mm - 0.5 * D_mm}")
    cells, fingers = [], []
    for k in range(n_fingers):
        a = 2.0 * math.pi * k / n_fingers
        radial = np.array([math.cos(a), math.sin(a), 0.0])
        ez = np.array([0.0, 0.0, -1.0])
        ey = radial.copy()                   # local +y outward: the finger curls to -y, inward
        ex = np.cross(ey, ez)
        R = tuple(tuple(map(float, row)) for row in np.column_stack([ex, ey, ez]))
        fingers.append(Finger(tuple(map(float, base_radius_mm * radial)), R))
        cells += _curl_cells(1, Lv, 0.0, xi_d_mm, d0_mm, D_mm, zones, finger=k,
                             n_segments=_nseg(n_segments, Lv))
    obj = RigidObject(object_shape, (0.0, 0.0, -0.5 * Lv * h_mm), float(object_radius_mm),
                      (0.0, 0.0, 1.0),
                      float(friction))
    return Scene("gripper", tuple(cells), 1, Lv, D_mm, h_mm, "square", gel, smp, ref_pH,
                 fingers=tuple(fingers), obj=obj)
