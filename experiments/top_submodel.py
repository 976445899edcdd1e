"""Can the top layers of a block be a 3D sub-model driven from below? (a diagnostic)

Run:  python -m experiments.top_submodel [--case B2x4] [--mesh 2.5/gr2] [--layers 1]
      [--warp-from Z_MM [--row-sigma S]]

The ROM's remaining misses are the free top face (``experiments/rom_vs_fem.py``), a 3D
pattern that per-column offsets cannot carry. A global-local model would solve the top
``--layers`` layers as a 3D sub-model whose bottom face follows the block below. This
script runs the full FEM of a ``rom_vs_fem`` case (``lock_and_unload``, 4 sub-ramps per
step), records the displacement of its layer interface z = L - layers h at every
sub-step, and re-runs the top layers alone with that face prescribed:

* ``exact``: the recorded displacements (checks the set-up: the sub-model must give the
  full model's face);
* ``affine``: their least-squares affine fit u = a + B (X, Y), the kinematics a rod
  model can supply (rotation, stretch, lateral stretch);
* ``z-affine`` / ``xy-affine``: the fit on the axial / in-plane components only.

Measured (B2x4, 2.5 mm with 2 gel elements radially, the test reference's mesh; 28 s
full, 4 s for one layer): exact gives the full model's face to 4 digits (1.3827 /
1.3892 / 0.9838 deg after steps 6 / 7 / 8) for one and two layers; the interface is far
from affine (residual of the fit at sub-step 20: rms 0.33 / 0.28 / 0.30 mm in x / y / z,
max 0.84 / 1.06 / 0.85 mm: the gel plugs warp against their walls), and every affine
variant fails to converge during the pH 8 swelling (gel elements at the prescribed
face invert), with one or two layers. With three (interface at z = 10 mm: residual rms
0.42 / 0.33 / 0.20 mm) only the in-plane-affine variant converges, and its face is 3.9 /
5.2 % off (1.4428 / 1.0345 deg after steps 7 / 8): the cells' own non-affine in-plane
bulge matters as much as the axial warping. So a rod-driven top sub-model needs the
section's warping besides the rod's kinematics. ``--warp-from`` tests that: the affine
fit plus the warping of a mid-block interface (its own affine-fit residual, mostly the
cells' in-plane bulge: rms 0.40 / 0.33 mm in x / y, 0.017 in z at z = 50 mm). B2x8 (3 mm,
2 gel elements radially, the reference's mesh), top 3 layers, warping from z = 40 mm:
face 2.7074 / 2.7200 / 2.3018 deg against the full model's 2.7064 / 2.7190 / 2.3032
(+0.04 / +0.04 / -0.06 %; 11 s against 46 s); top 2 layers: does not converge (cooling
at pH 8, sub-step 24), nor do the plain affine variants with 3. ``--row-sigma 0.3``: that
interface's in-plane wall warping against the ROM's own row solve (``wall_modes``, empty
holes at hole strain 0.3; the ROM's cores there: 0.31 / 0.33): rms 0.555 / 0.511 mm (x / y)
in the FEM after step 6, difference 0.069 / 0.071, correlation 0.992 (after unloading
0.074 / 0.086, 0.990): the ROM already has most of the warping a top sub-model needs.
Prescribed as this face's warping (gel nodes: the row's hole boundary extended radially;
scaled with the lateral stretch), it does not converge at the cooling step (sub-step 25),
nor with either region's share from the FEM instead: a face 0.07 mm off the material's own
shape is too stiff a drive once the wall is glassy; a compliant coupling is needed.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes
from solver.fem.simulate import (_face_quads, build_solver, plane_weights, scene_mesh,
                                 section_centroid)
from solver.result import tip_angle_deg

SPLIT = 4


def affine_fit(X, U):
    """Least-squares affine fit U ~ (1, X) coef over points X (n, 2): (coef, residual)."""
    A = np.column_stack([np.ones(len(X)), X])
    coef = np.linalg.lstsq(A, U, rcond=None)[0]
    return coef, U - A @ coef


def match_xy(src, dst):
    """Index into ``src`` of each point of ``dst`` with the same (x, y) (to 1e-6 mm)."""
    key = {(round(p[0], 6), round(p[1], 6)): i for i, p in enumerate(src)}
    return np.array([key[(round(p[0], 6), round(p[1], 6))] for p in dst])


def run(scene, mesh, proto, base=None, record_z=None):
    """FEM of ``scene`` through ``proto``; ``base(k, X)``: the base face's prescribed
    displacement at sub-step k (None: clamped). Returns the face angle (deg) after every
    protocol step, and per level of ``record_z`` (mm, one or several) its node ids and
    their displacements per sub-step."""
    zc = scene.zone_of_cell()
    T0 = proto.steps[0].T_per_zone(scene.n_zones)[zc][mesh.cell_index]
    sol = build_solver(scene, mesh, T0_K=T0)
    q = _face_quads(mesh, scene.Lv * scene.h_mm)
    top = plane_weights(mesh.nodes, q) + (q,)
    zs = [] if record_z is None else list(np.atleast_1d(record_z))
    ids = [np.flatnonzero(np.abs(mesh.nodes[:, 2] - z) < 1e-9) for z in zs]
    faces, rec = [], [[] for _ in zs]
    for k, st in enumerate(proto.steps):
        kw = dict(pH_cell=st.pH_per_zone(scene.n_zones)[zc],
                  T_cell=st.T_per_zone(scene.n_zones)[zc], dt=st.duration_s,
                  loads=np.zeros((mesh.n_nodes, 3)), max_cuts=10)
        if base is not None:
            kw["prescribed"] = {"base": base(k, mesh.nodes[mesh.bottom])}
        s = sol.solve_step(**kw)
        if not s.converged:
            raise RuntimeError(f"sub-step {k}: {s.message}")
        x = sol.deformed_nodes()
        for r, i in zip(rec, ids):
            r.append(x[i] - mesh.nodes[i])
        if (k + 1) % SPLIT == 0:
            faces.append(tip_angle_deg(section_centroid(x, top)[1]))
    return faces, ids, rec


def row_warp(cells, D, sigma):
    """The ROM's row solve (``wall_modes.nonlinear_energy``, empty holes at hole strain
    sigma): reference positions (n, 2) of its wall mesh and the in-plane displacement's
    residual from its own affine fit."""
    from solver.rom import wall_modes as wm
    cap, orig = [], wm._poisson_offsets

    def hook(X, U, Q, qcell, loops, dN, w, Dm, *law):
        cap.append((X.copy(), U.reshape(-1, 2).copy()))
        return orig(X, U, Q, qcell, loops, dN, w, Dm, *law)
    wm._poisson_offsets = hook
    try:
        wm.nonlinear_energy(cells, D, "square", 0.35,
                            tuple(s for s in (1e-3, 0.05, 0.1, 0.15, 0.2, 0.25) if s < sigma)
                            + (sigma,), poisson=[])
    finally:
        wm._poisson_offsets = orig
    X, U = cap[-1]
    return X, affine_fit(X, U)[1]


def compare_row(sc, mesh, ids, U, sigma):
    """rms of the FEM interface's in-plane wall warping (residual of the wall nodes'
    affine fit), of the row solve's at ``sigma`` interpolated there, of their difference,
    and their correlation."""
    from scipy.interpolate import griddata
    wall = np.isin(ids, np.unique(mesh.hexes[mesh.region == 1].ravel()))
    X = mesh.nodes[ids][wall, :2]
    rF = affine_fit(X, U[wall, :2])[1]
    cells = [(c.d_top_mm, *c.offset_top_mm) for c in sc.cells if c.layer == 0]
    Xr, rR = row_warp(cells, sc.D_mm, sigma)
    sh = (X.min(0) + X.max(0)) / 2 - (Xr.min(0) + Xr.max(0)) / 2    # frames: box centres
    rR = np.column_stack([griddata(Xr + sh, rR[:, c], X, method="linear") for c in range(2)])
    ok = np.all(np.isfinite(rR), axis=1)
    rms = lambda v: np.sqrt((v[ok] ** 2).mean(0)).round(4).tolist()      # noqa: E731
    return dict(fem=rms(rF), row=rms(rR), difference=rms(rF - rR),
                correlation=float(np.corrcoef(rF[ok].ravel(), rR[ok].ravel())[0, 1]),
                nodes=int(ok.sum()))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="B2x4", choices=list(R.CASES))
    ap.add_argument("--mesh", default="2.5/gr2", help="a rom_vs_fem mesh spec: size or 'h/grK'")
    ap.add_argument("--layers", type=int, default=1)
    ap.add_argument("--row-sigma", type=float, default=None,
                    help="also compare the --warp-from interface's in-plane wall warping "
                         "with the ROM's row solve at this hole strain")
    ap.add_argument("--warp-from", type=float, default=None,
                    help="also drive it by the affine fit plus the warping (affine-fit "
                         "residual) of the interface at this height (mm), e.g. mid-block")
    args = ap.parse_args(argv)
    if args.row_sigma is not None and args.warp_from is None:
        ap.error("--row-sigma compares the --warp-from interface: give --warp-from too")
    h, counts = R.mesh_spec(args.mesh if "/" in args.mesh else float(args.mesh))
    sc = R.make_scene(args.case)
    if not 1 <= args.layers < sc.Lv:
        ap.error(f"--layers={args.layers} must be in [1, {sc.Lv - 1}] for {args.case}")
    proto = R.split_protocol(scenes.lock_and_unload(), SPLIT, sc.ref_pH)
    t0 = time.perf_counter()
    mesh = scene_mesh(sc, h, **counts)
    zi = (sc.Lv - args.layers) * sc.h_mm
    levels = [zi] + ([args.warp_from] if args.warp_from is not None else [])
    full, idl, recl = run(sc, mesh, proto, record_z=levels)
    ids, rec = idl[0], recl[0]
    print(f"full model: face {np.round(full[5:], 4).tolist()} deg after steps 6-8 "
          f"({time.perf_counter() - t0:.0f} s)", flush=True)
    Xi = mesh.nodes[ids][:, :2]
    sub = R.make_scene(dict(R.CASES[args.case], Lv=args.layers))
    msub = scene_mesh(sub, h, **counts)
    order = match_xy(Xi, msub.nodes[msub.bottom])
    fits = [affine_fit(Xi, U)[0] for U in rec]
    Ab = np.column_stack([np.ones(len(order)), Xi[order]])
    k20 = min(20, len(rec) - 1)
    res = affine_fit(Xi, rec[k20])[1]
    print(f"interface z = {zi:g} mm, affine-fit residual at "
          f"sub-step {k20}: rms {np.sqrt((res ** 2).mean(0)).round(4).tolist()}, "
          f"max {np.abs(res).max(0).round(4).tolist()} mm (x, y, z)", flush=True)

    warp = None
    if args.warp_from is not None:
        # the interior's own warping: the residual of the affine fit at z = warp_from,
        # matched node by node in (X, Y)
        Xw = mesh.nodes[idl[1]][:, :2]
        ow = match_xy(Xw, Xi[order])
        warp = [affine_fit(Xw, U)[1][ow] for U in recl[1]]
        if args.row_sigma is not None:
            for k in (6 * SPLIT - 1, 8 * SPLIT - 1):
                print(f"interface z = {args.warp_from:g} mm after step {(k + 1) // SPLIT}, "
                      f"in-plane wall warping against the row solve at hole strain "
                      f"{args.row_sigma:g}: {compare_row(sc, mesh, idl[1], recl[1][k], args.row_sigma)}",
                      flush=True)

    def bc(which):
        def f(k, X):
            e, a = rec[k][order], Ab @ fits[k]
            if which == "affine+warp":
                return (a + warp[k]).reshape(-1)
            out = {"exact": e, "affine": a}.get(which, e.copy())
            if which == "z-affine":
                out[:, 2] = a[:, 2]
            elif which == "xy-affine":
                out[:, :2] = a[:, :2]
            return out.reshape(-1)
        return f
    for which in ("exact", "affine", "z-affine", "xy-affine") + (("affine+warp",) if warp else ()):
        t1 = time.perf_counter()
        try:
            f, _, _ = run(sub, msub, proto, base=bc(which))
            print(f"{which:9s}: face {np.round(f[5:], 4).tolist()} deg "
                  f"({time.perf_counter() - t1:.0f} s)", flush=True)
        except RuntimeError as e:
            print(f"{which:9s}: failed ({e})", flush=True)


if __name__ == "__main__":
    main()
