"""Where the ROM's end-zone model fails: the FEM's top face by region and column.

Run:  python -m experiments.end_zone_regions [--smp-law svk|neo_hookean] [--out FILE.json]

Diagnostic of issue 4's remaining misses (``experiments/rom_vs_fem.py``: the two-column
and curling blocks' face angles, 3-8 % off). The ROM's end zones (``solver.rom.
end_zones``) give each column one uniform offset of its gel top (dg) and one of its wall
top (dw) relative to the rod's top section, and tilt the face by their area-weighted
first moment. This script measures the same quantities on the FEM (reference-area-
weighted mean top z of each column's gel region and wall region, relative to the ROM's
rod top plane at the region's deformed x since session 9: the ROM's interior matches the
FEM's section planes at mid-height to 0.7 % on the 2 x 4 block) for single columns of three core sizes and the 2 x 4 block,
after Table 1 and after unloading, and feeds the FEM's own region means to the ROM's
tilt formula.

Cases: bending_block(1, 4) with d0 = 15 / 16 / 17 mm (2 mm mesh) and the blocks of
``BLOCKS`` (``rom_vs_fem`` cases on the uniform meshes of their pairs, the curling
column on 2 mm; ``BLOCKS_NH`` with ``--smp-law neo_hookean``);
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
#: blocks and their FEM meshes (the uniform meshes of ``rom_vs_fem.CASES``' pairs, 2 mm for the
#: curling column)
BLOCKS = (("B2x4", 2.5), ("B2x4t05", 2.5), ("B2x8", 3.0), ("C1x4d1", 2.0))
#: with the neo-Hookean SMP law (``--smp-law``), whose FEM converges on uniform meshes
BLOCKS_NH = (("B2x2", 2.0), ("B2x4", 2.5), ("B2x4t05", 2.5), ("C1x4d1", 2.0))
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
    """FEM after Table 1 and unloading (``rom_vs_fem.fem_run``): per column the gel and
    wall regions' mean top z (mm, keys gel<i>, wall<i>) and the whole face's angle."""
    regs = {}

    def means(mesh, x):
        if not regs:
            regs.update(column_regions(mesh, scene.length_mm, scene.D_mm, scene.Lh))
        out = {}
        for (reg, i), (n, w) in regs.items():
            name = f"{'gel' if reg == 0 else 'wall'}{i}"
            out[name] = float((w * x[n, 2]).sum() / w.sum())
            out[name + "_x"] = float((w * x[n, 0]).sum() / w.sum())     # deformed x
        return out
    r = R.fem_run(scene, scenes.lock_and_unload(), mesh_size_mm, 4, extra=means)
    if not r["converged"]:
        raise RuntimeError(f"FEM did not converge: {r['message']}")
    return {name: r["steps"][k] for k, name in STATES.items()}


def formula_angle(ez, dg, dw):
    """The ROM's face angle with its end-zone offsets replaced by (dg, dw)."""
    keep = ez.dg.copy(), ez.dw.copy()
    ez.dg[:], ez.dw[:] = dg, dw
    ang = float(ez.tip()[2])
    ez.dg[:], ez.dw[:] = keep
    return ang


def rom_top(scene, fem):
    """ROM (compliant law, end zones) after Table 1 and unloading: per state the FEM's
    region means relative to the ROM's rod top plane (tip z incl. the base zone's extra
    length, the tangent's slope dz/dx) at the region's deformed x, the ROM's dg, dw,
    N*, rod and face angles, and the face angle of the ROM's formula fed with the FEM's
    means (at that state), plus the end-zone object's column data."""
    D, Lh = scene.D_mm, scene.Lh
    per = []

    def read(k, m, ez):
        f = fem[STATES[k]]
        tip = m.tip_position_mm()[0, 0]
        t = m._local_nodes()[1][0, 0, -1]
        z_tip, slope = tip[2] + ez.corrections()[3], -t[0] / t[2]
        # the rod's top plane at each region's deformed x (its columns spread by the
        # frame's lateral stretch, ~1.19 at the top face: at the reference x = i D the
        # rod's tilt would put slope (mu - 1) D / 2 into each column's offset)
        fg = [f[f"gel{i}"] - z_tip - slope * (f.get(f"gel{i}_x", i * D) - tip[0])
              for i in range(Lh)]
        fw = [f[f"wall{i}"] - z_tip - slope * (f.get(f"wall{i}_x", i * D) - tip[0])
              for i in range(Lh)]
        per[:] = ez.cols[0]["per"]
        return dict(fem_gel=fg, fem_wall=fw, rom_gel=ez.dg.tolist(), rom_wall=ez.dw.tolist(),
                    Nstar=ez.Nstar.tolist(), rod_deg=float(m.bending_angle_deg()[0, 0]),
                    rom_face_deg=float(ez.tip()[2]), fem_face_deg=f["angle_deg"],
                    formula_with_fem_means_deg=formula_angle(ez, fg, fw))
    st = R.rom_end_zone_states(scene, scenes.lock_and_unload(), read, tuple(STATES))
    return {STATES[k]: v for k, v in st.items()}, per


def analyse(name, scene, mesh_size_mm):
    t0 = time.perf_counter()
    fem = fem_top(scene, mesh_size_mm)
    t_fem = time.perf_counter() - t0
    rom, per = rom_top(scene, fem)
    rows = []
    for st in STATES.values():
        row = dict(case=name, state=st, **rom[st])
        if scene.Lh == 1 and scene.kind == "bending":
            # compliance offset x area / N* after Table 1; on unloading that of the change
            # from Table 1: (offset - its Table 1 value) / (N* - its Table 1 value)
            b = rom["table1"] if st == "unload" else None

            def change(key):
                return row[key][0] - (b[key][0] if b else 0.0)
            dN = change("Nstar")
            row["c_fem"] = [change("fem_gel") * per[0]["Ag"] / dN,
                            -change("fem_wall") * per[0]["Aw"] / dN]
            row["c_rom"] = [change("rom_gel") * per[0]["Ag"] / dN,
                            -change("rom_wall") * per[0]["Aw"] / dN]
        rows.append(row)
    return rows, t_fem


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smp-law", default="svk", choices=R.STRAIN_LAWS)
    ap.add_argument("--out", default=None,
                    help="default experiments/results/end_zone_regions[_<smp law>].json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    R.set_smp_law(args.smp_law)
    blocks = BLOCKS if args.smp_law == "svk" else BLOCKS_NH
    args.out = args.out or R.results_path("end_zone_regions")
    cases = [(f"B1x4 d{d:g}", scenes.bending_block(1, 4, 0.0, d0_mm=d, gel=R.GEL, smp=R.SMP),
              SINGLE_MESH) for d in SINGLE_D]
    cases += [(k, R.make_scene(k), h) for k, h in blocks]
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
        if r["case"] in dict(blocks):
            print(f"  {r['case']:8s} {r['state']:7s} {r['fem_face_deg']:.4f} | "
                  f"{r['rom_face_deg']:.4f} | {r['formula_with_fem_means_deg']:.4f} | "
                  f"{r['formula_with_fem_means_deg'] - r['fem_face_deg']:+.4f}  "
                  f"(ROM rod {r['rod_deg']:.4f})")
    Path(args.out).write_text(json.dumps(dict(
        command="python -m experiments.end_zone_regions" + (
            "" if args.smp_law == "svk" else f" --smp-law {args.smp_law}"), rows=rows,
        wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {args.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
