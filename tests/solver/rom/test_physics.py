"""ROM against closed forms: free elongation, small-strain curvature, constant-curvature
arcs, the tip-loaded elastica; planar vs 3D kernels; batch vs single copies."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp
from scipy.optimize import brentq, fsolve

from solver import scenes
from solver.materials import (PAA_PAPER, fig3a_validation, free_swelling_J_of,
                              osmotic_pressure_MPa)
from solver.materials.smp_params import get_smp_preset
from solver.rom import RomModel
from solver.scenes import Cell, Scene

VAL = fig3a_validation(0.1)


def column(Lv, d=16.0, offset=(0.0, 0.0), gel=VAL, smp="pla"):
    """One column of identical cylindrical cores (no asymmetry unless ``offset``)."""
    cells = tuple(Cell(0, j, d, d, offset, offset, zone=0) for j in range(Lv))
    return Scene("custom", cells, 1, Lv, gel=gel, smp=smp, plane="xz")


def gel_stress(lam, pH, gel):
    """Exact confined axial stress (MPa) and tangent from solver.materials (elementwise)."""
    lam0 = free_swelling_J_of(2.0, gel) ** (1 / 3)
    lam = np.asarray(lam, dtype=float)
    J = lam0 ** 3 * lam
    Pi, dPi = np.vectorize(lambda j: osmotic_pressure_MPa(float(j), pH, gel))(J)
    G = gel.shear_modulus_MPa
    return (G / J * (lam0 ** 2 * lam ** 2 - 1) - Pi,
            G * (1 / lam0 + 1 / (lam0 ** 3 * lam ** 2)) - dPi * lam0 ** 3)


def run(model, pH, T=360.0, dt=1e9, F=None):
    st = model.step(pH, T, dt, F)
    assert st.ok, st
    return st


# ------------------------------------------------------------ free elongation
@pytest.mark.parametrize("kernel", ["planar", "3d"])
def test_homogeneous_column_stays_straight_and_elongates_by_the_section_balance(kernel):
    sc = column(10)
    m = RomModel(sc, kernel=kernel, equilibrium=True, newton_tol=1e-13)
    run(m, 6.0)
    E = get_smp_preset("pla").E_inf_MPa          # dt = 1e9 s at 360 K: fully relaxed
    R = 8.0
    Ag, Aw = math.pi * R * R, 400.0 - math.pi * R * R
    lam = brentq(lambda l: float(gel_stress(l, 6.0, VAL)[0]) * Ag + E * (l - 1) * Aw, 0.5, 2.0,
                 xtol=1e-15)
    P = m.node_positions_mm()[0, 0]
    np.testing.assert_allclose(P[:, 0], 0.0, atol=1e-9)
    assert m.bending_angle_deg()[0, 0] < 1e-7
    assert P[-1, 2] == pytest.approx(100.0 * lam, rel=1e-7)
    assert lam > 1.01                                 # it really swelled


# ------------------------------------------------------- small-strain curvature
def test_eccentric_core_curvature_matches_linear_fibre_section():
    """Paper gel (tiny strains): curvature of a column with an off-centre core against
    N = M = 0 of the linearised fibre section, solved as a 2x2 system."""
    off, R, pH = 1.5, 8.0, 4.0
    sc = column(4, 2 * R, (off, 0.0), gel=PAA_PAPER)
    m = RomModel(sc, equilibrium=True, newton_tol=1e-13)
    run(m, pH)
    Ew = get_smp_preset("pla").E_inf_MPa
    s0, Eg = (float(v) for v in gel_stress(1.0, pH, PAA_PAPER))
    Ag = math.pi * R * R
    Sg = Ag * off
    Ig = math.pi * R ** 4 / 4 + Ag * off ** 2
    Aw, Sw, Iw = 400.0 - Ag, -Sg, 20.0 ** 4 / 12 - Ig
    EA, ES, EI = Ew * Aw + Eg * Ag, Ew * Sw + Eg * Sg, Ew * Iw + Eg * Ig
    # fibre strain e = eps - kap x: N = EA eps - ES kap + s0 Ag, M = -(ES eps - EI kap + s0 Sg)
    eps, kap = np.linalg.solve([[EA, -ES], [ES, -EI]], [-s0 * Ag, -s0 * Sg])
    k_model = m.curvature_per_mm()[0, 0, :, 1]
    assert kap < -1e-7          # the swelling +x side lengthens: the tip turns to -x
    np.testing.assert_allclose(k_model, kap, rtol=2e-3)


# -------------------------------------------------- large-rotation constant arc
def _arc_section_solution(off, R, pH, gel, smp):
    """N = M = 0 of the exact nonlinear section (dense polar quadrature of the core)."""
    E = get_smp_preset(smp).E_inf_MPa
    Ag = math.pi * R * R
    Aw, Sw, Iw = 400.0 - Ag, -Ag * off, 20.0 ** 4 / 12 - (math.pi * R ** 4 / 4 + Ag * off ** 2)
    xr, wr = np.polynomial.legendre.leggauss(24)
    rho = 0.5 * (xr + 1) * R * R
    th = (np.arange(96) + 0.5) * 2 * math.pi / 96
    x = off + np.sqrt(rho)[:, None] * np.cos(th)[None, :]
    w = (0.25 * wr * R * R)[:, None] * np.full(96, 2 * math.pi / 96)[None, :]

    def f(v):
        eps, kap = v
        s, _ = gel_stress(1 + eps - kap * x, pH, gel)
        N = (s * w).sum() + E * (Aw * eps - Sw * kap)
        M = -(s * w * x).sum() - E * (Sw * eps - Iw * kap)
        return [N / 1e2, M / 1e3]

    return fsolve(f, [0.01, 1e-3], xtol=1e-14)


def test_constant_curvature_arc_and_convergence_order():
    off, R, pH, smp = 2.0, 8.0, 5.0, "qi"
    Lv = 40
    eps, kap = _arc_section_solution(off, R, pH, VAL, smp)
    Lz = Lv * 10.0
    assert abs(kap) * Lz > 0.9                 # genuinely large rotation (> 50 deg)
    ref = (1 + eps) / kap * np.array([1 - math.cos(kap * Lz), math.sin(kap * Lz)])
    errs = []
    for epu in (1, 2, 4):
        m = RomModel(column(Lv, 2 * R, (off, 0.0), smp=smp), elements_per_unit=epu,
                     equilibrium=True, rule="compact5", newton_tol=1e-13)
        run(m, pH)
        tip = m.tip_position_mm()[0, 0][[0, 2]]
        errs.append(np.linalg.norm(tip - ref) / np.linalg.norm(ref))
    assert errs[0] < 1e-3
    order = [math.log2(errs[0] / errs[1]), math.log2(errs[1] / errs[2])]
    assert all(1.7 < o < 2.3 for o in order), (errs, order)


# ---------------------------------------------------------- tip-loaded elastica
@pytest.mark.parametrize("kernel", ["planar", "3d"])
def test_tip_force_cantilever_matches_elastica(kernel):
    Lv, R = 40, 8.0
    sc = column(Lv, 2 * R, gel=PAA_PAPER)
    E = get_smp_preset("pla").E_inf_MPa
    Eg = float(gel_stress(1.0, 2.0, PAA_PAPER)[1])
    Ig = math.pi * R ** 4 / 4
    EI = E * (20.0 ** 4 / 12 - Ig) + Eg * Ig
    L = Lv * 10.0
    P = 2.0 * EI / L ** 2                         # P L^2 / EI = 2: large deflection
    m = RomModel(sc, kernel=kernel, elements_per_unit=2, equilibrium=True)
    run(m, 2.0, F=(P, 0.0, 0.0))
    tip = m.tip_position_mm()[0, 0]

    def ode(s, y):                                # y = (theta, theta')
        return np.vstack([y[1], -P / EI * np.cos(y[0])])

    s = np.linspace(0, L, 201)
    sol = solve_bvp(ode, lambda a, b: np.array([a[0], b[1]]), s,
                    np.vstack([0.5 * s / L, np.full_like(s, 0.5 / L)]), tol=1e-10)
    th = sol.sol(s)[0]
    x_ref = np.trapezoid(np.sin(th), s)
    z_ref = np.trapezoid(np.cos(th), s)
    assert x_ref > 0.3 * L
    assert tip[0] == pytest.approx(x_ref, rel=1e-2)
    assert tip[2] == pytest.approx(z_ref, rel=1e-2)


# ------------------------------------------------------------ kernels, batches
def test_planar_and_3d_kernels_agree():
    for sc in (scenes.bending_block(3, 6, 0.5, gel=VAL), scenes.ring(8, 1.0, gel=VAL)):
        out = []
        for kernel in ("planar", "3d"):
            m = RomModel(sc, kernel=kernel, equilibrium=True, newton_tol=1e-13)
            for pH, T in ((5.0, 360.0), (8.0, 360.0), (8.0, 295.0), (3.0, 295.0)):
                run(m, pH, T, 600.0)
            out.append(m.centerline_mm()[0])
        assert np.abs(out[0]).max() > 10
        np.testing.assert_allclose(out[0], out[1], atol=1e-9)


@pytest.mark.parametrize("kernel", ["planar", "3d"])
def test_batch_step_equals_single_steps(kernel):
    sc = scenes.bending_block(3, 5, 0.5, gel=VAL, zones="column")
    B = 3
    rng = np.random.default_rng(0)
    pH = rng.uniform(2, 8, (4, B, sc.n_zones))
    T = rng.uniform(295, 360, (4, B, sc.n_zones))
    dt = np.array([0.0, 60.0, 3600.0])
    mb = RomModel(sc, batch_size=B, kernel=kernel, tau_gel_s=600.0)
    singles = [RomModel(sc, kernel=kernel, tau_gel_s=600.0) for _ in range(B)]
    for k in range(4):
        assert mb.step(pH[k], T[k], dt).ok
        for b in range(B):
            assert singles[b].step(pH[k, b], T[k, b], dt[b]).ok
    for b in range(B):
        np.testing.assert_array_equal(mb.node_positions_mm()[b], singles[b].node_positions_mm()[0])
        np.testing.assert_array_equal(mb.gel_effective_pH()[b], singles[b].gel_effective_pH()[0])


def test_active_mask_reset_and_copy_state():
    sc = scenes.bending_block(3, 4, 0.5, gel=VAL)
    m = RomModel(sc, batch_size=3, equilibrium=True)
    st = m.step(7.0, 360.0, 600.0, active=[True, False, True])
    assert st.ok
    P = m.node_positions_mm()
    np.testing.assert_array_equal(P[0], P[2])
    assert np.abs(P[1] - P[0]).max() > 1e-3          # copy 1 did not move
    assert m.time_s.tolist() == [600.0, 0.0, 600.0]
    m.copy_state(0, 1)
    np.testing.assert_array_equal(m.node_positions_mm()[1], P[0])
    m.reset([0])
    assert m.bending_angle_deg()[0, 0] == 0.0 and m.bending_angle_deg()[2, 0] > 0.1
    np.testing.assert_allclose(m.gel_effective_pH()[0], 2.0)
