"""The section law in extension along Table 1's pH path: ROM against the FEM's periodic cell.

Run:  python -m experiments.periodic_column_ph [--mesh 2.0] [--out F.json]      (~1 min)

``rom_vs_fem.periodic_column_fem`` (one layer with rollers on both faces: a long
column's section, no end effects) and ``periodic_column_rom`` at pH 5, 6, 7 and 8
(360 K, relaxed), for 16 and 17 mm cores: their free axial strains and the difference
between the two cores, which is what bends a two-column block. This checks whether
the finite blocks' interior, which turns more than the ROM's rod at pH 5-6 and less at
pH 8 (``end_zone_planes --all-steps``), comes from the section law in extension.

Measured (2 mm; ``experiments/results/periodic_column_ph.json``):

* ROM over FEM strain: 1.010-1.016 at every pH for both cores;
* the 17-minus-16 difference: 1.020 / 1.029 / 1.018 / 1.053 at pH 5 / 6 / 7 / 8.

The ROM is slightly high at every pH, with no change of sign. That sign change is
therefore not the section law in extension. At pH 8 the 2 mm cell is itself 0.8 / 1.2 %
below the 1 mm one (``periodic@1``, ``periodic_d17@1`` in the FEM cache). Against 1 mm
the ROM is +0.3 / +0.4 %, and the difference +0.9 %.
"""
from __future__ import annotations

import argparse
import json

from experiments import rom_vs_fem as R

PH = (5.0, 6.0, 7.0, 8.0)
CORES_MM = (16.0, 17.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=2.0)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    rows = []
    for d in CORES_MM:
        for pH in PH:
            rom = R.periodic_column_rom(d, pH)
            e = rom["strain"]
            fem = R.periodic_column_fem(a.mesh, d, pH, strains=(e - 0.006, e, e + 0.006))
            rows.append(dict(d_mm=d, pH=pH, rom_strain=e, fem_strain=fem["strain"],
                             rom_mu=rom["mu_area"], fem_mu=fem["mu_area"]))
            print(f"d {d:g} mm, pH {pH:g}: strain ROM {e:.5f} FEM {fem['strain']:.5f} "
                  f"(ratio {e / fem['strain']:.4f}); mu ROM {rom['mu_area']:.4f} "
                  f"FEM {fem['mu_area']:.4f}", flush=True)
    for pH in PH:
        r16, r17 = (next(r for r in rows if r["d_mm"] == d and r["pH"] == pH)
                    for d in CORES_MM)
        dr = r17["rom_strain"] - r16["rom_strain"]
        df = r17["fem_strain"] - r16["fem_strain"]
        print(f"pH {pH:g}: 17 - 16 mm strain ROM {dr:.5f} FEM {df:.5f} (ratio {dr / df:.3f})")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(dict(mesh_size_mm=a.mesh, rows=rows), f, indent=1)
    return rows


if __name__ == "__main__":
    main()
