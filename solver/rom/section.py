"""Fibre sections of a scene's rods, precomputed once into plain arrays.

Geometry reading (``solver.scenes.scene``): cells stack along z in columns (layers),
columns sit side by side along x at pitch D; each finger of a gripper is its own rod
(one column) in its finger frame. The whole cross-section of a layer (Lh cells, D x D
each, or the ring of a single ``outer='circle'`` unit) is one rod section. The rod
axis passes through the centre of the outer section: x_c = (Lh - 1) D / 2, y = 0 in
scene coordinates; fibre coordinates (x, y) are relative to it.

Each rod has ``Lv * elements_per_unit`` two-node elements with one (midpoint)
quadrature point. The gel core of a cell at a quadrature point is the disc whose
diameter and centre offset are interpolated linearly in z between the cell's bottom
and top faces (generalised frustum).

Rules (``rule``):
* ``"compact"`` (default). Wall: a rule on the whole outer cell with positive SMP
  weight (2 x 2 Gauss on the square; the 7-point degree-5 disc rule on a circular
  outer wall), and the core's points with negative SMP weight. The SMP stress is linear
  in (x, y) inside a cell (plane sections, linear viscoelasticity, one temperature per
  cell), so wall resultants and tangents are exact. Gel: 7-point degree-5 disc rule
  (centre weight pi R^2/4, six points at radius R sqrt(2/3) with pi R^2/8); planar
  scenes integrate the disc's width function with 3-point Gauss-Chebyshev (2nd kind),
  also degree 5, and the square with 2-point Gauss along the in-plane axis. Per cell:
  3D 7 gel + 11 SMP points, planar 3 gel + 5 SMP points.
* ``"dense"``: positive weights only (verification). Gel: polar Gauss in r^2 x uniform
  angles; wall: polar from the core centre out to the square/circle, Gauss in r and in
  angle per side.

Shear and torsion constants per (element, cell): shear area 5/6 of the wall (and of
the gel) area; torsion constant of the solid outer rectangle (beta a b^3, or the ring's
polar moment for a circle) shared among cells by wall area, gel pi R^4 / 2. These are
rough (the resultants they feed are small in these structures).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KAPPA_SHEAR = 5.0 / 6.0


@dataclass(frozen=True, eq=False)
class SectionData:
    """Plain arrays of all rods' sections (flattened over rods x elements)."""

    planar: bool
    plane: str | None
    n_rods: int
    n_el: int                 # elements per rod
    elements_per_unit: int
    Le: float                 # element length, mm
    pt_off: np.ndarray        # (n_rods * n_el + 1,) int64
    pt_x: np.ndarray
    pt_y: np.ndarray
    pt_u: np.ndarray          # in-plane coordinate (planar kernels)
    pt_ws: np.ndarray
    pt_wg: np.ndarray
    pt_cell: np.ndarray       # int64, global scene cell index
    sh_off: np.ndarray
    sh_cell: np.ndarray
    sh_As: np.ndarray
    sh_Ag: np.ndarray
    sh_Jw: np.ndarray
    sh_Jg: np.ndarray
    cell_zone: np.ndarray
    cell_radius: np.ndarray   # mean gel radius per cell, mm
    rod_cells: np.ndarray     # (n_rods, Lv, Lh) global cell index
    rod_origin: np.ndarray    # (n_rods, 3)
    rod_rot: np.ndarray       # (n_rods, 3, 3) local -> global (columns = local axes)
    axis_offset: np.ndarray   # (3,) rod axis in the rod's local frame (x_c, 0, 0)
    area_mm2: float           # outer section area
    width_mm: float           # section size used for moment scaling

    @property
    def n_pts(self) -> int:
        return int(self.pt_off[-1])


# ----------------------------------------------------------------------------- rules
def _disc7(R):
    r = R * math.sqrt(2.0 / 3.0)
    pts = [(0.0, 0.0, math.pi * R * R / 4.0)]
    for k in range(6):
        a = k * math.pi / 3.0
        pts.append((r * math.cos(a), r * math.sin(a), math.pi * R * R / 8.0))
    return pts


def _cheb3(R):
    """1D rule for int f(t) 2 sqrt(R^2 - t^2) dt (Gauss-Chebyshev, 2nd kind, n = 3)."""
    out = []
    for i in (1, 2, 3):
        a = i * math.pi / 4.0
        out.append((R * math.cos(a), 2.0 * R * R * math.pi / 4.0 * math.sin(a) ** 2))
    return out


def _disc_polar(R, n_rho=4, n_theta=16):
    x, w = np.polynomial.legendre.leggauss(n_rho)
    rho = 0.5 * (x + 1.0) * R * R           # rho = r^2 in [0, R^2], dA = d rho d theta / 2
    wr = 0.5 * w * R * R
    pts = []
    for k in range(n_theta):
        a = (k + 0.5) * 2.0 * math.pi / n_theta
        for rh, ww in zip(rho, wr):
            r = math.sqrt(rh)
            pts.append((r * math.cos(a), r * math.sin(a), 0.5 * ww * 2.0 * math.pi / n_theta))
    return pts


def _wall_polar(cx, cy, R, outer, D, n_r=6, n_t=12):
    """Points of the wall between the core (centre (cx, cy), radius R, relative to the
    cell centre) and the outer boundary (square of side D or circle of diameter D)."""
    xg, wg = np.polynomial.legendre.leggauss(n_t)
    xr, wr = np.polynomial.legendre.leggauss(n_r)
    pts = []
    h = 0.5 * D
    if outer == "square":
        corners = [(h, h), (-h, h), (-h, -h), (h, -h)]
        angs = [math.atan2(py - cy, px - cx) for px, py in corners]
        # sides between consecutive corners, counter-clockwise from the first
        segs = []
        for i in range(4):
            a0 = angs[i - 1]
            a1 = angs[i]
            while a1 <= a0:
                a1 += 2.0 * math.pi
            segs.append((a0, a1))
    else:
        segs = [(k * math.pi / 2.0, (k + 1) * math.pi / 2.0) for k in range(4)]
    for a0, a1 in segs:
        for xt, wt in zip(xg, wg):
            a = 0.5 * (a0 + a1) + 0.5 * (a1 - a0) * xt
            ca, sa = math.cos(a), math.sin(a)
            if outer == "square":
                cands = []
                for nx, ny, off in ((1, 0, h - cx), (-1, 0, h + cx), (0, 1, h - cy),
                                    (0, -1, h + cy)):
                    dn = nx * ca + ny * sa
                    if dn > 1e-14:
                        cands.append(off / dn)
                ro = min(cands)
            else:
                b = cx * ca + cy * sa
                ro = -b + math.sqrt(b * b - (cx * cx + cy * cy - h * h))
            for xx, ww in zip(xr, wr):
                r = R + 0.5 * (ro - R) * (xx + 1.0)
                w = ww * 0.5 * (ro - R) * wt * 0.5 * (a1 - a0) * r
                pts.append((cx + r * ca, cy + r * sa, w))
    return pts


# --------------------------------------------------------------------------- builder
def build_sections(scene, elements_per_unit: int = 2, rule: str = "compact",
                   planar: bool | None = None) -> SectionData:
    """Fibre and shear points of every element of every rod of ``scene``."""
    if rule not in ("compact", "dense"):
        raise ValueError(f"rule={rule!r} is not one of ['compact', 'dense']")
    if elements_per_unit not in (1, 2, 4, 8):
        raise ValueError(f"elements_per_unit={elements_per_unit!r} is not one of [1, 2, 4, 8]")
    planar = scene.planar if planar is None else bool(planar)
    plane = scene.plane if planar else None
    if planar and plane not in ("xz", "yz"):
        raise ValueError(f"a planar section needs scene.plane 'xz' or 'yz', got {scene.plane!r}")
    Lh, Lv, D, h = scene.Lh, scene.Lv, scene.D_mm, scene.h_mm
    n_rods = max(1, len(scene.fingers))
    epu = int(elements_per_unit)
    n_el = Lv * epu
    Le = h / epu
    rod_cells = -np.ones((n_rods, Lv, Lh), dtype=np.int64)
    for idx, c in enumerate(scene.cells):
        f = c.finger if scene.fingers else 0
        if not (0 <= f < n_rods and 0 <= c.layer < Lv and 0 <= c.column < Lh):
            raise ValueError(f"cell {idx} (finger {c.finger}, layer {c.layer}, column "
                             f"{c.column}) lies outside the scene's {n_rods} x {Lv} x {Lh} grid")
        if rod_cells[f, c.layer, c.column] >= 0:
            raise ValueError(f"cell {idx} duplicates finger {f}, layer {c.layer}, "
                             f"column {c.column}")
        rod_cells[f, c.layer, c.column] = idx
    if np.any(rod_cells < 0):
        f, j, i = map(int, np.argwhere(rod_cells < 0)[0])
        raise ValueError(f"scene has no cell at finger {f}, layer {j}, column {i}")
    circle = scene.outer == "circle"
    if circle and Lh != 1:
        raise ValueError("outer='circle' (a ring) needs Lh == 1")
    xc_axis = 0.5 * (Lh - 1) * D
    A_out_cell = math.pi * D * D / 4.0 if circle else D * D
    if circle:
        J_outer = math.pi * (0.5 * D) ** 4 / 2.0
    else:
        a, b = Lh * D, D
        beta = 1.0 / 3.0 - 0.21 * (b / a) * (1.0 - (b / a) ** 4 / 12.0)
        J_outer = beta * a * b ** 3
    A_out = A_out_cell * Lh

    px, py, pws, pwg, pcell, pt_off = [], [], [], [], [], [0]
    sc, sAs, sAg, sJw, sJg, sh_off = [], [], [], [], [], [0]
    gq = D / (2.0 * math.sqrt(3.0))
    for r in range(n_rods):
        for e in range(n_el):
            j = e // epu
            zeta = ((e % epu) + 0.5) / epu
            for i in range(Lh):
                ci = int(rod_cells[r, j, i])
                cell = scene.cells[ci]
                d = cell.d_bottom_mm + zeta * (cell.d_top_mm - cell.d_bottom_mm)
                ox = cell.offset_bottom_mm[0] + zeta * (cell.offset_top_mm[0] -
                                                        cell.offset_bottom_mm[0])
                oy = cell.offset_bottom_mm[1] + zeta * (cell.offset_top_mm[1] -
                                                        cell.offset_bottom_mm[1])
                R = 0.5 * d
                cx = i * D - xc_axis            # cell centre relative to the rod axis
                pts = []                         # (x, y, ws, wg)
                if rule == "compact":
                    if planar:
                        if circle:
                            for t, w in _cheb3(0.5 * D):
                                pts.append(((cx + t, 0.0) if plane == "xz" else (cx, t))
                                           + (w, 0.0))
                        else:
                            for s in (-gq, gq):
                                pts.append(((cx + s, 0.0) if plane == "xz" else (cx, s))
                                           + (0.5 * D * D, 0.0))
                        for t, w in _cheb3(R):
                            pts.append(((cx + ox + t, oy) if plane == "xz" else (cx + ox, oy + t))
                                       + (-w, w))
                    else:
                        if circle:
                            for x, y, w in _disc7(0.5 * D):
                                pts.append((cx + x, y, w, 0.0))
                        else:
                            for sx in (-gq, gq):
                                for sy in (-gq, gq):
                                    pts.append((cx + sx, sy, 0.25 * D * D, 0.0))
                        for x, y, w in _disc7(R):
                            pts.append((cx + ox + x, oy + y, -w, w))
                else:
                    for x, y, w in _wall_polar(ox, oy, R, "circle" if circle else "square", D):
                        pts.append((cx + x, y, w, 0.0))
                    for x, y, w in _disc_polar(R):
                        pts.append((cx + ox + x, oy + y, 0.0, w))
                for x, y, ws, wgl in pts:
                    px.append(x)
                    py.append(y)
                    pws.append(ws)
                    pwg.append(wgl)
                    pcell.append(ci)
                A_gel = math.pi * R * R
                A_wall = A_out_cell - A_gel
                sc.append(ci)
                sAs.append(KAPPA_SHEAR * A_wall)
                sAg.append(KAPPA_SHEAR * A_gel)
                sJw.append(J_outer * A_wall / A_out if not circle else
                           J_outer - math.pi * R ** 4 / 2.0)
                sJg.append(math.pi * R ** 4 / 2.0)
            pt_off.append(len(px))
            sh_off.append(len(sc))
    px = np.array(px)
    py = np.array(py)
    pu = (px if plane == "xz" else py) if planar else np.zeros_like(px)
    if scene.fingers:
        origin = np.array([f.base_mm for f in scene.fingers], dtype=float)
        rot = np.array([f.rotation for f in scene.fingers], dtype=float)
    else:
        origin = np.zeros((1, 3))
        rot = np.eye(3)[None].copy()
    radius = np.array([0.25 * (c.d_bottom_mm + c.d_top_mm) for c in scene.cells])
    return SectionData(
        planar=planar, plane=plane, n_rods=n_rods, n_el=n_el, elements_per_unit=epu, Le=Le,
        pt_off=np.array(pt_off, dtype=np.int64), pt_x=px, pt_y=py, pt_u=np.ascontiguousarray(pu),
        pt_ws=np.array(pws), pt_wg=np.array(pwg), pt_cell=np.array(pcell, dtype=np.int64),
        sh_off=np.array(sh_off, dtype=np.int64), sh_cell=np.array(sc, dtype=np.int64),
        sh_As=np.array(sAs), sh_Ag=np.array(sAg), sh_Jw=np.array(sJw), sh_Jg=np.array(sJg),
        cell_zone=scene.zone_of_cell(), cell_radius=radius, rod_cells=rod_cells,
        rod_origin=origin, rod_rot=rot, axis_offset=np.array([xc_axis, 0.0, 0.0]),
        area_mm2=A_out, width_mm=math.sqrt(A_out))
