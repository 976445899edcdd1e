"""Shear-locking study of the FEM core's hex elements (numbers quoted in solver/fem/_hex8.py).

    python -m experiments.fem_locking_study

Linear elastic (E = 1000 MPa, small load, so the total-Lagrangian solve is linear
to ~1e-5). Two bending problems on the same meshes for every element:

1. Cantilever L = 20 mm, 1 x 1 mm section, clamped face, tip shear load on the end
   face nodes; ratio = tip deflection / Timoshenko beam (PL^3/3EI + PL/kGA).
2. Pinched thin ring (quarter model with symmetry planes), mean radius R, wall t,
   height 2 mm, nu = 0, load on the theta = 0 face; ratio = radial displacement of
   the theta = 90 deg face / scikit-fem ElementHex2 (27-node) on the same mesh;
   the last column compares that Hex2 reference with the thin-ring formula
   (1/pi - 1/4) P R^3 / EI.

Columns: our hex8 (2x2x2 Gauss), our hex8i (incompatible modes), scikit-fem
ElementHex1 (same space as hex8) and ElementHex2 on the same mesh.

3. Stability of the gel element: one unit (gel d = 17 mm tied in a 20 mm ring,
   10 mm high, solver.fem.mesh.build_unit_mesh at 2 mm), SVK ring on a frictionless
   base (wall bottom u_z = 0), gel free on top and bottom, pH 2 -> 4 -> 5 -> 6 -> 8,
   with the gel meshed in hex8 (the default) or hex8i: Newton iterations, cuts,
   negative pivots of the final tangent and the gel's mean axial strain
   (mean u_z of the gel top minus gel bottom face nodes over 10 mm).

Writes experiments/results/fem_locking_study.json.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np

from solver.fem._box import box_mesh, ring_mesh
from solver.fem._verify import skfem_linear_elastic, timoshenko_cantilever_tip
from solver.fem.materials import SVKAdapter
from solver.fem.solver import FEMSolver

TOL = 1e-9
E = 1000.0


def _ours(X, H, nu, dirichlet, F, element):
    sol = FEMSolver(X, H, np.zeros(len(H), int), {0: SVKAdapter(E, nu)}, element=element)
    for k, (nodes, comps) in enumerate(dirichlet):
        sol.add_dirichlet(f"d{k}", nodes, comps)
    st = sol.solve_step(loads=F)
    assert st.converged, st.message
    return sol.U


def cantilever(nx, ny, nz, nu, L=20.0, P=1e-3):
    X, H = box_mesh(nx, ny, nz, L, 1.0, 1.0)
    tip = np.flatnonzero(X[:, 0] > L - TOL)
    F = np.zeros_like(X)
    F[tip, 2] = -P / len(tip)
    ref = timoshenko_cantilever_tip(P, L, 1.0, 1.0, E, nu)
    d = [(np.flatnonzero(X[:, 0] < TOL), (0, 1, 2))]
    cons = [(lambda x: x[0] < TOL, (0, 1, 2))]
    row = [-_ours(X, H, nu, d, F, el)[tip, 2].mean() / ref for el in ("hex8", "hex8i")]
    row += [-skfem_linear_elastic(X, H, E, nu, cons, F, order=o)[tip, 2].mean() / ref
            for o in (1, 2)]
    return row


def ring(nr, nth, nz, t=1.0, Rm=9.5, Hh=2.0, P=1e-3):
    X, H = ring_mesh(Rm - t / 2, Rm + t / 2, Hh, nr, nth, nz, (0.0, math.pi / 2))
    f0 = np.flatnonzero(np.abs(X[:, 1]) < TOL)
    f90 = np.flatnonzero(np.abs(X[:, 0]) < TOL)
    F = np.zeros_like(X)
    F[f0, 0] = -(P / 2) / len(f0)
    d = [(f0, (1,)), (f90, (0,)), (np.flatnonzero(X[:, 2] < TOL), (2,))]
    cons = [(lambda x: np.abs(x[1]) < TOL, (1,)), (lambda x: np.abs(x[0]) < TOL, (0,)),
            (lambda x: x[2] < TOL, (2,))]
    vals = [_ours(X, H, 0.0, d, F, el)[f90, 1].mean() for el in ("hex8", "hex8i")]
    vals += [skfem_linear_elastic(X, H, E, 0.0, cons, F, order=o)[f90, 1].mean()
             for o in (1, 2)]
    ref = vals[3]
    thin = (1 / math.pi - 0.25) * P * Rm ** 3 / (E * Hh * t ** 3 / 12)
    return [v / ref for v in vals] + [ref / thin]


def confined_gel_unit(gel_element, E_ring, mesh_size_mm=2.0):
    from solver.fem.materials import GelAdapter
    from solver.fem.mesh import build_unit_mesh
    m = build_unit_mesh(17.0, mesh_size_mm=mesh_size_mm)
    X = m.nodes
    sol = FEMSolver.from_mesh(m, {0: GelAdapter(ref_pH=2.0), 1: SVKAdapter(E_ring, 0.35)},
                              element={0: gel_element, 1: "hex8i"})
    wall_nodes = np.unique(m.hexes[m.region == 1])
    bot = m.bottom
    c = bot[np.argmin(np.linalg.norm(X[bot, :2], axis=1))]
    xa = bot[np.argmax(X[bot, 0] * (np.abs(X[bot, 1]) < 1e-6))]
    sol.add_dirichlet("plate", np.intersect1d(bot, wall_nodes), (2,))
    sol.add_dirichlet("A", [c], (0, 1))
    sol.add_dirichlet("B", [xa], (1,))
    its = cuts = 0
    for pH in (4.0, 5.0, 6.0, 8.0):
        st = sol.solve_step(pH=pH)
        its += st.iterations
        cuts += st.n_cuts
        if not st.converged:
            break
    strain = (sol.U[m.gel_surface_top, 2].mean() - sol.U[m.gel_surface_bottom, 2].mean()) / 10.0
    return dict(converged=st.converged, iterations=its, cuts=cuts,
                negative_pivots=st.negative_pivots, gel_axial_strain=float(strain))


def main():
    out = {"cantilever": [], "ring": []}
    print("Cantilever L = 20 mm, 1 x 1 mm; tip deflection / Timoshenko beam")
    print(f"{'mesh':>10} {'cell L/h':>8} {'nu':>5} {'hex8':>7} {'hex8i':>7} "
          f"{'skHex1':>7} {'skHex2':>7}")
    for (nx, ny, nz, nu) in [(5, 1, 1, 0.3), (10, 1, 1, 0.3), (20, 1, 1, 0.3),
                             (40, 2, 2, 0.3), (80, 2, 4, 0.3), (20, 1, 1, 0.49),
                             (40, 2, 2, 0.49)]:
        r = cantilever(nx, ny, nz, nu)
        ar = (20.0 / nx) / (1.0 / nz)
        print(f"{nx:>3}x{ny}x{nz:<4} {ar:>8.1f} {nu:>5.2f} " + " ".join(f"{v:7.3f}" for v in r))
        out["cantilever"].append(dict(mesh=[nx, ny, nz], nu=nu, ratios=r))
    print("\nPinched quarter ring, R = 9.5 mm (wall t), h = 2 mm, nu = 0; / skfem Hex2 same mesh")
    print(f"{'t':>5} {'mesh(rxthxz)':>13} {'cell L/t':>8} {'hex8':>7} {'hex8i':>7} "
          f"{'skHex1':>7} {'skHex2':>7} {'Hex2/thin':>9}")
    for (t, nr, nth, nz) in [(1.0, 1, 12, 1), (1.0, 1, 24, 1), (1.0, 2, 24, 1),
                             (1.0, 2, 48, 2), (0.5, 1, 24, 1), (0.5, 1, 48, 1),
                             (2.0, 2, 24, 2)]:
        r = ring(nr, nth, nz, t=t, Rm=10.0 - t / 2)
        cell = (math.pi / 2 * (10.0 - t / 2) / nth) / (t / nr)
        print(f"{t:>5.1f} {nr:>4}x{nth}x{nz:<5} {cell:>8.2f} " +
              " ".join(f"{v:7.3f}" for v in r[:4]) + f" {r[4]:9.3f}")
        out["ring"].append(dict(t=t, mesh=[nr, nth, nz], ratios=r))
    print("\nGel d = 17 mm in a 20 mm SVK ring (mesh 2 mm), pH 2 -> 8 in 4 steps: gel element")
    print(f"{'E ring':>7} {'gel el':>6} {'conv':>5} {'iters':>5} {'cuts':>4} {'neg.piv':>7} "
          f"{'gel axial strain':>16}")
    out["confined_gel"] = []
    for E_ring in (1.0, 10.0, 100.0):
        for gel_el in ("hex8", "hex8i"):
            r = confined_gel_unit(gel_el, E_ring)
            print(f"{E_ring:>7g} {gel_el:>6} {str(r['converged']):>5} {r['iterations']:>5} "
                  f"{r['cuts']:>4} {r['negative_pivots']!s:>7} {r['gel_axial_strain']:>16.4f}")
            out["confined_gel"].append(dict(E_ring=E_ring, gel_element=gel_el, **r))
    os.makedirs("experiments/results", exist_ok=True)
    with open("experiments/results/fem_locking_study.json", "w") as fh:
        json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
