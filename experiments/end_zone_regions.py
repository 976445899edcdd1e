"""Where the ROM's end-zone model fails: the FEM's top face by region and column.

Run:  python -m experiments.end_zone_regions [--out experiments/results/end_zone_regions.json]

Diagnostic of issue 4's remaining misses (``experiments/rom_vs_fem.py``: the two-column
and curling blocks' face angles, 3-8 % off). The ROM's end zones (``solver.rom.
end_zones``) give each column one uniform offset of its gel top (dg) and one of its wall
top (dw) relative to the rod's top section, and tilt the face by their area-weighted
first moment. This script measures the same quantities on the FEM (reference-area-
weighted mean top z of each column's gel region and wall region, relative to the ROM's
rod top plane: the ROM's interior matches the FEM's section planes at mid-height to
0.7 % on the 2 x 4 block) for single columns of three core sizes and the 2 x 4 block,
after Table 1 and after unloading, and feeds the FEM's own region means to the ROM's
tilt formula.

Cases: bending_block(1, 4) with d0 = 15 / 16 / 17 mm (2 mm mesh) and the blocks of
``BLOCKS`` (``rom_vs_fem`` cases on their reference meshes; the curling column on 2 mm);
validation gel + liu SMP, lock_and_unload protocol as in ``rom_vs_fem``. ~5 min.

Per column and state: FEM and ROM gel offset, wall offset, their split; per single
column the end-zone compliances c = offset x area / N* (N* the ROM's gel force; on
unloading those of the change from Table 1); for the block the face angle of the ROM's
formula with the FEM's region means beside the FEM's face angle and the ROM's. (The ROM's base rotation, 0.02 deg, is left out of the rod
plane.)
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes

SINGLE_D = (15.0, 16.0, 17.0)
SINGLE_MESH = 2.0
#: blocks and their FEM meshes (those of ``rom_vs_fem.CASES``' references, 2 mm for the
#: curling column)
BLOCKS = (("B2x4", 2.5), ("B2x4t05", 2.5), ("B2x8", 3.0), ("C1x4d1", 2.0))
STATES = {6: "table1", 7: "unload"}


def column_regions(mesh, z0, D, Lh):
    """Per region (0 gel, 1 wall) and column: (nodes, weights) of the reference plane
    z0; nodes on a shared cell face count half to each side."""
    out = {}
    for reg in (0, 1):
        nodes, w, _ = R._region_plane(mesh, z0, reg)
        X = mesh.nodes[nodes, 0]
        for i in range(Lh):
            lo, hi = i * D - 0.5 * D, i * D + 0.5 * D
            f = np.where((X >= lo - 1e-9) & (X <= hi + 1e-9), 1.0, 0.0)
            f[(np.abs(X - lo) <= 1e-9) & (i > 0)] = 0.5
            f[(np.abs(X - hi) <= 1e-9) & (i < Lh - 1)] = 0.5
            out[reg, i] = (nodes, w * f)
    return out


def fem_top(scene, mesh_size_mm):
    """FEM after Table 1 and unloading: per column the gel and wall regions' mean top z
    (mm), and the whole face's angle."""
    from solver.fem.simulate import build_solver, scene_mesh
    proto = R.split_protocol(scenes.lock_and_unload(), 4, scene.ref_pH)
    mesh = scene_mesh(scene, mesh_size_mm)
    nz, zc = scene.n_zones, scene.zone_of_cell()
    sol = build_solver(scene, mesh, T0_K=proto.steps[0].T_per_zone(nz)[zc][mesh.cell_index])
    regs = column_regions(mesh, scene.length_mm, scene.D_mm, scene.Lh)
    out = {}
    for k, st in enumerate(proto.steps, start=1):
        kw = dict(pH_cell=st.pH_per_zone(nz)[zc], T_cell=st.T_per_zone(nz)[zc],
                  dt=st.duration_s, loads=np.zeros((mesh.n_nodes, 3)))
        s = sol.solve_step(max_cuts=10, **kw)
        if not s.converged:
            s = sol.solve_step(max_cuts=16, line_search="energy", **kw)
        if not s.converged:
            raise RuntimeError(f"FEM did not converge: {s.message}")
        if k % 4 == 0 and k // 4 - 1 in STATES:
            x = sol.deformed_nodes()
            z = {f"{'gel' if reg == 0 else 'wall'}{i}": float((w * x[n, 2]).sum() / w.sum())
                 for (reg, i), (n, w) in regs.items()}
            out[STATES[k // 4 - 1]] = z
    return out


def rom_top(scene, n_sub=R.ROM_SUBSTEPS):
    """ROM (compliant law, end zones) after Table 1 and unloading: the rod's top plane
    (tip z incl. the base zone's extra length, slope dz/dx), per column dg, dw, N*, and
    the face angle; and the end-zone object (for ``formula_angle``)."""
    from solver.rom import RomModel
    from solver.rom.end_zones import EndZones
    m = RomModel(scene, elements_per_unit=2, equilibrium=True, section_law="compliant")
    ez = EndZones(m)
    nz = scene.n_zones
    proto = scenes.lock_and_unload()
    pH0, T0 = np.full(nz, float(scene.ref_pH)), proto.steps[0].T_per_zone(nz)
    out = {}
    for k, st in enumerate(proto.steps):
        pH1, T1 = st.pH_per_zone(nz), st.T_per_zone(nz)
        for a in np.arange(1, n_sub + 1) / n_sub:
            if not m.step(pH0 + a * (pH1 - pH0), T0 + (a - 0.5 / n_sub) * (T1 - T0),
                          st.duration_s / n_sub).ok:
                raise RuntimeError(f"ROM step failed at protocol step {k}")
            ez.update(st.duration_s / n_sub, m.temperatures_K()[0])
        pH0, T0 = pH1, T1
        if k in STATES:
            ub = ez.corrections()[3]
            tip = m.tip_position_mm()[0, 0]
            rod = float(m.bending_angle_deg()[0, 0])
            _, t = m._local_nodes()
            t = t[0, 0, -1]
            out[STATES[k]] = dict(tip_z=float(tip[2] + ub), tip_x=float(tip[0]),
                                  slope=float(-t[0] / t[2]), rod_deg=rod,
                                  face_deg=float(ez.tip()[2]), dg=ez.dg.tolist(),
                                  dw=ez.dw.tolist(), Nstar=ez.Nstar.tolist())
    return out, ez


def formula_angle(ez, dg, dw):
    """The ROM's face angle with its end-zone offsets replaced by (dg, dw)."""
    keep = ez.dg.copy(), ez.dw.copy()
    ez.dg[:], ez.dw[:] = dg, dw
    ang = float(ez.tip()[2])
    ez.dg[:], ez.dw[:] = keep
    return ang


def analyse(name, scene, mesh_size_mm):
    t0 = time.perf_counter()
    fem = fem_top(scene, mesh_size_mm)
    t_fem = time.perf_counter() - t0
    rom, ez = rom_top(scene)
    D, Lh = scene.D_mm, scene.Lh
    rows = []
    for st in STATES.values():
        r, f = rom[st], fem[st]
        per = ez.cols[0]["per"]
        fg, fw = [], []
        for i in range(Lh):
            # the rod plane at the column centre (FEM frame: column i at x = i D)
            zr = r["tip_z"] + r["slope"] * (i * D - r["tip_x"])
            fg.append(f[f"gel{i}"] - zr)
            fw.append(f[f"wall{i}"] - zr)
        row = dict(case=name, state=st, fem_gel=fg, fem_wall=fw, rom_gel=r["dg"],
                   rom_wall=r["dw"], Nstar=r["Nstar"], rod_deg=r["rod_deg"],
                   rom_face_deg=r["face_deg"])
        if Lh == 1 and scene.kind == "bending":
            # compliance offset x area / N* after Table 1; on unloading that of the change
            # (offset - its Table 1 value) / (N* - its Table 1 value)
            c, b = per[0], (rows[-1] if st == "unload" else None)
            d0 = dict(fg=0.0, fw=0.0, rg=0.0, rw=0.0, N=0.0)
            if b is not None:
                d0 = dict(fg=b["fem_gel"][0], fw=b["fem_wall"][0], rg=b["rom_gel"][0],
                          rw=b["rom_wall"][0], N=b["Nstar"][0])
            dN = r["Nstar"][0] - d0["N"]
            row["c_fem"] = [(fg[0] - d0["fg"]) * c["Ag"] / dN, -(fw[0] - d0["fw"]) * c["Aw"] / dN]
            row["c_rom"] = [(r["dg"][0] - d0["rg"]) * c["Ag"] / dN,
                            -(r["dw"][0] - d0["rw"]) * c["Aw"] / dN]
        row["formula_with_fem_means_deg"] = formula_angle(ez, fg, fw)
        rows.append(row)
    return rows, t_fem


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="experiments/results/end_zone_regions.json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    cases = [(f"B1x4 d{d:g}", scenes.bending_block(1, 4, 0.0, d0_mm=d, gel=R.GEL, smp=R.SMP),
              SINGLE_MESH) for d in SINGLE_D]
    cases += [(k, R.make_scene(k), h) for k, h in BLOCKS]
    fem_face = json.loads(Path("experiments/results/rom_vs_fem_fem_cache.json").read_text())
    rows = []
    for name, sc, h in cases:
        rs, tf = analyse(name, sc, h)
        rows += rs
        print(f"{name} ({h:g} mm FEM, {tf:.0f} s)", flush=True)
    print(f"\n{'case':9s} {'state':7s} {'col':3s} {'gel FEM/ROM':>14s} {'wall FEM/ROM':>15s} "
          f"{'split FEM/ROM':>14s} {'c_gel FEM/ROM':>14s} {'c_wall FEM/ROM':>15s}")
    for r in rows:
        for i in range(len(r["fem_gel"])):
            line = (f"{r['case']:9s} {r['state']:7s} {i:3d} {r['fem_gel'][i]:+6.3f}/"
                    f"{r['rom_gel'][i]:+6.3f}  {r['fem_wall'][i]:+6.3f}/{r['rom_wall'][i]:+6.3f}  "
                    f"{r['fem_gel'][i] - r['fem_wall'][i]:6.3f}/"
                    f"{r['rom_gel'][i] - r['rom_wall'][i]:6.3f}")
            if "c_fem" in r:
                line += (f"  {r['c_fem'][0]:6.3f}/{r['c_rom'][0]:6.3f}  "
                         f"{r['c_fem'][1]:6.3f}/{r['c_rom'][1]:6.3f}")
            print(line)
    print("\nface angle (deg): FEM | ROM | ROM formula fed with the FEM's region means "
          "| that minus the FEM")
    for r in rows:
        if r["case"] in dict(BLOCKS):
            key = f"{r['case']}@{dict(BLOCKS)[r['case']]:g}"
            k = {v: k for k, v in STATES.items()}[r["state"]]
            r["fem_face_deg"] = fem_face[key]["steps"][k]["angle_deg"]
            print(f"  {r['case']:8s} {r['state']:7s} {r['fem_face_deg']:.4f} | "
                  f"{r['rom_face_deg']:.4f} | {r['formula_with_fem_means_deg']:.4f} | "
                  f"{r['formula_with_fem_means_deg'] - r['fem_face_deg']:+.4f}  "
                  f"(ROM rod {r['rod_deg']:.4f})")
    Path(args.out).write_text(json.dumps(dict(
        command="python -m experiments.end_zone_regions", rows=rows,
        wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {args.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
