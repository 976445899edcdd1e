"""Laterally confined gel fibres: axial stress, tangent and swelling tables (numba).

A gel fibre is tied to a much stiffer SMP wall, so its lateral stretch stays at the
reference value and only its axial stretch ``lam`` (relative to the swollen reference,
the free-swollen state at ``ref_pH`` with stretch ``lam0`` from the dry network) varies:
F' = diag(1, 1, lam), F = lam0 F', J = lam0^3 lam. Cauchy and nominal (first Piola of
the reference) axial stress coincide because the current cross-section equals the
reference one:

    s(lam)      = G/J (lam0^2 lam^2 - 1) - Pi(J, pH)
                = G (lam/lam0 - 1/(lam0^3 lam)) - Pi(J, pH)
    ds/dlam     = G (1/lam0 + 1/(lam0^3 lam^2)) - (dPi/du) / lam,       u = ln J,

with G = N k T and Pi = Pi_sol + Pi_ion from ``solver.materials._donnan`` (MPa).
At lam = 1 and pH = ref_pH the stress is zero (free-swelling condition).

Speed. The Donnan root behind Pi_ion is an iterative solve (~0.3-0.7 us). The fibres
of one step share a handful of pH values but all have different stretches, so the
total confined stress s(lam, pH) and its exact lam-derivative are tabulated once per
gel parameter set and reference: cubic Hermite in lam (step 0.002, lam = 1 a node)
times cubic Lagrange in pH (step 0.05), i.e. no log, exp or division per fibre
(~15 ns per fibre against ~0.5 us). The tangent is the derivative of the interpolant,
so Newton stays consistent. Bath pH values on the pH grid (e.g. the integer pH of
Table 1) are reproduced without pH interpolation error, and the reference (lam = 1 at
ref_pH on the grid) is stress-free to round-off. Accuracy against the exact kernel:
``tests/solver/rom/test_gel_fiber.py`` (< 1e-6 of the stress scale). Outside the
tabulated range (lam < max(0.1, 1.1 / lam0^3) or lam > 2) the exact kernel is called,
so the law never clips.

Swelling kinetics use the free-swelling volume ratio J_free(pH) of the same gel,
tabulated as ln J_free on a fine pH grid with linear interpolation in both directions
(``jfree_ln``, ``jfree_inv``): a first-order relaxation of J toward the bath's J_free,
mapped back to the "effective pH" the gel is in equilibrium with.
"""
import math

import numpy as np
from numba import njit

from ..materials._donnan import free_swelling_J, osmotic_pressure
from ..materials.gel_params import MOLAR_TO_X

# gel parameter pack (float64 array) layout
GP_LAM0, GP_G, GP_XPLUS, GP_NV, GP_CHI, GP_F, GP_K, GP_KTV = 0, 1, 2, 3, 4, 5, 6, 7
GP_PH0, GP_DPH, GP_L0, GP_DL, GP_JPH0, GP_JDPH = 8, 9, 10, 11, 12, 13
GP_ILAM0, GP_ILAM03, GP_LNLAM03, GP_IDL = 14, 15, 16, 17
# osmotic-pressure table of the compliant cell law (``_cell_law``): grid in
# v = ln(J / lam0^3) (volume ratio relative to the swollen reference)
GP_V0, GP_DV, GP_IDV = 18, 19, 20
GP_SIZE = 21

J_MIN_EXCESS = 1e-9


@njit(cache=True)
def build_stress_table(pH0, dpH, lam_lo, dlam, gp, S, Sl):
    """S[i, j] = s(lam_lo + j dlam, pH0 + i dpH) (MPa), Sl = ds/dlam (exact kernel)."""
    for i in range(S.shape[0]):
        xH = MOLAR_TO_X * 10.0 ** (-(pH0 + i * dpH))
        for j in range(S.shape[1]):
            s, ds, bad = gel_exact_stress(lam_lo + j * dlam, gp, xH)
            S[i, j] = s
            Sl[i, j] = ds


@njit(cache=True)
def build_jfree_table(pH0, dpH, xplus, Nv, chi, f, k, lnJ):
    """lnJ[i] = ln J_free(pH0 + i dpH), made strictly increasing for inversion."""
    for i in range(lnJ.shape[0]):
        xH = MOLAR_TO_X * 10.0 ** (-(pH0 + i * dpH))
        lnJ[i] = math.log(free_swelling_J(xH, xplus + xH, Nv, chi, f, k))
    for i in range(1, lnJ.shape[0]):
        floor = lnJ[i - 1] + 1e-13 * (1.0 + abs(lnJ[i - 1]))
        if lnJ[i] < floor:
            lnJ[i] = floor


@njit(cache=True)
def build_pi_table(pH0, dpH, v0, dv, gp, PI, PIv):
    """PI[i, j] = Pi (MPa) at J = lam0^3 exp(v0 + j dv), pH0 + i dpH; PIv = dPi/dv."""
    for i in range(PI.shape[0]):
        xH = MOLAR_TO_X * 10.0 ** (-(pH0 + i * dpH))
        for j in range(PI.shape[1]):
            J = math.exp(gp[GP_LNLAM03] + v0 + j * dv)
            p, dp = osmotic_pressure(J, xH, gp[GP_XPLUS] + xH, gp[GP_NV], gp[GP_CHI],
                                     gp[GP_F], gp[GP_K])
            PI[i, j] = gp[GP_KTV] * p
            PIv[i, j] = gp[GP_KTV] * dp * J


@njit(cache=True)
def jfree_ln(pH, pH0, dpH, lnJ):
    """ln J_free at pH (piecewise linear on the table, clamped to its ends)."""
    n = lnJ.shape[0]
    t = (pH - pH0) / dpH
    if t <= 0.0:
        return lnJ[0]
    if t >= n - 1:
        return lnJ[n - 1]
    i = int(t)
    s = t - i
    return (1.0 - s) * lnJ[i] + s * lnJ[i + 1]


@njit(cache=True)
def jfree_inv(v, pH0, dpH, lnJ):
    """pH with jfree_ln(pH) = v (inverse of the monotone piecewise-linear table)."""
    n = lnJ.shape[0]
    if v <= lnJ[0]:
        return pH0
    if v >= lnJ[n - 1]:
        return pH0 + (n - 1) * dpH
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if lnJ[mid] <= v:
            lo = mid
        else:
            hi = mid
    s = (v - lnJ[lo]) / (lnJ[hi] - lnJ[lo])
    return pH0 + (lo + s) * dpH


@njit(cache=True)
def ph_weights(pH, pH0, dpH, n_pH, w):
    """First row i0 and cubic Lagrange weights w[0:4] of rows i0..i0+3 at pH."""
    t = (pH - pH0) / dpH
    i0 = int(math.floor(t)) - 1
    if i0 < 0:
        i0 = 0
    if i0 > n_pH - 4:
        i0 = n_pH - 4
    t -= i0
    # exact node hit (the common case for integer bath pH): no interpolation at all
    r = round(t)
    if abs(t - r) < 1e-12:
        for m in range(4):
            w[m] = 0.0
        w[int(r)] = 1.0
        return i0
    w[0] = -(t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0
    w[1] = t * (t - 2.0) * (t - 3.0) / 2.0
    w[2] = -t * (t - 1.0) * (t - 3.0) / 2.0
    w[3] = t * (t - 1.0) * (t - 2.0) / 6.0
    return i0


@njit(cache=True, inline="always")
def hermite_rows(T, Td, i0, w0, w1, w2, w3, t, step, istep):
    """Table lookup shared by the gel laws: cubic Hermite along a row (T values, Td their
    derivatives, nodes ``step`` apart; t the index coordinate, 0 <= t < ncols - 1) times
    the 4-point Lagrange weights (w0..w3) over rows i0..i0+3. Returns (value, derivative
    along the row). Rows with a zero weight are skipped."""
    j = int(t)
    r = t - j
    r2 = r * r
    r3 = r2 * r
    h00 = 2.0 * r3 - 3.0 * r2 + 1.0
    h10 = (r3 - 2.0 * r2 + r) * step
    h01 = 1.0 - h00
    h11 = (r3 - r2) * step
    d00 = (6.0 * r2 - 6.0 * r) * istep
    d10 = 3.0 * r2 - 4.0 * r + 1.0
    d11 = 3.0 * r2 - 2.0 * r
    val = 0.0
    der = 0.0
    for m in range(4):
        wm = w0 if m == 0 else (w1 if m == 1 else (w2 if m == 2 else w3))
        if wm != 0.0:
            i = i0 + m
            a0 = T[i, j]
            a1 = Td[i, j]
            b0 = T[i, j + 1]
            b1 = Td[i, j + 1]
            val += wm * (h00 * a0 + h10 * a1 + h01 * b0 + h11 * b1)
            der += wm * (d00 * (a0 - b0) + d10 * a1 + d11 * b1)
    return val, der


@njit(cache=True)
def stress_table(lam, i0, w, lam_lo, idl, dlam, S, Sl):
    """(s, ds/dlam, inside) from the table; inside False when lam is off the table."""
    t = (lam - lam_lo) * idl
    if not (t >= 0.0 and t < S.shape[1] - 1):
        return 0.0, 0.0, False
    val, der = hermite_rows(S, Sl, i0, w[0], w[1], w[2], w[3], t, dlam, idl)
    return val, der, True


@njit(cache=True)
def gel_confined_stress(lam, gp, i0, w, xH, S, Sl, use_table):
    """Axial nominal stress s (MPa), ds/dlam and a bad flag (J <= 1 or lam <= 0).

    ``gp`` is the gel parameter pack; (i0, w) the pH weights of the fibre's cell and
    xH its normalised bath H+ (for the exact kernel, used off the table or when
    ``use_table`` is False). Bad points get the stress of J clipped to 1 + 1e-9
    (finite) so the caller can cut its step.
    """
    if use_table:
        s, ds, ok = stress_table(lam, i0, w, gp[GP_L0], gp[GP_IDL], gp[GP_DL], S, Sl)
        if ok:
            return s, ds, False
    return gel_exact_stress(lam, gp, xH)


@njit(cache=True)
def gel_exact_stress(lam, gp, xH):
    """``gel_confined_stress`` with the exact Donnan kernel (table miss / verification)."""
    bad = False
    if lam <= 1e-6:
        lam = 1e-6
        bad = True
    u = gp[GP_LNLAM03] + math.log(lam)
    if not (u > J_MIN_EXCESS):
        u = J_MIN_EXCESS
        bad = True
    J = math.exp(u)
    p, dp = osmotic_pressure(J, xH, gp[GP_XPLUS] + xH, gp[GP_NV], gp[GP_CHI], gp[GP_F],
                             gp[GP_K])
    il = 1.0 / lam
    G = gp[GP_G]
    s = G * (lam * gp[GP_ILAM0] - gp[GP_ILAM03] * il) - gp[GP_KTV] * p
    ds = G * (gp[GP_ILAM0] + gp[GP_ILAM03] * il * il) - gp[GP_KTV] * dp * J * il
    return s, ds, bad


@njit(cache=True)
def gel_confined_many(lam, gp, pH, P, Pu, use_table, s_out, ds_out):
    """Vectorised ``gel_confined_stress`` for tests: one pH per point. Returns n_bad."""
    w = np.empty(4)
    nbad = 0
    n_pH = P.shape[0]
    for q in range(lam.shape[0]):
        i0 = ph_weights(pH[q], gp[GP_PH0], gp[GP_DPH], n_pH, w)
        xH = MOLAR_TO_X * 10.0 ** (-pH[q])
        s, ds, bad = gel_confined_stress(lam[q], gp, i0, w, xH, P, Pu, use_table)
        s_out[q] = s
        ds_out[q] = ds
        if bad:
            nbad += 1
    return nbad
