"""SMP law (Prony + WLF): closed forms, the PLA fit, the shape memory cycle, 3D kernel."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solver.materials import _smp_kernels as K
from solver.materials.smp import (SMPLaw, fit_pla_prony, modulus_curve, shift_factor,
                                  simulate_shape_memory_cycle, smp_modulus_MPa)
from solver.materials.smp_params import (PLA_E1_MPA, PLA_E_INF_MPA, PLA_TAU1_S, SMP_PRESETS,
                                         SMPParams, get_smp_preset)

# Two well-separated branches so both the relaxed and the unrelaxed regime are tested.
TWO = SMPParams("two", 334.0, 6.14, 293.0, 20.0, (500.0, 300.0), (2.0, 50.0), nu=0.3)


def _ramp_closed_form(p, t, rate, aT):
    E, tau = np.array(p.prony_E_MPa), np.array(p.prony_tau_s) * aT
    return p.E_inf_MPa * rate * t + np.sum(
        E * tau * rate * (1.0 - np.exp(-t[:, None] / tau)), axis=1)


@pytest.mark.parametrize("T_K", [334.0, 360.0, 300.0])
def test_1d_recursion_exact_for_linear_ramp(T_K):
    law = SMPLaw(TWO)
    rate = 1e-3
    dts = np.random.default_rng(0).uniform(0.05, 8.0, 40)   # uneven steps on purpose
    t = np.cumsum(dts)
    h, hn = np.zeros(2), np.zeros(2)
    eps, sig = 0.0, []
    for dt in dts:
        dxi = law.reduced_time_increment(dt, T_K)
        s, _ = K.prony_update_1d(rate * dt, h, law._E, law._tau, TWO.E_inf_MPa,
                                 eps + rate * dt, dxi, hn)
        h, hn, eps = hn.copy(), h, eps + rate * dt
        sig.append(s)
    ref = _ramp_closed_form(TWO, t, rate, shift_factor(T_K, TWO))
    np.testing.assert_allclose(sig, ref, rtol=1e-11)


def test_1d_tangent_is_derivative():
    h = np.array([3.0, -1.0])
    args = (h, np.array(TWO.prony_E_MPa), np.array(TWO.prony_tau_s), TWO.E_inf_MPa)
    hn = np.zeros(2)
    s0, tan = K.prony_update_1d(0.0, *args, 0.01, 1.7, hn)
    s1, _ = K.prony_update_1d(1e-4, *args, 0.01 + 1e-4, 1.7, hn)
    assert abs((s1 - s0) / 1e-4 - tan) < 1e-9 * tan


def test_g_factor_series_and_closed_form_agree():
    for x in (0.0, 1e-8, 9.99e-4, 1.001e-3, 0.5, 50.0):
        ref = 1.0 if x == 0 else -math.expm1(-x) / x
        assert abs(K.g_factor(x) - ref) <= 1e-15
    assert K.g_factor(1e300) == pytest.approx(1e-300)


@pytest.mark.parametrize("name", sorted(SMP_PRESETS))
def test_shift_factor_is_one_at_Tg(name):
    assert shift_factor(SMP_PRESETS[name].Tg_K, name) == 1.0


def test_wlf_against_hand_values():
    # -C1 (T - Tg) / (C2 + T - Tg) worked by hand:
    # PLA 295 K: 6.14 * 39 / 254 = 0.94275590551;  PLA 360 K: -6.14 * 26 / 319 = -0.50043887147
    # Liu 363 K: -14.8 * 20 / 337.4 = -0.87729697688
    assert math.log10(shift_factor(295.0, "pla")) == pytest.approx(0.94275590551, rel=1e-10)
    assert math.log10(shift_factor(360.0, "pla")) == pytest.approx(-0.50043887147, rel=1e-10)
    assert math.log10(shift_factor(363.0, "liu")) == pytest.approx(-0.87729697688, rel=1e-10)


def test_wlf_clamped_finite_and_monotone_through_singularity():
    T = np.linspace(1.0, 200.0, 4001)      # PLA singular at Tg - C2 = 41 K
    la = np.log10(shift_factor(T, "pla"))
    assert np.all(np.isfinite(la)) and la.max() == 30.0
    assert np.all(np.diff(la) <= 0.0)


def test_pla_modulus_matches_paper_statements():
    assert smp_modulus_MPa(298.0) == pytest.approx(1000.0, rel=0.01)
    assert smp_modulus_MPa(334.0, "pla") == pytest.approx(400.0, rel=0.01)
    assert smp_modulus_MPa(295.0) / smp_modulus_MPa(360.0) == pytest.approx(10.0, rel=0.1)


@pytest.mark.parametrize("name", sorted(SMP_PRESETS))
def test_modulus_decreases_with_T(name):
    E = modulus_curve(name, np.linspace(1.0, 1000.0, 3000))
    assert np.all(np.diff(E) <= 0.0) and E[0] > 5 * E[-1]
    Tg = SMP_PRESETS[name].Tg_K
    assert np.all(np.diff(modulus_curve(name, np.linspace(Tg - 20, Tg + 20, 50))) < 0.0)


def test_refit_reproduces_stored_constants():
    fit = fit_pla_prony()
    assert fit["E_inf_MPa"] == pytest.approx(PLA_E_INF_MPA, rel=1e-9)
    assert fit["prony_E_MPa"][0] == pytest.approx(PLA_E1_MPA, rel=1e-9)
    assert fit["prony_tau_s"][0] == pytest.approx(PLA_TAU1_S, rel=1e-9)


def test_cycle_fixity_and_recovery():
    r = simulate_shape_memory_cycle("pla")
    assert abs(r["fixity"] / r["fixity_theory"] - 1.0) < 0.01
    assert 0.9 < r["fixity_theory"] < 0.95          # 1 - 80.2 / 1169.5
    assert r["recovery"] > 0.95
    free = np.isin(r["step"], ["unload", "hold", "heat", "recover"])
    assert np.max(np.abs(r["stress_MPa"][free])) < 1e-9
    # creep-back emerges during the stress-free hold (it is not imposed)
    assert r["strain_after_hold"] < r["fixity"] * 0.05 - 1e-4   # eps_program = 0.05
    # without time to relax while hot, the shape is not fixed: the check can fail
    quick = simulate_shape_memory_cycle("pla", t_load_s=0.01, t_program_s=0.0, t_cool_s=0.0)
    assert quick["fixity"] < 0.5


def _F_from_green(Ev, R=np.eye(3)):
    Et = np.array([[Ev[0], Ev[3] / 2, Ev[5] / 2],
                   [Ev[3] / 2, Ev[1], Ev[4] / 2],
                   [Ev[5] / 2, Ev[4] / 2, Ev[2]]])
    w, V = np.linalg.eigh(np.eye(3) + 2 * Et)
    return R @ (V * np.sqrt(w)) @ V.T


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    W = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * W + (1 - math.cos(angle)) * W @ W


def test_3d_tangent_against_finite_differences():
    law = SMPLaw(TWO)
    rng = np.random.default_rng(1)
    E_old = rng.normal(0, 0.01, (1, 6))
    h_old = rng.normal(0, 5.0, (1, 2, 6))
    E0 = E_old[0] + rng.normal(0, 0.005, 6)
    R = _rotation([1, 2, 3], 0.7)
    _, D, _, _ = law.pk2(_F_from_green(E0, R)[None], E_old, h_old, 3.0, 340.0)
    fd = np.empty((6, 6))
    step = 1e-6
    for J in range(6):
        Sp = law.pk2(_F_from_green(E0 + step * np.eye(6)[J], R)[None], E_old, h_old, 3.0, 340.0)[0]
        Sm = law.pk2(_F_from_green(E0 - step * np.eye(6)[J], R)[None], E_old, h_old, 3.0, 340.0)[0]
        fd[:, J] = (Sp[0] - Sm[0]) / (2 * step)
    assert np.max(np.abs(fd - D[0])) / np.max(np.abs(D[0])) < 1e-6


def test_3d_rigid_rotation_invariance():
    law = SMPLaw("pla")
    rng = np.random.default_rng(2)
    F = np.eye(3) + rng.normal(0, 0.02, (4, 3, 3))
    E_old, h_old = rng.normal(0, 0.01, (4, 6)), rng.normal(0, 3.0, (4, 1, 6))
    R = _rotation([0.3, -1, 2], 2.1)
    a = law.pk2(F, E_old, h_old, 10.0, 320.0)
    b = law.pk2(R @ F, E_old, h_old, 10.0, 320.0)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-10)
    S, _, _, _ = law.pk2(np.broadcast_to(R, (2, 3, 3)), *law.initial_state(2), 5.0, 320.0)
    assert np.max(np.abs(S)) < 1e-9          # pure rotation from rest: no stress


@pytest.mark.parametrize("T_K", [334.0, 350.0])
def test_3d_uniaxial_relaxation_equals_1d(T_K):
    law, nu = SMPLaw(TWO), TWO.nu
    E_st, h_st = law.initial_state(1)
    h1, h1n, e_old = np.zeros(2), np.zeros(2), 0.0
    # ramp to 1 % over 5 s, then hold: relaxation of both branches
    times = np.concatenate([np.linspace(0.5, 5, 10), np.geomspace(6, 500, 30)])
    t_old = 0.0
    for t in times:
        e = 0.01 * min(t / 5.0, 1.0)
        # lateral Green strains -nu e make D1 E uniaxial, as in the 1D law
        F = np.diag(np.sqrt(1 + 2 * np.array([e, -nu * e, -nu * e])))[None]
        S, _, E_st, h_st = law.pk2(F, E_st, h_st, t - t_old, T_K)
        dxi = law.reduced_time_increment(t - t_old, T_K)
        s1, _ = K.prony_update_1d(e - e_old, h1, law._E, law._tau, TWO.E_inf_MPa, e, dxi, h1n)
        h1, h1n, e_old, t_old = h1n.copy(), h1, e, t
        assert S[0, 0] == pytest.approx(s1, rel=1e-9)
        assert np.max(np.abs(S[0, 1:])) < 1e-9 * abs(s1)


_LAWS = {n: SMPLaw(n) for n in SMP_PRESETS}


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(SMP_PRESETS)),
       st.floats(1.0, 1000.0, exclude_min=True, exclude_max=True),
       st.floats(0.0, 1e12), st.floats(-0.05, 0.05))
def test_outputs_finite(name, T, dt, e):
    law = _LAWS[name]
    F = np.array([[1 + e, 0.3 * e, 0], [0, 1 - 0.5 * e, e], [0.1 * e, 0, 1 + 0.2 * e]])[None]
    h_old = np.full((1, law.n_branches, 6), 7.0)
    for out in law.pk2(F, np.full((1, 6), 0.01), h_old, dt, T):
        assert np.all(np.isfinite(out))
    E = law.modulus(T)
    assert math.isfinite(E) and E > 0
    dxi = law.reduced_time_increment(dt, T)
    s, tan = K.prony_update_1d(e, h_old[0, :, 0], law._E, law._tau, law.params.E_inf_MPa,
                               e, dxi, np.empty(law.n_branches))
    assert math.isfinite(s) and math.isfinite(tan) and tan > 0


@pytest.mark.parametrize("bad", [0.0, -5.0, float("nan"), float("inf")])
def test_bad_temperature_is_rejected(bad):
    with pytest.raises(ValueError, match=r"T_K.*\(0\.0, inf\)"):
        smp_modulus_MPa(bad)
    with pytest.raises(ValueError, match="T_K"):
        SMPLaw("pla").pk2(np.eye(3)[None], *SMPLaw("pla").initial_state(1), 1.0, bad)


def test_bad_inputs_are_rejected():
    law = SMPLaw("pla")
    E_old, h_old = law.initial_state(1)
    with pytest.raises(ValueError, match="F"):
        law.pk2(np.eye(2)[None], E_old, h_old, 1.0, 300.0)
    with pytest.raises(ValueError, match="h_old"):
        law.pk2(np.eye(3)[None], E_old, np.zeros((1, 2, 6)), 1.0, 300.0)
    with pytest.raises(ValueError, match="dt_s"):
        law.pk2(np.eye(3)[None], E_old, h_old, -1.0, 300.0)
    with pytest.raises(ValueError, match="preset"):
        smp_modulus_MPa(300.0, "pmma")
    with pytest.raises(ValueError, match="preset"):
        get_smp_preset(3)
    with pytest.raises(ValueError, match="nu"):
        TWO.with_(nu=0.5)
    with pytest.raises(ValueError, match="T_K"):
        smp_modulus_MPa(np.array([300.0, np.nan]))


# ------------------------------------------------ neo-Hookean finite-strain form
NH_TWO = TWO.with_(strain_law="neo_hookean")


def _nh_uniaxial(lam, nu):
    """Closed form of the unit (E = 1) compressible neo-Hookean law in uniaxial stress:
    the lateral stretch t with S0_xx = mu (1 - 1/t^2) + l ln(t^2 lam) / t^2 = 0, and
    S0_zz = mu (1 - 1/lam^2) + l ln(t^2 lam) / lam^2."""
    from scipy.optimize import brentq
    mu, l = 0.5 / (1 + nu), nu / ((1 + nu) * (1 - 2 * nu))
    t = brentq(lambda t: mu * (t * t - 1) + l * math.log(t * t * lam), 1e-3, 10.0, xtol=1e-15)
    return t, mu * (1 - lam ** -2) + l * math.log(t * t * lam) / lam ** 2


def test_nh_equals_svk_to_first_order_and_not_beyond():
    rng = np.random.default_rng(3)
    G = rng.normal(0, 1, (3, 3, 3))
    d = []
    for a in (1e-3, 1e-4):
        F = np.eye(3) + a * G
        Ss = SMPLaw(TWO).pk2(F, *SMPLaw(TWO).initial_state(3), 3.0, 340.0)[0]
        Sn = SMPLaw(NH_TWO).pk2(F, *SMPLaw(NH_TWO).initial_state(3), 3.0, 340.0)[0]
        d.append(np.abs(Sn - Ss).max() / np.abs(Ss).max())
    assert d[0] < 1e-2 and d[1] < 0.2 * d[0]       # relative difference O(strain)
    F = np.diag([0.9, 0.9, 1.2])[None]
    Ss = SMPLaw(TWO).pk2(F, *SMPLaw(TWO).initial_state(1), 3.0, 340.0)[0]
    Sn = SMPLaw(NH_TWO).pk2(F, *SMPLaw(NH_TWO).initial_state(1), 3.0, 340.0)[0]
    assert abs(Sn[0, 2] - Ss[0, 2]) > 0.05 * abs(Ss[0, 2])  # 20 %: the laws differ


def test_nh_tangent_against_finite_differences():
    law = SMPLaw(NH_TWO)
    rng = np.random.default_rng(4)
    S0_old = rng.normal(0, 0.01, (1, 6))
    h_old = rng.normal(0, 5.0, (1, 2, 6))
    E0 = rng.normal(0, 0.1, 6)
    R = _rotation([1, -2, 0.5], 1.1)
    _, D, _, _ = law.pk2(_F_from_green(E0, R)[None], S0_old, h_old, 3.0, 340.0)
    fd = np.empty((6, 6))
    step = 1e-6
    for J in range(6):
        Sp = law.pk2(_F_from_green(E0 + step * np.eye(6)[J], R)[None], S0_old, h_old, 3.0,
                     340.0)[0]
        Sm = law.pk2(_F_from_green(E0 - step * np.eye(6)[J], R)[None], S0_old, h_old, 3.0,
                     340.0)[0]
        fd[:, J] = (Sp[0] - Sm[0]) / (2 * step)
    assert np.max(np.abs(fd - D[0])) / np.max(np.abs(D[0])) < 1e-6
    assert np.max(np.abs(D[0] - D[0].T)) < 1e-12 * np.max(np.abs(D[0]))


def test_nh_rigid_rotation_invariance():
    law = SMPLaw(NH_TWO)
    rng = np.random.default_rng(5)
    F = np.eye(3) + rng.normal(0, 0.1, (4, 3, 3))
    S0_old, h_old = rng.normal(0, 0.01, (4, 6)), rng.normal(0, 3.0, (4, 2, 6))
    R = _rotation([0.3, -1, 2], 2.1)
    for x, y in zip(law.pk2(F, S0_old, h_old, 10.0, 320.0), law.pk2(R @ F, S0_old, h_old, 10.0,
                                                                   320.0)):
        np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-10)


def test_nh_confined_compression_stiffens_where_svk_collapses():
    """A wall squeezed between two swelling cores (F = diag(lam, 1, 1)): SVK's nominal
    stress lam S_xx peaks (at lam = 1/sqrt(3) in 1D) and returns to zero, the
    neo-Hookean one grows without bound as J -> 0."""
    lams = np.linspace(1.0, 0.1, 91)
    out = {}
    for p in (TWO, NH_TWO):
        law = SMPLaw(p)
        F = np.zeros((lams.size, 3, 3))
        F[:, 0, 0], F[:, 1, 1], F[:, 2, 2] = lams, 1.0, 1.0
        S = law.pk2(F, *law.initial_state(lams.size), 1e12, 360.0)[0]   # relaxed
        out[p.strain_law] = lams * S[:, 0]
    svk, nh = out["svk"], out["neo_hookean"]
    assert np.all(np.diff(nh) < 0) and nh[-1] < -10 * abs(nh[10])
    assert lams[np.argmin(svk)] == pytest.approx(1 / math.sqrt(3), abs=0.011)   # peak
    assert abs(svk[-1]) < 0.3 * abs(np.min(svk))          # and on toward zero: collapse


@pytest.mark.parametrize("T_K", [334.0, 350.0])
def test_nh_uniaxial_relaxation_is_the_1d_recursion_on_the_unit_stress(T_K):
    """Along a uniaxial path whose lateral stretch makes the unit law's lateral stress
    vanish, every branch stays uniaxial: S_zz is the 1D Prony recursion on S0_zz(lam)
    (what a fibre model of the wall can use), 20 % stretch, ramp then hold."""
    law = SMPLaw(NH_TWO)
    S0_st, h_st = law.initial_state(1)
    h1, h1n, f_old = np.zeros(2), np.zeros(2), 0.0
    times = np.concatenate([np.linspace(0.5, 5, 10), np.geomspace(6, 500, 30)])
    t_old = 0.0
    for t in times:
        lam = 1.0 + 0.2 * min(t / 5.0, 1.0)
        tl, f = _nh_uniaxial(lam, TWO.nu)
        S, _, S0_st, h_st = law.pk2(np.diag([tl, tl, lam])[None], S0_st, h_st, t - t_old, T_K)
        dxi = law.reduced_time_increment(t - t_old, T_K)
        s1, _ = K.prony_update_1d(f - f_old, h1, law._E, law._tau, TWO.E_inf_MPa, f, dxi, h1n)
        h1, h1n, f_old, t_old = h1n.copy(), h1, f, t
        assert S[0, 2] == pytest.approx(s1, rel=1e-9)
        assert np.max(np.abs(S[0, [0, 1, 3, 4, 5]])) < 1e-9 * abs(s1)


def test_strain_law_is_validated():
    with pytest.raises(ValueError, match=r"strain_law='hencky' is not one of"):
        TWO.with_(strain_law="hencky")
