"""Range checks and staging of a step's stimulus arrays (numba): numpy's min / max on a
(B, n_zones) array cost ~1.3 us each per call, most of ``RomModel.step``'s own time at
batch 1."""
from numba import njit


@njit(cache=True)
def first_outside(a, lo, hi):
    """Flat index of the first entry of ``a`` not in [lo, hi] (NaN included), else -1."""
    flat = a.ravel()
    for i in range(flat.size):
        v = flat[i]
        if not (lo <= v <= hi):
            return i
    return -1


@njit(cache=True)
def stage(a, out, lo, hi):
    """Copy a (n,) or (B, n) float array into ``out`` (B, n), rows broadcast; returns -2
    if ``a``'s shape fits neither (``out`` untouched), else ``first_outside(out, lo, hi)``.
    One call instead of numpy's conversion, copy and check (~1.5 us -> 0.4 us)."""
    B, n = out.shape
    if a.ndim == 1:
        if a.shape[0] != n:
            return -2
    elif a.shape[0] != B or a.shape[1] != n:
        return -2
    bad = -1
    for b in range(B):
        for j in range(n):
            if a.ndim == 1:
                v = a[j]
            else:
                v = a[b, j]
            out[b, j] = v
            if bad < 0 and not (lo <= v <= hi):
                bad = b * n + j
    return bad
