"""``simulate_fem``: run a scene's protocol through the full 3D FEM -> ``Result``.

Model: the scene's cells meshed as conforming O-grid hexes (``mesh.build_block_mesh``),
gel regions with the Marcombe law on their swollen pH-``ref_pH`` reference, SMP walls
with the Prony/WLF law (history per Gauss point), the whole base face (z = 0, gel and
wall) clamped, the top face free. A scene tip force is spread evenly over the
top-face nodes. Each protocol step is one ``FEMSolver.solve_step`` (pH, T and loads
ramped linearly over the step, automatic cut-back).

Post-processing, shared with the ROM's definitions: the centerline point of layer
interface j is the reference-area-weighted centroid of the deformed interface section
(plane z = j h of the reference); the tip tangent is the normal of the weighted
least-squares plane of the deformed top face (see ``section_centroid``). That plane
includes the gel's free top, whose bulge differs between cores of different size, so
``extras["tip_tangent_perimeter"]`` (and the history column of that name) also gives
the unit vector area of the deformed top face, which depends only on the face's
outer boundary loop: the tilt of the SMP frame's top edge, blind to the gel inside.

``Result.history`` rows (one per completed step): time_s, pH, T_K, bending_angle_deg,
tip_position_mm, tip_tangent and tip_tangent_perimeter (unit, 3), converged, iterations (Newton, incl. failed
attempts), n_cuts, wall_time_s and the solver's t_assembly_s / t_factor_s / t_solve_s.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from .._validate import check_choice, check_int, check_scalar
from ..materials.smp_params import get_smp_preset
from ..result import Result, tip_angle_deg
from ..scenes.protocol import Protocol
from ..scenes.scene import Scene
from .materials import GelAdapter, SMPAdapter
from .mesh import build_block_mesh
from .solver import FEMSolver


def scene_mesh(scene: Scene, mesh_size_mm: float, **counts):
    cells = [dict(column=c.column, layer=c.layer, d_bottom_mm=c.d_bottom_mm,
                  d_top_mm=c.d_top_mm, offset_bottom_mm=c.offset_bottom_mm,
                  offset_top_mm=c.offset_top_mm) for c in scene.cells]
    return build_block_mesh(cells, mesh_size_mm=mesh_size_mm, outer=scene.outer,
                            D_mm=scene.D_mm, h_mm=scene.h_mm, **counts)


def scene_materials(scene: Scene, materials=None):
    """{region id: adapter}: the scene's gel (0) and SMP (1) laws, updated by
    ``materials``."""
    mats = {0: GelAdapter(scene.gel, ref_pH=scene.ref_pH),
            1: SMPAdapter.from_params(get_smp_preset(scene.smp))}
    mats.update(materials or {})
    return mats


def build_solver(scene: Scene, mesh, *, T0_K, element="auto", linear_solver="auto",
                 materials=None):
    """FEMSolver of ``mesh`` with the scene's gel / SMP laws and the base face clamped.
    ``T0_K``: initial temperature, scalar or one value per element (mesh order).
    ``materials``: {region id: adapter} added to (or replacing) regions 0 / 1."""
    sol = FEMSolver.from_mesh(mesh, scene_materials(scene, materials), element=element,
                              linear_solver=linear_solver, T0=T0_K)
    sol.add_dirichlet("base", mesh.bottom)
    return sol


def _face_quads(mesh, z0):
    """Quads (k, 4) of element faces lying in the reference plane z = z0."""
    X = mesh.nodes
    tol = 1e-9 * max(1.0, mesh.h_mm)
    H = mesh.hexes
    out = []
    for face in ((0, 1, 2, 3), (4, 5, 6, 7)):
        q = H[:, face]
        on = np.all(np.abs(X[q, 2] - z0) <= tol, axis=1)
        out.append(q[on])
    q = np.concatenate(out)
    # a shared interior face appears twice (element below and above): keep one
    key = np.sort(q, axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    return q[np.sort(first)]


def plane_weights(X, quads):
    """Nodes of a reference face set and their lumped reference areas (quarter of each
    quad's area per corner): the Lagrangian weights of section averages."""
    p = X[quads]
    a = 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)
    nodes, inv = np.unique(quads.ravel(), return_inverse=True)
    w = np.bincount(inv, weights=np.repeat(0.25 * a, 4), minlength=nodes.size)
    return nodes, w


def section_centroid(x, plane):
    """Reference-area-weighted centroid of a deformed section and the unit normal of its
    weighted least-squares plane (the smallest principal axis of the weighted point
    cloud), oriented along the section's mean area vector.

    Reference weights and a plane fit keep the free top's local gel bulge from tilting
    or shifting the section the way a deformed-area average would."""
    nodes, w, quads = plane
    p = x[nodes]
    c = (w[:, None] * p).sum(0) / w.sum()
    d = p - c
    C = (w[:, None, None] * d[:, :, None] * d[:, None, :]).sum(0)
    _, vec = np.linalg.eigh(C)
    n = vec[:, 0]
    q = x[quads]
    area = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]).sum(0)
    if n @ area < 0:
        n = -n
    return c, n / np.linalg.norm(n)


def perimeter_normal(x, quads):
    """Unit vector area of a deformed quad patch (sum of the quads' area vectors); it
    depends only on the patch's boundary loop (Stokes), not on its interior nodes."""
    q = x[quads]
    a = np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1]).sum(0)
    return a / np.linalg.norm(a)


def simulate_fem(scene: Scene, protocol: Protocol, *, mesh_size_mm: float = 2.0,
                 element="auto", linear_solver: str = "auto", vtu_dir=None,
                 max_cuts: int = 10, verbose: bool = False, substeps: int = 1,
                 **mesh_counts) -> Result:
    """Full-model run of ``protocol`` on ``scene``; see the module docstring.

    ``substeps``: solve each protocol step as this many equal increments (targets and
    dt split linearly; one history row per protocol step). The SMP recursion is exact
    for a strain linear in time within an increment, so under a force (creep) the
    viscoelastic response carries a time-discretisation error when an increment is
    comparable to a_T tau_i: measured on a PLA column at 360 K (a_T tau_1 = 15.5 s),
    a tip force ramped over one 60 s increment rotates it 24 % more than with 16
    increments (one increment sees the strain-ramp modulus E_inf + E_1 g(x) = 356 MPa,
    the force ramp's creep response is 441 MPa); over 3600 s steps (Table 1) the
    difference is 0.3 %. The solver itself only subdivides a step when Newton fails.
    """
    check_scalar("mesh_size_mm", mesh_size_mm, 0.05, 50.0)
    substeps = check_int("substeps", substeps, 1, 100000)
    if scene.fingers:
        raise ValueError("simulate_fem: gripper scenes are ROM-only (model='rom'); the full "
                         "model covers units and blocks")
    t0 = time.perf_counter()
    mesh = scene_mesh(scene, mesh_size_mm, **mesh_counts)
    nz = scene.n_zones
    zc = scene.zone_of_cell()
    # initial temperature per element = the first step's (so step 1 has no T ramp); per
    # zone, not zone 0's value everywhere
    T0 = protocol.steps[0].T_per_zone(nz)[zc][mesh.cell_index]
    sol = build_solver(scene, mesh, T0_K=T0, element=element, linear_solver=linear_solver)
    planes = []
    for j in range(scene.Lv + 1):
        q = _face_quads(mesh, j * scene.h_mm)
        planes.append(plane_weights(mesh.nodes, q) + (q,))
    top = mesh.top
    hist = {k: [] for k in ("time_s", "pH", "T_K", "bending_angle_deg", "tip_position_mm",
                            "tip_tangent", "tip_tangent_perimeter", "converged", "iterations", "n_cuts", "wall_time_s",
                            "t_assembly_s", "t_factor_s", "t_solve_s")}
    converged, message = True, ""
    vtu = Path(vtu_dir) if vtu_dir is not None else None
    if vtu is not None:
        vtu.mkdir(parents=True, exist_ok=True)
        sol.write_vtu(str(vtu / "step_000.vtu"))
    tnow = 0.0
    # targets of the previous step (the start of the first: gel at ref_pH, T0, no load)
    pH_prev = np.full(len(zc), float(scene.ref_pH))
    T_prev = protocol.steps[0].T_per_zone(nz)[zc]
    F_prev = np.zeros(3)
    for k, step in enumerate(protocol.steps, start=1):
        pH_c = step.pH_per_zone(nz)[zc]
        T_c = step.T_per_zone(nz)[zc]
        F = np.asarray(scene.tip_force_N if step.tip_force_N is None else step.tip_force_N,
                       dtype=float)
        st = None
        for i in range(1, substeps + 1):
            a = i / substeps
            loads = np.zeros((mesh.n_nodes, 3))
            loads[top] = (F_prev + a * (F - F_prev)) / len(top)
            si = sol.solve_step(pH_cell=pH_prev + a * (pH_c - pH_prev),
                                T_cell=T_prev + a * (T_c - T_prev),
                                dt=step.duration_s / substeps, loads=loads,
                                max_cuts=max_cuts, verbose=verbose)
            if st is None:
                st = si
            else:
                for f in ("iterations", "n_substeps", "n_cuts", "wall_time_s", "t_assembly_s",
                          "t_factor_s", "t_solve_s"):
                    setattr(st, f, getattr(st, f) + getattr(si, f))
                st.converged, st.message = si.converged, si.message
            if not si.converged:
                break
        if not st.converged:
            converged = False
            message = f"step {k} did not converge: {st.message}"
            break
        pH_prev, T_prev, F_prev = pH_c, T_c, F
        tnow += step.duration_s
        x = sol.deformed_nodes()
        c_tip, n_tip = section_centroid(x, planes[-1])
        hist["time_s"].append(tnow)
        hist["pH"].append(step.pH_per_zone(nz))
        hist["T_K"].append(step.T_per_zone(nz))
        hist["bending_angle_deg"].append(tip_angle_deg(n_tip))
        hist["tip_position_mm"].append(c_tip)
        hist["tip_tangent"].append(n_tip)
        hist["tip_tangent_perimeter"].append(perimeter_normal(x, planes[-1][2]))
        hist["converged"].append(True)
        hist["iterations"].append(st.iterations)
        hist["n_cuts"].append(st.n_cuts)
        hist["wall_time_s"].append(st.wall_time_s)
        hist["t_assembly_s"].append(st.t_assembly_s)
        hist["t_factor_s"].append(st.t_factor_s)
        hist["t_solve_s"].append(st.t_solve_s)
        if vtu is not None:
            sol.write_vtu(str(vtu / f"step_{k:03d}.vtu"))
    x = sol.deformed_nodes()
    cl = np.array([section_centroid(x, q)[0] for q in planes])
    c_tip, n_tip = section_centroid(x, planes[-1])
    return Result(model="fem", bending_angle_deg=tip_angle_deg(n_tip), tip_position_mm=c_tip,
                  centerline_mm=cl, wall_time_s=time.perf_counter() - t0, converged=converged,
                  message=message, history={k: np.array(v) for k, v in hist.items()},
                  extras={"n_nodes": mesh.n_nodes, "n_elements": mesh.n_elements,
                          "n_dofs": 3 * mesh.n_nodes, "mesh_size_mm": mesh_size_mm,
                          "tip_tangent": n_tip,
                          "tip_tangent_perimeter": perimeter_normal(x, planes[-1][2])})
