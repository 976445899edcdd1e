"""Time-step error of the interior checks: one cyclic-periodic FEM layer and the ROM on
the same history with 4 / 8 / 16 (ROM also 64) implicit steps per hour-long ramp.

Run:  python -m experiments.interior_time_steps [--mesh 1.5] [--out FILE.json]

The ROM's interior tests (``tests/solver/rom/test_accuracy.py``, ``_rom_interior``)
compare both models at 4 steps per ramp, the FEM reference's own reading. Both integrate
the SMP's Prony law with first-order steps, so the comparison is fair if their time
errors agree. Measured (1.5 mm, deg/layer, 4 steps -> limit; FEM Richardson from 8 / 16,
ROM at 64):

* after Table 1's actuation: 2 x 16 block ROM +0.62 %, FEM +0.58 %; curling column ROM
  +0.73 %, FEM +0.64 %: the same to 0.1 %, so the actuated interiors compare fairly at 4;
* after locking and unloading they do not: 2 x 16 ROM +0.90 %, FEM +0.40 %; curling ROM
  +1.05 %, FEM +0.51 %. The unloaded / actuated ratio, 1.0 for a perfect lock, is
  0.9980 / 0.9967 (ROM / FEM, 2 x 16) and 0.9972 / 0.9970 (curling) at 4 steps, but
  1.0007 / 0.9949 and 1.0003 / 0.9957 converged in time: the FEM's interior gives back
  ~0.5 % of its rotation on unloading, the ROM's none (the interior lock test's 0.5 %
  holds at 4 steps only).

~7 min (the FEM's 16-step run of the 2 x 16 layer is 4 min).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from experiments.cyclic_interior import case_scene, cyclic_interior
from experiments.rom_vs_fem import richardson
from solver.rom import RomModel

CASES = ("2x16", "C1x16")
FEM_SPLITS = (4, 8, 16)
ROM_SPLITS = (4, 8, 16, 64)


def rom_interior(sc, split, e=4):
    """The ROM's interior rotation (deg/layer) after the actuation and after unloading,
    ``lock_and_unload`` in ``split`` steps per ramp (test_accuracy's ``_rom_interior``)."""
    m = RomModel(sc, equilibrium=True, section_law="compliant", elements_per_unit=e)
    j = sc.Lv // 2

    def rot():
        d = np.diff(m.node_positions_mm()[0, 0], axis=0)
        ang = np.degrees(np.arctan2(d[:, 1 if sc.kind == "curling" else 0], d[:, 2]))
        return float(-(ang[j * e:(j + 1) * e].mean() - ang[(j - 1) * e:j * e].mean()))

    for p in np.linspace(sc.ref_pH, 8.0, 6 * split + 1)[1:]:
        assert m.step(float(p), 360.0, 3600.0 / split).ok
    out = {"actuated": rot()}
    for T in np.linspace(360.0, 295.0, split + 1)[1:]:
        assert m.step(8.0, float(T), 3600.0 / split).ok
    for p in np.linspace(8.0, 2.0, split + 1)[1:]:
        assert m.step(float(p), 295.0, 3600.0 / split).ok
    out["unloaded"] = rot()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="1.5")
    ap.add_argument("--out", default="experiments/results/interior_time_steps.json")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = {}
    for case in CASES:
        fem = {}
        for k in FEM_SPLITS:
            r = cyclic_interior(case, a.mesh, time_split=k, unload=True)
            if not r.get("converged"):
                raise RuntimeError(f"{case}@{a.mesh}, {k} steps: {r.get('message')}")
            fem[k] = {"actuated": r["after"]["actuated"], "unloaded": r["after"]["unloaded"]}
        rom = {k: rom_interior(case_scene(case, Lv=16), k) for k in ROM_SPLITS}
        row = {"fem": fem, "rom": rom}
        for state in ("actuated", "unloaded"):
            f_lim = richardson(*(fem[k][state] for k in FEM_SPLITS))[0]
            row[f"{state}_fem_to_limit"] = f_lim / fem[4][state] - 1.0
            row[f"{state}_rom_to_64"] = rom[64][state] / rom[4][state] - 1.0
            print(f"{case:6s} {state:9s} FEM " + " / ".join(f"{fem[k][state]:.6f}"
                                                           for k in FEM_SPLITS)
                  + f" (limit {f_lim:.6f}, {100 * row[f'{state}_fem_to_limit']:+.2f} %); ROM "
                  + " / ".join(f"{rom[k][state]:.6f}" for k in ROM_SPLITS)
                  + f" ({100 * row[f'{state}_rom_to_64']:+.2f} % to 64)", flush=True)
        res[case] = row
    out = Path(a.out)
    out.write_text(json.dumps(dict(command="python -m experiments.interior_time_steps",
                                   mesh=a.mesh, cases=res,
                                   wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
