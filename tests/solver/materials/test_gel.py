"""Checks of the pH-gel law against limits and closed forms derived independently here."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from solver.materials import (GelLaw, GelParams, PAA_PAPER, donnan_ratio, fig3a_validation,
                              free_swelling_J_of, free_swelling_stretch, osmotic_pressure_MPa)
from solver.materials.gel_params import MOLAR_TO_X


def _neutral_stretch(Nv, chi):
    """Root of the neutral-gel stress-free condition, solved here with brentq."""
    def h(lam):
        iJ = lam ** -3
        return Nv * (1 / lam - iJ) + math.log1p(-iJ) + iJ + chi * iJ * iJ
    return brentq(h, 1 + 1e-9, 1e3, xtol=1e-14, rtol=1e-14)


@pytest.mark.parametrize("Nv,chi", [(1e-3, 0.1), (0.01, 0.3), (0.1, 0.0)])
def test_f0_reduces_to_neutral_gel(Nv, chi):
    ref = _neutral_stretch(Nv, chi)
    for pH in (0.0, 4.0, 9.0, 14.0):
        lam = free_swelling_stretch(pH, Nv=Nv, chi=chi, f=0.0)
        assert lam == pytest.approx(ref, rel=1e-10)


def test_donnan_fully_dissociated_limit():
    # Ka -> large: every acid group dissociates, xm (r - 1/r) = f/J
    p = GelParams(Ka=1e2)
    J, pH = 40.0, 7.0
    xm = MOLAR_TO_X * (p.salt_molar + 10 ** -pH)
    q = p.f / J / xm
    r_closed = 0.5 * (q + math.sqrt(q * q + 4))
    assert donnan_ratio(J, pH, p) == pytest.approx(r_closed, rel=1e-6)


def test_donnan_high_salt_limit():
    # r -> 1 and v Pi_ion / kT -> (f_eff/J)^2 / (4 xm), f_eff the dissociated fraction
    p = GelParams(salt_molar=1.0)
    J, pH = 30.0, 8.0
    r = donnan_ratio(J, pH, p)
    assert 1.0 < r < 1.01
    xm = MOLAR_TO_X * (1.0 + 10 ** -pH)
    k, xH = MOLAR_TO_X * p.Ka, MOLAR_TO_X * 10 ** -pH
    fe = p.f * k / (k + xH)
    pi_ion_expected = p.kT_over_v_MPa * (fe / J) ** 2 / (4 * xm)
    pi_sol = -p.kT_over_v_MPa * (math.log1p(-1 / J) + 1 / J + p.chi / J ** 2)
    Pi, _ = osmotic_pressure_MPa(J, pH, p)
    assert Pi - pi_sol == pytest.approx(pi_ion_expected, rel=1e-3)


def test_donnan_root_satisfies_electroneutrality():
    p = PAA_PAPER
    k = MOLAR_TO_X * p.Ka
    for pH in (0.0, 2.0, 4.3, 8.0, 14.0):
        for J in (1.0001, 5.0, 60.0, 1e4):
            r = donnan_ratio(J, pH, p)
            xH = MOLAR_TO_X * 10 ** -pH
            xm = MOLAR_TO_X * p.salt_molar + xH
            lhs = xm * (r - 1 / r)
            rhs = p.f / J * k / (k + r * xH)
            # r near 1 (pH 0) loses digits in r - 1/r here, not in the solver (it works in ln r)
            assert lhs == pytest.approx(rhs, rel=1e-8)


@pytest.mark.parametrize("pH", [2.0, 5.0, 8.0])
def test_stress_free_at_free_swelling_stretch(pH):
    law = GelLaw(PAA_PAPER, ref_pH=2.0)
    lam = free_swelling_stretch(pH) / law.lam0
    F = np.eye(3)[None] * lam
    S, _D, nbad = law.pk2(F, pH)
    sig, _ = law.cauchy(F, pH)
    P, _A, _ = law.pk1(F, pH)
    G = PAA_PAPER.shear_modulus_MPa
    assert nbad == 0
    for x in (S, sig, P):
        assert np.max(np.abs(x)) < 1e-9 * G
    # and not stress-free at a different stretch
    S2, _, _ = law.pk2(F * 1.01, pH)
    assert np.max(np.abs(S2)) > 1e-4 * G


def _random_F(rng, n, scale=0.15):
    return np.eye(3)[None] + scale * rng.standard_normal((n, 3, 3))


def test_pk2_tangent_matches_finite_differences():
    rng = np.random.default_rng(0)
    law = GelLaw(PAA_PAPER, ref_pH=2.0)
    voigt = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)]
    for F in _random_F(rng, 5):
        # work in C: S(C) with C = F^T F; perturb E symmetric, engineering shear
        C = F.T @ F
        U = np.linalg.cholesky(C).T  # F' = U has C = U^T U
        _S, D, _ = law.pk2(U[None], 6.0)
        Dfd = np.zeros((6, 6))
        for J, (a, b) in enumerate(voigt):
            dE = np.zeros((3, 3))
            h = 1e-6
            if a == b:
                dE[a, a] = h
            else:
                dE[a, b] = dE[b, a] = h / 2   # engineering shear increment h
            Sp = law.pk2(np.linalg.cholesky(C + 2 * dE).T[None], 6.0)[0][0]
            Sm = law.pk2(np.linalg.cholesky(C - 2 * dE).T[None], 6.0)[0][0]
            Dfd[:, J] = (Sp - Sm) / (2 * h)
        assert np.max(np.abs(Dfd - D[0])) < 1e-6 * np.max(np.abs(D[0]))


def test_pk1_tangent_matches_finite_differences():
    rng = np.random.default_rng(1)
    law = GelLaw(fig3a_validation(0.1), ref_pH=3.0)
    F = _random_F(rng, 3)
    _P, A, _ = law.pk1(F, 7.0)
    h = 1e-6
    for q in range(3):
        Afd = np.zeros((3, 3, 3, 3))
        for k in range(3):
            for L in range(3):
                dF = np.zeros((3, 3))
                dF[k, L] = h
                Afd[:, :, k, L] = (law.pk1(F[q:q + 1] + dF, 7.0)[0][0]
                                   - law.pk1(F[q:q + 1] - dF, 7.0)[0][0]) / (2 * h)
        assert np.max(np.abs(Afd - A[q])) < 1e-6 * np.max(np.abs(A[q]))


def test_pk1_pk2_cauchy_consistent():
    rng = np.random.default_rng(2)
    law = GelLaw(PAA_PAPER, ref_pH=2.0)
    F = _random_F(rng, 4)
    P, _, _ = law.pk1(F, 5.0)
    S, _, _ = law.pk2(F, 5.0)
    sig, _ = law.cauchy(F, 5.0)
    idx = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)]
    for q in range(4):
        Sm = np.zeros((3, 3))
        for I, (a, b) in enumerate(idx):
            Sm[a, b] = Sm[b, a] = S[q, I]
        np.testing.assert_allclose(P[q], F[q] @ Sm, rtol=1e-10, atol=1e-14)
        J = np.linalg.det(F[q])
        np.testing.assert_allclose(sig[q], P[q] @ F[q].T / J, rtol=1e-10, atol=1e-14)


def test_pressure_derivative_matches_finite_differences():
    for p in (PAA_PAPER, fig3a_validation(0.06)):
        for pH in (2.0, 4.5, 8.0, 12.0):
            for J in (1.05, 3.0, 40.0, 500.0):
                _, dPi = osmotic_pressure_MPa(J, pH, p)
                h = 1e-6 * J
                fd = (osmotic_pressure_MPa(J + h, pH, p)[0]
                      - osmotic_pressure_MPa(J - h, pH, p)[0]) / (2 * h)
                assert dPi == pytest.approx(fd, rel=1e-6)


def test_swelling_monotone_in_pH_and_decreasing_in_Nv():
    pHs = np.linspace(0, 14, 57)
    for p in (PAA_PAPER, fig3a_validation(0.1)):
        lam = [free_swelling_J_of(x, p) for x in pHs]
        assert np.all(np.diff(lam) >= -1e-12 * lam[0])
        assert lam[-1] > 1.1 * lam[0]
    for pH in (2.0, 6.0, 8.0):
        lams = [free_swelling_stretch(pH, Nv=nv, f=0.35, Ka=10 ** -4.7, salt_molar=0.03)
                for nv in (0.06, 0.10, 0.15)]
        assert lams[0] > lams[1] > lams[2]


def test_paper_set_swelling_magnitude():
    # pH 2 -> 8 raises the free linear stretch by ~20 % with the main set (physics.md sec. 3)
    ratio = free_swelling_stretch(8.0) / free_swelling_stretch(2.0)
    assert 1.15 < ratio < 1.25


@settings(max_examples=200, deadline=None)
@given(pH=st.floats(0, 14), salt=st.floats(1e-6, 1.0),
       J=st.floats(1.0 + 1e-9, 1e4), Nv=st.floats(1e-4, 0.2), f=st.floats(0.0, 1.0))
def test_finite_everywhere(pH, salt, J, Nv, f):
    p = GelParams(Nv=Nv, f=f, salt_molar=salt)
    r = donnan_ratio(J, pH, p)
    Pi, dPi = osmotic_pressure_MPa(J, pH, p)
    assert math.isfinite(r) and r >= 1.0
    assert math.isfinite(Pi) and math.isfinite(dPi)
    lam = free_swelling_J_of(pH, p)
    assert math.isfinite(lam) and lam > 1.0


def test_compressed_below_dry_state_is_flagged_not_nan():
    law = GelLaw(PAA_PAPER, ref_pH=2.0)
    F = np.eye(3)[None] * (0.9 / law.lam0)   # below the dry volume
    S, D, nbad = law.pk2(F, 2.0)
    assert nbad == 1
    assert np.all(np.isfinite(S)) and np.all(np.isfinite(D))


@pytest.mark.parametrize("kwargs,name", [
    (dict(pH=-0.5), "pH"), (dict(pH=14.5), "pH"), (dict(pH=float("nan")), "pH"),
    (dict(pH=7.0, salt_molar=-1e-3), "salt_molar"), (dict(pH=7.0, Nv=0.0), "Nv"),
    (dict(pH=7.0, f=1.5), "f"), (dict(pH=[1.0, 2.0]), "pH"),
])
def test_bad_input_names_parameter(kwargs, name):
    pH = kwargs.pop("pH")
    with pytest.raises(ValueError, match=name):
        free_swelling_stretch(pH, **kwargs)


def test_bad_deformation_gradient_shape():
    law = GelLaw()
    with pytest.raises(ValueError, match="F"):
        law.pk2(np.eye(2), 5.0)
    with pytest.raises(ValueError, match="F"):
        law.pk2(np.full((3, 3), np.nan), 5.0)
    with pytest.raises(ValueError, match="pH"):
        law.pk2(np.eye(3), 15.0)
