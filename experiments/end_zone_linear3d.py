"""Can a linear-elastic 3D end zone explain the FEM's top-face tilt? (a diagnostic)

The ROM's remaining misses against the FEM (``experiments/rom_vs_fem.py``) are the
free top: the FEM's bending angle is the least-squares plane of the whole top face, and
the gel bulge and the wall's pull-down near that face tilt it away from the rod's
section (B2x4 after Table 1: face 1.396 deg, wall-only top 1.086, the ROM's rod 1.349;
after unloading the locked wall top stays at 1.085 while the face drops to 0.994).

This script solves the free-top boundary layer as a *linear* 3D problem with
scikit-fem, independently of both models: a 2 x 8 block of the case's cells (3 mm hex
mesh of ``solver.fem``, clamped base), isotropic linear gel (E_g, nu_g) and wall
(E_w, 0.35), loaded by a unit isotropic eigenstrain in the gel of one column at a time.
The end correction is each top plane (whole face, gel only, wall only; weighted
least-squares planes like the FEM's) minus the interior's plane-section kinematics
(sections at z = 3h..5h, extrapolated linearly to the top). Superposing the columns'
cases with the eigenstrains that reproduce the ROM's interior gel forces N* gives the
linear prediction of (face - rod) after Table 1 (rubbery wall: bounds E_w = E_inf
fully relaxed and the 60 s reading) and of its change on unloading (glassy wall,
Delta N*), beside the FEM's and the ROM end-zone model's.

    python -m experiments.end_zone_linear3d [--out experiments/results/end_zone_linear3d.json]

Reads the FEM cache of ``rom_vs_fem`` (no FEM run). ~2 min on the dev machine.

The linear tilts are slopes over reference X; the FEM fits deformed nodes, ~1.1 x wider
(divide by that to compare strictly). Measured (B2x4, nu_gel 0.25; the FEM's 3 mm run and
the ROM's rod): wall-only top -0.234 deg relaxed (FEM -0.292), face after Table 1 +0.010 /
+0.077 for the two wall moduli (FEM +0.018), change on unloading -0.296 (FEM -0.394; the
ROM's -0.427): the linear boundary layer explains the wall and the sign and size of the
face tilts but not the unloading's 28 % gel shrinkage into a locked wall, a large-strain
effect. That agreement after Table 1 rests on the ROM's condensed gel tangent (8.6 MPa,
which carries the wall's lateral response) taken as the gel's Young's modulus; with the
gel law's own drained tangent at the cores' state (J ~ 6.4: E 5.2 MPa, nu 0.21) the face
tilts +0.064 deg, like the ROM's bars, while the unloading change stays -0.30 (drained
tangent at pH 2, J 6.4: E 3.5, nu -0.18; the condensed one with nu 0.25 / 0.1 / -0.2:
-0.296 / -0.312 / -0.275): ``--scan``, 1 min, ``end_zone_linear3d_scan.json``.
Curling columns (``--curling``, 2 min, ``end_zone_linear3d_curling.json``: a 1 x 8
column of the case's frustum cells on the 2 mm mesh, nu_gel 0.25, tilts about the bending
axis; FEM and ROM from the test reference against the ROM's rod), face minus rod after
Table 1 / its change on unloading, deg: C1x4d1 FEM -0.054 / -0.807, ROM end zones +0.150
/ -0.975, linear +0.050 (relaxed wall, E_inf) or +0.179 (60 s wall) / -0.736; C1x4d05
FEM -0.027 / -0.380, ROM +0.068 / -0.459, linear +0.021 or +0.086 / -0.336 (C1x2d1: the
same section state as C1x4d1). All scale with the core's offset. The linear boundary
layer has the ROM's sign after Table 1, not the FEM's (the bars sit near its 60 s-wall
reading), and 9-12 % less than the FEM's drop: the curling face is a large-strain effect
in both states, so a linear 3D end zone would not reach the target there either.
Pattern term (``pattern_rad``: the ROM's piecewise tilt formula fed with the field's
own per-column region means, minus the face's least-squares tilt): +0.090 /
+0.028 deg for B2x4 (relaxed / 60 s wall), +0.045 / +0.014 for xi_t 0.5, against the
FEM's +0.26 / +0.13 (``experiments/end_zone_regions.py``, deformed coordinates; ~1.17 x
that in reference ones): the linear layer carries about a third of it.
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

CASES = ("B2x4", "B2x8", "B2x4t05")
LOCAL_LV = 8
MESH_MM = 3.0
NU_GEL = (0.25, 0.4)
NU_WALL = 0.35


def local_block(Lh, xi_t):
    from skfem import Basis, ElementHex1, ElementVector, MeshHex
    from solver.fem._verify import VTK_TO_SKFEM_HEX
    from solver.fem.simulate import scene_mesh
    sc = scenes.bending_block(Lh, LOCAL_LV, xi_t, gel=R.GEL, smp=R.SMP)
    mesh = scene_mesh(sc, MESH_MM)
    m = MeshHex(mesh.nodes.T.copy(), np.asarray(mesh.hexes)[:, VTK_TO_SKFEM_HEX].T.copy())
    return sc, mesh, Basis(m, ElementVector(ElementHex1()), intorder=3)


def unit_cases(sc, mesh, basis, Eg, nug, Ew):
    """Per column i: vertex displacements (n, 3) under a unit isotropic eigenstrain of
    gel i, and the interior gel forces of all columns (N, compression positive)."""
    from skfem import BilinearForm, LinearForm, asm, condense, solve
    from skfem.helpers import ddot, div, sym_grad, trace
    from skfem.models.elasticity import lame_parameters
    gel = mesh.region == 0
    lam, mu = lame_parameters(np.where(gel, Eg, Ew), np.where(gel, nug, NU_WALL))
    nq = basis.X.shape[1]
    lq, mq = np.repeat(lam[:, None], nq, 1), np.repeat(mu[:, None], nq, 1)

    @BilinearForm
    def a(u, v, w):
        e = sym_grad(u)
        return 2 * w["mu"] * ddot(e, sym_grad(v)) + w["lam"] * trace(e) * div(v)

    @LinearForm
    def load(v, w):
        return w["s"] * (3 * w["lam"] + 2 * w["mu"]) * div(v)

    K = asm(a, basis, mu=mq, lam=lq)
    fixed = basis.get_dofs(lambda x: np.abs(x[2]) < 1e-9).all()
    col = np.array([sc.cells[c].column for c in mesh.cell_index])
    zc = mesh.nodes[mesh.hexes, 2].mean(axis=1)
    mid = (zc > 3 * sc.h_mm) & (zc < 5 * sc.h_mm)
    out = []
    for i in range(sc.Lh):
        s = (gel & (col == i)).astype(float)
        u = solve(*condense(K, asm(load, basis, s=np.repeat(s[:, None], nq, 1), lam=lq, mu=mq),
                            D=fixed))
        G = basis.interpolate(u).grad
        e = 0.5 * (G + np.transpose(G, (1, 0, 2, 3)))
        tr = e[0, 0] + e[1, 1] + e[2, 2] - 3 * s[:, None]
        szz = lam[:, None] * tr + 2 * mu[:, None] * (e[2, 2] - s[:, None])
        N = [-(szz[sel] * basis.dx[sel]).sum() / (2 * sc.h_mm)
             for sel in (mid & gel & (col == j) for j in range(sc.Lh))]
        out.append((u[basis.nodal_dofs].T, np.array(N)))
    return out


def superposed(sc, mesh, basis, Eg, nug, Ew, load):
    """``unit_cases`` and the eigenstrain weights that reproduce the interior gel forces
    ``load`` (N per column, compression positive)."""
    cs = unit_cases(sc, mesh, basis, Eg, nug, Ew)
    M = np.column_stack([N for _, N in cs])
    return cs, np.linalg.solve(M, np.asarray(load, float))


def _plane(X, U, nodes, w, axis=0):
    """Mean axial displacement and the weighted least-squares slope du_z/dX (axis 1:
    du_z/dY)."""
    x = X[nodes, axis] - (w * X[nodes, axis]).sum() / w.sum()
    uz = U[nodes, 2]
    return (w * uz).sum() / w.sum(), (w * x * uz).sum() / (w * x * x).sum()


def pattern_rad(sc, mesh, U):
    """The face's pattern term of a field U: the ROM's piecewise tilt formula fed with the
    field's per-column gel and wall mean top offsets (from the interior's plane sections
    extrapolated to the top; ``end_zones.EndZones.corrections``: the wall about its hole
    centre) minus the face's own least-squares tilt (rad, reference coordinates)."""
    from experiments.end_zone_regions import column_regions
    from solver.fem.simulate import _face_quads, plane_weights
    X, L, D, Lh = mesh.nodes, sc.length_mm, sc.D_mm, sc.Lh
    r0, r1 = _rod_top(sc, mesh, U)
    xc = 0.5 * (Lh - 1) * D
    face = _plane(X, U, *plane_weights(X, _face_quads(mesh, L)))[1] - r1
    regs = column_regions(mesh, L, D, Lh)
    Iu = Lh * D ** 4 / 12 + D * D * sum((i * D - xc) ** 2 for i in range(Lh))
    m = 0.0
    for i in range(Lh):
        d = sc.cells[int(np.flatnonzero([c.column == i and c.layer == sc.Lv - 1
                                         for c in sc.cells])[0])].d_top_mm
        Ag = math.pi * d * d / 4
        for reg, A in ((0, Ag), (1, D * D - Ag)):
            nodes, w = regs[reg, i]
            off = (w * U[nodes, 2]).sum() / w.sum() - (r0 + r1 * (i * D - xc))
            m += A * off * (i * D - xc)
    return m / Iu - face


def _rod_top(sc, mesh, U):
    """(offset mm, tilt rad) of the interior's plane sections (z = 3h..5h) extrapolated
    to the top."""
    from solver.fem.simulate import _face_quads, plane_weights
    X, L = mesh.nodes, sc.length_mm
    zs = [j * sc.h_mm for j in range(3, 6)]
    sec = np.array([_plane(X, U, *plane_weights(X, _face_quads(mesh, z))) for z in zs])
    return [np.polyval(np.polyfit(zs, sec[:, k], 1), L) for k in (0, 1)]


def end_corrections(sc, mesh, U):
    """{face, gel, wall: (offset mm, tilt rad)} of the top planes minus the interior's
    plane sections extrapolated to the top."""
    from solver.fem.simulate import _face_quads, plane_weights
    X, L = mesh.nodes, sc.length_mm
    rod = _rod_top(sc, mesh, U)
    planes = {"face": plane_weights(X, _face_quads(mesh, L))}
    for reg, name in ((0, "gel"), (1, "wall")):
        planes[name] = R._region_plane(mesh, L, reg)[:2]
    return {k: np.array(_plane(X, U, *p)) - rod for k, p in planes.items()}


def rom_states(case):
    """The ROM (compliant law, end zones) after Table 1 and after unloading: N* per
    column, gel tangent modulus, rod and face angles."""
    def read(k, model, ez):
        top = ez._element(0, ez._prony(1.0, model.temperatures_K()[0])[2])
        Ag = sum(c["Ag"] for c in ez.cols[0]["per"])
        return dict(Nstar=ez.Nstar.tolist(), Eg=sum(t[1] for t in top) / Ag,
                    rod=float(model.bending_angle_deg()[0, 0]), face=ez.tip()[2])
    st = R.rom_end_zone_states(R.make_scene(case), scenes.lock_and_unload(), read, (6, 7))
    return [st[6], st[7]]


def gel_drained_moduli(J, pH, eps=1e-6):
    """(E, nu) of the gel's drained tangent (current configuration) at the isotropic
    swelling J (relative to dry) and pH: finite differences of ``GelLaw.cauchy``."""
    from solver.materials.gel import GelLaw
    law = GelLaw(R.GEL, ref_pH=2.0)
    F = np.eye(3) * J ** (1.0 / 3.0) / law.lam0
    s0 = law.cauchy(F, pH)[0]
    s1 = law.cauchy(F @ np.diag([1.0, 1.0, 1.0 + eps]), pH)[0]
    C11, C12 = (s1[2, 2] - s0[2, 2]) / eps, (s1[0, 0] - s0[0, 0]) / eps
    return (C11 - C12) * (C11 + 2 * C12) / (C11 + C12), C12 / (C11 + C12)


def moduli_scan(case="B2x4"):
    """The linear prediction's sensitivity to the gel's moduli (rows: state, E_g, nu_g,
    face tilt deg): the ROM's condensed tangent with nu 0.25-0.4 (what ``main`` uses)
    against the gel law's own drained tangent at isotropic states near the block's
    (its top cores' J = lam0^3 (tau + s)^2 lam ~ 6.4 after Table 1 and after unloading,
    where the locked wall holds the pH 2 gel at its swollen size; also J 5.4 at pH 8)."""
    from solver.materials import smp_modulus_MPa
    from solver.materials.smp_params import get_smp_preset
    spec = R.CASES[case]
    sc, mesh, basis = local_block(spec["Lh"], spec["xi_t"])
    t1, un = rom_states(case)
    dN = np.array(un["Nstar"]) - np.array(t1["Nstar"])
    E_rel = get_smp_preset(R.SMP).E_inf_MPa
    E_cold = float(smp_modulus_MPa(295.0, R.SMP))
    rows = [("table1", t1["Eg"], nu, E_rel, t1["Nstar"], "ROM tangent") for nu in (0.25, 0.0)]
    rows += [("table1", *gel_drained_moduli(J, 8.0), E_rel, t1["Nstar"], f"drained J {J}")
             for J in (5.4, 6.4)]
    rows += [("unload", un["Eg"], nu, E_cold, dN, "ROM tangent") for nu in (0.25, 0.1, -0.2)]
    rows += [("unload", *gel_drained_moduli(J, 2.0), E_cold, dN, f"drained J {J}")
             for J in (6.4,)]
    out = []
    for state, Eg, nug, Ew, load, what in rows:
        cs, e = superposed(sc, mesh, basis, Eg, nug, Ew, load)
        tilt = sum(ei * end_corrections(sc, mesh, U)["face"][1] for ei, (U, _) in zip(e, cs))
        out.append(dict(state=state, what=what, E_gel_MPa=float(Eg), nu_gel=float(nug),
                        E_wall_MPa=float(Ew), face_tilt_deg=math.degrees(tilt)))
        print(f"{case} {state:7s} {what:12s} E_g {Eg:6.3f} nu {nug:+.3f} E_w {Ew:7.1f}: "
              f"face {math.degrees(tilt):+.4f} deg", flush=True)
    return out


CURL_CASES = ("C1x4d1", "C1x4d05")
CURL_MESH_MM = 2.0


def curling_rows(ref_path="tests/data/fem_reference.json", nug=0.25):
    """Per curling case: the linear face-minus-rod tilt (deg, toward the bend) after
    Table 1 (relaxed and 60 s wall) and its change on unloading, beside the FEM's and
    the ROM end zones' (both against the ROM's rod; the FEM time-converged)."""
    from skfem import Basis, ElementHex1, ElementVector, MeshHex
    from solver.fem._verify import VTK_TO_SKFEM_HEX
    from solver.fem.simulate import _face_quads, plane_weights, scene_mesh
    from solver.materials import smp_modulus_MPa
    from solver.materials.smp_params import get_smp_preset
    ref = json.loads(Path(ref_path).read_text())["cases"]
    E_rel = get_smp_preset(R.SMP).E_inf_MPa
    E_60, E_cold = (float(smp_modulus_MPa(T, R.SMP)) for T in (360.0, 295.0))
    rows = []
    for case in CURL_CASES:
        spec = R.CASES[case]
        sc = scenes.curling_block(LOCAL_LV, spec["xi_d"], Lh=1, xi_t_mm=0.0, gel=R.GEL,
                                  smp=R.SMP)
        mesh = scene_mesh(sc, CURL_MESH_MM)
        m = MeshHex(mesh.nodes.T.copy(), np.asarray(mesh.hexes)[:, VTK_TO_SKFEM_HEX].T.copy())
        basis = Basis(m, ElementVector(ElementHex1()), intorder=3)
        t1, un = rom_states(case)
        X, L = mesh.nodes, sc.length_mm
        zs = [j * sc.h_mm for j in range(3, 6)]
        lin = {}
        for tag, Eg, Ew, load in (("table1_relaxed_wall", t1["Eg"], E_rel, t1["Nstar"]),
                                  ("table1_60s_wall", t1["Eg"], E_60, t1["Nstar"]),
                                  ("unload_change", un["Eg"], E_cold,
                                   np.array(un["Nstar"]) - np.array(t1["Nstar"]))):
            (U, N), = unit_cases(sc, mesh, basis, Eg, nug, Ew)
            sec = np.array([_plane(X, U, *plane_weights(X, _face_quads(mesh, z)), axis=1)
                            for z in zs])
            rod = np.polyval(np.polyfit(zs, sec[:, 1], 1), L)
            face = _plane(X, U, *plane_weights(X, _face_quads(mesh, L)), axis=1)[1]
            # the eccentric eigenstrain bends the column itself: its sign orients the tilt
            lin[tag] = math.degrees((face - rod) * load[0] / N[0]
                                    * math.copysign(1.0, sec[-1, 1]))
        f1 = ref[case]["table1"]["angle_deg_converged"] - t1["rod"]
        fu = ref[case]["unload"]["angle_deg_converged"] - un["rod"]
        row = dict(case=case, fem=dict(table1=f1, unload_change=fu - f1),
                   rom_end_zones=dict(table1=t1["face"] - t1["rod"],
                                      unload_change=(un["face"] - un["rod"]) -
                                      (t1["face"] - t1["rod"])),
                   linear3d=lin, nu_gel=nug, mesh_mm=CURL_MESH_MM)
        rz = row["rom_end_zones"]
        print(f"{case}: face - rod after Table 1 FEM {f1:+.3f}, ROM {rz['table1']:+.3f}, "
              f"linear {lin['table1_relaxed_wall']:+.3f} (relaxed wall) / "
              f"{lin['table1_60s_wall']:+.3f} (60 s); change on unloading FEM "
              f"{fu - f1:+.3f}, ROM {rz['unload_change']:+.3f}, linear "
              f"{lin['unload_change']:+.3f} deg", flush=True)
        rows.append(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="experiments/results/end_zone_linear3d.json")
    ap.add_argument("--fem-cache", default="experiments/results/rom_vs_fem_fem_cache.json")
    ap.add_argument("--curling", action="store_true",
                    help="only the curling columns (curling_rows)")
    ap.add_argument("--scan", action="store_true",
                    help="only the gel-moduli sensitivity of the 2 x 4 block (moduli_scan)")
    args = ap.parse_args(argv)
    if args.curling:
        rows = curling_rows()
        out = Path(args.out).with_name("end_zone_linear3d_curling.json")
        out.write_text(json.dumps(dict(command="python -m experiments.end_zone_linear3d "
                                               "--curling", rows=rows), indent=1))
        print(f"wrote {out}")
        return rows
    if args.scan:
        rows = moduli_scan()
        out = Path(args.out).with_name("end_zone_linear3d_scan.json")
        out.write_text(json.dumps(dict(command="python -m experiments.end_zone_linear3d --scan",
                                       case="B2x4", rows=rows), indent=1))
        print(f"wrote {out}")
        return rows
    t0 = time.perf_counter()
    cache = json.loads(Path(args.fem_cache).read_text())
    from solver.materials import smp_modulus_MPa
    from solver.materials.smp_params import get_smp_preset
    E_hot = {"relaxed": get_smp_preset(R.SMP).E_inf_MPa,
             "60 s": float(smp_modulus_MPa(360.0, R.SMP))}
    E_cold = float(smp_modulus_MPa(295.0, R.SMP))
    rows, blocks = [], {}
    print(f"{'case':8s} {'':18s} {'face-rod T1':>11s} {'change unl.':>11s} "
          f"{'wall-rod T1':>11s} {'wall chg':>9s}")
    for case in CASES:
        spec = R.CASES[case]
        fem = cache[f"{case}@3"]["steps"]
        t1, un = rom_states(case)
        f_face, f_wall = fem[6]["angle_deg"] - t1["rod"], fem[6]["wall_top_angle_deg"] - t1["rod"]
        f_chg = (fem[7]["angle_deg"] - un["rod"]) - f_face
        f_wchg = (fem[7]["wall_top_angle_deg"] - un["rod"]) - f_wall
        row = dict(case=case, fem=dict(face_minus_rod_table1=f_face, change_unload=f_chg,
                                       wall_minus_rod_table1=f_wall, wall_change_unload=f_wchg),
                   rom_end_zones=dict(face_minus_rod_table1=t1["face"] - t1["rod"],
                                      change_unload=(un["face"] - un["rod"]) -
                                      (t1["face"] - t1["rod"])),
                   rom_state=dict(table1=t1, unload=un), linear3d={})
        print(f"{case:8s} {'FEM':18s} {f_face:+11.3f} {f_chg:+11.3f} {f_wall:+11.3f} {f_wchg:+9.3f}")
        print(f"{case:8s} {'ROM end zones':18s} {row['rom_end_zones']['face_minus_rod_table1']:+11.3f} "
              f"{row['rom_end_zones']['change_unload']:+11.3f}")
        key = spec["xi_t"]
        if key not in blocks:
            blocks[key] = local_block(spec["Lh"], spec["xi_t"])
        sc, mesh, basis = blocks[key]
        dN = np.array(un["Nstar"]) - np.array(t1["Nstar"])
        for nug in NU_GEL:
            pred = {}
            for tag, Eg, Ew, load in [(f"T1 E_w {k}", t1["Eg"], E, t1["Nstar"])
                                      for k, E in E_hot.items()] + \
                                     [("unload", un["Eg"], E_cold, dN)]:
                cs, e = superposed(sc, mesh, basis, Eg, nug, Ew, load)
                corr = sum(ei * np.array([v for v in end_corrections(sc, mesh, U).values()])
                           for ei, (U, _) in zip(e, cs))
                pred[tag] = {k: dict(offset_mm=float(c[0]), tilt_deg=math.degrees(c[1]))
                             for k, c in zip(("face", "gel", "wall"), corr)}
                pred[tag]["pattern_deg"] = math.degrees(sum(
                    ei * pattern_rad(sc, mesh, U) for ei, (U, _) in zip(e, cs)))
            row["linear3d"][f"nu_gel {nug}"] = pred
            for k in E_hot:
                p = pred[f"T1 E_w {k}"]
                print(f"{case:8s} lin3D nu {nug} {k:7s} {p['face']['tilt_deg']:+11.3f} "
                      f"{pred['unload']['face']['tilt_deg']:+11.3f} {p['wall']['tilt_deg']:+11.3f} "
                      f"{pred['unload']['wall']['tilt_deg']:+9.3f}  pattern "
                      f"{p['pattern_deg']:+.3f}", flush=True)
        rows.append(row)
    out = dict(description="free-top end correction (deg, top plane minus the rod's "
                           "section): FEM (cache, 3 mm) and ROM (compliant law) against a "
                           "linear-elastic 3D boundary-layer solve (scikit-fem, 2 x 8 local "
                           "block, 3 mm); command: python -m experiments.end_zone_linear3d",
               E_wall_MPa=dict(hot=E_hot, cold=E_cold), rows=rows,
               wall_time_s=time.perf_counter() - t0)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out} in {out['wall_time_s']:.0f} s")


if __name__ == "__main__":
    main()
