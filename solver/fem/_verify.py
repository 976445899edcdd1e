"""Independent references for verifying the FEM core (scikit-fem linear elasticity,
closed-form beam / ring / bilayer results). Not used by the solver itself."""
from __future__ import annotations

import math

import numpy as np

#: permutation VTK hex8 -> scikit-fem MeshHex1 local node order
VTK_TO_SKFEM_HEX = [0, 4, 3, 1, 7, 5, 2, 6]


def skfem_linear_elastic(nodes, hexes, E, nu, constraints, nodal_loads, order=1):
    """Small-strain linear elasticity with scikit-fem on the same hex8 geometry.

    order=1: ElementHex1 (same space as hex8, 2x2x2 Gauss); order=2: ElementHex2
    (27-node, 3x3x3 Gauss) on the trilinear geometry. constraints: list of
    (predicate(x (3, k)) -> bool (k,), components): zero displacement of those
    components on the boundary facets satisfying the predicate; nodal_loads (n, 3)
    act on the vertices. Returns vertex displacements (n, 3), input node numbering.
    """
    from skfem import Basis, ElementHex1, ElementHex2, ElementVector, MeshHex, asm, condense, solve
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    X = np.asarray(nodes, dtype=float)
    m = MeshHex(X.T.copy(), np.asarray(hexes)[:, VTK_TO_SKFEM_HEX].T.copy())
    el = ElementVector(ElementHex1() if order == 1 else ElementHex2())
    basis = Basis(m, el, intorder=3 if order == 1 else 5)
    K = asm(linear_elasticity(*lame_parameters(E, nu)), basis)
    nd = basis.nodal_dofs            # (3, n_vertices): global dof of (component, vertex)
    f = np.zeros(basis.N)
    L = np.asarray(nodal_loads, dtype=float)
    for c in range(3):
        f[nd[c]] += L[:, c]
    fixed = []
    for pred, comps in constraints:
        dv = basis.get_dofs(pred)
        fixed.append(dv.all([f"u^{c + 1}" for c in comps]))
    u = solve(*condense(K, f, D=np.unique(np.concatenate(fixed))))
    return np.stack([u[nd[c]] for c in range(3)], axis=1)


def timoshenko_cantilever_tip(P, L, b, h, E, nu, k=5.0 / 6.0):
    """Tip deflection of a clamped rectangular cantilever, tip shear force P."""
    I = b * h ** 3 / 12.0
    G = E / (2.0 * (1.0 + nu))
    return P * L ** 3 / (3.0 * E * I) + P * L / (k * G * b * h)


def pinched_ring_ratio():
    """Thin ring under two opposite point loads W (Roark): radius changes
    (along the load, across it) = (-0.0744, +0.0683) * W R^3 / (E I)."""
    a = math.pi / 8.0 - 1.0 / math.pi
    c = 1.0 / math.pi - 0.25
    return -a, c


def timoshenko_bilayer_curvature(de, h1, h2, E1, E2):
    """Timoshenko (1925) bimetal curvature for a mismatch strain de between layers
    (physics.md sec. 3): kappa = 6 de (1+m)^2 / (h [3(1+m)^2 + (1+mn)(m^2 + 1/(mn))])."""
    m = h1 / h2
    n = E1 / E2
    h = h1 + h2
    den = 3 * (1 + m) ** 2 + (1 + m * n) * (m * m + 1.0 / (m * n))
    return 6.0 * de * (1 + m) ** 2 / (h * den)


def fit_circle_2d(x, y):
    """Least-squares (Kasa) circle through points; returns (xc, yc, R)."""
    A = np.stack([x, y, np.ones_like(x)], axis=1)
    rhs = x * x + y * y
    c, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    xc, yc = c[0] / 2, c[1] / 2
    return xc, yc, math.sqrt(c[2] + xc * xc + yc * yc)
