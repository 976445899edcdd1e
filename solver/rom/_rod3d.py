"""3D geometrically exact (Simo-Reissner / Cosserat) rod: element, contact, Newton (numba).

Node state: position x (3) and orientation quaternion q = (w, x, y, z) of the section
frame Lambda (columns: section axes d1, d2 and d3 = tangent of the unloaded rod).
Newton unknowns per node: dx (3) and a spatial incremental rotation dtheta (3),
applied as q <- exp(dtheta) q. Node 0 is clamped.

Element (two nodes a, b, length L, one midpoint quadrature point): the relative
rotation R = La^T Lb = exp(Psi^) (Psi from the quaternion log, |Psi| < pi) and the
midpoint frame Lm = La exp(Psi^ / 2) give objective, path-independent strains
    Gamma = Lm^T (x_b - x_a) / L - e3,     K = Psi / L     (material frame)
(constant curvature per element, exact rigid-body invariance). Variations with
spatial spins (closed forms derived from the Jacobians of SO(3)):
    dK       = L^-1 H^-1 Lm^T (dth_b - dth_a),   H^-1 = I / c - ((1/c - 1)/psi^2) Psi Psi^T,
               c = 2 sin(psi/2) / psi,
    dth_m    = (dth_a + dth_b)/2 - (t4/2) psi_s x (dth_b - dth_a),   t4 = tan(psi/4)/psi,
    dGamma   = L^-1 Lm^T (dx_b - dx_a + dx x dth_m),          psi_s = Lm Psi, dx = x_b - x_a.
Internal forces with n_s = Lm n, mu = Lm H^-1 m, v = n_s x dx:
    f_xa = -n_s, f_xb = n_s,
    f_tha = v/2 + (t4/2) v x psi_s - mu,   f_thb = v/2 - (t4/2) v x psi_s + mu.
The residual is exact. The tangent linearises these with the section tangent and all
geometric terms except the derivatives of the scalar functions 1/c, (1/c-1)/psi^2 and
t4 (relative size ~ psi^2 / 12 per element, e.g. 1e-3 for psi = 0.1 rad), so Newton
converges at a linear rate of that order: quadratic in practice.

Contact (gripper scenes): penalty between each node's tube of radius D/2 around the
centreline and the rigid object (sphere or cylinder), frictionless; C1 force law
f = k p^2 / (2 delta) for penetration p < delta, k (p - delta/2) beyond.
The step logic (sub-steps, cut-back, commit) is the same as ``_planar.copy_step``.
"""
import math

import numpy as np
from numba import njit

from ._linalg import _copy1, _copy2, _copy3, block_tridiag_solve
from ._planar import (OP_DPEN, OP_EQUIL, OP_FREF, OP_KPEN, OP_LREF, OP_MAXCUT, OP_MAXIT,
                      OP_MAXLS, OP_TABLE, OP_TAUT, OP_TOL)
from ._section import (SP_EINF, SP_NU, cell_gel_weights, section_3d, smp_zone_coeffs,
                       zone_dxi, zone_temperature)
from ._stimulus import gel_step_targets, gel_substep_pH
from ._gel_fiber import GP_G, GP_JDPH, GP_JPH0, GP_LAM0


# ------------------------------------------------------------------- rotations
@njit(cache=True)
def quat_to_rot(q, R):
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True)
def quat_mul(a, b, out):
    w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]
    out[0] = w
    out[1] = x
    out[2] = y
    out[3] = z


@njit(cache=True)
def rotate_quat(q, th0, th1, th2, out):
    """out = exp(theta) q (spatial rotation vector theta), normalised."""
    ang = math.sqrt(th0 * th0 + th1 * th1 + th2 * th2)
    if ang < 1e-8:
        s = 0.5 - ang * ang / 48.0
        c = 1.0 - ang * ang / 8.0
    else:
        s = math.sin(0.5 * ang) / ang
        c = math.cos(0.5 * ang)
    dw, dx, dy, dz = c, s * th0, s * th1, s * th2
    w = dw * q[0] - dx * q[1] - dy * q[2] - dz * q[3]
    x = dw * q[1] + dx * q[0] + dy * q[3] - dz * q[2]
    y = dw * q[2] - dx * q[3] + dy * q[0] + dz * q[1]
    z = dw * q[3] + dx * q[2] - dy * q[1] + dz * q[0]
    nrm = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    out[0] = w * nrm
    out[1] = x * nrm
    out[2] = y * nrm
    out[3] = z * nrm


@njit(cache=True)
def rel_rotvec_mid(qa, qb, Psi, qm):
    """Psi = log(conj(qa) qb) (material, |Psi| <= pi) and the midpoint quaternion qm."""
    # r = conj(qa) * qb
    w = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3]
    x = qa[0] * qb[1] - qa[1] * qb[0] - qa[2] * qb[3] + qa[3] * qb[2]
    y = qa[0] * qb[2] + qa[1] * qb[3] - qa[2] * qb[0] - qa[3] * qb[1]
    z = qa[0] * qb[3] - qa[1] * qb[2] + qa[2] * qb[1] - qa[3] * qb[0]
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-8:
        f = 2.0 / w * (1.0 - s * s / (3.0 * w * w))
    else:
        f = 2.0 * math.atan2(s, w) / s
    Psi[0] = f * x
    Psi[1] = f * y
    Psi[2] = f * z
    # sqrt(r) = normalise(1 + w, x, y, z)
    hw = 1.0 + w
    nrm = 1.0 / math.sqrt(hw * hw + s * s)
    rw, rx, ry, rz = hw * nrm, x * nrm, y * nrm, z * nrm
    qm[0] = qa[0] * rw - qa[1] * rx - qa[2] * ry - qa[3] * rz
    qm[1] = qa[0] * rx + qa[1] * rw + qa[2] * rz - qa[3] * ry
    qm[2] = qa[0] * ry - qa[1] * rz + qa[2] * rw + qa[3] * rx
    qm[3] = qa[0] * rz + qa[1] * ry - qa[2] * rx + qa[3] * rw


@njit(cache=True)
def jac_scalars(psi2):
    """(1/c, (1/c - 1)/psi^2, t4) of the element relative rotation, psi2 = |Psi|^2."""
    psi = math.sqrt(psi2)
    if psi < 1e-3:
        ic = 1.0 + psi2 / 24.0 + 7.0 * psi2 * psi2 / 5760.0
        beta = 1.0 / 24.0 + 7.0 * psi2 / 5760.0 + 31.0 * psi2 * psi2 / 967680.0
        x2 = psi2 / 16.0
        t4 = 0.25 * (1.0 + x2 / 3.0 + 2.0 * x2 * x2 / 15.0)
    else:
        ic = 0.5 * psi / math.sin(0.5 * psi)
        beta = (ic - 1.0) / psi2
        t4 = math.tan(0.25 * psi) / psi
    return ic, beta, t4


@njit(cache=True)
def _hat_mul(v, A, out, sign):
    """out (3, 12) += sign * v^ A for A (3, 12)."""
    for j in range(12):
        a0, a1, a2 = A[0, j], A[1, j], A[2, j]
        out[0, j] += sign * (v[1] * a2 - v[2] * a1)
        out[1, j] += sign * (v[2] * a0 - v[0] * a2)
        out[2, j] += sign * (v[0] * a1 - v[1] * a0)


@njit(cache=True)
def _mat_mul(M, A, out, sign):
    """out (3, 12) += sign * M (3, 3) A (3, 12)."""
    for i in range(3):
        for j in range(12):
            out[i, j] += sign * (M[i, 0] * A[0, j] + M[i, 1] * A[1, j] + M[i, 2] * A[2, j])


@njit(cache=True)
def element_strains(xa, xb, qa, qb, L, Psi, qm, Lm, st):
    """Strains st = (Gamma, K) of one element; fills Psi, qm, Lm."""
    rel_rotvec_mid(qa, qb, Psi, qm)
    quat_to_rot(qm, Lm)
    dx0 = xb[0] - xa[0]
    dx1 = xb[1] - xa[1]
    dx2 = xb[2] - xa[2]
    iL = 1.0 / L
    for i in range(3):
        st[i] = (Lm[0, i] * dx0 + Lm[1, i] * dx1 + Lm[2, i] * dx2) * iL
        st[3 + i] = Psi[i] * iL
    st[2] -= 1.0


@njit(cache=True)
def element_force_tangent(xa, xb, L, Psi, Lm, res, C, fe, Ke, want_K, wk, wv):
    """Element force vector fe (12,) and tangent Ke (12, 12) from the section resultants
    res = (n, m) (material) and tangent C (6, 6). Work: wk (14, 3, 12), wv (7, 3)."""
    psi2 = Psi[0] * Psi[0] + Psi[1] * Psi[1] + Psi[2] * Psi[2]
    ic, beta, t4 = jac_scalars(psi2)
    dxv = wv[0]
    ns = wv[1]
    mu = wv[2]
    hm = wv[3]
    ps = wv[4]
    v = wv[5]
    vp = wv[6]
    for i in range(3):
        dxv[i] = xb[i] - xa[i]
    pm = Psi[0] * res[3] + Psi[1] * res[4] + Psi[2] * res[5]
    for i in range(3):
        hm[i] = ic * res[3 + i] - beta * Psi[i] * pm        # H^-1 m
    for i in range(3):
        ns[i] = Lm[i, 0] * res[0] + Lm[i, 1] * res[1] + Lm[i, 2] * res[2]
        mu[i] = Lm[i, 0] * hm[0] + Lm[i, 1] * hm[1] + Lm[i, 2] * hm[2]
        ps[i] = Lm[i, 0] * Psi[0] + Lm[i, 1] * Psi[1] + Lm[i, 2] * Psi[2]
    v[0] = ns[1] * dxv[2] - ns[2] * dxv[1]
    v[1] = ns[2] * dxv[0] - ns[0] * dxv[2]
    v[2] = ns[0] * dxv[1] - ns[1] * dxv[0]
    vp[0] = v[1] * ps[2] - v[2] * ps[1]
    vp[1] = v[2] * ps[0] - v[0] * ps[2]
    vp[2] = v[0] * ps[1] - v[1] * ps[0]
    for i in range(3):
        fe[i] = -ns[i]
        fe[6 + i] = ns[i]
        fe[3 + i] = 0.5 * v[i] + 0.5 * t4 * vp[i] - mu[i]
        fe[9 + i] = 0.5 * v[i] - 0.5 * t4 * vp[i] + mu[i]
    if not want_K:
        return
    Dthm = wk[0]
    Ddx = wk[1]
    Dw = wk[2]
    DG = wk[3]
    DK = wk[4]
    Dn = wk[5]
    Dm = wk[6]
    Dns = wk[7]
    Dmu = wk[8]
    Dv = wk[9]
    Dps = wk[10]
    Dvp = wk[11]
    T1 = wk[12]
    T2 = wk[13]
    for k in range(14):
        for i in range(3):
            for j in range(12):
                wk[k, i, j] = 0.0
    iL = 1.0 / L
    for i in range(3):
        Ddx[i, i] = -1.0
        Ddx[i, 6 + i] = 1.0
        Dw[i, 3 + i] = -1.0
        Dw[i, 9 + i] = 1.0
        Dthm[i, 3 + i] = 0.5
        Dthm[i, 9 + i] = 0.5
    # -(t4/2) ps^ (dth_b - dth_a): +(t4/2) ps^ on a, -(t4/2) ps^ on b
    h = 0.5 * t4
    for blk, sg in ((3, 1.0), (9, -1.0)):
        Dthm[0, blk + 1] += -sg * h * ps[2]
        Dthm[0, blk + 2] += sg * h * ps[1]
        Dthm[1, blk + 0] += sg * h * ps[2]
        Dthm[1, blk + 2] += -sg * h * ps[0]
        Dthm[2, blk + 0] += -sg * h * ps[1]
        Dthm[2, blk + 1] += sg * h * ps[0]
    # DG = L^-1 Lm^T (Ddx + dx^ Dthm)
    for i in range(3):
        for j in range(12):
            T1[i, j] = Ddx[i, j]
    _hat_mul(dxv, Dthm, T1, 1.0)
    for i in range(3):
        for j in range(12):
            DG[i, j] = (Lm[0, i] * T1[0, j] + Lm[1, i] * T1[1, j] + Lm[2, i] * T1[2, j]) * iL
    # DK = L^-1 H^-1 Lm^T Dw ;  T2 = Lm^T Dw
    for i in range(3):
        for j in range(12):
            T2[i, j] = Lm[0, i] * Dw[0, j] + Lm[1, i] * Dw[1, j] + Lm[2, i] * Dw[2, j]
    for j in range(12):
        pt = Psi[0] * T2[0, j] + Psi[1] * T2[1, j] + Psi[2] * T2[2, j]
        for i in range(3):
            DK[i, j] = (ic * T2[i, j] - beta * Psi[i] * pt) * iL
    # Dn, Dm = C [DG; DK]
    for i in range(3):
        for j in range(12):
            a = 0.0
            b = 0.0
            for k in range(3):
                a += C[i, k] * DG[k, j] + C[i, 3 + k] * DK[k, j]
                b += C[3 + i, k] * DG[k, j] + C[3 + i, 3 + k] * DK[k, j]
            Dn[i, j] = a
            Dm[i, j] = b
    # Dns = -ns^ Dthm + Lm Dn
    _hat_mul(ns, Dthm, Dns, -1.0)
    _mat_mul(Lm, Dn, Dns, 1.0)
    # Dmu = -mu^ Dthm + Lm H^-1 Dm
    for j in range(12):
        pt = Psi[0] * Dm[0, j] + Psi[1] * Dm[1, j] + Psi[2] * Dm[2, j]
        for i in range(3):
            T1[i, j] = ic * Dm[i, j] - beta * Psi[i] * pt
    _hat_mul(mu, Dthm, Dmu, -1.0)
    _mat_mul(Lm, T1, Dmu, 1.0)
    # Dv = -dx^ Dns + ns^ Ddx
    _hat_mul(dxv, Dns, Dv, -1.0)
    _hat_mul(ns, Ddx, Dv, 1.0)
    # Dps = -ps^ Dthm + Lm L DK
    _hat_mul(ps, Dthm, Dps, -1.0)
    _mat_mul(Lm, DK, Dps, L)
    # Dvp = -ps^ Dv + v^ Dps
    _hat_mul(ps, Dv, Dvp, -1.0)
    _hat_mul(v, Dps, Dvp, 1.0)
    for i in range(3):
        for j in range(12):
            Ke[i, j] = -Dns[i, j]
            Ke[6 + i, j] = Dns[i, j]
            Ke[3 + i, j] = 0.5 * Dv[i, j] + h * Dvp[i, j] - Dmu[i, j]
            Ke[9 + i, j] = 0.5 * Dv[i, j] - h * Dvp[i, j] + Dmu[i, j]


@njit(cache=True)
def contact_node(x, kind, rad, c, a, kpen, dpen, f_out, K_out):
    """Penalty contact of a node (tube radius included in ``rad``): adds the reaction
    to f_out (3,) as a residual contribution (-force) and its derivative to K_out (3, 3).
    Returns the normal force magnitude."""
    d0 = x[0] - c[0]
    d1 = x[1] - c[1]
    d2 = x[2] - c[2]
    if kind == 2:
        s = d0 * a[0] + d1 * a[1] + d2 * a[2]
        d0 -= s * a[0]
        d1 -= s * a[1]
        d2 -= s * a[2]
    dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    p = rad - dist
    if p <= 0.0 or dist < 1e-12:
        return 0.0
    if p < dpen:
        f = 0.5 * kpen * p * p / dpen
        df = kpen * p / dpen
    else:
        f = kpen * (p - 0.5 * dpen)
        df = kpen
    nv = (d0 / dist, d1 / dist, d2 / dist)
    for i in range(3):
        f_out[i] -= f * nv[i]
        for j in range(3):
            Pij = (1.0 if i == j else 0.0)
            if kind == 2:
                Pij -= a[i] * a[j]
            K_out[i, j] += df * nv[i] * nv[j] - f * (Pij - nv[i] * nv[j]) / dist
    return f


@njit(cache=True)
def assemble(X, q, fc, r0, n_el, Le, Floc,
             pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
             E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
             gp, P, Pu, gi0, gw, gxH, use_table,
             sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
             okind, orad, oc, oa, kpen, dpen,
             res, Kd, Ku, Kl, want_K, Fref, Lref,
             Psi, qm, Lm, st, sres, C, fe, Ke, wk, wv):
    """Residual and block tangent of rod r0 (X (n, 3), q (n, 4)); see _planar.assemble."""
    n = n_el + 1
    for i in range(n):
        for a in range(6):
            res[i, a] = 0.0
            if want_K:
                for b in range(6):
                    Kd[i, a, b] = 0.0
                    Ku[i, a, b] = 0.0
                    Kl[i, a, b] = 0.0
    nbad = 0
    for e in range(n_el):
        g = r0 * n_el + e
        element_strains(X[e], X[e + 1], q[e], q[e + 1], Le, Psi, qm, Lm, st)
        g_t[g, 0] = st[0]
        g_t[g, 1] = st[1]
        g_t[g, 2] = st[5]
        nbad += section_3d(g, st, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
                           E_inf, decay, gE, Et, e_b, h_b, e_t, h_t, gp, P, Pu, gi0, gw, gxH,
                           use_table, sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                           g_b, hs_b, hs_t, sres, C)
        element_force_tangent(X[e], X[e + 1], Le, Psi, Lm, sres, C, fe, Ke, want_K, wk, wv)
        for a in range(6):
            res[e, a] += fe[a]
            res[e + 1, a] += fe[6 + a]
        if want_K:
            for a in range(6):
                for b in range(6):
                    Kd[e, a, b] += Ke[a, b]
                    Ku[e, a, b] += Ke[a, 6 + b]
                    Kl[e + 1, a, b] += Ke[6 + a, b]
                    Kd[e + 1, a, b] += Ke[6 + a, 6 + b]
    for a in range(3):
        res[n - 1, a] -= Floc[a]
    if okind > 0 and kpen > 0.0:
        for i in range(1, n):
            fc[i] = contact_node(X[i], okind, orad, oc, oa, kpen, dpen, res[i], Kd[i])
    rmax = 0.0
    r2 = 0.0
    for i in range(1, n):
        for a in range(6):
            v = res[i, a] / (Fref if a < 3 else Fref * Lref)
            if not math.isfinite(v):
                return nbad + 1, math.inf, math.inf
            r2 += v * v
            if abs(v) > rmax:
                rmax = abs(v)
    return nbad, rmax, r2


@njit(cache=True)
def newton(Xb, qb, Xit, qit, Xtry, qtry, fc, r0, n_el, Le, Floc,
           pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
           E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
           gp, P, Pu, gi0, gw, gxH, use_table,
           sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
           okind, orad, oc, oa, res, Kd, Ku, Kl, dx, S, piv, Cp, dp, opts,
           Psi, qm, Lm, st, sres, C, fe, Ke, wk, wv):
    """Newton from (Xb, qb); on success (Xit, qit) is the solution. (converged, iters)."""
    n = n_el + 1
    tol = opts[OP_TOL]
    max_it = int(opts[OP_MAXIT])
    max_ls = int(opts[OP_MAXLS])
    Fref = opts[OP_FREF]
    Lref = opts[OP_LREF]
    kpen = opts[OP_KPEN]
    dpen = opts[OP_DPEN]
    for i in range(n):
        for a in range(3):
            Xit[i, a] = Xb[i, a]
        for a in range(4):
            qit[i, a] = qb[i, a]
    nbad, rmax, r2 = assemble(Xit, qit, fc, r0, n_el, Le, Floc, pt_off, pt_x, pt_y, pt_ws,
                              pt_wg, pt_cell, cell_zone, E_inf, decay, gE, Et, e_b, h_b, e_t,
                              h_t, gp, P, Pu, gi0, gw, gxH, use_table, sh_off, sh_cell, sh_As,
                              sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t, okind,
                              orad, oc, oa, kpen, dpen, res, Kd, Ku, Kl, True, Fref, Lref,
                              Psi, qm, Lm, st, sres, C, fe, Ke, wk, wv)
    if nbad > 0:
        return False, 0
    for it in range(max_it):
        if rmax <= tol:
            return True, it
        for i in range(n):
            for a in range(6):
                res[i, a] = -res[i, a]
        if not block_tridiag_solve(Kd, Ku, Kl, res, dx, n, 6, S, piv, Cp, dp):
            return False, it + 1
        alpha = 1.0
        accepted = False
        r2_old = r2
        rmax_old = rmax
        for ls in range(max_ls):
            for i in range(n):
                for a in range(3):
                    Xtry[i, a] = Xit[i, a] + alpha * dx[i, a]
                rotate_quat(qit[i], alpha * dx[i, 3], alpha * dx[i, 4], alpha * dx[i, 5],
                            qtry[i])
            nbad, rmax, r2 = assemble(Xtry, qtry, fc, r0, n_el, Le, Floc, pt_off, pt_x, pt_y,
                                      pt_ws, pt_wg, pt_cell, cell_zone, E_inf, decay, gE, Et,
                                      e_b, h_b, e_t, h_t, gp, P, Pu, gi0, gw, gxH, use_table,
                                      sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                                      g_b, g_t, hs_b, hs_t, okind, orad, oc, oa, kpen, dpen,
                                      res, Kd, Ku, Kl, True, Fref, Lref,
                                      Psi, qm, Lm, st, sres, C, fe, Ke, wk, wv)
            if nbad == 0 and (r2 <= (1.0 - 1e-4 * alpha) * r2_old
                              or rmax <= tol or (rmax_old < 1e3 * tol and rmax < 1e3 * tol)):
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            return False, it + 1
        for i in range(n):
            for a in range(3):
                Xit[i, a] = Xtry[i, a]
            for a in range(4):
                qit[i, a] = qtry[i, a]
        if rmax_old < 1e3 * tol and rmax < 1e3 * tol and rmax >= 0.5 * rmax_old:
            return True, it + 1
    return rmax <= tol, max_it


@njit(cache=True)
def batch_step(Xc_all, qc_all, fcc_all, e_c_all, h_c_all, g_c_all, hs_c_all, pH_c_all,
               T_c_all, F_c_all, t_c,
               pH_bath_all, T_set_all, dt, F_new_all, active, n_el, Le,
               pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, sh_off, sh_cell, sh_As, sh_Ag,
               sh_Jw, sh_Jg, cell_zone, cell_tau, gp, P, Pu, lnJ, sp, pE, ptau, opts,
               rod_rot, okind, orad, oc, oa, conv, iters, nsub):
    """One step for every active copy b of the leading batch axis (sub-steps with
    cut-back; a copy's committed arrays change only when its whole step converged)."""
    B = Xc_all.shape[0]
    R = Xc_all.shape[1]
    n = n_el + 1
    n_pts = e_c_all.shape[1]
    nb = h_c_all.shape[2]
    n_g = g_c_all.shape[1]
    n_sh = hs_c_all.shape[1]
    n_cells = pH_c_all.shape[1]
    n_z = T_c_all.shape[1]
    Xs = np.empty((R, n, 3))
    qs = np.empty((R, n, 4))
    fcs = np.empty((R, n))
    Xit = np.empty((R, n, 3))
    qit = np.empty((R, n, 4))
    fct = np.zeros((R, n))
    Xtry = np.empty((n, 3))
    qtry = np.empty((n, 4))
    e_s = np.empty(n_pts)
    e_t = np.empty(n_pts)
    h_s = np.empty((n_pts, nb))
    h_t = np.empty((n_pts, nb))
    g_s = np.empty((n_g, 3))
    g_t = np.zeros((n_g, 3))
    hs_s = np.empty((n_sh, 3, nb))
    hs_t = np.zeros((n_sh, 3, nb))
    pH_end = np.empty(n_cells)
    lnJ0 = np.empty(n_cells)
    lnJ1 = np.empty(n_cells)
    pH_sub = np.empty(n_cells)
    gi0 = np.empty(n_cells, dtype=np.int64)
    gw = np.empty((n_cells, 4))
    gxH = np.empty(n_cells)
    T_end = np.empty(n_z)
    dxi = np.empty(n_z)
    decay = np.empty((n_z, nb))
    gE = np.empty((n_z, nb))
    Et = np.empty(n_z)
    res = np.empty((n, 6))
    Kd = np.empty((n, 6, 6))
    Ku = np.empty((n, 6, 6))
    Kl = np.empty((n, 6, 6))
    dx = np.empty((n, 6))
    S = np.empty((6, 6))
    piv = np.empty(6, dtype=np.int64)
    Cp = np.empty((n, 6, 6))
    dp = np.empty((n, 6))
    Floc = np.empty(3)
    Psi = np.empty(3)
    qm = np.empty(4)
    Lm = np.empty((3, 3))
    st = np.empty(6)
    sres = np.empty(6)
    C = np.empty((6, 6))
    fe = np.empty(12)
    Ke = np.empty((12, 12))
    wk = np.empty((14, 3, 12))
    wv = np.empty((7, 3))
    equil = opts[OP_EQUIL] != 0.0
    use_table = opts[OP_TABLE] != 0.0
    tau_T = opts[OP_TAUT]
    max_cut = int(opts[OP_MAXCUT])
    E_inf = sp[SP_EINF]
    Gfac = 0.5 / (1.0 + sp[SP_NU])
    Ggel = gp[GP_G] / gp[GP_LAM0]
    n_pH = P.shape[0]
    for b in range(B):
        if not active[b]:
            continue
        Xc = Xc_all[b]
        qc = qc_all[b]
        fcc = fcc_all[b]
        e_c = e_c_all[b]
        h_c = h_c_all[b]
        g_c = g_c_all[b]
        hs_c = hs_c_all[b]
        pH_c = pH_c_all[b]
        T_c = T_c_all[b]
        F_c = F_c_all[b]
        pH_bath = pH_bath_all[b]
        T_set = T_set_all[b]
        dt_b = dt[b]
        F_new = F_new_all[b]
        failed = False
        gel_step_targets(pH_c, pH_bath, cell_zone, cell_tau, dt_b, equil, gp[GP_JPH0],
                         gp[GP_JDPH], lnJ, pH_end, lnJ0, lnJ1)
        for z in range(n_z):
            T_end[z] = zone_temperature(T_c[z], T_set[z], tau_T, dt_b)
        _copy3(Xc, Xs)
        _copy3(qc, qs)
        _copy2(fcc, fcs)
        _copy1(e_c, e_s)
        _copy2(h_c, h_s)
        _copy2(g_c, g_s)
        _copy3(hs_c, hs_s)
        alpha = 0.0
        dalpha = 1.0
        cuts = 0
        it_total = 0
        nsub_b = 0
        while alpha < 1.0:
            a1 = alpha + dalpha
            if a1 > 1.0 - 1e-12:
                a1 = 1.0
            gel_substep_pH(a1, pH_c, pH_end, lnJ0, lnJ1, gp[GP_JPH0], gp[GP_JDPH], lnJ,
                           pH_sub)
            cell_gel_weights(pH_sub, gp, n_pH, gi0, gw, gxH)
            for z in range(n_z):
                dxi[z] = zone_dxi(T_c[z], T_set[z], tau_T, alpha * dt_b, a1 * dt_b, sp)
            smp_zone_coeffs(dxi, pE, ptau, E_inf, decay, gE, Et)
            all_ok = True
            for r in range(R):
                # tip force in the rod's frame
                for i in range(3):
                    s = 0.0
                    for k in range(3):
                        s += rod_rot[r, k, i] * (F_c[k] + a1 * (F_new[k] - F_c[k]))
                    Floc[i] = s
                ok, it = newton(Xs[r], qs[r], Xit[r], qit[r], Xtry, qtry, fct[r], r, n_el, Le,
                                Floc, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
                                E_inf, decay, gE, Et, e_s, h_s, e_t, h_t,
                                gp, P, Pu, gi0, gw, gxH, use_table,
                                sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                                g_s, g_t, hs_s, hs_t, okind, orad, oc[r], oa[r],
                                res, Kd, Ku, Kl, dx, S, piv, Cp, dp, opts,
                                Psi, qm, Lm, st, sres, C, fe, Ke, wk, wv)
                it_total += it
                if not ok:
                    all_ok = False
                    break
            if all_ok:
                _copy3(Xit, Xs)
                _copy3(qit, qs)
                _copy2(fct, fcs)
                _copy1(e_t, e_s)
                _copy2(h_t, h_s)
                _copy2(g_t, g_s)
                _copy3(hs_t, hs_s)
                alpha = a1
                nsub_b += 1
                dalpha = min(2.0 * dalpha, 1.0)
            else:
                cuts += 1
                if cuts > max_cut:
                    failed = True
                    break
                dalpha *= 0.5
        conv[b] = not failed
        iters[b] = it_total
        nsub[b] = nsub_b
        if failed:
            continue
        _copy3(Xs, Xc)
        _copy3(qs, qc)
        _copy2(fcs, fcc)
        _copy1(e_s, e_c)
        _copy2(h_s, h_c)
        _copy2(g_s, g_c)
        _copy3(hs_s, hs_c)
        _copy1(pH_end, pH_c)
        _copy1(T_end, T_c)
        _copy1(F_new, F_c)
        t_c[b] += dt_b
