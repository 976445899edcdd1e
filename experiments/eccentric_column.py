"""Interior rotation of a long column of eccentric cylindrical cores: FEM against ROM.

Run:  python -m experiments.eccentric_column [--mesh 2.5]

Diagnostic of the curling blocks' ROM error (issue 4): the curling cells are asymmetric
frustums stacked in a sawtooth; this column has the same mean eccentricity with neither
taper nor steps (16 units, gel d 16.5 mm offset +0.25 mm in y, validation gel Nv 0.10,
liu SMP, Table 1's actuation to pH 8 at 360 K). If the ROM matches here, the curling
error is the frustum geometry; if not, it is the eccentric core itself.
Measured (2.5 mm): FEM 0.469 deg/layer, ROM 0.400 (2 el/unit): the eccentric core.
The cause (FEM section at z = 80 mm: gel -403 N, wall +403 N of which 129 N is its
Poisson force nu (S_xx + S_yy)): that Poisson force acts 0.16 mm off the core's centre
toward the thick wall, where the ROM had lumped it at the core. With the offset from the
row's nonlinear plane-strain solve (``_cell_law``, "Poisson force"): ROM 0.451 (-3.8 %;
FEM at 1.5 mm: 0.4825, the ROM 6.5 % below it, 4.9 % on the FEM's 24-ramp history).
"""
from __future__ import annotations

import argparse

from experiments import rom_vs_fem as R
from solver.scenes.scene import Cell, Scene


def column(Lv=16, d_mm=16.5, offset_mm=0.25):
    cells = tuple(Cell(0, j, d_mm, d_mm, (0.0, offset_mm), (0.0, offset_mm), zone=j)
                  for j in range(Lv))
    return Scene("curling", cells, 1, Lv, 20.0, 10.0, "square", R.GEL, R.SMP, 2.0, plane="yz")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=2.5)
    args = ap.parse_args(argv)
    sc = column()
    rom = R.interior_rotation_rom(sc, elements_per_unit=2)
    fem = R.interior_fem(sc, args.mesh)
    if not fem["converged"]:
        raise SystemExit(f"FEM did not converge: {fem['message']}")
    print(f"eccentric column interior: FEM {fem['rot_deg_per_layer']:.4f} deg/layer "
          f"({args.mesh:g} mm; lateral slope {fem['lateral_slope']:.4f}, strain "
          f"{100 * fem['strain']:.2f} %), ROM {rom:.4f} deg/layer "
          f"({100 * (rom / fem['rot_deg_per_layer'] - 1):+.1f} %)")


if __name__ == "__main__":
    main()
