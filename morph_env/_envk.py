"""Numba kernels of the env step: action mapping, stimulus cost and observation packing.

Pure functions on arrays, shared by the single (B = 1) and the vector envs.
"""
import math

from numba import njit


@njit(cache=True)
def map_actions(a, nz, lo_pH, hi_pH, lo_T, hi_T, dpH_max, dT_max, prev_pH, prev_T,
                pH_out, T_out):
    """Actions (B, 2 nz) in [-1, 1] (NaN -> 0, clipped) -> rate-limited setpoints."""
    B = a.shape[0]
    for b in range(B):
        for z in range(nz):
            for k in range(2):
                u = a[b, k * nz + z]
                if u != u:
                    u = 0.0
                u = min(1.0, max(-1.0, u))
                if k == 0:
                    v = lo_pH + 0.5 * (u + 1.0) * (hi_pH - lo_pH)
                    d = min(dpH_max, max(-dpH_max, v - prev_pH[b, z]))
                    pH_out[b, z] = min(14.0, max(0.0, prev_pH[b, z] + d))
                else:
                    v = lo_T + 0.5 * (u + 1.0) * (hi_T - lo_T)
                    d = min(dT_max, max(-dT_max, v - prev_T[b, z]))
                    T_out[b, z] = prev_T[b, z] + d


@njit(cache=True)
def stimulus_state(pH, T, lo_pH, hi_pH, lo_T, hi_T, T_lock, spent, locked):
    """Mean normalised stimulus (0..1) and whether every zone is below T_lock."""
    B, nz = pH.shape
    for b in range(B):
        s = 0.0
        lk = True
        for z in range(nz):
            s += min(1.0, max(0.0, (pH[b, z] - lo_pH) / (hi_pH - lo_pH)))
            s += min(1.0, max(0.0, (T[b, z] - lo_T) / (hi_T - lo_T)))
            if T[b, z] > T_lock:
                lk = False
        spent[b] = 0.5 * s / nz
        locked[b] = lk


@njit(cache=True)
def pack_observation(kap, tip, tan, swell, Wz, pH, T, logE, target_obs, steps, horizon, L,
                     lo_pH, hi_pH, lo_T, hi_T, clip, out):
    """Write the observation (B, n) in the documented part order, clipped to +-clip."""
    B = out.shape[0]
    R, n_el = kap.shape[1], kap.shape[2]
    n_cells, nz = Wz.shape
    nt = target_obs.shape[1]
    for b in range(B):
        k = 0
        for r in range(R):
            for e in range(n_el):
                for c in range(2):
                    out[b, k] = kap[b, r, e, c] * L
                    k += 1
        for r in range(R):
            for i in range(3):
                out[b, k] = tip[b, r, i] / L
                k += 1
        for r in range(R):
            for i in range(3):
                out[b, k] = tan[b, r, i]
                k += 1
        for z in range(nz):
            s = 0.0
            for c in range(n_cells):
                s += swell[b, c] * Wz[c, z]
            out[b, k] = 5.0 * (s - 1.0)
            k += 1
        for z in range(nz):
            out[b, k] = 2.0 * (pH[b, z] - lo_pH) / (hi_pH - lo_pH) - 1.0
            k += 1
        for z in range(nz):
            out[b, k] = 2.0 * (T[b, z] - lo_T) / (hi_T - lo_T) - 1.0
            k += 1
        for z in range(nz):
            out[b, k] = logE[b * nz + z]
            k += 1
        for i in range(nt):
            out[b, k] = target_obs[b, i]
            k += 1
        out[b, k] = 2.0 * steps[b] / max(horizon, 1) - 1.0
        k += 1
        for i in range(k):
            v = out[b, i]
            if v != v:
                v = 0.0
            out[b, i] = min(clip, max(-clip, v))


@njit(cache=True)
def log_moduli(E, out):
    for i in range(E.shape[0]):
        out[i] = math.log10(max(E[i], 1e-6)) - 2.0


def part_sizes(R, n_el, nz, nt):
    return {"curvature": 2 * R * n_el, "tip_position": 3 * R, "tip_tangent": 3 * R,
            "gel_swelling": nz, "bath_pH": nz, "temperature": nz, "smp_log_modulus": nz,
            "target": nt, "time": 1}




@njit(cache=True)
def pose_errors(tip, tan, targets, inv_L, d_out, c_out):
    """Curl task errors per copy: |tip / L - target position| and the cosine between the
    tip tangent and the target tangent (clipped to [-1, 1]). tip, tan: (B, 3)."""
    for b in range(tip.shape[0]):
        s = 0.0
        c = 0.0
        for k in range(3):
            u = tip[b, k] * inv_L - targets[b, k]
            s += u * u
            c += tan[b, k] * targets[b, 3 + k]
        d_out[b] = math.sqrt(s)
        c_out[b] = min(1.0, max(-1.0, c))
