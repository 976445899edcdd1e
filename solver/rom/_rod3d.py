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
The residual is exact and so is the tangent (the linearisation of these forces with
the section tangent and all geometric terms, including the derivatives of the scalar
functions 1/c, (1/c - 1)/psi^2 and t4; checked against finite differences in the tests).
It is not symmetric away from equilibrium (spin variations).

Contact (gripper scenes): penalty between each node's tube of radius D/2 around the
centreline and the rigid object (sphere or cylinder), frictionless; C1 force law
f = k p^2 / (2 delta) for penetration p < delta, k (p - delta/2) beyond.
The step logic (sub-steps, cut-back, commit, first-iteration geometric stiffness) is
the same as ``_planar.batch_step``; all rods of a copy (gripper fingers) share the
stimulus and sub-step together; the tip force (scene frame) acts on every rod's tip.

Measured (2 shared cores, warm, thread CPU time): one assembly of the 20-unit curling
block (3 columns) at 2 elements per unit: kinematics 2 us, sections 16 us, element
forces 2 us (+17 us with the tangent), 6 x 6 block solve 13 us; one control step
(1 Newton iteration) ~80-90 us, see ``experiments/bench_rom.py``.
"""
import math

from numba import njit

from ._linalg import (_copy1, _copy2, _copy3, block_tridiag_solve, copy_material_state,
                      dot_nodes, line_search_next)
from ._cell_law import sections_cl
from ._workspace import (fit_buffers, material_size, material_views, newton_size,
                         newton_views, stimulus_size, stimulus_views, take1, take2, take3)
from ._planar import (OP_DPEN, OP_EQUIL, OP_FREF, OP_KPEN, OP_LAW, OP_LREF, OP_MAXCUT,
                      OP_MAXIT, OP_MAXLS, OP_TABLE, OP_TAUT, OP_TOL)
from ._section import (SP_EINF, SP_NU, cell_gel_weights, sections, smp_zone_coeffs, zone_dxi,
                       zone_temperature)
from ._stimulus import gel_step_targets, gel_substep_pH
from ._gel_fiber import GP_G, GP_JDPH, GP_JPH0, GP_LAM0


# ------------------------------------------------------------------- rotations
@njit(cache=True)
def quat_to_rot(q, i, R, g):
    """R[g] = rotation matrix of quaternion q[i] = (w, x, y, z)."""
    w, x, y, z = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
    R[g, 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[g, 0, 1] = 2.0 * (x * y - w * z)
    R[g, 0, 2] = 2.0 * (x * z + w * y)
    R[g, 1, 0] = 2.0 * (x * y + w * z)
    R[g, 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[g, 1, 2] = 2.0 * (y * z - w * x)
    R[g, 2, 0] = 2.0 * (x * z - w * y)
    R[g, 2, 1] = 2.0 * (y * z + w * x)
    R[g, 2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True, inline="always")
def rotate_quat(q, i, th0, th1, th2, out):
    """out[i] = exp(theta) q[i] (spatial rotation vector theta), normalised."""
    ang = math.sqrt(th0 * th0 + th1 * th1 + th2 * th2)
    if ang < 1e-8:
        s = 0.5 - ang * ang / 48.0
        c = 1.0 - ang * ang / 8.0
    else:
        s = math.sin(0.5 * ang) / ang
        c = math.cos(0.5 * ang)
    dw, dx, dy, dz = c, s * th0, s * th1, s * th2
    qw, qx, qy, qz = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
    w = dw * qw - dx * qx - dy * qy - dz * qz
    x = dw * qx + dx * qw + dy * qz - dz * qy
    y = dw * qy - dx * qz + dy * qw + dz * qx
    z = dw * qz + dx * qy - dy * qx + dz * qw
    nrm = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    out[i, 0] = w * nrm
    out[i, 1] = x * nrm
    out[i, 2] = y * nrm
    out[i, 3] = z * nrm


@njit(cache=True, inline="always")
def jac_scalars(psi2):
    """(ic, beta, t4, ic', beta', t4') of the element relative rotation, p = psi2 = |Psi|^2:
    ic = 1/c = (psi/2)/sin(psi/2), beta = (ic - 1)/p, t4 = tan(psi/4)/psi and their
    derivatives with respect to p (series below psi = 1e-2)."""
    p = psi2
    if p < 1e-4:
        ic = 1.0 + p / 24.0 + 7.0 * p * p / 5760.0
        beta = 1.0 / 24.0 + 7.0 * p / 5760.0 + 31.0 * p * p / 967680.0
        t4 = 0.25 * (1.0 + p / 48.0 + p * p / 1920.0)
        dic = 1.0 / 24.0 + 14.0 * p / 5760.0 + 93.0 * p * p / 967680.0
        dbeta = 7.0 / 5760.0 + 62.0 * p / 967680.0 + 381.0 * p * p / 154828800.0
        dt4 = 0.25 * (1.0 / 48.0 + p / 960.0)
    else:
        psi = math.sqrt(p)
        sh = math.sin(0.5 * psi)
        ch = math.cos(0.5 * psi)
        ic = 0.5 * psi / sh
        beta = (ic - 1.0) / p
        dic = (sh - 0.5 * psi * ch) / (2.0 * sh * sh) / (2.0 * psi)
        dbeta = (dic - beta) / p
        tq = math.tan(0.25 * psi)
        t4 = tq / psi
        dt4 = ((0.25 * (1.0 + tq * tq)) * psi - tq) / p / (2.0 * psi)
    return ic, beta, t4, dic, dbeta, dt4


@njit(cache=True)
def kinematics(X, q, g0, n_el, L, Psi, Lm, st):
    """Per element e (global g = g0 + e): Psi[g] = log(conj(q_a) q_b) (material,
    |Psi| <= pi), midpoint frame Lm[g] = La exp(Psi/2), strains st[g] = (Gamma, K)."""
    iL = 1.0 / L
    for e in range(n_el):
        g = g0 + e
        a0, a1, a2, a3 = q[e, 0], q[e, 1], q[e, 2], q[e, 3]
        b0, b1, b2, b3 = q[e + 1, 0], q[e + 1, 1], q[e + 1, 2], q[e + 1, 3]
        # r = conj(qa) * qb
        w = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3
        x = a0 * b1 - a1 * b0 - a2 * b3 + a3 * b2
        y = a0 * b2 + a1 * b3 - a2 * b0 - a3 * b1
        z = a0 * b3 - a1 * b2 + a2 * b1 - a3 * b0
        if w < 0.0:
            w, x, y, z = -w, -x, -y, -z
        sn = math.sqrt(x * x + y * y + z * z)
        if sn < 1e-8:
            f = 2.0 / w * (1.0 - sn * sn / (3.0 * w * w))
        else:
            f = 2.0 * math.atan2(sn, w) / sn
        Psi[g, 0] = f * x
        Psi[g, 1] = f * y
        Psi[g, 2] = f * z
        # midpoint quaternion qa * sqrt(r), sqrt(r) = normalise(1 + w, x, y, z)
        hw = 1.0 + w
        nrm = 1.0 / math.sqrt(hw * hw + sn * sn)
        rw, rx, ry, rz = hw * nrm, x * nrm, y * nrm, z * nrm
        mw = a0 * rw - a1 * rx - a2 * ry - a3 * rz
        mx = a0 * rx + a1 * rw + a2 * rz - a3 * ry
        my = a0 * ry - a1 * rz + a2 * rw + a3 * rx
        mz = a0 * rz + a1 * ry - a2 * rx + a3 * rw
        Lm[g, 0, 0] = 1.0 - 2.0 * (my * my + mz * mz)
        Lm[g, 0, 1] = 2.0 * (mx * my - mw * mz)
        Lm[g, 0, 2] = 2.0 * (mx * mz + mw * my)
        Lm[g, 1, 0] = 2.0 * (mx * my + mw * mz)
        Lm[g, 1, 1] = 1.0 - 2.0 * (mx * mx + mz * mz)
        Lm[g, 1, 2] = 2.0 * (my * mz - mw * mx)
        Lm[g, 2, 0] = 2.0 * (mx * mz - mw * my)
        Lm[g, 2, 1] = 2.0 * (my * mz + mw * mx)
        Lm[g, 2, 2] = 1.0 - 2.0 * (mx * mx + my * my)
        d0 = X[e + 1, 0] - X[e, 0]
        d1 = X[e + 1, 1] - X[e, 1]
        d2 = X[e + 1, 2] - X[e, 2]
        for i in range(3):
            st[g, i] = (Lm[g, 0, i] * d0 + Lm[g, 1, i] * d1 + Lm[g, 2, i] * d2) * iL
            st[g, 3 + i] = Psi[g, i] * iL
        st[g, 2] -= 1.0


# Work-matrix slots of ``element_forces``: 3 x 9 matrices over the internal DOF columns
# (x_a, theta_a, theta_b); every derivative below is odd in (x_a, x_b) (translations
# enter only through x_b - x_a), so the x_b columns are minus the x_a ones.
_THM, _DDX, _DW, _DG, _DK, _DN, _DM, _DNS, _DMU, _DV, _DPS, _DVP, _T1, _T2 = range(14)
N_WK = 14
NC = 9


@njit(cache=True, inline="always")
def _hat_mul(v0, v1, v2, wk, ia, io, sign):
    """wk[io] += sign * v^ wk[ia]."""
    for j in range(NC):
        a0, a1, a2 = wk[ia, 0, j], wk[ia, 1, j], wk[ia, 2, j]
        wk[io, 0, j] += sign * (v1 * a2 - v2 * a1)
        wk[io, 1, j] += sign * (v2 * a0 - v0 * a2)
        wk[io, 2, j] += sign * (v0 * a1 - v1 * a0)


@njit(cache=True, inline="always")
def _hat_set(v0, v1, v2, wk, ia, io, sign):
    """wk[io] = sign * v^ wk[ia]."""
    for j in range(NC):
        a0, a1, a2 = wk[ia, 0, j], wk[ia, 1, j], wk[ia, 2, j]
        wk[io, 0, j] = sign * (v1 * a2 - v2 * a1)
        wk[io, 1, j] = sign * (v2 * a0 - v0 * a2)
        wk[io, 2, j] = sign * (v0 * a1 - v1 * a0)


@njit(cache=True, inline="always")
def _lm_mul(Lm, g, wk, ia, io, sign):
    """wk[io] += sign * Lm[g] wk[ia]."""
    for i in range(3):
        for j in range(NC):
            wk[io, i, j] += sign * (Lm[g, i, 0] * wk[ia, 0, j] + Lm[g, i, 1] * wk[ia, 1, j]
                                    + Lm[g, i, 2] * wk[ia, 2, j])


@njit(cache=True)
def element_forces(X, g0, n_el, L, Psi, Lm, sres, sgeo, Csec, res, Kd, Ku, Kl, want_K, wk):
    """Add the element internal forces (and tangents) of elements g0.. to the rod's
    residual res (n, 6) and block tangent (Kd, Ku, Kl), from the section resultants
    sres[g] = (n, m) (material frame) and tangents Csec[g]; the geometric stiffness
    uses the resultants ``sgeo`` (``sres`` for exact Newton). wk: (N_WK, 3, NC)."""
    for e in range(n_el):
        g = g0 + e
        P0, P1, P2 = Psi[g, 0], Psi[g, 1], Psi[g, 2]
        ic, beta, t4, dic, dbeta, dt4 = jac_scalars(P0 * P0 + P1 * P1 + P2 * P2)
        h = 0.5 * t4
        dx0 = X[e + 1, 0] - X[e, 0]
        dx1 = X[e + 1, 1] - X[e, 1]
        dx2 = X[e + 1, 2] - X[e, 2]
        pm = P0 * sres[g, 3] + P1 * sres[g, 4] + P2 * sres[g, 5]
        hm0 = ic * sres[g, 3] - beta * P0 * pm              # H^-1 m
        hm1 = ic * sres[g, 4] - beta * P1 * pm
        hm2 = ic * sres[g, 5] - beta * P2 * pm
        n0 = Lm[g, 0, 0] * sres[g, 0] + Lm[g, 0, 1] * sres[g, 1] + Lm[g, 0, 2] * sres[g, 2]
        n1 = Lm[g, 1, 0] * sres[g, 0] + Lm[g, 1, 1] * sres[g, 1] + Lm[g, 1, 2] * sres[g, 2]
        n2 = Lm[g, 2, 0] * sres[g, 0] + Lm[g, 2, 1] * sres[g, 1] + Lm[g, 2, 2] * sres[g, 2]
        u0 = Lm[g, 0, 0] * hm0 + Lm[g, 0, 1] * hm1 + Lm[g, 0, 2] * hm2
        u1 = Lm[g, 1, 0] * hm0 + Lm[g, 1, 1] * hm1 + Lm[g, 1, 2] * hm2
        u2 = Lm[g, 2, 0] * hm0 + Lm[g, 2, 1] * hm1 + Lm[g, 2, 2] * hm2
        p0 = Lm[g, 0, 0] * P0 + Lm[g, 0, 1] * P1 + Lm[g, 0, 2] * P2
        p1 = Lm[g, 1, 0] * P0 + Lm[g, 1, 1] * P1 + Lm[g, 1, 2] * P2
        p2 = Lm[g, 2, 0] * P0 + Lm[g, 2, 1] * P1 + Lm[g, 2, 2] * P2
        v0 = n1 * dx2 - n2 * dx1
        v1 = n2 * dx0 - n0 * dx2
        v2 = n0 * dx1 - n1 * dx0
        w0 = v1 * p2 - v2 * p1
        w1 = v2 * p0 - v0 * p2
        w2 = v0 * p1 - v1 * p0
        res[e, 0] -= n0
        res[e, 1] -= n1
        res[e, 2] -= n2
        res[e + 1, 0] += n0
        res[e + 1, 1] += n1
        res[e + 1, 2] += n2
        res[e, 3] += 0.5 * v0 + h * w0 - u0
        res[e, 4] += 0.5 * v1 + h * w1 - u1
        res[e, 5] += 0.5 * v2 + h * w2 - u2
        res[e + 1, 3] += 0.5 * v0 - h * w0 + u0
        res[e + 1, 4] += 0.5 * v1 - h * w1 + u1
        res[e + 1, 5] += 0.5 * v2 - h * w2 + u2
        if not want_K:
            continue
        mg0, mg1, mg2 = sgeo[g, 3], sgeo[g, 4], sgeo[g, 5]
        if sgeo[g, 0] != sres[g, 0] or sgeo[g, 1] != sres[g, 1] or sgeo[g, 2] != sres[g, 2] \
                or sgeo[g, 3] != sres[g, 3] or sgeo[g, 4] != sres[g, 4] \
                or sgeo[g, 5] != sres[g, 5]:
            pm = P0 * sgeo[g, 3] + P1 * sgeo[g, 4] + P2 * sgeo[g, 5]
            hm0 = ic * sgeo[g, 3] - beta * P0 * pm
            hm1 = ic * sgeo[g, 4] - beta * P1 * pm
            hm2 = ic * sgeo[g, 5] - beta * P2 * pm
            n0 = Lm[g, 0, 0] * sgeo[g, 0] + Lm[g, 0, 1] * sgeo[g, 1] + Lm[g, 0, 2] * sgeo[g, 2]
            n1 = Lm[g, 1, 0] * sgeo[g, 0] + Lm[g, 1, 1] * sgeo[g, 1] + Lm[g, 1, 2] * sgeo[g, 2]
            n2 = Lm[g, 2, 0] * sgeo[g, 0] + Lm[g, 2, 1] * sgeo[g, 1] + Lm[g, 2, 2] * sgeo[g, 2]
            u0 = Lm[g, 0, 0] * hm0 + Lm[g, 0, 1] * hm1 + Lm[g, 0, 2] * hm2
            u1 = Lm[g, 1, 0] * hm0 + Lm[g, 1, 1] * hm1 + Lm[g, 1, 2] * hm2
            u2 = Lm[g, 2, 0] * hm0 + Lm[g, 2, 1] * hm1 + Lm[g, 2, 2] * hm2
            v0 = n1 * dx2 - n2 * dx1
            v1 = n2 * dx0 - n0 * dx2
            v2 = n0 * dx1 - n1 * dx0
        iL = 1.0 / L
        # dth_m = (dth_a + dth_b)/2 - h ps^ (dth_b - dth_a)
        for i in range(3):
            for jj in range(NC):
                wk[_THM, i, jj] = 0.0
                wk[_DK, i, jj] = 0.0
            wk[_THM, i, 3 + i] = 0.5
            wk[_THM, i, 6 + i] = 0.5
        for blk in (3, 6):
            sg = 1.0 if blk == 3 else -1.0
            wk[_THM, 0, blk + 1] -= sg * h * p2
            wk[_THM, 0, blk + 2] += sg * h * p1
            wk[_THM, 1, blk + 0] += sg * h * p2
            wk[_THM, 1, blk + 2] -= sg * h * p0
            wk[_THM, 2, blk + 0] -= sg * h * p1
            wk[_THM, 2, blk + 1] += sg * h * p0
        # DG = L^-1 Lm^T (Ddx + dx^ Dthm),  Ddx = -I on the x_a columns
        _hat_set(dx0, dx1, dx2, wk, _THM, _T1, 1.0)
        for i in range(3):
            wk[_T1, i, i] -= 1.0
        for i in range(3):
            for jj in range(NC):
                wk[_DG, i, jj] = (Lm[g, 0, i] * wk[_T1, 0, jj] + Lm[g, 1, i] * wk[_T1, 1, jj]
                                  + Lm[g, 2, i] * wk[_T1, 2, jj]) * iL
        # DK = L^-1 H^-1 Lm^T Dw,  Dw = -I on theta_a, +I on theta_b
        for col in range(3):
            t0 = -Lm[g, col, 0]
            t1 = -Lm[g, col, 1]
            t2 = -Lm[g, col, 2]
            pt = P0 * t0 + P1 * t1 + P2 * t2
            k0 = (ic * t0 - beta * P0 * pt) * iL
            k1 = (ic * t1 - beta * P1 * pt) * iL
            k2 = (ic * t2 - beta * P2 * pt) * iL
            wk[_DK, 0, 3 + col] = k0
            wk[_DK, 1, 3 + col] = k1
            wk[_DK, 2, 3 + col] = k2
            wk[_DK, 0, 6 + col] = -k0
            wk[_DK, 1, 6 + col] = -k1
            wk[_DK, 2, 6 + col] = -k2
        # Dn, Dm = C [DG; DK]
        for i in range(3):
            for jj in range(NC):
                a = 0.0
                b = 0.0
                for k in range(3):
                    a += Csec[g, i, k] * wk[_DG, k, jj] + Csec[g, i, 3 + k] * wk[_DK, k, jj]
                    b += Csec[g, 3 + i, k] * wk[_DG, k, jj] + Csec[g, 3 + i, 3 + k] * wk[_DK, k, jj]
                wk[_DN, i, jj] = a
                wk[_DM, i, jj] = b
        # Dns = -ns^ Dthm + Lm Dn
        _hat_set(n0, n1, n2, wk, _THM, _DNS, -1.0)
        _lm_mul(Lm, g, wk, _DN, _DNS, 1.0)
        # Dmu = -mu^ Dthm + Lm (H^-1 Dm + A_m L DK), the last term from d(H^-1)/dPsi m:
        #   A_m = 2 ic' m Psi^T - 2 beta' (Psi.m) Psi Psi^T - beta (Psi.m) I - beta Psi m^T
        pmg = P0 * mg0 + P1 * mg1 + P2 * mg2
        for jj in range(NC):
            pt = P0 * wk[_DM, 0, jj] + P1 * wk[_DM, 1, jj] + P2 * wk[_DM, 2, jj]
            d0 = L * wk[_DK, 0, jj]
            d1 = L * wk[_DK, 1, jj]
            d2 = L * wk[_DK, 2, jj]
            a = P0 * d0 + P1 * d1 + P2 * d2
            bm = mg0 * d0 + mg1 * d1 + mg2 * d2
            c1 = 2.0 * dic * a
            c2 = 2.0 * dbeta * pmg * a + beta * bm
            wk[_T2, 0, jj] = ic * wk[_DM, 0, jj] - beta * P0 * pt + c1 * mg0 - c2 * P0 \
                - beta * pmg * d0
            wk[_T2, 1, jj] = ic * wk[_DM, 1, jj] - beta * P1 * pt + c1 * mg1 - c2 * P1 \
                - beta * pmg * d1
            wk[_T2, 2, jj] = ic * wk[_DM, 2, jj] - beta * P2 * pt + c1 * mg2 - c2 * P2 \
                - beta * pmg * d2
        _hat_set(u0, u1, u2, wk, _THM, _DMU, -1.0)
        _lm_mul(Lm, g, wk, _T2, _DMU, 1.0)
        # Dv = -dx^ Dns + ns^ Ddx   (ns^ Ddx = -ns^ on the x_a columns)
        _hat_set(dx0, dx1, dx2, wk, _DNS, _DV, -1.0)
        wk[_DV, 0, 1] += n2
        wk[_DV, 0, 2] -= n1
        wk[_DV, 1, 0] -= n2
        wk[_DV, 1, 2] += n0
        wk[_DV, 2, 0] += n1
        wk[_DV, 2, 1] -= n0
        # Dps = -ps^ Dthm + L Lm DK
        _hat_set(p0, p1, p2, wk, _THM, _DPS, -1.0)
        _lm_mul(Lm, g, wk, _DK, _DPS, L)
        # Dvp = -ps^ Dv + v^ Dps
        _hat_set(p0, p1, p2, wk, _DV, _DVP, -1.0)
        _hat_mul(v0, v1, v2, wk, _DPS, _DVP, 1.0)
        # w = v x psi_s of the geometric resultants (for d(t4/2) w)
        w0 = v1 * p2 - v2 * p1
        w1 = v2 * p0 - v0 * p2
        w2 = v0 * p1 - v1 * p0
        for i in range(3):
            wi = w0 if i == 0 else (w1 if i == 1 else w2)
            for jj in range(NC):
                kx = wk[_DNS, i, jj]
                kt = 0.5 * wk[_DV, i, jj]
                a = L * (P0 * wk[_DK, 0, jj] + P1 * wk[_DK, 1, jj] + P2 * wk[_DK, 2, jj])
                kp = h * wk[_DVP, i, jj] + dt4 * a * wi
                km = wk[_DMU, i, jj]
                ka = kt + kp - km          # row theta_a
                kb = kt - kp + km          # row theta_b
                if jj < 3:                 # x_a column, and x_b = -x_a
                    Kd[e, i, jj] -= kx
                    Kl[e + 1, i, jj] += kx
                    Kd[e, 3 + i, jj] += ka
                    Kl[e + 1, 3 + i, jj] += kb
                    Ku[e, i, jj] += kx
                    Kd[e + 1, i, jj] -= kx
                    Ku[e, 3 + i, jj] -= ka
                    Kd[e + 1, 3 + i, jj] -= kb
                elif jj < 6:               # theta_a column
                    Kd[e, i, jj] -= kx
                    Kl[e + 1, i, jj] += kx
                    Kd[e, 3 + i, jj] += ka
                    Kl[e + 1, 3 + i, jj] += kb
                else:                      # theta_b column
                    Ku[e, i, jj - 3] -= kx
                    Kd[e + 1, i, jj - 3] += kx
                    Ku[e, 3 + i, jj - 3] += ka
                    Kd[e + 1, 3 + i, jj - 3] += kb


@njit(cache=True)
def contact(X, n, kind, rad, oc, oa, r, kpen, dpen, res, Kd, fc):
    """Penalty contact of nodes 1..n-1 of rod r (tube radius included in ``rad``) with
    the object (centre oc[r], axis oa[r]); adds the reaction to res (as -force) and
    its derivative to Kd; fc[i] = normal force magnitude (N)."""
    for i in range(1, n):
        fc[i] = 0.0
        d0 = X[i, 0] - oc[r, 0]
        d1 = X[i, 1] - oc[r, 1]
        d2 = X[i, 2] - oc[r, 2]
        a0, a1, a2 = oa[r, 0], oa[r, 1], oa[r, 2]
        if kind == 2:
            s = d0 * a0 + d1 * a1 + d2 * a2
            d0 -= s * a0
            d1 -= s * a1
            d2 -= s * a2
        dist = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        p = rad - dist
        if p <= 0.0 or dist < 1e-12:
            continue
        if p < dpen:
            f = 0.5 * kpen * p * p / dpen
            df = kpen * p / dpen
        else:
            f = kpen * (p - 0.5 * dpen)
            df = kpen
        fc[i] = f
        nv0, nv1, nv2 = d0 / dist, d1 / dist, d2 / dist
        res[i, 0] -= f * nv0
        res[i, 1] -= f * nv1
        res[i, 2] -= f * nv2
        for a in range(3):
            na = nv0 if a == 0 else (nv1 if a == 1 else nv2)
            aa = a0 if a == 0 else (a1 if a == 1 else a2)
            for b in range(3):
                nb_ = nv0 if b == 0 else (nv1 if b == 1 else nv2)
                ab = a0 if b == 0 else (a1 if b == 1 else a2)
                Pab = 1.0 if a == b else 0.0
                if kind == 2:
                    Pab -= aa * ab
                Kd[i, a, b] += df * na * nb_ - f * (Pab - na * nb_) / dist


@njit(cache=True)
def assemble(X, q, fc, r0, n_el, Le, Floc,
             pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
             E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
             cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
             gp, P, Pu, gi0, gw, gxH, use_table,
             sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
             okind, orad, oc, oa, kpen, dpen,
             res, Kd, Ku, Kl, want_K, Fref, Lref, Psi, Lm, st, sres, Csec, wk):
    """Residual and block tangent of rod r0 (X (n, 3), q (n, 4)); see _planar.assemble."""
    n = n_el + 1
    g0 = r0 * n_el
    kinematics(X, q, g0, n_el, Le, Psi, Lm, st)
    if law == 0:
        nbad = sections(g0, n_el, st, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
                        E_inf, decay, gE, Et, e_b, h_b, e_t, h_t, gp, P, Pu, gi0, gw, gxH,
                        use_table, sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                        g_b, g_t, hs_b, hs_t, sres, Csec)
    else:
        nbad = sections_cl(g0, n_el, st, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell,
                           cell_zone, E_inf, nu, decay, gE, Et, e_b, h_b, e_t, h_t, cq_b,
                           cqh_b, cq_t, cqh_t, pt_cc, gp, P, Pu, gi0, gw, gxH, use_table,
                           sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b,
                           g_t, hs_b, hs_t, sres, Csec)
    for i in range(n):
        for a in range(6):
            res[i, a] = 0.0
            if want_K:
                for b in range(6):
                    Kd[i, a, b] = 0.0
                    Ku[i, a, b] = 0.0
                    Kl[i, a, b] = 0.0
    element_forces(X, g0, n_el, Le, Psi, Lm, sres, sres, Csec, res, Kd, Ku, Kl, want_K, wk)
    for a in range(3):
        res[n - 1, a] -= Floc[a]
    if okind > 0 and kpen > 0.0:
        contact(X, n, okind, orad, oc, oa, r0, kpen, dpen, res, Kd, fc)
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
           cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
           gp, P, Pu, gi0, gw, gxH, use_table,
           sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
           okind, orad, oc, oa, res, rs, Kd, Ku, Kl, dx, S, piv, Cp, dp, opts,
           Psi, Lm, st, sres, sr_b, Csec, wk):
    """Newton from (Xb, qb); on success (Xit, qit) is the solution. (converged, iters).
    Same line search and stopping rules as ``_planar.newton``."""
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
                              h_t, cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
                              gp, P, Pu, gi0, gw, gxH, use_table, sh_off, sh_cell, sh_As,
                              sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t, okind,
                              orad, oc, oa, kpen, dpen, res, Kd, Ku, Kl, False, Fref, Lref,
                              Psi, Lm, st, sres, Csec, wk)
    if nbad > 0:
        return False, 0
    g0 = r0 * n_el
    for it in range(max_it):
        if rmax <= tol:
            return True, it
        # Tangent only when needed; first iteration with the geometric stiffness of
        # the base state's resultants sr_b (see _planar.newton).
        for i in range(n):
            for a in range(6):
                rs[i, a] = 0.0
                for b in range(6):
                    Kd[i, a, b] = 0.0
                    Ku[i, a, b] = 0.0
                    Kl[i, a, b] = 0.0
        element_forces(Xit, g0, n_el, Le, Psi, Lm, sres, sr_b if it == 0 else sres, Csec, rs,
                       Kd, Ku, Kl, True, wk)
        if okind > 0 and kpen > 0.0:
            contact(Xit, n, okind, orad, oc, oa, r0, kpen, dpen, rs, Kd, fc)
        for i in range(n):
            for a in range(6):
                res[i, a] = -res[i, a]
        if not block_tridiag_solve(Kd, Ku, Kl, res, dx, n, 6, S, piv, Cp, dp):
            return False, it + 1
        alpha = 1.0
        accepted = False
        r2_old = r2
        rmax_old = rmax
        gd0 = -dot_nodes(dx, res, n, 6)          # res holds -r(0) here
        for ls in range(max_ls):
            for i in range(n):
                for a in range(3):
                    Xtry[i, a] = Xit[i, a] + alpha * dx[i, a]
                rotate_quat(qit, i, alpha * dx[i, 3], alpha * dx[i, 4], alpha * dx[i, 5], qtry)
            nbad, rmax, r2 = assemble(Xtry, qtry, fc, r0, n_el, Le, Floc, pt_off, pt_x, pt_y,
                                      pt_ws, pt_wg, pt_cell, cell_zone, E_inf, decay, gE, Et,
                                      e_b, h_b, e_t, h_t, cq_b, cqh_b, cq_t, cqh_t, pt_cc,
                                      law, nu, gp, P, Pu, gi0, gw, gxH, use_table,
                                      sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                                      g_b, g_t, hs_b, hs_t, okind, orad, oc, oa, kpen, dpen,
                                      res, Kd, Ku, Kl, False, Fref, Lref,
                                      Psi, Lm, st, sres, Csec, wk)
            g = dot_nodes(dx, res, n, 6) if nbad == 0 else 0.0
            accepted, alpha_next = line_search_next(alpha, gd0, g, r2, r2_old, rmax, rmax_old,
                                                    tol, nbad)
            if accepted:
                break
            alpha = alpha_next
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
def work_sizes(R, n, n_pts, nb, n_g, n_sh, n_cq, n_cqh, n_cells, n_z):
    """(floats, ints) of ``batch_step``'s work buffers (R rods of n nodes)."""
    nf = (15 * R * n + 7 * n + material_size(n_pts, nb, n_g, n_sh, n_cq, n_cqh)
          + stimulus_size(n_cells, n_z, nb) + newton_size(n, 6, n_g) + 3 + 12 * n_g
          + N_WK * 3 * NC)
    return nf, n_cells + 6


@njit(cache=True)
def batch_step(Xc_all, qc_all, fcc_all, e_c_all, h_c_all, g_c_all, hs_c_all, sr_c_all,
               cq_c_all, cqh_c_all, pH_c_all, T_c_all, F_c_all, t_c,
               pH_bath_all, T_set_all, dt, F_new_all, active, n_el, Le,
               pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, sh_off, sh_cell, sh_As, sh_Ag,
               sh_Jw, sh_Jg, pt_cc, cell_zone, cell_tau, gp, P, Pu, lnJ, sp, pE, ptau, opts,
               rod_rot, okind, orad, oc, oa, conv, iters, nsub, wbuf, ibuf):
    """One step for every active copy b of the leading batch axis (sub-steps with
    cut-back; a copy's committed arrays change only when its whole step converged).
    wbuf, ibuf: float and int work buffers (``_workspace``; zero where never written)."""
    B = Xc_all.shape[0]
    R = Xc_all.shape[1]
    n = n_el + 1
    nb = h_c_all.shape[2]
    n_g = g_c_all.shape[1]
    n_cells = pH_c_all.shape[1]
    n_z = T_c_all.shape[1]
    n_pts = e_c_all.shape[1]
    n_sh = hs_c_all.shape[1]
    n_cq = cq_c_all.shape[2]
    n_cqh = cqh_c_all.shape[2]
    nf, ni = work_sizes(R, n, n_pts, nb, n_g, n_sh, n_cq, n_cqh, n_cells, n_z)
    wbuf, ibuf = fit_buffers(wbuf, ibuf, nf, ni)
    Xs, o = take3(wbuf, 0, R, n, 3)
    qs, o = take3(wbuf, o, R, n, 4)
    Xit, o = take3(wbuf, o, R, n, 3)
    qit, o = take3(wbuf, o, R, n, 4)
    fct, o = take2(wbuf, o, R, n)
    Xtry, o = take2(wbuf, o, n, 3)
    qtry, o = take2(wbuf, o, n, 4)
    (e_s, e_t, h_s, h_t, g_s, g_t, hs_s, hs_t, cq_s, cq_t, cqh_s, cqh_t,
     o) = material_views(wbuf, o, n_pts, nb, n_g, n_sh, n_cq, n_cqh)
    (pH_end, lnJ0, lnJ1, pH_sub, gw, gxH, T_end, dxi, decay, gE, Et,
     o) = stimulus_views(wbuf, o, n_cells, n_z, nb)
    res, rs, Kd, Ku, Kl, dx, S, Cp, dp, st, sres, sr_s, Csec, o = newton_views(wbuf, o, n, 6,
                                                                              n_g)
    Floc, o = take1(wbuf, o, 3)
    Psi, o = take2(wbuf, o, n_g, 3)
    Lm, o = take3(wbuf, o, n_g, 3, 3)
    wk, o = take3(wbuf, o, N_WK, 3, NC)
    gi0, oi = take1(ibuf, 0, n_cells)
    piv, oi = take1(ibuf, oi, 6)
    equil = opts[OP_EQUIL] != 0.0
    use_table = opts[OP_TABLE] != 0.0
    tau_T = opts[OP_TAUT]
    max_cut = int(opts[OP_MAXCUT])
    E_inf = sp[SP_EINF]
    Gfac = 0.5 / (1.0 + sp[SP_NU])
    Ggel = gp[GP_G] / gp[GP_LAM0]
    n_pH = P.shape[0]
    law = int(opts[OP_LAW])
    nu = sp[SP_NU]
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
        sr_c = sr_c_all[b]
        cq_c = cq_c_all[b]
        cqh_c = cqh_c_all[b]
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
        # base state of the sub-steps: the committed arrays themselves (the kernels only
        # read a base) until a sub-step short of the step's end converges, then the
        # private copies *_s; the committed arrays are written once, when the whole step
        # has converged (a copy of each state array per step instead of three)
        Xb = Xc
        qb = qc
        e_b = e_c
        h_b = h_c
        g_b = g_c
        hs_b = hs_c
        sr_b = sr_c
        cq_b = cq_c
        cqh_b = cqh_c
        if law != 0:                # the lateral state exists for the compliant law only
            _copy2(cq_c, cq_t)      # warm start of the lateral solves: this copy's state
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
                ok, it = newton(Xb[r], qb[r], Xit[r], qit[r], Xtry, qtry, fct[r], r, n_el, Le,
                                Floc, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
                                E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
                                cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
                                gp, P, Pu, gi0, gw, gxH, use_table,
                                sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                                g_b, g_t, hs_b, hs_t, okind, orad, oc, oa,
                                res, rs, Kd, Ku, Kl, dx, S, piv, Cp, dp, opts,
                                Psi, Lm, st, sres, sr_b, Csec, wk)
                it_total += it
                if not ok:
                    all_ok = False
                    break
            if all_ok:
                alpha = a1
                nsub_b += 1
                dalpha = min(2.0 * dalpha, 1.0)
                if alpha < 1.0:
                    # the next sub-step's base: this one's trial state
                    _copy3(Xit, Xs)
                    _copy3(qit, qs)
                    copy_material_state(e_t, h_t, g_t, hs_t, sres, cq_t, cqh_t, e_s, h_s,
                                        g_s, hs_s, sr_s, cq_s, cqh_s, law)
                    Xb = Xs
                    qb = qs
                    e_b = e_s
                    h_b = h_s
                    g_b = g_s
                    hs_b = hs_s
                    sr_b = sr_s
                    cq_b = cq_s
                    cqh_b = cqh_s
            else:
                cuts += 1
                if cuts > max_cut:
                    failed = True
                    break
                dalpha *= 0.5
                if law != 0:
                    _copy2(cq_b, cq_t)
        conv[b] = not failed
        iters[b] = it_total
        nsub[b] = nsub_b
        if failed:
            continue
        # commit the last sub-step's trial state (it matches Xit, qit: ``newton``)
        _copy3(Xit, Xc)
        _copy3(qit, qc)
        _copy2(fct, fcc)
        copy_material_state(e_t, h_t, g_t, hs_t, sres, cq_t, cqh_t, e_c, h_c, g_c, hs_c,
                            sr_c, cq_c, cqh_c, law)
        _copy1(pH_end, pH_c)
        _copy1(T_end, T_c)
        _copy1(F_new, F_c)
        t_c[b] += dt_b
