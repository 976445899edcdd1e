"""Interior of long columns from one cyclic-periodic layer (``solver.fem.cyclic``).

The long-block interior checks of the ROM (``rom_vs_fem.long_block_interior_fem``:
16-layer blocks, the middle layers' rotation rate) cost 16 layers of mesh for the 4-6
layers they measure, and the svk blocks fail on fine meshes at their free top. One
layer with the cyclic constraint (top face = rigid map of the bottom face, free to warp)
is that interior with no ends: the map's rotation angle is the rotation per layer.

    python -m experiments.cyclic_interior [--cases 2x16 C1x16] [--meshes 3 2.5 2 1.5 1]
        [--check] [--unload | --stiffness | --hold] [--smp-law neo_hookean] [--out FILE.json]

(the test reference's runs: the default cases on 3 ... 0.75 mm, ``--unload`` on 2 / 1.5 /
1 mm, ``--smp-law neo_hookean`` on 2.5 ... 1 mm, ``--stiffness --cases 1x16 2x16`` on 3 ...
1 mm, ``--cases 2t05 3t05 C1d1c14 --meshes 1.5 1``, ``--cases E16.5 --meshes 1.5 1
--hold``; about 40 min in all, most of it the 0.75 mm runs)

Each case runs Table 1's actuation (steps 1-6: pH 3 ... 8 at 360 K, 4 ramps per step,
as the long blocks) on the middle layer of a 3-layer block of the same cells (the
curling column's sawtooth interface sections, as in its long mesh). ``--check`` also
prints the long blocks' cached interiors at the same meshes beside it. Results to
``experiments/results/cyclic_interior.json`` (merged per case and mesh: an existing
entry is kept, so meshes can be added run by run). ``--unload`` runs the whole
``scenes.lock_and_unload`` (keys ``case@mesh+unload``), ``--smp-law neo_hookean`` the
other finite-strain form (``cyclic_interior_neo_hookean.json``).

Session 9: the ROM against these interiors (same history, finest mesh) after its core
shifts (``solver.rom.core_shift``) and each fibre's lateral relaxation (``_cell_law``,
"Cores"): 2 x 16 0.34009 (-0.2 %), curling column 0.50100 (-1.6 %), E16.5 0.48373
(-0.8 %), 2t05 / 3t05 +1.5 / +0.8 %, C1d1c14 / C1d05 / C1d15 +1.1 / +0.8 / +0.6 %
(the last two against 1.5 mm); neo-Hookean 2 x 16 -1.0 %, curling -8.2 % (session 10,
the neo-Hookean wall's Poisson force from the exact section, ``_cell_law``: -1.6 / +0.6 %
against 1 mm). The exact 2D
section (``solver.rom.gps_cell``) settles the analysis below: E16.5 relaxed
(``--hold``: 0.48981 / 0.49421 deg/layer at 1.5 / 1 mm, strain 0.12192 / 0.12253, core
shift 0.0081 / 0.0082 mm) is 0.4979 / 0.1220 / 0.0082 there (converged in its mesh);
its core shift is 0.0034 rollers + 0.0031 from the curved fibres' in-plane load + 0.0016
from the gradient, and the gradient relaxes fully (the Dirichlet-cell estimate of ~0.4
below was wrong); the ROM with all three is within 0.5 % of it at nu 0 / 0.2 / 0.35.

Measured (Table 1's actuation, deg/layer; session 8):

* It is the long blocks' interior: at equal mesh the 16-layer runs' middle layers give
  0.33281 / 0.33508 / 0.33779 / 0.33953 (2 x 16, 3 - 1.5 mm) and 0.47177 / 0.48855 /
  0.49564 / 0.49817 (curling column, 2.5 - 1.25 mm), the cyclic layer 0.33283 / 0.33509 /
  0.33781 / 0.33955 and 0.47177 / 0.48855 / 0.49563 / 0.49816, at 7 - 34x less cost
  (2 x 16 at 1.5 mm: 42 s against 1082 s).
* 2 x 16 (svk): 0.34017 / 0.34044 / 0.34080 at 1.25 / 1 / 0.75 mm; the ROM on the same
  history 0.33697 (-1.1 %). Neo-Hookean: 0.47354 / 0.47694 / 0.47897 / 0.48040 at 2.5 /
  2 / 1.5 / 1 mm (~0.4815 extrapolated, order 2.0), ROM 0.47333 (-1.5 %).
* Curling column (svk): 0.50343 / 0.50898 at 1 / 0.75 mm, still rising (its 0.6 mm run
  inverts elements at pH 7.8); ROM 0.47558 (-6.6 %). Neo-Hookean 0.77534 at 1 mm (~0.785),
  ROM 0.68791 (-11.3 %). The slow convergence is spread over every direction (1.5 mm,
  0.49563: twice the wall elements +0.0036, twice around +0.0034, twice along z +0.0021,
  twice the gel's radially +0.0006; the gel on incompatible modes +0.0023); thinner
  sawtooth transition layers (``--meshes 1.5/tr0.25``) turn less (0.49265 / 0.48766 /
  0.48121 with 0.5 / 0.25 / 0.125 mm), so the transition is not what rises.
* Where the ROM's curling error comes from (1.5 mm unless said; ROM on the same history):
  it grows with the core (xi_d 0.5 / 1 / 1.5: -3.8 / -4.0 / -4.8 %; 14 mm cores -0.8 %)
  and is the eccentric core's, not the frustum's (``E16.5``, the curling cell's mean
  section as a cylinder: ROM 0.4604 against 0.4825 / 0.4865 / 0.4878 at 1.5 / 1 / 0.75
  mm, -5.6 %; this cell converges, so the curling column's slow convergence is its
  sawtooth's). In
  that cell the ROM's axial strain (0.11653 against 0.11642) and lever arms (lateral
  stretch 1.1882 against the FEM's 1.1870) are right. With the wall's Poisson ratio at 0
  (both models) the ROM is -2.5 % (0.5105 against 0.5214 / 0.5236), at 0.2 -2.7 %, at
  0.35 -5.4 %. Two effects the ROM leaves out, sized in scratch runs (not in the code):
  the core's material centroid sits 0.011 / 0.008 mm (nu 0 / 0.35) beyond the section's
  affine image, toward the thin wall (the hole opens most there); moving the ROM's gel
  points by that (and the wall's by -A_g / A_w of it) turns +3.7 / +2.5 % more (gel
  alone +1.7 / +1.2 %). And the stretch gradient across a core, held at fixed lateral
  state in the ROM, relaxing against the wall: its upper bound (the gradient at the
  core's condensed tangent) +0.1 / +3.0 %; but the wall restrains the gradient's
  in-plane mode (u = c (x y, (y^2 - x^2) / 2) on the hole) 2.4x as stiffly per unit gel
  weight as the mean mode (Dirichlet plane-strain solves of the cell), so ~0.4 of the
  bound, ~+1.2 %. Both together ~+2.5-3.7 % of the missing 5.4 %: part of the curling
  error is still unexplained. A model of each from the plane-strain cell (the core's
  translation in its hole, the wall's restraint of the gradient's mode) is the route.
* Other sections (ROM on the same history): two / three columns with xi_t = 0.5 0.16338 /
  0.16397 and 0.20689 / 0.20735 at 1.5 / 1 mm (ROM 0.16516, +0.7 %; 0.20766, +0.1 %); a
  curling column of 14 mm cores 0.34210 / 0.34621 (ROM 0.33936, -2.0 %, its FEM still
  rising 1.2 % from 1.5 to 1 mm).
* Locking in the interior (``--unload``, 1 mm; rotation after cooling / after
  unloading over the actuated one): 2 x 16 1.0045 / 0.9966 (ROM 1.0040 / 0.9978),
  curling 1.0062 / 0.9966 (ROM 1.0038 / 0.9965).
* A long hold at pH 8, 360 K (1e6 s, 2 mm) leaves the FEM's 2 x 16 rotation as it is
  (0.33781 -> 0.33761) and turns the curling column 1.1 % more; the ROM's turn 1.2 / 1.4 %
  more (its axial strains follow the FEM's: 0.1227 against 0.1214).
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from solver import scenes
from solver.scenes import Protocol, Step

from . import rom_vs_fem as R
from .rom_vs_fem import GEL, mesh_spec, split_protocol

#: case -> the cells of its layer (``case_scene`` builds the 3-layer block)
CASES = {
    "1x16": dict(kind="bending", Lh=1, xi_t=1.0),
    "2x16": dict(kind="bending", Lh=2, xi_t=1.0),
    "C1x16": dict(kind="curling", Lh=1, xi_d=1.0),
    # variants for the ROM's trends (not long-block cases)
    "2t05": dict(kind="bending", Lh=2, xi_t=0.5),
    "3t05": dict(kind="bending", Lh=3, xi_t=0.5),
    "C1d05": dict(kind="curling", Lh=1, xi_d=0.5),
    "C1d15": dict(kind="curling", Lh=1, xi_d=1.5),
    "C1d1c14": dict(kind="curling", Lh=1, xi_d=1.0, d0=14.0),
    # eccentric cylinder (experiments/eccentric_column): the curling cell's mean section
    "E16.5": dict(kind="eccentric", d=16.5, offset=0.25),
}


#: the variants the tests check the ROM's interior against (other xi_t, Lh, core size)
VARIANTS = ("2t05", "3t05", "C1d1c14")


def case_scene(case, Lv=3):
    c = CASES[case]
    if c["kind"] == "eccentric":
        from .eccentric_column import column
        return column(Lv, c["d"], c["offset"])
    d0 = c.get("d0", 16.0)
    if c["kind"] == "bending":
        return scenes.bending_block(c["Lh"], Lv, c["xi_t"], d0_mm=d0, gel=GEL, smp=R.SMP)
    return scenes.curling_block(Lv, c["xi_d"], Lh=c["Lh"], xi_t_mm=0.0, d0_mm=d0, gel=GEL,
                                smp=R.SMP)


def layer_solver(sc, mesh, T0_K):
    """The pinned ``CyclicSolver`` of the middle layer of the 3-layer block ``sc`` on the
    mesh entry ``mesh`` (``rom_vs_fem.mesh_spec``), the scene's materials, at T0_K."""
    from solver.fem.cyclic import CyclicSolver
    from solver.fem.simulate import scene_materials, scene_mesh
    h, counts = mesh_spec(mesh)
    sol = CyclicSolver.from_mesh_layer(scene_mesh(sc, h, **counts), 1, scene_materials(sc),
                                       T0=T0_K)
    sol.pin_bottom()
    return sol


def cyclic_interior(case, mesh, time_split=4, hold_s=0.0, unload=False, verbose=False,
                    keep=None):
    """Rotation per layer (deg, toward the bending: -y rotation for bending blocks, +x
    for curling columns), axial strain of the section centroid's chord, run size/time.
    ``hold_s`` > 0 adds a hold at pH 8, 360 K of that length (the relaxed state).
    ``unload``: the whole ``scenes.lock_and_unload`` (cooled to 295 K at pH 8, then back
    to pH 2), with the rotation after the actuation, the cooling and the unloading in
    ``after`` (the final state's in the other entries). ``keep``: a dict that receives
    the solver and the layer's scene (for diagnostics)."""
    sc = case_scene(case)
    h, counts = mesh_spec(mesh)
    base = scenes.lock_and_unload().steps if unload else scenes.table1().steps[:6]
    proto = split_protocol(Protocol(base), time_split, sc.ref_pH)
    marks = {6 * time_split: "actuated", 7 * time_split: "locked", 8 * time_split: "unloaded"}
    after = {}
    if hold_s > 0:
        proto = Protocol(proto.steps + (Step(pH=8.0, T_K=360.0, duration_s=hold_s),))
    ax, sign = (1, -1.0) if sc.kind == "bending" else (0, 1.0)      # curling, eccentric
    t0 = time.perf_counter()
    sol = layer_solver(sc, mesh, proto.steps[0].T_K)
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
        if unload and k + 1 in marks:
            after[marks[k + 1]] = float(sign * sol.rotation_deg_per_layer()[ax])
    rot = sol.rotation_deg_per_layer()
    if keep is not None:
        keep.update(solver=sol, scene=sc)
    x = sol.deformed_nodes()
    b = sol.bottom
    c = x[b].mean(0)
    chord = np.linalg.norm(sol.Q @ c + sol.t - c)
    # the section's area-weighted least-squares lateral slopes dx/dX, dy/dY (bottom face)
    from types import SimpleNamespace
    from solver.fem.simulate import _face_quads, plane_weights
    q = _face_quads(SimpleNamespace(nodes=sol.nodes, hexes=sol.hexes, h_mm=sc.h_mm), sc.h_mm)
    nodes, w = plane_weights(sol.nodes, q)
    X = sol.nodes[nodes]
    slopes = [R.lateral_slope(X[:, k], x[nodes, k], w) for k in (0, 1)]
    shifts = core_shifts_fem(sol, sc)
    return dict(converged=True, mesh=str(mesh), mesh_size_mm=h, counts=counts, hold_s=hold_s,
                rot_deg_per_layer=float(sign * rot[ax]), rotation_vector_deg=rot.tolist(),
                strain=float(chord / sc.h_mm - 1.0), lateral_slope=slopes,
                n_dofs=int(sol.ndof),
                pin_reaction_N=float(np.abs(sol.pin_reactions()).max()),
                core_shift=shifts,
                wall_time_s=time.perf_counter() - t0, **({"after": after} if unload else {}))


def core_shifts_fem(sol, sc):
    """Per column of the layer: its core's centroid beyond the affine image of the
    section (mm, x and y; the bottom face's in-plane displacement, area-weighted full
    affine least-squares fit over gel and wall, as ``solver.rom.core_shift``), the
    core's hole strain s (its face area A_h (tau + s)^2, tau the wall's free Poisson
    contraction at the layer's axial strain) and the ROM's rollers shift at that s
    (``core_shift.core_constants`` at the layer's bottom row; the bent layer's shift adds
    the curvature part)."""
    from solver.materials.smp_params import get_smp_preset
    from solver.rom import core_shift
    from solver.rom._wall_law import LAWS, free_tau
    from solver.rom.gps_cell import affine_shifts
    smp = get_smp_preset(sc.smp) if isinstance(sc.smp, str) else sc.smp
    H = sol.hexes
    z0 = sol.nodes[sol.bottom, 2].min()
    on = np.all(np.abs(sol.nodes[H[:, :4], 2] - z0) < 1e-9, axis=1)
    q = H[on][:, :4]
    reg = sol.region[on]
    col = np.array([sc.cells[int(c)].column for c in sol.cell_index[on]])
    X, x = sol.nodes[:, :2], sol.deformed_nodes()[:, :2]
    P, p = X[q], x[q]

    def area(V):
        d1, d2 = V[:, 2] - V[:, 0], V[:, 3] - V[:, 1]
        return np.abs(0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]))
    a, ad = area(P), area(p)
    gels = [(reg == 0) & (col == i) for i in range(sc.Lh)]
    shifts = affine_shifts(P.mean(1), (p - P).mean(1), a, gels)
    chord = np.linalg.norm(sol.Q @ sol.nodes[sol.bottom].mean(0) + sol.t -
                           sol.nodes[sol.bottom].mean(0))
    lam = chord / sc.h_mm
    tau = free_tau(lam, smp.nu, LAWS[smp.strain_law])
    cell_of_col = {sc.cells[i].column: sc.cells[i] for i in range(len(sc.cells))
                   if sc.cells[i].layer == 1}
    row = []
    for i in range(sc.Lh):
        c = cell_of_col[i]
        row.append((c.d_bottom_mm, c.offset_bottom_mm[0], c.offset_bottom_mm[1]))
    cs = core_shift.core_constants(row, sc.D_mm, sc.outer, smp.nu, sc.gel, sc.ref_pH,
                                   smp.E_inf_MPa, smp.strain_law)
    out = []
    for i, g in enumerate(gels):
        s = math.sqrt(ad[g].sum() / a[g].sum()) - tau
        coef = cs[i, :6].reshape(2, 3)
        out.append(dict(shift_mm=shifts[i].tolist(), hole_strain=s,
                        rollers_shift_mm=(coef @ np.array([s, s * s, s ** 3])).tolist()))
    return out


def section_stiffness(case, mesh, T_K, moment_Nmm=10.0):
    """Bending stiffness EI (N mm^2) of the section at pH 2 (unswollen) and ``T_K``: the
    cyclic layer held 1 h at T_K under a moment ramped from 0 to ``moment_Nmm`` about the
    bending axis (the load history of ``rom_vs_fem``'s stiffness cases, Eq. 20's tip
    force read as the moment it puts on a section), EI = M h / (rotation per layer)."""
    sc = case_scene(case)
    h = mesh_spec(mesh)[0]
    ax = 1 if sc.kind == "bending" else 0
    t0 = time.perf_counter()
    sol = layer_solver(sc, mesh, T_K)
    M = np.zeros(3)
    M[ax] = moment_Nmm
    st = sol.solve_step(pH=sc.ref_pH, T=T_K, dt=3600.0, moment_Nmm=M,
                        loads=np.zeros((sol.n_nodes, 3)), max_cuts=12)
    if not st.converged:
        return dict(converged=False, message=st.message, mesh=str(mesh), T_K=T_K)
    th = math.radians(abs(sol.rotation_deg_per_layer()[ax]))
    return dict(converged=True, mesh=str(mesh), mesh_size_mm=h, T_K=T_K,
                moment_Nmm=moment_Nmm, EI_Nmm2=moment_Nmm * sc.h_mm / th,
                n_dofs=int(sol.ndof), wall_time_s=time.perf_counter() - t0)


def richardson(runs):
    """(estimate, observed order) of a + b h^p through the three finest uniform runs, or
    (None, None) when they do not converge monotonically."""
    from scipy.optimize import brentq
    rs = sorted(runs, key=lambda r: -r["mesh_size_mm"])[-3:]
    if len(rs) < 3:
        return None, None
    (h1, f1), (h2, f2), (h3, f3) = ((r["mesh_size_mm"], r["rot_deg_per_layer"]) for r in rs)
    q = (f1 - f2) / (f2 - f3) if f2 != f3 else math.inf
    if not (q > 0 and math.isfinite(q)):
        return None, None

    def g(p):
        return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - q
    try:
        p = brentq(g, 0.2, 8.0)
    except ValueError:
        return None, None
    b = (f2 - f3) / (h2 ** p - h3 ** p)
    return f3 - b * h3 ** p, p


def reference(law="svk"):
    """The interiors for ``tests/data/fem_reference.json``: per case its uniform-mesh runs
    (Table 1's actuation, no hold) and their Richardson estimate; None without results."""
    p = R.results_path("cyclic_interior", law)
    if not p.exists():
        return None
    res = json.loads(p.read_text())
    out = {"command": "python -m experiments.cyclic_interior"
                      + ("" if law == "svk" else f" --smp-law {law}"),
           "history": "Table 1 steps 1-6 (pH 3 ... 8 at 360 K, 1 h each) as 4 ramps per step"}
    def actuation_runs(case):       # uniform meshes, Table 1's actuation only, coarse first
        return sorted((r for k, r in res.items() if k.startswith(case + "@")
                       and "/" not in r["mesh"] and r.get("converged") and not r.get("hold_s")
                       and "after" not in r and "EI_Nmm2" not in r),
                      key=lambda r: -r["mesh_size_mm"])

    for case in ("2x16", "C1x16"):
        runs = actuation_runs(case)
        unl = sorted((r for k, r in res.items() if k.startswith(case + "@")
                      and k.endswith("+unload") and r.get("converged")),
                     key=lambda r: -r["mesh_size_mm"])
        if not runs:
            continue
        est, order = richardson(runs)
        out[case] = {"runs": runs, "estimate": est, "observed_order": order,
                     "unload_runs": unl}
    var = {}
    for case in VARIANTS:
        runs = actuation_runs(case)
        if runs:
            var[case] = {"spec": CASES[case], "runs": runs}
    if var:
        out["variants"] = var
    ei = {}
    for k, r in res.items():
        if "+EI@" in k and r.get("converged"):
            ei.setdefault(k.split("@")[0], []).append(r)
    if ei:
        out["section_stiffness"] = ei
    held = {}
    for k, r in res.items():
        if k.endswith("+hold") and r.get("converged"):
            held.setdefault(k.split("@")[0], []).append(r)
    if held:
        out["relaxed"] = {c: sorted(v, key=lambda r: -r["mesh_size_mm"])
                          for c, v in held.items()}
    return out


def long_cached(case, mesh):
    """The long block's interior at ``mesh`` from rom_vs_fem's FEM cache (svk), or None."""
    p = R.results_path("rom_vs_fem_fem_cache")
    if not p.exists():
        return None
    c = json.loads(p.read_text())
    keys = ([f"long2x16g@{mesh:g}", f"long2x16@{mesh:g}"] if case == "2x16" else
            [f"longC1x16g@{mesh:g}", f"longC1x16@{mesh:g}"])
    for k in keys:
        if k in c and c[k].get("converged", True):
            return c[k]["rot_deg_per_layer"]
    return None


def _save(out, key, entry):
    """Merge one entry into the results file as it is now (another run may have added
    entries since this one read it)."""
    disk = json.loads(out.read_text()) if out.exists() else {}
    disk[key] = entry
    out.write_text(json.dumps(disk, indent=1))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="*", default=["2x16", "C1x16"])
    ap.add_argument("--meshes", nargs="*", default=["3", "2.5", "2", "1.5"])
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--unload", action="store_true",
                    help="the whole lock_and_unload protocol (keys case@mesh+unload)")
    ap.add_argument("--stiffness", action="store_true",
                    help="section bending stiffness at 295 and 360 K instead (keys "
                         "case@mesh+EI@T)")
    ap.add_argument("--hold", action="store_true",
                    help="then a 1e6 s hold at pH 8, 360 K: the relaxed interior (keys "
                         "case@mesh+hold)")
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--smp-law", default="svk", choices=list(R.STRAIN_LAWS))
    ap.add_argument("--out", default=None,
                    help="default experiments/results/cyclic_interior[_<smp law>].json")
    a = ap.parse_args(argv)
    R.set_smp_law(a.smp_law)
    out = Path(a.out) if a.out else R.results_path("cyclic_interior")
    res = json.loads(out.read_text()) if out.exists() else {}
    for case in a.cases:
        for ms in a.meshes:
            mesh = float(ms) if "/" not in ms else ms
            if a.stiffness:
                for T in (295.0, 360.0):
                    key = f"{case}@{ms}+EI@{T:g}"
                    if key not in res or not res[key].get("converged"):
                        res[key] = section_stiffness(case, mesh, T)
                        _save(out, key, res[key])
                    r = res[key]
                    print(f"{key:>18}: EI {r.get('EI_Nmm2', float('nan')):.5g} N mm^2, "
                          f"{r.get('wall_time_s', 0):.0f} s", flush=True)
                g, rr = res[f"{case}@{ms}+EI@295"], res[f"{case}@{ms}+EI@360"]
                if g.get("converged") and rr.get("converged"):
                    print(f"{case}@{ms}: EI glassy / rubbery {g['EI_Nmm2'] / rr['EI_Nmm2']:.3f}")
                continue
            key = f"{case}@{ms}" + ("+unload" if a.unload else "") + ("+hold" if a.hold else "")
            if key not in res or not res[key].get("converged"):
                res[key] = cyclic_interior(case, mesh, unload=a.unload, verbose=a.verbose,
                                           hold_s=1e6 if a.hold else 0.0)
                _save(out, key, res[key])
            r = res[key]
            line = f"{key:>12}: "
            if r["converged"]:
                line += (f"{r['rot_deg_per_layer']:.5f} deg/layer, strain {r['strain']:.5f}, "
                         f"{r['n_dofs']} DOFs, {r['wall_time_s']:.0f} s")
                if "after" in r:
                    line += " (" + ", ".join(f"{w} {v:.5f}" for w, v in r["after"].items()) + ")"
            else:
                line += f"FAILED at step {r['failed_step']}: {r['message']}"
            if a.check and not isinstance(mesh, str):
                ref = long_cached(case, mesh)
                if ref is not None:
                    line += f"  | long block {ref:.5f}"
            print(line, flush=True)
    ref = reference(a.smp_law) if not a.out else None
    for case in (ref or {}):
        if isinstance(ref[case], dict) and ref[case].get("estimate") is not None:
            print(f"{case}: Richardson estimate {ref[case]['estimate']:.5f} deg/layer "
                  f"(observed order {ref[case]['observed_order']:.2f})")


if __name__ == "__main__":
    main()
