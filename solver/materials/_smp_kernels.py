"""Generalized Maxwell + WLF kernels (numba, plain arrays, outputs preallocated).

Per branch i and step with reduced-time increment dxi = dt / a_T, x_i = dxi / tau_i:
    h_i <- exp(-x_i) h_i + E_i g(x_i) d_eps,   g(x) = (1 - exp(-x)) / x,
which is the exact convolution for a strain linear in reduced time over the step, so
it is unconditionally stable (exp(-x) and g lie in (0, 1] for every x >= 0).
Stress E_inf eps + sum h_i, consistent tangent E_inf + sum E_i g_i.

3D: small strain / large rotation. The same recursion acts on Green-Lagrange strain
and PK2 stress, with one isotropic unit-modulus matrix D1(nu) for all branches
(constant Poisson ratio). Voigt order (11, 22, 33, 12, 23, 13), engineering shears.

``smp_pk2_nh``: the same recursion on the stress of a unit compressible neo-Hookean law
instead of St Venant-Kirchhoff (``SMPParams.strain_law``).

Old state is read-only and the new one goes to separate arrays so the caller can
discard a Newton iterate without copying.
"""
import math

import numpy as np
from numba import njit

from .smp_params import LOG10_AT_MAX

VOIGT = np.array([[0, 0], [1, 1], [2, 2], [0, 1], [1, 2], [0, 2]], dtype=np.int64)
G_SERIES_X = 1e-3   # below this the 5-term series of g is exact to < 1e-18


@njit(cache=True)
def log10_shift(T, Tg, C1, C2):
    """WLF log10 a_T = -C1 (T - Tg) / (C2 + T - Tg), clamped above at LOG10_AT_MAX.

    The formula decreases in T on T > Tg - C2 and blows up at T = Tg - C2 (and flips
    sign below it). Capping at LOG10_AT_MAX (reached at T = Tg - MAX C2 / (C1 + MAX),
    91 K for PLA) keeps a_T finite and non-increasing in T for every T > 0;
    below that temperature the polymer is simply frozen (a_T = 1e30).
    """
    d = C2 + T - Tg
    if d <= 0.0:
        return LOG10_AT_MAX
    v = -C1 * (T - Tg) / d
    return v if v < LOG10_AT_MAX else LOG10_AT_MAX


@njit(cache=True)
def log10_shift_many(T, Tg, C1, C2, out):
    for k in range(T.shape[0]):
        out[k] = log10_shift(T[k], Tg, C1, C2)


@njit(cache=True)
def g_factor(x):
    """(1 - exp(-x)) / x for x >= 0; the series avoids 0/0 and cancellation at x -> 0."""
    if x < G_SERIES_X:
        return 1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x / 120.0)))
    return -math.expm1(-x) / x


@njit(cache=True)
def effective_modulus_many(T, Tg, C1, C2, E_inf, E, tau, t_obs, out):
    """E_eff(T) = E_inf + sum E_i exp(-t_obs / (a_T tau_i)) for each T."""
    for k in range(T.shape[0]):
        inv_a = 10.0 ** (-log10_shift(T[k], Tg, C1, C2))
        s = E_inf
        for b in range(E.shape[0]):
            s += E[b] * math.exp(-t_obs * inv_a / tau[b])
        out[k] = s


@njit(cache=True)
def prony_update_1d(d_eps, h_old, E, tau, E_inf, eps_new, dxi, h_new):
    """One 1D step; writes h_new, returns (sigma, tangent d sigma / d eps_new)."""
    sig = E_inf * eps_new
    tan = E_inf
    for b in range(E.shape[0]):
        x = dxi / tau[b]
        g = g_factor(x)
        h_new[b] = math.exp(-x) * h_old[b] + E[b] * g * d_eps
        sig += h_new[b]
        tan += E[b] * g
    return sig, tan


@njit(cache=True)
def unit_iso_voigt(nu, D1):
    """Isotropic stiffness with Young's modulus 1 (engineering shear strains)."""
    lam = nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    mu = 0.5 / (1.0 + nu)
    for I in range(6):
        for J in range(6):
            D1[I, J] = 0.0
    for I in range(3):
        for J in range(3):
            D1[I, J] = lam
        D1[I, I] = lam + 2.0 * mu
        D1[I + 3, I + 3] = mu


@njit(cache=True, inline="always")
def _branches(q, dxi, E, tau, h_old, h_new, incr, S):
    """The Prony branches of point q: h_b <- exp(-x) h_b + E_b g(x) incr (incr the unit
    stress increment, Voigt), added to S[q]; returns the tangent factor sum E_b g_b."""
    tan = 0.0
    for b in range(E.shape[0]):
        x = dxi[q] / tau[b]
        g = g_factor(x)
        ex = math.exp(-x)
        tan += E[b] * g
        for I in range(6):
            h = ex * h_old[q, b, I] + E[b] * g * incr[I]
            h_new[q, b, I] = h
            S[q, I] += h
    return tan


@njit(cache=True)
def smp_pk2(F, E_old, h_old, dxi, E_inf, E, tau, nu, S, D, E_new, h_new):
    """PK2 stress S (n,6) and tangent D = dS/dE (n,6,6), MPa; new state in E_new, h_new.

    F (n,3,3); E_old (n,6) committed Green-Lagrange strain; h_old (n,nb,6) committed
    branch stresses; dxi (n,) reduced-time increment of the step at each point.
    """
    n = F.shape[0]
    D1 = np.empty((6, 6))
    unit_iso_voigt(nu, D1)
    dE = np.empty(6)
    s1 = np.empty(6)    # D1 (E_new - E_old): unit-modulus stress increment
    s0 = np.empty(6)    # D1 E_new: unit-modulus equilibrium stress
    for q in range(n):
        for I in range(6):
            i = VOIGT[I, 0]
            j = VOIGT[I, 1]
            c = 0.0
            for m in range(3):
                c += F[q, m, i] * F[q, m, j]
            e = 0.5 * (c - (1.0 if i == j else 0.0))
            E_new[q, I] = e if I < 3 else 2.0 * e
        for I in range(6):
            dE[I] = E_new[q, I] - E_old[q, I]
        for I in range(6):
            a = 0.0
            b0 = 0.0
            for J in range(6):
                a += D1[I, J] * dE[J]
                b0 += D1[I, J] * E_new[q, J]
            s1[I] = a
            s0[I] = b0
            S[q, I] = E_inf * b0
        tan = E_inf + _branches(q, dxi, E, tau, h_old, h_new, s1, S)
        for I in range(6):
            for J in range(6):
                D[q, I, J] = tan * D1[I, J]


@njit(cache=True)
def smp_pk2_nh(F, S0_old, h_old, dxi, E_inf, E, tau, nu, S, D, S0_new, h_new):
    """``smp_pk2`` with a compressible neo-Hookean unit law (Simo's finite
    viscoelasticity, ``SMPParams.strain_law`` "neo_hookean"):

        S0(C) = mu (I - C^-1) + lam ln J C^-1       (Young's modulus 1, Poisson ratio nu)
        h_i <- exp(-x_i) h_i + E_i g(x_i) (S0_new - S0_old),  S = E_inf S0 + sum h_i,
        D = (E_inf + sum E_i g_i) dS0/dE.

    The per-point state S0_old / S0_new (n,6) is the unit stress S0 (Voigt, no factor 2),
    where ``smp_pk2`` keeps the Green-Lagrange strain; both are zero at rest. Equal to
    ``smp_pk2`` to first order in the strain. Returns the number of points with
    det C <= 0 (their outputs are zero).
    """
    n = F.shape[0]
    lam = nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    mu = 0.5 / (1.0 + nu)
    C = np.empty((3, 3))
    Ci = np.empty((3, 3))
    ds = np.empty(6)
    nbad = 0
    for q in range(n):
        for i in range(3):
            for j in range(3):
                c = 0.0
                for m in range(3):
                    c += F[q, m, i] * F[q, m, j]
                C[i, j] = c
        detC = (C[0, 0] * (C[1, 1] * C[2, 2] - C[1, 2] * C[2, 1])
                - C[0, 1] * (C[1, 0] * C[2, 2] - C[1, 2] * C[2, 0])
                + C[0, 2] * (C[1, 0] * C[2, 1] - C[1, 1] * C[2, 0]))
        if not detC > 0.0:
            nbad += 1
            for I in range(6):
                S[q, I] = 0.0
                S0_new[q, I] = 0.0
                for J in range(6):
                    D[q, I, J] = 0.0
            continue
        Ci[0, 0] = (C[1, 1] * C[2, 2] - C[1, 2] * C[2, 1]) / detC
        Ci[0, 1] = (C[0, 2] * C[2, 1] - C[0, 1] * C[2, 2]) / detC
        Ci[0, 2] = (C[0, 1] * C[1, 2] - C[0, 2] * C[1, 1]) / detC
        Ci[1, 1] = (C[0, 0] * C[2, 2] - C[0, 2] * C[2, 0]) / detC
        Ci[1, 2] = (C[0, 2] * C[1, 0] - C[0, 0] * C[1, 2]) / detC
        Ci[2, 2] = (C[0, 0] * C[1, 1] - C[0, 1] * C[1, 0]) / detC
        Ci[1, 0] = Ci[0, 1]
        Ci[2, 0] = Ci[0, 2]
        Ci[2, 1] = Ci[1, 2]
        lnJ = 0.5 * math.log(detC)
        for I in range(6):
            i = VOIGT[I, 0]
            j = VOIGT[I, 1]
            s0 = mu * ((1.0 if i == j else 0.0) - Ci[i, j]) + lam * lnJ * Ci[i, j]
            S0_new[q, I] = s0
            S[q, I] = E_inf * s0
            ds[I] = s0 - S0_old[q, I]
        tan = E_inf + _branches(q, dxi, E, tau, h_old, h_new, ds, S)
        a = mu - lam * lnJ
        for I in range(6):
            i = VOIGT[I, 0]
            j = VOIGT[I, 1]
            for J in range(6):
                k = VOIGT[J, 0]
                m = VOIGT[J, 1]
                D[q, I, J] = tan * (lam * Ci[i, j] * Ci[k, m]
                                    + a * (Ci[i, k] * Ci[j, m] + Ci[i, m] * Ci[j, k]))
    return nbad


def pk2_kernel(strain_law):
    """The point kernel of ``SMPParams.strain_law`` ("svk": ``smp_pk2``, "neo_hookean":
    ``smp_pk2_nh``; same signature)."""
    return smp_pk2 if strain_law == "svk" else smp_pk2_nh
