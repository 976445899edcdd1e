"""Pressure mode of a cell's SMP wall: a small plane-strain FE problem per section.

The ROM's ``compliant`` section law (``_cell_law``) lets each gel core expand laterally
against its wall. The wall of one layer section (a row of Lh square frame cells, or
the ring of a single unit) is reduced to one in-plane mode per cell,

    x_inplane = tau(lam) X + s U(X),

where tau X is the free Poisson contraction of a uniaxially stretched wall (exact for
the St Venant-Kirchhoff / Prony law of the FEM: 1/2 (tau^2 - 1) = -nu E_zz) and U is
the linear plane-strain displacement of the row under unit pressure in every hole
(the collective mode: neighbouring cores swell together). The amplitude s of a cell is
normalised so that its hole area is A = A_h (tau^2 + 2 tau s + b2 s^2) (``b1 = 2``):
s is the mean radial strain of the hole.

On this kinematics the Green-Lagrange strain of the wall is exactly
E = E_uni(lam) + g1 eps(U) + g2 H(U), with g1 = tau s, g2 = s^2 / 2, H = grad U^T grad U
and no zz part in the correction, and the cross terms with the uniaxial state vanish
for any isotropic law with a constant Poisson ratio (elastic or Prony). So the wall's
energy splits into the uniaxial wall fibres plus, per cell, (E/2) g^T K g with

    K = [[int eps:D:eps, int eps:D:H], [int eps:D:H, int H:D:H]]  (plane strain, E = 1)

over the cell's own wall (its square of the row; the ring for a unit). This module
computes (b2, K11, K12, K22) per cell, all divided by the hole area A_h, on a structured
O-grid (rays from the gel centre to equiangular points of the outer boundary, as the
FEM mesher) with Wilson incompatible-mode quads, and caches them per geometry.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

#: default divisions: rays around each cell, elements across the wall
N_CIRC = 128
N_RAD = 8


def _outer_points(N, outer, D):
    th = -0.75 * np.pi + 2.0 * np.pi * np.arange(N) / N
    u = np.column_stack([np.cos(th), np.sin(th)])
    if outer == "circle":
        return 0.5 * D * u
    return 0.5 * D * u / np.abs(u).max(axis=1, keepdims=True)


def _row_mesh(cells, D, outer, N, n_r):
    """Nodes (n, 2), quads (m, 4), cell id per quad, hole node loops per cell."""
    po = _outer_points(N, outer, D)
    xs, quads, qcell, loops = [], [], [], []
    off = 0
    for i, (d, ox, oy) in enumerate(cells):
        cx = i * D
        c = np.array([ox, oy])
        u = po - c
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        inner = c + 0.5 * d * u
        lev = np.linspace(0.0, 1.0, n_r + 1)
        P = (1.0 - lev)[:, None, None] * inner[None] + lev[:, None, None] * po[None]
        P = P.reshape(-1, 2) + np.array([cx, 0.0])
        xs.append(P)
        k = np.arange(N)
        kp = (k + 1) % N
        for r in range(n_r):
            a = off + r * N
            quads.append(np.column_stack([a + k, a + N + k, a + N + kp, a + kp]))
        qcell.append(np.full(n_r * N, i))
        loops.append(off + k)
        off += (n_r + 1) * N
    X = np.concatenate(xs)
    Q = np.concatenate(quads)
    # merge the shared x-faces of neighbouring square cells (coincident nodes)
    key = np.round(X / (1e-7 * D)).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    X = X[first]
    return X, inv[Q], np.concatenate(qcell), [inv[lp] for lp in loops]


def _orient(X, Q):
    """Make every quad counter-clockwise."""
    P = X[Q]
    a = 0.5 * np.sum(P[:, :, 0] * np.roll(P[:, :, 1], -1, 1) - np.roll(P[:, :, 0], -1, 1) *
                     P[:, :, 1], axis=1)
    Q = Q.copy()
    Q[a < 0] = Q[a < 0][:, ::-1]
    return Q


_G = 1.0 / math.sqrt(3.0)
_GP = np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]])


def _q6_grads(X, Q):
    """Per element and Gauss point: dN/dX of the 4 nodal and 2 incompatible modes
    (Wilson-Taylor: the bubble gradients use the element-centre Jacobian), detJ."""
    P = X[Q]                                   # (m, 4, 2)
    xi, et = _GP[:, 0], _GP[:, 1]
    dNr = 0.25 * np.array([[-(1 - et), (1 - et), (1 + et), -(1 + et)],
                           [-(1 - xi), -(1 + xi), (1 + xi), (1 - xi)]])   # (2, 4n, 4gp)
    dNr = np.transpose(dNr, (2, 0, 1))        # (gp, 2, 4)
    J = np.einsum("gan,mnb->mgab", dNr, P)    # (m, gp, 2, 2): dX_b/dxi_a
    detJ = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    Ji = np.empty_like(J)
    Ji[..., 0, 0] = J[..., 1, 1]
    Ji[..., 1, 1] = J[..., 0, 0]
    Ji[..., 0, 1] = -J[..., 0, 1]
    Ji[..., 1, 0] = -J[..., 1, 0]
    Ji /= detJ[..., None, None]
    dN = np.einsum("mgab,gbn->mgan", Ji, dNr)  # (m, gp, 2, 4) dN/dX_a
    # incompatible modes 1 - xi^2, 1 - eta^2 with the centre Jacobian
    dNr0 = 0.25 * np.array([[-1.0, 1.0, 1.0, -1.0], [-1.0, -1.0, 1.0, 1.0]])
    J0 = np.einsum("an,mnb->mab", dNr0, P)
    det0 = J0[:, 0, 0] * J0[:, 1, 1] - J0[:, 0, 1] * J0[:, 1, 0]
    J0i = np.empty_like(J0)
    J0i[:, 0, 0] = J0[:, 1, 1]
    J0i[:, 1, 1] = J0[:, 0, 0]
    J0i[:, 0, 1] = -J0[:, 0, 1]
    J0i[:, 1, 0] = -J0[:, 1, 0]
    J0i /= det0[:, None, None]
    dBr = np.zeros((4, 2, 2))                  # (gp, d/dxi_a, mode)
    dBr[:, 0, 0] = -2.0 * xi
    dBr[:, 1, 1] = -2.0 * et
    dB = np.einsum("mab,gbk->mgak", J0i, dBr) * (det0[:, None, None, None] /
                                                 detJ[:, :, None, None])
    return np.concatenate([dN, dB], axis=-1), detJ   # (m, gp, 2, 6)


def _bmat(dN):
    """(m, gp, 3, 12) small-strain B (engineering shear), DOFs (ux, uy) per mode."""
    m, g, _, n = dN.shape
    B = np.zeros((m, g, 3, 2 * n))
    B[:, :, 0, 0::2] = dN[:, :, 0]
    B[:, :, 1, 1::2] = dN[:, :, 1]
    B[:, :, 2, 0::2] = dN[:, :, 1]
    B[:, :, 2, 1::2] = dN[:, :, 0]
    return B


def _plane_strain_D(nu):
    lam = nu / ((1 + nu) * (1 - 2 * nu))
    mu = 0.5 / (1 + nu)
    return np.array([[lam + 2 * mu, lam, 0.0], [lam, lam + 2 * mu, 0.0], [0.0, 0.0, mu]])


def _loop_normals(X, loop):
    """Outward (into the wall) edge normals times length, edges (k, k+1) of a hole loop."""
    a, b = X[loop], X[np.roll(loop, -1)]
    t = b - a
    n = np.column_stack([t[:, 1], -t[:, 0]])
    c = X[loop].mean(0)
    if np.sum(n * (0.5 * (a + b) - c)) < 0:
        n = -n
    return n


def _hole_load(X, loop, n):
    """Nodal forces (2 n,) of a unit pressure on one hole (edge forces split to its ends)."""
    f = np.zeros(2 * n)
    nl = _loop_normals(X, loop)
    for k, (i, j) in enumerate(zip(loop, np.roll(loop, -1))):
        f[2 * i:2 * i + 2] += 0.5 * nl[k]
        f[2 * j:2 * j + 2] += 0.5 * nl[k]
    return f


def _area(P):
    return 0.5 * abs(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1]))


def _cross_sum(P, U):
    """d/ds area of P + s U at s = 0 (signed like the polygon's area)."""
    Pn, Un = np.roll(P, -1, 0), np.roll(U, -1, 0)
    sgn = np.sign(np.sum(P[:, 0] * Pn[:, 1] - Pn[:, 0] * P[:, 1]))
    return sgn * 0.5 * np.sum(P[:, 0] * Un[:, 1] - Pn[:, 0] * U[:, 1] + U[:, 0] * Pn[:, 1]
                              - Un[:, 0] * P[:, 1]), sgn * 0.5 * np.sum(U[:, 0] * Un[:, 1] -
                                                                        Un[:, 0] * U[:, 1])


def _moments(X, Q, qcell, U, D, outer, L):
    """First-moment terms of a row's in-plane displacement U (see ``_lever_data``):
    (sum_c A_c X_c dx_c, sum_c sum_wall A (X - X_c) du_x, the same in y, Iw (L, 2)).
    The cell square's centre moves midway between its x-edges (mean over each edge's
    nodes, as the FEM's wall lines are read); a ring has no x-edges (X_c = 0)."""
    d1, d2 = X[Q[:, 2]] - X[Q[:, 0]], X[Q[:, 3]] - X[Q[:, 1]]
    qa = np.abs(0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]))
    qc = X[Q].mean(axis=1)
    A_c = math.pi * D * D / 4.0 if outer == "circle" else D * D
    xc = D * np.arange(L) - 0.5 * (L - 1) * D
    U = U - U.mean(axis=0)                      # translation is not a deformation
    qu = U[Q].mean(axis=1)
    gc = wx = wy = 0.0
    Iw = np.zeros((L, 2))
    for i in range(L):
        if outer != "circle":
            dxc = 0.0
            for xe in (i * D - 0.5 * D, i * D + 0.5 * D):
                on = np.abs(X[:, 0] - xe) < 1e-9 * D
                dxc += 0.5 * U[on, 0].mean()
            gc += A_c * xc[i] * dxc
        sel = qcell == i
        d = qc[sel] - np.array([i * D, 0.0])
        du = qu[sel] - (qa[sel, None] * qu[sel]).sum(0) / qa[sel].sum()
        m = (qa[sel, None] * d * du).sum(0)
        wx += m[0]
        wy += m[1]
        Iw[i] = (qa[sel, None] * d * d).sum(0)
    return gc, wx, wy, Iw


def _lever_data(X, Q, qcell, loops, lu, free, n, D, outer):
    """Per cell k: (g_x, w_x, w_y, Iw_x, Iw_y, A X_c^2), the coefficients of the row's
    area-weighted first moment sum A X x_def (x_def the deformed lateral position, X from
    the row centre) in the hole strains s_k, from one plane-strain solve per hole
    (unit pressure in that hole alone; the hole strains s = S p then give p = S^-1 s, so
    unequal neighbours are exact in the linear range):
      cell centres:  sum_c A_c X_c x_c = tau sum A_c X_c^2 + sum_k g_k s_k,
      walls about their cell centre: sum_c sum_wall A (X - X_c)(x - x_c)
                     = tau sum Iw + sum_k w_k s_k   (w_y likewise in y),
    Iw the walls' second moments about their cell centres (mm^4), A X_c^2 the cell's own
    term (A_c the full cell area). The gel of cell k adds I_g (tau + s_k) (homogeneous
    hole strain), see ``section.cell_constants``."""
    L = len(loops)
    A_c = math.pi * D * D / 4.0 if outer == "circle" else D * D
    xc = D * np.arange(L) - 0.5 * (L - 1) * D
    S = np.zeros((L, L))            # hole strain of hole i per unit pressure in hole j
    Gc = np.zeros(L)                # sum_c A_c X_c dx_c per unit pressure in hole j
    Wx = np.zeros(L)
    Wy = np.zeros(L)
    Iw = _moments(X, Q, qcell, np.zeros_like(X), D, outer, L)[3]
    for j, lp in enumerate(loops):
        f = _hole_load(X, lp, n)
        u = np.zeros(2 * n)
        u[free] = lu.solve(f[free])
        U = u.reshape(n, 2)
        for i, lpi in enumerate(loops):
            S[i, j] = _cross_sum(X[lpi], U[lpi])[0] / (2.0 * _area(X[lpi]))
        Gc[j], Wx[j], Wy[j], _ = _moments(X, Q, qcell, U, D, outer, L)
    Si = np.linalg.inv(S)
    out = np.zeros((L, 6))
    out[:, 0] = Gc @ Si
    out[:, 1] = Wx @ Si
    out[:, 2] = Wy @ Si
    out[:, 3:5] = Iw
    out[:, 5] = A_c * xc ** 2
    return out


def solve_row(cells, D, outer, nu, N=N_CIRC, n_r=N_RAD):
    """Mode constants of every cell of one row section.

    cells: sequence of (d_mm, offset_x_mm, offset_y_mm) per column (gel diameter and
    centre offset from the cell centre). Returns an (Lh, 11) array per cell:
    (A_h, b2, k11, k12, k22) the FE hole area (mm^2) and the constants divided by A_h
    with U scaled so that b1 = 2 (see the module docstring), then the lever-arm data of
    ``_lever_data`` (used by the ROM's lever arms, ``_cell_law``, "Lever arms").
    """
    X, Q, qcell, loops = _row_mesh(cells, D, outer, N, n_r)
    Q = _orient(X, Q)
    dN, detJ = _q6_grads(X, Q)
    B = _bmat(dN)
    Dm = _plane_strain_D(nu)
    w = detJ                                     # unit Gauss weights
    Ke = np.einsum("mgia,ij,mgjb,mg->mab", B, Dm, B, w)    # (m, 12, 12)
    # static condensation of the incompatible DOFs (last 4 of the 12)
    Kcc, Kci, Kii = Ke[:, :8, :8], Ke[:, :8, 8:], Ke[:, 8:, 8:]
    Kii_inv = np.linalg.inv(Kii)
    Kc = Kcc - np.einsum("mai,mij,mbj->mab", Kci, Kii_inv, Kci)
    n = X.shape[0]
    dof = np.stack([2 * Q, 2 * Q + 1], axis=-1).reshape(-1, 8)
    rows = np.repeat(dof, 8, axis=1).ravel()
    cols = np.tile(dof, (1, 8)).ravel()
    K = sp.csr_matrix((Kc.ravel(), (rows, cols)), shape=(2 * n, 2 * n))
    f = sum(_hole_load(X, lp, n) for lp in loops)
    # rigid modes: fix node 0 (x, y) and the y of the node farthest along x
    far = int(np.argmax(X[:, 0] - X[0, 0]))
    fix = np.array([0, 1, 2 * far + 1])
    free = np.setdiff1d(np.arange(2 * n), fix)
    lu = spl.splu(K[free][:, free].tocsc())
    u = np.zeros(2 * n)
    u[free] = lu.solve(f[free])
    U = u.reshape(n, 2)
    lever = _lever_data(X, Q, qcell, loops, lu, free, n, D, outer)
    # recover the incompatible amplitudes and the full gradient per Gauss point
    ue = U[Q].reshape(-1, 8)
    a_inc = -np.einsum("mij,mbj,mb->mi", Kii_inv, Kci, ue)
    uall = np.concatenate([ue, a_inc], axis=1)              # (m, 12)
    uxy = np.stack([uall[:, 0::2], uall[:, 1::2]], axis=1)  # (m, 2 comps, 6 modes)
    grad = np.einsum("mkn,mgan->mgka", uxy, dN)             # (m, gp, 2, 2): dU_k/dX_a
    eps = np.stack([grad[..., 0, 0], grad[..., 1, 1], grad[..., 0, 1] + grad[..., 1, 0]], -1)
    Hm = np.einsum("mgki,mgkj->mgij", grad, grad)
    H = np.stack([Hm[..., 0, 0], Hm[..., 1, 1], 2.0 * Hm[..., 0, 1]], -1)
    out = np.zeros((len(cells), 11))
    out[:, 5:] = lever
    for i, lp in enumerate(loops):
        P = X[lp]
        A_h = _area(P)
        B1, B2 = _cross_sum(P, U[lp])
        c = 2.0 * A_h / B1                  # scale U so that b1 = 2

        sel = qcell == i
        wi = w[sel]
        e1, h1 = eps[sel] * c, H[sel] * c * c
        k11 = np.einsum("mgi,ij,mgj,mg->", e1, Dm, e1, wi)
        k12 = np.einsum("mgi,ij,mgj,mg->", e1, Dm, h1, wi)
        k22 = np.einsum("mgi,ij,mgj,mg->", h1, Dm, h1, wi)
        out[i, :5] = (A_h, B2 * c * c / A_h, k11 / A_h, k12 / A_h, k22 / A_h)
    return out


@functools.lru_cache(maxsize=4096)
def _row_cached(key, D, outer, nu, N, n_r):
    return solve_row(key, D, outer, nu, N, n_r)


def row_constants(cells, D, outer, nu, N=N_CIRC, n_r=N_RAD):
    """``solve_row`` cached on the geometry (rounded to 1e-9 mm)."""
    key = tuple((round(float(d), 9), round(float(ox), 9), round(float(oy), 9))
                for d, ox, oy in cells)
    return _row_cached(key, float(D), str(outer), float(nu), int(N), int(n_r))


# ------------------------------------------------------------ nonlinear wall energy
#: hole strains of the nonlinear plane-strain solves (continuation from 0 each way) and
#: the range of the fitted stiffening ratio (``S_LO`` .. ``S_HI``; beyond it the hoop
#: measure phi extends linearly). Thin walls buckle under hole contraction below
#: ~ -0.04, so the negative side stays short.
S_FIT_POS = (0.025, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
S_FIT_NEG = (-0.025,)
S_LO, S_HI = -0.025, 0.3
#: hole strain of the lever arms' nonlinear secant (``solve_row_nonlinear``)
S_STAR = 0.25
N_CIRC_NL = 96
N_RAD_NL = 6


def _q4_grads(X, Q):
    P = X[Q]
    xi, et = _GP[:, 0], _GP[:, 1]
    dNr = 0.25 * np.array([[-(1 - et), (1 - et), (1 + et), -(1 + et)],
                           [-(1 - xi), -(1 + xi), (1 + xi), (1 - xi)]])
    dNr = np.transpose(dNr, (2, 0, 1))
    J = np.einsum("gan,mnb->mgab", dNr, P)
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    Ji = np.empty_like(J)
    Ji[..., 0, 0] = J[..., 1, 1]
    Ji[..., 1, 1] = J[..., 0, 0]
    Ji[..., 0, 1] = -J[..., 0, 1]
    Ji[..., 1, 0] = -J[..., 1, 0]
    Ji /= det[..., None, None]
    return np.einsum("mgab,gbn->mgan", Ji, dNr), det


def _plane_F(U, Q, dN):
    """Deformation gradient (m, g, 2, 2) at every Gauss point of every quad."""
    return np.einsum("mnk,mgan->mgka", U[Q], dN) + np.eye(2)


def _plane_lnj(U, Q, dN):
    """ln det F at every Gauss point (the NH wall's in-plane area change)."""
    F = _plane_F(U, Q, dN)
    return np.log(F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0])


def _svk_stress(U, Q, dN, Dm):
    """Per Gauss point of every quad: deformation gradient F, Green-Lagrange strain and
    plane-strain SVK PK2 stress (E = 1) in Voigt form (xx, yy, 2xy / xy)."""
    F = _plane_F(U, Q, dN)
    E = 0.5 * (np.einsum("mgki,mgkj->mgij", F, F) - np.eye(2))
    Ev = np.stack([E[..., 0, 0], E[..., 1, 1], 2.0 * E[..., 0, 1]], -1)
    return F, Ev, Ev @ Dm.T


def _plane_forces(F, dN, w, Sv, Dq, want_K):
    """Element forces and tangents of a plane Total-Lagrangian field: F, the PK2 stress Sv
    (Voigt xx, yy, xy) and its tangent Dq (3, 3) or per Gauss point (m, g, 3, 3)."""
    B = np.zeros(dN.shape[:2] + (3, 4, 2))
    for k in range(2):
        B[..., 0, :, k] = F[..., k, 0, None] * dN[..., 0, :]
        B[..., 1, :, k] = F[..., k, 1, None] * dN[..., 1, :]
        B[..., 2, :, k] = F[..., k, 0, None] * dN[..., 1, :] + F[..., k, 1, None] * dN[..., 0, :]
    B = B.reshape(dN.shape[:2] + (3, 8))
    fe = np.einsum("mgin,mgi,mg->mn", B, Sv, w)
    if not want_K:
        return fe, None
    S = np.empty(F.shape)
    S[..., 0, 0] = Sv[..., 0]
    S[..., 1, 1] = Sv[..., 1]
    S[..., 0, 1] = S[..., 1, 0] = Sv[..., 2]
    Dq = np.broadcast_to(Dq, F.shape[:2] + (3, 3))
    Ke = np.einsum("mgia,mgij,mgjb,mg->mab", B, Dq, B, w)
    G = np.einsum("mgan,mgab,mgbp,mg->mnp", dN, S, dN, w)
    Ke[:, 0::2, 0::2] += G
    Ke[:, 1::2, 1::2] += G
    return fe, Ke


def _svk_plane(U, Q, dN, w, Dm, want_K):
    """Plane-strain St Venant-Kirchhoff (E = 1): element energies, forces, tangents."""
    F, Ev, Sv = _svk_stress(U, Q, dN, Dm)
    W = 0.5 * np.einsum("mgi,mgi,mg->m", Ev, Sv, w)
    return (W,) + _plane_forces(F, dN, w, Sv, Dm, want_K)


def _nh_plane(U, Q, dN, w, nu, want_K, parts=False):
    """Plane-strain compressible neo-Hookean (E = 1) of the in-plane field F' (``_wall_law``:
    W_dev = mu/2 (tr C' - 2 - 2 ln j'), W_vol = l/2 (ln j')^2): element energies, forces,
    tangents like ``_svk_plane``; ``parts``: also the element (W_dev, W_vol)."""
    lm = nu / ((1 + nu) * (1 - 2 * nu))
    mu = 0.5 / (1 + nu)
    F = _plane_F(U, Q, dN)
    C = np.einsum("mgki,mgkj->mgij", F, F)
    j = F[..., 0, 0] * F[..., 1, 1] - F[..., 0, 1] * F[..., 1, 0]
    if np.any(j <= 0.0):
        W = np.full(Q.shape[0], np.inf)
        return (W, None, None) + ((None,) if parts else ())
    lnj = np.log(j)
    detC = j * j
    Ci = np.empty(C.shape)
    Ci[..., 0, 0] = C[..., 1, 1] / detC
    Ci[..., 1, 1] = C[..., 0, 0] / detC
    Ci[..., 0, 1] = Ci[..., 1, 0] = -C[..., 0, 1] / detC
    Wd = 0.5 * mu * (C[..., 0, 0] + C[..., 1, 1] - 2.0 - 2.0 * lnj)
    Wv = 0.5 * lm * lnj * lnj
    W = np.einsum("mg,mg->m", Wd + Wv, w)
    S = mu * (np.eye(2) - Ci) + (lm * lnj)[..., None, None] * Ci
    Sv = np.stack([S[..., 0, 0], S[..., 1, 1], S[..., 0, 1]], -1)
    extra = ((np.einsum("mg,mg->m", Wd, w), np.einsum("mg,mg->m", Wv, w)),) if parts else ()
    Dm = None
    if want_K:
        Dm = np.empty(F.shape[:2] + (3, 3))
        a = mu - lm * lnj
        for I, (i, jj) in enumerate(((0, 0), (1, 1), (0, 1))):
            for J, (k, m) in enumerate(((0, 0), (1, 1), (0, 1))):
                Dm[..., I, J] = lm * Ci[..., i, jj] * Ci[..., k, m] + a * (
                    Ci[..., i, k] * Ci[..., jj, m] + Ci[..., i, m] * Ci[..., jj, k])
    return (W,) + _plane_forces(F, dN, w, Sv, Dm, want_K) + extra


def _area_ops(X, loop, n):
    """Signed area of a hole loop as 1/2 x^T HA x (HA constant, sparse) and its sign."""
    m = len(loop)
    ip = np.roll(loop, -1)
    im = np.roll(loop, 1)
    rows = np.concatenate([2 * loop, 2 * loop, 2 * loop + 1, 2 * loop + 1])
    cols = np.concatenate([2 * ip + 1, 2 * im + 1, 2 * im, 2 * ip])
    vals = np.concatenate([np.full(m, 0.5), np.full(m, -0.5), np.full(m, 0.5),
                           np.full(m, -0.5)])
    HA = sp.csr_matrix((vals, (rows, cols)), shape=(2 * n, 2 * n))
    x = X.reshape(-1)
    sgn = np.sign(0.5 * x @ (HA @ x))
    return sgn * HA


def _polygon_centroid(P):
    x, y = P[:, 0], P[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    c = x * yn - xn * y
    a = 3.0 * c.sum()
    return np.array([((x + xn) * c).sum() / a, ((y + yn) * c).sum() / a])


def _poisson_offsets(X, U, Q, qcell, loops, dN, w, Dm, law="svk"):
    """Per cell (Lh, 2): centroid of the in-plane stress sum S_xx + S_yy over the cell's
    wall (reference-area weighted, deformed positions) minus the deformed hole centroid.
    The wall's Poisson axial stress is nu (S_xx + S_yy): this is where its force acts
    relative to the gel core (0 for a centred hole by symmetry). Neo-Hookean wall: the
    in-plane field's axial stress is l ln j' / lam^2, so the weight is ln j'."""
    n = X.shape[0]
    if law == "svk":
        Sv = _svk_stress(U.reshape(n, 2), Q, dN, Dm)[2]
        ss = ((Sv[..., 0] + Sv[..., 1]) * w).sum(1)
    else:
        ss = (_plane_lnj(U.reshape(n, 2), Q, dN) * w).sum(1)
    x = X + U.reshape(n, 2)
    xc = x[Q].mean(1)
    out = np.zeros((len(loops), 2))
    for i, lp in enumerate(loops):
        sel = qcell == i
        out[i] = (ss[sel, None] * xc[sel]).sum(0) / ss[sel].sum() - _polygon_centroid(x[lp])
    return out


def nonlinear_energy(cells, D, outer, nu, s_values, N=N_CIRC_NL, n_r=N_RAD_NL,
                     moments=None, poisson=None, law="svk", parts=None):
    """Plane-strain SVK (E = 1) wall energy of each cell per unit hole area when every
    hole of the row has the area A_h (1 + s)^2, for s in ``s_values`` (continuation
    in the given order from s = 0). Returns (len(s_values), Lh); NaN rows from the first
    strain at which Newton lost the path (buckling of a thin wall). ``moments``: a list
    that receives ``_moments`` (first three terms) of the field at every s; ``poisson``
    one that receives ``_poisson_offsets`` (Lh, 2) at every s. ``law`` "neo_hookean":
    the plane-strain NH energy of the in-plane field (``_nh_plane``) instead; ``parts``
    a list that receives its per-cell (W_dev, W_vol) per unit hole area at every s."""
    def plane(U, want_K, parts=False):
        if law == "svk":
            return _svk_plane(U, Q, dN, w, Dm, want_K)
        return _nh_plane(U, Q, dN, w, nu, want_K, parts)

    X, Q, qcell, loops = _row_mesh(cells, D, outer, N, n_r)
    Q = _orient(X, Q)
    dN, w = _q4_grads(X, Q)
    Dm = _plane_strain_D(nu)
    n = X.shape[0]
    HA = [_area_ops(X, lp, n) for lp in loops]
    x0 = X.reshape(-1)
    A0 = np.array([0.5 * x0 @ (H @ x0) for H in HA])
    dof = np.stack([2 * Q, 2 * Q + 1], -1).reshape(-1, 8)
    rows = np.repeat(dof, 8, axis=1).ravel()
    cols = np.tile(dof, (1, 8)).ravel()
    far = int(np.argmax(X[:, 0] - X[0, 0]))
    free = np.setdiff1d(np.arange(2 * n), np.array([0, 1, 2 * far + 1]))
    nh = len(loops)
    U = np.zeros(2 * n)
    p = np.zeros(nh)
    out = np.zeros((len(s_values), nh))
    for k, s_t in enumerate(s_values):
        At = A0 * (1.0 + s_t) ** 2
        for it in range(60):
            W, fe, Ke = plane(U.reshape(n, 2), True)[:3]
            if fe is None:                # NH: an inverted iterate; stop like a lost path
                out[k:] = np.nan
                break
            f = np.bincount(dof.ravel(), weights=fe.ravel(), minlength=2 * n)
            K = sp.csr_matrix((Ke.ravel(), (rows, cols)), shape=(2 * n, 2 * n))
            x = x0 + U
            G = np.stack([H @ x for H in HA])                 # area gradients
            cons = np.array([0.5 * x @ (H @ x) for H in HA]) - At
            for h in range(nh):
                K = K - p[h] * HA[h]
            r = f - G.T @ p
            Kf = K[free][:, free]
            Gf = sp.csr_matrix(G[:, free])
            M = sp.bmat([[Kf, -Gf.T], [-Gf, None]]).tocsc()
            sol = spl.spsolve(M, np.concatenate([-r[free], cons]))
            du = np.zeros(2 * n)
            du[free] = sol[:free.size]
            step = np.abs(du).max()
            lim = 0.05 * D
            a = 1.0 if step <= lim else lim / step
            U += a * du
            p += a * sol[free.size:]
            if step < 1e-11 * D:
                break
        else:
            out[k:] = np.nan          # lost the path (e.g. a thin wall buckling): stop here
            break
        if fe is None:
            break
        want_parts = parts is not None and law != "svk"
        ev = plane(U.reshape(n, 2), False, want_parts)
        W = ev[0]
        out[k] = [W[qcell == i].sum() / A0[i] for i in range(nh)]
        if want_parts:
            parts.append([(ev[3][0][qcell == i].sum() / A0[i], ev[3][1][qcell == i].sum() / A0[i])
                          for i in range(nh)])
        if moments is not None:
            moments.append(_moments(X, Q, qcell, U.reshape(n, 2), D, outer, nh)[:3])
        if poisson is not None:
            poisson.append(_poisson_offsets(X, U, Q, qcell, loops, dN, w, Dm, law))
    return out


def solve_row_nonlinear(cells, D, outer, nu, law="svk"):
    """Hoop constants (A_h, k11, c1, c2, c3) per cell of one row section, the linear
    solve's lateral-stretch data (rho_x, rho_y, rw_x, rw_y, Iw_x, Iw_y; ``solve_row``),
    then the Poisson-force offsets (dx1, dx2, dy1, dy2): delta = d1 sigma + d2 sigma^2
    (mm, ``_poisson_offsets``) at hole strain sigma.

    The wall correction energy per unit hole area at axial stretch lam is exactly
    tau^4 W_ps(s / tau) (plane-strain SVK energy of the wall at hole strain
    sigma = s / tau, A = A_h (tau + s)^2; see ``_cell_law``). We write
    W_ps(sigma) = 1/2 k11 phi(sigma)^2 with the hoop measure
    phi = sigma sqrt(r(sigma)), r = W_ps / (1/2 k11 sigma^2) = 1 + c1 sigma + c2 sigma^2
    + c3 sigma^3 the nonlinear stiffening ratio. k11 comes from the linear
    incompatible-mode solve (``solve_row``, converged mesh), r from Q4 solves of the same
    row at sigma in [S_LO, S_HI] with all holes of the row expanding together,
    normalised by the same mesh's own small-strain energy (sigma = +-1e-3) so that its
    discretisation stiffness cancels (r changes < 0.5 % from 96 x 6 to 256 x 16
    divisions); (c1, c2, c3) the least-squares cubic (residual ~3e-3).

    ``law`` "neo_hookean" (``_wall_law``): the row solved with the NH in-plane energy,
    which splits into tau^2 W_dev + W_vol; columns 15-21 hold a_d (the deviatoric share
    of the small-strain energy) and the cubics of the two parts' stiffening ratios
    r_d, r_v, each normalised by its own small-strain energy (columns 2-4 the total's).
    """
    lin = solve_row(cells, D, outer, nu)
    s0 = 1e-3
    pn, pp = [], []
    Wn = nonlinear_energy(cells, D, outer, nu, (-s0,) + S_FIT_NEG, law=law, parts=pn)
    mom, poi = [], []
    Wp = nonlinear_energy(cells, D, outer, nu, (s0,) + S_FIT_POS, moments=mom, poisson=poi,
                          law=law, parts=pp)
    s_all = np.array(S_FIT_NEG + S_FIT_POS)
    Wall = np.concatenate([Wn[1:], Wp[1:]])
    out = np.zeros((len(cells), 22))
    # Poisson-force offsets: delta(sigma) = d1 sigma + d2 sigma^2 per axis (least squares
    # through 0 over the positive strains; ``poi`` holds the converged ones only, so a
    # thin wall that lost the path keeps the strains before it)
    s_pos = np.array((s0,) + S_FIT_POS)[:len(poi)]
    if len(poi) >= 3:
        Vd = np.stack([s_pos, s_pos ** 2], 1)
        d = np.linalg.lstsq(Vd, np.array(poi).reshape(len(poi), -1), rcond=None)[0]
        out[:, 11:15] = d.reshape(2, len(cells), 2).transpose(1, 2, 0).reshape(len(cells), 4)
    for i in range(len(cells)):
        c0 = 0.5 * (Wn[0, i] + Wp[0, i]) / s0 ** 2      # 1/2 k11 of the Q4 mesh
        r = Wall[:, i] / (c0 * s_all ** 2) - 1.0
        ok = np.isfinite(r)
        if ok.sum() < 5 or not np.isfinite(c0):
            raise RuntimeError(f"wall_modes: nonlinear wall solve of row {cells} failed")
        V = np.stack([s_all, s_all ** 2, s_all ** 3], 1)
        c, *_ = np.linalg.lstsq(V[ok], r[ok], rcond=None)
        out[i, :5] = (lin[i, 0], lin[i, 2], c[0], c[1], c[2])
        out[i, 5:11] = lin[i, 5:]
        if law != "svk":
            Pn, Pp = np.array(pn)[:, i], np.array(pp)[:, i]       # (len, 2): W_dev, W_vol
            Pall = np.full((s_all.size, 2), np.nan)
            m = min(len(Pn) - 1, len(S_FIT_NEG))
            Pall[:m] = Pn[1:1 + m]
            m2 = min(len(Pp) - 1, len(S_FIT_POS))
            Pall[len(S_FIT_NEG):len(S_FIT_NEG) + m2] = Pp[1:1 + m2]
            c0p = 0.5 * (Pn[0] + Pp[0]) / s0 ** 2                  # per part
            out[i, 15] = c0p[0] / c0p.sum()
            for t in range(2):
                rt = Pall[:, t] / (c0p[t] * s_all ** 2) - 1.0
                okt = np.isfinite(rt)
                ct, *_ = np.linalg.lstsq(V[okt], rt[okt], rcond=None)
                out[i, 16 + 3 * t:19 + 3 * t] = ct
    # lever-arm terms: the linear per-hole coefficients scaled by the nonlinear secant
    # of the collective field at S_STAR (measured on the 16 / 17 mm pair at s = 0.3:
    # column widths 1.0985 / 1.1223 nonlinear, FEM 1.103 / 1.126; the linear mode
    # gives a centre spacing ~2 % short)
    k = (s0,) + S_FIT_POS
    j = k.index(S_STAR)
    if np.all(np.isfinite(Wp[j])):
        for t in range(3):
            lin_coll = lin[:, 5 + t].sum() * S_STAR
            if abs(lin_coll) > 1e-12:
                out[:, 5 + t] *= mom[j][t] / lin_coll
    return out


@functools.lru_cache(maxsize=1024)
def _row_nl_cached(key, D, outer, nu, law):
    return solve_row_nonlinear(key, D, outer, nu, law)


def row_constants_nonlinear(cells, D, outer, nu, law="svk"):
    """``solve_row_nonlinear`` cached on the geometry (rounded to 1e-9 mm) and law."""
    key = tuple((round(float(d), 9), round(float(ox), 9), round(float(oy), 9))
                for d, ox, oy in cells)
    return _row_nl_cached(key, float(D), str(outer), float(nu), str(law))
