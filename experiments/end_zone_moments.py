"""Where on the top face the curling columns' end-zone tilt goes wrong: the FEM's face
tilt split exactly into its gel and wall regions' first moments, at every protocol step.

Run:  python -m experiments.end_zone_moments [--cases C1x4d1 C1x4d05 C1x2d1] [--mesh 2]
                                            [--out FILE.json]      (~40 s per case)
      python -m experiments.end_zone_moments --cases B2x4 B2x4t05 --mesh 2.5 \
          --out experiments/results/end_zone_moments_blocks.json     (~2 min)

Two-column blocks are split per column (gel0, wall0, gel1, wall1; each column's hole
centre for its formula lever), single columns into gel and wall.

``experiments/end_zone_regions.py`` showed that the ROM's face formula fed with the
FEM's own region means (the mean gel and wall top offsets from the rod) still misses
the curling column's face after Table 1 (2.108 against the FEM's 1.952 deg, the rod
2.020) while it lands after unloading (1.134 against 1.124). The formula
(``end_zones.EndZones.corrections``) puts both regions' offsets at the hole centre.
Here the FEM's deformed top-face nodes are taken into the rod's top frame (origin the
ROM's tip, z' its tangent, e_a the section axis it tilts along) and the face's
least-squares tilt relative to the rod is split into regions: with dz' the nodes'
offsets along the tangent, a' their coordinate along e_a, a_bar the face's weighted
centroid and S = sum_face w (a' - a_bar)^2,

    tilt_face - tilt_rod = -sum over regions of  M_r / S,  M_r = sum_r w (a' - a_bar) dz',

beside the formula's value for the FEM's region mean, W_r mean_r (a_h - a_bar) / S with
a_h the deformed hole centre (the gel region's centroid), and each region's lever arm
M_r / (W_r mean_r) against a_h - a_bar. In the rod's frame this least-squares tilt
equals the FEM's principal-axis normal (its ``section_centroid``) to 0.003 deg at every
step (``rel_ols_deg`` against ``rel_tls_deg``); measured in the scene frame, vertical
offsets from a plane tilted by 2 deg, it is 0.08 deg (4 %) off at pH 8, which the
earlier region diagnostics did not correct.

Measured (2 mm FEM mesh, 97 s for the three cases; lever arms as fractions of the hole
centre's, after Table 1's pH 3 / 5 / 6 / 7 / 8 at 360 K / after unloading):

| case | gel lever | wall lever |
| --- | --- | --- |
| C1x4d1 | 0.85 / 0.69 / 0.56 / 0.23 / 0.03 / 1.84 | - / 0.51 / 0.41 / 0.25 / 0.19 / 0.24 |
| C1x4d05 | 0.85 / 0.71 / 0.60 / 0.34 / 0.16 / 1.87 | - / 0.90 / 0.65 / 0.43 / 0.34 / 0.39 |
| C1x2d1 | 0.77 / 0.63 / 0.51 / 0.23 / 0.06 / 1.90 | - / 0.62 / 0.46 / 0.26 / 0.17 / 0.21 |

Both of the formula's assumptions fail as the gel swells. The wall's pull-down acts at
a fifth to a half of the hole centre's lever (near the face's centroid: the thin side
is not pulled down most), and the gel's rise loses its moment altogether at pH 8 (its
mean +1.25 mm on C1x4d1, its first moment that of +0.03 mm at the hole centre): the
gel top tilts inside its region against the bending, -0.44 deg of face tilt on C1x4d1
and C1x2d1 alike at pH 8 (-0.19 on C1x4d05: about in proportion to the core's offset),
-0.36 after unloading, where the gel's sinking acts at 1.8-1.9 x the hole centre's
lever. The wall's pattern gives +0.30 / +0.28 back. With the FEM's means the formula
gives +0.072 deg on C1x4d1 after Table 1 where the face has -0.068, and the ROM's own
offsets are 30 % larger than the FEM's means (+1.64 / -1.66 mm against +1.25 / -1.36),
so the ROM's +0.150. Up to pH 6, where the ROM's face is within 5 %, its agreement
is already compensation: formula +0.26 against the face's +0.16 on C1x4d1.
The 2- and 4-layer columns' patterns agree to 2 %: a property of the top layer's
section state (same curvature and gel force), not of the column's length.

The natural split is each region's mean offset at its own centroid plus its own tilt
about that centroid (second table, ``own_tilt_deg``, ``I_over_S``). Both regions'
tops bend less than the rod, in proportion to the rod's top-element curvature kappa
(ROM): the gel's own tilt is -kappa x 14-17 mm and the wall's -kappa x 7-12 mm at
every step from pH 5 on, on all three columns, after unloading too (C1x4d1 at pH 8:
-1.19 and -0.90 deg, kappa 0.078 deg/mm). Weighted by I_r / S (0.37 / 0.62), that is
-1.00 deg of face tilt. The gel-over-wall step seen across the core's offset (means
at their own centroids) gives +0.93 back after Table 1 and nothing after unloading,
where the gel has sunk to the wall's level (+0.06). So the unloaded face drops
relative to the rod (-0.88 deg) because the step vanishes while the un-bending stays;
the gel sinking into its wall at the hole centre is not what drops it. A shear-lag
relief in which each region's own moment falls with N* (zero resultant moment at every
section) would give an own tilt of -kappa f, with f = l tanh(L / l) ~ 9 mm the bars'
length. That is the right sign and order, but short of both measured lengths. The
ROM's step is also 27 % too large (3.30 against 2.60 mm at pH 8, the bars' known split
excess), so the route is a top model with the right step and this un-bending, not a
new lever arm.

The un-bending holds on the two-column blocks too. Their columns' own tilts are large
and opposite (B2x4 at pH 8: +1.2 / -1.9 deg for the gels), but their I_r / S-weighted sum over kappa and sum_r I_r / S (the face's
share held about the regions' own centroids) gives one length, L_eff = -own part /
(kappa sum_r I_r / S):

| case | pH 5 | pH 6 | pH 7 | pH 8 | unloaded |
| --- | --- | --- | --- | --- | --- |
| C1x4d1 | 9.4 | 11.7 | 13.2 | 13.0 | 12.3 |
| C1x4d05 | 10.1 | 12.1 | 13.5 | 13.2 | 12.5 |
| C1x2d1 | 11.6 | 13.1 | 13.6 | 13.0 | 12.3 |
| B2x4 | 8.5 | 9.9 | 10.8 | 10.1 | 10.1 |
| B2x4t05 | - | 10.1 | 10.9 | 10.9 | 11.0 |

(mm, 2 / 2.5 mm meshes). That is about one layer height (h = 10 mm) on every case,
near the bars' shear-lag length (~9 mm). It is consistent with the curvature falling
in the top zone together with the gel force that drives it, which relaxes there. The
ROM's plane-section rod keeps its curvature up to the face. (The split cannot tell a
rigid rotation of the whole top from the regions' own tilts on the blocks, where
71 % of a rigid rotation would show in the means' part.)

Cases of ``rom_vs_fem.CASES`` (validation gel, liu SMP, lock_and_unload protocol, 4
FEM sub-ramps per step, ROM as in rom_vs_fem with end zones).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from experiments import rom_vs_fem as R
from solver import scenes

DEFAULT_CASES = ("C1x4d1", "C1x4d05", "C1x2d1")


def _sums(mesh, x, regions):
    """Per region: weights' sum W, first moments m (3,) and second moments Mm (3, 3) of
    the deformed face nodes."""
    out = {}
    for name, (nodes, w) in regions.items():
        p = x[nodes]
        out[name] = dict(W=float(w.sum()), m=(w @ p).tolist(),
                         Mm=((w[:, None] * p).T @ p).tolist())
    return out


def fem_moments(scene, mesh_size_mm):
    """FEM run with the top face's region sums at every protocol step."""
    regs = {}

    def extra(mesh, x):
        if not regs:
            z0 = scene.Lv * scene.h_mm
            if scene.Lh == 1:
                for reg, name in ((0, "gel"), (1, "wall")):
                    nodes, w, _ = R._region_plane(mesh, z0, reg)
                    regs[name] = (nodes, w)
            else:                     # per column: gel0, wall0, gel1, ...
                from experiments.end_zone_regions import column_regions
                for (reg, i), v in column_regions(mesh, z0, scene.D_mm, scene.Lh).items():
                    regs[f"{'gel' if reg == 0 else 'wall'}{i}"] = v
        return dict(sums=_sums(mesh, x, regs))
    r = R.fem_run(scene, scenes.lock_and_unload(), mesh_size_mm, 4, extra=extra)
    if not r["converged"]:
        raise RuntimeError(f"FEM did not converge: {r['message']}")
    return r


def rom_planes(scene):
    """ROM per protocol step (0-based, ``simulate_rom``'s on_step): the rod's top point
    and tangent (scene frame, the base zone's translation included), rod and face
    angles, and the end zones' area-weighted mean gel and wall offsets."""
    n_steps = len(scenes.lock_and_unload().steps)

    def read(k, m, ez):
        Rr = m.sec.rod_rot[0]
        tip = m.tip_position_mm()[0, 0] + ez.corrections()[3] * Rr[:, 2]
        t = Rr @ m._local_nodes()[1][0, 0, -1]
        per = ez.cols[0]["per"]
        Ag = sum(c["Ag"] for c in per)
        Aw = sum(c["Aw"] for c in per)
        # the rod's curvature in its top element (tangent angle change over Le)
        tt = m._local_nodes()[1][0, 0, -2:]
        kap = math.acos(min(1.0, float(tt[0] @ tt[1]) / float(np.linalg.norm(tt[0]) *
                                                             np.linalg.norm(tt[1])))) / m.sec.Le
        return dict(tip=tip.tolist(), t=(t / np.linalg.norm(t)).tolist(),
                    kappa_top_deg_per_mm=math.degrees(kap),
                    rod_deg=float(m.bending_angle_deg()[0, 0]), rom_face_deg=float(ez.tip()[2]),
                    rom_dg=float(sum(c["Ag"] * d for c, d in zip(per, ez.dg)) / Ag),
                    rom_dw=float(sum(c["Aw"] * d for c, d in zip(per, ez.dw)) / Aw))
    return R.rom_end_zone_states(scene, scenes.lock_and_unload(), read,
                                 tuple(range(n_steps)))


def rod_frame(t):
    """Orthonormal (e_a, e_b, t): e_a the section axis the rod tilts along (the tangent's
    horizontal part, projected into the section), e_b = t x e_a."""
    t = np.asarray(t, float)
    h = np.array([t[0], t[1], 0.0])
    if np.linalg.norm(h) < 1e-12:
        h = np.array([0.0, 1.0, 0.0])
    ea = h - (h @ t) * t
    ea /= np.linalg.norm(ea)
    return np.column_stack([ea, np.cross(t, ea), t])


def split(sums, rod):
    """The face's tilt relative to the rod in the rod's top frame (module doc): per region
    the offsets' mean and first moment along e_a as slopes (deg), with the formula's
    (mean at the hole centre) beside them; the face's whole OLS and principal-axis
    tilts relative to the rod (deg, positive: more bending)."""
    E = rod_frame(rod["t"])
    o = np.asarray(rod["tip"])
    loc = {}
    for name, s in sums.items():
        W, m, Mm = s["W"], np.asarray(s["m"]), np.asarray(s["Mm"])
        m1 = E.T @ (m - W * o)
        M2 = E.T @ (Mm - np.outer(m, o) - np.outer(o, m) + W * np.outer(o, o)) @ E
        loc[name] = (W, m1, M2)
    W = sum(v[0] for v in loc.values())
    m1 = sum(v[1] for v in loc.values())
    M2 = sum(v[2] for v in loc.values())
    c = m1 / W
    C = M2 / W - np.outer(c, c)          # the face's covariance in the rod frame
    ab = c[0]
    S = W * C[0, 0]
    def hole(name):                  # deformed hole centre of the region's column
        g = loc["gel" + (name[3:] if name.startswith("gel") else name[4:])]
        return g[1][0] / g[0]
    xh = hole("gel" if "gel" in loc else "gel0")
    out = dict(x_bar=ab, x_hole=xh, formula_lever_mm=xh - ab)
    own_part = 0.0
    # the rod tilts along +e_a; a face that tilts more has its z' falling along e_a
    for name, (Wr, mr, Mr) in loc.items():
        xh = hole(name)
        Sdz = mr[2]
        M = Mr[0, 2] - ab * Sdz
        ar = mr[0] / Wr                  # the region's own centroid along e_a
        Ir = Mr[0, 0] - Wr * ar * ar
        out[name] = dict(mean_dz_mm=Sdz / Wr, moment_slope_deg=-math.degrees(M / S),
                         formula_slope_deg=-math.degrees(Sdz * (xh - ab) / S),
                         lever_mm=M / Sdz if Sdz != 0.0 else float("nan"),
                         own_centroid_mm=ar - ab,
                         # the region's own least-squares tilt about its centroid, relative
                         # to the rod (positive: more bending), and its share I_r / S
                         own_tilt_deg=-math.degrees((Mr[0, 2] - ar * Sdz) / Ir),
                         I_over_S=Ir / S)
        own_part += out[name]["own_tilt_deg"] * Ir / S
    bx, by = np.linalg.solve(C[:2, :2], C[:2, 2])
    out["rel_ols_deg"] = -math.degrees(math.atan(bx))
    n = np.linalg.eigh(C)[1][:, 0]
    n = n if n[2] > 0 else -n
    out["rel_tls_deg"] = math.degrees(math.atan2(n[0], n[2]))
    out["rel_tls_b_deg"] = math.degrees(math.atan2(n[1], n[2]))
    # the regions' own tilts weighted by I_r / S, and the rest: their means at their
    # own centroids
    out["own_tilt_part_deg"] = own_part
    out["means_part_deg"] = out["rel_ols_deg"] - own_part
    return out


def analyse(case, mesh_size_mm):
    sc = R.make_scene(case)
    t0 = time.perf_counter()
    fem = fem_moments(sc, mesh_size_mm)
    t_fem = time.perf_counter() - t0
    rom = rom_planes(sc)
    proto = scenes.lock_and_unload()
    rows = []
    for k, (st, f) in enumerate(zip(proto.steps, fem["steps"])):
        sp = split(f["sums"], rom[k])
        rows.append(dict(case=case, step=k + 1, pH=st.pH, T_K=st.T_K, fem_face_deg=f["angle_deg"],
                         rod_deg=rom[k]["rod_deg"], rom_face_deg=rom[k]["rom_face_deg"],
                         rom_dg_mm=rom[k]["rom_dg"], rom_dw_mm=rom[k]["rom_dw"],
                         rom_kappa_top_deg_per_mm=rom[k]["kappa_top_deg_per_mm"], sums=f["sums"],
                         **sp))
    return rows, t_fem


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", default=list(DEFAULT_CASES))
    ap.add_argument("--mesh", type=float, default=2.0)
    ap.add_argument("--out", default="experiments/results/end_zone_moments.json")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows, t_fem = [], {}
    for case in args.cases:
        r, t_fem[case] = analyse(case, args.mesh)
        rows += r
    print("angles deg; rel: face minus rod; gel / wall: mean offset mm, first moment as a "
          "tilt (M/S), the formula's (mean at the hole centre), lever mm")
    print(f"{'case':8s} {'st':>2s} {'pH':>4s} {'T':>4s} {'FEM':>7s} {'rod':>7s} {'ROM':>7s} "
          f"{'relTLS':>7s} {'relOLS':>7s} | {'gel':>6s} {'M/S':>7s} {'form':>7s} {'lever':>6s} | "
          f"{'wall':>6s} {'M/S':>7s} {'form':>7s} {'lever':>6s} | {'x_h':>5s} | ROM dg, dw")
    for r in rows:
        if "gel" not in r:
            continue
        g, w = r["gel"], r["wall"]
        print(f"{r['case']:8s} {r['step']:2d} {r['pH']:4.1f} {r['T_K']:4.0f} "
              f"{r['fem_face_deg']:7.4f} {r['rod_deg']:7.4f} {r['rom_face_deg']:7.4f} "
              f"{r['rel_tls_deg']:7.4f} {r['rel_ols_deg']:7.4f} | "
              f"{g['mean_dz_mm']:6.3f} {g['moment_slope_deg']:7.4f} {g['formula_slope_deg']:7.4f} "
              f"{g['lever_mm']:6.2f} | {w['mean_dz_mm']:6.3f} {w['moment_slope_deg']:7.4f} "
              f"{w['formula_slope_deg']:7.4f} {w['lever_mm']:6.2f} | {r['formula_lever_mm']:5.2f} | "
              f"{r['rom_dg_mm']:.3f}, {r['rom_dw_mm']:.3f}")
    print("own tilts (each region's least-squares tilt about its own centroid, relative to "
          "the rod, deg; negative: less bending), as lengths L = -tilt / kappa (mm, kappa the "
          "ROM rod's top-element curvature), and the face's tilt split into the own tilts' "
          "part and the means' (at their own centroids)")
    for r in rows:
        k = r["rom_kappa_top_deg_per_mm"]
        regs = [n for n in r if n.startswith(("gel", "wall"))]
        parts = " ".join(f"{n} {r[n]['own_tilt_deg']:+.3f} (L {-r[n]['own_tilt_deg'] / k:5.1f}, "
                         f"I/S {r[n]['I_over_S']:.3f})" if k > 0 else n for n in regs)
        print(f"{r['case']:8s} {r['step']:2d} pH {r['pH']:3.1f} T {r['T_K']:3.0f} kappa {k:.4f} | "
              f"{parts} | own {r['own_tilt_part_deg']:+.3f} means {r['means_part_deg']:+.3f} "
              f"rel {r['rel_ols_deg']:+.3f}")
    out = dict(command=" ".join(["python -m experiments.end_zone_moments",
                                 *(sys.argv[1:] if argv is None else argv)]),
               mesh_mm=args.mesh, fem_wall_time_s=t_fem,
               wall_time_s=time.perf_counter() - t0, rows=rows)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(out, f, indent=1)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
