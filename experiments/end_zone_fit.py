"""Fit of the end zones' two constants (BETA_TOP, BETA_BASE) to the FEM's single columns.

Run:  python -m experiments.end_zone_fit [--smp-law svk|neo_hookean] [--out FILE.json]

``solver.rom.end_zones`` has two constants, fitted to the tip z of the single columns
bending_block(1, Lv), Lv = 2, 4, 8 (16 mm cores, validation gel + liu SMP), after
Table 1 and after unloading, against the FEM's finest runs in ``rom_vs_fem``'s cache of
the law (run ``python -m experiments.rom_vs_fem [--smp-law ...]`` first), corrected for
their time steps where the cache has the time study (``rom_vs_fem.time_correction``;
svk). One ROM run per column (24 sub-steps, the accuracy tests' reading) drives one
``EndZones`` per constant pair (they are post-processing; ``simulate_rom``'s
``on_substep``), so the whole grid costs three runs. Prints each pair's six tip errors
(% of the FEM's tip displacement) and the best pair by the largest. Measured: svk
(6, 0.2) puts all six within 1.7 % of the time-corrected tips (the module's constants;
1.1 % against the uncorrected ones, session 11; next best (6, 0.1), 1.9 %); neo_hookean
has no pair within 3 % (best (4, 0) with 8.5 %: the 1 x 2 column's tips stay >= 4.5 %
off whatever the pair). ~10 s.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
import warnings
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes
from solver.rom import simulate_rom
from solver.rom.end_zones import EndZones

COLUMNS = ("B1x2", "B1x4", "B1x8")
BETA_TOP = (2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)
BETA_BASE = (0.0, 0.1, 0.2, 0.3, 0.4)
N_SUB = 24
STATES = {6: "table1", 7: "unload"}


def end_zone_tips(sc, factories):
    """{key: [(tip position, tip tangent, angle) after each protocol step]}: one
    ``simulate_rom`` run (24 sub-steps, ``lock_and_unload``) driving one end-zone object
    ``factories[key](model)`` per key (they are post-processing: ``on_substep``)."""
    ezs, out = {}, {key: [] for key in factories}

    def on_substep(m, dt):
        if not ezs:
            with warnings.catch_warnings():      # the NH law's "fitted for svk" warning
                warnings.simplefilter("ignore", UserWarning)
                ezs.update({key: f(m) for key, f in factories.items()})
        for ez in ezs.values():
            ez.update(dt, m.temperatures_K()[0])

    def on_step(k, m, _):
        for key, ez in ezs.items():
            out[key].append(ez.tip())
    r = simulate_rom(sc, scenes.lock_and_unload(), ramp=True, time_substeps=N_SUB,
                     section_law="compliant", on_substep=on_substep, on_step=on_step)
    if not r.converged:
        raise RuntimeError(f"ROM did not converge: {r.message}")
    return out


def tips(case, pairs):
    """Per constant pair: the ROM's corrected tip after each protocol step."""
    sc = dataclasses.replace(R.make_scene(case), smp=R.SMP)
    out = end_zone_tips(sc, {p: (lambda m, p=p: EndZones(m, *p)) for p in pairs})
    return sc, {p: [np.asarray(t[0]) for t in v] for p, v in out.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smp-law", default="svk", choices=R.STRAIN_LAWS)
    ap.add_argument("--out", default=None,
                    help="default experiments/results/end_zone_fit[_<smp law>].json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    R.set_smp_law(args.smp_law)
    cache = R.load_cache(R.results_path("rom_vs_fem_fem_cache"))
    pairs = [(bt, bb) for bt in BETA_TOP for bb in BETA_BASE]
    errs = {p: [] for p in pairs}
    for case in COLUMNS:
        fine = R.case_meshes(case, None)[-1]
        fem = cache.get(R.fem_key(case, fine))
        if not (fem and fem.get("converged")):
            raise SystemExit(f"no converged FEM run {R.fem_key(case, fine)} in the cache: run "
                             f"python -m experiments.rom_vs_fem --smp-law {args.smp_law}")
        tm = R.time_meshes(case)[0]
        tcs = {w: R.time_correction(cache, case, tm, w) for w in STATES.values()}
        if any(tc is None for tc in tcs.values()):
            print(f"{case}: no time study of {R.fem_key(case, tm)} in the cache (python -m "
                  f"experiments.rom_vs_fem --smp-law {args.smp_law}): its 4-sub-ramp tips, "
                  "not time-corrected")
            tcs = {w: dict(tip_correction_mm=[0.0, 0.0, 0.0]) for w in STATES.values()}
        sc, out = tips(case, pairs)
        X = np.array([0.0, 0.0, sc.length_mm])
        for p in pairs:
            for i, w in STATES.items():
                # the FEM's tip corrected for its time steps (test_accuracy's reference)
                tf = (np.asarray(fem["steps"][i]["tip_mm"])
                      + np.asarray(tcs[w]["tip_correction_mm"]))
                errs[p].append(float(np.linalg.norm(out[p][i] - tf) / np.linalg.norm(tf - X)))
    labels = [f"{c} {w}" for c in COLUMNS for w in STATES.values()]
    print("tip errors, % of the FEM's tip displacement: " + ", ".join(labels))
    for p in pairs:
        print(f"  BETA_TOP {p[0]:4g} BETA_BASE {p[1]:3g}: " +
              " ".join(f"{100 * e:5.1f}" for e in errs[p]) + f"  max {100 * max(errs[p]):5.1f}")
    best = min(pairs, key=lambda p: max(errs[p]))
    print(f"best ({args.smp_law}): BETA_TOP {best[0]:g}, BETA_BASE {best[1]:g}, largest error "
          f"{100 * max(errs[best]):.1f} %")
    out = Path(args.out or R.results_path("end_zone_fit"))
    out.write_text(json.dumps(dict(
        command=f"python -m experiments.end_zone_fit --smp-law {args.smp_law}",
        columns=COLUMNS, states=list(STATES.values()), n_sub=N_SUB,
        errors={f"{p[0]:g},{p[1]:g}": e for p, e in errs.items()},
        best=dict(beta_top=best[0], beta_base=best[1], max_error=max(errs[best])),
        wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
