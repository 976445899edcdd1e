"""Interior rotation of a long column of eccentric cylindrical cores: FEM against ROM.

Run:  python -m experiments.eccentric_column [--mesh 2.5]

Diagnostic of the curling blocks' ROM error (issue 4): the curling cells are asymmetric
frustums stacked in a sawtooth; this column has the same mean eccentricity with neither
taper nor steps (16 units, gel d 16.5 mm offset +0.25 mm in y, validation gel Nv 0.10,
liu SMP, Table 1's actuation to pH 8 at 360 K). If the ROM matches here, the curling
error is the frustum geometry; if not, it is the eccentric core itself.
Measured (2.5 mm): FEM 0.469 deg/layer, ROM 0.400 (2 el/unit): the eccentric core.
"""
from __future__ import annotations

import argparse

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes
from solver.scenes import Protocol
from solver.scenes.scene import Cell, Scene


def column(Lv=16, d_mm=16.5, offset_mm=0.25):
    cells = tuple(Cell(0, j, d_mm, d_mm, (0.0, offset_mm), (0.0, offset_mm), zone=j)
                  for j in range(Lv))
    return Scene("curling", cells, 1, Lv, 20.0, 10.0, "square", R.GEL, R.SMP, 2.0, plane="yz")


def rom_rotation(sc, elements_per_unit=2):
    from solver.rom import RomModel
    m = RomModel(sc, equilibrium=True, section_law="compliant",
                 elements_per_unit=elements_per_unit)
    for p in np.linspace(sc.ref_pH, 8.0, 7)[1:]:
        m.step(float(p), 360.0, 3600.0)
    d = np.diff(m.node_positions_mm()[0, 0], axis=0)
    ang = np.degrees(np.arctan2(d[:, 1], d[:, 2]))
    e, j = elements_per_unit, sc.Lv // 2
    return float(-(ang[j * e:(j + 1) * e].mean() - ang[(j - 1) * e:j * e].mean()))


def fem_interior(sc, mesh_size_mm, time_split=4):
    from solver.fem.simulate import build_solver, scene_mesh
    proto = R.split_protocol(Protocol(scenes.table1().steps[:6]), time_split, sc.ref_pH)
    mesh = scene_mesh(sc, mesh_size_mm)
    nz, zc = sc.n_zones, sc.zone_of_cell()
    sol = build_solver(sc, mesh, T0_K=proto.steps[0].T_per_zone(nz)[zc][mesh.cell_index])
    for st in proto.steps:
        s = sol.solve_step(pH_cell=st.pH_per_zone(nz)[zc], T_cell=st.T_per_zone(nz)[zc],
                           dt=st.duration_s, loads=np.zeros((mesh.n_nodes, 3)), max_cuts=12)
        if not s.converged:
            raise RuntimeError(s.message)
    return R.interior_metrics(sc, mesh, sol.deformed_nodes())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=2.5)
    args = ap.parse_args(argv)
    sc = column()
    rom = rom_rotation(sc)
    fem = fem_interior(sc, args.mesh)
    print(f"eccentric column interior: FEM {fem['rot_deg_per_layer']:.4f} deg/layer "
          f"({args.mesh:g} mm; lateral slope {fem['lateral_slope']:.4f}, strain "
          f"{100 * fem['strain']:.2f} %), ROM {rom:.4f} deg/layer "
          f"({100 * (rom / fem['rot_deg_per_layer'] - 1):+.1f} %)")


if __name__ == "__main__":
    main()
