"""Why the ROM's step is quasi-static: the scenes' slowest structural period.

Run:  python -m experiments.inertia_time_scales [--out F.json]      (~10 s)

Issue 4 allows an implicit step "optionally with inertia". Inertia matters only if a
load changes within a few periods of the structure's slowest mode. For each builder's
default-sized scene this prints the first cantilever bending period
    T_1 = 2 pi / omega_1,   omega_1 = 1.875^2 sqrt(EI / (rho A L^4)),
with EI from the SMP wall alone (the ROM's first section's wall fibres about the
section centroid; the gel only adds stiffness, so T_1 is an upper bound) at the rubbery
(E_inf) and glassy (E_0) modulus, and the whole section's mass at rho = 1250 kg/m^3
(PLA; the swollen gel is lighter). Against these stand the fastest stimulus time scales
of the model: the SMP's relaxation at 360 K (a_T tau, ~15 s for the PLA preset) and the
control steps of the envs (600 s); the gel's swelling (R^2 / D ~ 36 h) is far slower.
Inertial forces are then ~(T_1 / t_load)^2 of the elastic ones.
"""
from __future__ import annotations

import argparse
import json
import math

from solver import scenes
from solver.materials.smp_params import get_smp_preset
from solver.materials._smp_kernels import log10_shift
from solver.rom.section import build_sections

RHO_T_PER_MM3 = 1.25e-9            # 1250 kg/m^3 in t/mm^3 (N s^2 / mm^4)

SCENES = {
    "bending_block(3, 20)": lambda: scenes.bending_block(3, 20, 0.5),
    "curling_block(20)": lambda: scenes.curling_block(20, 0.5),
    "ring(40)": lambda: scenes.ring(40),
    "s_shape(20)": lambda: scenes.s_shape(20),
    "elongation_block(4)": lambda: scenes.elongation_block(4),
    "gripper(3), one finger": lambda: scenes.gripper(3),
}


def wall_bending_stiffness(sec, smp_E_MPa):
    """Smaller principal EI (N mm^2) of the first section's wall fibres about their
    centroid, and the section's area (mm^2)."""
    p = slice(sec.pt_off[0], sec.pt_off[1])
    w = sec.pt_ws[p]
    x, y = sec.pt_x[p], sec.pt_y[p]
    xc, yc = (w * x).sum() / w.sum(), (w * y).sum() / w.sum()
    Ixx = (w * (y - yc) ** 2).sum()
    Iyy = (w * (x - xc) ** 2).sum()
    Ixy = (w * (x - xc) * (y - yc)).sum()
    I_min = 0.5 * (Ixx + Iyy) - math.hypot(0.5 * (Ixx - Iyy), Ixy)
    return smp_E_MPa * I_min


def period_s(EI, area_mm2, L_mm):
    return 2.0 * math.pi / (1.875 ** 2 * math.sqrt(EI / (RHO_T_PER_MM3 * area_mm2 * L_mm ** 4)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    rows = []
    print(f"{'scene':24s} {'L mm':>6s} {'A mm2':>7s} {'T1 rubbery s':>13s} "
          f"{'T1 glassy s':>12s} {'a_T tau 360 K s':>16s}")
    for name, make in SCENES.items():
        sc = make()
        smp = get_smp_preset(sc.smp)
        sec = build_sections(sc, 1, "compact", planar=False)
        area = sec.area_mm2                  # one rod's outer section
        L = sc.length_mm
        T_r = period_s(wall_bending_stiffness(sec, smp.E_inf_MPa), area, L)
        T_g = period_s(wall_bending_stiffness(sec, smp.E0_MPa), area, L)
        t_relax = min(smp.prony_tau_s) * 10 ** log10_shift(360.0, smp.Tg_K, smp.C1, smp.C2_K)
        rows.append(dict(scene=name, length_mm=L, area_mm2=area, period_rubbery_s=T_r,
                         period_glassy_s=T_g, relaxation_360K_s=t_relax,
                         inertia_ratio_vs_relaxation=(T_r / t_relax) ** 2))
        print(f"{name:24s} {L:6.0f} {area:7.0f} {T_r:13.4f} {T_g:12.4f} {t_relax:16.1f}")
    worst = max(r["inertia_ratio_vs_relaxation"] for r in rows)
    print(f"largest (T1 / relaxation time)^2: {worst:.1e}")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(rows, f, indent=1)
    return rows


if __name__ == "__main__":
    main()
