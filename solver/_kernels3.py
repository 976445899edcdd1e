"""Small 3x3 linear-algebra kernels shared by the material laws and the FEM (numba)."""
from numba import njit


@njit(cache=True)
def inv3(A, out):
    """Write the inverse of the 3x3 ``A`` into ``out``; return det(A) (0: out untouched)."""
    a, b, c = A[0, 0], A[0, 1], A[0, 2]
    d, e, f = A[1, 0], A[1, 1], A[1, 2]
    g, h, i = A[2, 0], A[2, 1], A[2, 2]
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if det == 0.0:
        return 0.0
    r = 1.0 / det
    out[0, 0] = (e * i - f * h) * r
    out[0, 1] = (c * h - b * i) * r
    out[0, 2] = (b * f - c * e) * r
    out[1, 0] = (f * g - d * i) * r
    out[1, 1] = (a * i - c * g) * r
    out[1, 2] = (c * d - a * f) * r
    out[2, 0] = (d * h - e * g) * r
    out[2, 1] = (b * g - a * h) * r
    out[2, 2] = (a * e - b * d) * r
    return det
