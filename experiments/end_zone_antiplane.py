"""A scalar anti-plane shear lag of the free top on the true section (a diagnostic).

Run:  python -m experiments.end_zone_antiplane [--mesh 1.5] [--out FILE.json]

The ROM's end zones (``solver.rom.end_zones``) tie one gel bar and one wall bar per
column by a fitted interface shear. Their face tilt on the two-column blocks is too large
after Table 1 (``experiments/end_zone_planes``), and the bars' net compliance grows with
the core where the FEM's single columns' does not. This script asks whether resolving
the section's geometry, with no fitted constant, is enough: the axial relief
displacement w of the top layers (3 layers, the FEM's hex mesh, w = 0 at the base)
solves the scalar anti-plane problem

    E w_zz + div(G grad_xy w) = 0,   E w_z = t at the top face

(E, G per region: the gel's axial tangent and shear modulus of the ROM's 16 mm column
after Table 1, 8.7 / 2.15 MPa; the wall's E_inf 10 MPa or glassy 1500 MPa with
G = E / (2 (1 + 0.35))), loaded by each column's unit relief pair (+1 / A_g on its gel top,
-1 / A_w on its wall top: the released interior force N* = 1 N). Lateral displacements
and Poisson coupling are left out; scikit-fem assembles it.

Per single column (d0 = 15 / 16 / 17 mm): the gel and wall compliances c = mean top offset
x area / N* (rubbery) and the gel's sink compliance with a glassy wall, against the
FEM's (``experiments/end_zone_regions``: 1.03 / 1.04 / 0.99, 0.87 / 0.85 / 0.83; sink 1.41 /
1.56 / 1.71). For the 2 x 4 block's cells the face's least-squares tilt (reference x)
under the ROM's interior forces after Table 1 (264.3 / 286.0 N), and the end zones'
region-means formula fed with this field.

Measured (1.5 / 2 mm): the trends with the core are the FEM's (rubbery c_g 0.518 / 0.507
/ 0.496, c_w 0.443 / 0.431 / 0.422; glassy sink 0.556 / 0.593 / 0.630), at about half
its magnitude; the 2 x 4 face tilts +0.040 deg (means formula +0.059): doubled to the
FEM's magnitude, as much as the bars (+0.055 deg) and not the FEM's +0.011. ~1 min.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes

E_GEL, G_GEL = 8.7, 2.15
E_RUBBERY, E_GLASSY, NU_WALL = 10.0, 1500.0, 0.35
LAYERS = 3
B2X4_NSTAR = (264.3, 286.0)


def _top_quads(sc, mesh):
    X, H, L = mesh.nodes, mesh.hexes, sc.length_mm
    col = np.array([sc.cells[c].column for c in mesh.cell_index])
    q, reg, cq = [], [], []
    for f in ((0, 1, 2, 3), (4, 5, 6, 7)):
        sel = np.all(np.abs(X[H[:, f], 2] - L) < 1e-9, axis=1)
        q.append(H[sel][:, f])
        reg.append(mesh.region[sel])
        cq.append(col[sel])
    q, reg, cq = map(np.concatenate, (q, reg, cq))
    p = X[q]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)
    return q, reg, cq, area


def relief_fields(sc, mesh_mm, E_wall):
    """Per column: the top face's relief displacement (per quad) under its unit pair, and
    the face's (quads, region, column, area)."""
    from skfem import Basis, BilinearForm, ElementHex1, MeshHex, asm, condense, solve
    from solver.fem._verify import VTK_TO_SKFEM_HEX
    from solver.fem.simulate import scene_mesh
    mesh = scene_mesh(sc, mesh_mm)
    m = MeshHex(mesh.nodes.T.copy(), np.asarray(mesh.hexes)[:, VTK_TO_SKFEM_HEX].T.copy())
    basis = Basis(m, ElementHex1(), intorder=2)
    gel = mesh.region == 0
    nq = basis.X.shape[1]
    E = np.repeat(np.where(gel, E_GEL, E_wall)[:, None], nq, 1)
    G = np.repeat(np.where(gel, G_GEL, E_wall / (2 * (1 + NU_WALL)))[:, None], nq, 1)

    @BilinearForm
    def a(u, v, w):
        return (w["E"] * u.grad[2] * v.grad[2]
                + w["G"] * (u.grad[0] * v.grad[0] + u.grad[1] * v.grad[1]))

    K = asm(a, basis, E=E, G=G)
    fixed = basis.get_dofs(lambda x: x[2] < 1e-9).all()
    q, reg, cq, area = _top_quads(sc, mesh)
    out = []
    for i in range(sc.Lh):
        Ag = area[(reg == 0) & (cq == i)].sum()
        Aw = area[(reg == 1) & (cq == i)].sum()
        t = np.where(cq == i, np.where(reg == 0, 1.0 / Ag, -1.0 / Aw), 0.0)
        f = np.zeros(mesh.n_nodes)
        np.add.at(f, q.ravel(), np.repeat(0.25 * area * t, 4))
        w = solve(*condense(K, f, D=fixed))
        out.append(w[q].mean(axis=1))
    return out, (q, reg, cq, area, mesh.nodes[q, 0].mean(axis=1))


def region_means(face, wq, i):
    q, reg, cq, area, _ = face
    res = []
    for r in (0, 1):
        s = (reg == r) & (cq == i)
        res.append((float((area[s] * wq[s]).sum() / area[s].sum()), float(area[s].sum())))
    return res


def single_columns(mesh_mm):
    rows = []
    for d0 in (15.0, 16.0, 17.0):
        sc = scenes.bending_block(1, LAYERS, 0.0, d0_mm=d0, gel=R.GEL, smp=R.SMP)
        row = dict(d0_mm=d0)
        for lab, Ew in (("rubbery", E_RUBBERY), ("glassy", E_GLASSY)):
            (wq,), face = relief_fields(sc, mesh_mm, Ew)
            (g, Ag), (w, Aw) = region_means(face, wq, 0)
            row[lab] = dict(c_gel=g * Ag, c_wall=-w * Aw)
        rows.append(row)
    return rows


def block_tilt(mesh_mm):
    spec = dict(R.CASES["B2x4"], Lv=LAYERS)
    sc = R.make_scene(spec)
    ws, face = relief_fields(sc, mesh_mm, E_RUBBERY)
    _, _, _, area, xq = face
    wq = sum(N * w for N, w in zip(B2X4_NSTAR, ws))
    xb = (area * xq).sum() / area.sum()
    slope = (area * (xq - xb) * wq).sum() / (area * (xq - xb) ** 2).sum()
    D = sc.D_mm
    xc = 0.5 * (sc.Lh - 1) * D
    Iu = sc.Lh * D ** 4 / 12 + D * D * sum((i * D - xc) ** 2 for i in range(sc.Lh))
    m = sum(sum(A * v for v, A in region_means(face, wq, i)) * (i * D - xc)
            for i in range(sc.Lh))
    return dict(tilt_deg=math.degrees(slope), means_formula_deg=math.degrees(m / Iu))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=1.5, help="single columns' mesh, mm "
                    "(the block's: 2 mm)")
    ap.add_argument("--out", default="experiments/results/end_zone_antiplane.json")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    cols = single_columns(a.mesh)
    for r in cols:
        print(f"d0 {r['d0_mm']:g} mm: rubbery c_gel {r['rubbery']['c_gel']:.3f} c_wall "
              f"{r['rubbery']['c_wall']:.3f}; glassy sink c_gel {r['glassy']['c_gel']:.3f}")
    blk = block_tilt(2.0)
    print(f"2 x 4 cells, N* {B2X4_NSTAR}: face tilt {blk['tilt_deg']:+.4f} deg (reference x), "
          f"region-means formula {blk['means_formula_deg']:+.4f}")
    Path(a.out).write_text(json.dumps(dict(
        command="python -m experiments.end_zone_antiplane" + (
            "" if a.mesh == 1.5 else f" --mesh {a.mesh:g}"),
        single_columns=cols, block_2x4=blk, wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {a.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
