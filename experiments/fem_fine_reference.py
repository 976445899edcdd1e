"""The fine full-model reference of the paper's 3 x 20 bending block through Table 1.

Run:  python -m experiments.fem_fine_reference [--mesh 1.5] [--out FILE.json]

Scene: ``scenes.bending_block()`` (Lh 3, Lv 20, xi_t 0.5 mm, paper presets: PAA gel,
PLA walls), protocol ``scenes.table1()``, ``simulate(..., model="fem")``. Prints and
writes per step: bending angle, tip, Newton iterations, cuts, seconds (assembly /
factorisation / solve), and the run's wall time and peak resident memory, the figures
issue 3 asks of the reference (fits 24 GiB, finishes within the hour).
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np

from solver import scenes, simulate


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=float, default=1.5, help="mesh size, mm")
    ap.add_argument("--out", default="experiments/results/fem_fine_reference.json")
    args = ap.parse_args(argv)
    sc = scenes.bending_block()
    t0 = time.perf_counter()
    r = simulate(sc, scenes.table1(), model="fem", mesh_size_mm=args.mesh, verbose=True)
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20   # kB -> GiB
    h = r.history
    rows = []
    for k in range(len(h["time_s"])):
        rows.append(dict(step=k + 1, pH=float(np.max(h["pH"][k])), T_K=float(np.max(h["T_K"][k])),
                         angle_deg=float(h["bending_angle_deg"][k]),
                         tip_mm=np.asarray(h["tip_position_mm"][k]).tolist(),
                         perimeter_angle_deg=float(np.degrees(np.arccos(np.clip(
                             h["tip_tangent_perimeter"][k][2], -1, 1)))),
                         iterations=int(h["iterations"][k]), n_cuts=int(h["n_cuts"][k]),
                         wall_time_s=float(h["wall_time_s"][k]),
                         t_assembly_s=float(h["t_assembly_s"][k]),
                         t_factor_s=float(h["t_factor_s"][k]),
                         t_solve_s=float(h["t_solve_s"][k])))
    out = dict(command="python -m experiments.fem_fine_reference " + " ".join(argv or sys.argv[1:]),
               scene="bending_block() (3 x 20, xi_t 0.5, PAA_PAPER, pla)", protocol="table1",
               mesh_size_mm=args.mesh, n_dofs=int(r.extras["n_dofs"]),
               n_elements=int(r.extras["n_elements"]), converged=bool(r.converged),
               message=r.message, wall_time_s=wall, peak_rss_GiB=rss, steps=rows,
               date=time.strftime("%Y-%m-%d"))
    print(f"{'step':>4s} {'pH':>4s} {'T':>5s} {'angle':>9s} {'tip z':>8s} {'its':>4s} "
          f"{'cuts':>4s} {'s':>7s} {'asm':>6s} {'fac':>7s} {'sol':>6s}")
    for s in rows:
        print(f"{s['step']:4d} {s['pH']:4.1f} {s['T_K']:5.0f} {s['angle_deg']:9.5f} "
              f"{s['tip_mm'][2]:8.3f} {s['iterations']:4d} {s['n_cuts']:4d} "
              f"{s['wall_time_s']:7.1f} {s['t_assembly_s']:6.1f} {s['t_factor_s']:7.1f} "
              f"{s['t_solve_s']:6.1f}")
    print(f"{out['n_dofs']} DOFs, converged={r.converged} {r.message}, wall {wall:.0f} s, "
          f"peak RSS {rss:.2f} GiB")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
