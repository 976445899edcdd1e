"""Total-Lagrangian hex8 kernels (numba): geometry, deformation gradients, element
forces/stiffness from PK2 stress and tangent, static condensation of incompatible
modes, and scatter into a fixed CSR pattern (re-assembly allocates nothing).

Element (VTK / Abaqus C3D8 node order, 2x2x2 Gauss):
    ``nenh = 0``  plain trilinear hex8 ("hex8"),
    ``nenh = 3``  hex8 with the 9 incompatible (Wilson) modes u~_i = sum_m (1 - xi_m^2)
                  alpha_mi, in the finite-strain enhanced-gradient form of Simo & Armero
                  (1992): F = I + Grad u + sum_m alpha_m (x) G_m, with
                  G_m = (j0 / j) J0^-T dN~_m/dxi (centroid Jacobian J0, so the element
                  passes the patch test). alpha is condensed per element ("hex8i",
                  the analogue of Abaqus C3D8I).

Why hex8i is the default: measured with experiments/fem_locking_study.py (linear
elastic, E = 1000 MPa, small load; ratio = computed / reference):

  Cantilever L = 20 mm, 1 x 1 mm section, clamped face, tip shear load;
  reference = Timoshenko beam PL^3/3EI + PL/(kGA):
      mesh (x*y*z)  cell L/h  nu     hex8   hex8i  skfem Hex1  skfem Hex2
      5x1x1         4.0       0.30   0.136  0.971  0.136       0.974
      10x1x1        2.0       0.30   0.369  0.987  0.369       0.988
      20x1x1        1.0       0.30   0.646  0.994  0.646       0.993
      40x2x2        1.0       0.30   0.875  0.994  0.875       0.995
      80x2x4        1.0       0.30   0.957  0.995  0.957       0.996
      20x1x1        1.0       0.49   0.455  0.958  0.455       0.961
      40x2x2        1.0       0.49   0.663  0.974  0.663       0.979
  (hex8 = skfem Hex1 to all printed digits, so the locking is the element's; the
  remaining 0.5-4 % of hex8i and Hex2 is the 3D clamp / Poisson effect that the
  beam formula ignores, hex8i tracks Hex2 within 0.5 %.)

  Pinched thin ring, quarter model, outer radius 10 mm, height 2 mm, nu = 0;
  reference = skfem Hex2 (27-node) on the same mesh (Hex2 / thin-ring formula
  (1/pi - 1/4) P R^3/EI = 1.000-1.014):
      wall t  cells (t x arc)  arc cell / t-cell   hex8   hex8i
      1.0     1 x 12           1.24                0.559  0.990
      1.0     1 x 24           0.62                0.837  0.998
      1.0     2 x 48 (x2 z)    0.62                0.952  0.998
      0.5     1 x 24           1.28                0.550  0.998
      0.5     1 x 48           0.64                0.831  1.000
      2.0     2 x 24 (x2 z)    0.59                0.951  0.991

Plain hex8 with one or two cells across a 0.5-2 mm SMP wall is 1.05-7x too stiff in
bending (1.8x at cell aspect 1.2 on the ring) unless its cells are much shorter than
the wall is thick; hex8i is within 1 % (3 % at cell aspect 4) on the same meshes,
as good as 27-node hexes at 1/8 of the unknowns. F-bar would only cure volumetric
locking, not this shear locking. So walls and elastic parts use hex8i.

The gel uses plain hex8 (``GelAdapter.default_element``): measured on one unit (gel
d = 17 mm tied in a 20 mm SVK ring, mesh 2 mm, pH 2 -> 4 -> 5 -> 6 -> 8, same study):
      E ring   gel element   Newton its   cuts   neg. pivots   gel axial strain
      1        hex8          14           0      0             0.234
      1        hex8i         19           0      4             0.239
      10       hex8          13           0      0             0.251
      10       hex8i         32           0      2             0.219
      100      hex8          13           0      0             0.253
      100      hex8i         76           2      1             0.224
Laterally confined swelling puts the gel in compression relative to its free state,
where enhanced-strain hexes have their known spurious (hourglass-type) instability
(Wriggers & Reese 1996): negative pivots appear from pH 5.5, the modes sit at the
distorted corners of the O-grid core, mode amplitudes reach 0.18 mm, and the
answer moves by 10 %. The gel is compressible (drained nu ~ 0.2 for the paper set,
0.07-0.2 for the validation sets) and 1e4 x softer than the walls, so plain hex8
costs it neither volumetric locking nor a measurable share of the bending stiffness.

Assembly speed (experiments/bench_fem_core.py, 2 shared cores, single-threaded
kernels): about 30 us per hex8i element (F, element matrices of 11 'nodes',
condensation, scatter) and about half that for hex8.
"""
import math

import numpy as np
from numba import njit

from .._kernels3 import inv3 as _inv3

XI_NODES = np.array([[-1., -1., -1.], [1., -1., -1.], [1., 1., -1.], [-1., 1., -1.],
                     [-1., -1., 1.], [1., -1., 1.], [1., 1., 1.], [-1., 1., 1.]])
_G = 1.0 / math.sqrt(3.0)
GAUSS_POINTS = XI_NODES * _G          # 2x2x2 points, one per node octant
GAUSS_WEIGHTS = np.ones(8)



@njit(cache=True)
def shape_hex8(xi, eta, zeta, N, dN):
    """Trilinear shape functions N (8,) and natural derivatives dN (8, 3) at a point."""
    for a in range(8):
        xa = XI_NODES[a, 0]
        ya = XI_NODES[a, 1]
        za = XI_NODES[a, 2]
        fx = 1.0 + xa * xi
        fy = 1.0 + ya * eta
        fz = 1.0 + za * zeta
        N[a] = 0.125 * fx * fy * fz
        dN[a, 0] = 0.125 * xa * fy * fz
        dN[a, 1] = 0.125 * ya * fx * fz
        dN[a, 2] = 0.125 * za * fx * fy


@njit(cache=True)
def precompute_geometry(X, hexes, qp, qw, nenh, dNdX, wdet, G):
    """Reference-configuration data at the Gauss points.

    X (n,3), hexes (m,8), qp (nq,3), qw (nq,), nenh (m,) modes per element (0 or 3).
    Outputs: dNdX (m,nq,8,3) shape gradients, wdet (m,nq) weight * det J, G (m,nq,3,3)
    gradients of the incompatible modes (G[e,q,mode,:], where nenh[e] == 3).
    Returns the number of points with det J <= 0.
    """
    m = hexes.shape[0]
    nq = qp.shape[0]
    N = np.empty(8)
    dN = np.empty((8, 3))
    Jm = np.empty((3, 3))
    Ji = np.empty((3, 3))
    J0i = np.empty((3, 3))
    nneg = 0
    for e in range(m):
        if nenh[e] > 0:
            shape_hex8(0.0, 0.0, 0.0, N, dN)
            for i in range(3):
                for K in range(3):
                    s = 0.0
                    for a in range(8):
                        s += X[hexes[e, a], i] * dN[a, K]
                    Jm[i, K] = s
            j0 = _inv3(Jm, J0i)
        for q in range(nq):
            shape_hex8(qp[q, 0], qp[q, 1], qp[q, 2], N, dN)
            for i in range(3):
                for K in range(3):
                    s = 0.0
                    for a in range(8):
                        s += X[hexes[e, a], i] * dN[a, K]
                    Jm[i, K] = s
            j = _inv3(Jm, Ji)
            if j <= 0.0:
                nneg += 1
                j = 1e-300
            wdet[e, q] = qw[q] * j
            for a in range(8):
                for I in range(3):
                    s = 0.0
                    for K in range(3):
                        s += dN[a, K] * Ji[K, I]
                    dNdX[e, q, a, I] = s
            if nenh[e] > 0:
                for mm in range(3):
                    c = -2.0 * qp[q, mm] * j0 / j
                    for I in range(3):
                        G[e, q, mm, I] = c * J0i[mm, I]
    return nneg


@njit(cache=True)
def deformation_gradients(U, alpha, hexes, dNdX, G, nenh, F):
    """F[e,q] = I + sum_a U[node_a] (x) dNdX[e,q,a] (+ sum_m alpha[e,m] (x) G[e,q,m]).

    U (n,3) displacements, alpha (m,3,3) mode amplitudes [mode, component], nenh (m,).
    Returns the number of points with det F <= 0.
    """
    m = hexes.shape[0]
    nq = dNdX.shape[1]
    nneg = 0
    for e in range(m):
        for q in range(nq):
            for i in range(3):
                for J in range(3):
                    s = 1.0 if i == J else 0.0
                    for a in range(8):
                        s += U[hexes[e, a], i] * dNdX[e, q, a, J]
                    for mm in range(nenh[e]):
                        s += alpha[e, mm, i] * G[e, q, mm, J]
                    F[e, q, i, J] = s
            f = F[e, q]
            det = (f[0, 0] * (f[1, 1] * f[2, 2] - f[1, 2] * f[2, 1])
                   - f[0, 1] * (f[1, 0] * f[2, 2] - f[1, 2] * f[2, 0])
                   + f[0, 2] * (f[1, 0] * f[2, 1] - f[1, 1] * f[2, 0]))
            if not det > 0.0:
                nneg += 1
    return nneg


@njit(cache=True)
def _bmat(Fq, g, B):
    """Green-Lagrange B-matrix of one 'node' with reference gradient g: dE_v = B du."""
    for k in range(3):
        f0 = Fq[k, 0]
        f1 = Fq[k, 1]
        f2 = Fq[k, 2]
        B[0, k] = f0 * g[0]
        B[1, k] = f1 * g[1]
        B[2, k] = f2 * g[2]
        B[3, k] = f0 * g[1] + f1 * g[0]
        B[4, k] = f1 * g[2] + f2 * g[1]
        B[5, k] = f0 * g[2] + f2 * g[0]


@njit(cache=True)
def _solve_inplace(A, Bm, n, ncol):
    """Solve A X = Bm (A n x n, Bm n x ncol) by Gauss elimination with partial pivoting.

    A and Bm are overwritten (Bm by X). Returns False if A is numerically singular.
    """
    scale = 0.0
    for i in range(n):
        for j in range(n):
            v = abs(A[i, j])
            if v > scale:
                scale = v
    if not scale > 0.0:
        return False
    for c in range(n):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, n):
            v = abs(A[r, c])
            if v > best:
                best = v
                p = r
        if not best > 1e-14 * scale:
            return False
        if p != c:
            for j in range(n):
                t = A[c, j]
                A[c, j] = A[p, j]
                A[p, j] = t
            for j in range(ncol):
                t = Bm[c, j]
                Bm[c, j] = Bm[p, j]
                Bm[p, j] = t
        inv = 1.0 / A[c, c]
        for r in range(c + 1, n):
            fct = A[r, c] * inv
            if fct != 0.0:
                for j in range(c + 1, n):
                    A[r, j] -= fct * A[c, j]
                for j in range(ncol):
                    Bm[r, j] -= fct * Bm[c, j]
    for c in range(n - 1, -1, -1):
        inv = 1.0 / A[c, c]
        for j in range(ncol):
            s = Bm[c, j]
            for k in range(c + 1, n):
                s -= A[c, k] * Bm[k, j]
            Bm[c, j] = s * inv
    return True


@njit(cache=True)
def element_matrices(e, hexes, dNdX, wdet, G, nenh, F, S, D, with_K, Ke, fe, B, DB):
    """Internal force fe (3*nen,) and tangent Ke (3*nen, 3*nen) of element e.

    nen = 8 + nenh 'nodes' (nenh of this element; the incompatible modes act as nodes
    with gradients G).
    fe_ak = sum_q w B_a^T S;  Ke_ab = sum_q w (B_a^T D B_b + (g_a . S g_b) I).
    B (nen,6,3), DB (nen,6,3) are scratch buffers.
    """
    nq = dNdX.shape[1]
    nen = 8 + nenh
    nd = 3 * nen
    for i in range(nd):
        fe[i] = 0.0
    if with_K:
        for i in range(nd):
            for j in range(nd):
                Ke[i, j] = 0.0
    Sm = np.empty((3, 3))
    for q in range(nq):
        w = wdet[e, q]
        Fq = F[e, q]
        Sq = S[e, q]
        for a in range(nen):
            if a < 8:
                _bmat(Fq, dNdX[e, q, a], B[a])
            else:
                _bmat(Fq, G[e, q, a - 8], B[a])
        for a in range(nen):
            for k in range(3):
                s = 0.0
                for I in range(6):
                    s += B[a, I, k] * Sq[I]
                fe[3 * a + k] += w * s
        if not with_K:
            continue
        Dq = D[e, q]
        Sm[0, 0] = Sq[0]
        Sm[1, 1] = Sq[1]
        Sm[2, 2] = Sq[2]
        Sm[0, 1] = Sq[3]
        Sm[1, 0] = Sq[3]
        Sm[1, 2] = Sq[4]
        Sm[2, 1] = Sq[4]
        Sm[0, 2] = Sq[5]
        Sm[2, 0] = Sq[5]
        for b in range(nen):
            for I in range(6):
                for l in range(3):
                    s = 0.0
                    for K in range(6):
                        s += Dq[I, K] * B[b, K, l]
                    DB[b, I, l] = s
        for a in range(nen):
            ga0 = dNdX[e, q, a, 0] if a < 8 else G[e, q, a - 8, 0]
            ga1 = dNdX[e, q, a, 1] if a < 8 else G[e, q, a - 8, 1]
            ga2 = dNdX[e, q, a, 2] if a < 8 else G[e, q, a - 8, 2]
            sg0 = Sm[0, 0] * ga0 + Sm[1, 0] * ga1 + Sm[2, 0] * ga2
            sg1 = Sm[0, 1] * ga0 + Sm[1, 1] * ga1 + Sm[2, 1] * ga2
            sg2 = Sm[0, 2] * ga0 + Sm[1, 2] * ga1 + Sm[2, 2] * ga2
            for b in range(a, nen):
                if b < 8:
                    gb0 = dNdX[e, q, b, 0]
                    gb1 = dNdX[e, q, b, 1]
                    gb2 = dNdX[e, q, b, 2]
                else:
                    gb0 = G[e, q, b - 8, 0]
                    gb1 = G[e, q, b - 8, 1]
                    gb2 = G[e, q, b - 8, 2]
                geo = w * (sg0 * gb0 + sg1 * gb1 + sg2 * gb2)
                for k in range(3):
                    for l in range(3):
                        s = 0.0
                        for I in range(6):
                            s += B[a, I, k] * DB[b, I, l]
                        v = w * s
                        if k == l:
                            v += geo
                        Ke[3 * a + k, 3 * b + l] += v
    if with_K:
        for a in range(nen):
            for b in range(a + 1, nen):
                for k in range(3):
                    for l in range(3):
                        Ke[3 * b + l, 3 * a + k] = Ke[3 * a + k, 3 * b + l]


@njit(cache=True)
def assemble(hexes, dNdX, wdet, G, nenh, F, S, D, fixed, duc, blockpos, nodeptr, indptr,
             diagpos, diag_fixed, with_K, data, fint, fcond, fabs, Hc, hc, ra):
    """Assemble the (condensed) tangent into ``data`` and the force vectors.

    Inputs: fixed (ndof,) uint8 Dirichlet mask; duc (ndof,) prescribed increment on
    fixed DOFs (zero elsewhere): fcond gets the coupling K_fc duc so the first Newton
    iteration of a step is the consistent linearised predictor.
    Outputs (overwritten): data (nnz,) CSR values with rows/columns of fixed DOFs
    zeroed and ``diag_fixed`` on their diagonal; fint (ndof,) internal force
    (displacement part, fixed DOFs included: reactions); fcond (ndof,) condensed
    right-hand side fint - K_ua K_aa^-1 r_a + K_fc duc; fabs (ndof,) sum of |element
    forces| (a force scale); Hc (m,9,24) = K_aa^-1 K_au, hc (m,9) = K_aa^-1 r_a and
    ra (m,9) the mode residuals (elements with nenh[e] = 3; nenh is (m,)).
    Returns the number of elements whose K_aa was singular (their modes are frozen).
    """
    m = hexes.shape[0]
    Ke = np.empty((33, 33))
    fe = np.empty(33)
    B = np.empty((11, 6, 3))
    DB = np.empty((11, 6, 3))
    Kaa = np.empty((9, 9))
    RHS = np.empty((9, 25))
    Kc = np.empty((24, 24))
    fc = np.empty(24)
    ue = np.empty(24)
    nsing = 0
    fint[:] = 0.0
    fcond[:] = 0.0
    fabs[:] = 0.0
    if with_K:
        data[:] = 0.0
    for e in range(m):
        ne = nenh[e]
        na = 3 * ne
        element_matrices(e, hexes, dNdX, wdet, G, ne, F, S, D, with_K, Ke, fe, B, DB)
        for i in range(24):
            fc[i] = fe[i]
        if ne > 0:
            for i in range(na):
                ra[e, i] = fe[24 + i]
        if with_K:
            for i in range(24):
                for j in range(24):
                    Kc[i, j] = Ke[i, j]
            if ne > 0:
                for i in range(na):
                    for j in range(na):
                        Kaa[i, j] = Ke[24 + i, 24 + j]
                    for j in range(24):
                        RHS[i, j] = Ke[24 + i, j]
                    RHS[i, 24] = fe[24 + i]
                ok = _solve_inplace(Kaa, RHS, na, 25)
                if ok:
                    for i in range(na):
                        for j in range(24):
                            Hc[e, i, j] = RHS[i, j]
                        hc[e, i] = RHS[i, 24]
                    # K* = Kuu - Kua H,  f* = fu - Kua h
                    for i in range(24):
                        s2 = 0.0
                        for k in range(na):
                            s2 += Ke[i, 24 + k] * hc[e, k]
                        fc[i] -= s2
                        for j in range(24):
                            s = 0.0
                            for k in range(na):
                                s += Ke[i, 24 + k] * Hc[e, k, j]
                            Kc[i, j] -= s
                else:
                    nsing += 1
                    for i in range(na):
                        hc[e, i] = 0.0
                        for j in range(24):
                            Hc[e, i, j] = 0.0
            # coupling to prescribed increments
            anyc = False
            for a in range(8):
                for k in range(3):
                    r = 3 * hexes[e, a] + k
                    ue[3 * a + k] = duc[r]
                    if duc[r] != 0.0:
                        anyc = True
            if anyc:
                for i in range(24):
                    s = 0.0
                    for j in range(24):
                        s += Kc[i, j] * ue[j]
                    fc[i] += s
        # scatter
        for a in range(8):
            A = hexes[e, a]
            for i in range(3):
                r = 3 * A + i
                fint[r] += fe[3 * a + i]
                fcond[r] += fc[3 * a + i]
                fabs[r] += abs(fe[3 * a + i])
            if not with_K:
                continue
            deg = nodeptr[A + 1] - nodeptr[A]
            for b in range(8):
                Bn = hexes[e, b]
                p = blockpos[e, 8 * a + b]
                kpos = 3 * (p - nodeptr[A])
                for i in range(3):
                    r = 3 * A + i
                    if fixed[r]:
                        continue
                    base = indptr[r] + kpos
                    for j in range(3):
                        if fixed[3 * Bn + j]:
                            continue
                        data[base + j] += Kc[3 * a + i, 3 * b + j]
    if with_K:
        for r in range(fixed.shape[0]):
            if fixed[r]:
                data[diagpos[r]] = diag_fixed
    return nsing


@njit(cache=True)
def update_modes(alpha0, s, du, hexes, Hc, hc, nenh, alpha):
    """alpha = alpha0 + s * dalpha, dalpha = -(h + H du_e) (static condensation)."""
    m = hexes.shape[0]
    ue = np.empty(24)
    for e in range(m):
        na = 3 * nenh[e]
        for i in range(3):
            for c in range(3):
                alpha[e, i, c] = alpha0[e, i, c]
        if na == 0:
            continue
        for a in range(8):
            for k in range(3):
                ue[3 * a + k] = du[3 * hexes[e, a] + k]
        for i in range(na):
            d = -hc[e, i]
            for j in range(24):
                d -= Hc[e, i, j] * ue[j]
            mm = i // 3
            c = i % 3
            alpha[e, mm, c] = alpha0[e, mm, c] + s * d


@njit(cache=True)
def mode_increment(du, hexes, Hc, hc, nenh, dalpha):
    """dalpha (m, 9) = -(h + H du_e) without applying it."""
    m = hexes.shape[0]
    for e in range(m):
        na = 3 * nenh[e]
        for i in range(na):
            d = -hc[e, i]
            for a in range(8):
                for k in range(3):
                    d -= Hc[e, i, 3 * a + k] * du[3 * hexes[e, a] + k]
            dalpha[e, i] = d


def build_pattern(hexes: np.ndarray, n_nodes: int):
    """Node-block CSR pattern of the 3-DOF-per-node stiffness and the element scatter map.

    Returns (indptr, indices, nodeptr, blockpos, diagpos): DOF-level CSR pattern (rows
    and columns sorted), node-level row pointer, blockpos (m, 64) = position of the
    node block (a, b) of element e in the node-level adjacency, diagpos (ndof,) the
    data index of each diagonal entry. DOF r = 3 * node + component.
    """
    hexes = np.asarray(hexes, dtype=np.int64)
    m = hexes.shape[0]
    rows = np.repeat(hexes, 8, axis=1).ravel()
    cols = np.tile(hexes, (1, 8)).ravel()
    key = rows * n_nodes + cols
    ukey, inv = np.unique(key, return_inverse=True)
    urow = ukey // n_nodes
    ucol = ukey % n_nodes
    deg = np.bincount(urow, minlength=n_nodes)
    nodeptr = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(deg, out=nodeptr[1:])
    blockpos = inv.reshape(m, 64).astype(np.int64)
    ndof = 3 * n_nodes
    rowlen = np.repeat(3 * deg, 3)
    indptr = np.zeros(ndof + 1, dtype=np.int64)
    np.cumsum(rowlen, out=indptr[1:])
    # columns of node-row A: for each neighbour B (sorted) 3B, 3B+1, 3B+2; same for the
    # three DOF rows of A
    blockcols = (3 * ucol[:, None] + np.arange(3)[None, :])      # (nblocks, 3)
    indices = np.empty(indptr[-1], dtype=np.int64)
    _fill_indices(nodeptr, blockcols, indices)
    diagpos = np.empty(ndof, dtype=np.int64)
    _diag_positions(indptr, indices, diagpos)
    return indptr, indices, nodeptr, blockpos, diagpos


@njit(cache=True)
def _fill_indices(nodeptr, blockcols, indices):
    n = nodeptr.shape[0] - 1
    pos = 0
    for A in range(n):
        for i in range(3):
            for p in range(nodeptr[A], nodeptr[A + 1]):
                for j in range(3):
                    indices[pos] = blockcols[p, j]
                    pos += 1


@njit(cache=True)
def _diag_positions(indptr, indices, diagpos):
    for r in range(indptr.shape[0] - 1):
        diagpos[r] = -1
        for p in range(indptr[r], indptr[r + 1]):
            if indices[p] == r:
                diagpos[r] = p
                break


@njit(cache=True)
def cauchy_from_pk2(F, S, sigma):
    """Cauchy stress sigma (n,3,3) = F S F^T / J from F (n,3,3) and Voigt PK2 S (n,6)."""
    Sm = np.empty((3, 3))
    for q in range(F.shape[0]):
        Sv = S[q]
        Sm[0, 0] = Sv[0]
        Sm[1, 1] = Sv[1]
        Sm[2, 2] = Sv[2]
        Sm[0, 1] = Sv[3]
        Sm[1, 0] = Sv[3]
        Sm[1, 2] = Sv[4]
        Sm[2, 1] = Sv[4]
        Sm[0, 2] = Sv[5]
        Sm[2, 0] = Sv[5]
        f = F[q]
        J = (f[0, 0] * (f[1, 1] * f[2, 2] - f[1, 2] * f[2, 1])
             - f[0, 1] * (f[1, 0] * f[2, 2] - f[1, 2] * f[2, 0])
             + f[0, 2] * (f[1, 0] * f[2, 1] - f[1, 1] * f[2, 0]))
        for i in range(3):
            for j in range(3):
                s = 0.0
                for k in range(3):
                    for l in range(3):
                        s += f[i, k] * Sm[k, l] * f[j, l]
                sigma[q, i, j] = s / J
