"""Error against run time of every fidelity on bending and curling blocks (ROM vs FEM).

Run:  python -m experiments.error_vs_runtime [--quick] --out FILE.json [--cases K ...]
For each scene (``case_scenes``) and fidelity (ROM with 1, 2, 4 elements per unit;
full FEM at 3+ mesh sizes) the bending angle and tip position under the paper's Table
1 (or the case's own protocol), the relative error against the finest full-model run
of that scene (the reference, whose own discretisation error is estimated from the two
finest meshes), and the wall time. Writes the JSON (per case: scene, model,
resolution, error_rel, tip_error_rel, wall_time_s, ...), a Pareto plot next to it, and
prints a table per scene. ``--cases`` (indices into ``case_scenes``) runs only those and
keeps the other cases of an existing ``--out`` file.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from experiments.rom_vs_fem import mesh_spec
from solver import scenes, simulate
from solver.scenes import Protocol
from solver.materials import fig3a_validation


def case_scenes(quick: bool):
    """(name, scene, FEM mesh sizes) of blocks that bend measurably (the paper's
    validation gel with the liu SMP).

    quick: the 2 x 2 bending block. Full: a 2 x 4 bending block on 5 / 4 / 3.5 / 3 /
    2.5 mm and 2.5 mm with 2 gel elements radially (uniform finer meshes of blocks of two
    or more columns do not converge: the St Venant-Kirchhoff wall collapses at the shared
    wall's top; ``experiments/rom_vs_fem.py``, CASES) and a curling column (Lv 4, xi_d 1 mm)
    on 4 / 3 / 2 / 1.5 mm, 1.5 mm with 3 gel elements radially and 1 mm, the last of each
    the reference (as ``rom_vs_fem``'s); mesh entries as ``rom_vs_fem.mesh_spec``. And
    Bend-v0's block (2 x 20, xi_t 0.5) with one column actuated and locked, the envs'
    load case (``column_actuation.one_column`` without its unloading step) on 5 / 4 / 3
    mm and 3 mm with 2 gel elements radially. The fourth entry: the protocol (None:
    Table 1)."""
    gel = fig3a_validation(0.10)
    if quick:
        return [("bending_block(2, 2, 1.0)", scenes.bending_block(2, 2, 1.0, gel=gel, smp="liu"),
                 (5.0, 4.0, 3.0, "3/gr3"), None)]
    from experiments.column_actuation import one_column
    locked = Protocol(one_column(2, 0).steps[:-1])
    return [("bending_block(2, 4, 1.0)", scenes.bending_block(2, 4, 1.0, gel=gel, smp="liu"),
             (5.0, 4.0, 3.5, 3.0, 2.5, "2.5/gr2"), None),
            ("curling_block(4, 1.0, Lh=1)",
             scenes.curling_block(4, 1.0, Lh=1, xi_t_mm=0.0, gel=gel, smp="liu"),
             (4.0, 3.0, 2.0, 1.5, "1.5/gr3", 1.0), None),
            ("bending_block(2, 20, 0.5), one column",
             scenes.bending_block(2, 20, 0.5, zones="column", gel=gel, smp="liu"),
             (5.0, 4.0, 3.0, "3/gr2"), locked)]


#: ROM options: the compliant law with its end zones (the tip measured as the FEM
#: measures it: top-face centroid and plane) and the steps read as ramps (the FEM's
#: reading of a protocol step)
ROM_OPTS = dict(end_zones=True, ramp=True, time_substeps=24)
#: FEM increments per protocol step: one implicit step per 1 h ramp leaves ~4 % in the tip
#: displacement (the rubbery SMP relaxes in 15 s and lags the ramp; rom_vs_fem --time-study);
#: 4 still leave 0.4-0.5 % of the angle after Table 1 (rom_vs_fem's TIME_SPLITS), common
#: to every FEM row here, so the ladder measures the mesh; the ROM's errors against the
#: time-converged reference are test_accuracy's (rom_vs_fem prints them)
FEM_SUBSTEPS = 4


def _clear_rom_setup_caches():
    """Forget the per-geometry set-up the ROM caches in-process (the cells' plane-strain
    row solves, the gel tables), so that each resolution's first run pays its own."""
    from solver.rom import gel_tables, wall_modes
    for f in (wall_modes._row_cached, wall_modes._row_nl_cached, gel_tables.gel_tables,
              gel_tables.pi_tables):
        f.cache_clear()


def run_case(name, scene, sizes, protocol=None):
    """ROM rows: ``wall_time_s`` is a first run with warm JIT but the scene's set-up
    (cell constants: nonlinear row solves, ~2-5 s for frustum cores) included, like the
    FEM's mesh and assembly set-up; ``run_s`` the same run repeated (set-up cached)."""
    rows = []
    simulate(scene, protocol, model="rom", elements_per_unit=1, **ROM_OPTS)  # JIT warm-up
    for epu in (1, 2, 4):
        _clear_rom_setup_caches()
        t = time.perf_counter()
        r = simulate(scene, protocol, model="rom", elements_per_unit=epu, **ROM_OPTS)
        first = time.perf_counter() - t
        t = time.perf_counter()
        simulate(scene, protocol, model="rom", elements_per_unit=epu, **ROM_OPTS)
        rows.append(dict(scene=name, model="rom", resolution=f"{epu} el/unit", res_value=epu,
                         angle_deg=r.bending_angle_deg, tip_mm=r.tip_position_mm.tolist(),
                         wall_time_s=first, run_s=time.perf_counter() - t,
                         converged=r.converged))
    for m in sizes:
        h, counts = mesh_spec(m)
        label = f"{h:g} mm" + "".join(f", {v} gel radial" for v in counts.values())
        t = time.perf_counter()
        r = simulate(scene, protocol, model="fem", mesh_size_mm=h, substeps=FEM_SUBSTEPS,
                     **counts)
        rows.append(dict(scene=name, model="fem", resolution=label, res_value=h,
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
    return rows, ref, ref_err


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="experiments/results/error_vs_runtime.json")
    ap.add_argument("--cases", nargs="*", type=int, default=None)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows, refs = [], {}
    cases = case_scenes(args.quick)
    out = Path(args.out)
    if args.cases is not None:
        keep = {cases[i][0] for i in range(len(cases)) if i not in args.cases}
        if out.exists():               # the other cases' rows of the existing file
            old = json.loads(out.read_text())
            rows = [r for r in old["cases"] if r["scene"] in keep]
            refs = {k: v for k, v in old["references"].items() if k in keep}
        cases = [cases[i] for i in args.cases]
    for name, scene, sizes, proto in cases:
        rr, ref, ref_err = run_case(name, scene, sizes, proto)
        rows += rr
        refs[name] = dict(resolution=ref["resolution"], angle_deg=ref["angle_deg"],
                          change_from_next_coarser_rel=ref_err)
        print(f"case: {name}, validation gel Nv 0.10, liu SMP, "
              f"{'Table 1' if proto is None else 'one column actuated and locked'}; "
              f"reference = FEM "
              f"{ref['resolution']} (angle {ref['angle_deg']:.4f} deg; its change from the "
              f"next coarser mesh: {100 * ref_err:.1f} %)")
        print(f"{'model':5s} {'resolution':>20s} {'angle (deg)':>12s} {'error_rel':>10s} "
              f"{'tip err/L':>10s} {'wall (s)':>9s} {'repeat (s)':>10s}")
        for r in rr:
            rep = f"{r['run_s']:10.3f}" if "run_s" in r else ""
            print(f"{r['model']:5s} {r['resolution']:>20s} {r['angle_deg']:12.4f} "
                  f"{r['error_rel']:10.4f} {r['tip_error_rel']:10.5f} {r['wall_time_s']:9.3f} "
                  f"{rep}")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"quick": args.quick, "references": refs, "cases": rows},
                              indent=1))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for k, name in enumerate(refs):
            for model, mk in (("rom", "o-"), ("fem", "s-")):
                rr = [r for r in rows if r["scene"] == name and r["model"] == model
                      and r["resolution"] != refs[name]["resolution"]]
                ax.loglog([r["wall_time_s"] for r in rr],
                          [max(r["error_rel"], 1e-6) for r in rr], mk, color=f"C{k}",
                          label=f"{model}, {name}")
                for r in rr:
                    ax.annotate(r["resolution"], (r["wall_time_s"], max(r["error_rel"], 1e-6)),
                                fontsize=7)
                if model == "rom":      # the same runs repeated, set-up cached
                    ax.loglog([r["run_s"] for r in rr], [max(r["error_rel"], 1e-6) for r in rr],
                              "o:", mfc="none", color=f"C{k}", label=f"rom repeated, {name}")
        ax.set(xlabel="wall time (s)", ylabel="relative error of the bending angle",
               title="error vs run time (ref: finest FEM)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out.with_suffix(".png"), dpi=110)
    except ImportError:
        pass
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
