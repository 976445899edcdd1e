"""Confined gel fibres: the tabulated law against the exact Donnan kernel."""
import numpy as np
import pytest

from solver.materials import PAA_PAPER, fig3a_validation, osmotic_pressure_MPa
from solver.materials.gel import free_swelling_J_of
from solver.rom import _gel_fiber as gf
from solver.rom.gel_tables import confined_stress, gel_tables

SETS = [PAA_PAPER, fig3a_validation(0.1)]


@pytest.mark.parametrize("params", SETS)
def test_table_matches_exact_kernel(params):
    rng = np.random.default_rng(0)
    lam = rng.uniform(0.7, 1.6, 4000)
    pH = rng.uniform(0.0, 14.0, 4000)
    s, ds, nb = confined_stress(lam, pH, params)
    se, dse, nbe = confined_stress(lam, pH, params, exact=True)
    assert nb == 0 and nbe == 0
    scale = np.abs(se).max()
    assert np.abs(s - se).max() < 1e-6 * scale
    assert np.abs(ds - dse).max() < 1e-5 * np.abs(dse).max()


@pytest.mark.parametrize("params", SETS)
def test_reference_is_stress_free_and_formula_matches_materials(params):
    s, _, _ = confined_stress([1.0], [2.0], params)
    assert abs(s[0]) < 1e-9 * params.shear_modulus_MPa
    # sigma_zz = G/J (lam0^2 lam^2 - 1) - Pi(J) at J = lam0^3 lam, via solver.materials
    lam0 = free_swelling_J_of(2.0, params) ** (1 / 3)
    for lam, pH in [(1.05, 6.0), (0.97, 8.0), (1.2, 4.5)]:
        J = lam0 ** 3 * lam
        Pi, _ = osmotic_pressure_MPa(J, pH, params)
        ref = params.shear_modulus_MPa / J * (lam0 ** 2 * lam ** 2 - 1.0) - Pi
        s, _, _ = confined_stress([lam], [pH], params, exact=True)
        assert s[0] == pytest.approx(ref, rel=1e-12, abs=1e-15)


def test_tangent_is_derivative_of_the_tabulated_stress():
    lam = np.linspace(0.8, 1.4, 61)
    h = 1e-6
    for pH in (3.37, 6.0, 7.91):
        s, ds, _ = confined_stress(lam, pH, fig3a_validation(0.1))
        sp, _, _ = confined_stress(lam + h, pH, fig3a_validation(0.1))
        sm, _, _ = confined_stress(lam - h, pH, fig3a_validation(0.1))
        np.testing.assert_allclose(ds, (sp - sm) / (2 * h), rtol=1e-6, atol=1e-9)


def test_free_swelling_table_and_inverse():
    gp, P, Pu, lnJ = gel_tables(PAA_PAPER, 2.0)
    ph0, dph = gp[gf.GP_JPH0], gp[gf.GP_JDPH]
    for pH in (2.0, 4.3, 5.55, 8.0):
        v = gf.jfree_ln(pH, ph0, dph, lnJ)
        assert v == pytest.approx(np.log(free_swelling_J_of(pH, PAA_PAPER)), abs=2e-5)
        assert gf.jfree_inv(v, ph0, dph, lnJ) == pytest.approx(pH, abs=1e-9)
