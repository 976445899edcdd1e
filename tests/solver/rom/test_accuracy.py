"""ROM against the converged full model (tests/data/fem_reference.json).

The reference holds FEM numbers (finest affordable mesh, see the file's command, date
and per-case mesh sizes; written by ``python -m experiments.rom_vs_fem
--write-reference``) for a family of small bending and curling blocks after the
paper's Table 1 and after ``scenes.lock_and_unload``, the bending stiffness ratio
glassy / rubbery and the long-column (periodic) strain. The ROM (``simulate_rom``:
compliant section law, ``end_zones=True`` to measure the tip as the FEM does) runs the
same protocol read as the FEM reads it (ramps, ``ramp=True``).

The FEM's values are its finest mesh's corrected for its time steps (``angle_deg_converged``,
``tip_mm_converged``: Richardson's limit of 4 / 8 / 16 sub-ramps per protocol step,
``rom_vs_fem.time_correction``; +0.5 % after Table 1 and +1.3 % unloaded on the 2 x 2
block; the stiffness ratio likewise from 16 / 32 / 64 increments of its force ramp), the
ROM's need none (its answers move by < 0.1 % from 24 to 96 sub-steps).
Targets: bending angle within 3 % (relative), tip position within 3 % of the FEM's tip
displacement, stiffness ratio within 5 %. A target the ROM does not reach yet is an
``xfail(strict=True)`` with the measured error in its reason: it fails loudly once
fixed (then move it out of KNOWN_MISSES).
"""
from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from solver import scenes
from solver.materials import fig3a_validation
from solver.scenes import Protocol, Step

from ._fem_compare import assert_matches_fem, case_params, make_scene as _make_scene

REF_PATH = Path(__file__).resolve().parents[2] / "data" / "fem_reference.json"
REGEN = "python -m experiments.rom_vs_fem --write-reference"
REF = json.loads(REF_PATH.read_text())       # checked in; a missing file fails collection
GEL = fig3a_validation(0.10)
ANGLE_TOL, TIP_TOL, STIFF_TOL = 0.03, 0.03, 0.05
ROM_SUBSTEPS = 24

#: (case, protocol, quantity) -> measured relative error of the ROM (at the time of
#: writing; ``python -m experiments.end_zone_variants --variants bars`` prints them).
#: Why: the section law is close (long 2 x 16 interior 0.2 % below the FEM's cyclic layer
#: at 0.75 mm, test_interior_rotation_matches_long_block_fem; the curling column's 1.6 %
#: low); the misses are the free top, where the FEM's angle is the least-squares plane of
#: the whole face, gel bulge included. The 2 x 2 block is all end zone: after unloading
#: its face (0.29 deg) is what is left of a 0.40 deg drop, which the ROM's shear-lag end
#: zones (solver/rom/end_zones.py) overstate as they do on every block (B2x4: -0.427
#: against -0.394 deg, experiments/end_zone_linear3d.py), and no reduced variant tried
#: fixes that drop without breaking Table 1 (experiments/end_zone_variants.py). On the
#: curling column the face is the gel-over-wall step seen across the frustum's offset
#: core, which the end zones overstate. The xi_t = 0.5 block after Table 1 and the
#: curling column and the 2 x 2 block's tip after unloading sit at the edge. Session 12
#: made the end zones independent of the sub-step count (their relief modulus at the
#: wall's E_eff, not the step's algorithmic one) and the references time-converged; the
#: step's modulus at 24 sub-steps would leave three of the first six (variant step-tangent).
#: The curling columns' Table 1 miss scales with the core's offset (+0.15 deg of end-zone
#: tilt at xi_d 1 mm, +0.07 at 0.5 mm, where the FEM's face sits 0.03-0.06 deg below the
#: rod); the 2-layer column is end zones only (rod alone +6.7 % after Table 1) and its
#: unloaded face, 0.135 deg, is what is left of a 0.81 deg drop.
#: Stiffness: theta is the frame's rotation (the FEM's wall-only top plane,
#: mesh-converged to 0.4 %; the whole face's is not, experiments/rom_vs_fem.py, STIFF).
KNOWN_MISSES: dict[tuple[str, str, str], float] = {
    ("B2x2", "table1", "angle"): 0.040,
    ("B2x2", "unload", "angle"): 0.124,
    ("B2x2", "unload", "tip"): 0.032,
    ("B2x4t05", "table1", "angle"): 0.031,
    ("C1x4d1", "table1", "angle"): 0.104,
    ("C1x4d1", "unload", "angle"): 0.032,
    ("C1x4d05", "table1", "angle"): 0.103,
    ("C1x2d1", "table1", "angle"): 0.230,
    ("C1x2d1", "table1", "tip"): 0.030,
    ("C1x2d1", "unload", "angle"): 0.626,
    ("C1x2d1", "unload", "tip"): 0.102,
}


def _ref(key):
    """A section of the reference; its absence is a failure, not a skip."""
    v = REF.get(key)
    assert v, f"{key!r} missing from {REF_PATH}: regenerate with {REGEN}"
    return v


def make_scene(spec):
    return _make_scene(spec, GEL, REF["smp"])


@functools.lru_cache(maxsize=None)
def rom_history(case):
    from solver.rom import simulate_rom
    sc = make_scene(REF["cases"][case]["spec"])
    r = simulate_rom(sc, scenes.lock_and_unload(), ramp=True, time_substeps=ROM_SUBSTEPS,
                     end_zones=True)
    assert r.converged, r.message
    return sc, r.history


def _params():
    # a symmetric column does not bend: no angle to compare
    return case_params(REF["cases"], ("table1", "unload"), KNOWN_MISSES,
                       {"angle": ANGLE_TOL, "tip": TIP_TOL}, "experiments/rom_vs_fem.py",
                       skip=lambda c, p, q: q == "angle"
                       and abs(REF["cases"][c][p]["angle_deg"]) < 1e-3)


@pytest.mark.parametrize("case,proto,qty", _params())
def test_rom_matches_fem(case, proto, qty):
    sc, h = rom_history(case)
    assert_matches_fem(sc, h, 6 if proto == "table1" else 7, REF["cases"][case][proto], qty,
                       ANGLE_TOL, TIP_TOL, REGEN)


def _stiffness(T_K, st):
    """ROM stiffness S = F L / theta of the reference's stiffness case at T_K."""
    from solver.rom import simulate_rom
    sc = make_scene(st["spec"])
    f = (st["force_N"], 0.0, 0.0)
    r = simulate_rom(sc, Protocol((Step(pH=2.0, T_K=T_K, duration_s=3600.0, tip_force_N=f),)),
                     ramp=True, time_substeps=ROM_SUBSTEPS, end_zones=True)
    return st["force_N"] * sc.length_mm / math.radians(r.bending_angle_deg)


def _stiff_params():
    out = []
    for st in _ref("stiffness"):
        key = ("stiffness", st["case"], "ratio")
        marks = []
        if key in KNOWN_MISSES:
            marks = [pytest.mark.xfail(strict=True, reason=(
                f"ROM stiffness ratio error {100 * KNOWN_MISSES[key]:.1f} % > 5 % "
                f"(measured)"))]
        out.append(pytest.param(st, marks=marks, id=st["case"]))
    return out


@pytest.mark.parametrize("st", _stiff_params())
def test_bending_stiffness_ratio_glassy_over_rubbery(st):
    """S = F L / theta (Eq. 20, beta = 90 deg) at pH 2, 295 K over 360 K; the FEM's
    theta is the rotation of the frame (its wall-only top plane, see KNOWN_MISSES)."""
    assert "ratio_converged" in st, f"{st['case']}: no time-converged FEM stiffness: {REGEN}"
    ref = st["ratio_converged"]          # corrected for the FEM's time steps, as above
    ratio = _stiffness(295.0, st) / _stiffness(360.0, st)
    err = abs(ratio - ref) / ref
    assert err < STIFF_TOL, (f"S_glassy / S_rubbery ROM {ratio:.2f} FEM {ref:.2f}: "
                             f"{100 * err:.2f} %")


def _smp(law):
    """The reference's SMP with the finite-strain form ``law``: the default "svk" (the
    reference's own), or the one of its section-law block REF["neo_hookean"]."""
    if law == "svk":
        return REF["smp"]
    from solver.materials.smp_params import get_smp_preset
    nh = _ref("neo_hookean")
    return get_smp_preset(nh["smp"]["preset"]).with_(strain_law=nh["smp"]["strain_law"])


def _section_ref(law, key):
    """A section-law reference ("periodic_column", "long_block") of the SMP law ``law``."""
    return _ref(key) if law == "svk" else _ref("neo_hookean")[key]


def _column_strain(d_mm, pH, T_K, smp=None):
    """The ROM's homogeneous column (compliant law) relaxed at pH and T: axial strain."""
    from solver.rom import RomModel
    sc = scenes.bending_block(1, 4, 0.0, d0_mm=d_mm, gel=GEL, smp=smp or REF["smp"])
    m = RomModel(sc, equilibrium=True, section_law="compliant")
    for p in np.linspace(sc.ref_pH, pH, 7)[1:]:
        assert m.step(float(p), T_K, 3600.0).ok
    assert m.step(pH, T_K, 1e6).ok
    return m.tip_position_mm()[0, 0, 2] / sc.length_mm - 1.0


@pytest.mark.parametrize("law", ["svk", "neo_hookean"])
def test_long_column_strain_matches_periodic_fem(law):
    """Section law alone (no end effects): the ROM's homogeneous column against the FEM's
    periodic cell (generalized plane strain), relaxed at pH 8 and 360 K, with either
    finite-strain form of the SMP law (the two differ by ~20 % here)."""
    per = _section_ref(law, "periodic_column")
    fine = min(per, key=lambda r: r["mesh_size_mm"])
    strain = _column_strain(fine["d_mm"], fine["pH"], fine["T_K"], _smp(law))
    spread = max(r["strain"] for r in per) - min(r["strain"] for r in per)
    assert abs(strain - fine["strain"]) < 0.01 * fine["strain"] + spread, (strain, per)


def test_long_column_core_size_sensitivity_matches_periodic_fem():
    """What a row of unequal cores bends by: the homogeneous column's strain change per mm
    of core diameter (cores 15 and 17 mm, relaxed at pH 8, 360 K) within 3 % of the FEM's
    periodic cells' (finest mesh), plus the FEM's own change over its meshes."""
    per = _ref("periodic_column_core_size")
    (d0, a), (d1, b) = sorted((float(d), runs) for d, runs in per.items())
    pairs = sorted(zip(a, b), key=lambda ab: ab[0]["mesh_size_mm"])
    fem = [(y["strain"] - x["strain"]) / (d1 - d0) for x, y in pairs]
    rom = (_column_strain(d1, pairs[0][1]["pH"], pairs[0][1]["T_K"]) -
           _column_strain(d0, pairs[0][0]["pH"], pairs[0][0]["T_K"])) / (d1 - d0)
    spread = max(fem) - min(fem)
    assert abs(rom - fem[0]) < ANGLE_TOL * abs(fem[0]) + spread, (rom, fem)


@pytest.mark.parametrize("Lh", [1, 2])
def test_section_bending_stiffness_glassy_and_rubbery_matches_cyclic_fem(Lh):
    """The section's bending stiffness EI at pH 2, 295 K and 360 K (1 h under a ramped
    load), the FEM's cyclic layer under a moment (``cyclic_interior --stiffness``,
    finest mesh) against the ROM's mid-height section of a 16-layer column under a tip
    force (EI = M / curvature): each within 3 %, their ratio within 5 % (the issue's
    stiffness target at section level; measured 0.1-0.4 %)."""
    from solver.rom import RomModel
    cyc = (REF.get("cyclic_interior") or {}).get("section_stiffness", {})
    runs = cyc.get(f"{Lh}x16")
    assert runs, f"no section-stiffness runs of {Lh}x16 in {REF_PATH}"
    sc = scenes.bending_block(Lh, 16, 1.0, gel=GEL, smp=REF["smp"])
    EI = {}
    for T in (295.0, 360.0):
        fem = min((r for r in runs if r["T_K"] == T), key=lambda r: r["mesh_size_mm"])
        m = RomModel(sc, equilibrium=True, section_law="compliant")
        assert m.step(sc.ref_pH, T, 0.0).ok
        F = 0.125
        assert m.step(sc.ref_pH, T, 3600.0, tip_force_N=(F, 0.0, 0.0)).ok
        g = m.sec.n_el // 2
        x = m.node_positions_mm()[0, 0]
        rom = F * (x[-1, 2] - 0.5 * (x[g, 2] + x[g + 1, 2])) / abs(m.curvature_per_mm()[0, 0, g, 1])
        assert abs(rom / fem["EI_Nmm2"] - 1.0) < ANGLE_TOL, (T, rom, fem["EI_Nmm2"])
        EI[T] = (rom, fem["EI_Nmm2"])
    ratio_rom, ratio_fem = EI[295.0][0] / EI[360.0][0], EI[295.0][1] / EI[360.0][1]
    assert abs(ratio_rom / ratio_fem - 1.0) < STIFF_TOL, (ratio_rom, ratio_fem)


def _interior_rotation(reference_lever_arms=False, smp=None):
    """The ROM's interior rotation (deg/layer) of the 2 x 8 block (16 / 17 mm cores)
    relaxed at pH 8, 360 K (as ``experiments.rom_vs_fem.periodic_block_rom``)."""
    from solver.rom import RomModel
    sc = scenes.bending_block(2, 8, 1.0, gel=GEL, smp=smp or REF["smp"])
    m = RomModel(sc, equilibrium=True, section_law="compliant")
    if reference_lever_arms:
        m.pt_cc = m.pt_cc.copy()
        m.pt_cc[:, 4:8] = 0.0     # lever arms at the reference positions (mu = 1)
    for p in np.linspace(sc.ref_pH, 8.0, 7)[1:]:
        assert m.step(float(p), 360.0, 3600.0).ok
    assert m.step(8.0, 360.0, 1e6).ok
    return math.degrees(-m.curvature_per_mm()[0, 0, 8, 1] * sc.h_mm)


def _rom_interior(sc, elements_per_unit=4, unload=False):
    """The ROM's interior rotation (deg/layer, toward the bending) of a long column ``sc``
    on the FEM runs' load history, Table 1's steps 1-6 (1 h each, pH 3 ... 8 at 360 K) as
    4 sub-ramps each (``experiments.cyclic_interior``): the turn between the chords of
    its two middle units. ``unload``: go on through the cooling to 295 K (pH 8) and the
    unloading to pH 2 (``scenes.lock_and_unload``, 4 ramps each) and return the rotations
    after the actuation, the cooling and the unloading."""
    from solver.rom import RomModel
    m = RomModel(sc, equilibrium=True, section_law="compliant",
                 elements_per_unit=elements_per_unit)
    split = 4
    e, j = elements_per_unit, sc.Lv // 2

    def rot():
        d = np.diff(m.node_positions_mm()[0, 0], axis=0)
        ang = np.degrees(np.arctan2(d[:, 1 if sc.kind == "curling" else 0], d[:, 2]))
        return float(-(ang[j * e:(j + 1) * e].mean() - ang[(j - 1) * e:j * e].mean()))

    for p in np.linspace(sc.ref_pH, 8.0, 6 * split + 1)[1:]:
        assert m.step(float(p), 360.0, 3600.0 / split).ok
    if not unload:
        return rot()
    out = [rot()]
    for T in np.linspace(360.0, 295.0, split + 1)[1:]:
        assert m.step(8.0, float(T), 3600.0 / split).ok
    out.append(rot())
    for p in np.linspace(8.0, 2.0, split + 1)[1:]:
        assert m.step(float(p), 295.0, 3600.0 / split).ok
    out.append(rot())
    return out


def _cyclic_ref(law, case):
    """The FEM's interior of ``case`` ("2x16", "C1x16") from one cyclic-periodic layer
    (``experiments.cyclic_interior``): (finest run, all runs, Richardson estimate)."""
    cyc = (REF.get("cyclic_interior") if law == "svk"
           else _ref("neo_hookean").get("cyclic_interior")) or {}
    e = cyc.get(case) or {}
    assert e.get("runs"), (f"no cyclic-layer runs of {case} ({law}) in {REF_PATH}: run "
                           f"python -m experiments.cyclic_interior, then {REGEN}")
    return min(e["runs"], key=lambda r: r["mesh_size_mm"]), e["runs"], e.get("estimate")


def test_cyclic_layer_reproduces_the_long_blocks_interior():
    """The two FEM readings of a long column's interior agree where both ran: one
    cyclic-periodic layer against the middle layers of the 16-layer blocks (unguarded or
    with the guard on their top layer), same mesh and history."""
    lb = _ref("long_block")
    for case, runs in (("2x16", lb["runs"] + lb.get("guarded_runs", [])),
                       ("C1x16", lb["curl_runs"])):
        _, cyc, _ = _cyclic_ref("svk", case)
        by_mesh = {r["mesh_size_mm"]: r["rot_deg_per_layer"] for r in cyc}
        both = [(by_mesh[r["mesh_size_mm"]], r["rot_deg_per_layer"]) for r in runs
                if r["mesh_size_mm"] in by_mesh]
        assert both, case
        for c, lng in both:
            assert c == pytest.approx(lng, rel=2e-4), (case, c, lng)


@pytest.mark.parametrize("law", ["svk", "neo_hookean"])
def test_interior_rotation_matches_long_block_fem(law):
    """Section law and lever arms without end effects: the rotation rate of the
    sections of a long 2 x 16 block (16 / 17 mm cores, Table 1's actuation) from the FEM
    (one cyclic-periodic layer, finest mesh) against the ROM's on the same history, with
    either finite-strain form of the SMP law. (Against the ROM fully relaxed instead,
    as this test read until session 8, the neo-Hookean law missed by 3.2 %: the ROM's
    rotation grows 1.3 / 2 % over a long hold, the FEM's does not.)"""
    fine, runs, est = _cyclic_ref(law, "2x16")
    rom = _rom_interior(scenes.bending_block(2, 16, 1.0, gel=GEL, smp=_smp(law)))
    fem = fine["rot_deg_per_layer"]
    assert abs(rom - fem) < ANGLE_TOL * fem, (rom, fem, est)


@pytest.mark.parametrize("case", ["2t05", "3t05", "C1d1c14"])
def test_interior_rotation_of_other_sections_matches_cyclic_fem(case):
    """The same check on other sections of the family: two and three columns with
    xi_t = 0.5 (16 / 16.5 / 17 mm cores) and a curling column of 14 mm cores (its wall
    twice as thick as the 16 mm column's thinnest); the FEM's cyclic layer, finest mesh."""
    var = (REF.get("cyclic_interior") or {}).get("variants", {})
    e = var.get(case)
    assert e and e["runs"], f"no cyclic-layer runs of {case} in {REF_PATH}"
    sp = e["spec"]
    fine = min(e["runs"], key=lambda r: r["mesh_size_mm"])
    if sp["kind"] == "bending":
        sc = scenes.bending_block(sp["Lh"], 16, sp["xi_t"], d0_mm=sp.get("d0", 16.0),
                                  gel=GEL, smp=REF["smp"])
    else:
        sc = scenes.curling_block(16, sp["xi_d"], Lh=sp["Lh"], xi_t_mm=0.0,
                                  d0_mm=sp.get("d0", 16.0), gel=GEL, smp=REF["smp"])
    rom = _rom_interior(sc)
    fem = fine["rot_deg_per_layer"]
    assert abs(rom - fem) < ANGLE_TOL * fem, (rom, fem)


@pytest.mark.parametrize("law", ["svk", "neo_hookean"])
def test_curling_interior_rotation_matches_long_column_fem(law):
    """The same for a long curling column (asymmetric frustum cores, turning toward -y).
    The neo-Hookean law missed by 6.6 % until session 10 placed its wall's Poisson force
    from the exact gel-filled section (``_cell_law``, "Neo-Hookean wall")."""
    fine, runs, est = _cyclic_ref(law, "C1x16")
    rom = _rom_interior(scenes.curling_block(16, 1.0, Lh=1, xi_t_mm=0.0, gel=GEL,
                                             smp=_smp(law)))
    fem = fine["rot_deg_per_layer"]
    assert abs(rom - fem) < ANGLE_TOL * fem, (rom, fem, est)


@pytest.mark.parametrize("case", ["2x16", "C1x16"])
def test_interior_locks_and_unloads_like_the_fem(case):
    """Shape locking in the interior: the sections' rotation after Table 1's cooling
    (pH 8, 295 K) and after unloading to pH 2 at 295 K, over the rotation after the
    actuation, ROM against the FEM's cyclic layer (``lock_and_unload``, finest mesh):
    within 0.5 % (a lost lock would drop the unloaded ratio toward 0; measured FEM /
    ROM at 2 mm: 2 x 16 1.0046 / 1.0040 and 0.9967 / 0.9978). Both at the FEM's 4 steps
    per ramp: converged in time the unloaded ratios are FEM 0.9949 / ROM 1.0007 (2 x 16)
    and 0.9957 / 1.0003 (curling), 0.5-0.6 % apart (the FEM's interior gives back ~0.5 %
    on unloading, the ROM's nothing; experiments/interior_time_steps.py)."""
    _, runs, _ = _cyclic_ref("svk", case)
    unl = (REF.get("cyclic_interior") or {}).get(case, {}).get("unload_runs")
    assert unl, f"no lock_and_unload cyclic runs of {case} in {REF_PATH}"
    fem = min(unl, key=lambda r: r["mesh_size_mm"])["after"]
    sc = (scenes.bending_block(2, 16, 1.0, gel=GEL, smp=REF["smp"]) if case == "2x16" else
          scenes.curling_block(16, 1.0, Lh=1, xi_t_mm=0.0, gel=GEL, smp=REF["smp"]))
    act, locked, unloaded = _rom_interior(sc, unload=True)
    for name, r in (("locked", locked), ("unloaded", unloaded)):
        f = fem[name] / fem["actuated"]
        assert abs(r / act - f) < 0.005, (name, r / act, f)


def test_lever_arms_follow_the_frame_lateral_stretch():
    """The ROM's interior rotation is its reference-fibre curvature over the section's
    lateral stretch; the FEM's long block shows that stretch (area-weighted least-squares
    slope dx/dX of its sections): without it the ROM's rotation would be ~13 % high."""
    lb = _ref("long_block")
    fine = min(lb["runs"], key=lambda r: r["mesh_size_mm"])
    k_ref = _interior_rotation(reference_lever_arms=True)
    assert k_ref / _interior_rotation() == pytest.approx(fine["lateral_slope"], rel=0.01)


# --------------------------------------------- consistency of the compliant law itself


@pytest.mark.parametrize("law", ["svk", "neo_hookean"])
def test_cell_point_tangent_is_derivative_and_table_matches_exact(law):
    from solver.materials.gel_params import MOLAR_TO_X
    from solver.rom._cell_law import gel_cell_point
    from solver.rom._gel_fiber import ph_weights
    from solver.rom.gel_tables import gel_tables, pi_tables
    from solver.rom.wall_modes import row_constants_nonlinear
    gp = gel_tables(GEL, 2.0)[0]
    PI, PIv = pi_tables(GEL, 2.0)
    from solver.rom._wall_law import LAWS
    c = row_constants_nonlinear([(16.0, 0.0, 0.0)], 20.0, "square", 0.35, law)[0]
    nhc = np.ascontiguousarray(c[15:22])
    for pH, lam, Et, C0 in ((8.0, 1.11, 10.0, 0.0), (5.3, 1.04, 400.0, 1.5), (3.0, 0.99, 1500.0, -2.0)):
        w = np.zeros(4)
        i0 = ph_weights(pH, gp[8], gp[9], PI.shape[0], w)
        xH = MOLAR_TO_X * 10 ** -pH

        def f(l, table=True):
            return gel_cell_point(l, 0.1, c[1], c[2], c[3], c[4], Et, C0, gp, i0, w[0], w[1],
                                  w[2], w[3], PI, PIv, table, xH, 0.35, LAWS[law], nhc)
        ok, s, gam, P, k, *_ = f(lam)
        assert ok
        h = 1e-6
        fd = (f(lam + h)[3] - f(lam - h)[3]) / (2 * h)
        assert k == pytest.approx(fd, rel=1e-5, abs=1e-6)
        assert f(lam, False)[3] == pytest.approx(P, rel=1e-8, abs=1e-9)


def test_ring_wall_mode_is_the_lame_cylinder():
    """Linear hoop stiffness of a ring: k11 = 4 / kappa, kappa the plane-strain hole
    compliance 2 (1 + nu) ((1 - 2 nu) a^2 + b^2) / (b^2 - a^2) of a thick cylinder."""
    from solver.rom.wall_modes import solve_row
    a, b, nu = 8.0, 10.0, 0.35
    k11 = solve_row([(2 * a, 0.0, 0.0)], 2 * b, "circle", nu)[0, 2]
    kappa = 2 * (1 + nu) * ((1 - 2 * nu) * a * a + b * b) / (b * b - a * a)
    assert k11 == pytest.approx(4.0 / kappa, rel=2e-3)


def test_compliant_planar_and_3d_kernels_agree():
    """Both kernels with the compliant law. The St Venant-Kirchhoff wall stress is cubic
    in the fibre strain; the compact wall rules (moment-matched to degree 2) integrate
    its moment differently in 2D and 3D at degree 4: ~1e-6 relative here."""
    from solver.rom import RomModel
    sc = scenes.ring(8, 1.0, gel=GEL)
    out = []
    for kernel in ("planar", "3d"):
        m = RomModel(sc, kernel=kernel, equilibrium=True, newton_tol=1e-13,
                     section_law="compliant")
        for pH, T in ((5.0, 360.0), (8.0, 360.0), (8.0, 295.0), (3.0, 295.0)):
            assert m.step(pH, T, 600.0).ok
        out.append(m.centerline_mm()[0])
    assert np.abs(out[0]).max() > 10
    np.testing.assert_allclose(out[0], out[1], atol=1e-5)
