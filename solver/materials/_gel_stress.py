"""Stress and tangent of the pH gel on arrays of deformation gradients (numba).

Law (Marcombe et al. 2010, physics.md sec. 1), dry reference:
    P = G (F - F^-T) - J Pi F^-T,      S = G (I - C^-1) - J Pi C^-1,
    D = 2 dS/dC = 2 (G + J Pi) I_{C^-1} - J (Pi + J Pi') C^-1 (x) C^-1,
with G = N k T and Pi(J, pH) the osmotic pressure at Donnan equilibrium.

The kernels take F' relative to a swollen reference F = lam0 F' (the dry state J = 1
is singular) and return the stresses of that reference:
    P' = P / lam0^2,  S' = S / lam0,  D' = lam0 D,  dP'/dF' = (dP/dF) / lam0,
Cauchy stress is unchanged. Voigt order (11, 22, 33, 12, 23, 13) with engineering
shear strains, so dS_I = D_IJ dE_J.

Each kernel returns the number of points whose dry J is <= 1 (or F inverted); those
points get the stress of J clipped to 1 + 1e-9 so outputs stay finite and the
caller can cut its step.
"""
import math

import numpy as np
from numba import njit

from .._kernels3 import inv3 as _inv3

from ._donnan import osmotic_pressure

J_MIN_EXCESS = 1e-9
VOIGT = np.array([[0, 0], [1, 1], [2, 2], [0, 1], [1, 2], [0, 2]], dtype=np.int64)


@njit(cache=True)
def _pressure(Jdry, xH, xplus, Nv, chi, f, k):
    """(Pi, dPi/dJ, bad) normalised by kT/v, with J clipped above 1."""
    bad = 0
    J = Jdry
    if not (J > 1.0 + J_MIN_EXCESS):
        J = 1.0 + J_MIN_EXCESS
        bad = 1
    p, dp = osmotic_pressure(J, xH, xplus + xH, Nv, chi, f, k)
    return p, dp, J, bad


@njit(cache=True)
def gel_cauchy(Fp, xH, lam0, xplus, Nv, chi, f, k, kT_v, sigma):
    """Cauchy stress (MPa) at each point. Fp (n,3,3), xH (n,), sigma (n,3,3) out."""
    n = Fp.shape[0]
    G = Nv * kT_v
    nbad = 0
    for q in range(n):
        F = lam0 * Fp[q]
        J = (F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
             - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
             + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]))
        p, dp, Jc, bad = _pressure(J, xH[q], xplus, Nv, chi, f, k)
        nbad += bad
        Jd = J if J > 0.0 else Jc
        for i in range(3):
            for j in range(3):
                b = 0.0
                for m in range(3):
                    b += F[i, m] * F[j, m]
                sigma[q, i, j] = G / Jd * (b - (1.0 if i == j else 0.0)) - (
                    kT_v * p if i == j else 0.0)
    return nbad


@njit(cache=True)
def gel_pk1(Fp, xH, lam0, xplus, Nv, chi, f, k, kT_v, P, A):
    """First Piola stress P' (n,3,3) and tangent A' = dP'/dF' (n,3,3,3,3), MPa."""
    n = Fp.shape[0]
    G = Nv * kT_v
    Fi = np.empty((3, 3))
    nbad = 0
    for q in range(n):
        F = lam0 * Fp[q]
        J = _inv3(F, Fi)
        p, dp, Jc, bad = _pressure(J, xH[q], xplus, Nv, chi, f, k)
        nbad += bad
        if J <= 0.0:
            nbad += 1 - bad
            J = Jc
            for i in range(3):
                for j in range(3):
                    Fi[i, j] = 1.0 / lam0 if i == j else 0.0
        Pi = kT_v * p
        dPi = kT_v * dp
        c1 = J * Pi
        c2 = (Pi + J * dPi) * J
        for i in range(3):
            for a in range(3):
                P[q, i, a] = (G * (F[i, a] - Fi[a, i]) - c1 * Fi[a, i]) / (lam0 * lam0)
                for kk in range(3):
                    for b in range(3):
                        v = (G * ((1.0 if (i == kk and a == b) else 0.0) + Fi[a, kk] * Fi[b, i])
                             - c2 * Fi[b, kk] * Fi[a, i] + c1 * Fi[a, kk] * Fi[b, i])
                        A[q, i, a, kk, b] = v / lam0
    return nbad


@njit(cache=True)
def gel_pk2(Fp, xH, lam0, xplus, Nv, chi, f, k, kT_v, S, D):
    """PK2 stress S' (n,6) and material tangent D' (n,6,6) in Voigt form, MPa."""
    n = Fp.shape[0]
    G = Nv * kT_v
    C = np.empty((3, 3))
    Ci = np.empty((3, 3))
    nbad = 0
    for q in range(n):
        for i in range(3):
            for j in range(3):
                s = 0.0
                for m in range(3):
                    s += Fp[q, m, i] * Fp[q, m, j]
                C[i, j] = lam0 * lam0 * s
        J2 = _inv3(C, Ci)
        J = math.sqrt(J2) if J2 > 0.0 else 0.0
        detF = (Fp[q, 0, 0] * (Fp[q, 1, 1] * Fp[q, 2, 2] - Fp[q, 1, 2] * Fp[q, 2, 1])
                - Fp[q, 0, 1] * (Fp[q, 1, 0] * Fp[q, 2, 2] - Fp[q, 1, 2] * Fp[q, 2, 0])
                + Fp[q, 0, 2] * (Fp[q, 1, 0] * Fp[q, 2, 1] - Fp[q, 1, 1] * Fp[q, 2, 0]))
        if detF <= 0.0:
            J = 0.0
        p, dp, Jc, bad = _pressure(J, xH[q], xplus, Nv, chi, f, k)
        nbad += bad
        if J <= 0.0:
            J = Jc
            for i in range(3):
                for j in range(3):
                    Ci[i, j] = 1.0 / (lam0 * lam0) if i == j else 0.0
        Pi = kT_v * p
        dPi = kT_v * dp
        a1 = 2.0 * (G + J * Pi)
        a2 = J * (Pi + J * dPi)
        for I in range(6):
            i = VOIGT[I, 0]
            j = VOIGT[I, 1]
            S[q, I] = (G * ((1.0 if i == j else 0.0) - Ci[i, j]) - J * Pi * Ci[i, j]) / lam0
            for K in range(6):
                kk = VOIGT[K, 0]
                l = VOIGT[K, 1]
                iso = 0.5 * (Ci[i, kk] * Ci[j, l] + Ci[i, l] * Ci[j, kk])
                D[q, I, K] = lam0 * (a1 * iso - a2 * Ci[i, j] * Ci[kk, l])
    return nbad
