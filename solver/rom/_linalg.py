"""Small dense LU and a block-tridiagonal solver for rod tangents (numba, in place).

A rod with a clamped node 0 has nodes 1..n-1 as unknowns, each a block of ``nd``
DOFs (3 planar, 6 in 3D). Element e couples nodes e and e+1, so the tangent is block
tridiagonal: diagonal blocks Kd[i], upper Ku[i] = K(i, i+1), lower Kl[i] = K(i, i-1).
Block Thomas elimination with partial pivoting inside each block; cost O(n nd^3),
no allocation (work arrays passed in). Returns False on a (near) singular pivot.
"""
import math

from numba import literally, njit


@njit(cache=True)
def lu_factor(A, piv, nd):
    """In-place LU with partial pivoting of A[:nd, :nd]; False if singular."""
    literally(nd)
    amax = 0.0
    for i in range(nd):
        for j in range(nd):
            a = abs(A[i, j])
            if a > amax:
                amax = a
    if not (amax > 0.0) or not math.isfinite(amax):
        return False
    tiny = 1e-300 + 1e-15 * amax
    for k in range(nd):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, nd):
            a = abs(A[i, k])
            if a > big:
                big = a
                p = i
        if not (big > tiny):
            return False
        piv[k] = p
        if p != k:
            for j in range(nd):
                t = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = t
        inv = 1.0 / A[k, k]
        for i in range(k + 1, nd):
            A[i, k] *= inv
            f = A[i, k]
            for j in range(k + 1, nd):
                A[i, j] -= f * A[k, j]
    return True


@njit(cache=True)
def block_tridiag_solve(Kd, Ku, Kl, rhs, x, n, nd, S, piv, Cp, dp):
    """Solve for nodes 1..n-1: Kd[i] x_i + Kl[i] x_{i-1} + Ku[i] x_{i+1} = rhs[i].

    Kd, Ku, Kl (n, nd, nd), rhs/x (n, nd); x[0] is set to 0. Inputs are not modified.
    Work: S (nd, nd), piv (nd,), Cp (n, nd, nd), dp (n, nd). Index-based throughout
    (no array views: each view costs a reference-count round trip). ``nd`` is a
    compile-time literal (``literally``): fixed-size loops, 1.7x faster for nd = 6.
    """
    literally(nd)
    for a in range(nd):
        x[0, a] = 0.0
    for i in range(1, n):
        # S = Kd[i] - Kl[i] Cp[i-1];  d = rhs[i] - Kl[i] dp[i-1]
        for a in range(nd):
            for b in range(nd):
                S[a, b] = Kd[i, a, b]
            dp[i, a] = rhs[i, a]
        if i > 1:
            for a in range(nd):
                for c in range(nd):
                    l = Kl[i, a, c]
                    for b in range(nd):
                        S[a, b] -= l * Cp[i - 1, c, b]
                    dp[i, a] -= l * dp[i - 1, c]
        if not lu_factor(S, piv, nd):
            return False
        # forward/back substitution for dp[i] and the nd columns of Cp[i] (the last
        # node's Cp is never read; computing it keeps the loops branch-free)
        for a in range(nd):
            for b in range(nd):
                Cp[i, a, b] = Ku[i, a, b]
        for k in range(nd):
            p = piv[k]
            if p != k:
                t = dp[i, k]
                dp[i, k] = dp[i, p]
                dp[i, p] = t
                for c in range(nd):
                    t = Cp[i, k, c]
                    Cp[i, k, c] = Cp[i, p, c]
                    Cp[i, p, c] = t
        for r in range(1, nd):
            for j in range(r):
                f = S[r, j]
                dp[i, r] -= f * dp[i, j]
                for c in range(nd):
                    Cp[i, r, c] -= f * Cp[i, j, c]
        for r in range(nd - 1, -1, -1):
            for j in range(r + 1, nd):
                f = S[r, j]
                dp[i, r] -= f * dp[i, j]
                for c in range(nd):
                    Cp[i, r, c] -= f * Cp[i, j, c]
            inv = 1.0 / S[r, r]
            dp[i, r] *= inv
            for c in range(nd):
                Cp[i, r, c] *= inv
    for a in range(nd):
        x[n - 1, a] = dp[n - 1, a]
    for i in range(n - 2, 0, -1):
        for a in range(nd):
            s = dp[i, a]
            for b in range(nd):
                s -= Cp[i, a, b] * x[i + 1, b]
            x[i, a] = s
    for i in range(1, n):
        for a in range(nd):
            if not math.isfinite(x[i, a]):
                return False
    return True


@njit(cache=True)
def _copy1(src, dst):
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def _copy2(src, dst):
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


@njit(cache=True)
def _copy3(src, dst):
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            for k in range(src.shape[2]):
                dst[i, j, k] = src[i, j, k]


@njit(cache=True, inline="always")
def copy_material_state(e, h, g, hs, sr, cq, cqh, e_d, h_d, g_d, hs_d, sr_d, cq_d, cqh_d,
                        law):
    """One copy's material state (SMP fibres, shear, section resultants and, for the
    compliant law (law != 0), the cores' lateral state) into the *_d arrays: the batch
    kernels' sub-step base and commit."""
    _copy1(e, e_d)
    _copy2(h, h_d)
    _copy2(g, g_d)
    _copy3(hs, hs_d)
    _copy2(sr, sr_d)
    if law != 0:
        _copy2(cq, cq_d)
        _copy2(cqh, cqh_d)


@njit(cache=True)
def dot_nodes(a, b, n, nd):
    """sum over nodes 1..n-1 and DOFs of a * b (virtual work of an increment)."""
    s = 0.0
    for i in range(1, n):
        for k in range(nd):
            s += a[i, k] * b[i, k]
    return s


@njit(cache=True)
def line_search_next(alpha, g0, g, r2, r2_old, rmax, rmax_old, tol, nbad):
    """Accept the trial alpha of a Newton step, or propose the next one.

    Accepted: any finite, admissible trial (no bad fibre) that reaches the tolerance,
    lowers the scaled residual norm (Armijo 1e-4), or satisfies the projected-residual
    (energy) condition |dx . r(alpha)| <= 0.9 |dx . r(0)| along a descent direction
    (g0 < 0). The last one lets a flexible rod take the full geometrically nonlinear step
    whose residual norm transiently grows. Otherwise the step is shortened: a secant
    estimate on g when the step overshot (g > 0), clamped to [0.1, 0.5] alpha, else
    halving. Returns (accepted, next alpha).
    """
    if nbad == 0 and math.isfinite(r2):
        if rmax <= tol or r2 <= (1.0 - 1e-4 * alpha) * r2_old \
                or (rmax_old < 1e3 * tol and rmax < 1e3 * tol):
            return True, alpha
        if g0 < 0.0 and abs(g) <= 0.9 * abs(g0):
            return True, alpha
        if g0 < 0.0 and g > 0.0:
            a = alpha * g0 / (g0 - g)
            return False, min(max(a, 0.1 * alpha), 0.5 * alpha)
    return False, 0.5 * alpha
