"""Donnan equilibrium and osmotic pressure of the pH gel: scalar numba kernels.

All densities are normalised, x = v c. Inputs per call: J (swelling ratio relative to
the dry network), xH (bath H+), xm (bath anion = salt cation + H+), f, k (= v N_A Ka).
The Donnan ratio r = c_H / cbar_H solves

    xm (r - 1/r) = (f/J) k / (k + r xH)          (inside electroneutrality)

whose left side rises and right side falls in r, so the root is unique and lies in
[1, 1 + f/(J xm)]. We solve it in s = ln r with a bracketed Newton iteration.
"""
import math

from numba import njit


@njit(cache=True)
def donnan_log_ratio(J, xH, xm, f, k):
    """ln r of the Donnan ratio; 0 for an uncharged gel. Never NaN for J > 0."""
    if f <= 0.0:
        return 0.0
    a = f / J
    lo = 0.0
    hi = math.log1p(a / xm)
    q = a / xm
    s = math.log(0.5 * (q + math.sqrt(q * q + 4.0)))   # root when fully dissociated
    if s > hi:
        s = hi
    for _ in range(200):
        es = math.exp(s)
        den = k + xH * es
        g = 2.0 * xm * math.sinh(s) - a * k / den
        if g > 0.0:
            hi = s
        else:
            lo = s
        dg = 2.0 * xm * math.cosh(s) + a * k * xH * es / (den * den)
        s_new = s - g / dg
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 1e-15 * (1.0 + abs(s)):
            return s_new
        s = s_new
        if hi - lo <= 1e-16 * (1.0 + hi):
            return s
    return s


@njit(cache=True)
def pi_ion(J, xH, xm, f, k):
    """v Pi_ion / kT and its J-derivative. Returns (pi, dpi_dJ)."""
    if f <= 0.0:
        return 0.0, 0.0
    s = donnan_log_ratio(J, xH, xm, f, k)
    r = math.exp(s)
    sh = math.sinh(0.5 * s)
    p = 4.0 * xm * sh * sh                    # = xm (r - 1)^2 / r
    den = k + r * xH
    a = f / J
    G_r = xm * (1.0 + 1.0 / (r * r)) + a * k * xH / (den * den)
    G_J = (a / J) * k / den
    dr_dJ = -G_J / G_r
    dp = xm * (1.0 - 1.0 / (r * r)) * dr_dJ
    return p, dp


@njit(cache=True)
def pi_sol(J, chi):
    """v Pi_sol / kT and its J-derivative for J > 1. Returns (pi, dpi_dJ)."""
    iJ = 1.0 / J
    p = -(math.log1p(-iJ) + iJ + chi * iJ * iJ)
    dp = -(iJ * iJ / (J - 1.0) - 2.0 * chi * iJ * iJ * iJ)
    return p, dp


@njit(cache=True)
def osmotic_pressure(J, xH, xm, Nv, chi, f, k):
    """Total v Pi / kT and its J-derivative (normalised by kT/v)."""
    ps, dps = pi_sol(J, chi)
    pi_, dpi_ = pi_ion(J, xH, xm, f, k)
    return ps + pi_, dps + dpi_


@njit(cache=True)
def free_swelling_residual(J, xH, xm, Nv, chi, f, k):
    """Stress-free condition of the free gel (normalised), and its J-derivative."""
    c = J ** (-1.0 / 3.0)
    p, dp = osmotic_pressure(J, xH, xm, Nv, chi, f, k)
    h = Nv * (c - 1.0 / J) - p
    dh = Nv * (-c / (3.0 * J) + 1.0 / (J * J)) - dp
    return h, dh


@njit(cache=True)
def free_swelling_J(xH, xm, Nv, chi, f, k):
    """Free-swelling volume ratio J (dry reference): the smallest root of the
    stress-free condition, found on u = ln(J - 1) by bracketing and safeguarded Newton."""
    u_lo = math.log(1e-12)
    u_hi = 0.0
    # march the upper bracket out until the residual turns positive
    for _ in range(80):
        h, _d = free_swelling_residual(1.0 + math.exp(u_hi), xH, xm, Nv, chi, f, k)
        if h > 0.0:
            break
        u_lo = u_hi
        u_hi += 1.0
    u = 0.5 * (u_lo + u_hi)
    for _ in range(300):
        e = math.exp(u)
        h, dh = free_swelling_residual(1.0 + e, xH, xm, Nv, chi, f, k)
        if h > 0.0:
            u_hi = u
        else:
            u_lo = u
        du = dh * e
        u_new = u - h / du if du > 0.0 else 0.5 * (u_lo + u_hi)
        if not (u_lo < u_new < u_hi):
            u_new = 0.5 * (u_lo + u_hi)
        if abs(u_new - u) <= 1e-14 * (1.0 + abs(u)) or u_hi - u_lo <= 1e-15 * (1.0 + abs(u)):
            u = u_new
            break
        u = u_new
    return 1.0 + math.exp(u)
