"""Range check of a step's stimulus arrays (numba): numpy's min / max on a (B, n_zones)
array cost ~1.3 us each per call, most of ``RomModel.step``'s own time at batch 1."""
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
