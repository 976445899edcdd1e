"""ROM against the FEM at every step of the accuracy protocol, not only its two end states.

Run:  python -m experiments.rom_vs_fem_steps [--cases C1x4d1 ...] [--out F.json]   (~30 s)

``tests/solver/rom/test_accuracy.py`` compares the ROM with the FEM after Table 1 (step
7 of ``scenes.lock_and_unload``: pH 2 -> 8 at 360 K in six steps, then cooling) and after
unloading (step 8). This prints the whole path for each reference case. The FEM values
are the reference mesh's (``tests/data/fem_reference.json``, the case's ``mesh``) from
the checked-in cache ``experiments/results/rom_vs_fem_fem_cache.json``: the face angle
(least-squares plane of the whole top face) and the wall-only top plane. They are not
corrected for the FEM's time steps, which matters by 0.4-1.3 % at the end states. The
ROM is the accuracy tests' run (compliant law, ramps, 24 sub-steps), once with
``end_zones=True`` (what the tests compare) and once without (the rod alone).

Columns per step: FEM face, FEM wall top, ROM rod, ROM with end zones, their relative
error, and the two face-minus-rod tilts, the ROM end zones' and the FEM face's minus the
ROM's rod. Results: ``experiments/results/rom_vs_fem_steps.json``.

Measured (session 15; steps 1-6 are pH 3-8 at 360 K, 7 the cooling, 8 the unloading):

* Up to pH 6 (step 4) the ROM with end zones follows the FEM's face: within -2.3 /
  +3.6 % (C1x4d1), -0.2 / +4.9 % (C1x4d05), +0.6 to +1.7 % (B2x4, B2x8, B2x4t05),
  +3.5 / +5.0 % (B2x2), +6.3 / +14.2 % (C1x2d1) at steps 3 / 4.
* At pH 7 and 8 (steps 5, 6) the errors jump: C1x4d1 +12.4 / +11.7 %, C1x4d05 +13.2 /
  +11.7 %, C1x2d1 +27.9 / +25.0 %, B2x2 +8.1 / +5.6 %. The blocks stay at +1.9 to +4.0 %.
* The FEM face's excess over the ROM's rod is not monotonic in the swelling, in every
  case. It grows to pH 6 and then falls, below zero at pH 8 on all but the 2 x 2 and
  2 x 4 blocks. C1x4d1: +0.091 / +0.183 / +0.051 / -0.055 deg at pH 5 / 6 / 7 / 8;
  B2x8: +0.023 / +0.067 / +0.020 / -0.029. The end zones' tilt also peaks, but later
  and less. C1x4d1: +0.083 / +0.220 / +0.265 / +0.173; B2x8: +0.028 / +0.074 / +0.073 /
  +0.040.
* The rod alone is below the FEM's face up to pH 7 and above it at pH 8 on every case
  but the 2 x 2 and 2 x 4 blocks, which stay below. Part of that is the references'
  coarse interiors, which turn 1.7-2.3 % less than at 0.75 mm (README).

So the misses after Table 1 are made at the last two pH steps, where the swelling is
largest and the FEM's free top gives back tilt that the shear-lag bars keep.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from experiments.rom_vs_fem import fem_key
from solver import scenes
from solver.rom import simulate_rom

ROOT = Path(__file__).resolve().parents[1]
REF = json.loads((ROOT / "tests" / "data" / "fem_reference.json").read_text())
CACHE = ROOT / "experiments" / "results" / "rom_vs_fem_fem_cache.json"


def run_case(case, cache):
    from tests.solver.rom.test_accuracy import ROM_SUBSTEPS, make_scene
    e = REF["cases"][case]
    fem = cache[fem_key(case, e["mesh"])]
    face = np.array([s["angle_deg"] for s in fem["steps"]])
    wall = np.array([s["wall_top_angle_deg"] for s in fem["steps"]])
    sc = make_scene(e["spec"])
    rom = {}
    for ez in (False, True):
        r = simulate_rom(sc, scenes.lock_and_unload(), ramp=True,
                         time_substeps=ROM_SUBSTEPS, end_zones=ez)
        assert r.converged, r.message
        rom[ez] = np.asarray(r.history["bending_angle_deg"])[-len(face):]
    rows = []
    for i in range(len(face)):
        rows.append(dict(step=i + 1, fem_face_deg=float(face[i]), fem_wall_top_deg=float(wall[i]),
                         rom_rod_deg=float(rom[False][i]), rom_deg=float(rom[True][i]),
                         rom_error_rel=float(rom[True][i] / face[i] - 1.0),
                         rom_tilt_deg=float(rom[True][i] - rom[False][i]),
                         fem_face_minus_rod_deg=float(face[i] - rom[False][i])))
    return dict(fem_mesh=e["mesh"], steps=rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", default=list(REF["cases"]))
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    cache = json.loads(CACHE.read_text())
    out = {}
    for case in a.cases:
        res = run_case(case, cache)
        out[case] = res
        print(f"{case} (FEM mesh {res['fem_mesh']})")
        print(" step  FEM face  FEM wall top  ROM rod  ROM (end zones)  error   ROM tilt  "
              "FEM face - ROM rod")
        for r in res["steps"]:
            print(f" {r['step']:4d} {r['fem_face_deg']:9.4f} {r['fem_wall_top_deg']:12.4f} "
                  f"{r['rom_rod_deg']:8.4f} {r['rom_deg']:16.4f} {100 * r['rom_error_rel']:+6.1f} % "
                  f"{r['rom_tilt_deg']:+8.4f} {r['fem_face_minus_rod_deg']:+10.4f}")
    if a.out:
        Path(a.out).write_text(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
