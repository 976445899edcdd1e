"""ROM against the full FEM on a family of small bending and curling blocks.

Run:  python -m experiments.rom_vs_fem [--quick] --out FILE.json [--write-reference]
      python -m experiments.rom_vs_fem --fem-only [--cases B2x2 ...] [--meshes 2 1.5]

Family (``CASES``): validation gel (Fig. 3a, Nv 0.10) with the "liu" SMP (rubbery
10 MPa, glassy 1.5 GPa), so the blocks bend measurably: bending blocks (Lh, Lv, xi_t)
and curling blocks (Lv, xi_d[, Lh, xi_t]). For each case, after the paper's Table 1
(actuation pH 2 -> 8 at 360 K, cooling to 295 K) and after ``scenes.lock_and_unload``
(then pH 2 at 295 K): bending angle and tip position of the FEM on two meshes (the
finer is the reference, its change from the coarser one the discretisation-error
estimate; single columns 2.0 / 1.5 mm; blocks of 2-3 columns refined in the gel
because uniform finer meshes do not converge, the curling column's 1.5 mm mesh too,
see ``CASES``) and of
the ROM with ``section_law`` 'confined' (before this work) and 'compliant' + end zones
(after). ``--smp-law neo_hookean``: both models with the SMP law's neo-Hookean
finite-strain form (``SMPParams.strain_law``; its FEM converges on uniform meshes,
``NH_MESHES``), own FEM cache and results file; ``--write-reference`` adds its
section-law runs (periodic column, long blocks) to the test reference.

Both models read the protocol the same way: pH and T ramp linearly over each step (the
FEM's reading; ``simulate_rom(..., ramp=True)``). The FEM solves each protocol step in
``--fem-time-split`` linear sub-ramps (default 4): one implicit step per hour-long ramp
leaves a time-discretisation error of ~4 % in the tip displacement (the rubbery SMP's
Maxwell branch relaxes in 15 s and lags the ramp; ``--time-study``: splits 1, 2, 4, 8
on the 3 mm mesh give angles 0.7065, 0.7091, 0.7130, 0.7147 deg for the 2 x 2 block).
Four sub-ramps still leave 0.4-0.5 % of the angle after Table 1 and 0.5-1.3 % after
unloading, first order in the sub-ramp (observed order 1.07-1.18): every reference case
also runs with 8 and 16 (TIME_SPLITS, on TIME_MESH), and the test reference's
``angle_deg_converged`` / ``tip_mm_converged`` add Richardson's correction to the
finest mesh's values (``time_correction``; on the 2 x 2 block it is the same on both
meshes to 0.01 % of the angle). The ROM needs none: from 24 to 96 sub-steps its angles
move by < 0.1 %.

Section law alone (no ends): the periodic single column (``periodic_column_fem``),
relaxed at pH 8 / 360 K, on fine meshes, against the ROM's homogeneous column, and its
core-size sensitivity (cores ``PERIODIC_D``: what rows of unequal cores bend by); the
two-column section with plane reference sections (``periodic_block_fem``: not the true
interior, see there) against the ROM's interior curvature.

Errors: angle |a_rom - a_fem| / |a_fem|; tip |x_rom - x_fem| / |x_fem - X_tip| (relative
to the FEM's tip displacement; also per block length L).
Stiffness: S = F L sin(beta) / theta (Eq. 20, beta = 90 deg) of the unactuated block at
pH 2 under a lateral tip force (ramped over 1 h) at 360 K (rubbery) and 295 K (glassy);
the ratio S_glassy / S_rubbery is compared.

``--write-reference`` writes tests/data/fem_reference.json (the FEM numbers with mesh
sizes, command and date) read by tests/solver/rom/test_accuracy.py. FEM results are
cached in ``--fem-cache`` (one process at a time).
"""
from __future__ import annotations

import argparse
import datetime
import functools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from solver import scenes
from solver.materials import fig3a_validation
from solver.materials.smp_params import STRAIN_LAWS
from solver.result import tip_angle_deg
from solver.scenes import Protocol, Step

GEL = fig3a_validation(0.10)
SMP = "liu"
#: the SMP law's finite-strain form of the run (``--smp-law``; ``set_smp_law``)
SMP_LAW = "svk"

#: the family: name -> builder arguments; ``meshes``: the FEM's mesh pair, coarse to fine
#: (the finer one is the reference); "3/gr3" is the 3 mm mesh with 3 gel elements
#: radially (``n_gel_radial``) instead of its default 1 (2 at 1.5 mm)
CASES = {
    "B1x2": dict(kind="bending", Lh=1, Lv=2, xi_t=1.0),
    "B1x4": dict(kind="bending", Lh=1, Lv=4, xi_t=1.0),
    "B1x8": dict(kind="bending", Lh=1, Lv=8, xi_t=1.0),
    "B2x2": dict(kind="bending", Lh=2, Lv=2, xi_t=1.0, meshes=("3/gr2", "3/gr3")),
    "B2x4": dict(kind="bending", Lh=2, Lv=4, xi_t=1.0, meshes=(2.5, "2.5/gr2")),
    "B2x8": dict(kind="bending", Lh=2, Lv=8, xi_t=1.0, meshes=(3.0, "3/gr2")),
    "B2x4t05": dict(kind="bending", Lh=2, Lv=4, xi_t=0.5, meshes=(2.5, "2.5/gr2")),
    "B3x2t05": dict(kind="bending", Lh=3, Lv=2, xi_t=0.5, meshes=("3/gr2", "3/gr3")),
    "C1x4d1": dict(kind="curling", Lh=1, Lv=4, xi_t=0.0, xi_d=1.0, meshes=("1.5/gr3", 1.0)),
    "C1x4d05": dict(kind="curling", Lh=1, Lv=4, xi_t=0.0, xi_d=0.5, meshes=("1.5/gr3", 1.0)),
    "C1x2d1": dict(kind="curling", Lh=1, Lv=2, xi_t=0.0, xi_d=1.0, meshes=("1.5/gr3", 1.0)),
    "C2x2d05": dict(kind="curling", Lh=2, Lv=2, xi_t=0.5, xi_d=0.5, meshes=("3/gr2", "3/gr3")),
}
#: blocks of two or more columns do not converge on fine meshes through pH 7 -> 8 and
#: the cooling that follows ("invalid points": the shared wall's top elements, squeezed
#: between the two swelling cores, collapse, J -> 0, the St Venant-Kirchhoff law's
#: nominal stress peaking at a compressive stretch of 1/sqrt 3; with the energy line
#: search and 2^-16 cut-backs: 2 x 2 fails at 2.5 / 2.0 / 1.5 mm and at 3 mm with 2 wall
#: elements radially, 32 around or 6 per layer; 2 x 8 at 2.5 mm; 2 x 4 with xi_t 0.5 at
#: 2.0 mm), while refining the gel radially converges and moves the face angle by more
#: than the uniform meshes' change (2 x 2: 0.7130 / 0.6950 / 0.6909 deg after Table 1,
#: 0.3092 / 0.2922 / 0.2875 unloaded with 1 / 2 / 3 gel elements at 3 mm), so the
#: references refine the gel (``experiments/smp_law_study.py``; the 3-column block and
#: the 2 x 2 curling block fail even so before Table 1's end, with 1 / 2 / 3 gel elements
#: at 3 mm (the gel-refined ones in the pH 7 -> 8 step; failing fractions of their steps
#: 0.29 / 0.047 / 0.032 and 0.70 / 0.36 / 0.30, session 13), so they have no reference
#: and the family varies Lh over 1 and 2 only; xi_d (0.5, 1 mm) and the curling Lv (2, 4)
#: vary on single columns, which have no shared wall (session 14); the neo-Hookean SMP law
#: converges on uniform meshes); the periodic block section (no free top) converges
#: on fine meshes and measures that pair's bias (``periodic_block_fem``). The stiffness
#: runs (pH 2, no swelling) use STIFF_MESHES.
#: mesh pairs with the neo-Hookean SMP law (``--smp-law neo_hookean``): uniform meshes
#: converge there (2 x 2: 0.8493 / 0.8479 / 0.8510 deg at 3 / 2 / 1.5 mm after Table 1)
NH_MESHES = {"B2x2": (2.0, 1.5), "B2x4": (2.5, 2.0), "B2x8": (3.0, 2.5),
             "B2x4t05": (2.5, 2.0), "C1x4d1": (2.0, 1.5)}
QUICK_CASES = ("B1x2", "B2x2", "B2x4", "C1x4d1")
#: meshes of the long 2 x 16 block whose interior measures the section law
#: (``long_block_interior_fem``; the block converges at 3.0 mm and coarser)
LONG_MESHES = (3.5, 3.0)
#: ... and on finer meshes with a one-layer neo-Hookean guard at the top (``guarded_solver``:
#: the unguarded block fails below 3 mm at its free top; 1.5 mm: 240k DOFs, 1082 s)
LONG_GUARD_MESHES = (3.0, 2.5, 2.0, 1.5)
#: ... and the curling column's finest, guarded too (1.25 mm: 195k DOFs, 785 s; at 2.5 mm
#: the guard moves its interior from 0.4717745 to 0.4717743 deg/layer)
LONG_CURL_GUARD_MESHES = (1.25,)
#: ... and of the long curling column (``long_curl_interior_fem``; 1.5 mm: 122k DOFs,
#: 336 s, 1.7 GB: 0.4718 / 0.4886 / 0.4956 deg/layer at 2.5 / 2 / 1.5 mm)
LONG_CURL_MESHES = (2.5, 2.0, 1.5)
#: stiffness cases -> lateral tip force (N): a slender column (beam theory applies) and
#: a stubby 2 x 4 block (L = width: 3D end effects of the clamp and the load).
#: The reference theta is the rotation of the frame (the wall-only top plane), not of
#: the whole face: the tip force acts on every top node, so the soft gel plugs (pH 2,
#: ~4 MPa in a 1.5 GPa glassy frame) shear and tilt their own top under their share of
#: it. That local tilt is mesh-dependent (B2x4 glassy, face: S 3.787e6 / 3.637e6 N mm^2
#: at 2 / 1.5 mm, -4.0 %, not converged) while the frame's is converged (4.129e6 /
#: 4.113e6, -0.4 %); both are in the table (``face_*``).
STIFF = {"B1x8": 2.0, "B2x4": 5.0}
STIFF_MESHES = (2.0, 1.5)
#: core diameters (mm) of the periodic column's core-size sensitivity, d strain / d d:
#: what a row of unequal cores bends by (``periodic_column_fem`` at each)
PERIODIC_D = (15.0, 17.0)
#: FEM increments of the stiffness runs' 1 h force ramp: the rubbery SMP's creep
#: (retardation) time is a_T tau (E_inf + E_1) / E_inf ~ 2300 s for liu at 360 K, so
#: the 4 increments of the actuation runs under-resolve it (measured on B1x8 at 2 mm,
#: force held after the first increment: S_rub 3928 / 3716 / 3668 N mm with 4 / 16 / 48)
STIFF_TIME_SPLIT = 16
#: ... and its time-discretisation error: the finest stiffness mesh again with these
#: (Richardson's 2 theta(64) - theta(32), as TIME_SPLITS)
STIFF_TIME_SPLITS = (32, 64)
MESHES = (2.0, 1.5)
QUICK_MESHES = (4.0, 3.0)
#: the reference's time-discretisation error: each case's FEM run again with these
#: sub-ramps per step (the reference has ``--fem-time-split``, 4) on the mesh
#: TIME_MESH (default its reference mesh); the converged value is Richardson's
#: 2 A(16) - A(8) (the FEM's backward-Euler Prony step is first order in time; the
#: observed order is stored with it). Measured on B2x2 (3/gr3): 0.69093 / 0.69271 /
#: 0.69355 deg after Table 1 and 0.28753 / 0.28943 / 0.29033 unloaded at 4 / 8 / 16
#: sub-ramps: +0.50 / +1.29 % from 4 to the limit, observed order 1.07 / 1.08.
TIME_SPLITS = (8, 16)
#: the costly references (curling column 1 mm: 1000 s at 4 sub-ramps; 1 x 8 / 1 x 4
#: columns 1.5 mm: 634 / 267 s) take their time correction from their coarser mesh;
#: TIME_MESH_CHECK: cases whose time study also runs on their coarser mesh, to measure
#: how much the correction depends on the mesh
TIME_MESH = {"C1x4d1": "1.5/gr3", "C1x4d05": "1.5/gr3", "C1x2d1": "1.5/gr3", "B1x4": 2.0,
             "B1x8": 2.0}
TIME_MESH_CHECK = ("B2x2",)
ROM_SUBSTEPS = 48
PROTO_NAMES = ("table1", "unload")


def make_scene(case):
    c = CASES[case] if isinstance(case, str) else case
    if c["kind"] == "bending":
        return scenes.bending_block(c["Lh"], c["Lv"], c["xi_t"], gel=GEL, smp=SMP)
    return scenes.curling_block(c["Lv"], c["xi_d"], Lh=c["Lh"], xi_t_mm=c["xi_t"], gel=GEL,
                                smp=SMP)


def split_protocol(protocol: Protocol, m: int, ref_pH: float) -> Protocol:
    """The same piecewise-linear ramps in m sub-steps per step (FEM reading): pH, T and
    the tip force each ramp linearly from the previous step's value over the step."""
    out = []
    pH_prev = ref_pH
    T_prev = protocol.steps[0].T_K
    F_prev = np.zeros(3)
    for st in protocol.steps:
        pH1, T1 = np.asarray(st.pH, float), np.asarray(st.T_K, float)
        pH0, T0 = np.asarray(pH_prev, float), np.asarray(T_prev, float)
        F1 = None if st.tip_force_N is None else np.asarray(st.tip_force_N, float)
        for k in range(1, m + 1):
            a = k / m
            pH = pH0 + a * (pH1 - pH0)
            T = T0 + a * (T1 - T0)
            F = None if F1 is None else tuple(F_prev + a * (F1 - F_prev))
            out.append(Step(pH=pH.tolist() if pH.ndim else float(pH),
                            T_K=T.tolist() if T.ndim else float(T),
                            duration_s=st.duration_s / m, tip_force_N=F))
        pH_prev, T_prev = st.pH, st.T_K
        F_prev = np.zeros(3) if F1 is None else F1
    return Protocol(tuple(out))


# ------------------------------------------------------------------------- FEM
def _region_plane(mesh, z0, reg=None):
    """(nodes, weights, quads) of the hex faces on the reference plane z0, of region reg
    (0 gel, 1 wall) or, None, of all."""
    from solver.fem.simulate import plane_weights
    X = mesh.nodes
    H = mesh.hexes if reg is None else mesh.hexes[mesh.region == reg]
    out = []
    for face in ((0, 1, 2, 3), (4, 5, 6, 7)):
        q = H[:, face]
        out.append(q[np.all(np.abs(X[q, 2] - z0) <= 1e-9, axis=1)])
    q = np.concatenate(out)
    _, first = np.unique(np.sort(q, axis=1), axis=0, return_index=True)
    q = q[np.sort(first)]
    return plane_weights(X, q) + (q,)


def fem_run(scene, protocol, mesh_size_mm, time_split=4, record=None, extra=None, counts=None):
    """FEM run (same set-up and post-processing as ``solver.fem.simulate_fem``) of the
    protocol split in ``time_split`` sub-ramps; returns per original step the angle, tip,
    and the wall-only / gel-only top centroids (end-zone diagnostics), plus what
    ``extra(mesh, deformed nodes)`` returns (a dict), if given. ``counts``: division
    counts overriding the mesh size's (``build_block_mesh``: n_circ, n_gel_radial,
    n_wall_radial, nz_per_layer)."""
    from solver.fem.simulate import (_face_quads, build_solver, plane_weights, scene_mesh,
                                     section_centroid)
    t0 = time.perf_counter()
    proto = split_protocol(protocol, time_split, scene.ref_pH)
    mesh = scene_mesh(scene, mesh_size_mm, **(counts or {}))
    nz, zc = scene.n_zones, scene.zone_of_cell()
    T0 = proto.steps[0].T_per_zone(nz)[zc][mesh.cell_index]
    sol = build_solver(scene, mesh, T0_K=T0)
    qt = _face_quads(mesh, scene.Lv * scene.h_mm)
    top = plane_weights(mesh.nodes, qt) + (qt,)
    gtop = _region_plane(mesh, scene.Lv * scene.h_mm, 0)
    wtop = _region_plane(mesh, scene.Lv * scene.h_mm, 1)
    rows = []
    for k, st in enumerate(proto.steps, start=1):
        F = scene.tip_force_N if st.tip_force_N is None else st.tip_force_N
        loads = np.zeros((mesh.n_nodes, 3))
        loads[mesh.top] = np.asarray(F, dtype=float) / len(mesh.top)
        kw = dict(pH_cell=st.pH_per_zone(nz)[zc], T_cell=st.T_per_zone(nz)[zc],
                  dt=st.duration_s, loads=loads)
        s = sol.solve_step(max_cuts=10, **kw)
        if not s.converged:          # retry: finer cut-back, energy line search
            s = sol.solve_step(max_cuts=16, line_search="energy", **kw)
        if not s.converged:
            return dict(converged=False, message=s.message, mesh_size_mm=mesh_size_mm)
        if k % time_split == 0:
            x = sol.deformed_nodes()
            c, n = section_centroid(x, top)
            cw, nw = section_centroid(x, wtop)
            cg, _ = section_centroid(x, gtop)
            rows.append(dict(angle_deg=tip_angle_deg(n), tip_mm=c.tolist(),
                             tip_tangent=n.tolist(), wall_top_mm=cw.tolist(),
                             wall_top_angle_deg=tip_angle_deg(nw), gel_top_mm=cg.tolist()))
            if extra is not None:
                rows[-1].update(extra(mesh, x))
            if record is not None:
                print(f"  [{mesh_size_mm} mm] step {k // time_split}: angle "
                      f"{rows[-1]['angle_deg']:.4f} tip {np.round(c, 3)} "
                      f"({time.perf_counter() - t0:.0f} s)", file=record, flush=True)
    return dict(converged=True, mesh_size_mm=mesh_size_mm, n_dofs=3 * mesh.n_nodes,
                time_split=time_split, wall_time_s=time.perf_counter() - t0, steps=rows)


def stiffness_protocol(T_K, F_N, axis=0):
    f = [0.0, 0.0, 0.0]
    f[axis] = F_N
    return Protocol((Step(pH=2.0, T_K=T_K, duration_s=3600.0, tip_force_N=tuple(f)),))


def _rollers_cell(sc, mesh_size_mm, T_K):
    """One layer of ``sc`` on rollers: u_z prescribed on the base ("bot", 0) and the top
    ("top"), in-plane rigid modes pinned at two base corners (statically determinate)."""
    from solver.fem.materials import GelAdapter, SMPAdapter
    from solver.fem.simulate import scene_mesh
    from solver.fem.solver import FEMSolver
    from solver.materials.smp_params import get_smp_preset
    mesh = scene_mesh(sc, mesh_size_mm)
    mats = {0: GelAdapter(sc.gel, ref_pH=sc.ref_pH),
            1: SMPAdapter.from_params(get_smp_preset(sc.smp))}
    sol = FEMSolver.from_mesh(mesh, mats, T0=T_K)
    X = mesh.nodes
    b = np.asarray(mesh.bottom)
    sol.add_dirichlet("bot", b, components=(2,))
    sol.add_dirichlet("top", mesh.top, components=(2,))
    xmin, xmax, ymin = X[b, 0].min(), X[b, 0].max(), X[b, 1].min()
    ca = b[np.argmin(np.hypot(X[b, 0] - xmin, X[b, 1] - ymin))]
    cb = b[np.argmin(np.hypot(X[b, 0] - xmax, X[b, 1] - ymin))]
    sol.add_dirichlet("pin", [ca], components=(0, 1))
    sol.add_dirichlet("pin2", [cb], components=(1,))
    return mesh, sol


def periodic_column_fem(mesh_size_mm, d_mm=16.0, pH=8.0, T_K=360.0, strains=(0.10, 0.11, 0.12)):
    """Axial strain of an infinitely long column of identical cells (no end effects).

    One layer of ``bending_block(1, 1)`` with rollers on both faces (u_z = 0 at the base,
    u_z = eps h uniform on the top, in-plane rigid modes pinned at two base corners): by
    symmetry and periodicity the interface planes of a long prismatic column stay
    plane and shear-free, so this is its generalized plane-strain section. pH 2 -> pH in
    6 ramped 1 h steps at T, then a 1e6 s hold (the SMP fully relaxed); the axial
    reaction N(eps) at a few prescribed strains, its zero by quadratic interpolation.
    Also the gel/wall interface's area stretch mu = sqrt(A / A0) at mid-height."""
    sc = scenes.bending_block(1, 1, 0.0, d0_mm=d_mm, gel=GEL, smp=SMP)
    H = sc.h_mm
    Ns, mus = [], []
    t0 = time.perf_counter()
    for eps in strains:
        mesh, sol = _rollers_cell(sc, mesh_size_mm, T_K)
        X = mesh.nodes
        pHs = np.linspace(sc.ref_pH, pH, 7)[1:]
        for k, p in enumerate(pHs):
            st = sol.solve_step(pH=float(p), T=T_K, dt=3600.0,
                                prescribed={"top": eps * H * (k + 1) / len(pHs)}, max_cuts=12)
            if not st.converged:
                raise RuntimeError(f"periodic cell did not converge: {st.message}")
        st = sol.solve_step(pH=float(pH), T=T_K, dt=1e6, prescribed={"top": eps * H})
        Ns.append(float(sol.reaction("top")[2]))
        itf = np.asarray(mesh.gel_wall_interface)
        zs = np.unique(np.round(X[itf, 2], 9))
        zm = zs[np.argmin(np.abs(zs - 0.5 * H))]
        ring = itf[np.abs(X[itf, 2] - zm) < 1e-9]
        o = ring[np.argsort(np.arctan2(X[ring, 1], X[ring, 0]))]
        x = sol.deformed_nodes()

        def area(P):
            return 0.5 * abs(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1]))
        mus.append(math.sqrt(area(x[o]) / area(X[o])))
    c = np.polyfit(strains, Ns, 2)
    roots = [r.real for r in np.roots(c) if abs(r.imag) < 1e-12 and min(strains) - 0.05 < r.real < max(strains) + 0.05]
    eps0 = float(roots[0])
    mu0 = float(np.interp(eps0, strains, mus))
    return dict(mesh_size_mm=mesh_size_mm, d_mm=d_mm, pH=pH, T_K=T_K, strains=list(strains),
                N=Ns, mu=mus, strain=eps0, mu_area=mu0, wall_time_s=time.perf_counter() - t0)


def periodic_block_fem(mesh_size_mm, Lh=2, xi_t=1.0, pH=8.0, T_K=360.0):
    """Axial strain and curvature of a bending block's section with the top face held
    plane *in reference coordinates*: one layer of ``bending_block(Lh, 1, xi_t)``,
    u_z = h (a + b X) on every top node, rollers at the base, (a, b) solved for zero
    axial force and moment (Newton, finite-difference Jacobian). Same loading as
    ``periodic_column_fem``. b is the curvature (rad/mm) of reference sections.

    Not the interior of a long block for Lh > 1: there sections stay plane in the
    *deformed* coordinates (fit residual 5e-4 mm rms against 2e-2 mm in reference ones,
    measured on a 2 x 16 block at 3.5 mm, z = 80 mm), because the cores push the frame
    out laterally by 10-13 % per column, unequally. Measured at 3.5 mm: this cell 0.3726
    deg/layer, strain 11.86 %; the interior (z 50-130 mm) of the finite 2 x 16 block
    0.329 deg/layer, 11.11 %. Kept as the diagnostic that found it; the test reference
    does not use it."""
    sc = scenes.bending_block(Lh, 1, xi_t, gel=GEL, smp=SMP)
    H = sc.h_mm
    t0 = time.perf_counter()

    def run(a, b):
        mesh, sol = _rollers_cell(sc, mesh_size_mm, T_K)
        X = mesh.nodes
        dofs = sol.dirichlet["top"][0]
        xt = X[dofs // 3, 0] - 0.5 * (Lh - 1) * sc.D_mm
        pHs = np.linspace(sc.ref_pH, pH, 7)[1:]
        for k, p in enumerate(pHs):
            st = sol.solve_step(pH=float(p), T=T_K, dt=3600.0, max_cuts=12,
                                prescribed={"top": (k + 1) / len(pHs) * H * (a + b * xt)})
            if not st.converged:
                raise RuntimeError(f"periodic block did not converge: {st.message}")
        sol.solve_step(pH=float(pH), T=T_K, dt=1e6, prescribed={"top": H * (a + b * xt)})
        r = sol.reactions[dofs]
        return np.array([r.sum(), (r * xt).sum()])

    x = np.array([0.12, 6.5e-4])
    F = run(*x)
    J = np.zeros((2, 2))
    for j, d in enumerate((0.004, 1e-4)):
        xp = x.copy()
        xp[j] += d
        J[:, j] = (run(*xp) - F) / d
    for _ in range(3):
        x = x + np.linalg.solve(J, -F)
        F = run(*x)
        if abs(F[0]) < 0.05 and abs(F[1]) < 1.0:
            break
    return dict(mesh_size_mm=mesh_size_mm, Lh=Lh, xi_t=xi_t, pH=pH, T_K=T_K,
                strain=float(x[0]), curvature_per_mm=float(x[1]),
                deg_per_layer=math.degrees(x[1] * H), residual=F.tolist(),
                wall_time_s=time.perf_counter() - t0)


def periodic_block_rom(Lh=2, xi_t=1.0, pH=8.0, T_K=360.0, law="compliant"):
    """The ROM's interior curvature and axial strain of the same block (relaxed)."""
    from solver.rom import RomModel
    sc = scenes.bending_block(Lh, 8, xi_t, gel=GEL, smp=SMP)
    m = RomModel(sc, equilibrium=True, section_law=law)
    for p in np.linspace(sc.ref_pH, pH, 7)[1:]:
        m.step(float(p), T_K, 3600.0)
    m.step(float(pH), T_K, 1e6)
    k = float(-m.curvature_per_mm()[0, 0, 8, 1])
    X = m.node_positions_mm()[0, 0]
    seg = np.linalg.norm(np.diff(X, axis=0), axis=1)
    return dict(curvature_per_mm=k, deg_per_layer=math.degrees(k * sc.h_mm),
                strain=float(seg[8] / m.sec.Le - 1.0))


def long_curl_interior_fem(mesh_size_mm, Lv=16, xi_d=1.0, time_split=4, guard_layers=0):
    """``long_block_interior_fem`` of a long curling column (``curling_block(Lv, xi_d,
    Lh=1)``): the sections turn about x (toward -y); the measures are in y."""
    return long_block_interior_fem(mesh_size_mm, Lh=1, Lv=Lv, xi_t=0.0, time_split=time_split,
                                   xi_d=xi_d, guard_layers=guard_layers)


def long_block_interior_fem(mesh_size_mm, Lh=2, Lv=16, xi_t=1.0, time_split=4, xi_d=None,
                            guard_layers=0):
    """Interior of a long bending block (the section law without end effects): the
    block ``bending_block(Lh, Lv, xi_t)`` through Table 1's actuation (steps 1-6, pH 8
    at 360 K, ``time_split`` sub-ramps per step), then, over the middle layers
    (z in [0.3 L, 0.7 L], where the end effects have decayed: measured on 2 x 16 at
    3.5 mm, rate constant to 4 digits from z = 50 to 130 mm):

    * rot_deg_per_layer: the rotation rate of the sections' weighted least-squares
      planes (``simulate_fem.section_centroid``, the FEM's own bending-angle measure);
    * kappa_ref_per_mm, strain: the fit e = a + b (X - X_c) of the material-line
      stretch between interface sections over reference X (b: curvature of reference
      sections, a: axial strain at the section centre);
    * lateral_slope: the sections' area-weighted least-squares slope dx/dX."""
    sc = (scenes.bending_block(Lh, Lv, xi_t, gel=GEL, smp=SMP) if xi_d is None else
          scenes.curling_block(Lv, xi_d, Lh=Lh, xi_t_mm=xi_t, gel=GEL, smp=SMP))
    out = interior_fem(sc, mesh_size_mm, time_split, guard_layers)
    out.update(Lh=Lh, Lv=Lv, xi_t=xi_t, xi_d=xi_d)
    return out


def guarded_solver(sc, mesh, T0_K, guard_layers):
    """``build_solver`` with the walls of the top ``guard_layers`` layers on the
    neo-Hookean form of the SMP law (region 2; none for 0). A measuring device for the
    interior of a long svk block: refined meshes of two-column svk blocks fail at the
    free top (the shared wall's top elements collapse, ``smp_law_study``), and the middle
    layers do not feel the guard (2 x 16 at 3 mm: 0.33281 deg/layer guarded, 0.33280 not)."""
    import dataclasses
    from solver.fem.materials import SMPAdapter
    from solver.fem.simulate import build_solver
    from solver.materials.smp_params import get_smp_preset
    layer = np.array([c.layer for c in sc.cells])[mesh.cell_index]
    region = np.asarray(mesh.region).copy()
    region[(region == 1) & (layer >= sc.Lv - guard_layers)] = 2
    extra = {}
    if (region == 2).any():
        mesh = dataclasses.replace(mesh, region=region)
        extra[2] = SMPAdapter.from_params(get_smp_preset(sc.smp).with_(strain_law="neo_hookean"))
    return build_solver(sc, mesh, T0_K=T0_K, materials=extra)


def actuate_table1(sc, mesh_size_mm, time_split=4, guard_layers=0):
    """(mesh, solver, failure message or None) of ``sc`` through Table 1's actuation
    (steps 1-6, ``time_split`` sub-ramps each), the top ``guard_layers`` guarded
    (``guarded_solver``)."""
    from solver.fem.simulate import scene_mesh
    proto = split_protocol(Protocol(scenes.table1().steps[:6]), time_split, sc.ref_pH)
    mesh = scene_mesh(sc, mesh_size_mm)
    nz, zc = sc.n_zones, sc.zone_of_cell()
    sol = guarded_solver(sc, mesh, proto.steps[0].T_per_zone(nz)[zc][mesh.cell_index],
                         guard_layers)
    for st in proto.steps:
        s = sol.solve_step(pH_cell=st.pH_per_zone(nz)[zc], T_cell=st.T_per_zone(nz)[zc],
                           dt=st.duration_s, loads=np.zeros((mesh.n_nodes, 3)), max_cuts=12)
        if not s.converged:
            return mesh, sol, s.message
    return mesh, sol, None


def interior_fem(sc, mesh_size_mm, time_split=4, guard_layers=0):
    """``interior_metrics`` of any long block ``sc`` after Table 1's actuation
    (``actuate_table1``), with the run's size and time."""
    t0 = time.perf_counter()
    mesh, sol, failed = actuate_table1(sc, mesh_size_mm, time_split, guard_layers)
    if failed:
        return dict(converged=False, message=failed, mesh_size_mm=mesh_size_mm)
    out = interior_metrics(sc, mesh, sol.deformed_nodes())
    out.update(converged=True, mesh_size_mm=mesh_size_mm, n_dofs=3 * mesh.n_nodes,
               wall_time_s=time.perf_counter() - t0, guard_layers=guard_layers)
    return out


def lateral_slope(X, x, w):
    """A section's area-weighted least-squares slope dx/dX of one lateral coordinate:
    reference X, deformed x, node weights w (``plane_weights``)."""
    d = X - (w * X).sum() / w.sum()
    e = x - (w * x).sum() / w.sum()
    return float((w * d * e).sum() / (w * d * d).sum())


def interior_metrics(sc, mesh, x):
    """The middle-layer measures of ``long_block_interior_fem`` from deformed nodes x."""
    from solver.fem.simulate import _face_quads, plane_weights, section_centroid
    X = mesh.nodes
    Lv = sc.Lv
    h, L, Xc = sc.h_mm, sc.length_mm, 0.5 * (sc.Lh - 1) * sc.D_mm
    ax = 1 if sc.kind == "curling" else 0       # the bending direction (y for curling)
    js = [j for j in range(Lv + 1) if 0.3 * L - 1e-9 <= j * h <= 0.7 * L + 1e-9]
    ang, fits, slopes = [], [], []
    for j in js:
        q = _face_quads(mesh, j * h)
        nodes, w = plane_weights(X, q)
        _, n = section_centroid(x, (nodes, w, q))
        ang.append(math.degrees(math.atan2(n[ax], n[2])))
        slopes.append(lateral_slope(X[nodes, ax], x[nodes, ax], w))
    def plane(z):        # nodes of the reference plane z, keyed by their (X, Y)
        return {(round(X[i, 0], 6), round(X[i, 1], 6)): i
                for i in np.flatnonzero(np.abs(X[:, 2] - z) < 1e-9)}

    for j0, j1 in zip(js[:-1], js[1:]):
        lo, hi = plane(j0 * h), plane(j1 * h)
        pr = np.array([(i, hi[k]) for k, i in lo.items() if k in hi])
        e = np.linalg.norm(x[pr[:, 1]] - x[pr[:, 0]], axis=1) / h - 1.0
        A = np.column_stack([np.ones(len(pr)), X[pr[:, 0], 0] - Xc, X[pr[:, 0], 1]])
        c = np.linalg.lstsq(A, e, rcond=None)[0]
        fits.append((c[0], c[1 + ax]))
    rate = -np.polyfit(np.array(js) * h, ang, 1)[0]          # deg per mm, turning to -x
    fits = np.array(fits)
    return dict(rot_deg_per_layer=float(rate * h),
                kappa_ref_per_mm=float(fits[:, 1].mean()), strain=float(fits[:, 0].mean()),
                lateral_slope=float(np.mean(slopes)))


def interior_rotation_rom(sc, law="compliant", elements_per_unit=4):
    """The ROM's rotation (deg/layer, toward -y) between the chords of the two middle
    units of a curling-type column ``sc`` after Table 1's actuation (pH 8, 360 K)."""
    from solver.rom import RomModel
    m = RomModel(sc, equilibrium=True, section_law=law, elements_per_unit=elements_per_unit)
    for p in np.linspace(sc.ref_pH, 8.0, 7)[1:]:
        m.step(float(p), 360.0, 3600.0)
    d = np.diff(m.node_positions_mm()[0, 0], axis=0)
    ang = np.degrees(np.arctan2(d[:, 1], d[:, 2]))
    e, j = elements_per_unit, sc.Lv // 2
    return float(-(ang[j * e:(j + 1) * e].mean() - ang[(j - 1) * e:j * e].mean()))


def periodic_column_rom(d_mm=16.0, pH=8.0, T_K=360.0, law="compliant"):
    """The ROM's homogeneous column (same cell, fully relaxed): axial strain and mu."""
    from solver.rom import RomModel
    sc = scenes.bending_block(1, 4, 0.0, d0_mm=d_mm, gel=GEL, smp=SMP)
    m = RomModel(sc, equilibrium=True, section_law=law)
    for p in np.linspace(sc.ref_pH, pH, 7)[1:]:
        m.step(float(p), T_K, 3600.0)
    m.step(float(pH), T_K, 1e6)
    strain = m.tip_position_mm()[0, 0, 2] / sc.length_mm - 1.0
    mu = float("nan")
    if law == "compliant":
        g = np.flatnonzero(m.sec.pt_wg > 0)[0]
        from solver.rom._wall_law import LAWS, free_tau
        tau = free_tau(1.0 + strain, m.smp.nu, LAWS[m.smp.strain_law])
        mu = tau + m._cq[0, g, 1]
    return dict(strain=float(strain), mu_area=float(mu))


# ------------------------------------------------------------------------- ROM
def rom_run(scene, protocol, law, ramp=True, n_sub=ROM_SUBSTEPS, **kw):
    from solver.rom import simulate_rom
    t0 = time.perf_counter()
    kw.setdefault("end_zones", law == "compliant")
    r = simulate_rom(scene, protocol, ramp=ramp, time_substeps=n_sub if ramp else 12,
                     section_law=law, **kw)
    h = r.history
    steps = [dict(angle_deg=float(a), tip_mm=np.asarray(t).tolist())
             for a, t in zip(h["bending_angle_deg"], h["tip_position_mm"])]
    return dict(converged=bool(r.converged), steps=steps, wall_time_s=time.perf_counter() - t0)


def rom_end_zone_states(scene, protocol, read, steps, n_sub=ROM_SUBSTEPS):
    """{k: read(k, model, end zones)} after each protocol step k in ``steps`` of the ROM
    (compliant law, end zones) run as ``rom_run`` runs it (``simulate_rom``'s ``on_step``):
    for diagnostics that need the end-zone state the Result does not carry."""
    from solver.rom import simulate_rom
    out = {}

    def on_step(k, model, ez):
        if k in steps:
            out[k] = read(k, model, ez)
    r = simulate_rom(scene, protocol, ramp=True, time_substeps=n_sub, section_law="compliant",
                     end_zones=True, on_step=on_step)
    if not r.converged:
        raise RuntimeError(f"ROM did not converge: {r.message}")
    return out


# ----------------------------------------------------------------------- tables
def _pick(run, which):
    """(angle, tip) after Table 1 (step 7) or after unloading (step 8)."""
    i = 6 if which == "table1" else 7
    s = run["steps"][i]
    return s["angle_deg"], np.asarray(s["tip_mm"])


def tip_origin(scene):
    """The undeformed tip (the top face's centre, mm): the origin of the tip displacement
    that tip errors are relative to."""
    return np.array([0.5 * (scene.Lh - 1) * scene.D_mm, 0.0, scene.length_mm])


def errors(scene, rom, fem, which):
    a_r, t_r = _pick(rom, which)
    a_f, t_f = _pick(fem, which)
    disp = np.linalg.norm(t_f - tip_origin(scene))
    return dict(angle_rom=a_r, angle_fem=a_f,
                angle_err=abs(a_r - a_f) / abs(a_f) if abs(a_f) > 1e-6 else None,
                tip_rom=t_r.tolist(), tip_fem=t_f.tolist(),
                tip_err=float(np.linalg.norm(t_r - t_f) / disp),
                tip_err_L=float(np.linalg.norm(t_r - t_f) / scene.length_mm))


def converged_errors(scene, rom, entry, which):
    """``errors``' angle and tip errors against a reference entry's time-converged FEM
    values, as ``*_conv``."""
    a_r, t_r = _pick(rom, which)
    a_f, t_f = entry["angle_deg_converged"], np.asarray(entry["tip_mm_converged"])
    return dict(angle_fem_conv=a_f,
                angle_err_conv=(a_r - a_f) / abs(a_f) if abs(a_f) > 1e-6 else None,
                tip_err_conv=float(np.linalg.norm(t_r - t_f)
                                   / np.linalg.norm(t_f - tip_origin(scene))))


def results_path(stem, law=None):
    """experiments/results/<stem>.json of the SMP law ``law`` (default: the run's), with
    a "_<law>" suffix for any law but the default "svk"."""
    law = SMP_LAW if law is None else law
    return Path(f"experiments/results/{stem}{'' if law == 'svk' else '_' + law}.json")


def fem_cache_path(args):
    return Path(args.fem_cache) if args.fem_cache else results_path("rom_vs_fem_fem_cache")


def load_cache(path):
    if path.exists():
        return json.loads(path.read_text())
    return {}


def set_smp_law(law):
    """Run the family with the SMP's finite-strain form ``law`` (``SMPParams.
    strain_law``): sets the module's SMP (the preset name for its default "svk")."""
    global SMP, SMP_LAW
    from solver.materials.smp_params import get_smp_preset
    if law not in STRAIN_LAWS:
        raise ValueError(f"smp_law={law!r} is not one of {list(STRAIN_LAWS)}")
    SMP_LAW = law
    SMP = "liu" if law == "svk" else get_smp_preset("liu").with_(strain_law=law)


def mesh_spec(m):
    """(mesh size mm, division counts) of a mesh entry of ``CASES``: a size or
    "h[/grK][/wrK][/ncK][/nzK][/trD]", overriding ``build_block_mesh``'s n_gel_radial,
    n_wall_radial, n_circ, nz_per_layer, transition_mm (D mm high sawtooth transition
    layers)."""
    if not isinstance(m, str):
        return float(m), {}
    h, *opts = m.split("/")
    counts = {}
    for o in opts:
        key = {"gr": "n_gel_radial", "wr": "n_wall_radial", "nc": "n_circ",
               "nz": "nz_per_layer", "tr": "transition_mm"}.get(o[:2])
        if key is None:
            raise ValueError(f"mesh entry {m!r}: unknown option {o!r} (grK, wrK, ncK, nzK, trD)")
        counts[key] = float(o[2:]) if key == "transition_mm" else int(o[2:])
    return float(h), counts


def fem_key(case, m):
    h, counts = mesh_spec(m)
    return f"{case}@{h:g}" + "".join(f",{k}={v}" for k, v in counts.items())


def case_meshes(case, meshes, quick=False):
    """Mesh pair of a case, coarse to fine: its own (see CASES) unless quick or given on
    the command line."""
    if quick or meshes is not None:
        return tuple(sorted(meshes or QUICK_MESHES, reverse=True))
    if SMP_LAW == "neo_hookean" and case in NH_MESHES:
        return NH_MESHES[case]
    return tuple(CASES[case].get("meshes", MESHES))


def run_fem_cases(args, cache, cases, meshes):
    path = fem_cache_path(args)
    for case in cases:
        sc = make_scene(case)
        for m in case_meshes(case, meshes, args.quick):
            key = fem_key(case, m)
            h, counts = mesh_spec(m)
            if key in cache and (cache[key].get("converged") or not args.retry_failed):
                if not cache[key].get("converged"):
                    print(f"FEM {key}: cached failure ({cache[key].get('message')}); "
                          "--retry-failed to run it again", flush=True)
                continue
            print(f"FEM {key} ...", flush=True)
            r = fem_run(sc, scenes.lock_and_unload(), h, args.fem_time_split, record=sys.stdout,
                        counts=counts)
            r["case"] = case
            cache[key] = r
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(cache, indent=1))
    if args.time_splits and SMP_LAW == "svk" and not (args.quick or meshes):
        for case in cases:
            sc = make_scene(case)
            for m in time_meshes(case):
                if not cache.get(fem_key(case, m), {}).get("converged"):
                    continue                # no reference there (its base run failed)
                h, counts = mesh_spec(m)
                for k in TIME_SPLITS:
                    key = time_key(case, m, k)
                    if key in cache and (cache[key].get("converged") or not args.retry_failed):
                        continue
                    print(f"FEM {key} ...", flush=True)
                    r = fem_run(sc, scenes.lock_and_unload(), h, k, record=sys.stdout,
                                counts=counts)
                    r["case"] = case
                    cache[key] = r
                    path.write_text(json.dumps(cache, indent=1))
    if args.stiffness:
        for case, F in STIFF.items():
            sc = make_scene(case)
            for h in (tuple(meshes or QUICK_MESHES) if (args.quick or meshes) else STIFF_MESHES):
                for T in (360.0, 295.0):
                    key = f"stiff:{case}@{h:g}@{T:g}"
                    if key in cache and cache[key].get("converged"):
                        continue
                    print(f"FEM {key} ...", flush=True)
                    r = fem_run(sc, stiffness_protocol(T, F), h, STIFF_TIME_SPLIT,
                                record=sys.stdout)
                    cache[key] = r
                    path.write_text(json.dumps(cache, indent=1))
            if args.time_splits and SMP_LAW == "svk" and not (args.quick or meshes):
                h = min(STIFF_MESHES)
                for T in (360.0, 295.0):
                    for k in STIFF_TIME_SPLITS:
                        key = f"stiff:{case}@{h:g}@{T:g},ts={k}"
                        if key in cache and cache[key].get("converged"):
                            continue
                        print(f"FEM {key} ...", flush=True)
                        cache[key] = fem_run(sc, stiffness_protocol(T, F), h, k,
                                             record=sys.stdout)
                        path.write_text(json.dumps(cache, indent=1))
    return cache


def time_key(case, m, k):
    """Cache key of a case's FEM run on mesh m with k sub-ramps per step."""
    return fem_key(case, m) + f",ts={k}"


def time_meshes(case):
    """Meshes of a case's time study: TIME_MESH or its reference mesh, plus its coarser
    mesh for the cases in TIME_MESH_CHECK."""
    ms = case_meshes(case, None)
    out = [TIME_MESH.get(case, ms[-1])]
    if case in TIME_MESH_CHECK and ms[0] not in out:
        out.append(ms[0])
    return out


def time_correction(cache, case, m, which, base_split=4):
    """The FEM's time-discretisation correction of a case on mesh m after protocol
    state ``which``: A(4), A(8), A(16) sub-ramps per step and Richardson's first-order
    limit 2 A(16) - A(8) (TIME_SPLITS), as corrections to add to the 4-sub-ramp value
    (angle deg, tip mm) with the observed order log2((A4 - A8) / (A8 - A16)); None
    when a run is missing or failed."""
    runs = [cache.get(fem_key(case, m))] + [cache.get(time_key(case, m, k))
                                             for k in TIME_SPLITS]
    if not all(r and r.get("converged") for r in runs):
        return None
    if runs[0].get("time_split", base_split) != base_split:
        return None
    a = [_pick(r, which)[0] for r in runs]
    t = [_pick(r, which)[1] for r in runs]
    a_lim, order = richardson(*a)
    return dict(mesh=str(m), splits=[base_split, *TIME_SPLITS], angles_deg=a,
                tips_mm=[v.tolist() for v in t], order_observed=order,
                angle_correction_deg=a_lim - a[0],
                tip_correction_mm=(richardson(*t)[0] - t[0]).tolist())


def richardson(coarse, mid, fine):
    """Richardson's first-order limit 2 fine - mid of values at steps halved twice, and
    the observed order log2((coarse - mid) / (mid - fine)) (None where the steps do not
    converge monotonically, or for arrays)."""
    order = None
    if np.ndim(coarse) == 0:
        d1, d2 = coarse - mid, mid - fine
        order = math.log2(d1 / d2) if d1 * d2 > 0 else None
    return 2 * fine - mid, order


def stiffness_entry(cache, case, F, meshes, quick):
    """FEM stiffnesses (finest mesh) and the ratio's change from the coarser mesh: of the
    frame's rotation (the reference, ``STIFF``) and, as ``face_*``, of the whole face's."""
    sc = make_scene(case)
    ms = tuple(meshes or QUICK_MESHES) if (quick or meshes) else STIFF_MESHES
    fine, coarse = min(ms), max(ms)
    st = {"case": case, "spec": CASES[case], "force_N": F, "mesh_size_mm": fine,
          "coarse_mesh_size_mm": coarse}
    for h, pre in ((fine, ""), (coarse, "coarse_")):
        kr, kg = f"stiff:{case}@{h:g}@360", f"stiff:{case}@{h:g}@295"
        if not (kr in cache and kg in cache and cache[kr].get("converged")
                and cache[kg].get("converged")):
            if h == fine:
                return None
            continue
        for measure, m in (("wall_top_angle_deg", ""), ("angle_deg", "face_")):
            Sr = stiffness_from(cache[kr], sc, F, measure)
            Sg = stiffness_from(cache[kg], sc, F, measure)
            st.update({f"{pre}{m}S_rubbery": Sr, f"{pre}{m}S_glassy": Sg,
                       f"{pre}{m}ratio": Sg / Sr})
    if not (quick or meshes):
        # the frame's rotation corrected for the time steps (STIFF_TIME_SPLITS)
        S = {}
        for T, nm in ((360.0, "S_rubbery"), (295.0, "S_glassy")):
            runs = [cache.get(f"stiff:{case}@{fine:g}@{T:g}")] + [
                cache.get(f"stiff:{case}@{fine:g}@{T:g},ts={k}") for k in STIFF_TIME_SPLITS]
            if not all(r and r.get("converged") for r in runs):
                break
            th = [r["steps"][0]["wall_top_angle_deg"] for r in runs]
            th_lim, order = richardson(*th)
            S[nm] = F * sc.length_mm / math.radians(th_lim)
            st[f"{nm}_time_splits"] = dict(splits=[STIFF_TIME_SPLIT, *STIFF_TIME_SPLITS],
                                           theta_deg=th, order_observed=order)
        else:
            st.update(S_rubbery_converged=S["S_rubbery"], S_glassy_converged=S["S_glassy"],
                      ratio_converged=S["S_glassy"] / S["S_rubbery"])
    for m in ("", "face_"):
        if f"coarse_{m}ratio" in st:
            st[f"{m}ratio_change_rel"] = (abs(st[f"coarse_{m}ratio"] - st[f"{m}ratio"])
                                         / st[f"{m}ratio"])
    return st


def stiffness_from(run, scene, F, measure="wall_top_angle_deg"):
    """S = F L / theta, theta the run's first step's ``measure`` (deg)."""
    a = math.radians(run["steps"][0][measure])
    return F * scene.length_mm / a if a > 0 else float("nan")


def fem_pair(cache, case, meshes, quick):
    """(scene, finest mesh, its FEM run, {protocol: entry}) of a case, or None when its
    finest run is missing or failed. An entry holds the FEM's angle and tip and, when the
    coarser run converged, its values and the relative changes (angle; tip over the tip
    displacement): the reference's own discretisation-error estimate."""
    ms = case_meshes(case, meshes, quick)
    fine, coarse = ms[-1], ms[0]
    fem, crs = cache.get(fem_key(case, fine)), cache.get(fem_key(case, coarse))
    if not (fem and fem.get("converged")):
        return None
    sc = make_scene(case)
    X = tip_origin(sc)
    entries = {}
    for which in PROTO_NAMES:
        a, t = _pick(fem, which)
        d = {"angle_deg": a, "tip_mm": t.tolist()}
        if crs and crs.get("converged"):
            a2, t2 = _pick(crs, which)
            d.update(coarse_mesh=str(coarse), coarse_mesh_mm=mesh_spec(coarse)[0],
                     coarse_angle_deg=a2, coarse_tip_mm=t2.tolist(),
                     angle_change_rel=abs(a - a2) / abs(a) if abs(a) > 1e-6 else None,
                     tip_change_rel=float(np.linalg.norm(t - t2) / np.linalg.norm(t - X)))
        if not (quick or meshes):
            tcs = [time_correction(cache, case, m, which) for m in time_meshes(case)]
            if tcs[0] is not None:
                # the converged full model: the finest mesh corrected for its time steps
                tc = tcs[0]
                d.update(time=tc, angle_deg_converged=a + tc["angle_correction_deg"],
                         tip_mm_converged=(t + np.asarray(tc["tip_correction_mm"])).tolist())
                if len(tcs) > 1 and tcs[1] is not None:
                    d["time_on_coarse_mesh"] = tcs[1]
        entries[which] = d
    return sc, fine, fem, entries


def build_tables(cache, cases, meshes, quick=False, laws=("confined", "compliant")):
    out = {"cases": {}, "stiffness": None}
    for case in cases:
        pair = fem_pair(cache, case, meshes, quick)
        if pair is None:
            continue
        sc, fine, fem, entries = pair
        entry = {"spec": CASES[case], "fem_mesh_mm": mesh_spec(fine)[0], "fem_mesh": str(fine),
                 "fem": entries, "rom": {}}
        for law in laws:
            r = rom_run(sc, scenes.lock_and_unload(), law)
            entry["rom"][law] = {w: errors(sc, r, fem, w) for w in PROTO_NAMES}
            for w in PROTO_NAMES:
                if "angle_deg_converged" in entries[w]:
                    # against the time-converged FEM (what test_accuracy compares to)
                    entry["rom"][law][w].update(converged_errors(sc, r, entries[w], w))
            entry["rom"][law]["wall_time_s"] = r["wall_time_s"]
        out["cases"][case] = entry
    out["stiffness"] = []
    for case, F in STIFF.items():
        st = stiffness_entry(cache, case, F, meshes, quick)
        if st is None:
            continue
        sc = make_scene(case)
        st["rom"] = {}
        for law in laws:
            S = {}
            for T, nm in ((360.0, "S_rubbery"), (295.0, "S_glassy")):
                r = rom_run(sc, stiffness_protocol(T, F), law)
                S[nm] = F * sc.length_mm / math.radians(r["steps"][0]["angle_deg"])
            S["ratio"] = S["S_glassy"] / S["S_rubbery"]
            S["ratio_err"] = abs(S["ratio"] - st["ratio"]) / st["ratio"]
            if "ratio_converged" in st:
                S["ratio_err_conv"] = (S["ratio"] - st["ratio_converged"]) / st["ratio_converged"]
            S["S_rubbery_err"] = abs(S["S_rubbery"] - st["S_rubbery"]) / st["S_rubbery"]
            S["S_glassy_err"] = abs(S["S_glassy"] - st["S_glassy"]) / st["S_glassy"]
            S["face_ratio_err"] = abs(S["ratio"] - st["face_ratio"]) / st["face_ratio"]
            st["rom"][law] = S
        out["stiffness"].append(st)
    return out


def print_tables(tab):
    def f(v, p=2):
        return "  n/a " if v is None else f"{100 * v:6.{p}f}"
    print(f"{'case':9s} {'proto':6s} {'FEM angle':>9s} {'dFEM%':>6s} | "
          f"{'conf angle':>10s} {'err%':>6s} {'tip%':>6s} | {'compl angle':>11s} {'err%':>6s} "
          f"{'tip%':>6s} {'tip/L%':>6s}")
    for case, e in tab["cases"].items():
        for w in PROTO_NAMES:
            fem = e["fem"][w]
            c = e["rom"].get("confined", {}).get(w)
            n = e["rom"].get("compliant", {}).get(w)
            line = f"{case:9s} {w:6s} {fem['angle_deg']:9.4f} {f(fem.get('angle_change_rel'))} | "
            line += (f"{c['angle_rom']:10.4f} {f(c['angle_err'])} {f(c['tip_err'])} | "
                     if c else " " * 27 + "| ")
            line += (f"{n['angle_rom']:11.4f} {f(n['angle_err'])} {f(n['tip_err'])} "
                     f"{f(n['tip_err_L'])}" if n else "")
            if n and "angle_err_conv" in n:
                line += (f" | time-conv. FEM {n['angle_fem_conv']:.4f}: "
                         f"{f(n['angle_err_conv'])} {f(n['tip_err_conv'])}")
            print(line)
    for st in tab.get("stiffness") or []:
        print(f"stiffness {st['case']} F={st['force_N']} N: FEM S_rub {st['S_rubbery']:.4g} "
              f"S_glass {st['S_glassy']:.4g} N mm^2 ratio {st['ratio']:.2f} "
              f"(mesh change {f(st.get('ratio_change_rel'))} %; frame rotation); whole "
              f"face: S_rub {st['face_S_rubbery']:.4g} S_glass {st['face_S_glassy']:.4g} "
              f"ratio {st['face_ratio']:.2f} (mesh change {f(st.get('face_ratio_change_rel'))} %)"
              + (f"; time-converged frame: S_rub {st['S_rubbery_converged']:.4g} S_glass "
                 f"{st['S_glassy_converged']:.4g} ratio {st['ratio_converged']:.2f}"
                 if "ratio_converged" in st else ""))
        for law, S in st["rom"].items():
            print(f"  ROM {law:9s}: S_rub {S['S_rubbery']:.4g} ({f(S['S_rubbery_err'])} %) "
                  f"S_glass {S['S_glassy']:.4g} ({f(S['S_glassy_err'])} %) ratio "
                  f"{S['ratio']:.2f} ({f(S['ratio_err'])} %; against the face's "
                  f"{f(S['face_ratio_err'])} %"
                  + (f"; time-converged {f(S['ratio_err_conv'])} %" if "ratio_err_conv" in S
                     else "") + ")")


def interior_corrected(tab, cache):
    """Estimate (not a test reference): each two-column bending case's ROM error
    against its FEM reference (time-converged where it has that) with the lower Lv - 1
    layers' share of the reference angle
    corrected by the long block's interior mesh error, from the reference's mesh to the
    finest run of the cyclic layer (``cyclic_interior``, 2 x 16) or else of the guarded
    block (``long2x16g@...``); the same correction (the locked rod's) after unloading.
    Returns {case: row}, {} without such runs."""
    from .cyclic_interior import reference as cyclic_reference
    cyc = (cyclic_reference(SMP_LAW) or {}).get("2x16", {}).get("runs", [])
    g = {r["mesh_size_mm"]: r["rot_deg_per_layer"] for r in cyc}
    if not g:
        g = {r["mesh_size_mm"]: r["rot_deg_per_layer"] for k, r in cache.items()
             if k.startswith("long2x16g@") and r.get("converged")}
    if not g:
        return {}
    fine = g[min(g)]
    out = {}
    for case, e in tab["cases"].items():
        spec = e["spec"]
        h = e["fem_mesh_mm"]
        if spec["kind"] != "bending" or spec["Lh"] < 2 or h not in g:
            continue
        t1 = e["fem"]["table1"]["angle_deg"]
        d = t1 * (spec["Lv"] - 1) / spec["Lv"] * (fine / g[h] - 1.0)
        row = {"correction_deg": d, "to_mesh_mm": min(g)}
        for w in PROTO_NAMES:
            # on top of the time correction where the reference has it
            a_f = e["fem"][w].get("angle_deg_converged", e["fem"][w]["angle_deg"])
            a_r = e["rom"]["compliant"][w]["angle_rom"]
            row[w] = {"err": a_r / a_f - 1.0, "err_corrected": a_r / (a_f + d) - 1.0}
        out[case] = row
    return out


def long_block_reference(cache):
    """The long 2 x 16 block's interior (``long_block_interior_fem``) on LONG_MESHES and
    its estimate on a finer mesh: the finest guarded run (LONG_GUARD_MESHES) when there
    is one, else the finest run times the rollers cell's change of the reference
    curvature from that mesh to 1.5 mm (the cell reproduces the finite block's
    curvature and lateral state at equal mesh: 6.503e-4 against 6.488e-4 /mm at 3.5 mm,
    6.587e-4 against 6.572e-4 at 3.0 mm)."""
    # LONG_MESHES and any finer run in the cache (the neo-Hookean block converges there)
    runs = sorted((r for k, r in cache.items() if k.startswith("long2x16@")
                   and r.get("converged")), key=lambda r: -r["mesh_size_mm"])
    if not runs:
        return None
    fine = min(runs, key=lambda r: r["mesh_size_mm"])
    per = {r["mesh_size_mm"]: r for k, r in cache.items() if k.startswith("periodic2@")}
    corr = None
    if fine["mesh_size_mm"] in per and 1.5 in per:
        corr = per[1.5]["curvature_per_mm"] / per[fine["mesh_size_mm"]]["curvature_per_mm"]
    curl = [cache[f"longC1x16@{h:g}"] for h in LONG_CURL_MESHES
            if f"longC1x16@{h:g}" in cache]
    curl += [cache[f"longC1x16g@{h:g}"] for h in LONG_CURL_GUARD_MESHES
             if cache.get(f"longC1x16g@{h:g}", {}).get("converged")]
    out = {"runs": runs, "mesh_correction": corr,
           "rot_deg_per_layer_estimate": fine["rot_deg_per_layer"] * (corr or 1.0),
           "estimate": "finest run x the rollers cell's mesh trend to 1.5 mm",
           "curl_runs": curl}
    guarded = [cache[f"long2x16g@{h:g}"] for h in LONG_GUARD_MESHES
               if cache.get(f"long2x16g@{h:g}", {}).get("converged")]
    if guarded:
        # measured directly on the finest guarded mesh (replaces the rollers-cell trend)
        g = min(guarded, key=lambda r: r["mesh_size_mm"])
        out.update(guarded_runs=guarded, rot_deg_per_layer_estimate=g["rot_deg_per_layer"],
                   estimate=f"guarded run at {g['mesh_size_mm']:g} mm")
    return out


def write_reference(cache, cases, meshes, path, argv, periodic=None, periodic_block=None,
                    long_block=None, quick=False, periodic_d=None, neo_hookean=None):
    ref = {"description": "FEM reference for tests/solver/rom/test_accuracy.py: validation "
                          "gel (Nv 0.10) + liu SMP blocks; protocol scenes.lock_and_unload() "
                          "read as linear ramps per step (FEM), each step split into "
                          "time_split sub-ramps; 'table1' = after step 7, 'unload' = after "
                          "step 8",
           "command": "python -m experiments.rom_vs_fem " + " ".join(argv),
           "date": datetime.date.today().isoformat(),
           "gel": "fig3a_validation(0.10)", "smp": SMP,
           "tolerances": {"angle_rel": 0.03, "tip_rel_to_displacement": 0.03,
                          "stiffness_ratio_rel": 0.05},
           "cases": {}, "stiffness": []}
    for case in cases:
        pair = fem_pair(cache, case, meshes, quick)
        if pair is None:
            continue
        _, fine, fem, entries = pair
        e = {"spec": CASES[case], "mesh_size_mm": mesh_spec(fine)[0], "mesh": str(fine),
             "coarse_mesh": str(case_meshes(case, meshes, quick)[0]),
             "n_dofs": fem["n_dofs"], "time_split": fem["time_split"],
             "wall_time_s": fem["wall_time_s"]}
        e.update(entries)
        ref["cases"][case] = e
    ref["stiffness"] = [st for st in (stiffness_entry(cache, c, F, meshes, quick)
                                      for c, F in STIFF.items()) if st is not None]
    ref["periodic_column"] = periodic
    ref["periodic_column_core_size"] = periodic_d
    ref["long_block"] = long_block
    from .cyclic_interior import reference as cyclic_reference
    ref["cyclic_interior"] = cyclic_reference("svk")
    ref["periodic_block"] = periodic_block
    ref["neo_hookean"] = neo_hookean
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(ref, indent=1))
    print(f"wrote {path}")


def time_study(args):
    sc = make_scene("B2x2")
    out = {}
    for m in (1, 2, 4, 8):
        r = fem_run(sc, scenes.lock_and_unload(), 3.0, m)
        out[m] = {w: _pick(r, w) for w in PROTO_NAMES}
        print(f"time split {m}: " + ", ".join(
            f"{w} angle {out[m][w][0]:.4f} tip z {out[m][w][1][2]:.4f}" for w in PROTO_NAMES),
            flush=True)
    return {str(k): {w: [v[0], v[1].tolist()] for w, v in d.items()} for k, d in out.items()}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None,
                    help="default experiments/results/rom_vs_fem[_<smp law>].json")
    ap.add_argument("--cases", nargs="*", default=None)
    ap.add_argument("--meshes", nargs="*", type=float, default=None)
    ap.add_argument("--fem-cache", default=None,
                    help="default experiments/results/rom_vs_fem_fem_cache[_<smp law>].json")
    ap.add_argument("--smp-law", default="svk", choices=STRAIN_LAWS,
                    help="the SMP's finite-strain form in both models (SMPParams.strain_law)")
    ap.add_argument("--fem-time-split", type=int, default=4)
    ap.add_argument("--fem-only", action="store_true", help="run/cache the FEM cases only")
    ap.add_argument("--no-stiffness", dest="stiffness", action="store_false")
    ap.add_argument("--time-study", action="store_true")
    ap.add_argument("--no-time-splits", dest="time_splits", action="store_false",
                    help="skip the reference's time-discretisation runs (TIME_SPLITS, "
                         "STIFF_TIME_SPLITS; svk only: the neo-Hookean tables are not "
                         "time-corrected)")
    ap.add_argument("--periodic-meshes", nargs="*", type=float, default=None,
                    help="meshes of the periodic (long-column) cell; default 2 1.5 1 "
                         "(quick: 3 2)")
    ap.add_argument("--retry-failed", action="store_true",
                    help="re-run FEM cases whose cached run did not converge")
    ap.add_argument("--write-reference", action="store_true")
    ap.add_argument("--reference", default="tests/data/fem_reference.json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    set_smp_law(args.smp_law)
    args.out = args.out or results_path("rom_vs_fem")
    if args.write_reference and SMP_LAW != "svk":
        ap.error("--write-reference writes the test reference of the default law (svk)")
    cases = args.cases or list(QUICK_CASES if args.quick else CASES)
    meshes = tuple(args.meshes) if args.meshes else None
    if args.time_study:
        res = time_study(args)
        Path(args.out).write_text(json.dumps({"time_study": res}, indent=1))
        return
    cache = load_cache(fem_cache_path(args))
    cache = run_fem_cases(args, cache, cases, meshes)
    pmeshes = tuple(args.periodic_meshes or ((3.0, 2.0) if args.quick else (2.0, 1.5, 1.0)))
    bmeshes = (3.0, 2.0) if args.quick else (3.0, 2.0, 1.5)
    todo = [(f"periodic@{h:g}", periodic_column_fem, h) for h in pmeshes]
    todo += [(f"periodic2@{h:g}", periodic_block_fem, h) for h in bmeshes]
    todo += [(f"periodic_d{d:g}@{h:g}", functools.partial(periodic_column_fem, d_mm=d), h)
             for d in PERIODIC_D for h in pmeshes]
    todo += [(f"{name}@{h:g}", fun, h)
             for name, fun, ms in (("long2x16", long_block_interior_fem, LONG_MESHES),
                                   ("longC1x16", long_curl_interior_fem, LONG_CURL_MESHES))
             for h in ms]
    if SMP_LAW == "svk" and not args.quick:
        todo += [(f"long2x16g@{h:g}", functools.partial(long_block_interior_fem, guard_layers=1),
                  h) for h in LONG_GUARD_MESHES]
        todo += [(f"longC1x16g@{h:g}", functools.partial(long_curl_interior_fem, guard_layers=1),
                  h) for h in LONG_CURL_GUARD_MESHES]
    for key, fun, h in todo:
        if key not in cache:
            print(f"FEM {key} ...", flush=True)
            cache[key] = fun(h)
            fem_cache_path(args).write_text(json.dumps(cache, indent=1))
            print(f"  -> {cache[key]}", flush=True)
    if args.fem_only:
        return
    tab = build_tables(cache, cases, meshes, args.quick)
    tab["periodic"] = {"fem": [cache[f"periodic@{h:g}"] for h in pmeshes],
                       "rom": {law: periodic_column_rom(law=law)
                               for law in ("confined", "compliant")}}
    tab["periodic_block"] = {"fem": [cache[f"periodic2@{h:g}"] for h in bmeshes],
                             "rom": {law: periodic_block_rom(law=law)
                                     for law in ("confined", "compliant")}}
    tab["periodic_d"] = {f"{d:g}": {"fem": [cache[f"periodic_d{d:g}@{h:g}"] for h in pmeshes],
                                    "rom": periodic_column_rom(d_mm=d)} for d in PERIODIC_D}
    tab.update(smp_law=SMP_LAW, quick=args.quick, meshes={c: case_meshes(c, meshes, args.quick) for c in cases},
               fem_time_split=args.fem_time_split,
               rom_substeps=ROM_SUBSTEPS, wall_time_s=time.perf_counter() - t0)
    print_tables(tab)
    per = tab["periodic"]
    print("periodic column (d 16 mm, pH 8, 360 K relaxed): FEM strain " + ", ".join(
        f"{100 * r['strain']:.3f} % ({r['mesh_size_mm']:g} mm, mu {r['mu_area']:.4f})"
        for r in per["fem"]) + "; ROM " + ", ".join(
        f"{law} {100 * r['strain']:.3f} % (mu {r['mu_area']:.4f})"
        for law, r in per["rom"].items()))
    pb = tab["periodic_block"]
    print("periodic 2-column block (d 16 / 17 mm, pH 8, 360 K relaxed): FEM " + ", ".join(
        f"{r['deg_per_layer']:.4f} deg/layer, strain {100 * r['strain']:.3f} % "
        f"({r['mesh_size_mm']:g} mm)" for r in pb["fem"]) + "; ROM " + ", ".join(
        f"{law} {r['deg_per_layer']:.4f} deg/layer, {100 * r['strain']:.3f} %"
        for law, r in pb["rom"].items()))
    pd = [tab["periodic_d"][f"{d:g}"] for d in PERIODIC_D]
    dd = PERIODIC_D[1] - PERIODIC_D[0]
    print(f"core-size sensitivity d strain / d d (cores {PERIODIC_D[0]:g} / {PERIODIC_D[1]:g} mm, "
          "1/mm): FEM " + ", ".join(
              f"{(b['strain'] - a['strain']) / dd:.5f} ({a['mesh_size_mm']:g} mm)"
              for a, b in zip(pd[0]["fem"], pd[1]["fem"])) +
          f"; ROM {(pd[1]['rom']['strain'] - pd[0]['rom']['strain']) / dd:.5f}")
    tab["interior_corrected"] = interior_corrected(tab, cache)
    for case, row in tab["interior_corrected"].items():
        print(f"{case}: reference + {row['correction_deg']:.4f} deg (interior to "
              f"{row['to_mesh_mm']:g} mm, estimate): ROM error " + ", ".join(
                  f"{w} {100 * row[w]['err']:+.1f} -> {100 * row[w]['err_corrected']:+.1f} %"
                  for w in PROTO_NAMES))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(tab, indent=1, default=float))
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")
    if args.write_reference:
        write_reference(cache, cases, meshes, args.reference, argv,
                        periodic=[cache[f"periodic@{h:g}"] for h in pmeshes],
                        periodic_d={f"{d:g}": [cache[f"periodic_d{d:g}@{h:g}"] for h in pmeshes]
                                    for d in PERIODIC_D},
                        long_block=long_block_reference(cache), quick=args.quick,
                        neo_hookean=nh_reference(pmeshes))


def nh_reference(pmeshes):
    """The section-law references of the neo-Hookean SMP law (its FEM cache, from
    ``--smp-law neo_hookean``): periodic column and long blocks; None if not run."""
    from .cyclic_interior import reference as cyclic_reference
    p = results_path("rom_vs_fem_fem_cache", "neo_hookean")
    if not p.exists():
        return None
    c = json.loads(p.read_text())
    return {"smp": {"preset": "liu", "strain_law": "neo_hookean"},
            "periodic_column": [c[f"periodic@{h:g}"] for h in pmeshes if f"periodic@{h:g}" in c],
            "long_block": long_block_reference(c),
            "cyclic_interior": cyclic_reference("neo_hookean")}


if __name__ == "__main__":
    main()
