"""Mesh convergence of the FEM bending angle of a small bending block (Table 1).

    python -m experiments.fem_convergence                        # levels 0-3
    python -m experiments.fem_convergence --levels 0 1 2 3 --out experiments/results/fem_convergence.json
    python -m experiments.fem_convergence --scene paper          # the paper presets
    python -m experiments.fem_convergence --max-ph 7              # Table 1 stopped at pH 7

Measured (experiments/results/fem_convergence*.json): the soft scene through the full
Table 1 converges at levels 0-2 but not at level 3 (133k DOFs): in the pH 7 -> 8 step
Newton cuts down to 1/64 increments near pH 7.9 with "invalid points" (SMP wall
elements inverting: the law is St Venant-Kirchhoff-like, PK2 linear in Green-Lagrange
strain, and loses stability in strong compression near the gel/wall corners).

Scene (default "soft", the one of tests/solver/fem/test_blocks.py): bending_block(Lh=2,
Lv=2, xi_t=3 mm, d0=13 mm) with the Fig. 3a validation gel (Nv = 0.15) in the "liu"
SMP (10 MPa rubbery), through Table 1 (pH 2 -> 8 at 360 K, then 295 K).
"paper": bending_block(2, 2, 0.5) with the default presets (PAA gel, PLA).

Refinement: level k uses n_circ = 8 2^k, n_gel_radial = n_wall_radial = nz_per_layer
= 2^k, so every element edge halves from one level to the next (ratio exactly 2).

Two tip angles (signed, toward +x, deg) per level:
  lsq        simulate()'s bending angle: normal of the reference-area-weighted
             least-squares plane of the deformed top face (gel and wall nodes)
  perimeter  unit vector area of the deformed top face = tilt of its outer boundary
             loop (the SMP frame's top edge), blind to the gel's free-surface bulge
For each consecutive triple (ratio 2): observed order p = log2(|d1/d2|), Richardson
extrapolation a* = a_3 + d2 / (2^p - 1) and its error estimate |a* - a_3| for the
finest of the three; plus Roache's GCI = 1.25 |d2| / (2^p - 1).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time

from solver.materials import fig3a_validation
from solver.scenes import Protocol, Step, bending_block, table1
from solver.simulate import simulate

SCENES = {
    "soft": dict(Lh=2, Lv=2, xi_t_mm=3.0, d0_mm=13.0, gel=fig3a_validation(0.15), smp="liu"),
    "soft01": dict(Lh=2, Lv=2, xi_t_mm=3.0, d0_mm=13.0, gel=fig3a_validation(0.10), smp="liu"),
    "paper": dict(Lh=2, Lv=2, xi_t_mm=0.5),
}


def level_counts(k: int) -> dict:
    return dict(mesh_size_mm=4.0, n_circ=8 * 2 ** k, n_gel_radial=2 ** k,
                n_wall_radial=2 ** k, nz_per_layer=2 ** k)


def signed_deg(t, axis=0) -> float:
    return math.degrees(math.atan2(t[axis], t[2]))


def richardson(a):
    """(p, a_extrapolated, error_estimate, gci) from three values at ratio 2."""
    d1, d2 = a[1] - a[0], a[2] - a[1]
    if d2 == 0.0 or d1 == 0.0:
        return float("nan"), a[2], 0.0, 0.0
    p = math.log(abs(d1 / d2)) / math.log(2.0)
    if not math.isfinite(p) or p <= 0.0:
        return p, float("nan"), float("nan"), float("nan")
    a_inf = a[2] + d2 / (2.0 ** p - 1.0)
    return p, a_inf, abs(a_inf - a[2]), 1.25 * abs(d2) / (2.0 ** p - 1.0)


def protocol(max_pH: float = 8.0) -> Protocol:
    """Table 1, or its steps up to pH max_pH followed by the cooling step at that pH."""
    if max_pH >= 8.0:
        return table1()
    st = [s for s in table1().steps if s.T_K == 360.0 and s.pH <= max_pH]
    return Protocol(tuple(st) + (Step(pH=st[-1].pH, T_K=295.0, duration_s=st[-1].duration_s),))


def run(scene_name: str, levels, verbose=False, max_pH=8.0, max_cuts=10):
    sc = bending_block(**SCENES[scene_name])
    prot = protocol(max_pH)
    rows = []
    for k in levels:
        t = time.perf_counter()
        r = simulate(sc, prot, model="fem", verbose=verbose, max_cuts=max_cuts,
                     **level_counts(k))
        wall = time.perf_counter() - t
        h = r.history
        row = dict(level=k, dofs=int(r.extras["n_dofs"]), elems=int(r.extras["n_elements"]),
                   converged=bool(r.converged), message=r.message,
                   lsq_deg=signed_deg(r.extras["tip_tangent"]),
                   perimeter_deg=signed_deg(r.extras["tip_tangent_perimeter"]),
                   tip_mm=[float(v) for v in r.tip_position_mm],
                   iterations=[int(i) for i in h["iterations"]],
                   n_cuts=[int(i) for i in h["n_cuts"]], wall_s=wall)
        rows.append(row)
        print(f"level {k}: {row['dofs']:7d} DOFs {row['elems']:6d} hexes  lsq {row['lsq_deg']:+.5f} "
              f"perimeter {row['perimeter_deg']:+.5f} deg  its {sum(row['iterations'])} "
              f"cuts {sum(row['n_cuts'])}  {wall:.1f} s"
              + ("" if r.converged else f"  NOT CONVERGED: {r.message}"), flush=True)
    return rows


def analyse(rows):
    out = {}
    ok = [r for r in rows if r["converged"]]
    for key in ("lsq_deg", "perimeter_deg"):
        a = [r[key] for r in ok]
        trip = []
        for i in range(len(a) - 2):
            p, a_inf, err, gci = richardson(a[i:i + 3])
            trip.append(dict(levels=[ok[i + j]["level"] for j in range(3)], p=p,
                             extrapolated_deg=a_inf, error_estimate_deg=err, gci_deg=gci))
        out[key] = dict(values=a, differences=[a[i + 1] - a[i] for i in range(len(a) - 1)],
                        richardson=trip)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", choices=sorted(SCENES), default="soft")
    ap.add_argument("--levels", type=int, nargs="+", default=[0, 1, 2, 3])
    ap.add_argument("--out", default=None)
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--max-ph", type=float, default=8.0,
                    help="stop Table 1 at this pH (then cool at it); 8 = the full Table 1")
    ap.add_argument("--max-cuts", type=int, default=10)
    a = ap.parse_args(argv)
    print(f"scene {a.scene}: {SCENES[a.scene]}; protocol: "
          + ("Table 1" if a.max_ph >= 8 else f"Table 1 up to pH {a.max_ph:g}, then 295 K"))
    rows = run(a.scene, a.levels, a.verbose, a.max_ph, a.max_cuts)
    res = analyse(rows)
    print()
    print(f"{'level':>5} {'DOFs':>8} {'lsq deg':>10} {'perim deg':>10}")
    for r in rows:
        print(f"{r['level']:>5} {r['dofs']:>8} {r['lsq_deg']:>+10.5f} {r['perimeter_deg']:>+10.5f}")
    for key, v in res.items():
        print(f"\n{key}: differences " + ", ".join(f"{d:+.5f}" for d in v["differences"]))
        for t in v["richardson"]:
            print(f"  levels {t['levels']}: observed order p = {t['p']:.3f}, Richardson "
                  f"{t['extrapolated_deg']:+.5f} deg, error estimate of level "
                  f"{t['levels'][-1]} {t['error_estimate_deg']:.5f} deg (GCI {t['gci_deg']:.5f})")
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "w") as f:
            json.dump({"scene": a.scene, "max_pH": a.max_ph, "scene_kwargs": {k: (v if not hasattr(v, "Nv") else
                                                              f"fig3a_validation({v.Nv})")
                                                          for k, v in SCENES[a.scene].items()},
                       "rows": rows, "analysis": res}, f, indent=1)
    return rows, res


if __name__ == "__main__":
    main()
