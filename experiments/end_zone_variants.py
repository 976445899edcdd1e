"""Candidate changes to the ROM's end zones scored against the FEM reference (negative
results kept reproducible).

Run:  python -m experiments.end_zone_variants [--cases B2x2 B2x4 ...] [--out FILE.json]

One ROM run per reference case (``tests/data/fem_reference.json``, the accuracy tests'
protocol: compliant law, ramps, 24 sub-steps) drives one ``EndZones`` per variant
(``end_zone_fit.end_zone_tips``), so every variant sees the same rod. Per case and variant: the face angle and its error after Table 1 and after unloading,
and the tip error (% of the FEM's tip displacement), as ``test_accuracy`` computes them.

Variants (``solver.rom.end_zones`` has the model and its constants):

* ``bars``: the module as it is;
* ``step-modulus`` (BETA_TOP, BETA_BASE): the wall's modulus in the relief length taken as
  the step's algorithmic one (E_inf + sum_b gE_b: relaxed over a slow rubbery step, glassy
  when cold) instead of the preset's t_obs reading. Its relief length is the same for 15,
  16 and 17 mm cores (8.45 / 8.49 / 8.46 mm after Table 1), as the FEM's single columns
  suggest (``end_zone_regions``: compliances flat in the core size), but the gel's own
  tangent falls with the core (8.95 / 8.67 / 8.39 MPa), so the columns' net compliance
  still grows with it;
* ``shared-rubbery``: each column's gel relief compliance replaced, in proportion to how
  soft the wall is (w = min(1, 2 EA_g / (EA_g + EA_w))), by the section's area-weighted
  mean: a soft wall relieves as one body with its cores, a glassy one each core in its
  own tube.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from experiments.end_zone_fit import STATES, end_zone_tips
from solver.rom.end_zones import EndZones

REF_PATH = Path(__file__).resolve().parents[1] / "tests" / "data" / "fem_reference.json"


class StepModulus(EndZones):
    def _prony(self, dt, T):
        decay, gE, _ = super()._prony(dt, T)
        return decay, gE, self._smp.E_inf_MPa + gE.sum(axis=1)


class SharedRubbery(EndZones):
    def _relief(self, top):
        rel = super()._relief(top)
        per = self.cols[0]["per"]
        ok = [i for i, r in enumerate(rel) if r is not None]
        if not ok:
            return rel
        A = np.array([per[i]["Ag"] + per[i]["Aw"] for i in ok])
        cbar = float((A * [rel[i][0] * per[i]["Ag"] for i in ok]).sum() / A.sum())
        out = list(rel)
        for i in ok:
            EAg, EAw = top[i][1], top[i][2]
            w = min(1.0, 2.0 * EAg / (EAg + EAw))
            cg = rel[i][0]
            out[i] = ((1.0 - w) * cg + w * cbar / per[i]["Ag"], rel[i][1])
        return out


VARIANTS = {
    "bars": lambda m: EndZones(m),
    "step-modulus (6, 0.2)": lambda m: StepModulus(m, 6.0, 0.2),
    "step-modulus (5, 0.1)": lambda m: StepModulus(m, 5.0, 0.1),
    "shared-rubbery": lambda m: SharedRubbery(m),
}


def score(ref, case, variants):
    """{variant: {state: (angle deg, angle error, tip error)}} of one reference case."""
    e = ref["cases"][case]
    if ref["smp"] != R.SMP:
        raise ValueError(f"reference SMP {ref['smp']!r} is not rom_vs_fem's {R.SMP!r}")
    sc = R.make_scene(e["spec"])
    tips = end_zone_tips(sc, {v: VARIANTS[v] for v in variants})
    X = np.array([0.5 * (sc.Lh - 1) * sc.D_mm, 0.0, sc.length_mm])
    out = {}
    for v in variants:
        out[v] = {}
        for k, st in STATES.items():
            pos, _, ang = tips[v][k]
            f = e[st]
            ea = ((ang - f["angle_deg"]) / abs(f["angle_deg"])
                  if abs(f["angle_deg"]) > 1e-3 else None)     # a straight column
            tf = np.asarray(f["tip_mm"])
            out[v][st] = (float(ang), ea, float(np.linalg.norm(pos - tf) / np.linalg.norm(tf - X)))
    return out


def _pct(e):
    return "     -" if e is None else f"{100 * e:+6.2f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ref = json.loads(REF_PATH.read_text())
    ap.add_argument("--cases", nargs="*", default=list(ref["cases"]))
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS))
    ap.add_argument("--out", default="experiments/results/end_zone_variants.json")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = {c: score(ref, c, a.variants) for c in a.cases}
    for v in a.variants:
        print(f"== {v}   (angle error / tip error, % ; after Table 1 | after unloading)")
        for c in a.cases:
            t, u = res[c][v]["table1"], res[c][v]["unload"]
            print(f"  {c:8s} {t[0]:.4f} {_pct(t[1])} / {100 * t[2]:4.2f} | "
                  f"{u[0]:.4f} {_pct(u[1])} / {100 * u[2]:4.2f}")
    Path(a.out).write_text(json.dumps(dict(
        command="python -m experiments.end_zone_variants", reference=str(REF_PATH.name),
        results=res, wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {a.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
