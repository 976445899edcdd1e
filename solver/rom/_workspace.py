"""Work arrays of the batch kernels as views of one preallocated flat buffer (numba).

A ``batch_step`` call allocated its ~40 work arrays (numba's allocator, ~60 ns each:
~2.5 us a call, 4 % of the bending block's control step). The model now holds one
float and one int buffer per kernel chunk, zero at construction, and each kernel carves
its work arrays from them in a fixed order (``take*``). Entries the kernels need zero
(trial entries nothing writes: a gel-only point's SMP state, a wall point's lateral
state, the planar kernel's out-of-plane strains) stay zero because nothing writes them;
every other entry is written before it is read within a call, as between the copies of
one call already. A buffer shorter than the kernel's ``work_sizes`` (an empty one, say)
is replaced by a fresh zero buffer: the old per-call allocation.
"""
import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def fit_buffers(wbuf, ibuf, nf, ni):
    """(wbuf, ibuf), each replaced by a fresh zero buffer where shorter than the kernel's
    ``work_sizes`` (nf floats, ni ints): the old per-call allocation."""
    if wbuf.shape[0] < nf:
        wbuf = np.zeros(nf)
    if ibuf.shape[0] < ni:
        ibuf = np.zeros(ni, dtype=np.int64)
    return wbuf, ibuf


@njit(cache=True, inline="always")
def take1(wk, o, a):
    """View wk[o:o + a] and the next offset."""
    return wk[o:o + a], o + a


@njit(cache=True, inline="always")
def take2(wk, o, a, b):
    """View of wk[o:] as an (a, b) array and the next offset."""
    return wk[o:o + a * b].reshape((a, b)), o + a * b


@njit(cache=True, inline="always")
def take3(wk, o, a, b, c):
    """View of wk[o:] as an (a, b, c) array and the next offset."""
    return wk[o:o + a * b * c].reshape((a, b, c)), o + a * b * c


@njit(cache=True, inline="always")
def material_size(n_pts, nb, n_g, n_sh, n_cq, n_cqh):
    """Floats of ``material_views``."""
    return 2 * n_pts * (1 + nb + n_cq + n_cqh) + 6 * n_g + 6 * n_sh * nb


@njit(cache=True, inline="always")
def material_views(wk, o, n_pts, nb, n_g, n_sh, n_cq, n_cqh):
    """Sub-step base (``*_s``) and trial (``*_t``) copies of one copy's material state
    (shapes of the committed arrays without the batch axis) and the next offset."""
    e_s, o = take1(wk, o, n_pts)
    e_t, o = take1(wk, o, n_pts)
    h_s, o = take2(wk, o, n_pts, nb)
    h_t, o = take2(wk, o, n_pts, nb)
    g_s, o = take2(wk, o, n_g, 3)
    g_t, o = take2(wk, o, n_g, 3)
    hs_s, o = take3(wk, o, n_sh, 3, nb)
    hs_t, o = take3(wk, o, n_sh, 3, nb)
    cq_s, o = take2(wk, o, n_pts, n_cq)
    cq_t, o = take2(wk, o, n_pts, n_cq)
    cqh_s, o = take2(wk, o, n_pts, n_cqh)
    cqh_t, o = take2(wk, o, n_pts, n_cqh)
    return e_s, e_t, h_s, h_t, g_s, g_t, hs_s, hs_t, cq_s, cq_t, cqh_s, cqh_t, o


@njit(cache=True, inline="always")
def stimulus_size(n_cells, n_z, nb):
    """Floats of ``stimulus_views``."""
    return 9 * n_cells + (3 + 2 * nb) * n_z


@njit(cache=True, inline="always")
def stimulus_views(wk, o, n_cells, n_z, nb):
    """A step's gel (per cell) and SMP (per zone) stimulus arrays and the next offset."""
    pH_end, o = take1(wk, o, n_cells)
    lnJ0, o = take1(wk, o, n_cells)
    lnJ1, o = take1(wk, o, n_cells)
    pH_sub, o = take1(wk, o, n_cells)
    gw, o = take2(wk, o, n_cells, 4)
    gxH, o = take1(wk, o, n_cells)
    T_end, o = take1(wk, o, n_z)
    dxi, o = take1(wk, o, n_z)
    decay, o = take2(wk, o, n_z, nb)
    gE, o = take2(wk, o, n_z, nb)
    Et, o = take1(wk, o, n_z)
    return pH_end, lnJ0, lnJ1, pH_sub, gw, gxH, T_end, dxi, decay, gE, Et, o


@njit(cache=True, inline="always")
def newton_size(n, nd, n_g):
    """Floats of ``newton_views``."""
    return 4 * n * nd + 4 * n * nd * nd + nd * nd + 54 * n_g


@njit(cache=True, inline="always")
def newton_views(wk, o, n, nd, n_g):
    """A rod's Newton arrays (n nodes of nd DOFs: residuals, tangent blocks, solve work)
    and its n_g sections' strains, resultants and tangents; the next offset."""
    res, o = take2(wk, o, n, nd)
    rs, o = take2(wk, o, n, nd)
    Kd, o = take3(wk, o, n, nd, nd)
    Ku, o = take3(wk, o, n, nd, nd)
    Kl, o = take3(wk, o, n, nd, nd)
    dx, o = take2(wk, o, n, nd)
    S, o = take2(wk, o, nd, nd)
    Cp, o = take3(wk, o, n, nd, nd)
    dp, o = take2(wk, o, n, nd)
    st, o = take2(wk, o, n_g, 6)
    sres, o = take2(wk, o, n_g, 6)
    sr_s, o = take2(wk, o, n_g, 6)
    Csec, o = take3(wk, o, n_g, 6, 6)
    return res, rs, Kd, Ku, Kl, dx, S, Cp, dp, st, sres, sr_s, Csec, o
