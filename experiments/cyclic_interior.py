"""Interior of long columns from one cyclic-periodic layer (``solver.fem.cyclic``).

The long-block interior checks of the ROM (``rom_vs_fem.long_block_interior_fem``:
16-layer blocks, the middle layers' rotation rate) cost 16 layers of mesh for the 4-6
layers they measure, and the svk blocks fail on fine meshes at their free top. One
layer with the cyclic constraint (top face = rigid map of the bottom face, free to warp)
is that interior with no ends: the map's rotation angle is the rotation per layer.

    python -m experiments.cyclic_interior [--cases 2x16 C1x16] [--meshes 3 2.5 2 1.5 1]
        [--check] [--out FILE.json]

Each case runs Table 1's actuation (steps 1-6: pH 3 ... 8 at 360 K, 4 ramps per step,
as the long blocks) on the middle layer of a 3-layer block of the same cells (the
curling column's sawtooth interface sections, as in its long mesh). ``--check`` also
prints the long blocks' cached interiors at the same meshes beside it. Results to
``experiments/results/cyclic_interior.json`` (merged per case and mesh: an existing
entry is kept, so meshes can be added run by run).
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from solver import scenes
from solver.scenes import Protocol

from .rom_vs_fem import GEL, SMP, mesh_spec, split_protocol

RESULTS = Path(__file__).resolve().parent / "results"
#: case -> (scene of three layers, rotation axis index, sign: + toward the bending)
CASES = {
    "2x16": dict(kind="bending", Lh=2, xi_t=1.0),
    "C1x16": dict(kind="curling", Lh=1, xi_d=1.0),
}


def case_scene(case, Lv=3):
    c = CASES[case]
    if c["kind"] == "bending":
        return scenes.bending_block(c["Lh"], Lv, c["xi_t"], gel=GEL, smp=SMP)
    return scenes.curling_block(Lv, c["xi_d"], Lh=c["Lh"], xi_t_mm=0.0, gel=GEL, smp=SMP)


def cyclic_interior(case, mesh, time_split=4, verbose=False):
    """Rotation per layer (deg, toward the bending: -y rotation for bending blocks, +x
    for curling columns), axial strain of the section centroid's chord, run size/time."""
    from solver.fem.cyclic import CyclicSolver
    from solver.fem.simulate import scene_materials, scene_mesh
    sc = case_scene(case)
    h, counts = mesh_spec(mesh)
    m = scene_mesh(sc, h, **counts)
    proto = split_protocol(Protocol(scenes.table1().steps[:6]), time_split, sc.ref_pH)
    t0 = time.perf_counter()
    sol = CyclicSolver.from_mesh_layer(m, 1, scene_materials(sc), T0=proto.steps[0].T_K)
    sol.pin_bottom()
    zero = np.zeros((sol.n_nodes, 3))
    for k, st in enumerate(proto.steps):
        s = sol.solve_step(pH=float(st.pH), T=float(st.T_K), dt=st.duration_s, loads=zero,
                           max_cuts=12)
        if verbose:
            print(f"  {case}@{mesh} step {k + 1}/{len(proto.steps)}: {s.message}, "
                  f"{s.iterations} it, {s.wall_time_s:.1f} s, "
                  f"rot {sol.rotation_deg_per_layer().round(5)}", flush=True)
        if not s.converged:
            return dict(converged=False, message=s.message, mesh=str(mesh),
                        failed_step=k + 1)
    rot = sol.rotation_deg_per_layer()
    ax, sign = (1, -1.0) if sc.kind == "bending" else (0, 1.0)
    x = sol.deformed_nodes()
    b = sol.bottom
    c = x[b].mean(0)
    chord = np.linalg.norm(sol.Q @ c + sol.t - c)
    return dict(converged=True, mesh=str(mesh), mesh_size_mm=h, counts=counts,
                rot_deg_per_layer=float(sign * rot[ax]), rotation_vector_deg=rot.tolist(),
                strain=float(chord / sc.h_mm - 1.0), n_dofs=int(sol.ndof),
                pin_reaction_N=float(np.abs(sol.pin_reactions()).max()),
                wall_time_s=time.perf_counter() - t0)


def long_cached(case, mesh):
    """The long block's interior at ``mesh`` from rom_vs_fem's FEM cache (svk), or None."""
    p = RESULTS / "rom_vs_fem_fem_cache.json"
    if not p.exists():
        return None
    c = json.loads(p.read_text())
    keys = ([f"long2x16g@{mesh:g}", f"long2x16@{mesh:g}"] if case == "2x16" else
            [f"longC1x16g@{mesh:g}", f"longC1x16@{mesh:g}"])
    for k in keys:
        if k in c and c[k].get("converged", True):
            return c[k]["rot_deg_per_layer"]
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="*", default=list(CASES))
    ap.add_argument("--meshes", nargs="*", default=["3", "2.5", "2", "1.5"])
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--out", default=str(RESULTS / "cyclic_interior.json"))
    a = ap.parse_args(argv)
    out = Path(a.out)
    res = json.loads(out.read_text()) if out.exists() else {}
    for case in a.cases:
        for ms in a.meshes:
            mesh = float(ms) if "/" not in ms else ms
            key = f"{case}@{ms}"
            if key not in res or not res[key].get("converged"):
                res[key] = cyclic_interior(case, mesh, verbose=a.verbose)
                out.write_text(json.dumps(res, indent=1))
            r = res[key]
            line = f"{key:>12}: "
            if r["converged"]:
                line += (f"{r['rot_deg_per_layer']:.5f} deg/layer, strain {r['strain']:.5f}, "
                         f"{r['n_dofs']} DOFs, {r['wall_time_s']:.0f} s")
            else:
                line += f"FAILED at step {r['failed_step']}: {r['message']}"
            if a.check and not isinstance(mesh, str):
                ref = long_cached(case, mesh)
                if ref is not None:
                    line += f"  | long block {ref:.5f}"
            print(line, flush=True)


if __name__ == "__main__":
    main()
