"""Where along the block the FEM leaves the ROM's rod, and what tilts its top face.

Run:  python -m experiments.end_zone_planes [--cases B2x2 B2x4 ...] [--all-steps]
                                            [--mesh 1.5/gr3] [--out FILE.json]

Diagnostic of issue 4's remaining misses (the blocks' face angles after Table 1). For each
case the FEM on its reference mesh (``rom_vs_fem.CASES``, the finest of its pair;
``lock_and_unload``, 4 sub-ramps per step) and the ROM (compliant law, end zones, 24
sub-steps as the accuracy tests), after Table 1 and after unloading:

* section planes: the FEM's least-squares plane of every reference plane z (all nodes of
  the section, reference-area weights, as its face) against the ROM rod's tangent at the
  same reference z: where the FEM departs from plane-section kinematics (base, top);
* top planes: the FEM's whole face, its gel-only and its wall-only top (deformed nodes);
* the face plane's estimator: the FEM fits the principal-axis (total least-squares) plane,
  the ROM's end zones a first-moment slope in the rod frame; in the face's own frame
  both are the same, in the scene frame the regression slope is lower by the z-scatter
  over the lateral spread (the gel's bulge), which says which estimator the ROM must mimic;
* the face's tilt decomposed by region (gel / wall of each column) in the face's own
  frame (positive: toward the bending side): each region's first moment, split into the part its mean offset carries at its
  centroid ("means", what ``end_zones``' formula represents) and the rest ("pattern",
  the offset's distribution inside the region);
* the ROM's end zones' change of the angle (face minus rod).

595-726 s for the default cases on the shared dev machine (the curling column's 1 mm
mesh: 461 s of the 595).

``--all-steps`` (session 15) adds the pH 5-8 steps of Table 1. Measured, FEM section
plane minus the ROM's rod at the last layer interface below the top layer (z = L - h),
and the top layer's own excess tilt, i.e. that difference's growth from there to the
face, beside the ROM end zones' tilt over the rod, deg, at pH 5 / 6 / 7 / 8:

* C1x4d1 (``--mesh 1.5/gr3``; ``results/end_zone_planes_steps_C1x4d1.json``):
  * interface z = 30 mm: +0.045 / +0.086 / +0.038 / -0.014;
  * FEM top layer: +0.042 / +0.087 / +0.006 / -0.045;
  * ROM end zones: +0.083 / +0.220 / +0.265 / +0.173.
* B2x8 (3/gr2; ``results/end_zone_planes_steps_B2x8.json``):
  * interface z = 70 mm: +0.012 / +0.034 / +0.002 / -0.039;
  * mid-block z = 40 mm: +0.006 / +0.010 / -0.020 / -0.041;
  * FEM top layer: +0.011 / +0.032 / +0.019 / +0.010;
  * ROM end zones: +0.028 / +0.074 / +0.073 / +0.040.

The end zones tilt the face 2.3-4.1 x as much as the FEM's top layer on the 2 x 8 block
at every pH, and on the curling column from pH 7 on the two have opposite trends. The
block's face is nonetheless within 2.6 % because its FEM interior turns less than the
rod at pH 7-8; some of that is the reference mesh's own interior error (README).
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from experiments import rom_vs_fem as R
from experiments.end_zone_regions import column_regions
from solver import scenes
from solver.fem.simulate import section_centroid

STATES = {6: "table1", 7: "unload"}
#: ``--all-steps``: the last four swelling steps of Table 1 too (pH 5 .. 8 at 360 K)
ALL_STATES = {2: "pH5", 3: "pH6", 4: "pH7", 5: "pH8", **STATES}
CASES = ("B2x2", "B2x4", "B2x8", "B2x4t05", "C1x4d1")
N_SUB = 24            # the accuracy tests' reading (rom_vs_fem's tables use 48)


def _angle(n):
    return math.degrees(math.acos(min(1.0, abs(float(n[2])))))


def fem_states(scene, mesh_spec, states=STATES):
    """FEM run on the mesh entry; (mesh, {state: deformed nodes}, {state: face angle})."""
    h, counts = R.mesh_spec(mesh_spec)
    keep = {}

    def grab(mesh, x):
        keep.setdefault("mesh", mesh)
        keep.setdefault("x", []).append(x.copy())
        return {}
    r = R.fem_run(scene, scenes.lock_and_unload(), h, 4, extra=grab, counts=counts)
    if not r["converged"]:
        raise RuntimeError(f"FEM did not converge: {r['message']}")
    xs = {name: keep["x"][k] for k, name in states.items()}
    return keep["mesh"], xs, {name: r["steps"][k]["angle_deg"] for k, name in states.items()}


def face_analysis(scene, mesh, x):
    """Top planes, estimator comparison and the region decomposition of one state."""
    L, D, Lh = scene.length_mm, scene.D_mm, scene.Lh
    face = R._region_plane(mesh, L)
    c, n = section_centroid(x, face)
    out = dict(face_deg=_angle(n))
    for reg, name in ((0, "gel_only_deg"), (1, "wall_only_deg")):
        out[name] = _angle(section_centroid(x, R._region_plane(mesh, L, reg))[1])
    nodes, w, _ = face
    # the bending plane's lateral axis: the face normal's in-plane direction
    t = np.array([n[0], n[1], 0.0])
    t = t / np.linalg.norm(t) if np.linalg.norm(t) > 1e-12 else np.array([1.0, 0.0, 0.0])
    p = x[nodes] - c
    u0, z0 = p @ t, p[:, 2]
    # (Suu, the lateral spread, also normalises the face-frame moments below: the frames
    # differ by the face's tilt, cos 1.4 deg)
    Suu, Suz, Szz = (w * u0 * u0).sum(), (w * u0 * z0).sum(), (w * z0 * z0).sum()
    out["regression_deg"] = math.degrees(math.atan(abs(Suz) / Suu))
    out["z_scatter_over_lateral_spread"] = float(Szz / Suu)
    # in the face's own frame: lateral u along t rotated with the face, offset v along n
    e_u = t - (t @ n) * n
    e_u /= np.linalg.norm(e_u)
    rows = []
    for (reg, i), (rn, ww) in column_regions(mesh, L, D, Lh).items():
        pr = x[rn] - c
        ur, vr = pr @ e_u, pr @ n
        A = ww.sum()
        mu_, mv = (ww * ur).sum() / A, (ww * vr).sum() / A
        # a region high on the +u side turns the normal toward -u: minus the moment is
        # its tilt toward the bending side
        tot = -(ww * ur * vr).sum() / Suu
        means = -A * mu_ * mv / Suu
        rows.append(dict(region="gel" if reg == 0 else "wall", column=i, area=float(A),
                         mean_u=float(mu_), mean_offset=float(mv),
                         tilt_deg=math.degrees(tot), means_deg=math.degrees(means),
                         pattern_deg=math.degrees(tot - means)))
    out["regions"] = rows
    out["means_total_deg"] = sum(r["means_deg"] for r in rows)
    out["pattern_total_deg"] = sum(r["pattern_deg"] for r in rows)
    return out


def rom_states(scene, states=STATES):
    """ROM (compliant law, end zones): per state the rod's angle at each reference z of
    its nodes, its tip angle and the corrected face angle."""
    def read(k, m, ez):
        t = m._local_nodes()[1][0, 0]
        ang = np.degrees(np.arccos(np.clip(t[:, 2] / np.linalg.norm(t, axis=1), -1, 1)))
        return dict(z=np.linspace(0.0, scene.length_mm, len(ang)), angle=ang,
                    rod_deg=float(m.bending_angle_deg()[0, 0]),
                    face_deg=float(ez.tip()[2]))
    st = R.rom_end_zone_states(scene, scenes.lock_and_unload(), read, tuple(states), N_SUB)
    return {states[k]: v for k, v in st.items()}


def analyse(case, states=STATES, mesh_spec=None):
    """One case on its reference mesh (or ``mesh_spec``) at ``states``."""
    sc = R.make_scene(case)
    mesh_spec = mesh_spec or R.case_meshes(case, None)[-1]
    t0 = time.perf_counter()
    mesh, xs, fem_face = fem_states(sc, mesh_spec, states)
    t_fem = time.perf_counter() - t0
    rom = rom_states(sc, states)
    Z = np.unique(np.round(mesh.nodes[:, 2], 9))
    levels = {z: R._region_plane(mesh, z) for z in Z
              if np.count_nonzero(np.abs(mesh.nodes[:, 2] - z) < 1e-9) > 50}
    res = dict(case=case, mesh=str(mesh_spec), fem_wall_time_s=t_fem, states={})
    for st, x in xs.items():
        ro = rom[st]
        planes = []
        for z, pl in levels.items():
            a = _angle(section_centroid(x, pl)[1])
            planes.append(dict(z_mm=float(z), fem_deg=a,
                               rom_rod_deg=float(np.interp(z, ro["z"], ro["angle"]))))
        fa = face_analysis(sc, mesh, x)
        res["states"][st] = dict(section_planes=planes, face=fa, fem_face_deg=fem_face[st],
                                 rom={k: v for k, v in ro.items() if k not in ("z", "angle")})
    return res


def report(res):
    print(f"== {res['case']} (FEM {res['mesh']}, {res['fem_wall_time_s']:.0f} s)")
    for st, s in res["states"].items():
        ro, fa = s["rom"], s["face"]
        print(f"  {st}: FEM face {s['fem_face_deg']:.4f} (gel-only {fa['gel_only_deg']:.4f}, "
              f"wall-only {fa['wall_only_deg']:.4f}, scene-frame regression "
              f"{fa['regression_deg']:.4f}, Szz/Suu {fa['z_scatter_over_lateral_spread']:.4f})"
              f" | ROM rod {ro['rod_deg']:.4f} -> face {ro['face_deg']:.4f} (end zones "
              f"{ro['face_deg'] - ro['rod_deg']:+.4f})")
        print("    section planes, FEM - ROM rod (deg): " + " ".join(
            f"z{p['z_mm']:g}:{p['fem_deg'] - p['rom_rod_deg']:+.4f}" for p in s["section_planes"]))
        print(f"    face tilt by region (face frame, deg): means {fa['means_total_deg']:+.4f}, "
              f"pattern {fa['pattern_total_deg']:+.4f}; " + ", ".join(
                  f"{r['region']}{r['column']} {r['means_deg']:+.3f}/{r['pattern_deg']:+.3f}"
                  for r in fa["regions"]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", default=list(CASES))
    ap.add_argument("--all-steps", action="store_true",
                    help="also after the pH 5, 6, 7 and 8 steps of Table 1 (ALL_STATES)")
    ap.add_argument("--mesh", default=None,
                    help="mesh entry for every case (rom_vs_fem.mesh_spec; default: each "
                         "case's reference mesh)")
    ap.add_argument("--out", default="experiments/results/end_zone_planes.json")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows = []
    for case in a.cases:
        rows.append(analyse(case, ALL_STATES if a.all_steps else STATES, a.mesh))
        report(rows[-1])
    cmd = "python -m experiments.end_zone_planes" + (
        "" if a.cases == list(CASES) else " --cases " + " ".join(a.cases))
    cmd += (" --all-steps" if a.all_steps else "") + (f" --mesh {a.mesh}" if a.mesh else "")
    Path(a.out).write_text(json.dumps(dict(command=cmd, rows=rows,
                                           wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {a.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
