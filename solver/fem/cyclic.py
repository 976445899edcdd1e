"""Cyclic-periodic cell: one layer of a long uniform column, no ends (mm-N-MPa-s).

In the interior of a long column of identical layers every layer deforms alike up to a
rigid motion, so the deformed top face of a layer is the deformed bottom face moved by
one rigid map (Q, t) for all nodes:

    x_top(X_b + h e_z) = Q x(X_b) + t,         Q = exp(phi^) in SO(3).

:class:`CyclicSolver` solves one layer with exactly that constraint: the top face's
nodes are slaves of their bottom partners (same reference (X, Y)), and (phi, t) are six
global unknowns whose residuals are the net force and moment carried across the cut.
Zero loads on them is a free column (N = V = M = T = 0); ``moment_Nmm`` prescribes the
moment (pure bending). The faces may warp (identically): nothing holds sections plane,
in reference or deformed coordinates. Six pins on the bottom face remove the rigid
motion of the whole column. Q's rotation angle is the rotation per layer of any
material section, the long column's interior bending rate, with the discretisation of
one layer (a long column's run costs Lv times as much for the same mesh).

Newton on the reduced unknowns q = (u of the non-top nodes, phi, t) with the exact
constraint (u_top = Q (X_b + u_b) + t - X_top after every update, Q <- exp(dphi^) Q), the
tangent T^T K T plus the constraint's geometric part (the moments of the cut forces
under a rotation), the base solver's sub-stepping, cut-back and roll-back.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from . import _hex8
from .linsolve import LinearSolverError, make_linear_solver
from .solver import FEMSolver


def _hat(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _expm_so3(w):
    a = float(np.linalg.norm(w))
    K = _hat(w)
    if a < 1e-12:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + math.sin(a) / a * K + (1.0 - math.cos(a)) / a ** 2 * K @ K


def rotation_vector(Q):
    """phi with exp(phi^) = Q (angle in [0, pi))."""
    c = max(-1.0, min(1.0, 0.5 * (np.trace(Q) - 1.0)))
    a = math.acos(c)
    v = np.array([Q[2, 1] - Q[1, 2], Q[0, 2] - Q[2, 0], Q[1, 0] - Q[0, 1]])
    if a < 1e-12:
        return 0.5 * v
    return a / (2.0 * math.sin(a)) * v


def match_faces(X, z_bottom, z_top, tol=1e-7):
    """(bottom nodes, top nodes) paired by reference (X, Y); every node of both planes
    must have a partner."""
    b = np.flatnonzero(np.abs(X[:, 2] - z_bottom) <= tol)
    t = np.flatnonzero(np.abs(X[:, 2] - z_top) <= tol)
    if b.size != t.size:
        raise ValueError(f"faces z={z_bottom:g} / {z_top:g} have {b.size} / {t.size} nodes")
    key = {(round(X[i, 0] / tol), round(X[i, 1] / tol)): i for i in b}
    part = np.empty(t.size, dtype=np.int64)
    for k, i in enumerate(t):
        j = key.get((round(X[i, 0] / tol), round(X[i, 1] / tol)))
        if j is None:
            raise ValueError(f"top node {i} at {X[i, :2]} has no bottom partner")
        part[k] = j
    return part, t


class CyclicSolver(FEMSolver):
    """A :class:`FEMSolver` whose ``top`` nodes follow ``bottom`` nodes by one rigid map.

    Args (besides FEMSolver's): bottom, top: paired node arrays (``match_faces``).
    Call :meth:`pin_bottom` (or add Dirichlet sets on non-top nodes) before solving;
    Dirichlet sets must not contain top nodes. State: ``Q`` (3, 3), ``t`` (3,) mm, and
    ``moment_Nmm`` (3,) / ``force_N`` (3,), loads on the map's rotation / translation
    (default zero: a free column), reached linearly over each step like nodal loads.
    """

    def __init__(self, nodes, hexes, region, materials, *, bottom, top, **kw):
        super().__init__(nodes, hexes, region, materials, **kw)
        self.bottom = np.asarray(bottom, dtype=np.int64)
        self.top = np.asarray(top, dtype=np.int64)
        if self.bottom.shape != self.top.shape or np.intersect1d(self.bottom, self.top).size:
            raise ValueError("bottom and top must be disjoint paired node arrays")
        d = self.nodes[self.top] - self.nodes[self.bottom]
        if np.ptp(d, axis=0).max() > 1e-9 * max(1.0, float(np.abs(d).max())):
            raise ValueError("top nodes must be one translation of their bottom partners")
        self.Q = np.eye(3)
        self.t = d[0].copy()                 # the reference map: a translation
        self._Qt, self._tt = self.Q.copy(), self.t.copy()
        self.moment_Nmm = np.zeros(3)
        self.force_N = np.zeros(3)
        self._gl0 = np.zeros(6)              # global loads at the committed state
        self._gl_target = None
        self._red_ls = None
        self._red_pattern = None
        self.last_cut = None                 # (force (3,), moment (3,)) across the cut
        self._a1 = 1.0                       # set by solve_step per attempt

    @classmethod
    def from_mesh_layer(cls, mesh, layer, materials, **kw):
        """The elements of one ``layer`` of a block mesh (its bottom / top interface planes
        must match node for node: any layer of a standard block, an interior layer of a
        curling column's sawtooth)."""
        keep = np.flatnonzero(np.asarray(mesh.layer) == layer)
        H = np.asarray(mesh.hexes)[keep]
        used, inv = np.unique(H.ravel(), return_inverse=True)
        X = np.asarray(mesh.nodes)[used]
        z0, z1 = layer * mesh.h_mm, (layer + 1) * mesh.h_mm
        b, t = match_faces(X, z0, z1)
        kw.setdefault("cell_index", np.asarray(mesh.cell_index)[keep])
        sol = cls(X, inv.reshape(-1, 8), np.asarray(mesh.region)[keep], materials,
                  bottom=b, top=t, **kw)
        sol.node_sets["bottom"], sol.node_sets["top"] = b, t
        return sol

    def pin_bottom(self):
        """Six pins on the bottom face: the node nearest its centre in x, y, z, the
        farthest one along x in y, z, the farthest one along y in z."""
        X = self.nodes[self.bottom]
        c = X.mean(0)
        a = self.bottom[np.argmin(np.linalg.norm(X - c, axis=1))]
        on_x = np.abs(X[:, 1] - self.nodes[a, 1]) < 1e-9
        bx = self.bottom[on_x][np.argmax(np.abs(X[on_x, 0] - self.nodes[a, 0]))]
        on_y = np.abs(X[:, 0] - self.nodes[a, 0]) < 1e-9
        by = self.bottom[on_y][np.argmax(np.abs(X[on_y, 1] - self.nodes[a, 1]))]
        self.add_dirichlet("pin_a", [a], (0, 1, 2))
        self.add_dirichlet("pin_x", [bx], (1, 2))
        self.add_dirichlet("pin_y", [by], (2,))
        return a, bx, by

    # ------------------------------------------------------------ reduction
    def _reduced_map(self):
        """Reduced DOF index of every full DOF (-1: slave or fixed), their count."""
        slave = np.zeros(self.ndof, dtype=bool)
        slave[FEMSolver.dofs(self.top)] = True
        fixed = self._fixed.astype(bool)
        if np.any(slave & fixed):
            raise ValueError("Dirichlet sets must not contain top (slave) nodes")
        idx = -np.ones(self.ndof, dtype=np.int64)
        m = ~slave & ~fixed
        idx[m] = np.arange(int(m.sum()))
        return idx, int(m.sum())

    def _T(self, U, Q, idx, nm):
        """Sparse (ndof, nm + 6) linearised constraint map and the slave arms a = Q y."""
        rows, cols, vals = [], [], []
        md = np.flatnonzero(idx >= 0)
        rows.append(md)
        cols.append(idx[md])
        vals.append(np.ones(md.size))
        y = self.nodes[self.bottom] + U[self.bottom]
        a = y @ Q.T
        for i in range(3):                   # slave comp i <- Q[i, j] * master comp j
            for j in range(3):
                md = idx[3 * self.bottom + j]
                ok = md >= 0
                rows.append(3 * self.top[ok] + i)
                cols.append(md[ok])
                vals.append(np.full(int(ok.sum()), Q[i, j]))
        # d(slave) / d(dphi) = -hat(a); d(slave) / dt = I
        for i, j, v in ((0, 1, a[:, 2]), (0, 2, -a[:, 1]), (1, 0, -a[:, 2]),
                        (1, 2, a[:, 0]), (2, 0, a[:, 1]), (2, 1, -a[:, 0])):
            rows.append(3 * self.top + i)
            cols.append(np.full(self.top.size, nm + j))
            vals.append(v)
        for i in range(3):
            rows.append(3 * self.top + i)
            cols.append(np.full(self.top.size, nm + 3 + i))
            vals.append(np.ones(self.top.size))
        T = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(self.ndof, nm + 6))
        return T, a

    def _geometric(self, R_top, a, Q, idx, nm):
        """The constraint's second-order part d(T^T)/dq R, R the slaves' residual forces:
        (phi, phi) sum a R^T - (a . R) I (symmetrised), (master, phi) Q^T hat(R)."""
        Gpp = a.T @ R_top - float(np.sum(a * R_top)) * np.eye(3)
        Gpp = 0.5 * (Gpp + Gpp.T)
        # Q^T hat(R_k), row c, column j, for every slave k
        H = np.zeros((self.top.size, 3, 3))
        H[:, 0, 1], H[:, 0, 2], H[:, 1, 2] = -R_top[:, 2], R_top[:, 1], -R_top[:, 0]
        H[:, 1, 0], H[:, 2, 0], H[:, 2, 1] = R_top[:, 2], -R_top[:, 1], R_top[:, 0]
        B = np.einsum("ic,kij->kcj", Q, H)
        r = idx[3 * self.bottom[:, None] + np.arange(3)[None, :]]          # (k, 3)
        rr = np.repeat(r[:, :, None], 3, axis=2)
        cc = np.broadcast_to(nm + np.arange(3)[None, None, :], rr.shape)
        ok = rr >= 0
        rows = np.concatenate([rr[ok], cc[ok], nm + np.repeat(np.arange(3), 3)])
        cols = np.concatenate([cc[ok], rr[ok], nm + np.tile(np.arange(3), 3)])
        vals = np.concatenate([B[ok], B[ok], Gpp.ravel()])
        return sp.csr_matrix((vals, (rows, cols)), shape=(nm + 6, nm + 6))

    def _apply_constraint(self, U, Q, t):
        U[self.top] = (self.nodes[self.bottom] + U[self.bottom]) @ Q.T + t - self.nodes[self.top]

    def _solve_reduced(self, Kr, rhs):
        Kr = Kr.tocsr()
        Kr.sum_duplicates()
        Kr.sort_indices()
        pat = (Kr.indptr, Kr.indices)
        if (self._red_ls is None or self._red_pattern[0].shape != pat[0].shape
                or self._red_pattern[1].shape != pat[1].shape
                or not np.array_equal(self._red_pattern[0], pat[0])
                or not np.array_equal(self._red_pattern[1], pat[1])):
            self._red_ls = make_linear_solver(self.linear_solver_name, Kr.indptr, Kr.indices)
            self._red_pattern = (Kr.indptr.copy(), Kr.indices.copy())
        self._red_ls.factor(Kr.data)
        return self._red_ls.solve(rhs)

    # ------------------------------------------------------------ Newton
    def solve_step(self, *, moment_Nmm=None, force_N=None, **kw):
        """FEMSolver.solve_step plus the map's loads (total at the step's end)."""
        gl1 = np.concatenate([self.moment_Nmm if moment_Nmm is None else moment_Nmm,
                              self.force_N if force_N is None else force_N]).astype(float)
        self._gl_target = gl1
        st = super().solve_step(**kw)
        self._gl_target = None
        if st.converged:
            self.moment_Nmm, self.force_N = gl1[:3].copy(), gl1[3:].copy()
            self._gl0 = gl1.copy()
        return st

    def _newton(self, ctxs, f_a, bc_a, max_iter, rtol, atol_rel, floor_rel, line_search):
        if any(np.any(bc_a[nm] != self.dirichlet[nm][1]) for nm in self.dirichlet):
            raise ValueError("CyclicSolver: prescribed displacements are not supported")
        Ut, at = self._Ut, self._alphat
        Ut[:] = self.U
        at[:] = self.alpha
        Q, t = self.Q.copy(), self.t.copy()
        self._Qt, self._tt = Q, t
        gl = self._gl0 if self._gl_target is None else self._gl_target
        gl = self._gl0 + self._a1 * (gl - self._gl0)
        idx, nm = self._reduced_map()
        duc = np.zeros(self.ndof)
        hist = []
        nb = self._evaluate(Ut, at, ctxs, duc)
        if nb:
            return False, 0, hist, f"{nb} invalid points at the start state"
        R_ref = float(np.linalg.norm(f_a))
        for it in range(max_iter + 1):
            T, a = self._T(Ut, Q, idx, nm)
            Rf = self._fint - f_a
            R_top = Rf.reshape(-1, 3)[self.top]
            r = T.T @ Rf
            r[nm:nm + 3] -= gl[:3]
            r[nm + 3:] -= gl[3:]
            rn = math.sqrt(float(r @ r) + float(np.sum(self._ra * self._ra)))
            if not math.isfinite(rn):
                return False, it, hist, "non-finite residual"
            hist.append(rn)
            if it == 0:
                R_ref = max(R_ref, rn)
            # the cut's forces play the reactions' part in the tolerance
            reac = float(np.linalg.norm(R_top)) + float(np.linalg.norm(Rf[self._fixed == 1]))
            tol = self._tolerance(rtol, atol_rel, floor_rel, max(R_ref, reac),
                                  float(np.linalg.norm(self._fabs)))
            if rn <= tol:
                self.last_cut = (R_top.sum(0), np.cross(a, R_top).sum(0))
                return True, it, hist, "converged"
            stop = self._stop_reason(it, hist, max_iter)
            if stop:
                return False, it, hist, stop
            K = sp.csr_matrix((self._data, self._indices, self._indptr),
                              shape=(self.ndof, self.ndof))
            Kr = (T.T @ K @ T) + self._geometric(R_top, a, Q, idx, nm)
            rc = T.T @ (self._fcond - f_a)
            rc[nm:nm + 3] -= gl[:3]
            rc[nm + 3:] -= gl[3:]
            try:
                dq = self._solve_reduced(Kr, -rc)
            except LinearSolverError as exc:
                return False, it, hist, f"linear solver: {exc}"
            du = T @ dq
            if self.has_modes:
                _hex8.mode_increment(du, self.hexes, self._Hc, self._hc, self._nenh,
                                     self._dalpha)
            da = self._dalpha
            U0, a0, Q0, t0 = Ut.copy(), at.copy(), Q.copy(), t.copy()
            s, accepted, last_nb = 1.0, False, 0
            for _ in range(8):
                Ut[:] = U0 + s * du.reshape(-1, 3)
                Q = _expm_so3(s * dq[nm:nm + 3]) @ Q0
                t = t0 + s * dq[nm + 3:]
                self._apply_constraint(Ut, Q, t)
                if self.has_modes:
                    at[:] = a0 + s * da.reshape(-1, 3, 3)
                last_nb = self._evaluate(Ut, at, ctxs, duc)
                if last_nb and line_search != "none":
                    s *= 0.25
                    continue
                accepted = not last_nb
                break
            if not accepted:
                return False, it + 1, hist, f"line search: {last_nb} invalid points"
            self._Qt, self._tt = Q, t
        return False, max_iter, hist, "no convergence"

    # ------------------------------------------------------------ state
    def _snapshot(self):
        return super()._snapshot() + (self.Q.copy(), self.t.copy())

    def _restore(self, snap, pH, T, f, bc, t):
        super()._restore(snap[:4], pH, T, f, bc, t)
        self.Q, self.t = snap[4].copy(), snap[5].copy()
        self._Qt, self._tt = self.Q.copy(), self.t.copy()

    def _restore_trial(self):
        super()._restore_trial()
        self._Qt, self._tt = self.Q.copy(), self.t.copy()

    def _commit(self, pH, T, f, bc, t):
        super()._commit(pH, T, f, bc, t)
        self.Q, self.t = self._Qt.copy(), self._tt.copy()

    # ------------------------------------------------------------ results
    def rotation_deg_per_layer(self):
        """Rotation vector of the map (deg per layer)."""
        return np.degrees(rotation_vector(self.Q))

    def pin_reactions(self):
        """(ndof,) forces on the pinned DOFs, slaves' forces mapped onto their masters:
        zero (to the tolerance) when the column is free."""
        R = (self._fint - self.fext).reshape(-1, 3).copy()
        np.add.at(R, self.bottom, R[self.top] @ self.Q)
        R[self.top] = 0.0
        R = R.reshape(-1)
        R[self._fixed == 0] = 0.0
        return R
