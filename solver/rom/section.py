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
* ``"compact"`` (default). The SMP stress is linear in (x, y) over all cells of one
  zone in a section (plane sections, linear viscoelasticity, one temperature per zone),
  so the wall only needs a rule exact for degree 2 on its area: per (element, zone)
  the wall's area moments (outer cells minus the gel discs, in closed form) are matched
  by 2 points c +- sigma (planar, weights A/2) or 4 points c +- sqrt(2) sigma_k e_k on
  the principal axes (3D, weights A/4). Wall resultants and tangents are then exact.
  Gel: per cell, a degree-3 disc rule: 2-point Gauss-Chebyshev (2nd kind) along the
  in-plane axis for planar scenes (t = +-R/2, weights pi R^2 / 2), 4 points at radius
  R / sqrt(2) (weights pi R^2 / 4) in 3D. The fibre strain varies by a few per cent
  over a disc, so the neglected 4th-order terms are ~1e-7 of the gel force; the
  ``"dense"`` rule checks this in the tests.
* ``"compact5"``: the same with degree-5 gel rules (3-point Gauss-Chebyshev; the
  7-point Radon rule: centre pi R^2/4, six points at R sqrt(2/3) with pi R^2/8).
* ``"dense"``: per cell, positive weights only (verification). Gel: polar Gauss in
  r^2 x uniform angles; wall: polar from the core centre out to the square/circle,
  Gauss in r and in angle per side.
Points carry an SMP weight ``ws`` and a gel weight ``wg`` (one of them zero), and a
representative cell (for its zone, pH state and temperature).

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


def _cheb(R, n):
    """1D rule for int f(t) 2 sqrt(R^2 - t^2) dt (Gauss-Chebyshev, 2nd kind, n points,
    exact to degree 2n - 1)."""
    out = []
    for i in range(1, n + 1):
        a = i * math.pi / (n + 1)
        out.append((R * math.cos(a), 2.0 * R * R * math.pi / (n + 1) * math.sin(a) ** 2))
    return out


def _disc4(R):
    r = R / math.sqrt(2.0)
    return [(r * math.cos(a), r * math.sin(a), math.pi * R * R / 4.0)
            for a in (0.25 * math.pi, 0.75 * math.pi, 1.25 * math.pi, 1.75 * math.pi)]


def _moments_outer(cx, D, circle):
    """(A, Sx, Sy, Ixx, Iyy, Ixy) of the outer cell centred at (cx, 0); I about the axis."""
    if circle:
        A = math.pi * D * D / 4.0
        i0 = math.pi * (0.5 * D) ** 4 / 4.0
    else:
        A = D * D
        i0 = D ** 4 / 12.0
    return np.array([A, A * cx, 0.0, i0 + A * cx * cx, i0, 0.0])


def _moments_disc(xd, yd, R):
    A = math.pi * R * R
    i0 = math.pi * R ** 4 / 4.0
    return np.array([A, A * xd, A * yd, i0 + A * xd * xd, i0 + A * yd * yd, A * xd * yd])


def _wall_rule(m, planar, plane):
    """Positive points (x, y, w) matching the wall moments m up to degree 2."""
    A = m[0]
    c = np.array([m[1], m[2]]) / A
    cov = np.array([[m[3], m[5]], [m[5], m[4]]]) / A - np.outer(c, c)
    if planar:
        k = 0 if plane == "xz" else 1
        sig = math.sqrt(max(cov[k, k], 0.0))
        pts = []
        for sgn in (-1.0, 1.0):
            p = c.copy()
            p[k] += sgn * sig
            if k == 0:
                p[1] = 0.0
            else:
                p[0] = 0.0
            pts.append((p[0], p[1], 0.5 * A))
        return pts
    lam, vec = np.linalg.eigh(0.5 * (cov + cov.T))
    pts = []
    for k in range(2):
        a = math.sqrt(2.0 * max(lam[k], 0.0))
        for sgn in (-1.0, 1.0):
            p = c + sgn * a * vec[:, k]
            pts.append((p[0], p[1], 0.25 * A))
    return pts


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
    if rule not in ("compact", "compact5", "dense"):
        raise ValueError(f"rule={rule!r} is not one of ['compact', 'compact5', 'dense']")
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
    zone_of = scene.zone_of_cell()
    for r in range(n_rods):
        for e in range(n_el):
            j = e // epu
            zeta = ((e % epu) + 0.5) / epu
            wall_m = {}            # zone -> (moments, representative cell)
            shear = {}             # zone -> [As, Ag, Jw, Jg, cell]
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
                xd, yd = cx + ox, oy            # gel disc centre
                z = int(zone_of[ci])
                pts = []                         # (x, y, ws, wg)
                if rule == "dense":
                    for x, y, w in _wall_polar(ox, oy, R, "circle" if circle else "square", D):
                        pts.append((cx + x, y, w, 0.0))
                    for x, y, w in _disc_polar(R):
                        pts.append((xd + x, yd + y, 0.0, w))
                else:
                    m = _moments_outer(cx, D, circle) - _moments_disc(xd, yd, R)
                    if z in wall_m:
                        wall_m[z][0] += m
                    else:
                        wall_m[z] = [m, ci]
                    if planar:
                        for t, w in _cheb(R, 2 if rule == "compact" else 3):
                            pts.append(((xd + t, 0.0) if plane == "xz" else (0.0, yd + t))
                                       + (0.0, w))
                    else:
                        for x, y, w in (_disc4(R) if rule == "compact" else _disc7(R)):
                            pts.append((xd + x, yd + y, 0.0, w))
                for x, y, ws, wgl in pts:
                    px.append(x)
                    py.append(y)
                    pws.append(ws)
                    pwg.append(wgl)
                    pcell.append(ci)
                A_gel = math.pi * R * R
                A_wall = A_out_cell - A_gel
                sh = shear.setdefault(z, [0.0, 0.0, 0.0, 0.0, ci])
                sh[0] += KAPPA_SHEAR * A_wall
                sh[1] += KAPPA_SHEAR * A_gel
                sh[2] += (J_outer * A_wall / A_out if not circle else
                          J_outer - math.pi * R ** 4 / 2.0)
                sh[3] += math.pi * R ** 4 / 2.0
            for z, (m, ci) in wall_m.items():
                for x, y, w in _wall_rule(m, planar, plane):
                    px.append(x)
                    py.append(y)
                    pws.append(w)
                    pwg.append(0.0)
                    pcell.append(ci)
            for z, (As, Ag, Jw, Jg, ci) in shear.items():
                sc.append(ci)
                sAs.append(As)
                sAg.append(Ag)
                sJw.append(Jw)
                sJg.append(Jg)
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


# ------------------------------------------------------- compliant-law constants
#: columns of the compliant law's per-point cell constants (``cell_constants``)
CC_SIZE = 37
#: the core-shift columns among them (zeroing them switches the shifts off)
CC_SHIFT = slice(20, 32)


def cell_constants(scene, sec: SectionData, nu: float, law: str = "svk",
                   E_wall_MPa: float | None = None) -> np.ndarray:
    """(n_pts, CC_SIZE) hoop constants (k11, c1, c2, c3), lever-arm weights (alpha_x,
    beta_x, alpha_y, beta_y, in the kernel's own x / y order, see ``_cell_law``, "Lever
    arms") and Poisson-force offsets (dx1, dx2, dy1, dy2, same order; ``_cell_law``,
    "Poisson force") of every gel fibre point (0 on wall points) for the compliant
    section law; column 12 the wall's strain law on every point (``_wall_law.LAWS``),
    13-19 the neo-Hookean hoop constants (a_d, r_d and r_v cubics; 0 for SVK), 20-31 the
    core's shift constants (``core_shift.core_constants``: rollers-shift cubics along
    the kernel's x and y, its hole-strain range, load compliance times the wall
    modulus, kernel order; 0 when ``E_wall_MPa``, the relaxed wall modulus they are
    solved with, is None); 32-36 the neo-Hookean wall's Poisson-force offset at zero
    hole strain (x, y; 8-11 then hold its slopes, all from the exact gel-filled section,
    ``core_shift.poisson_fit``) and its second-moment ratio minus 1 (quadratic in the
    hole strain; ``_cell_law``, "Poisson force"), 0 for SVK or without ``E_wall_MPa``.

    The section's lateral stretch is the area-weighted least-squares slope of the
    deformed lateral position on the reference one, the measure of the FEM's section
    planes: mu = tau + sum_p beta_p s_p / sum_p alpha_p. Per cell k (``wall_modes.
    _lever_data``: g, w, Iw, A X_c^2; gel second moment I_g about the cell centre)
    sum alpha = A X_c^2 + I_g + Iw and sum beta = g_k + I_g + w_k, spread over the
    cell's gel points by their gel weight.

    Per element, the row of the element's layer at its quadrature height (gel
    diameters and offsets interpolated in z, as the fibre rule) is solved by
    ``wall_modes.row_constants_nonlinear``: the plane-strain wall of the whole row (a
    ring for ``outer='circle'``) with every hole expanding, each cell's constants from
    its own wall (cached per row geometry).
    """
    from . import core_shift, wall_modes
    from ._wall_law import LAWS
    out = np.zeros((sec.n_pts, CC_SIZE))
    out[:, 12] = LAWS[law]
    swap = sec.planar and sec.plane == "yz"     # the planar kernel's x is then y

    epu = sec.elements_per_unit
    for r in range(sec.n_rods):
        for e in range(sec.n_el):
            g = r * sec.n_el + e
            j = e // epu
            zeta = ((e % epu) + 0.5) / epu
            row = []
            for i in range(scene.Lh):
                cell = scene.cells[int(sec.rod_cells[r, j, i])]
                d = cell.d_bottom_mm + zeta * (cell.d_top_mm - cell.d_bottom_mm)
                ox = cell.offset_bottom_mm[0] + zeta * (cell.offset_top_mm[0] -
                                                        cell.offset_bottom_mm[0])
                oy = cell.offset_bottom_mm[1] + zeta * (cell.offset_top_mm[1] -
                                                        cell.offset_bottom_mm[1])
                row.append((d, ox, oy))
            cc = wall_modes.row_constants_nonlinear(row, scene.D_mm, scene.outer, nu, law)
            shifts = (np.zeros((scene.Lh, core_shift.N_CONST)) if E_wall_MPa is None else
                      core_shift.core_constants(row, scene.D_mm, scene.outer, nu, scene.gel,
                                                scene.ref_pH, E_wall_MPa, law))
            pts = range(int(sec.pt_off[g]), int(sec.pt_off[g + 1]))
            wcol = np.zeros(scene.Lh)
            for p in pts:
                if sec.pt_wg[p] != 0.0:
                    wcol[scene.cells[int(sec.pt_cell[p])].column] += sec.pt_wg[p]
            for p in pts:
                if sec.pt_wg[p] != 0.0:
                    if sec.pt_ws[p] != 0.0:
                        raise ValueError("a fibre point carries both wall and gel weight; "
                                         "the compliant law needs separate points")
                    i = scene.cells[int(sec.pt_cell[p])].column
                    out[p, :4] = cc[i, 1:5]
                    d, ox, oy = row[i]
                    A_g, I0 = math.pi * d * d / 4.0, math.pi * d ** 4 / 64.0
                    f = sec.pt_wg[p] / wcol[i]
                    gx, wx, wy, Iwx, Iwy, AX2 = cc[i, 5:11]
                    Igx, Igy = I0 + A_g * ox * ox, I0 + A_g * oy * oy
                    ax, bx = f * (AX2 + Igx + Iwx), f * (gx + Igx + wx)
                    ay, by = f * (Igy + Iwy), f * (Igy + wy)
                    out[p, 4:8] = (ay, by, ax, bx) if swap else (ax, bx, ay, by)
                    dx1, dx2, dy1, dy2 = cc[i, 11:15]
                    out[p, 8:12] = (dy1, dy2, dx1, dx2) if swap else (dx1, dx2, dy1, dy2)
                    out[p, 13:20] = cc[i, 15:22]
                    a = shifts[i, :12]
                    if swap:          # kernel x is y: swap the axes of cubics and C
                        a = np.concatenate([a[3:6], a[0:3], a[6:8], a[[11, 10, 9, 8]]])
                    out[p, CC_SHIFT] = a
                    if law != "svk" and E_wall_MPa is not None:
                        # neo-Hookean wall: the Poisson force's offsets and second
                        # moment from the exact gel-filled section (``core_shift.
                        # poisson_fit``) instead of the empty hole's row solve
                        px, py, rq = shifts[i, 12:15], shifts[i, 15:18], shifts[i, 18:21]
                        if swap:
                            px, py = py, px
                        out[p, 8:12] = (px[1], px[2], py[1], py[2])
                        out[p, 32:34] = (px[0], py[0])
                        out[p, 34:37] = rq
    out.setflags(write=False)
    return out
