"""Fibre-section kernels of the ROM rod (numba, plain arrays, outputs preallocated).

Section strains (material frame of the section; x, y fibre coordinates relative to
the rod axis, z along the rod): st = (Gx, Gy, eps, Kx, Ky, Kz), shears, axial strain,
curvatures about x, y, z. Fibre axial strain (plane sections):
    e_f = eps - Ky x + Kx y
so a positive Ky (rotation about +y turning the tangent toward +x) shortens fibres at
+x, and a positive Kx (tangent turning toward -y) stretches fibres at +y. Resultants
are work conjugates: res = (Qx, Qy, N, Mx, My, T), N = sum s w, Mx = sum s y w,
My = -sum s x w. The planar kernel uses the same kernel with x = u (the in-plane fibre
coordinate), y = 0: its (eps, gam, kap) are (eps, Gx, Ky) and M = My.

Each fibre point carries two weights: ``ws`` for the SMP wall and ``wg`` for the gel.
The compact rule (see ``section.py``) puts wall points on the whole outer cell with
positive ``ws`` and gel points with ``wg > 0`` and ``ws = -wg`` (the wall integral
over the cell minus the core), which is exact for the SMP because its stress is linear
in x, y within a cell; the dense rule has only positive weights.

SMP fibres: the generalized-Maxwell recursion of ``solver.materials._smp_kernels``
(same update as ``prony_update_1d``), with the exponentials precomputed per zone and
step (``smp_zone_coeffs``): h_b <- decay_b h_b + gE_b (e - e_old), s = E_inf e + sum h_b.
Gel fibres: ``_gel_fiber.gel_confined_stress`` at the cell's effective pH.
Shear and torsion are resultant-level (per cell and element), viscoelastic with the
SMP's shear modulus E(t) / (2 (1 + nu)) on the wall's shear area / torsion constant,
plus the (tiny, elastic) gel shear modulus G / lam0.
"""
import math

from numba import njit

from ..materials._smp_kernels import g_factor, log10_shift
from ..materials.gel_params import MOLAR_TO_X
from ._gel_fiber import (GP_DL, GP_DPH, GP_IDL, GP_L0, GP_PH0, gel_exact_stress, hermite_rows,
                         ph_weights)

# SMP parameter pack layout
SP_EINF, SP_TG, SP_C1, SP_C2, SP_NU = 0, 1, 2, 3, 4
SP_SIZE = 5

# Gauss-Legendre on [0, 1] (4 points) for the reduced-time integral under thermal lag
_GL4_X = (0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970262)
_GL4_W = (0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269)


@njit(cache=True)
def zone_temperature(T_start, T_set, tau_T, t):
    """Zone temperature t seconds into a step (first-order lag; tau_T = 0: instant)."""
    if tau_T <= 0.0:
        return T_set
    return T_set + (T_start - T_set) * math.exp(-t / tau_T)


@njit(cache=True)
def zone_dxi(T_start, T_set, tau_T, t0, t1, sp):
    """Reduced-time increment int_{t0}^{t1} dt / a_T(T(t)) of one zone."""
    dt = t1 - t0
    if dt <= 0.0:
        return 0.0
    if tau_T <= 0.0:
        return dt * 10.0 ** (-log10_shift(T_set, sp[SP_TG], sp[SP_C1], sp[SP_C2]))
    s = 0.0
    for m in range(4):
        T = zone_temperature(T_start, T_set, tau_T, t0 + _GL4_X[m] * dt)
        s += _GL4_W[m] * 10.0 ** (-log10_shift(T, sp[SP_TG], sp[SP_C1], sp[SP_C2]))
    return s * dt


@njit(cache=True)
def smp_zone_coeffs(dxi, E, tau, E_inf, decay, gE, Et):
    """Per zone z and branch b: decay = exp(-x), gE = E_b g(x), x = dxi_z / tau_b;
    Et_z = E_inf + sum_b gE (the consistent 1D tangent)."""
    for z in range(dxi.shape[0]):
        s = E_inf
        for b in range(E.shape[0]):
            x = dxi[z] / tau[b]
            decay[z, b] = math.exp(-x)
            g = E[b] * g_factor(x)
            gE[z, b] = g
            s += g
        Et[z] = s


@njit(cache=True)
def cell_gel_weights(pH_cell, gp, n_pH, i0, w, xH):
    """Per cell: pH-table row i0, Lagrange weights w (n_cells, 4), bath H+ xH."""
    for c in range(pH_cell.shape[0]):
        i0[c] = ph_weights(pH_cell[c], gp[GP_PH0], gp[GP_DPH], n_pH, w[c])
        xH[c] = MOLAR_TO_X * 10.0 ** (-pH_cell[c])


@njit(cache=True, inline="always")
def write_section(g, N, Mx, My, k00, k0x, k0y, kxx, kxy, kyy, st, E_inf, decay, gE, Et,
                  sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, cell_zone, Gfac, Ggel,
                  g_old, g_new, hs_old, hs_new, res, C):
    """Element g's resultants and tangent from its fibre sums (N, Mx, My and the
    symmetric (eps, Kx, Ky) block), plus the shear (Gx, Gy) and torsion (Kz) terms of
    the wall (Prony, history hs) and gel: components 0, 1, 2 of the shear state. Shared
    by both section laws (inlined: no array-call overhead in the assembly loop)."""
    nb = decay.shape[1]
    for i in range(6):
        res[g, i] = 0.0
        for j in range(6):
            C[g, i, j] = 0.0
    res[g, 2] = N
    res[g, 3] = Mx
    res[g, 4] = My
    C[g, 2, 2] = k00
    C[g, 2, 3] = k0x
    C[g, 3, 2] = k0x
    C[g, 2, 4] = k0y
    C[g, 4, 2] = k0y
    C[g, 3, 3] = kxx
    C[g, 3, 4] = kxy
    C[g, 4, 3] = kxy
    C[g, 4, 4] = kyy
    g_new[g, 0] = st[g, 0]
    g_new[g, 1] = st[g, 1]
    g_new[g, 2] = st[g, 5]
    for q in range(sh_off[g], sh_off[g + 1]):
        z = cell_zone[sh_cell[q]]
        for m in range(3):
            sidx = m if m < 2 else 5
            gm = st[g, sidx]
            t = E_inf * gm
            dg = gm - g_old[g, m]
            for b in range(nb):
                hb = decay[z, b] * hs_old[q, m, b] + gE[z, b] * dg
                hs_new[q, m, b] = hb
                t += hb
            if m < 2:
                A = sh_As[q] * Gfac
                Ag = sh_Ag[q] * Ggel
            else:
                A = sh_Jw[q] * Gfac
                Ag = sh_Jg[q] * Ggel
            res[g, sidx] += A * t + Ag * gm
            C[g, sidx, sidx] += A * Et[z] + Ag


@njit(cache=True)
def sections(g0, n_el, st, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
             E_inf, decay, gE, Et, e_old, h_old, e_new, h_new,
             gp, P, Pu, gi0, gw, gxH, use_table,
             sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_old, g_new,
             hs_old, hs_new, res, C):
    """Sections of elements g0 .. g0 + n_el - 1 at strains st[g] (6,).

    Writes res[g] (6,), the tangent C[g] (6, 6), the trial SMP state (e_new, h_new) of
    their fibre points and the trial shear state (g_new, hs_new). Returns the number of
    bad points: gel J <= 1 or stretch <= 0, or a fibre strain |e_f| >= 0.9.
    One call per rod and assembly: the hot loop holds no calls with array arguments
    (each such call costs ~10 ns per array in reference counting).
    """
    nb = decay.shape[1]
    lam_lo = gp[GP_L0]
    dlam = gp[GP_DL]
    idl = gp[GP_IDL]
    n_l = P.shape[1]
    nbad = 0
    for g in range(g0, g0 + n_el):
        eps = st[g, 2]
        Kx = st[g, 3]
        Ky = st[g, 4]
        N = 0.0
        Mx = 0.0
        My = 0.0
        k00 = 0.0
        k0x = 0.0
        k0y = 0.0
        kxx = 0.0
        kxy = 0.0
        kyy = 0.0
        for p in range(pt_off[g], pt_off[g + 1]):
            x = pt_x[p]
            y = pt_y[p]
            e = eps - Ky * x + Kx * y
            if not (abs(e) < 0.9):
                nbad += 1
            c = pt_cell[p]
            s = 0.0
            k = 0.0
            ws = pt_ws[p]
            if ws != 0.0:
                z = cell_zone[c]
                sm = E_inf * e
                de = e - e_old[p]
                for b in range(nb):
                    hb = decay[z, b] * h_old[p, b] + gE[z, b] * de
                    h_new[p, b] = hb
                    sm += hb
                e_new[p] = e
                s = ws * sm
                k = ws * Et[z]
            wg = pt_wg[p]
            if wg != 0.0:
                # confined gel: cubic Hermite in lam x cubic Lagrange in pH (_gel_fiber)
                lam = 1.0 + e
                ok = False
                t = (lam - lam_lo) * idl
                if use_table and t >= 0.0 and t < n_l - 1:
                    sg, dsg = hermite_rows(P, Pu, gi0[c], gw[c, 0], gw[c, 1], gw[c, 2],
                                           gw[c, 3], t, dlam, idl)
                    ok = True
                if not ok:
                    sg, dsg, bad = gel_exact_stress(lam, gp, gxH[c])
                    if bad:
                        nbad += 1
                s += wg * sg
                k += wg * dsg
            N += s
            Mx += s * y
            My -= s * x
            # d e / d(eps, Kx, Ky) = (1, y, -x)
            k00 += k
            k0x += k * y
            k0y -= k * x
            kxx += k * y * y
            kxy -= k * x * y
            kyy += k * x * x
        write_section(g, N, Mx, My, k00, k0x, k0y, kxx, kxy, kyy, st, E_inf, decay, gE, Et,
                      sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, cell_zone, Gfac, Ggel,
                      g_old, g_new, hs_old, hs_new, res, C)
    return nbad
