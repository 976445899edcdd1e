"""Total-Lagrangian finite-strain FEM solver core (hex8 / hex8i, mm-N-MPa-s-K).

    sol = FEMSolver(nodes, hexes, region, {0: GelAdapter(...), 1: SMPAdapter(...)},
                    cell_index=cell_index)          # gel: hex8, walls: hex8i
    # or FEMSolver.from_mesh(solver.fem.mesh.build_unit_mesh(...), materials)
    sol.add_dirichlet("base", bottom_nodes, components=(2,))
    st = sol.solve_step(pH_cell=[8.0, 8.0, ...], T=360.0, dt=600.0)
    st.converged, st.iterations, st.residual_history

One call of :meth:`FEMSolver.solve_step` takes the model from the committed state
(pH, T, nodal loads, prescribed displacements at the end of the last step) to the
given targets, linearly in a load fraction a in [0, 1] (pH, T, loads and prescribed
values interpolated, dt split in proportion). Each (sub)step is a full Newton
solve with the consistent tangent, a linearised predictor for prescribed
displacements, backtracking when a trial state is invalid (optionally an energy
line search), and automatic cut-back: a failed attempt
(no convergence in ``max_iter``, divergence, points outside a material's domain,
singular modes or a linear-solver error) is rolled back and retried with half the
increment, and after easy successes the increment grows again. If the increment
would fall below 2^-max_cuts of the step, the whole step is rolled back to the
state it started from and the status says why: a failed step never changes the
committed state (displacements, incompatible modes, material history, loads).

Convergence: ||r|| <= max(rtol * R_ref, atol_rel * ||f_abs||, floor_rel * ||diag K|| h)
where r holds the free residual forces and the incompatible-mode residuals,
R_ref = max(||r|| at the first iteration, ||f_ext||, ||reactions||), f_abs the sum of |element
forces| (a force scale that stays finite at equilibrium) and the last term the
round-off floor of a total-Lagrangian residual (a correction of ~floor_rel * h,
h = mean element size); defaults rtol 1e-8, atol_rel 1e-11, floor_rel 1e-13.

Regions: element region r is evaluated by ``materials[r]`` (see
:mod:`solver.fem.materials`); elements are stored sorted by region so each
adapter sees contiguous arrays of its own Gauss points.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import _hex8
from .linsolve import LinearSolverError, make_linear_solver
from .materials import MaterialAdapter, MaterialContext

ELEMENTS = {"hex8": 0, "hex8i": 3}


@dataclass
class StepStatus:
    """Outcome of :meth:`FEMSolver.solve_step`.

    converged: the whole step reached its targets (else the state is unchanged).
    iterations: Newton iterations over all attempts (including failed ones).
    n_substeps: converged substeps; n_cuts: rejected attempts (each halves the increment).
    residual_history: per attempt, the residual norm at each iteration (N).
    attempts: per attempt dict(a0, a1, converged, iterations, reason).
    negative_pivots: negative eigenvalues of the last factorised tangent (PARDISO sym.),
        > 0 means the equilibrium found is unstable (or a bifurcation was passed).
    """

    converged: bool
    iterations: int = 0
    n_substeps: int = 0
    n_cuts: int = 0
    residual_history: list = field(default_factory=list)
    attempts: list = field(default_factory=list)
    message: str = ""
    wall_time_s: float = 0.0
    t_assembly_s: float = 0.0
    t_factor_s: float = 0.0
    t_solve_s: float = 0.0
    negative_pivots: int | None = None

    def __bool__(self):
        return bool(self.converged)


class FEMSolver:
    """Holds mesh arrays, DOF maps, Dirichlet sets, loads and the committed state.

    Args:
        nodes: (n, 3) reference coordinates, mm (gel: its swollen reference geometry).
        hexes: (m, 8) connectivity, VTK/C3D8 order, positive volume.
        region: (m,) region id per element; ``materials[id]`` must be an adapter.
        materials: dict {region id: MaterialAdapter}.
        element: "auto" (default: each region's ``adapter.default_element``, i.e. hex8
            for the gel, hex8i for walls / elastic parts), "hex8i" (incompatible
            modes everywhere), "hex8" (plain trilinear everywhere) or a dict
            {region id: "hex8" | "hex8i"}.
        cell_index: (m,) optional cell id per element (pH_cell / T_cell inputs).
        linear_solver: name for :func:`solver.fem.linsolve.make_linear_solver`.
        pH0: initial bath pH per element (default: a gel region's ref_pH, else 7).
        T0: initial temperature, K (scalar or per element).
    DOF numbering: dof = 3 * node + component.
    """

    def __init__(self, nodes, hexes, region, materials, *, element="auto",
                 cell_index=None, linear_solver: str = "auto", pH0=None, T0=293.15):
        X = np.ascontiguousarray(nodes, dtype=float)
        H = np.ascontiguousarray(hexes, dtype=np.int64)
        if X.ndim != 2 or X.shape[1] != 3:
            raise ValueError(f"nodes must be (n, 3), got {X.shape}")
        if H.ndim != 2 or H.shape[1] != 8:
            raise ValueError(f"hexes must be (m, 8), got {H.shape}")
        if H.min() < 0 or H.max() >= X.shape[0]:
            raise ValueError("hexes reference nodes outside 0..n-1")
        reg = np.asarray(region, dtype=np.int64).reshape(-1)
        if reg.shape[0] != H.shape[0]:
            raise ValueError("region must have one entry per element")
        if not isinstance(materials, dict):
            materials = dict(enumerate(materials))
        for r in np.unique(reg):
            if int(r) not in materials or not isinstance(materials[int(r)], MaterialAdapter):
                raise ValueError(f"region {int(r)} has no MaterialAdapter in materials")
        if isinstance(element, dict):
            el_of = {int(r): element.get(int(r), materials[int(r)].default_element)
                     for r in np.unique(reg)}
        elif element == "auto":
            el_of = {int(r): materials[int(r)].default_element for r in np.unique(reg)}
        else:
            el_of = {int(r): element for r in np.unique(reg)}
        for r, el in el_of.items():
            if el not in ELEMENTS:
                raise ValueError(f"element {el!r} (region {r}) is not one of {sorted(ELEMENTS)}")
        self.element = el_of                       # region id -> element name
        self.n_nodes = X.shape[0]
        self.n_elem = H.shape[0]
        self.ndof = 3 * self.n_nodes
        self.nodes = X
        # sort elements by region (stable) so every adapter owns a contiguous slice
        self._perm = np.argsort(reg, kind="stable")
        self._iperm = np.empty_like(self._perm)
        self._iperm[self._perm] = np.arange(self.n_elem)
        self.hexes = np.ascontiguousarray(H[self._perm])
        self.region = reg[self._perm]
        self._nenh = np.array([ELEMENTS[el_of[int(r)]] for r in self.region], dtype=np.int64)
        self.has_modes = bool(self._nenh.any())
        self.cell_index = None
        if cell_index is not None:
            ci = np.asarray(cell_index, dtype=np.int64).reshape(-1)
            if ci.shape[0] != self.n_elem:
                raise ValueError("cell_index must have one entry per element")
            self.cell_index = ci[self._perm]
            self.n_cells = int(ci.max()) + 1
        # quadrature and reference geometry
        self.qp, self.qw = _hex8.GAUSS_POINTS.copy(), _hex8.GAUSS_WEIGHTS.copy()
        self.nq = self.qp.shape[0]
        m, nq = self.n_elem, self.nq
        self._dNdX = np.zeros((m, nq, 8, 3))
        self._wdet = np.zeros((m, nq))
        self._G = np.zeros((m, nq, 3, 3))
        nneg = _hex8.precompute_geometry(X, self.hexes, self.qp, self.qw, self._nenh,
                                         self._dNdX, self._wdet, self._G)
        if nneg:
            raise ValueError(f"{nneg} Gauss points with non-positive Jacobian "
                             "(inverted or badly ordered hexes)")
        # sparse pattern and scatter map
        (self._indptr, self._indices, self._nodeptr, self._blockpos,
         self._diagpos) = _hex8.build_pattern(self.hexes, self.n_nodes)
        self.nnz = self._indices.shape[0]
        self._data = np.zeros(self.nnz)
        self.linear_solver_name = linear_solver
        kw = {"coords": X} if linear_solver == "pyamg" else {}
        self._ls = make_linear_solver(linear_solver, self._indptr, self._indices, **kw)
        # state: committed and trial
        self.U = np.zeros((self.n_nodes, 3))
        self.alpha = np.zeros((m, 3, 3))
        self._Ut = np.zeros((self.n_nodes, 3))
        self._alphat = np.zeros((m, 3, 3))
        self._F = np.zeros((m, nq, 3, 3))
        self._S = np.zeros((m, nq, 6))
        self._D = np.zeros((m, nq, 6, 6))
        self._fint = np.zeros(self.ndof)
        self._fcond = np.zeros(self.ndof)
        self._fabs = np.zeros(self.ndof)
        mm = m if self.has_modes else 1
        self._Hc = np.zeros((mm, 9, 24))
        self._hc = np.zeros((mm, 9))
        self._ra = np.zeros((m, 9))
        self._dalpha = np.zeros((m, 9))
        self._diag_fixed = 1.0
        self._kdiag_norm = 0.0
        self.h_char = float((self._wdet.sum() / m) ** (1.0 / 3.0))
        self.fext = np.zeros(self.ndof)
        self.reactions = np.zeros(self.ndof)
        self.time = 0.0
        # regions -> adapters
        self.materials = {}
        self._regions = []
        Sq = self._S.reshape(-1, 6)
        Dq = self._D.reshape(-1, 6, 6)
        for r in np.unique(self.region):
            r = int(r)
            e = np.flatnonzero(self.region == r)
            sl = slice(int(e[0]) * nq, (int(e[-1]) + 1) * nq)
            ad = materials[r]
            if any(ad is a2 for _, _, a2 in self._regions):
                raise ValueError("each region needs its own adapter instance")
            ad.bind(sl.stop - sl.start, Sq[sl], Dq[sl])
            self.materials[r] = ad
            self._regions.append((r, sl, ad))
        # pH and temperature per element (sorted order)
        if pH0 is None:
            pH = np.full(m, 7.0)
            for r, sl, ad in self._regions:
                law = getattr(ad, "law", None)
                if law is not None and hasattr(law, "ref_pH"):
                    pH[self.region == r] = law.ref_pH
            self.pH = pH
        else:
            self.pH = self._per_element("pH0", pH0, None)
        self.T = self._per_element("T0", T0, None)
        # Dirichlet sets: name -> [dofs, committed values]
        self.dirichlet = {}
        self._fixed = np.zeros(self.ndof, dtype=np.uint8)
        self.node_sets = {}
        self.stats = {"t_assembly_s": 0.0, "t_factor_s": 0.0, "t_solve_s": 0.0,
                      "n_assembly": 0, "n_factor": 0}

    # ------------------------------------------------------------------ set-up
    @classmethod
    def from_mesh(cls, mesh, materials, **kw):
        """Build from a ``solver.fem.mesh.HexMesh`` (or any object with nodes, hexes,
        region, optional cell_index); its node sets (bottom, top, gel_surface_*,
        gel_wall_interface) are copied into ``node_sets``."""
        kw.setdefault("cell_index", getattr(mesh, "cell_index", None))
        sol = cls(mesh.nodes, mesh.hexes, mesh.region, materials, **kw)
        for nm in ("bottom", "top", "gel_surface_bottom", "gel_surface_top",
                   "gel_wall_interface"):
            if getattr(mesh, nm, None) is not None:
                sol.node_sets[nm] = np.asarray(getattr(mesh, nm), dtype=np.int64)
        for nm, ids in (getattr(mesh, "node_sets", None) or {}).items():
            sol.node_sets[nm] = np.asarray(ids, dtype=np.int64)
        return sol

    @staticmethod
    def dofs(nodes, components=(0, 1, 2)) -> np.ndarray:
        """DOF ids of (nodes x components), node-major."""
        n = np.asarray(nodes, dtype=np.int64).reshape(-1)
        c = np.asarray(components, dtype=np.int64).reshape(-1)
        return (3 * n[:, None] + c[None, :]).reshape(-1)

    def add_dirichlet(self, name: str, nodes, components=(0, 1, 2)):
        """Constrain (nodes x components) at their current displacement.

        Move them with ``solve_step(prescribed={name: value})`` (value scalar or one
        per DOF of the set, in :meth:`dofs` order). Replaces a set of the same name;
        a DOF in several sets follows the set added last.
        """
        d = np.unique(self.dofs(nodes, components))
        if d.size == 0:
            raise ValueError(f"Dirichlet set {name!r} is empty")
        if d.min() < 0 or d.max() >= self.ndof:
            raise ValueError(f"Dirichlet set {name!r} references unknown nodes")
        d = self.dofs(nodes, components)
        _, first = np.unique(d, return_index=True)
        d = d[np.sort(first)]
        self.dirichlet[name] = [d, self.U.reshape(-1)[d].copy()]
        self._update_fixed()

    def remove_dirichlet(self, name: str):
        del self.dirichlet[name]
        self._update_fixed()

    def _update_fixed(self):
        self._fixed[:] = 0
        for d, _ in self.dirichlet.values():
            self._fixed[d] = 1

    def suppress_rigid_body(self, name: str = "rigid"):
        """3-2-1 constraint for a free body; leaves every homogeneous deformation free.

        Node A (min x+y+z) is fixed in x, y, z; node B, the farthest node from A on
        the coordinate line through A along the longest extent (axis p), in the two
        other components; node C, the farthest node from A in the coordinate plane
        through A spanned by p and a second axis q, in the third component r.
        Needs nodes on that line and plane (true for structured meshes).
        """
        X = self.nodes
        ext = X.max(0) - X.min(0)
        tol = 1e-9 * float(ext.max())
        a = int(np.argmin(X.sum(1)))
        d = X - X[a]
        order = [int(k) for k in np.argsort(-ext)]
        p, q, r = order
        on_line = np.flatnonzero((np.abs(d[:, q]) <= tol) & (np.abs(d[:, r]) <= tol))
        b = int(on_line[np.argmax(np.abs(d[on_line, p]))])
        in_plane = np.flatnonzero(np.abs(d[:, r]) <= tol)
        c = int(in_plane[np.argmax(np.abs(d[in_plane, q]))])
        if b == a or abs(d[c, q]) <= tol:
            raise ValueError("suppress_rigid_body: no nodes on the coordinate line/plane "
                             "through the corner node; add Dirichlet sets by hand")
        self.add_dirichlet(name + "_A", [a], (0, 1, 2))
        self.add_dirichlet(name + "_B", [b], (q, r))
        self.add_dirichlet(name + "_C", [c], (r,))
        return a, b, c

    # ---------------------------------------------------------- input mapping
    def _per_element(self, name, value, cell_value, lo=-math.inf, hi=math.inf):
        """Map a scalar / per-element (original order) / per-cell value to (m,) sorted."""
        if cell_value is not None:
            if self.cell_index is None:
                raise ValueError(f"{name}_cell given but the solver has no cell_index")
            v = np.asarray(cell_value, dtype=float).reshape(-1)
            if v.shape[0] != self.n_cells:
                raise ValueError(f"{name}_cell needs {self.n_cells} values, got {v.shape[0]}")
            out = v[self.cell_index]
        else:
            v = np.asarray(value, dtype=float)
            if v.ndim == 0:
                out = np.full(self.n_elem, float(v))
            else:
                v = v.reshape(-1)
                if v.shape[0] != self.n_elem:
                    raise ValueError(f"{name} needs a scalar or {self.n_elem} values "
                                     f"(one per element), got {v.shape[0]}")
                out = v[self._perm]
        if not np.all(np.isfinite(out)) or out.min() < lo or out.max() > hi:
            raise ValueError(f"{name} outside [{lo}, {hi}] or not finite")
        return np.ascontiguousarray(out)

    # ------------------------------------------------------------- evaluation
    def _evaluate(self, U, alpha, ctxs, duc, with_K=True):
        """F -> materials -> element loop/assembly at the state (U, alpha).

        Returns nbad (points outside a material domain or inverted) + singular modes.
        """
        t0 = time.perf_counter()
        nneg = _hex8.deformation_gradients(U, alpha, self.hexes, self._dNdX, self._G,
                                           self._nenh, self._F)
        Fq = self._F.reshape(-1, 3, 3)
        Sq = self._S.reshape(-1, 6)
        Dq = self._D.reshape(-1, 6, 6)
        nbad = int(nneg)
        for r, sl, ad in self._regions:
            S, D, nb = ad.evaluate(Fq[sl], ctxs[r])
            if S is not None and not np.shares_memory(S, Sq):
                Sq[sl] = S
                Dq[sl] = D
            nbad += int(nb)
        if not (np.all(np.isfinite(self._S)) and (not with_K or np.all(np.isfinite(self._D)))):
            nbad += 1
        nsing = _hex8.assemble(self.hexes, self._dNdX, self._wdet, self._G, self._nenh,
                               self._F, self._S, self._D, self._fixed, duc, self._blockpos,
                               self._nodeptr, self._indptr, self._diagpos, self._diag_fixed,
                               with_K, self._data, self._fint, self._fcond, self._fabs,
                               self._Hc, self._hc, self._ra)
        if with_K:
            free = self._fixed == 0
            dg = np.abs(self._data[self._diagpos[free]])
            if dg.size and np.isfinite(dg).all() and dg.mean() > 0:
                self._diag_fixed = float(dg.mean())
                self._kdiag_norm = float(np.linalg.norm(dg))
        self.stats["t_assembly_s"] += time.perf_counter() - t0
        self.stats["n_assembly"] += 1
        return nbad + int(nsing)

    def _contexts(self, pH_e, T_e, Told_e, dt, t):
        nq = self.nq
        pHq = np.repeat(pH_e, nq)
        Tq = np.repeat(T_e, nq)
        Toq = np.repeat(Told_e, nq)
        return {r: MaterialContext(pHq[sl], Tq[sl], Toq[sl], dt, t) for r, sl, _ in self._regions}

    # ------------------------------------------------------------------ steps
    def solve_step(self, *, pH=None, pH_cell=None, T=None, T_cell=None, dt: float = 0.0,
                   loads=None, prescribed=None, max_iter: int = 20, rtol: float = 1e-8,
                   atol_rel: float = 1e-11, floor_rel: float = 1e-13, max_cuts: int = 8,
                   line_search: str = "invalid", grow: bool = True,
                   verbose: bool = False) -> StepStatus:
        """Advance from the committed state to the targets; returns a :class:`StepStatus`.

        pH / T: scalar or one value per element (input order); pH_cell / T_cell: one
        value per cell (needs cell_index). None keeps the committed value. dt (s) is
        the duration of the step (history laws). loads: (n, 3) total nodal forces (N)
        at the end of the step, None keeps them. prescribed: {set name: value} total
        displacement (mm) of a Dirichlet set at the end of the step.

        line_search: "invalid" (default) takes the full Newton step unless the trial
        state is invalid (inverted element, gel J <= 1, non-finite), then backtracks
        s <- s/4; "energy" additionally backtracks on the energy derivative
        du . r(s) (secant, |g(s)| <= 0.8 |g(0)|); "none" fails on an invalid trial.
        (Measured: on large-rotation bending the energy search slows Newton down
        several-fold, so it is off by default; cut-back handles hard steps.)
        """
        t_start = time.perf_counter()
        st0 = dict(self.stats)
        ls0 = (self._ls.t_factor, self._ls.t_solve)
        if line_search not in ("invalid", "energy", "none"):
            raise ValueError(f"line_search={line_search!r}: use 'invalid', 'energy' or 'none'")
        if dt < 0 or not math.isfinite(dt):
            raise ValueError(f"dt={dt} must be finite and >= 0")
        pH_t = self.pH if (pH is None and pH_cell is None) else \
            self._per_element("pH", pH, pH_cell, 0.0, 14.0)
        T_t = self.T if (T is None and T_cell is None) else \
            self._per_element("T", T, T_cell, 1e-9, 1e4)
        if loads is None:
            f_t = self.fext.copy()
        else:
            L = np.asarray(loads, dtype=float)
            if L.shape != (self.n_nodes, 3) or not np.all(np.isfinite(L)):
                raise ValueError(f"loads must be finite (n_nodes, 3) = {(self.n_nodes, 3)}")
            f_t = L.reshape(-1).copy()
        bc_t = {}
        for nm, (d, v) in self.dirichlet.items():
            bc_t[nm] = v.copy()
        for nm, val in (prescribed or {}).items():
            if nm not in self.dirichlet:
                raise ValueError(f"unknown Dirichlet set {nm!r}")
            d = self.dirichlet[nm][0]
            arr = np.broadcast_to(np.asarray(val, dtype=float), d.shape).copy()
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"prescribed values of {nm!r} not finite")
            bc_t[nm] = arr
        # snapshot of the committed state at the start of the step
        snap = self._snapshot()
        pH_0, T_0, f_0, t_0 = self.pH.copy(), self.T.copy(), self.fext.copy(), self.time
        bc_0 = {nm: v.copy() for nm, (d, v) in self.dirichlet.items()}
        status = StepStatus(converged=False)
        a_done, h, easy = 0.0, 1.0, 0
        h_min = 2.0 ** (-max_cuts)
        try:
            while a_done < 1.0 - 1e-12:
                h = min(h, 1.0 - a_done)
                a1 = a_done + h
                if 1.0 - a1 < 1e-12:
                    a1 = 1.0
                pH_a = pH_0 + a1 * (pH_t - pH_0)
                T_a = T_0 + a1 * (T_t - T_0)
                T_prev = T_0 + a_done * (T_t - T_0)
                f_a = f_0 + a1 * (f_t - f_0)
                bc_a = {nm: bc_0[nm] + a1 * (bc_t[nm] - bc_0[nm]) for nm in bc_t}
                ctxs = self._contexts(pH_a, T_a, T_prev, (a1 - a_done) * dt,
                                      t_0 + a1 * dt)
                self._a1 = a1          # the attempt's end fraction (subclasses' own loads)
                ok, its, hist, reason = self._newton(ctxs, f_a, bc_a, max_iter, rtol, atol_rel,
                                                     floor_rel, line_search)
                status.iterations += its
                status.residual_history.append(hist)
                status.attempts.append(dict(a0=a_done, a1=a1, converged=ok, iterations=its,
                                            reason=reason))
                if verbose:
                    print(f"  step [{a_done:.4f} -> {a1:.4f}] {'ok' if ok else 'FAIL'} "
                          f"{its} it, {reason}, r: " + " ".join(f"{r:.2e}" for r in hist))
                if ok:
                    self._commit(pH_a, T_a, f_a, bc_a, t_0 + a1 * dt)
                    status.n_substeps += 1
                    a_done = a1
                    easy = easy + 1 if its <= max(4, max_iter // 3) else 0
                    if grow and easy >= 2:
                        h *= 2.0
                        easy = 0
                else:
                    self._restore_trial()
                    status.n_cuts += 1
                    h *= 0.5
                    easy = 0
                    if h < h_min * (1 - 1e-12):
                        self._restore(snap, pH_0, T_0, f_0, bc_0, t_0)
                        status.message = (f"failed at fraction {a_done:.4g} (increment "
                                          f"{2 * h:.3g} < 2^-{max_cuts} after {status.n_cuts} "
                                          f"cuts): {reason}; state restored to the step start")
                        break
            else:
                status.converged = True
                status.message = "converged"
        except BaseException:
            # an exception (material error, interrupt) must not leave a half-done step
            self._restore(snap, pH_0, T_0, f_0, bc_0, t_0)
            raise
        status.negative_pivots = None if self._ls.inertia is None else self._ls.inertia[1]
        status.wall_time_s = time.perf_counter() - t_start
        status.t_assembly_s = self.stats["t_assembly_s"] - st0["t_assembly_s"]
        status.t_factor_s = self._ls.t_factor - ls0[0]
        status.t_solve_s = self._ls.t_solve - ls0[1]
        return status

    def _newton(self, ctxs, f_a, bc_a, max_iter, rtol, atol_rel, floor_rel, line_search):
        """Newton iterations for one (sub)step from the committed state.

        Returns (converged, iterations, residual history, reason).
        """
        free = self._fixed == 0
        Ut, at = self._Ut, self._alphat
        Ut[:] = self.U
        at[:] = self.alpha
        ut = Ut.reshape(-1)
        duc = np.zeros(self.ndof)
        for nm, (d, _) in self.dirichlet.items():
            duc[d] = bc_a[nm] - ut[d]
        fext_norm = float(np.linalg.norm(f_a[free]))
        hist = []
        nb = self._evaluate(Ut, at, ctxs, duc)
        if nb:
            return False, 0, hist, f"{nb} invalid points at the start state"
        R_ref = fext_norm
        du = np.zeros(self.ndof)
        for it in range(max_iter + 1):
            r_u = (self._fint - f_a)[free]
            rn = math.sqrt(float(r_u @ r_u) + float(np.sum(self._ra * self._ra)))
            if not math.isfinite(rn):
                return False, it, hist, "non-finite residual"
            hist.append(rn)
            if it == 0:
                R_ref = max(R_ref, rn)
            reac = float(np.linalg.norm(self._fint[~free]))
            tol = self._tolerance(rtol, atol_rel, floor_rel, max(R_ref, reac),
                                  float(np.linalg.norm(self._fabs[free])))
            jump = bool(np.any(duc != 0.0))
            if not jump and rn <= tol:
                return True, it, hist, "converged"
            stop = self._stop_reason(it, hist, max_iter)
            if stop:
                return False, it, hist, stop
            rhs = -(self._fcond - f_a)
            rhs[~free] = 0.0
            try:
                self._ls.factor(self._data)
                du[:] = self._ls.solve(rhs)
            except LinearSolverError as exc:
                return False, it, hist, f"linear solver: {exc}"
            du[~free] = duc[~free]
            if self.has_modes:
                _hex8.mode_increment(du, self.hexes, self._Hc, self._hc, self._nenh,
                                     self._dalpha)
            da = self._dalpha
            # line search on g(s) = [du; da] . [r_u; r_a](s)
            U0 = Ut.copy()
            a0 = at.copy()
            if jump or line_search != "energy":
                g0 = None
            else:
                g0 = float(du[free] @ (self._fint - f_a)[free]) + float(np.sum(da * self._ra))
            s, s_lo, g_lo, accepted, last_nb = 1.0, 0.0, g0, False, 0
            for ls_it in range(8):
                Ut[:] = U0 + s * du.reshape(-1, 3)
                if self.has_modes:
                    at[:] = a0 + s * da.reshape(-1, 3, 3)
                duc_s = (1.0 - s) * duc
                last_nb = self._evaluate(Ut, at, ctxs, duc_s)
                if last_nb:
                    if line_search == "none":
                        break
                    s *= 0.25
                    continue
                if g0 is None or g0 >= 0.0:
                    accepted = True
                    break
                g = float(du[free] @ (self._fint - f_a)[free]) + float(np.sum(da * self._ra))
                if not math.isfinite(g):
                    s *= 0.25
                    continue
                if g <= 0.0 or abs(g) <= 0.8 * abs(g0) or ls_it >= 4:
                    accepted = True
                    break
                # g(s_lo) < 0 < g(s): secant (regula falsi) step, safeguarded
                s_new = s_lo + (s - s_lo) * (-g_lo) / (g - g_lo)
                s = min(max(s_new, s_lo + 0.1 * (s - s_lo)), s_lo + 0.9 * (s - s_lo))
            if not accepted:
                return False, it + 1, hist, f"line search: {last_nb} invalid points"
            duc = (1.0 - s) * duc
        return False, max_iter, hist, "no convergence"

    def _tolerance(self, rtol, atol_rel, floor_rel, R_scale, fabs_norm):
        """The convergence tolerance (module doc): relative to R_scale (max of the first
        residual, the loads and the reactions), to the element force scale, or the
        round-off floor."""
        return max(rtol * R_scale, atol_rel * fabs_norm,
                   floor_rel * self._kdiag_norm * self.h_char)

    @staticmethod
    def _stop_reason(it, hist, max_iter):
        """Why a not yet converged Newton iteration gives up (None: go on)."""
        rn = hist[-1]
        if it == max_iter:
            return f"no convergence in {max_iter} iterations"
        if it > 1 and rn > 1e6 * max(hist[:-1]):
            return "diverged"
        if it >= 6 and rn > hist[-2] > hist[-3] > hist[-4]:
            return "residual rising for 3 iterations"
        return None

    # ------------------------------------------------------- state handling
    def _snapshot(self):
        return (self.U.copy(), self.alpha.copy(),
                {r: ad.get_state() for r, _, ad in self._regions}, self.reactions.copy())

    def _restore(self, snap, pH, T, f, bc, t):
        U, al, mats, reac = snap
        self.U[:] = U
        self.alpha[:] = al
        for r, _, ad in self._regions:
            ad.set_state(mats[r])
        self.reactions[:] = reac
        self.pH, self.T, self.fext, self.time = pH.copy(), T.copy(), f.copy(), t
        for nm in self.dirichlet:
            self.dirichlet[nm][1] = bc[nm].copy()

    def _restore_trial(self):
        # trial buffers are scratch: the committed U, alpha and material states were
        # never touched by the failed attempt
        self._Ut[:] = self.U
        self._alphat[:] = self.alpha

    def _commit(self, pH, T, f, bc, t):
        self.U[:] = self._Ut
        self.alpha[:] = self._alphat
        for _, _, ad in self._regions:
            ad.commit()
        self.pH, self.T, self.fext, self.time = pH.copy(), T.copy(), f.copy(), t
        for nm in self.dirichlet:
            self.dirichlet[nm][1] = bc[nm].copy()
        self.reactions[:] = self._fint - self.fext
        self.reactions[self._fixed == 0] = 0.0

    # --------------------------------------------------------------- outputs
    @property
    def displacement(self) -> np.ndarray:
        """Committed nodal displacements (n, 3), mm."""
        return self.U.copy()

    def deformed_nodes(self) -> np.ndarray:
        return self.nodes + self.U

    def reaction(self, name: str) -> np.ndarray:
        """Sum of the reaction forces (N) of a Dirichlet set, per component (3,)."""
        d = self.dirichlet[name][0]
        out = np.zeros(3)
        np.add.at(out, d % 3, self.reactions[d])
        return out

    def _committed_fields(self):
        """Re-evaluate F, S at the committed state with dt = 0 (no change to any state;
        a history law evaluated at its committed strain with dt = 0 returns its
        committed stress)."""
        ctxs = self._contexts(self.pH, self.T, self.T, 0.0, self.time)
        _hex8.deformation_gradients(self.U, self.alpha, self.hexes, self._dNdX, self._G,
                                    self._nenh, self._F)
        Fq = self._F.reshape(-1, 3, 3)
        Sq = self._S.reshape(-1, 6)
        for r, sl, ad in self._regions:
            S, D, _ = ad.evaluate(Fq[sl], ctxs[r])
            if not np.shares_memory(S, Sq):
                Sq[sl] = S
        return self._F, self._S

    def element_fields(self):
        """Per element (input order): mean J, mean Cauchy stress (3,3) in MPa."""
        F, S = self._committed_fields()
        sig = np.empty((self.n_elem * self.nq, 3, 3))
        _hex8.cauchy_from_pk2(F.reshape(-1, 3, 3), S.reshape(-1, 6), sig)
        w = self._wdet / self._wdet.sum(1, keepdims=True)
        J = np.linalg.det(F)
        Je = (J * w).sum(1)
        sige = np.einsum("eq,eqij->eij", w, sig.reshape(self.n_elem, self.nq, 3, 3))
        return {"J": Je[self._iperm], "cauchy": sige[self._iperm]}

    def write_vtu(self, path, extra_cell_data=None):
        """Write the committed state to a VTU file (meshio): displacement, region, pH,
        T, J and Cauchy stress per element."""
        import meshio
        ef = self.element_fields()
        cd = {"region": [self.region[self._iperm]], "pH": [self.pH[self._iperm]],
              "T": [self.T[self._iperm]], "J": [ef["J"]],
              "cauchy": [ef["cauchy"].reshape(-1, 9)]}
        for k, v in (extra_cell_data or {}).items():
            cd[k] = [np.asarray(v)]
        mesh = meshio.Mesh(self.nodes, [("hexahedron", self.hexes[self._iperm])],
                           point_data={"u": self.U}, cell_data=cd)
        mesh.write(path)
