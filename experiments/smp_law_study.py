"""The SMP law's finite-strain form: St Venant-Kirchhoff against neo-Hookean.

Run:  python -m experiments.smp_law_study [--quick] [--out experiments/results/smp_law_study.json]

Why. physics.md applies the Prony recursion to Green-Lagrange strain / PK2 stress, i.e.
a St Venant-Kirchhoff (SVK) unit law, "for large rotations with small strains". The
calibrated presets (validation gel + "liu" SMP, rubbery 10 MPa) strain the rubbery wall
by ~12 % axially and squeeze the shared wall of two columns by ~30 % at its free top,
where SVK's nominal stress peaks (at a stretch of 1/sqrt 3 in confined compression) and
falls toward zero: the FEM of a two-column block cannot be refined there (the shared
wall's top elements collapse, J -> 0). ``SMPParams.strain_law = "neo_hookean"`` keeps
the same Prony recursion on the stress of a compressible neo-Hookean unit law (equal to
SVK to first order in the strain, stiffening in compression).

What this measures:
* the point laws in confined compression (nominal stress against stretch);
* the FEM of the 2 x 2 block (``rom_vs_fem`` case B2x2, lock_and_unload) on its 3 mm
  mesh and refinements of it (gel / wall elements radially, around, per layer) and on
  uniform finer meshes, with either law: converged or not, face angle after Table 1 and
  after unloading, and for a failed run the element that collapsed (region, reference
  position, least Gauss-point J of the last invalid trial).
The ROM against the FEM with each law is ``python -m experiments.rom_vs_fem [--smp-law
neo_hookean]``; this script's summary reads their JSON results when present.
~30 min, most of it in the SVK runs that fail (``--quick``: 3 mm, 1 / 2 gel elements and 2
wall elements radially, ~3 min).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes
from solver.fem import solver as fem_solver
from solver.materials.smp import SMPLaw
from solver.materials.smp_params import STRAIN_LAWS, get_smp_preset

CASE = "B2x2"
#: (label, mesh size mm, division counts); the 3 mm defaults: 24 around, 1 gel and 1
#: wall element radially, 4 per layer
VARIANTS = (("3 mm", 3.0, {}), ("3 mm, 2 gel radial", 3.0, {"n_gel_radial": 2}),
            ("3 mm, 3 gel radial", 3.0, {"n_gel_radial": 3}),
            ("3 mm, 2 wall radial", 3.0, {"n_wall_radial": 2}),
            ("3 mm, 32 around", 3.0, {"n_circ": 32}),
            ("3 mm, 6 per layer", 3.0, {"nz_per_layer": 6}),
            ("2.5 mm", 2.5, {}), ("2 mm", 2.0, {}), ("1.5 mm", 1.5, {}))
QUICK = ("3 mm", "3 mm, 2 gel radial", "3 mm, 2 wall radial")


def confined_compression(stretches=(0.9, 0.8, 0.7, 1 / math.sqrt(3), 0.5, 0.4, 0.3)):
    """Nominal stress (MPa, relaxed liu SMP) of F = diag(lam, 1, 1) per law."""
    lam = np.asarray(stretches, dtype=float)
    F = np.zeros((lam.size, 3, 3))
    F[:, 0, 0], F[:, 1, 1], F[:, 2, 2] = lam, 1.0, 1.0
    out = {"stretch": lam.tolist()}
    for law in STRAIN_LAWS:
        L = SMPLaw(get_smp_preset(R.SMP).with_(strain_law=law))
        S = L.pk2(F, *L.initial_state(lam.size), 1e12, 360.0)[0]
        out[law] = (lam * S[:, 0]).tolist()
    return out


def fem_variant(law, h, counts):
    """One FEM run of the case; on failure, where the last invalid trial collapsed."""
    sc = dataclasses.replace(R.make_scene(CASE), smp=get_smp_preset(R.SMP).with_(
        strain_law=law))
    seen = {}
    orig = fem_solver.FEMSolver._evaluate

    def spy(self, U, alpha, ctxs, duc, with_K=True):
        nb = orig(self, U, alpha, ctxs, duc, with_K)
        if nb:
            seen.update(F=self._F.copy(), U=U.copy(), sol=self)
        return nb
    fem_solver.FEMSolver._evaluate = spy
    try:
        r = R.fem_run(sc, scenes.lock_and_unload(), h, 4, counts=counts)
    finally:
        fem_solver.FEMSolver._evaluate = orig
    out = dict(law=law, mesh_size_mm=h, counts=counts, converged=bool(r["converged"]))
    if r["converged"]:
        st = r["steps"]
        out.update(n_dofs=r["n_dofs"], wall_time_s=r["wall_time_s"],
                   angle_table1_deg=st[6]["angle_deg"], angle_unload_deg=st[7]["angle_deg"])
    else:
        out["message"] = r["message"]
        if seen:
            sol = seen["sol"]
            J = np.linalg.det(seen["F"].reshape(-1, 3, 3)).reshape(sol.n_elem, sol.nq)
            e = int(np.argmin(J.min(1)))
            X = sol.nodes[sol.hexes[e]].mean(0)
            out["collapse"] = dict(region="wall" if sol.region[e] == 1 else "gel",
                                   X_mm=np.round(X, 2).tolist(), J_min=float(J[e].min()))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default="experiments/results/smp_law_study.json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    cc = confined_compression()
    print("confined compression, nominal stress (MPa, relaxed liu SMP):")
    print("  stretch " + " ".join(f"{x:7.3f}" for x in cc["stretch"]))
    for law in STRAIN_LAWS:
        print(f"  {law:7s} " + " ".join(f"{x:7.3f}" for x in cc[law]))
    runs = []
    for label, h, counts in VARIANTS:
        if args.quick and label not in QUICK:
            continue
        for law in STRAIN_LAWS:
            r = fem_variant(law, h, counts)
            r["mesh"] = label
            runs.append(r)
            if r["converged"]:
                msg = (f"{r['angle_table1_deg']:.4f} / {r['angle_unload_deg']:.4f} deg "
                       f"({r['n_dofs']} DOFs, {r['wall_time_s']:.0f} s)")
            else:
                c = r.get("collapse", {})
                msg = (f"FAILED; collapse: {c.get('region')} element at {c.get('X_mm')} mm, "
                       f"J {c.get('J_min', float('nan')):.2g}")
            print(f"{CASE} {label:20s} {law:11s} {msg}", flush=True)
    summary = {}
    for law in STRAIN_LAWS:
        p = R.results_path("rom_vs_fem", law)
        if p.exists():
            tab = json.loads(p.read_text())
            summary[law] = {c: {w: dict(fem=e["rom"]["compliant"][w]["angle_fem"],
                                        rom=e["rom"]["compliant"][w]["angle_rom"],
                                        angle_err=e["rom"]["compliant"][w]["angle_err"],
                                        tip_err=e["rom"]["compliant"][w]["tip_err"])
                                for w in ("table1", "unload")} | {"fem_mesh": e.get("fem_mesh")}
                            for c, e in tab["cases"].items()}
    if summary:
        print("\nROM (compliant, end zones) against the FEM, per law: angle FEM / ROM deg "
              "(error %) after Table 1 | after unloading")
        for c in summary.get("svk", summary.get("neo_hookean", {})):
            line = f"  {c:8s}"
            for law in STRAIN_LAWS:
                e = summary.get(law, {}).get(c)
                if e is None:
                    continue
                for w in ("table1", "unload"):
                    d = e[w]
                    err = "" if d["angle_err"] is None else f" ({100 * d['angle_err']:.1f} %)"
                    line += f" | {law[:3]} {d['fem']:.4f} / {d['rom']:.4f}{err}"
            print(line)
    Path(args.out).write_text(json.dumps(dict(
        command="python -m experiments.smp_law_study" + (" --quick" if args.quick else ""),
        case=CASE, confined_compression=cc, fem_runs=runs, rom_vs_fem=summary,
        wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {args.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
