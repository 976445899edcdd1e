"""Structured hexahedral meshes of units and blocks for the full 3D FEM (mm).

Geometry reading (fixed by the architect)
-----------------------------------------
* A **unit** is a hydrogel core inside an SMP wall, height ``h`` (default 10 mm) along
  z. The gel core spans the full height with its axis along z. It is a cylinder
  (diameter ``d``) or a cone frustum (diameter ``d_b`` at the unit's bottom face,
  ``d_t`` at its top face), optionally eccentric: its axis is offset by
  ``(ex, ey)`` from the unit centre.
* The unit's outer boundary is a **circle** of diameter ``D`` (default 20 mm; a ring,
  the single-unit case) or a **square** of side ``D`` (a frame cell, used for blocks so
  that neighbouring cells share faces).
* A **block** is a grid of cells: ``Lh`` columns along x (cell centres at
  ``x = i*D, y = 0``) and ``Lv`` layers along z (layer ``j`` spans
  ``j*h <= z <= (j+1)*h``); every cell has its own gel geometry (bending block:
  ``d_i = d_0 + i*xi_t`` per column; curling block: frustum top/bottom diameters).
* Cells stack conformingly: gel meets gel and wall meets wall at shared nodes between
  layers, and neighbouring columns share their x-faces (square frames only).
  **Layer-interface rule:** the gel section (diameter and axis offset) at the interface
  between layer ``j`` and ``j+1`` of a column is taken from the cell **below**
  (its ``d_top_mm`` and ``offset_mm``). If the cell above declares a different bottom
  diameter or offset, a ``UserWarning`` is issued and the cell above is meshed as a
  frustum (or slanted core) from the interface section to its own top section. For the
  standard blocks the two agree and nothing changes.

Mesh
----
Each cell cross-section is an O-grid ("butterfly"): an inner ``m x m`` block in the gel
core (``m = n_circ/4``; for a centred core the square of half-side
``ALPHA_INNER * r_gel``), an O-ring of ``n_gel_radial`` gel elements from that block to
the gel circle, and an O-ring of ``n_wall_radial`` SMP elements from the gel circle to
the outer circle/square. The gel/wall interface is one shared node set (tied).

The ``n_circ`` outer-boundary nodes lie on equiangular rays from the unit centre (on
the square: ``y = (D/2) tan(phi)`` along each side, the same on every cell, so the
x-faces of neighbouring columns coincide node for node; elements along a frame side are
up to 2x longer near its corners). Centred core: the gel circle is a regular
``n_circ``-gon and all gel and wall lines are radial. Eccentric core (axis at ``c``):

* ring (``outer="circle"``): the gel part is the centred butterfly translated by ``c``
  (regular polygon) and the wall lines join it to the fixed outer nodes (nested
  circles, valid for any eccentricity that leaves a wall);
* frame (``outer="square"``): all section lines are the rays from ``c`` through the
  fixed outer nodes (the gel polygon is then irregular; the wall cannot fold whatever
  the eccentricity); the inner block is the transfinite interpolation of the
  quadrilateral whose corners lie on the rays of outer nodes ``0, m, 2m, 3m``.

Every section is checked; a core so eccentric that the structured grid would invert
(only very small cores pushed into a corner, e.g. d = 2 mm at 0.9 of the free travel
diagonally) raises ``ValueError`` naming the cell's ``offset_mm``.

The section is extruded along z with ``nz_per_layer`` elements per layer, the gel
radius (and axis offset) varying linearly in z inside a layer. Nodes are generated on
shared index grids (one z-stack of section nodes per column; column ``c`` reuses column
``c-1``'s x-face nodes), so no coordinate merging is needed and no duplicates arise.

Element volumes are exact for the polygonal geometry: a centred or ring gel core is an
``n_circ``-gon prism/frustum, so its volume error against the true circle is
``1 - sin(2 pi/N) N/(2 pi) ~ (2 pi/N)^2/6`` (second order in ``1/n_circ``).

Hexahedra use the VTK / Abaqus C3D8 node order (nodes 0-3 counter-clockwise on the
bottom face seen from +z, 4-7 above them) and have positive Jacobians.

Measured generation time (this machine, 2 shared cores, 3x20 bending block, best of
3): 11.7k hexes 4 ms (s = 4 mm), 94k hexes 20 ms (1.8 mm), 459k hexes 0.12 s (1.0 mm;
up to 0.34 s under load). ``element_volumes``/``corner_jacobians`` on 459k hexes take
~0.9 s / ~0.65 s; ``write_vtu`` ~1.2 s.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .._validate import check_choice, check_int, check_scalar

__all__ = [
    "ALPHA_INNER", "MIN_WALL_MM", "GEL", "WALL", "HexMesh",
    "build_block_mesh", "build_unit_mesh", "write_vtu", "hex_corner_jacobians",
    "hex_volumes",
]

#: inner square half-side as a fraction of the local gel radius
ALPHA_INNER = 0.5
#: minimum SMP wall thickness between gel circle and outer boundary (mm)
MIN_WALL_MM = 0.05
#: region codes
GEL, WALL = 0, 1

# natural coordinates of the 8 VTK hexahedron nodes
_HEX_XI = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                    [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=np.float64)


# --------------------------------------------------------------------------- dataclass
@dataclass(frozen=True, eq=False, repr=False)
class HexMesh:
    """Hexahedral mesh of a unit or a block (arrays are read-only).

    Attributes
    ----------
    nodes : (n, 3) float64, mm.
    hexes : (m, 8) int64, VTK/C3D8 node order, positive Jacobian.
    region : (m,) int8, ``GEL`` = 0, ``WALL`` = 1 (SMP).
    cell_index : (m,) int64, index of the element's cell in the ``cells`` input list.
    layer, column : (m,) int64, the element's cell layer (z) and column (x).
    bottom, top : node indices on ``z = 0`` and ``z = Lv*h``.
    gel_surface_bottom, gel_surface_top : gel node indices on those faces (the gel
        circle nodes, shared with the wall, are included).
    gel_wall_interface : node indices on the tied gel/wall interface (all z).
    outer : ``"circle"`` or ``"square"``; ``D_mm``, ``h_mm``; ``n_columns``,
        ``n_layers``; ``n_circ``, ``n_gel_radial``, ``n_wall_radial``,
        ``nz_per_layer``: the divisions used.
    """

    nodes: np.ndarray
    hexes: np.ndarray
    region: np.ndarray
    cell_index: np.ndarray
    layer: np.ndarray
    column: np.ndarray
    bottom: np.ndarray
    top: np.ndarray
    gel_surface_bottom: np.ndarray
    gel_surface_top: np.ndarray
    gel_wall_interface: np.ndarray
    outer: str
    D_mm: float
    h_mm: float
    n_columns: int
    n_layers: int
    n_circ: int
    n_gel_radial: int
    n_wall_radial: int
    nz_per_layer: int

    def __post_init__(self):
        for name in ("nodes", "hexes", "region", "cell_index", "layer", "column", "bottom",
                     "top", "gel_surface_bottom", "gel_surface_top", "gel_wall_interface"):
            getattr(self, name).flags.writeable = False

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.hexes.shape[0])

    def __repr__(self) -> str:
        return (f"HexMesh({self.outer}, {self.n_columns}x{self.n_layers} cells, "
                f"{self.n_nodes} nodes, {self.n_elements} hexes, n_circ={self.n_circ}, "
                f"n_gel_radial={self.n_gel_radial}, n_wall_radial={self.n_wall_radial}, "
                f"nz_per_layer={self.nz_per_layer})")

    def element_volumes(self) -> np.ndarray:
        """(m,) element volumes in mm^3 (2x2x2 Gauss, exact for trilinear hexes)."""
        return hex_volumes(self.nodes, self.hexes)

    def corner_jacobians(self) -> np.ndarray:
        """(m, 8) Jacobian determinants of the trilinear map at the 8 corners."""
        return hex_corner_jacobians(self.nodes, self.hexes)

    def to_meshio(self, point_data: Mapping[str, Any] | None = None,
                  cell_data: Mapping[str, Any] | None = None):
        """A ``meshio.Mesh`` with cell data ``region``, ``cell_index``, ``layer``,
        ``column`` plus any extra ``point_data`` ((n, ...) arrays) / ``cell_data``
        ((m, ...) arrays)."""
        import meshio

        cd = {"region": [np.asarray(self.region, dtype=np.int32)],
              "cell_index": [np.asarray(self.cell_index)],
              "layer": [np.asarray(self.layer)],
              "column": [np.asarray(self.column)]}
        for k, v in (cell_data or {}).items():
            arr = np.asarray(v)
            if arr.ndim == 0 or arr.shape[0] != self.n_elements:
                raise ValueError(f"cell_data[{k!r}] has shape {arr.shape}; expected first "
                                 f"dimension n_elements={self.n_elements}")
            cd[k] = [arr]
        pd = {}
        for k, v in (point_data or {}).items():
            arr = np.asarray(v)
            if arr.ndim == 0 or arr.shape[0] != self.n_nodes:
                raise ValueError(f"point_data[{k!r}] has shape {arr.shape}; expected first "
                                 f"dimension n_nodes={self.n_nodes}")
            pd[k] = arr
        return meshio.Mesh(np.asarray(self.nodes), [("hexahedron", np.asarray(self.hexes))],
                           point_data=pd, cell_data=cd)

    def to_skfem(self):
        """A ``skfem.MeshHex1`` (nodes reordered to scikit-fem's convention) with
        subdomains ``"gel"`` and ``"wall"`` (element index arrays)."""
        from skfem import MeshHex1
        from skfem.io.meshio import INV_HEX_MAPPING

        t = np.ascontiguousarray(np.asarray(self.hexes).T[INV_HEX_MAPPING[:8]])
        subdomains = {"gel": np.flatnonzero(self.region == GEL),
                      "wall": np.flatnonzero(self.region == WALL)}
        mesh = MeshHex1(np.ascontiguousarray(np.asarray(self.nodes).T), t, validate=False)
        return mesh.with_subdomains(subdomains)


def write_vtu(mesh: HexMesh, path, point_data: Mapping[str, Any] | None = None,
              cell_data: Mapping[str, Any] | None = None) -> None:
    """Write ``mesh`` (plus optional point/cell data) as a VTU file for ParaView."""
    import meshio

    meshio.write(str(path), mesh.to_meshio(point_data, cell_data), file_format="vtu")


# ------------------------------------------------------------------- hex geometry helpers
def _shape_derivatives(xi: np.ndarray) -> np.ndarray:
    """(p, 8, 3) derivatives of the trilinear shape functions at natural points xi (p, 3)."""
    xi = np.asarray(xi, dtype=np.float64)
    a = _HEX_XI[None, :, :]              # (1, 8, 3)
    f = 1.0 + a * xi[:, None, :]         # (p, 8, 3) factors (1 + a_k xi_k)
    d = np.empty_like(f)
    d[..., 0] = a[..., 0] * f[..., 1] * f[..., 2]
    d[..., 1] = a[..., 1] * f[..., 0] * f[..., 2]
    d[..., 2] = a[..., 2] * f[..., 0] * f[..., 1]
    return d / 8.0


def _jac_dets(nodes: np.ndarray, hexes: np.ndarray, xi: np.ndarray,
              chunk: int = 65536) -> np.ndarray:
    dN = _shape_derivatives(xi)          # (p, 8, 3)
    m = hexes.shape[0]
    out = np.empty((m, dN.shape[0]))
    for s in range(0, m, chunk):
        X = nodes[hexes[s:s + chunk]]    # (e, 8, 3)
        J = np.swapaxes(X, 1, 2)[:, None] @ dN[None]   # (e, p, 3, 3): d x_a / d xi_b
        out[s:s + chunk] = np.linalg.det(J)
    return out


def hex_corner_jacobians(nodes: np.ndarray, hexes: np.ndarray) -> np.ndarray:
    """(m, 8) Jacobian determinants of trilinear hexes at their 8 corner nodes."""
    return _jac_dets(np.asarray(nodes, float), np.asarray(hexes), _HEX_XI)


def hex_volumes(nodes: np.ndarray, hexes: np.ndarray) -> np.ndarray:
    """(m,) volumes of trilinear hexes (2x2x2 Gauss, exact)."""
    g = 1.0 / math.sqrt(3.0)
    return _jac_dets(np.asarray(nodes, float), np.asarray(hexes), _HEX_XI * g).sum(axis=1)


# ----------------------------------------------------------------------- section topology
def _circle_unit(N: int) -> np.ndarray:
    """(N, 2) unit-circle directions, node 0 at -135 deg (aligned with square corners)."""
    th = -0.75 * np.pi + 2.0 * np.pi * np.arange(N) / N
    return np.column_stack([np.cos(th), np.sin(th)])


def _outer_points(N: int, outer: str, D: float) -> np.ndarray:
    """(N, 2) outer-boundary nodes relative to the unit centre: equiangular on the circle
    of diameter D, or the equiangular rays' hits on the square of side D (so a centred
    core gives a regular gel polygon and straight radial lines)."""
    u = _circle_unit(N)
    if outer == "circle":
        return 0.5 * D * u
    return 0.5 * D * u / np.abs(u).max(axis=1, keepdims=True)


@dataclass(frozen=True)
class _Section:
    """Cross-section topology: inner grid ids ``i + (m+1) j``, then ring levels
    ``1..L`` with ids ``n_in + (lev-1) N + k``."""

    N: int
    n_gr: int
    n_wr: int
    n2: int
    quads: np.ndarray   # (nq, 4) counter-clockwise
    quad_region: np.ndarray  # (nq,) int8
    rings: np.ndarray   # (L+1, N) node ids of ring levels (0 = inner square perimeter)
    gel_nodes: np.ndarray    # node ids inside/on the gel (incl. interface)
    left_face: np.ndarray    # outer-ring ids on x = -D/2 (square), ordered +y -> -y
    right_face: np.ndarray   # outer-ring ids on x = +D/2 matching left_face of next cell


def _section(N: int, n_gr: int, n_wr: int) -> _Section:
    m = N // 4
    L = n_gr + n_wr
    n_in = (m + 1) ** 2
    k = np.arange(N)
    side, t = k // m, k % m
    i0 = np.select([side == 0, side == 1, side == 2, side == 3], [t, m, m - t, 0])
    j0 = np.select([side == 0, side == 1, side == 2, side == 3], [0, t, m, m - t])
    rings = np.empty((L + 1, N), dtype=np.int64)
    rings[0] = i0 + (m + 1) * j0
    rings[1:] = n_in + np.arange(L)[:, None] * N + k[None, :]

    ii, jj = np.meshgrid(np.arange(m), np.arange(m), indexing="xy")
    ii, jj = ii.ravel(), jj.ravel()
    q_in = np.column_stack([ii + (m + 1) * jj, ii + 1 + (m + 1) * jj,
                            ii + 1 + (m + 1) * (jj + 1), ii + (m + 1) * (jj + 1)])
    kp = (k + 1) % N
    q_ring = [np.column_stack([rings[lev, k], rings[lev + 1, k], rings[lev + 1, kp],
                               rings[lev, kp]]) for lev in range(L)]
    quads = np.concatenate([q_in] + q_ring).astype(np.int64)
    quad_region = np.concatenate([np.full(m * m + n_gr * N, GEL, np.int8),
                                  np.full(n_wr * N, WALL, np.int8)])
    gel_nodes = np.concatenate([np.arange(n_in), rings[1:n_gr + 1].ravel()])
    j = np.arange(m + 1)
    left_face = rings[L, (3 * m + j) % N]
    right_face = rings[L, 2 * m - j]
    return _Section(N, n_gr, n_wr, n_in + L * N, quads, quad_region, rings, gel_nodes,
                    left_face, right_face)


def _gel_directions(outer_pts: np.ndarray, c: np.ndarray, ray: bool) -> np.ndarray:
    """(Z, N, 2) unit directions of the section's lines from the gel centre ``c`` (Z, 2).

    ``ray=True`` (square frame): the rays from ``c`` to the fixed outer-boundary nodes,
    so every wall line lies on a ray from the gel axis and cannot cross its neighbours.
    ``ray=False`` (ring): equiangular directions, the gel part is the centred butterfly
    translated by ``c`` (regular gel polygon) and the wall levels are nested circles,
    valid for any eccentricity that leaves a wall."""
    N = outer_pts.shape[0]
    if not ray:
        return np.broadcast_to(_circle_unit(N)[None], (c.shape[0], N, 2))
    d = outer_pts[None] - c[:, None, :]
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _section_xy(sec: _Section, r: np.ndarray, c: np.ndarray,
                outer_pts: np.ndarray, ray: bool) -> np.ndarray:
    """(Z, n2, 2) section node positions relative to the unit centre for gel radius
    ``r`` (Z,) and gel-axis offset ``c`` (Z, 2) at Z levels.

    Every gel node lies on the line from ``c`` in the direction of
    :func:`_gel_directions`: gel circle at radius ``r``, inner quadrilateral Q
    (vertices at radius ``sqrt(2) ALPHA_INNER r`` on the lines ``k = 0, m, 2m, 3m``),
    the gel ring levels evenly between Q and the circle; the wall levels are evenly
    spaced on the straight segments from the gel circle to the outer nodes. The inner
    block is the transfinite interpolation of Q's edges. Centred core (and any ring
    core): Q is the square of half-side ``ALPHA_INNER r`` and the gel lines are
    radial."""
    Z, N = r.shape[0], sec.N
    m = N // 4
    u = _gel_directions(outer_pts, c, ray)                             # (Z, N, 2)
    cz = c[:, None, :]
    circ = cz + r[:, None, None] * u
    # inner quadrilateral and the rays' hits on its edges
    V = cz + (math.sqrt(2.0) * ALPHA_INNER * r)[:, None, None] * u[:, ::m]   # (Z, 4, 2)
    q = np.arange(N) // m
    Vq = V[:, q]
    E = V[:, (q + 1) % 4] - Vq
    lam = -_cross(u, Vq - cz) / _cross(u, E)
    inner = Vq + lam[..., None] * E                                    # (Z, N, 2)

    out = np.empty((Z, sec.n2, 2))
    n_in = (m + 1) ** 2
    # transfinite interpolation of the inner block from its four edges
    i = np.arange(m + 1)
    Bt = inner[:, i % N]                        # bottom, i = 0..m  (k = i)
    Rt = inner[:, (m + i) % N]                  # right,  j = 0..m  (k = m + j)
    Tp = inner[:, (3 * m - i) % N]              # top,    i = 0..m  (k = 3m - i)
    Lf = inner[:, (4 * m - i) % N]              # left,   j = 0..m  (k = 4m - j)
    xi = (i / m)[None, None, :, None]           # varies with i (last grid axis)
    eta = (i / m)[None, :, None, None]          # varies with j
    V00, V10, V11, V01 = (V[:, k][:, None, None, :] for k in range(4))
    G = ((1 - eta) * Bt[:, None, :, :] + eta * Tp[:, None, :, :]
         + (1 - xi) * Lf[:, :, None, :] + xi * Rt[:, :, None, :]
         - ((1 - xi) * (1 - eta) * V00 + xi * (1 - eta) * V10 + xi * eta * V11
            + (1 - xi) * eta * V01))                                   # (Z, j, i, 2)
    out[:, :n_in] = G.reshape(Z, n_in, 2)
    s_g = (np.arange(1, sec.n_gr + 1) / sec.n_gr)[None, :, None, None]
    s_w = (np.arange(1, sec.n_wr + 1) / sec.n_wr)[None, :, None, None]
    rings = out[:, n_in:].reshape(Z, sec.n_gr + sec.n_wr, N, 2)
    rings[:, :sec.n_gr] = (1.0 - s_g) * inner[:, None] + s_g * circ[:, None]
    rings[:, sec.n_gr:] = (1.0 - s_w) * circ[:, None] + s_w * outer_pts[None, None]
    return out


def _min_corner_cross(xy: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """(Z,) smallest 2D corner cross product of the section quads at each level; the
    hexes' corner Jacobians are these times the (positive) element height / 8."""
    out = np.empty(xy.shape[0])
    step = max(1, 2_000_000 // max(1, quads.size))     # bound the temporaries
    for z0 in range(0, xy.shape[0], step):
        P = xy[z0:z0 + step, quads]                    # (z, nq, 4, 2)
        a = np.roll(P, -1, axis=2) - P
        b = np.roll(P, 1, axis=2) - P
        out[z0:z0 + step] = _cross(a, b).min(axis=(1, 2))
    return out


# ----------------------------------------------------------------------------- input
def _transition_profile(rb, rt, ob, ot, nz):
    """Gel radius/offset at every z level of a column whose stacked cells disagree at
    their shared faces: the interface takes the mean section, each cell reaches its own
    bottom section one element layer above it and its own top one layer below its top."""
    Lv = rb.shape[0]
    r_if = np.empty(Lv + 1)
    o_if = np.empty((Lv + 1, 2))
    r_if[0], r_if[-1], o_if[0], o_if[-1] = rb[0], rt[-1], ob[0], ot[-1]
    r_if[1:-1] = 0.5 * (rt[:-1] + rb[1:])
    o_if[1:-1] = 0.5 * (ot[:-1] + ob[1:])
    r = np.empty(Lv * nz + 1)
    o = np.empty((Lv * nz + 1, 2))
    t = (np.arange(1, nz) - 1) / (nz - 2)
    for j in range(Lv):
        r[j * nz] = r_if[j]
        o[j * nz] = o_if[j]
        r[j * nz + 1:(j + 1) * nz] = rb[j] + (rt[j] - rb[j]) * t
        o[j * nz + 1:(j + 1) * nz] = ob[j] + (ot[j] - ob[j]) * t[:, None]
    r[-1], o[-1] = r_if[-1], o_if[-1]
    return r, o


def _get(rec, key, default=None):
    if isinstance(rec, Mapping):
        return rec.get(key, default)
    return getattr(rec, key, default)


def _common(cells: Sequence, key: str, given, default: float) -> float:
    vals = {check_scalar(f"cells[{n}].{key}", v, 0.0, math.inf, lo_open=True)
            for n, v in enumerate(_get(c, key) for c in cells) if v is not None}
    if given is not None:
        vals.add(check_scalar(key, given, 0.0, math.inf, lo_open=True))
    if len(vals) > 1:
        raise ValueError(f"{key} must be common to all cells; got values {sorted(vals)}")
    return vals.pop() if vals else default


def _parse_cells(cells, D, outer):
    parsed = []
    for n, c in enumerate(cells):
        col = check_int(f"cells[{n}].column", _get(c, "column"), 0)
        lay = check_int(f"cells[{n}].layer", _get(c, "layer"), 0)
        off = _get(c, "offset_mm", None)
        if off is None:
            off = _get(c, "offset_top_mm", (0.0, 0.0))
        off_bot = _get(c, "offset_bottom_mm", None)
        off_bot = off if off_bot is None else off_bot
        pair = []
        for key, o in (("offset_mm", off), ("offset_bottom_mm", off_bot)):
            try:
                ex, ey = (float(v) for v in o)
            except (TypeError, ValueError):
                raise ValueError(f"cells[{n}].{key}={o!r} must be a pair (ex, ey) of "
                                 "finite numbers in mm") from None
            ex = check_scalar(f"cells[{n}].{key}[0]", ex, -0.5 * D, 0.5 * D, lo_open=True,
                              hi_open=True)
            ey = check_scalar(f"cells[{n}].{key}[1]", ey, -0.5 * D, 0.5 * D, lo_open=True,
                              hi_open=True)
            pair.append((ex, ey))
        (ex, ey), (bx, by) = pair
        ecc = max(math.hypot(ex, ey), math.hypot(bx, by)) if outer == "circle" else max(
            abs(ex), abs(ey), abs(bx), abs(by))
        d_max = D - 2.0 * (MIN_WALL_MM + ecc)
        if d_max <= 0.0:
            raise ValueError(f"cells[{n}].offset_mm={(ex, ey)!r} leaves no room for a gel core "
                             f"with a {MIN_WALL_MM} mm wall; valid eccentricity "
                             f"< {0.5 * D - MIN_WALL_MM} mm ({'radial' if outer == 'circle' else 'per axis'})")
        db_raw = _get(c, "d_bottom_mm")
        db = check_scalar(f"cells[{n}].d_bottom_mm", db_raw, 0.0, d_max, lo_open=True)
        dt_raw = _get(c, "d_top_mm")
        dt = db if dt_raw is None else check_scalar(f"cells[{n}].d_top_mm", dt_raw, 0.0,
                                                    d_max, lo_open=True)
        parsed.append((col, lay, db, dt, ex, ey, bx, by))
    Lh = max(p[0] for p in parsed) + 1
    Lv = max(p[1] for p in parsed) + 1
    grid = -np.ones((Lh, Lv), dtype=np.int64)
    for n, p in enumerate(parsed):
        if grid[p[0], p[1]] >= 0:
            raise ValueError(f"cells[{n}] repeats (column, layer)=({p[0]}, {p[1]}) of "
                             f"cells[{grid[p[0], p[1]]}]")
        grid[p[0], p[1]] = n
    if np.any(grid < 0):
        c0, l0 = np.argwhere(grid < 0)[0]
        raise ValueError(f"cells must fill the {Lh}x{Lv} (column, layer) grid; "
                         f"(column, layer)=({c0}, {l0}) is missing")
    return np.array([p[2:] for p in parsed]), grid


# ----------------------------------------------------------------------------- builders
def build_block_mesh(cells, *, mesh_size_mm: float, outer: str = "square",
                     n_circ: int | None = None, n_gel_radial: int | None = None,
                     n_wall_radial: int | None = None, nz_per_layer: int | None = None,
                     D_mm: float | None = None, h_mm: float | None = None,
                     max_elements: int = 20_000_000,
                     interface: str = "transition",
                     transition_mm: float | None = None) -> HexMesh:
    """Structured O-grid hex mesh of a block of unit cells.

    Parameters
    ----------
    cells : list of dicts or records with keys ``column``, ``layer`` (ints from 0; the
        cells must fill the ``Lh x Lv`` grid), ``d_bottom_mm``, ``d_top_mm`` (optional,
        default ``d_bottom_mm``), ``offset_mm`` (optional ``(ex, ey)`` gel-axis offset,
        default ``(0, 0)``) and optionally ``D_mm`` / ``h_mm`` (must be common).
        ``HexMesh.cell_index`` refers to positions in this list.
    mesh_size_mm : target element size s; derives ``n_circ = 4*ceil(P/(4 s))`` (at
        least 8) with P the mean of the largest gel perimeter and the outer perimeter,
        ``n_gel_radial = round(0.43 r_gel_max / s)``, ``n_wall_radial =
        max(ceil(t_min/s), round(t_mean/s))`` (t: wall length along the section
        lines, t_min the thinnest over all cells, so a 0.75 mm wall gets 2 elements at
        s = 0.5 mm) and ``nz_per_layer = ceil(h/s)``, each at least 1.
    outer : ``"square"`` (frame cells, neighbouring columns share x-faces) or
        ``"circle"`` (rings; one column only).
    n_circ, n_gel_radial, n_wall_radial, nz_per_layer : explicit division counts that
        override the derived ones (n_circ a multiple of 4, >= 8). They are the same in
        every cell.
    D_mm, h_mm : cell outer size and layer height (default 20 and 10 mm, or the cells'
        common value).
    max_elements : guard against accidental huge meshes.
    interface : where the gel sections of two stacked cells differ at their shared face
        (e.g. the sawtooth of stacked curling frustums): ``"transition"`` (default)
        meshes the interface at the mean of the two sections and moves each cell to its
        own bottom/top section within its first/last element layer (needs
        ``nz_per_layer >= 3``, else falls back); ``"below"`` takes the cell below's
        section and warns.
    transition_mm : height of those first / last element layers (default: uniform
        layers, h / nz_per_layer). The transition is a geometric error of order its
        height (the sharp sawtooth is the limit), so a thin one decouples it from the
        mesh size: the other element layers share the rest of the layer uniformly.
        Only where ``interface='transition'`` applies; 0 < transition_mm < h / 3.
    """
    interface = check_choice("interface", interface, {"transition", "below"})
    outer = check_choice("outer", outer, {"square", "circle"})
    if isinstance(cells, (Mapping, str, bytes)) or not isinstance(cells, Iterable):
        raise ValueError(f"cells={cells!r} must be a non-empty list of cell records")
    cells = list(cells)
    if not cells:
        raise ValueError("cells=[] must be a non-empty list of cell records")
    D = check_scalar("D_mm", _common(cells, "D_mm", D_mm, 20.0), 0.0, math.inf, lo_open=True)
    h = check_scalar("h_mm", _common(cells, "h_mm", h_mm, 10.0), 0.0, math.inf,
                     lo_open=True)
    s = check_scalar("mesh_size_mm", mesh_size_mm, 0.0, math.inf, lo_open=True)
    geo, grid = _parse_cells(cells, D, outer)
    Lh, Lv = grid.shape
    if outer == "circle" and Lh > 1:
        raise ValueError(f"outer='circle' supports a single column (rings touch at one "
                         f"point only); got {Lh} columns; use outer='square' for blocks")

    # per-column section at every layer interface: r_b[c, j], r_t[c, j], offsets
    rb = 0.5 * geo[grid, 0]
    rt = 0.5 * geo[grid, 1]
    off = geo[grid][..., 2:4]            # (Lh, Lv, 2) top-face offsets
    off_b = geo[grid][..., 4:6].copy()   # bottom-face offsets
    mismatch = False
    if Lv > 1:
        mismatch = bool(np.any(np.abs(rb[:, 1:] - rt[:, :-1]) > 1e-9 * D)
                        or np.any(np.abs(off_b[:, 1:] - off[:, :-1]) > 1e-9 * D))
    transition = mismatch and interface == "transition"
    if transition:
        rb_own, off_b_own = rb.copy(), off_b.copy()
    if Lv > 1 and not transition:
        dr = rb[:, 1:] - rt[:, :-1]
        do = np.abs(off_b[:, 1:] - off[:, :-1]).max(axis=-1)
        bad = (np.abs(dr) > 1e-9 * D) | (do > 1e-9 * D)
        if np.any(bad):
            c0, j0 = np.argwhere(bad)[0]
            warnings.warn(
                f"column {c0}: gel section mismatch at the interface above layer {j0} "
                f"(d_top_mm below {2 * rt[c0, j0]!r}, d_bottom_mm above "
                f"{2 * rb[c0, j0 + 1]!r}; offsets {tuple(off[c0, j0])} / "
                f"{tuple(off_b[c0, j0 + 1])}); the interface takes the cell below's section",
                UserWarning, stacklevel=2)
        rb[:, 1:] = rt[:, :-1]
        off_b[:, 1:] = off[:, :-1]

    # ---- division counts
    r_max = float(max(rb.max(), rt.max()))
    if n_circ is None:
        P_out = 4.0 * D if outer == "square" else math.pi * D
        P = 0.5 * (2.0 * math.pi * r_max + P_out)
        N = 4 * max(2, math.ceil(P / (4.0 * s) - 1e-9))
    else:
        N = check_int("n_circ", n_circ, 8)
        if N % 4:
            raise ValueError(f"n_circ={N} must be a multiple of 4 in [8, 1000000000]")
    if n_gel_radial is None:
        n_gr = max(1, round((1.0 - 1.1478 * ALPHA_INNER) * r_max / s))
    else:
        n_gr = check_int("n_gel_radial", n_gel_radial, 1)
    outer_pts = _outer_points(N, outer, D)
    if n_wall_radial is None:
        r_all = np.concatenate([rb.ravel(), rt.ravel()])
        o_all = np.concatenate([off_b.reshape(-1, 2), off.reshape(-1, 2)])
        circ = o_all[:, None] + r_all[:, None, None] * _gel_directions(outer_pts, o_all, outer == "square")
        t = np.linalg.norm(outer_pts[None] - circ, axis=-1)
        n_wr = max(1, math.ceil(t.min() / s - 1e-9), round(float(t.mean()) / s))
    else:
        n_wr = check_int("n_wall_radial", n_wall_radial, 1)
    nz = (max(1, math.ceil(h / s - 1e-9)) if nz_per_layer is None
          else check_int("nz_per_layer", nz_per_layer, 1))
    if transition and nz < 3:
        raise ValueError(f"interface='transition' needs nz_per_layer >= 3, got {nz}; refine "
                         f"mesh_size_mm or pass interface='below'")
    m = N // 4
    n_est = Lh * Lv * nz * (m * m + N * (n_gr + n_wr))
    if n_est > max_elements:
        raise ValueError(f"mesh_size_mm={s!r} gives {n_est} elements > max_elements="
                         f"{max_elements}; use a larger mesh_size_mm or raise max_elements")

    sec = _section(N, n_gr, n_wr)
    n2 = sec.n2
    nzt = Lv * nz
    tt = np.arange(nz) / nz
    zl = np.arange(nz) * (h / nz)                 # element levels within a layer
    if transition and transition_mm is not None:
        dlt = check_scalar("transition_mm", transition_mm, 0.0, h / 3.0, lo_open=True,
                           hi_open=True)
        zl = np.concatenate([[0.0], dlt + (h - 2 * dlt) * np.arange(nz - 1) / (nz - 2)])
    z = np.concatenate([j * h + zl for j in range(Lv)] + [[Lv * h]])

    node_blocks, gid = [], np.empty((Lh, nzt + 1, n2), dtype=np.int64)
    n_next = 0
    for c in range(Lh):
        # gel radius and offset at every z level of the column
        r_lv = np.empty(nzt + 1)
        o_lv = np.empty((nzt + 1, 2))
        if transition:
            r_lv[:], o_lv[:] = _transition_profile(rb_own[c], rt[c], off_b_own[c], off[c], nz)
        else:
            r_lv[:-1] = (rb[c][:, None] + (rt[c] - rb[c])[:, None] * tt[None]).ravel()
            o_lv[:-1] = (off_b[c][:, None, :] + (off[c] - off_b[c])[:, None, :]
                         * tt[None, :, None]).reshape(-1, 2)
            r_lv[-1], o_lv[-1] = rt[c, -1], off[c, -1]
        xy = _section_xy(sec, r_lv, o_lv, outer_pts, outer == "square")
        bad = np.flatnonzero(_min_corner_cross(xy, sec.quads) <= 0.0)
        if bad.size:
            n = int(grid[c, min(int(bad[0]) // nz, Lv - 1)])
            raise ValueError(
                f"cells[{n}] (offset_mm=({geo[n, 2]:.6g}, {geo[n, 3]:.6g}), d_bottom_mm="
                f"{geo[n, 0]:.6g}, d_top_mm={geo[n, 1]:.6g}) gives inverted elements at z={z[bad[0]]:.6g} mm with "
                f"n_circ={N}, n_gel_radial={n_gr}, n_wall_radial={n_wr}; reduce the "
                f"eccentricity offset_mm or refine (smaller mesh_size_mm / larger n_circ)")
        xy[..., 0] += c * D
        own = np.ones(n2, dtype=bool)
        if c > 0:
            own[sec.left_face] = False
        n_own = int(own.sum())
        g = gid[c]
        g[:, own] = (n_next + np.arange((nzt + 1) * n_own)).reshape(nzt + 1, n_own)
        if c > 0:
            g[:, sec.left_face] = gid[c - 1][:, sec.right_face]
        n_next += (nzt + 1) * n_own
        blk = np.empty((nzt + 1, n_own, 3))
        blk[..., :2] = xy[:, own]
        blk[..., 2] = z[:, None]
        node_blocks.append(blk.reshape(-1, 3))
    nodes = np.concatenate(node_blocks)

    nq = sec.quads.shape[0]
    hexes = np.concatenate([gid[:, :-1][:, :, sec.quads], gid[:, 1:][:, :, sec.quads]],
                           axis=-1).reshape(-1, 8)          # order: column, z, quad
    col_e = np.repeat(np.arange(Lh), nzt * nq)
    lay_e = np.tile(np.repeat(np.arange(nzt) // nz, nq), Lh)
    region = np.tile(sec.quad_region, Lh * nzt)
    cell_index = grid[col_e, lay_e]

    gel = sec.gel_nodes
    return HexMesh(
        nodes=nodes, hexes=hexes, region=region, cell_index=cell_index,
        layer=lay_e.astype(np.int64), column=col_e.astype(np.int64),
        bottom=np.unique(gid[:, 0, :]), top=np.unique(gid[:, -1, :]),
        gel_surface_bottom=np.unique(gid[:, 0, gel]), gel_surface_top=np.unique(gid[:, -1, gel]),
        gel_wall_interface=np.unique(gid[:, :, sec.rings[n_gr]]),
        outer=outer, D_mm=D, h_mm=h, n_columns=Lh, n_layers=Lv, n_circ=N,
        n_gel_radial=n_gr, n_wall_radial=n_wr, nz_per_layer=nz)


def build_unit_mesh(d_bottom_mm: float, d_top_mm: float | None = None, D_mm: float = 20.0,
                    h_mm: float = 10.0, offset_mm=(0.0, 0.0), outer: str = "circle",
                    mesh_size_mm: float = 1.0, **counts) -> HexMesh:
    """Mesh of one unit (gel cylinder or frustum in a ring or square frame).

    ``counts`` may hold ``n_circ``, ``n_gel_radial``, ``n_wall_radial``,
    ``nz_per_layer``, ``max_elements`` (see :func:`build_block_mesh`).
    """
    cell = {"column": 0, "layer": 0, "d_bottom_mm": d_bottom_mm, "d_top_mm": d_top_mm,
            "offset_mm": offset_mm}
    return build_block_mesh([cell], mesh_size_mm=mesh_size_mm, outer=outer, D_mm=D_mm,
                            h_mm=h_mm, **counts)
