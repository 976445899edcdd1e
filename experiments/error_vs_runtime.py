"""Error against run time of every fidelity on one bending case (ROM vs full FEM).

Run:  python -m experiments.error_vs_runtime [--quick] --out FILE.json
For each fidelity (ROM with 1, 2, 4 elements per unit; full FEM at 3+ mesh sizes) the
bending angle and tip position under the paper's Table 1, the relative error against
the finest full-model run (the reference, whose own discretisation error is estimated
from the two finest meshes), and the wall time. Writes the JSON (per case: model,
resolution, error_rel, wall_time_s, ...), a Pareto plot next to it, and prints a table.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from solver import scenes, simulate
from solver.materials import fig3a_validation


def case_scene(quick: bool):
    """A block that bends measurably (the paper's validation gel with the liu SMP).

    quick: the 2 x 2 bending block (xi_t 1 mm). Full: a curling column (Lv 4, xi_d 1 mm),
    because blocks of two or more columns do not converge on meshes of 2.5 mm and finer
    (the gel's free top folds over the shared wall; ``experiments/rom_vs_fem.py``),
    while the column does down to 1.5 mm."""
    gel = fig3a_validation(0.10)
    if quick:
        return scenes.bending_block(2, 2, 1.0, gel=gel, smp="liu")
    return scenes.curling_block(4, 1.0, Lh=1, xi_t_mm=0.0, gel=gel, smp="liu")


#: ROM options: the compliant law with its end zones (the tip measured as the FEM
#: measures it: top-face centroid and plane) and the steps read as ramps (the FEM's
#: reading of a protocol step)
ROM_OPTS = dict(end_zones=True, ramp=True, time_substeps=24)
#: FEM increments per protocol step: one implicit step per 1 h ramp leaves ~4 % in the tip
#: displacement (the rubbery SMP relaxes in 15 s and lags the ramp; rom_vs_fem --time-study)
FEM_SUBSTEPS = 4


def run(quick: bool):
    scene = case_scene(quick)
    rows = []
    simulate(scene, model="rom", elements_per_unit=1, **ROM_OPTS)          # JIT warm-up
    for epu in (1, 2, 4):
        t = time.perf_counter()
        r = simulate(scene, model="rom", elements_per_unit=epu, **ROM_OPTS)
        rows.append(dict(model="rom", resolution=f"{epu} el/unit", res_value=epu,
                         angle_deg=r.bending_angle_deg, tip_mm=r.tip_position_mm.tolist(),
                         wall_time_s=time.perf_counter() - t, converged=r.converged))
    sizes = (5.0, 4.0, 3.0) if quick else (4.0, 3.0, 2.0, 1.5)
    for h in sizes:
        t = time.perf_counter()
        r = simulate(scene, model="fem", mesh_size_mm=h, substeps=FEM_SUBSTEPS)
        rows.append(dict(model="fem", resolution=f"{h:g} mm", res_value=h,
                         angle_deg=r.bending_angle_deg, tip_mm=r.tip_position_mm.tolist(),
                         wall_time_s=time.perf_counter() - t, converged=r.converged,
                         n_dofs=r.extras["n_dofs"]))
    fem = [r for r in rows if r["model"] == "fem"]
    ref = fem[-1]
    ref_err = abs(fem[-1]["angle_deg"] - fem[-2]["angle_deg"]) / max(abs(ref["angle_deg"]), 1e-12)
    L = scene.length_mm
    for r in rows:
        r["error_rel"] = abs(r["angle_deg"] - ref["angle_deg"]) / max(abs(ref["angle_deg"]), 1e-12)
        r["tip_error_rel"] = float(np.linalg.norm(np.subtract(r["tip_mm"], ref["tip_mm"])) / L)
    return scene, rows, ref, ref_err


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="experiments/results/error_vs_runtime.json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    scene, rows, ref, ref_err = run(args.quick)
    what = ("bending_block(Lh=2, Lv=2, xi_t=1.0 mm)" if args.quick else
            "curling_block(Lv=4, xi_d=1.0 mm, Lh=1)")
    print(f"case: {what}, validation gel Nv 0.10, "
          f"liu SMP, Table 1; reference = FEM {ref['resolution']} "
          f"(angle {ref['angle_deg']:.4f} deg; its change from the next coarser mesh: "
          f"{100 * ref_err:.1f} %)")
    print(f"{'model':5s} {'resolution':>12s} {'angle (deg)':>12s} {'error_rel':>10s} "
          f"{'tip err/L':>10s} {'wall (s)':>9s}")
    for r in rows:
        print(f"{r['model']:5s} {r['resolution']:>12s} {r['angle_deg']:12.4f} "
              f"{r['error_rel']:10.4f} {r['tip_error_rel']:10.5f} {r['wall_time_s']:9.3f}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"quick": args.quick, "reference": ref["resolution"],
                               "reference_change_rel": ref_err, "cases": rows}, indent=1))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5, 4))
        for model, mk in (("rom", "o-"), ("fem", "s-")):
            rr = [r for r in rows if r["model"] == model and r is not ref]
            ax.loglog([r["wall_time_s"] for r in rr], [max(r["error_rel"], 1e-6) for r in rr],
                      mk, label=model)
            for r in rr:
                ax.annotate(r["resolution"], (r["wall_time_s"], max(r["error_rel"], 1e-6)),
                            fontsize=7)
        ax.set(xlabel="wall time (s)", ylabel="relative error of the bending angle",
               title="error vs run time (ref: finest FEM)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out.with_suffix(".png"), dpi=110)
    except ImportError:
        pass
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
