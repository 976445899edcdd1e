"""The exact 2D section (``solver.rom.gps_cell``) and the cores' shifts the ROM takes from
it (``solver.rom.core_shift``), against the 3D FEM's cyclic layer and each other.

Case: the eccentric cylinder (16.5 mm core 0.25 mm off centre in a 20 mm frame, the
curling cell's mean section; validation gel, "liu" SMP) relaxed at pH 8, 360 K: the
FEM's cyclic layer after Table 1's actuation and a 1e6 s hold
(``python -m experiments.cyclic_interior --cases E16.5 --meshes 1.5 1 --hold``, in
``tests/data/fem_reference.json`` under cyclic_interior / relaxed).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from solver.materials import fig3a_validation
from solver.rom.gps_cell import GPSCell
from solver.rom.section import CC_SHIFT

REF = json.loads((Path(__file__).resolve().parents[2] / "data" / "fem_reference.json")
                 .read_text())
GEL = fig3a_validation(0.10)
CELL = [(16.5, 0.0, 0.25)]
H_MM = 10.0          # layer height of the column


def _gps(**kw):
    return GPSCell(CELL, 20.0, "square", GEL, 2.0, 10.0, 0.35, **kw)


def _fem_relaxed():
    runs = ((REF.get("cyclic_interior") or {}).get("relaxed") or {}).get("E16.5")
    assert runs, ("no relaxed E16.5 cyclic runs in tests/data/fem_reference.json: run "
                  "python -m experiments.cyclic_interior --cases E16.5 --meshes 1.5 1 --hold")
    return min(runs, key=lambda r: r["mesh_size_mm"])


@pytest.mark.parametrize("law", ["svk", "neo_hookean"])
def test_gps_tangent_is_the_residual_derivative(law):
    """Newton's matrix (incl. the curved fibres' load and the (lam, k) couplings) against
    central differences of the residual, at a random bent, swollen state, with either
    finite-strain form of the wall."""
    c = _gps(N=24, n_r=2, n_disc=4, wall_law=law)
    c._pH = 6.0
    rng = np.random.default_rng(1)
    z = c.z.copy()
    z[:c.ndof] = 0.02 * rng.standard_normal(c.ndof)
    z[c.ndof:] = (1.1, 0.003)
    _, K, nbad = c._system(z)
    assert nbad == 0
    d = 1e-6 * rng.standard_normal(z.size)
    fd = 0.5 * (c._system(z + d, want_K=False)[0] - c._system(z - d, want_K=False)[0])
    assert np.linalg.norm(fd - K @ d) < 1e-6 * np.linalg.norm(fd)
    assert abs(K - K.T).max() < 1e-9 * abs(K).max()


@pytest.fixture(scope="module")
def free_section():
    """The free section (zero force and moment) along pH 2 -> 8: its last state."""
    c = _gps(N=64, n_r=4, n_disc=12)
    p, lam, k, m = c.path(8.0, 12)[-1]
    return c, lam, k, m[0]


def test_gps_section_matches_the_cyclic_fem_relaxed(free_section):
    """Rotation, axial strain, the core's hole strain and its centroid shift of the exact
    2D section against the 3D FEM's cyclic layer (finest, 1 mm; its rotation still rises
    0.9 % from 1.5 mm, the 2D section's converges to ~0.498 deg/layer)."""
    _, lam, k, m = free_section
    fem = _fem_relaxed()
    rot = math.degrees(k * H_MM)
    assert rot == pytest.approx(fem["rot_deg_per_layer"], rel=0.015)
    assert lam - 1.0 == pytest.approx(fem["strain"], rel=0.015)
    cs = fem["core_shift"][0]
    assert m["s"] == pytest.approx(cs["hole_strain"], rel=0.015)
    assert m["shift"][1] == pytest.approx(cs["shift_mm"][1], rel=0.05)
    assert abs(m["shift"][0]) < 0.01 * abs(m["shift"][1])          # symmetric in x


def _eccentric_column():
    from solver.scenes.scene import Cell, Scene
    cells = tuple(Cell(0, j, 16.5, 16.5, (0.0, 0.25), (0.0, 0.25), zone=j) for j in range(16))
    return Scene("curling", cells, 1, 16, 20.0, H_MM, "square", GEL, "liu", 2.0, plane="yz")


def _rom_relaxed(sc, axis, zero_shifts=False):
    """The ROM's long column ``sc`` relaxed like the FEM run (6 pH steps of 1 h, then a
    1e6 s hold at pH 8, 360 K): interior rotation (deg/layer, toward the bending along
    lateral ``axis``) and the middle element's curvature shift of its first core (mm)."""
    from solver.rom import RomModel
    m = RomModel(sc, equilibrium=True, section_law="compliant", elements_per_unit=4)
    if zero_shifts:
        m.pt_cc = m.pt_cc.copy()
        m.pt_cc[:, CC_SHIFT] = 0.0
    for p in np.linspace(sc.ref_pH, 8.0, 7)[1:]:
        assert m.step(float(p), 360.0, 3600.0).ok
    assert m.step(8.0, 360.0, 1e6).ok
    e, j = 4, sc.Lv // 2
    d = np.diff(m.node_positions_mm()[0, 0], axis=0)
    ang = np.degrees(np.arctan2(d[:, axis], d[:, 2]))
    rot = float(-(ang[j * e:(j + 1) * e].mean() - ang[(j - 1) * e:j * e].mean()))
    g = np.flatnonzero(m.sec.pt_wg > 0)
    mid = g[(m.sec.pt_off[j * e] <= g) & (g < m.sec.pt_off[j * e + 1])]
    return rot, float(np.abs(m._cq[0][mid[0], 7:9]).max())


@pytest.fixture(scope="module")
def rom_relaxed():
    sc = _eccentric_column()
    return _rom_relaxed(sc, 1), _rom_relaxed(sc, 1, zero_shifts=True)


def test_rom_curvature_shift_is_the_sections_body_load_shift(free_section, rom_relaxed):
    """The ROM's curvature shift of the core in the relaxed interior against what the
    curved fibres' load alone moves the exact section's core by (its shift with the
    load minus without it, same free state): within 15 %."""
    c, _, _, m = free_section
    c2 = _gps(N=64, n_r=4, n_disc=12)
    c2.body_load = False
    m0 = c2.path(8.0, 12)[-1][3][0]
    gps = m["shift"][1] - m0["shift"][1]
    (_, dk), _ = rom_relaxed
    assert dk == pytest.approx(gps, rel=0.15), (dk, gps)


def test_rom_relaxed_eccentric_interior_matches_the_exact_section(free_section, rom_relaxed):
    """The ROM's relaxed eccentric interior against the exact 2D section: within 1.5 %
    (measured -0.2 % against this mesh's 0.4951 deg/layer, -0.5 % against the converged
    0.4979; 6.1 % low before session 9's core shifts and relaxed gradient)."""
    _, _, k, _ = free_section
    (rot, _), _ = rom_relaxed
    gps = math.degrees(k * H_MM)
    assert rot == pytest.approx(gps, rel=0.015)


def test_core_shifts_turn_the_rom_toward_the_exact_section(free_section, rom_relaxed):
    """Without the shifts the ROM's relaxed eccentric interior is further from the exact
    section (measured 0.4856 / 0.4953 without / with against 0.4951 here)."""
    _, _, k, _ = free_section
    (rot, _), (rot0, _) = rom_relaxed
    gps = math.degrees(k * H_MM)
    assert abs(rot - gps) < 0.5 * abs(rot0 - gps)


def test_rom_relaxed_bending_row_matches_the_exact_section():
    """The same for the 2 x 16 block's row (16 / 17 mm cores, bending along x): within
    3 % (measured +1.3 % against this mesh's 0.3407 deg/layer; the ROM's rotation grows
    1.3 % over the hold where the FEM's cyclic layer does not, see test_accuracy)."""
    from solver import scenes
    c = GPSCell([(16.0, 0.0, 0.0), (17.0, 0.0, 0.0)], 20.0, "square", GEL, 2.0, 10.0, 0.35,
                axis=0, N=64, n_r=4, n_disc=12)
    _, _, k, _ = c.path(8.0, 12)[-1]
    gps = abs(math.degrees(k * H_MM))
    rot, _ = _rom_relaxed(scenes.bending_block(2, 16, 1.0, gel=GEL, smp="liu"), 0)
    assert rot == pytest.approx(gps, rel=0.03)


def test_rom_neo_hookean_interior_follows_the_exact_sections_poisson_trend():
    """Neo-Hookean wall, relaxed eccentric interior at the wall's Poisson ratio 0.2 and
    0.35: the exact section turns more at the larger ratio (0.7133 -> 0.7345 deg/layer on
    this mesh), and so must the ROM (measured 0.7365 -> 0.7527; before session 10 placed
    the NH wall's Poisson force from the exact gel-filled section it fell, 0.7041 ->
    0.7026, and missed by -4.3 % at 0.35); each within 4 % (measured +3.3 / +2.5 %: the
    law-independent remainder, ``_cell_law``, "Neo-Hookean wall")."""
    from solver.materials.smp_params import get_smp_preset
    from solver.scenes.scene import Scene
    exact, rom = [], []
    for nu in (0.2, 0.35):
        c = GPSCell(CELL, 20.0, "square", GEL, 2.0, 10.0, nu, N=64, n_r=4, n_disc=12,
                    wall_law="neo_hookean")
        exact.append(math.degrees(c.path(8.0, 12)[-1][2] * H_MM))
        smp = get_smp_preset("liu").with_(nu=nu, strain_law="neo_hookean")
        col = _eccentric_column()
        sc = Scene("curling", col.cells, 1, 16, 20.0, H_MM, "square", GEL, smp, 2.0,
                   plane="yz")
        rom.append(_rom_relaxed(sc, 1)[0])
    for r, g in zip(rom, exact):
        assert r == pytest.approx(g, rel=0.04), (rom, exact)
    assert rom[1] - rom[0] > 0.5 * (exact[1] - exact[0]) > 0.0, (rom, exact)


# ------------------------------------------------------- a section that stops converging
def _failing_beyond(pH_max):
    """GPSCell.solve that fails above pH_max: a row whose section collapses there."""
    solve = GPSCell.solve

    def patched(self, pH, *a, **kw):
        return False if pH > pH_max else solve(self, pH, *a, **kw)
    return patched


def _row17(core_shift):
    """Core-shift constants of a single 17 mm centred core (validation gel, E 10 MPa)."""
    return core_shift.core_constants([(17.0, 0.0, 0.0)], 20.0, "square", 0.35, GEL, 2.0, 10.0)


def _steps_and_bends(model, min_angle_deg):
    """pH 14 then 8 at 360 K converge, the state stays finite and the block bends."""
    for pH in (14.0, 8.0):
        assert model.step(pH, 360.0, 600.0).ok
    assert np.isfinite(model.node_positions_mm()).all()
    assert model.bending_angle_deg()[0, 0] > min_angle_deg


@pytest.fixture
def fresh_constants():
    from solver.rom import core_shift
    core_shift._cached.cache_clear()
    yield core_shift
    core_shift._cached.cache_clear()       # no patched constants for later tests


def test_gps_path_partial_stops_at_the_failure(monkeypatch):
    monkeypatch.setattr(GPSCell, "solve", _failing_beyond(4.2))
    c = _gps(N=24, n_r=2, n_disc=4)
    with pytest.raises(RuntimeError, match="no convergence at pH 4.2"):
        c.path(8.0, 6, lam=None, k=0.0)
    out = c.path(8.0, 6, lam=None, k=0.0, partial=True)
    pH = [st[0] for st in out]
    assert pH[:2] == [3.0, 4.0] and np.all(np.diff(pH) > 0) and 4.199 < pH[-1] <= 4.2
    assert 4.2 < c.failed_pH < 4.201
    assert c.path(4.0, 2, lam=None, k=0.0, partial=True) and c.failed_pH is None


def test_core_constants_from_a_truncated_path_warn_and_the_model_runs(monkeypatch,
                                                                        fresh_constants):
    """Rows whose 2D section fails before pH 8 (e.g. bending_block(3, Lv, 1.0) with the
    validation gel collapses at pH ~7.4) used to stop RomModel with a RuntimeError; the
    constants now come from the states reached, with a warning."""
    from solver import scenes
    from solver.rom import RomModel
    full = _row17(fresh_constants)
    fresh_constants._cached.cache_clear()
    monkeypatch.setattr(GPSCell, "solve", _failing_beyond(5.5))
    with pytest.warns(UserWarning, match="fails to converge at pH 5.50.*fitted up to pH 5.50"):
        cut = _row17(fresh_constants)
    assert 0.0 < cut[0, 7] < full[0, 7]              # the fit's hole-strain range ends sooner
    with pytest.warns(UserWarning, match="core_shift"):
        m = RomModel(scenes.bending_block(2, 2, 1.0, gel=GEL, smp="liu"),
                     section_law="compliant", equilibrium=True)
    _steps_and_bends(m, 0.1)


def test_core_constants_refuse_a_path_with_too_few_states(monkeypatch, fresh_constants):
    monkeypatch.setattr(GPSCell, "solve", _failing_beyond(3.5))
    with pytest.raises(RuntimeError, match="section_law='confined'"):
        _row17(fresh_constants)


@pytest.mark.slow
def test_a_row_that_collapses_before_pH_8_builds_and_runs():
    """The real case (~35 s): bending_block(3, Lv, 1.0) with the validation gel, whose 2D
    row section fails at pH ~7.4."""
    from solver import scenes
    from solver.rom import RomModel
    with pytest.warns(UserWarning, match="fails to converge at pH 7"):
        m = RomModel(scenes.bending_block(3, 4, 1.0, gel=GEL, smp="liu"),
                     section_law="compliant", equilibrium=True)
    _steps_and_bends(m, 1.0)
