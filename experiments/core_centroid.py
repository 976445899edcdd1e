"""Where a core's axial forces act in a non-affinely deformed cell: row solve against FEM.

Run:  python -m experiments.core_centroid [--mesh 2.0] [--bent [--bent-mesh 2.5]] [--out FILE.json]

Diagnostic of the curling interior's miss (issue 4: the ROM's long curling column and
eccentric column turn 6 % less than the FEM's). The ROM's compliant law places each
core's forces at the affine image mu X of its reference position (mu the section's
lateral least-squares slope, ``_cell_law``, "Lever arms"), the wall's Poisson force
``delta_P`` off it (``wall_modes._poisson_offsets``). An eccentric hole, or a hole in an
unequal row, bulges toward its thin wall, so the core's material and its hole move off
that image. This script measures the shifts (each relative to the cell wall's own shift,
both beyond the affine image, mm) two ways:

* row: the ROM's empty-hole nonlinear plane-strain row (``wall_modes``) at hole strain
  ``SIGMA``: the hole's area centroid, the core's material centroid (the row's boundary
  motion extended into the disc as a linear plane-strain field, Poisson ratio NU_CORE,
  its mean by an adjoint solve), and the Poisson force (area centroid + delta_P);
* FEM: a rollers cell (one layer, uniform axial strain ``EPS``, pH 8 relaxed at 360 K,
  ``rom_vs_fem._rollers_cell``): element-mean Cauchy stresses of the middle elements, the
  centroid of the gel's axial force and of the wall's nu (s_xx + s_yy).

Cells: the eccentric cylinder (16.5 mm core 0.25 mm off centre, as
``experiments/eccentric_column``) and the 16 / 17 mm row of the 2 x 4 block. ~15 s.

Measured (2 mm), core material - wall, row / FEM: eccentric +0.021 / +0.007, row cells
-0.051 / -0.057 and +0.088 / +0.093; Poisson force - wall: eccentric -0.093 / -0.002,
row cells -0.035 / -0.040 and +0.315 / +0.059. So the row predicts the unequal row's
material shifts but not the eccentric cell's (neither model bends here), and its
Poisson-force centroid is far off for the larger core and for the eccentric one.

``--bent`` (~4 min): the same in the bent interiors the accuracy tests measure (the
eccentric column and the 2 x 16 block after Table 1's actuation, 24 ramps, middle layer's
middle 40 %), against the ROM's middle element on the same history: the Poisson force's
centroid minus the gel's deformed area centroid, and the Poisson force over the gel's own
axial force. Measured (FEM 2.5 mm / ROM): eccentric -0.132 / -0.185 mm, ratio -0.413 /
-0.294; 2 x 16 cells -0.046 / +0.036 mm and +0.329 / +0.118 mm, ratios -0.432 / -0.306
and -0.404 / -0.289. Bending moves the FEM's Poisson force (rollers: ~0 off the core),
and the FEM's wall carries ~40 % more of the core's force as Poisson force: the two
errors nearly cancel in the eccentric column's Poisson moment (ratio x offset -0.055 /
-0.054) but not in the unequal row (the cells' difference +0.153 / +0.023). The cores'
material centroids beyond the layer's affine image: eccentric +0.018 (FEM lateral
stretch 1.191, the ROM's 1.212), row cells -0.052 / +0.099 (the straight rollers cell's
-0.057 / +0.093). The row solve's straight, pressure-loaded hole is not the bent
section's mechanism; a
cross-section analysis of the bent cell (generalized plane strain with the axial strain
gradient, the gel a solid) would be.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from experiments import rom_vs_fem as R
from experiments.eccentric_column import column
from solver import scenes
from solver.materials.smp_params import get_smp_preset
from solver.rom import wall_modes as wm
from solver.rom.gps_cell import _disc, _tri_grads

SIGMA = 0.25
NU_CORE = 0.0
EPS = 0.12
CELLS = {"eccentric": [(16.5, 0.0, 0.25)], "row16/17": [(16.0, 0.0, 0.0), (17.0, 0.0, 0.0)]}


def disc_mean_weights(nu, n_b=96, n_r=24):
    """W (2, n_b, 2): mean displacement over the unit disc of the plane-strain field with
    boundary displacement u_k at angles 2 pi k / n_b is sum_k W[:, k] @ u_k (P1 on a
    polar grid of n_b nodes per ring; the mean by one adjoint solve per component)."""
    th = 2 * math.pi * np.arange(n_b) / n_b
    X, T, A, outer = _disc(np.column_stack([np.cos(th), np.sin(th)]), np.zeros(2), n_r)
    ring = [outer]
    g, _ = _tri_grads(X, T)
    lam, mu = nu / ((1 + nu) * (1 - 2 * nu)), 0.5 / (1 + nu)
    Dm = np.array([[lam + 2 * mu, lam, 0], [lam, lam + 2 * mu, 0], [0, 0, mu]])
    B = np.zeros((len(T), 3, 6))
    B[:, 0, 0::2], B[:, 1, 1::2] = g[:, :, 0], g[:, :, 1]
    B[:, 2, 0::2], B[:, 2, 1::2] = g[:, :, 1], g[:, :, 0]
    Ke = np.einsum("mia,ij,mjb,m->mab", B, Dm, B, A)
    dof = np.stack([2 * T, 2 * T + 1], -1).reshape(-1, 6)
    n = len(X)
    K = sp.csr_matrix((Ke.ravel(), (np.repeat(dof, 6, 1).ravel(), np.tile(dof, (1, 6)).ravel())),
                      shape=(2 * n, 2 * n))
    mN = np.bincount(T.ravel(), weights=np.repeat(A / 3, 3), minlength=n)
    bd = np.concatenate([2 * ring[-1], 2 * ring[-1] + 1])
    free = np.setdiff1d(np.arange(2 * n), bd)
    lu = spl.splu(K[free][:, free].tocsc())
    W = np.zeros((2, n_b, 2))
    for c in range(2):
        m = np.zeros(2 * n)
        m[c::2] = mN
        wb = m[bd] - K[free][:, bd].T @ lu.solve(m[free])
        W[c, :, 0], W[c, :, 1] = wb[:n_b], wb[n_b:]
    return W / mN.sum()


def row_shifts(cells, sigma=SIGMA, nu_core=NU_CORE, D=20.0):
    """Per cell (axis of the eccentricity or of the row): area, material and Poisson-force
    shifts minus the wall's, beyond the section's affine image, from the empty-hole row."""
    cap = []
    orig = wm._poisson_offsets

    def hook(X, U, Q, qcell, loops, dN, w, Dm, *law):
        cap.append((X, U.reshape(-1, 2).copy(), Q, qcell, loops, orig(X, U, Q, qcell, loops,
                                                                      dN, w, Dm, *law)))
        return cap[-1][-1]
    wm._poisson_offsets = hook
    try:
        wm.nonlinear_energy(cells, D, "square", 0.35, (1e-3, 0.05, 0.1, 0.15, 0.2, sigma),
                            poisson=[])
    finally:
        wm._poisson_offsets = orig
    X, U, Q, qcell, loops, dP = cap[-1]
    x = X + U
    d1, d2 = X[Q[:, 2]] - X[Q[:, 0]], X[Q[:, 3]] - X[Q[:, 1]]
    qa = np.abs(0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]))
    Xq, xq = X[Q].mean(1), x[Q].mean(1)
    W = disc_mean_weights(nu_core)
    tk = 2 * math.pi * np.arange(W.shape[1]) / W.shape[1]
    tk = np.where(tk > math.pi, tk - 2 * math.pi, tk)
    regs = []
    for i, lp in enumerate(loops):
        sel = qcell == i
        A0, Ah = wm._area(X[lp]), wm._area(x[lp])
        Xh = wm._polygon_centroid(X[lp])
        rel = X[lp] - Xh
        o = np.argsort(np.arctan2(rel[:, 1], rel[:, 0]))
        Ub = np.column_stack([np.interp(tk, np.arctan2(rel[o, 1], rel[o, 0]), U[lp][o, c],
                                        period=2 * math.pi) for c in range(2)])
        regs.append(dict(Aw=qa[sel].sum(), Xw=(qa[sel, None] * Xq[sel]).sum(0) / qa[sel].sum(),
                         xw=(qa[sel, None] * xq[sel]).sum(0) / qa[sel].sum(), A0=A0, Xh=Xh,
                         xa=wm._polygon_centroid(x[lp]), xm=Xh + np.einsum("ckd,kd->c", W, Ub),
                         mu_h=math.sqrt(Ah / A0)))
    At = sum(r["Aw"] + r["A0"] for r in regs)
    C = sum(r["Aw"] * r["Xw"] + r["A0"] * r["Xh"] for r in regs) / At
    c = sum(r["Aw"] * r["xw"] + r["A0"] * r["xa"] for r in regs) / At
    num = (qa[:, None] * (Xq - C) * (xq - c)).sum(0)
    den = (qa[:, None] * (Xq - C) ** 2).sum(0)
    for r in regs:
        Ig = r["A0"] ** 2 / (4 * math.pi)
        num = num + r["A0"] * (r["Xh"] - C) * (r["xa"] - c) + Ig * r["mu_h"]
        den = den + r["A0"] * (r["Xh"] - C) ** 2 + Ig
    mu = num / den
    ax = 1 if len(cells) == 1 else 0
    out = []
    for r, dp in zip(regs, dP):
        ws = (r["xw"] - c) - mu * (r["Xw"] - C)
        sh = {k: float(((r[k] - c) - mu * (r["Xh"] - C) - ws)[ax]) for k in ("xa", "xm")}
        out.append(dict(area=sh["xa"], material=sh["xm"], poisson=sh["xa"] + float(dp[ax]),
                        delta_P=float(dp[ax])))
    return out


def _hexvol(P):
    tets = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]
    return np.abs(sum(np.einsum("ij,ij->i", np.cross(P[:, b] - P[:, a], P[:, c] - P[:, a]),
                                P[:, d] - P[:, a]) for a, b, c, d in tets) / 6.0)


def fem_shifts(name, mesh_size_mm):
    """The FEM rollers cell's gel-force and Poisson-force centroids minus the wall's."""
    cells = CELLS[name]
    if name == "eccentric":
        d, _, oy = cells[0]
        sc = column(Lv=1, d_mm=d, offset_mm=oy)
        ax = 1
    else:
        sc = scenes.bending_block(2, 1, 1.0, gel=R.GEL, smp=R.SMP)
        ax = 0
    mesh, sol = R._rollers_cell(sc, mesh_size_mm, 360.0)
    H = sc.h_mm
    pHs = np.linspace(sc.ref_pH, 8.0, 7)[1:]
    for k, p in enumerate(pHs):
        st = sol.solve_step(pH=float(p), T=360.0, dt=3600.0, max_cuts=12,
                            prescribed={"top": EPS * H * (k + 1) / len(pHs)})
        if not st.converged:
            raise RuntimeError(st.message)
    sol.solve_step(pH=8.0, T=360.0, dt=1e6, prescribed={"top": EPS * H})
    X, x = mesh.nodes, sol.deformed_nodes()
    sig = sol.element_fields()["cauchy"]
    Xc, xc = X[mesh.hexes].mean(1), x[mesh.hexes].mean(1)
    V0, V = _hexvol(X[mesh.hexes]), _hexvol(x[mesh.hexes])
    mid = (Xc[:, 2] > 0.3 * H) & (Xc[:, 2] < 0.7 * H)
    a = V / (H * (1 + EPS))                     # horizontal area x unit height
    gel = mesh.region == 0
    col = np.array([sc.cells[ci].column for ci in mesh.cell_index])
    w0 = V0 * mid
    C, c = (w0[:, None] * Xc).sum(0) / w0.sum(), (w0[:, None] * xc).sum(0) / w0.sum()
    mu = ((w0 * (Xc[:, ax] - C[ax]) * (xc[:, ax] - c[ax])).sum() /
          (w0 * (Xc[:, ax] - C[ax]) ** 2).sum())

    def shift(wts):
        return ((wts * xc[:, ax]).sum() / wts.sum() - c[ax] -
                mu * ((wts * Xc[:, ax]).sum() / wts.sum() - C[ax]))
    out = []
    for i in range(len(cells)):
        ws = shift(V0 * (mid & ~gel & (col == i)))
        g = shift(sig[:, 2, 2] * a * (mid & gel & (col == i)))
        p = shift(0.35 * (sig[:, 0, 0] + sig[:, 1, 1]) * a * (mid & ~gel & (col == i)))
        out.append(dict(material=float(g - ws), poisson=float(p - ws)))
    return out


def _bent_scene(name):
    """(long column of the cell set, its bending axis): what the interior tests bend."""
    if name == "eccentric":
        d, _, oy = CELLS[name][0]
        return column(d_mm=d, offset_mm=oy), 1
    return scenes.bending_block(2, 16, 1.0, gel=R.GEL, smp=R.SMP), 0


def bent_fem_offsets(name, mesh_size_mm, time_split=4):
    """In the bent long column (Table 1's actuation, pH 8 at 360 K, ``time_split``
    sub-ramps per step), per cell of the middle layer (its middle 40 % of height):
    the centroid of the wall's Poisson force nu (s_xx + s_yy) and of the gel's axial
    force, each minus the gel's deformed area centroid (mm, along the bending axis)."""
    sc, ax = _bent_scene(name)
    mesh, sol, failed = R.actuate_table1(sc, mesh_size_mm, time_split)
    if failed:
        raise RuntimeError(failed)
    X, x = mesh.nodes, sol.deformed_nodes()
    sig = sol.element_fields()["cauchy"]
    H, j = sc.h_mm, sc.Lv // 2
    layer = np.array([c.layer for c in sc.cells])[mesh.cell_index]
    col = np.array([c.column for c in sc.cells])[mesh.cell_index]
    zl = X[mesh.hexes].mean(1)[:, 2] - j * H
    mid = (layer == j) & (zl > 0.3 * H) & (zl < 0.7 * H)
    xc, Xc = x[mesh.hexes].mean(1)[:, ax], X[mesh.hexes].mean(1)[:, ax]
    V, V0 = _hexvol(x[mesh.hexes]), _hexvol(X[mesh.hexes])
    gel = mesh.region == 0
    nu = get_smp_preset(sc.smp).nu
    # the layer's lateral stretch: least-squares slope of deformed on reference position
    w0 = V0 * mid
    C, c = (w0 * Xc).sum() / w0.sum(), (w0 * xc).sum() / w0.sum()
    mu = (w0 * (Xc - C) * (xc - c)).sum() / (w0 * (Xc - C) ** 2).sum()
    out = []
    for i in range(sc.Lh):
        g, w = mid & gel & (col == i), mid & ~gel & (col == i)
        xg = (V[g] * xc[g]).sum() / V[g].sum()
        fp = nu * (sig[w, 0, 0] + sig[w, 1, 1]) * V[w]
        fg = sig[g, 2, 2] * V[g]
        # the gel's material centroid beyond the affine image mu X, relative to the wall's
        dX = (V0[g] * Xc[g]).sum() / V0[g].sum() - (V0[w] * Xc[w]).sum() / V0[w].sum()
        dx = (V0[g] * xc[g]).sum() / V0[g].sum() - (V0[w] * xc[w]).sum() / V0[w].sum()
        out.append(dict(poisson=float((fp * xc[w]).sum() / fp.sum() - xg),
                        gel_force=float((fg * xc[g]).sum() / fg.sum() - xg),
                        poisson_over_gel_force=float(fp.sum() / fg.sum()),
                        gel_minus_wall_ref=float(dX), gel_minus_wall=float(dx),
                        material_shift=float(dx - mu * dX), lateral_stretch=float(mu)))
    return out


def bent_rom_offsets(name, time_split=4):
    """The ROM's Poisson-force offset tau (d1 sigma + d2 sigma^2) (``_cell_law``,
    "Poisson force") per cell of the same column's middle element, same history."""
    from solver.rom import RomModel
    from solver.rom._cell_law import gel_cell_point
    from solver.rom._planar import OP_TABLE
    from solver.rom._section import cell_gel_weights
    from solver.rom._wall_law import LAWS, free_tau
    sc, ax = _bent_scene(name)
    m = RomModel(sc, equilibrium=True, section_law="compliant", elements_per_unit=2)
    for p in np.linspace(sc.ref_pH, 8.0, 6 * time_split + 1)[1:]:
        m.step(float(p), 360.0, 3600.0 / time_split)
    s, g = m.sec, m.sec.n_el // 2
    gi0, gw, gxH = np.zeros(len(sc.cells), np.int64), np.zeros((len(sc.cells), 4)), np.zeros(len(sc.cells))
    cell_gel_weights(np.full(len(sc.cells), 8.0), m.gp, m.PI.shape[0], gi0, gw, gxH)
    # offsets along the kernel's x (8, 9) or y (10, 11); a planar kernel's x is the
    # bending axis (the scene's y for a yz scene)
    k = 10 if (m.kernel != "planar" and ax == 1) else 8
    out, seen = [], set()
    for p in range(s.pt_off[g], s.pt_off[g + 1]):
        if s.pt_wg[p] == 0.0 or s.pt_cell[p] in seen:
            continue
        seen.add(s.pt_cell[p])
        sl, lam = m._cq[0, p, 1], m._cq[0, p, 2]
        tau = free_tau(lam, m.smp.nu, LAWS[m.smp.strain_law])
        sg = sl / tau
        # the core's force split (``gel_cell_point``, wall relaxed): W'_lam the gel's
        # own axial stress, Pi_lam - W'_lam the wall's Poisson force booked on the core
        c = s.pt_cell[p]
        r = gel_cell_point(lam, sl, m.pt_cc[p, 0], m.pt_cc[p, 1], m.pt_cc[p, 2], m.pt_cc[p, 3],
                           m.smp.E_inf_MPa, 0.0, m.gp, gi0[c], gw[c, 0], gw[c, 1], gw[c, 2],
                           gw[c, 3], m.PI, m.PIv, m.opts[OP_TABLE] != 0.0, gxH[c], m.smp.nu,
                           int(m.pt_cc[p, 12]), m.pt_cc[p, 13:20].copy())
        d0 = m.pt_cc[p, 32 + (k - 8) // 2]       # neo-Hookean only (0 for SVK)
        out.append(dict(poisson=float(tau * (d0 + sg * (m.pt_cc[p, k] + m.pt_cc[p, k + 1] * sg))),
                        hole_strain=float(sg), poisson_over_gel_force=float((r[3] - r[7]) / r[7])))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=2.0)
    ap.add_argument("--bent", action="store_true",
                    help="also the bent long columns' middle layers (FEM ~1-3 min each)")
    ap.add_argument("--bent-mesh", type=float, default=2.5)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = {}
    if args.bent:
        for name in CELLS:
            f, r = bent_fem_offsets(name, args.bent_mesh), bent_rom_offsets(name)
            res[f"{name}_bent"] = dict(fem=f, rom=r)
            for i, (fi, ri) in enumerate(zip(f, r)):
                print(f"{name:9s} bent, cell {i}: Poisson force - gel area centroid: FEM "
                      f"{fi['poisson']:+.4f} (gel force {fi['gel_force']:+.4f}, Poisson / gel "
                      f"force {fi['poisson_over_gel_force']:+.3f}) ROM {ri['poisson']:+.4f} mm "
                      f"(Poisson / gel force {ri['poisson_over_gel_force']:+.3f}, hole strain "
                      f"{ri['hole_strain']:.3f}); gel - wall material centroid {fi['gel_minus_wall']:+.4f} "
                      f"(reference {fi['gel_minus_wall_ref']:+.4f}, lateral stretch "
                      f"{fi['lateral_stretch']:.4f}: shift beyond it {fi['material_shift']:+.4f})",
                      flush=True)
    for name, cells in CELLS.items():
        row, fem = row_shifts(cells), fem_shifts(name, args.mesh)
        res[name] = dict(row=row, fem=fem)
        for i, (r, f) in enumerate(zip(row, fem)):
            print(f"{name:9s} cell {i}: core material - wall: row {r['material']:+.4f} FEM "
                  f"{f['material']:+.4f} | Poisson force - wall: row {r['poisson']:+.4f} "
                  f"(area {r['area']:+.4f} + delta_P {r['delta_P']:+.4f}) FEM {f['poisson']:+.4f} mm")
    print(f"({time.perf_counter() - t0:.0f} s; row at hole strain {SIGMA}, core nu {NU_CORE}; "
          f"FEM {args.mesh:g} mm)")
    if args.out:
        Path(args.out).write_text(json.dumps(dict(
            command="python -m experiments.core_centroid" + (" --bent" if args.bent else ""),
            sigma=SIGMA, nu_core=NU_CORE, eps=EPS, mesh_mm=args.mesh,
            bent_mesh_mm=args.bent_mesh if args.bent else None, cells=res), indent=1))


if __name__ == "__main__":
    main()
