"""ROM against the full FEM with one column actuated: the envs' way of bending a block.

Run:  python -m experiments.column_actuation [--cases B2x4t05c0 ...] [--out F.json]
                                             [--write-reference] [--no-time-study]

``experiments/rom_vs_fem.py``'s family swells every cell alike (the paper's Table 1), so
its blocks bend only by their cores' size difference (under 3 deg). The envs set the pH
per column and segment (Bend-v0: ``bending_block(2, 20, 0.5, zones="segment")``, its
phi_max 43.6 deg with one column at pH 8 and the other at 2), a load case that family
does not have: one core swells, its neighbour stays shrunk, and the shared wall between
them carries the difference. Here the same materials (validation gel Nv 0.10, "liu"
SMP, St Venant-Kirchhoff wall) go through ``one_column(Lh, col)``: column ``col`` from
pH 2 to 8 in unit steps at 360 K, the others held at pH 2, cooling to 295 K at pH 8
(step 7, "actuated"), then every column at pH 2 at 295 K (step 8, "unload"); one hour a
step, read as linear ramps, as ``rom_vs_fem`` reads Table 1.

FEM: each case on a mesh pair (the finer is the reference, the change from the coarser
its discretisation-error estimate), 4 sub-ramps per step, and Richardson's correction
for the time steps from 8 and 16 sub-ramps on the reference mesh (``rom_vs_fem``'s
``time_correction``: the backward-Euler Prony step is first order). ROM:
``simulate_rom`` with the compliant law and end zones, 24 sub-steps per step, as
``tests/solver/rom/test_accuracy.py`` runs it. Errors as ``rom_vs_fem``: angle relative
to the FEM's angle, tip distance relative to the FEM's tip displacement.

``--write-reference`` writes ``tests/data/fem_column_reference.json`` (read by
``tests/solver/rom/test_accuracy_columns.py``). Results, FEM runs included (a later call
reuses them): ``experiments/results/column_actuation.json``. The full set of FEM runs
takes ~64 min of one core (2 x 20 block: 3 mm mesh 260 s, 3/gr2 357 s, its time study
on 3 mm 433 + 667 s; two processes with disjoint ``--cases`` and ``--out`` files, merged,
took 35 min); from the cached runs the ROM part takes 16 s.

Measured (session 17; FEM reference mesh corrected for its time steps, +0.8-1.2 % of
the angle; its change from the coarser mesh 0.2-1.0 %). Signed angle error and tip error
(of the FEM's tip displacement), actuated / unloaded, %; "rod": the ROM without end
zones, the angle and tip the envs read:

| case | FEM angle, deg | ROM angle | ROM tip | rod angle | rod tip |
| --- | --- | --- | --- | --- | --- |
| 2 x 4, column 0 (16 mm core) | 8.914 / 6.652 | +1.0 / -1.5 | 7.3 / 7.2 | -5.6 / +25.7 | 7.6 / 16.1 |
| 2 x 4, column 1 (16.5 mm core) | 9.587 / 7.124 | +1.6 / -1.0 | 7.7 / 7.6 | -4.8 / +27.3 | 7.9 / 16.9 |
| 2 x 8, column 0 | 17.136 / 14.831 | +1.6 / +0.5 | 2.6 / 2.4 | -1.8 / +12.8 | 2.5 / 4.9 |
| 2 x 20, column 0 (Bend-v0's block) | 41.944 / 39.477 | +1.7 / +1.3 | 1.4 / 1.4 | +0.3 / +5.9 | 1.4 / 1.7 |
| 2 x 4 curling, xi_d 1, column 0 | 9.625 / 6.949 | +2.5 / +0.7 | 8.4 / 8.3 | -5.1 / +30.7 | 8.4 / 18.6 |
| 2 x 10 curling, xi_d 1, column 0 (Curl-v0's block) | 23.142 / 20.367 | +1.8 / +1.2 | 2.2 / 2.1 | -1.3 / +11.5 | 2.1 / 3.8 |

Every angle is within 3 %, and so is every tip from 8 layers on (Bend-v0's and Curl-v0's
blocks included). The 4-layer blocks' tips are 0.23-0.33 mm too far along the bending
direction: the FEM's section centroids follow the ROM's rod to 0.05 mm up to z = 30 mm
and fall 0.28 mm behind it over the top layer (2 x 4, column 0, 3 mm mesh). There the
FEM's section planes turn more than the rod (8.6 against 7.9 deg at z = 37.5 mm) while
the two columns' mean lateral displacements move 0.28 mm further apart than at
mid-height (scene frame; consistent with the actuated cell widening toward its free
top): a free-top effect the end zones, which correct only the face's axial offsets, do
not carry (not yet modelled). The rod alone misses the unloaded angle by 6-31 %:
unloading drops the face by the gel's sinking at the top, which only the end zones
carry.
"""
from __future__ import annotations

import argparse
import datetime
import json
import sys
import time
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes
from solver.scenes import Protocol, Step

#: name -> (kind, Lh, Lv, xi_t mm, xi_d mm, actuated column, FEM mesh pair coarse -> fine)
CASES = {
    "B2x4t05c0": ("bending", 2, 4, 0.5, 0.0, 0, ("3", "2.5/gr2")),
    "B2x4t05c1": ("bending", 2, 4, 0.5, 0.0, 1, ("3", "2.5/gr2")),
    "B2x8t05c0": ("bending", 2, 8, 0.5, 0.0, 0, ("3", "3/gr2")),
    "B2x20t05c0": ("bending", 2, 20, 0.5, 0.0, 0, ("3", "3/gr2")),     # Bend-v0's block
    "C2x4d1c0": ("curling", 2, 4, 0.5, 1.0, 0, ("3", "2.5/gr2")),
    "C2x10d1c0": ("curling", 2, 10, 0.5, 1.0, 0, ("3", "2.5/gr2")),   # Curl-v0's block
}
STATES = ("actuated", "unload")
#: cases whose time correction comes from their coarser mesh (the long blocks: 6 x their
#: fine run's time otherwise), as rom_vs_fem's TIME_MESH
TIME_SPLITS = (8, 16)
TIME_ON_COARSE = ("B2x20t05c0", "C2x10d1c0")
ROM_SUBSTEPS = 24
REF_PATH = Path(__file__).resolve().parents[1] / "tests" / "data" / "fem_column_reference.json"
OUT = Path(__file__).resolve().parent / "results" / "column_actuation.json"


def make_scene(case):
    kind, Lh, Lv, xi_t, xi_d, _, _ = CASES[case]
    if kind == "bending":
        return scenes.bending_block(Lh, Lv, xi_t, zones="column", gel=R.GEL, smp=R.SMP)
    return scenes.curling_block(Lv, xi_d, Lh=Lh, xi_t_mm=xi_t, zones="column", gel=R.GEL,
                                smp=R.SMP)


def one_column(Lh, col, pH_max=8.0, T_hot=360.0, T_cold=295.0, rest=2.0):
    """Column ``col`` through pH 3 .. pH_max at T_hot (the others at ``rest``), cooled to
    T_cold, then every column back at ``rest`` (zones "column": zone = column)."""
    def per(p):
        v = [rest] * Lh
        v[col] = p
        return tuple(v)
    steps = [Step(pH=per(float(p)), T_K=T_hot) for p in range(3, int(pH_max) + 1)]
    steps.append(Step(pH=per(pH_max), T_K=T_cold))
    steps.append(Step(pH=(rest,) * Lh, T_K=T_cold))
    return Protocol(tuple(steps))


def protocol(case):
    _, Lh, _, _, _, col, _ = CASES[case]
    return one_column(Lh, col)


def _state(run, which):
    return R._pick(run, "table1" if which == "actuated" else "unload")


def fem(case, mesh, time_split=4, log=None):
    h, counts = R.mesh_spec(mesh if "/" in mesh else float(mesh))
    r = R.fem_run(make_scene(case), protocol(case), h, time_split, record=log, counts=counts)
    if not r["converged"]:
        raise RuntimeError(f"{case} FEM {mesh} ({time_split} sub-ramps): {r['message']}")
    r["mesh"] = mesh
    return r


def rom(case, n_sub=ROM_SUBSTEPS, end_zones=True):
    """The ROM as the accuracy tests run it; ``end_zones=False``: the rod alone, what the
    envs read (``RomModel`` has no end zones)."""
    return R.rom_run(make_scene(case), protocol(case), "compliant", n_sub=n_sub,
                     end_zones=end_zones)


def reference_entry(case, runs):
    """The reference of one case from its FEM runs {key: run}: the fine mesh's angle and
    tip, the coarse mesh's and their change, the time correction and the corrected
    values, per state."""
    coarse, fine = CASES[case][6]
    rf, rc = runs[f"{case}@{fine}"], runs[f"{case}@{coarse}"]
    sc = make_scene(case)
    e = dict(spec=dict(zip(("kind", "Lh", "Lv", "xi_t", "xi_d", "column"), CASES[case][:6])),
             protocol=[dict(pH=list(st.pH), T_K=st.T_K, duration_s=st.duration_s)
                       for st in protocol(case).steps],
             mesh=fine,
             coarse_mesh=coarse, n_dofs=rf["n_dofs"], wall_time_s=rf["wall_time_s"])
    tm = coarse if case in TIME_ON_COARSE else fine
    tr = [runs.get(f"{case}@{tm}"), *(runs.get(f"{case}@{tm}#{k}") for k in TIME_SPLITS)]
    e["time_mesh"] = tm
    for which in STATES:
        a, t = _state(rf, which)
        ac, tc = _state(rc, which)
        d = np.linalg.norm(t - R.tip_origin(sc))
        s = dict(angle_deg=a, tip_mm=t.tolist(), coarse_angle_deg=ac, coarse_tip_mm=tc.tolist(),
                 angle_change_rel=abs(a - ac) / abs(a),
                 tip_change_rel=float(np.linalg.norm(t - tc) / d))
        if all(tr):
            # Richardson's limit of 4 / 8 / 16 sub-ramps, as a correction to this mesh
            aa = [_state(r, which)[0] for r in tr]
            tt = [_state(r, which)[1] for r in tr]
            a_lim, order = R.richardson(*aa)
            s["time"] = dict(mesh=tm, splits=[4, *TIME_SPLITS], angles_deg=aa,
                             order_observed=order, angle_correction_deg=a_lim - aa[0])
            s["angle_deg_converged"] = a + (a_lim - aa[0])
            s["tip_mm_converged"] = (t + (R.richardson(*tt)[0] - tt[0])).tolist()
        e[which] = s
    return e


def compare(case, entry, rom_run, rod_run):
    """Signed angle and tip errors of the ROM (end zones) and of its rod alone against
    the reference (time-corrected where it has the time study)."""
    sc = make_scene(case)
    out = {}
    for which in STATES:
        s = entry[which]
        a_f = s.get("angle_deg_converged", s["angle_deg"])
        t_f = np.asarray(s.get("tip_mm_converged", s["tip_mm"]))
        d = np.linalg.norm(t_f - R.tip_origin(sc))
        row = dict(angle_fem=a_f, fem_mesh_change=s["angle_change_rel"],
                   fem_time_correction_rel=(a_f - s["angle_deg"]) / abs(a_f))
        for name, run in (("rom", rom_run), ("rod", rod_run)):
            a_r, t_r = _state(run, which)
            row.update({f"angle_{name}": a_r, f"angle_err_{name}": (a_r - a_f) / abs(a_f),
                        f"tip_err_{name}": float(np.linalg.norm(t_r - t_f) / d)})
        out[which] = row
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", default=list(CASES))
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--write-reference", action="store_true")
    ap.add_argument("--no-time-study", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    old = json.loads(Path(args.out).read_text()) if Path(args.out).exists() else {}
    runs = dict(old.get("fem_runs", {}))
    for case in args.cases:
        coarse, fine = CASES[case][6]
        todo = [(f"{case}@{coarse}", coarse, 4), (f"{case}@{fine}", fine, 4)]
        if not args.no_time_study:
            tm = coarse if case in TIME_ON_COARSE else fine
            todo += [(f"{case}@{tm}#{k}", tm, k) for k in TIME_SPLITS]
        for key, mesh, split in todo:
            if key not in runs:
                print(f"FEM {key}", flush=True)
                runs[key] = fem(case, mesh, split, log=sys.stdout)
    rows, ref = dict(old.get("rows", {})), {}      # other cases' rows are kept
    for case in args.cases:
        ref[case] = reference_entry(case, runs)
        rr, rd = rom(case), rom(case, end_zones=False)
        rows[case] = dict(compare(case, ref[case], rr, rd), rom_wall_time_s=rr["wall_time_s"])
        for which in STATES:
            c = rows[case][which]
            print(f"{case:11s} {which:8s} FEM {c['angle_fem']:8.4f} ROM {c['angle_rom']:8.4f} "
                  f"angle {100 * c['angle_err_rom']:+5.1f} % tip {100 * c['tip_err_rom']:4.1f} % "
                  f"| rod {100 * c['angle_err_rod']:+5.1f} % tip {100 * c['tip_err_rod']:4.1f} % "
                  f"| FEM mesh change {100 * c['fem_mesh_change']:.1f} %, time correction "
                  f"{100 * c['fem_time_correction_rel']:+.2f} %")
    cmd = "python -m experiments.column_actuation " + " ".join(argv if argv is not None
                                                               else sys.argv[1:])
    Path(args.out).write_text(json.dumps(dict(command=cmd, rows=rows, fem_runs=runs,
                                              wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {args.out}")
    if args.write_reference:
        for case in CASES:          # every case with its runs, not only this call's
            if case not in ref and all(f"{case}@{m}" in runs for m in CASES[case][6]):
                ref[case] = reference_entry(case, runs)
        doc = dict(description="FEM reference for tests/solver/rom/test_accuracy.py: one "
                               "column actuated (experiments/column_actuation.py, "
                               "one_column); 'actuated' = after step 7 (pH 8 in the "
                               "column, cooled to 295 K), 'unload' = after step 8",
                   command="python -m experiments.column_actuation --write-reference",
                   date=datetime.date.today().isoformat(), gel="fig3a_validation(0.10)",
                   smp=R.SMP, cases=ref)
        REF_PATH.write_text(json.dumps(doc, indent=1))
        print(f"wrote {REF_PATH}")


if __name__ == "__main__":
    main()
