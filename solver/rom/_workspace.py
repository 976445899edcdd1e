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
from numba import njit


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
