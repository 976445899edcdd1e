"""A row section in generalized plane strain: gel cores and SMP wall, nonlinear.

The section of a long prismatic column is a 2D problem: in-plane displacement u(X, Y)
and F = [[I + grad u, 0], [0, F_zz]] with F_zz = lam + k y_def (sections plane in the
deformed coordinates, y_def along ``axis``; the energy's dependence on y_def is the
curved fibres' in-plane load P_zz k). Both materials are the full model's own laws:
the gel through ``materials._gel_stress.gel_pk2`` (drained, Donnan, at the bath pH) and
the wall St Venant-Kirchhoff (or the SMP law's neo-Hookean form, ``wall_law``) at its
relaxed modulus E_inf (the rubbery state in which shapes form). P1 triangles: the wall's O-grid (``wall_modes._row_mesh``, quads split)
and each core's disc (``_disc``), sharing the hole nodes; total-Lagrangian Newton on
(u, lam, k) with the axial force and moment prescribed (or lam / k held), along a pH
path from the reference pH (continuation with step halving). Relaxed and elastic: the
exact section response of a prismatic column after a long hold, ~5-15 s.

Used by ``core_shift`` (the cores' shifts in their holes, which the ROM's plane fibre
sections do not have) and as an independent reference for the ROM's section law
(``tests/solver/rom/test_core_shift.py``: against the 3D FEM's cyclic layer and the
ROM's relaxed interior).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from . import wall_modes as wm

#: divisions (rays around each hole, wall elements across, disc rings)
N_CIRC = 96
N_RAD = 6
N_DISC = 16


def _disc(loop_X, c, n_r):
    """P1 disc filling a hole loop, rings scaled toward c: nodes, triangles (ccw), areas,
    index of the outer ring's nodes (in loop order)."""
    nb = len(loop_X)
    Xd = np.concatenate([c[None]] + [c + (j / n_r) * (loop_X - c) for j in range(1, n_r + 1)])
    ring = [1 + (j - 1) * nb + np.arange(nb) for j in range(1, n_r + 1)]
    k, kp = np.arange(nb), (np.arange(nb) + 1) % nb
    T = [np.column_stack([np.zeros(nb, int), ring[0][k], ring[0][kp]])]
    for a, b in zip(ring[:-1], ring[1:]):
        T += [np.column_stack([a[k], b[k], b[kp]]), np.column_stack([a[k], b[kp], a[kp]])]
    T = np.concatenate(T)
    P = Xd[T]
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    A = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    T[A < 0] = T[A < 0][:, [0, 2, 1]]
    return Xd, T, np.abs(A), ring[-1]


def _tri_grads(X, T):
    P = X[T]
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    A = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    g = np.zeros((len(T), 3, 2))
    g[:, 1] = np.stack([e2[:, 1], -e2[:, 0]], -1) / (2 * A)[:, None]
    g[:, 2] = np.stack([-e1[:, 1], e1[:, 0]], -1) / (2 * A)[:, None]
    g[:, 0] = -g[:, 1] - g[:, 2]
    return g, A


def affine_shifts(Xe, Ue, a, groups):
    """(len(groups), 2): per group of elements (boolean masks), its area-weighted mean
    in-plane displacement beyond the whole section's area-weighted least-squares affine
    fit of Ue on Xe (element centroids and displacements, reference areas a)."""
    C, uc = (a[:, None] * Xe).sum(0) / a.sum(), (a[:, None] * Ue).sum(0) / a.sum()
    R = Xe - C
    G = np.linalg.solve((a[:, None, None] * R[:, :, None] * R[:, None, :]).sum(0),
                        (a[:, None, None] * R[:, :, None] * (Ue - uc)[:, None, :]).sum(0)).T
    out = np.zeros((len(groups), 2))
    for k, sel in enumerate(groups):
        Ag = a[sel].sum()
        out[k] = ((a[sel, None] * Ue[sel]).sum(0) / Ag - uc -
                  G @ ((a[sel, None] * Xe[sel]).sum(0) / Ag - C))
    return out


_VOIGT = ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))


def _nh(C, lam, mu):
    """Compressible neo-Hookean (the SMP law's "neo_hookean" form, ``_smp_kernels``):
    S = mu (I - C^-1) + lam ln J C^-1 and its tangent, Voigt (engineering shear)."""
    Ci = np.linalg.inv(C)
    lnJ = 0.5 * np.log(np.linalg.det(C))
    S3 = mu * (np.eye(3) - Ci) + (lam * lnJ)[:, None, None] * Ci
    S = np.stack([S3[:, i, j] for i, j in _VOIGT], -1)
    a = mu - lam * lnJ
    D = np.zeros((len(C), 6, 6))
    for A, (i, j) in enumerate(_VOIGT):
        for B, (k, l) in enumerate(_VOIGT):
            D[:, A, B] = (lam * Ci[:, i, j] * Ci[:, k, l] +
                          a * (Ci[:, i, k] * Ci[:, j, l] + Ci[:, i, l] * Ci[:, j, k]))
    return S, D


class GPSCell:
    """One row section (cells as ``wall_modes.solve_row``: (d, ox, oy) per column)."""

    def __init__(self, cells, D, outer, gel, ref_pH, E_wall_MPa, nu, axis=1,
                 N=N_CIRC, n_r=N_RAD, n_disc=N_DISC, wall_law="svk"):
        from ..materials.gel import GelLaw
        X, Q, qcell, loops = wm._row_mesh(cells, D, outer, N, n_r)
        Q = wm._orient(X, Q)
        tri = [np.concatenate([Q[:, [0, 1, 2]], Q[:, [0, 2, 3]]])]
        reg = [np.zeros(2 * len(Q), dtype=np.int64)]           # 0 wall, 1 + k core k
        nodes = [X]
        n = len(X)
        for k, (lp, (d, ox, oy)) in enumerate(zip(loops, cells)):
            Xd, Td, _, outer_ring = _disc(X[lp], np.array([k * D + ox, oy]), n_disc)
            gid = np.empty(len(Xd), dtype=np.int64)
            gid[outer_ring] = lp
            inner = np.setdiff1d(np.arange(len(Xd)), outer_ring)
            gid[inner] = n + np.arange(len(inner))
            nodes.append(Xd[inner])
            n += len(inner)
            tri.append(gid[Td])
            reg.append(np.full(len(Td), 1 + k))
        self.X = np.concatenate(nodes)
        self.T = np.concatenate(tri)
        self.reg = np.concatenate(reg)
        self.n_cells = len(cells)
        self.D = float(D)           # cell pitch, mm (cell k centred at x = k D)
        self.g, self.A = _tri_grads(self.X, self.T)
        if np.any(self.A <= 0):
            raise RuntimeError("gps_cell: inverted reference triangle")
        self.law = GelLaw(gel, ref_pH)
        self.kTv = gel.kT_over_v_MPa
        self.ref_pH = float(ref_pH)
        lam_l = E_wall_MPa * nu / ((1 + nu) * (1 - 2 * nu))
        mu = E_wall_MPa / (2 * (1 + nu))
        self.Dw = np.zeros((6, 6))
        self.Dw[:3, :3] = lam_l
        self.Dw[[0, 1, 2], [0, 1, 2]] += 2 * mu
        self.Dw[[3, 4, 5], [3, 4, 5]] = mu
        self.nu = float(nu)
        if wall_law not in ("svk", "neo_hookean"):
            raise ValueError(f"wall_law {wall_law!r} is not 'svk' or 'neo_hookean'")
        self.wall_law = wall_law
        self._lam_l, self._mu = lam_l, mu
        self.axis = int(axis)
        #: the curved fibres' in-plane load P_zz k in the equilibrium (False: left out, a
        #: non-conservative diagnostic that isolates it)
        self.body_load = True
        self.N = 0.0
        self.M = 0.0
        self._pH = float(ref_pH)
        dof = np.stack([2 * self.T, 2 * self.T + 1], -1).reshape(-1, 6)
        self._rows = np.repeat(dof, 6, 1).ravel()
        self._cols = np.tile(dof, (1, 6)).ravel()
        self._dof = dof
        far = int(np.argmax(X[:, 0] - X[0, 0]))
        self.free = np.setdiff1d(np.arange(2 * n), np.array([0, 1, 2 * far + 1]))
        self.ndof = 2 * n
        self.z = np.zeros(2 * n + 2)
        self.z[2 * n] = 1.0

    # ------------------------------------------------------------------ material
    def _stress(self, U, lam, k):
        """Per triangle: F (m, 3, 3) with F_zz = lam + k y_def (y_def the centroid's
        deformed coordinate along ``self.axis``), PK2 (m, 6), tangent (m, 6, 6), y_def,
        bad count."""
        from ..materials import _gel_stress
        from ..materials.gel import ph_to_x
        m = len(self.T)
        F = np.zeros((m, 3, 3))
        F[:, :2, :2] = np.eye(2) + np.einsum("mak,mai->mik", self.g, U[self.T])
        yd = (self.X[self.T] + U[self.T]).mean(1)[:, self.axis]
        F[:, 2, 2] = lam + k * yd
        S = np.zeros((m, 6))
        Dt = np.zeros((m, 6, 6))
        w = self.reg == 0
        C = np.einsum("nki,nkj->nij", F[w], F[w])
        if self.wall_law == "svk":
            E = np.stack([0.5 * (C[:, 0, 0] - 1), 0.5 * (C[:, 1, 1] - 1),
                          0.5 * (C[:, 2, 2] - 1), C[:, 0, 1], C[:, 1, 2], C[:, 0, 2]], -1)
            S[w] = E @ self.Dw.T
            Dt[w] = self.Dw
        else:
            S[w], Dt[w] = _nh(C, self._lam_l, self._mu)
        g = ~w
        Sg = np.zeros((int(g.sum()), 6))
        Dg = np.zeros((int(g.sum()), 6, 6))
        xH = np.full(int(g.sum()), float(ph_to_x(self._pH)))
        nbad = _gel_stress.gel_pk2(np.ascontiguousarray(F[g]), xH, self.law.lam0,
                                   *self.law._args, self.kTv, Sg, Dg)
        S[g], Dt[g] = Sg, Dg
        nbad += int(np.count_nonzero(np.linalg.det(F[:, :2, :2]) <= 0) +
                    np.count_nonzero(F[:, 2, 2] <= 0))
        return F, S, Dt, yd, nbad

    def _system(self, z, want_K=True):
        """Residual (ndof + 2) of the incremental potential in z = (u, lam, k) with the
        section's axial force and moment prescribed (``self.N``, ``self.M``), and its
        Hessian; with ``self.fixed_lk`` lam and k stay as given."""
        n2 = self.ndof
        U = z[:n2].reshape(-1, 2)
        lam, k = z[n2], z[n2 + 1]
        F, S6, D6, yd, nbad = self._stress(U, lam, k)
        ip = [0, 1, 3]
        S, Dm = S6[:, ip], D6[:, ip][:, :, ip]
        Fzz = F[:, 2, 2]
        Pzz = Fzz * S6[:, 2]
        dPdF = S6[:, 2] + Fzz * Fzz * D6[:, 2, 2]        # dP_zz / dF_zz
        Dzi = Fzz[:, None] * D6[:, 2, ip]                # dP_zz / dE_ip
        g, A = self.g, self.A
        B = np.zeros((len(A), 3, 3, 2))
        B[:, 0] = g[:, :, 0:1] * F[:, None, :2, 0]
        B[:, 1] = g[:, :, 1:2] * F[:, None, :2, 1]
        B[:, 2] = g[:, :, 1:2] * F[:, None, :2, 0] + g[:, :, 0:1] * F[:, None, :2, 1]
        B = B.reshape(len(A), 3, 6)
        ea = np.zeros(6)
        ea[self.axis::2] = 1.0 / 3.0                     # d y_def / d u (element)
        bl = 1.0 if self.body_load else 0.0
        fe = np.einsum("mia,mi,m->ma", B, S, A) + bl * (A * Pzz * k)[:, None] * ea[None]
        r = np.zeros(n2 + 2)
        np.add.at(r, self._dof.ravel(), fe.ravel())
        r[n2] = (A * Pzz).sum() - self.N
        r[n2 + 1] = (A * Pzz * yd).sum() - self.M
        if not want_K:
            return r, None, nbad
        S2 = np.stack([np.stack([S[:, 0], S[:, 2]], -1), np.stack([S[:, 2], S[:, 1]], -1)], 1)
        kg = np.einsum("mai,mij,mbj->mab", g, S2, g)
        Kg = np.zeros((len(A), 3, 2, 3, 2))
        Kg[:, :, 0, :, 0] = kg
        Kg[:, :, 1, :, 1] = kg
        dPdu = np.einsum("mi,mia->ma", Dzi, B) + (dPdF * k)[:, None] * ea[None]   # (m, 6)
        cross = np.einsum("mia,mi->ma", B, Fzz[:, None] * D6[:, ip, 2])          # d f_ip / dF_zz
        Ke = (np.einsum("mia,mij,mjb,m->mab", B, Dm, B, A) + Kg.reshape(-1, 6, 6) * A[:, None, None]
              + bl * (A * k)[:, None, None] * (ea[None, :, None] * dPdu[:, None, :])
              + (A * k)[:, None, None] * (cross[:, :, None] * ea[None, None, :]))
        # couplings with lam and k
        fl = A[:, None] * (cross + (dPdF * k)[:, None] * ea[None])     # d r_lam / d u
        fk = fl * yd[:, None] + (A * Pzz)[:, None] * ea[None]          # d r_k / d u
        # d f_u / d lam, d f_u / d k: the same without the body load's part
        fl_u = A[:, None] * (cross + bl * (dPdF * k)[:, None] * ea[None])
        fk_u = fl_u * yd[:, None] + bl * (A * Pzz)[:, None] * ea[None]
        rows = [self._rows, self._dof.ravel(), np.full(self._dof.size, n2),
                self._dof.ravel(), np.full(self._dof.size, n2 + 1)]
        cols = [self._cols, np.full(self._dof.size, n2), self._dof.ravel(),
                np.full(self._dof.size, n2 + 1), self._dof.ravel()]
        vals = [Ke.ravel(), fl_u.ravel(), fl.ravel(), fk_u.ravel(), fk.ravel()]
        kll = (A * dPdF).sum()
        klk = (A * dPdF * yd).sum()
        kkk = (A * dPdF * yd * yd).sum()
        rows.append(np.array([n2, n2, n2 + 1, n2 + 1]))
        cols.append(np.array([n2, n2 + 1, n2, n2 + 1]))
        vals.append(np.array([kll, klk, klk, kkk]))
        K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(n2 + 2, n2 + 2))
        return r, K, nbad

    # ------------------------------------------------------------------ solve
    def solve(self, pH, lam=None, k=None, tol=1e-9, maxit=30):
        """Newton from the current state at bath pH; lam / k given: held there (rollers
        when k = 0), None: solved for the prescribed force / moment (self.N, self.M, 0
        by default). True if converged (state kept), else False (state restored)."""
        self._pH = float(pH)
        z0 = self.z.copy()
        z = z0.copy()
        fr = self.free
        if lam is not None:
            z[self.ndof] = lam
        if k is not None:
            z[self.ndof + 1] = k
        extra = [self.ndof + i for i, v in enumerate((lam, k)) if v is None]
        fr = np.concatenate([fr, np.array(extra, dtype=np.int64)])
        r, K, nbad = self._system(z)
        r0 = max(np.linalg.norm(r[fr]), 1e-12)
        for _ in range(maxit):
            if nbad:
                break
            dz = np.zeros_like(z)
            dz[fr] = -spl.spsolve(K[fr][:, fr].tocsc(), r[fr])
            t = 1.0
            rn = np.linalg.norm(r[fr])
            while t > 1e-3:
                rt, _, nb = self._system(z + t * dz, want_K=False)
                if nb == 0 and np.linalg.norm(rt[fr]) < rn * (1 - 1e-4 * t) + 1e-14:
                    break
                t *= 0.5
            else:
                break
            z = z + t * dz
            r, K, nbad = self._system(z)
            if np.linalg.norm(r[fr]) < tol * max(r0, 1.0) or np.linalg.norm(t * dz) < 1e-12:
                self.z = z
                return True
        self.z = z0
        return False

    @property
    def U(self):
        return self.z[:self.ndof].reshape(-1, 2)

    def path(self, pH_end, n_steps=12, lam=None, k=None, measure=None, partial=False):
        """Reference pH -> pH_end (continuation, steps halved on failure), lam / k as
        ``solve``; the state after every step (pH, lam, k, ``measure()``; or what the
        callable ``measure`` returns). Where a step fails even at 1e-3 pH: RuntimeError,
        or with ``partial`` the states so far (``failed_pH`` says where it stopped; None
        when the path reached pH_end); the cell stays at the last converged state."""
        measure = measure or self.measure
        self.failed_pH = None
        out = []
        cur = self.ref_pH
        targets = list(np.linspace(cur, pH_end, n_steps + 1)[1:])
        while targets:
            p = targets[0]
            if self.solve(p, lam, k):
                cur = p
                targets.pop(0)
                out.append((p, float(self.z[self.ndof]), float(self.z[self.ndof + 1]),
                            measure()))
            else:
                if abs(p - cur) < 1e-3:
                    if partial:
                        self.failed_pH = float(p)
                        return out
                    raise RuntimeError(f"gps_cell: no convergence at pH {p:.4f}")
                targets.insert(0, 0.5 * (cur + p))
        return out

    def load_compliance(self):
        """(n_cells, 2, 2): per core, its centroid shift beyond the section's affine image
        per unit in-plane line load on it (N/mm, uniform over the core's area) against
        the opposite load uniform over the wall's area, axial force held at zero, on the
        current state's tangent (its prestress included): the curved fibres' axial stress
        loads a bent section in plane (``core_shift``, "Curvature")."""
        n2 = self.ndof
        _, K, _ = self._system(self.z)
        fr = np.concatenate([self.free, np.array([n2])])
        lu = spl.splu(K[fr][:, fr].tocsc())
        wall = self.reg == 0
        out = np.zeros((self.n_cells, 2, 2))
        for i in range(self.n_cells):
            core = self.reg == 1 + i
            for ax in range(2):
                f = np.zeros(n2 + 2)
                for sel, tot in ((core, 1.0), (wall, -1.0)):
                    w = self.A[sel] / (3.0 * self.A[sel].sum()) * tot
                    np.add.at(f, 2 * self.T[sel].ravel() + ax, np.repeat(w, 3))
                dz = np.zeros(n2 + 2)
                dz[fr] = lu.solve(f[fr])
                out[i, :, ax] = self._shifts(dz[:n2].reshape(-1, 2))[i]
        return out

    # ------------------------------------------------------------------ output
    def _shifts(self, U):
        """Per core: its centroid displacement beyond the section's affine image under the
        in-plane displacement U (``affine_shifts``), (n_cells, 2)."""
        return affine_shifts(self.X[self.T].mean(1), U[self.T].mean(1), self.A,
                             [self.reg == 1 + k for k in range(self.n_cells)])

    def measure(self):
        """Per core: hole strain s (core area A_h (tau + s)^2, tau the wall law's free
        Poisson contraction at lam, ``_wall_law.free_tau``) and its centroid shift beyond
        the section's affine image (full area-weighted least-squares fit of the in-plane
        displacement), mm."""
        from ._wall_law import LAWS, free_tau
        x = self.X + self.U
        lam = float(self.z[self.ndof])
        tau = free_tau(lam, self.nu, LAWS[self.wall_law])
        shifts = self._shifts(self.U)
        out = []
        for k in range(self.n_cells):
            sel = self.reg == 1 + k
            ad = np.abs(_tri_grads(x, self.T[sel])[1]).sum()
            out.append(dict(s=math.sqrt(ad / self.A[sel].sum()) - tau, shift=shifts[k]))
        return out
