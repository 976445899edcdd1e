"""The ROM's relaxed interiors against the exact 2D section (``solver.rom.gps_cell``).

Run:  python -m experiments.exact_section [--mesh 96 6 16] [--out FILE.json]

A long prismatic column relaxed at pH 8, 360 K (the ROM: 6 pH steps of 1 h from the
reference pH, then a 1e6 s hold; its middle units' turn) against the exact section in
generalized plane strain (free: zero axial force and moment, along pH 2 -> 8; sections
plane in deformed coordinates, the curved fibres' in-plane load included). Cases
(validation gel Nv 0.10, "liu" SMP, 20 mm square cells, 10 mm layers):

* ``E16.5`` the eccentric cylinder (16.5 mm core 0.25 mm off centre, the curling cell's
  mean section) with the wall's Poisson ratio 0 / 0.2 / 0.35, SVK and neo-Hookean walls;
* ``2x16`` the 2 x 16 block's row (16 / 17 mm cores), bending along x, both walls.

Per case: the exact section's rotation (deg/layer), axial strain, core hole strain and
shift; the same without the curved fibres' load (``GPSCell.body_load`` False, a
diagnostic); the ROM's rotation with and without its core shifts (``core_shift``, the
constants zeroed). Then the bending stiffness EI of the relaxed centred column (16.5 mm
core; ``bending_stiffness``) for both laws at nu 0 and 0.35: it separates an error of
the section's stiffness from one of the eccentric core's driving moment. ~5 min at the
default mesh.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from solver import scenes
from solver.materials import fig3a_validation
from solver.materials.smp_params import get_smp_preset
from solver.rom import RomModel
from solver.rom.gps_cell import GPSCell
from solver.rom.section import CC_SHIFT
from solver.scenes.scene import Cell, Scene

GEL = fig3a_validation(0.10)
H_MM = 10.0
ECC = [(16.5, 0.0, 0.25)]
ROW = [(16.0, 0.0, 0.0), (17.0, 0.0, 0.0)]
CASES = {
    "E16.5 nu 0": dict(cells=ECC, axis=1, nu=0.0, law="svk"),
    "E16.5 nu 0.2": dict(cells=ECC, axis=1, nu=0.2, law="svk"),
    "E16.5": dict(cells=ECC, axis=1, nu=0.35, law="svk"),
    "E16.5 neo-Hookean nu 0": dict(cells=ECC, axis=1, nu=0.0, law="neo_hookean"),
    "E16.5 neo-Hookean nu 0.2": dict(cells=ECC, axis=1, nu=0.2, law="neo_hookean"),
    "E16.5 neo-Hookean": dict(cells=ECC, axis=1, nu=0.35, law="neo_hookean"),
    "2x16": dict(cells=ROW, axis=0, nu=0.35, law="svk"),
    "2x16 neo-Hookean": dict(cells=ROW, axis=0, nu=0.35, law="neo_hookean"),
}
#: bending stiffness of the relaxed centred column (``bending_stiffness``)
CENTRED = [(16.5, 0.0, 0.0)]
EI_CASES = {f"C16.5 {law} nu {nu:g}": dict(cells=CENTRED, axis=1, nu=nu, law=law)
            for law in ("svk", "neo_hookean") for nu in (0.0, 0.35)}
EI_MOMENT_NMM = 10.0
EI_TIP_FORCE_N = 0.05


def _smp(nu, law):
    return get_smp_preset("liu").with_(nu=nu, strain_law=law)


def _spec(case):
    return CASES[case] if case in CASES else EI_CASES[case]


def _section(case, mesh):
    """The case's exact section (``gps_cell``) on ``mesh`` (rays around each hole, wall
    elements across, disc rings), at the reference state."""
    c = _spec(case)
    return GPSCell(c["cells"], 20.0, "square", GEL, 2.0, _smp(c["nu"], c["law"]).E_inf_MPa,
                   c["nu"], axis=c["axis"], N=mesh[0], n_r=mesh[1], n_disc=mesh[2],
                   wall_law=c["law"])


def exact(case, mesh, body_load=True):
    g = _section(case, mesh)
    g.body_load = body_load
    _, lam, k, m = g.path(8.0, 12)[-1]
    return dict(rot_deg_per_layer=abs(math.degrees(k * H_MM)), strain=lam - 1.0,
                hole_strain=[mi["s"] for mi in m],
                shift_mm=[mi["shift"].tolist() for mi in m])


def _scene(case):
    c = _spec(case)
    smp = _smp(c["nu"], c["law"])
    if c["cells"] is ROW:
        return scenes.bending_block(2, 16, 1.0, gel=GEL, smp=smp)
    d, ox, oy = c["cells"][0]
    cells = tuple(Cell(0, j, d, d, (ox, oy), (ox, oy), zone=j) for j in range(16))
    return Scene("curling", cells, 1, 16, 20.0, H_MM, "square", GEL, smp, 2.0, plane="yz")


def _relaxed_rom(case, shifts=True):
    """The ROM's long column of the case (4 el/unit) relaxed at pH 8, 360 K: 6 pH steps of
    1 h from the reference pH, then a 1e6 s hold. (model, scene)."""
    sc = _scene(case)
    m = RomModel(sc, equilibrium=True, section_law="compliant", elements_per_unit=4)
    if not shifts:
        m.pt_cc = m.pt_cc.copy()
        m.pt_cc[:, CC_SHIFT] = 0.0
    for p in np.linspace(sc.ref_pH, 8.0, 7)[1:]:
        assert m.step(float(p), 360.0, 3600.0).ok
    assert m.step(8.0, 360.0, 1e6).ok
    return m, sc


def _middle_turn(m, sc, axis):
    """|rotation| (rad) of the column's middle unit toward lateral ``axis``: its elements'
    mean chord angle minus the unit's below."""
    e, j = 4, sc.Lv // 2
    d = np.diff(m.node_positions_mm()[0, 0], axis=0)
    ang = np.arctan2(d[:, axis], d[:, 2])
    return float(abs(ang[j * e:(j + 1) * e].mean() - ang[(j - 1) * e:j * e].mean()))


def rom_relaxed(case, shifts=True):
    """The ROM's relaxed interior rotation (deg/layer) of the case's long column."""
    m, sc = _relaxed_rom(case, shifts)
    return math.degrees(_middle_turn(m, sc, _spec(case)["axis"]))


def bending_stiffness(case, mesh):
    """EI (N mm^2) of the relaxed centred column: the exact section's curvature change
    under a moment increment, and the ROM's mid-column curvature under a small lateral
    tip force (moment F times the deformed arm); both about the relaxed pH 8 state."""
    g = _section(case, mesh)
    g.path(8.0, 12)
    k0 = g.z[g.ndof + 1]
    g.M = EI_MOMENT_NMM
    if not g.solve(8.0):
        raise RuntimeError(f"{case}: the exact section did not converge under the moment")
    ei_exact = EI_MOMENT_NMM / (g.z[g.ndof + 1] - k0)
    m, sc = _relaxed_rom(case)
    assert m.step(8.0, 360.0, 1e6, tip_force_N=np.array([0.0, EI_TIP_FORCE_N, 0.0])).ok
    kappa = _middle_turn(m, sc, 1) / H_MM
    P = m.node_positions_mm()[0, 0]
    ei_rom = EI_TIP_FORCE_N * (P[-1, 2] - P[(sc.Lv // 2) * 4, 2]) / kappa
    return dict(exact=float(ei_exact), rom=float(ei_rom))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", nargs=3, type=int, default=[96, 6, 16],
                    help="rays around each hole, wall elements across, disc rings")
    ap.add_argument("--cases", nargs="*", default=list(CASES))
    ap.add_argument("--out", default="experiments/results/exact_section.json")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows = []
    print(f"{'case':18s} {'exact':>8s} {'no load':>8s} {'strain':>8s} {'shift mm':>9s} "
          f"{'ROM':>8s} {'err %':>6s} {'ROM -sh':>8s} {'err %':>6s}")
    for case in a.cases:
        ex = exact(case, a.mesh)
        nl = exact(case, a.mesh, body_load=False)
        r, r0 = rom_relaxed(case), rom_relaxed(case, shifts=False)
        f = ex["rot_deg_per_layer"]
        sh = ex["shift_mm"][0][CASES[case]["axis"]]
        rows.append(dict(case=case, spec={k: v for k, v in CASES[case].items()}, exact=ex,
                         exact_without_fibre_load=nl, rom=r, rom_without_shifts=r0))
        print(f"{case:18s} {f:8.5f} {nl['rot_deg_per_layer']:8.5f} {ex['strain']:8.5f} "
              f"{sh:9.5f} {r:8.5f} {100 * (r / f - 1):+6.2f} {r0:8.5f} "
              f"{100 * (r0 / f - 1):+6.2f}", flush=True)
    ei = {}
    for case in EI_CASES:
        ei[case] = bending_stiffness(case, a.mesh)
        print(f"{case:24s} EI exact {ei[case]['exact']:9.0f} ROM {ei[case]['rom']:9.0f} "
              f"N mm^2 ({100 * (ei[case]['rom'] / ei[case]['exact'] - 1):+.2f} %)", flush=True)
    out = dict(command="python -m experiments.exact_section" +
               ("" if a.mesh == [96, 6, 16] else " --mesh " + " ".join(map(str, a.mesh))),
               mesh=a.mesh, rows=rows, bending_stiffness=ei,
               wall_time_s=time.perf_counter() - t0)
    Path(a.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {a.out} in {out['wall_time_s']:.0f} s")


if __name__ == "__main__":
    main()
