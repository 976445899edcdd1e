"""Numba kernels that read the ROM's raw state arrays into observation quantities.

One call per control step replaces ~100 small NumPy operations (measured: the NumPy
version cost ~1 ms per single-env step, these kernels a few microseconds).
Outputs per copy b and rod r: tip position (global, mm), tip tangent (global, unit),
bending curvatures (Kx, Ky per element, 1/mm), gel swelling ratio per cell.
"""
import math

from numba import njit

from solver.rom._gel_fiber import jfree_ln


@njit(cache=True)
def planar_state(Q, iu, Le, R, origin, axis_off, tip, tan, kap):
    """Q (B, 1, n, 3) = (u, z, theta). Writes tip (B,1,3), tan (B,1,3), kap (B,1,n_el,2)."""
    B, nr, n = Q.shape[0], Q.shape[1], Q.shape[2]
    for b in range(B):
        for r in range(nr):
            pl = [0.0, 0.0, 0.0]
            tl = [0.0, 0.0, 0.0]
            pl[iu] = Q[b, r, n - 1, 0]
            pl[2] = Q[b, r, n - 1, 1]
            th = Q[b, r, n - 1, 2]
            tl[iu] = math.sin(th)
            tl[2] = math.cos(th)
            for i in range(3):
                s = origin[r, i]
                t = 0.0
                for j in range(3):
                    s += R[r, i, j] * (pl[j] + axis_off[j])
                    t += R[r, i, j] * tl[j]
                tip[b, r, i] = s
                tan[b, r, i] = t
            for e in range(n - 1):
                k = (Q[b, r, e + 1, 2] - Q[b, r, e, 2]) / Le
                if iu == 0:
                    kap[b, r, e, 0] = 0.0
                    kap[b, r, e, 1] = k
                else:
                    kap[b, r, e, 0] = -k
                    kap[b, r, e, 1] = 0.0


@njit(cache=True)
def rod3d_state(X, q, Le, R, origin, axis_off, tip, tan, kap):
    """X (B,R,n,3), q (B,R,n,4) unit quaternions (w, x, y, z)."""
    B, nr, n = X.shape[0], X.shape[1], X.shape[2]
    for b in range(B):
        for r in range(nr):
            w, x, y, z = q[b, r, n - 1, 0], q[b, r, n - 1, 1], q[b, r, n - 1, 2], q[b, r, n - 1, 3]
            tl0 = 2.0 * (x * z + w * y)
            tl1 = 2.0 * (y * z - w * x)
            tl2 = 1.0 - 2.0 * (x * x + y * y)
            for i in range(3):
                s = origin[r, i]
                for j in range(3):
                    s += R[r, i, j] * (X[b, r, n - 1, j] + axis_off[j])
                tip[b, r, i] = s
                tan[b, r, i] = R[r, i, 0] * tl0 + R[r, i, 1] * tl1 + R[r, i, 2] * tl2
            for e in range(n - 1):
                aw, ax, ay, az = q[b, r, e, 0], q[b, r, e, 1], q[b, r, e, 2], q[b, r, e, 3]
                bw, bx, by, bz = (q[b, r, e + 1, 0], q[b, r, e + 1, 1], q[b, r, e + 1, 2],
                                  q[b, r, e + 1, 3])
                # relative rotation conj(a) * b
                rw = aw * bw + ax * bx + ay * by + az * bz
                vx = aw * bx - bw * ax - (ay * bz - az * by)
                vy = aw * by - bw * ay - (az * bx - ax * bz)
                vz = aw * bz - bw * az - (ax * by - ay * bx)
                if rw < 0.0:
                    rw, vx, vy, vz = -rw, -vx, -vy, -vz
                nv = math.sqrt(vx * vx + vy * vy + vz * vz)
                if nv > 1e-300:
                    f = 2.0 * math.atan2(nv, rw) / nv
                else:
                    f = 2.0
                kap[b, r, e, 0] = f * vx / Le
                kap[b, r, e, 1] = f * vy / Le


@njit(cache=True)
def swelling_ratio(pH_eff, pH0, dpH, lnJ, ref_ln, out):
    """(J_free(pH_eff) / J_free(ref))^(1/3) per copy and cell."""
    for b in range(pH_eff.shape[0]):
        for c in range(pH_eff.shape[1]):
            out[b, c] = math.exp((jfree_ln(pH_eff[b, c], pH0, dpH, lnJ) - ref_ln) / 3.0)
