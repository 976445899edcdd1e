"""Fibre-section kernels of the ROM rod (numba, plain arrays, outputs preallocated).

Section strains (material frame of the section; x, y fibre coordinates relative to
the rod axis, z along the rod):
    3D:      (Gx, Gy, eps, Kx, Ky, Kz)  shear, shear, axial; curvatures about x, y, z
    planar:  (eps, gam, kap)            axial, in-plane shear, curvature
Fibre axial strain (plane sections):
    3D:      e_f = eps - Ky x + Kx y
    planar:  e_f = eps - kap u           (u = in-plane fibre coordinate)
so a positive Ky (rotation about +y turning the tangent toward +x) shortens fibres at
+x, and a positive Kx (tangent turning toward -y) stretches fibres at +y. Resultants
are work conjugates: N = sum s w, Mx = sum s y w, My = -sum s x w (3D), M = -sum s u w.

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
from ._gel_fiber import GP_DPH, GP_PH0, gel_confined_stress, ph_weights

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


@njit(cache=True)
def _smp_point(p, e, E_inf, z, decay, gE, e_old, h_old, e_new, h_new):
    s = E_inf * e
    de = e - e_old[p]
    for b in range(decay.shape[1]):
        hb = decay[z, b] * h_old[p, b] + gE[z, b] * de
        h_new[p, b] = hb
        s += hb
    e_new[p] = e
    return s


@njit(cache=True)
def section_planar(g, eps, gam, kap, pt_off, pt_u, pt_ws, pt_wg, pt_cell, cell_zone,
                   E_inf, decay, gE, Et, e_old, h_old, e_new, h_new,
                   gp, P, Pu, gi0, gw, gxH, use_table,
                   sh_off, sh_cell, sh_As, sh_Ag, Gfac, Ggel, g_old, hs_old, hs_new, out):
    """Planar section g at strains (eps, gam, kap).

    out[0:3] = (N, Q, M); out[3:7] = (C_ee, C_ek, C_kk, C_gg). Returns the number of
    bad gel points (J <= 1 or non-positive stretch) plus fibres with |e_f| > 0.9.
    """
    N = 0.0
    M = 0.0
    Cee = 0.0
    Cek = 0.0
    Ckk = 0.0
    nbad = 0
    for p in range(pt_off[g], pt_off[g + 1]):
        u = pt_u[p]
        e = eps - kap * u
        if not (abs(e) < 0.9):
            nbad += 1
        c = pt_cell[p]
        s = 0.0
        k = 0.0
        ws = pt_ws[p]
        if ws != 0.0:
            z = cell_zone[c]
            s = ws * _smp_point(p, e, E_inf, z, decay, gE, e_old, h_old, e_new, h_new)
            k = ws * Et[z]
        wg = pt_wg[p]
        if wg != 0.0:
            sg, dsg, bad = gel_confined_stress(1.0 + e, gp, gi0[c], gw[c], gxH[c], P, Pu,
                                               use_table)
            if bad:
                nbad += 1
            s += wg * sg
            k += wg * dsg
        N += s
        M -= s * u
        Cee += k
        Cek -= k * u
        Ckk += k * u * u
    Q = 0.0
    Cgg = 0.0
    dg = gam - g_old[g, 0]
    for q in range(sh_off[g], sh_off[g + 1]):
        z = cell_zone[sh_cell[q]]
        t = E_inf * gam
        for b in range(decay.shape[1]):
            hb = decay[z, b] * hs_old[q, 0, b] + gE[z, b] * dg
            hs_new[q, 0, b] = hb
            t += hb
        A = sh_As[q] * Gfac
        Q += A * t + sh_Ag[q] * Ggel * gam
        Cgg += A * Et[z] + sh_Ag[q] * Ggel
    out[0] = N
    out[1] = Q
    out[2] = M
    out[3] = Cee
    out[4] = Cek
    out[5] = Ckk
    out[6] = Cgg
    return nbad


@njit(cache=True)
def section_3d(g, st, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
               E_inf, decay, gE, Et, e_old, h_old, e_new, h_new,
               gp, P, Pu, gi0, gw, gxH, use_table,
               sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_old, hs_old, hs_new,
               res, C):
    """3D section g at strains st = (Gx, Gy, eps, Kx, Ky, Kz).

    res (6,) = (Qx, Qy, N, Mx, My, T); C (6, 6) the section tangent d res / d st.
    Returns the bad-point count as ``section_planar``.
    """
    eps = st[2]
    Kx = st[3]
    Ky = st[4]
    for i in range(6):
        res[i] = 0.0
        for j in range(6):
            C[i, j] = 0.0
    N = 0.0
    Mx = 0.0
    My = 0.0
    k00 = 0.0
    k0x = 0.0
    k0y = 0.0
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    nbad = 0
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
            s = ws * _smp_point(p, e, E_inf, z, decay, gE, e_old, h_old, e_new, h_new)
            k = ws * Et[z]
        wg = pt_wg[p]
        if wg != 0.0:
            sg, dsg, bad = gel_confined_stress(1.0 + e, gp, gi0[c], gw[c], gxH[c], P, Pu,
                                               use_table)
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
    res[2] = N
    res[3] = Mx
    res[4] = My
    C[2, 2] = k00
    C[2, 3] = k0x
    C[3, 2] = k0x
    C[2, 4] = k0y
    C[4, 2] = k0y
    C[3, 3] = kxx
    C[3, 4] = kxy
    C[4, 3] = kxy
    C[4, 4] = kyy
    # shear (Gx, Gy) and torsion (Kz): components 0, 1, 2 of the shear state
    for q in range(sh_off[g], sh_off[g + 1]):
        z = cell_zone[sh_cell[q]]
        for m in range(3):
            sidx = m if m < 2 else 5
            gm = st[sidx]
            t = E_inf * gm
            dg = gm - g_old[g, m]
            for b in range(decay.shape[1]):
                hb = decay[z, b] * hs_old[q, m, b] + gE[z, b] * dg
                hs_new[q, m, b] = hb
                t += hb
            if m < 2:
                A = sh_As[q] * Gfac
                Ag = sh_Ag[q] * Ggel
            else:
                A = sh_Jw[q] * Gfac
                Ag = sh_Jg[q] * Ggel
            res[sidx] += A * t + Ag * gm
            C[sidx, sidx] += A * Et[z] + Ag
    return nbad
