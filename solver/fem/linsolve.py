"""Sparse linear solvers for the FEM tangent: one interface, fixed pattern.

    ls = make_linear_solver("auto", indptr, indices)   # pattern once
    ls.factor(data)        # numerical factorisation for new values (same pattern)
    x = ls.solve(b)

The pattern is the full (structurally symmetric) CSR pattern from the assembly;
symmetric solvers take its upper triangle through a precomputed index, so nothing
is re-analysed or re-allocated between Newton iterations.

Measured on this machine (2 shared cores; experiments/bench_fem_core.py; elastic
hex8i box at a deformed state, bottom face clamped; seconds; "refactor" is the
numerical factorisation with the symbolic analysis reused, i.e. what every later
Newton iteration pays; timings vary ~30 % with the load of the shared machine):

    DOFs    solver                 factor  refactor  solve   rel. residual
    52.5k   pardiso sym-indef      1.4     1.1-1.3   0.09    4e-16
    52.5k   pardiso SPD (Cholesky) 1.2-2.0 0.7-1.1   0.08    4e-16
    52.5k   pardiso LU             2.1-2.5 1.6       0.2     4e-16
    52.5k   scipy splu COLAMD      36-39   (same)    0.16    2e-15
    52.5k   scipy splu MMD_AT+A    19-24   (same)    0.11    1e-15
    52.5k   scipy spsolve          -       -         36-42   2e-15
    52.5k   pyamg SA + CG 1e-10    0.9-3   (setup)   0.6-1.7 1e-10
    207k    pardiso sym-indef      18      14-18     0.65    4e-16
    207k    pardiso SPD            14-24   12-13     0.4-0.6 4e-16
    207k    pardiso LU             28-41   22-38     1.1-1.2 4e-16
    207k    pyamg SA + CG 1e-10    4-8     (setup)   2.6-6.5 1e-10
    (SciPy at 207k: not run by default, > 3 min per factorisation expected.)

On the uniform elastic box AMG-CG is competitive at 200k, but on the real problem
it is not: one unit (gel in a 100 MPa ring, 1 mm mesh, 20k DOFs, swollen at pH 8)
took pardiso 0.54 s (rel. residual 2e-12), pyamg 8.7 s (25 CG iterations), splu
5.7 s; CG also needs a positive definite tangent, which buckling, snapping walls
or a softening gel do not guarantee.

``"auto"`` = PARDISO, symmetric indefinite (mtype -2: the tangent is symmetric for
the hyperelastic gel and the incremental Maxwell SMP but may lose definiteness at
buckling; the inertia is reported), symbolic analysis once per pattern. Falls back
to SciPy SuperLU (MMD_AT_PLUS_A ordering, the faster SuperLU ordering above) when
pypardiso/MKL cannot be loaded.
"""
from __future__ import annotations

import ctypes
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class LinearSolverError(RuntimeError):
    pass


class _Base:
    name = "base"

    def __init__(self, indptr, indices):
        self.indptr = np.asarray(indptr, dtype=np.int64)
        self.indices = np.asarray(indices, dtype=np.int64)
        self.n = self.indptr.shape[0] - 1
        self.t_factor = 0.0
        self.t_solve = 0.0
        self.n_factor = 0
        self.inertia = None         # (n_pos, n_neg) when the solver knows it

    def matrix(self, data):
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))

    def factor(self, data):
        t = time.perf_counter()
        self._factor(np.asarray(data, dtype=float))
        self.t_factor += time.perf_counter() - t
        self.n_factor += 1

    def solve(self, b):
        t = time.perf_counter()
        x = self._solve(np.asarray(b, dtype=float))
        self.t_solve += time.perf_counter() - t
        if not np.all(np.isfinite(x)):
            raise LinearSolverError(f"{self.name}: non-finite solution")
        return x

    def release(self):
        pass


def _upper_index(indptr, indices):
    """Data indices (into the full CSR) of the upper-triangle entries, and their CSR."""
    n = indptr.shape[0] - 1
    rows = np.repeat(np.arange(n), np.diff(indptr))
    keep = np.flatnonzero(indices >= rows)
    cnt = np.bincount(rows[keep], minlength=n)
    uptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(cnt, out=uptr[1:])
    return keep, uptr, indices[keep]


class PardisoSolver(_Base):
    """Intel MKL PARDISO through the mkl_rt that pypardiso loads (ctypes).

    mtype -2 (real symmetric indefinite, upper triangle, Bunch-Kaufman pivoting),
    2 (SPD Cholesky) or 11 (general LU, full pattern). Phase 11 (ordering, METIS)
    once; phase 22 per ``factor``; phase 33 per ``solve``.
    """

    def __init__(self, indptr, indices, mtype: int = -2):
        super().__init__(indptr, indices)
        import pypardiso  # noqa: F401  (raises ImportError when missing)
        from pypardiso.pardiso_wrapper import PyPardisoSolver
        self._lib = PyPardisoSolver().libmkl
        self._fn = self._lib["pardiso"]      # own function object (pypardiso sets argtypes on its)
        i32 = ctypes.POINTER(ctypes.c_int32)
        self._fn.argtypes = [ctypes.POINTER(ctypes.c_int64), i32, i32, i32, i32, i32,
                             ctypes.c_void_p, i32, i32, i32, i32, i32, i32,
                             ctypes.c_void_p, ctypes.c_void_p, i32]
        self._fn.restype = None
        self.mtype = int(mtype)
        self.name = {-2: "pardiso-sym", 2: "pardiso-spd", 11: "pardiso-lu"}.get(mtype, "pardiso")
        if self.mtype in (-2, 2):
            self._take, uptr, uind = _upper_index(self.indptr, self.indices)
        else:
            self._take, uptr, uind = None, self.indptr, self.indices
        self._ia = (uptr + 1).astype(np.int32)
        self._ja = (uind + 1).astype(np.int32)
        self._a = np.zeros(self._ja.shape[0])
        self.pt = np.zeros(64, dtype=np.int64)
        self.iparm = np.zeros(64, dtype=np.int32)
        self.iparm[0] = 1      # user iparm
        self.iparm[1] = 2      # METIS nested dissection
        self.iparm[7] = 2      # up to 2 iterative refinement steps
        self.iparm[9] = 13 if self.mtype == 11 else 8  # pivot perturbation 1e-13 / 1e-8
        self.iparm[10] = 1 if self.mtype == 11 else 0  # scaling (LU only)
        self.iparm[12] = 1 if self.mtype == 11 else 0  # weighted matching (LU only)
        self.iparm[17] = -1    # report nnz(L)
        self.iparm[20] = 1     # Bunch-Kaufman pivoting for symmetric indefinite
        self.iparm[23] = 0
        self.iparm[34] = 0     # one-based
        self.perm = np.zeros(self.n, dtype=np.int32)
        self._analysed = False
        self._b = np.zeros(self.n)
        self._x = np.zeros(self.n)

    def _call(self, phase, a, b, x, nrhs=1):
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        self._fn(self.pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
                 ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
                 ctypes.byref(ctypes.c_int32(self.mtype)), ctypes.byref(ctypes.c_int32(phase)),
                 ctypes.byref(ctypes.c_int32(self.n)), a.ctypes.data_as(f64),
                 self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
                 self.perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(nrhs)),
                 self.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)),
                 b.ctypes.data_as(f64), x.ctypes.data_as(f64), ctypes.byref(err))
        if err.value != 0:
            raise LinearSolverError(f"PARDISO phase {phase} failed with error {err.value}")

    def _factor(self, data):
        if self._take is not None:
            np.take(data, self._take, out=self._a)
        else:
            self._a[:] = data
        if not self._analysed:
            self._call(11, self._a, self._b, self._x)
            self._analysed = True
        self._call(22, self._a, self._b, self._x)
        if self.mtype == -2:
            self.inertia = (int(self.iparm[21]), int(self.iparm[22]))
        self.n_perturbed = int(self.iparm[13])

    def _solve(self, b):
        bb = np.ascontiguousarray(b, dtype=float).copy()
        x = np.zeros_like(bb)
        self._call(33, self._a, bb, x)
        return x

    def release(self):
        if getattr(self, "_analysed", False):
            try:
                self._call(-1, self._a, self._b, self._x)
            except Exception:
                pass
            self._analysed = False

    def __del__(self):
        self.release()


class SuperLUSolver(_Base):
    """SciPy SuperLU (splu) with a column ordering (COLAMD or MMD_AT_PLUS_A)."""

    def __init__(self, indptr, indices, permc_spec: str = "COLAMD"):
        super().__init__(indptr, indices)
        self.permc_spec = permc_spec
        self.name = f"scipy-splu-{permc_spec.lower()}"
        self._lu = None

    def _factor(self, data):
        A = self.matrix(data).tocsc()
        try:
            self._lu = spla.splu(A, permc_spec=self.permc_spec)
        except RuntimeError as exc:
            raise LinearSolverError(f"SuperLU: {exc}") from None

    def _solve(self, b):
        return self._lu.solve(b)


class SpsolveSolver(_Base):
    """scipy.sparse.linalg.spsolve per solve (no factor reuse; for comparison only)."""

    name = "scipy-spsolve"

    def _factor(self, data):
        self._A = self.matrix(data).tocsc()

    def _solve(self, b):
        return spla.spsolve(self._A, b)


class AMGCGSolver(_Base):
    """pyamg smoothed aggregation (rigid-body near-null space) preconditioned CG.

    Only valid for SPD tangents; needs nodal coordinates for the rigid-body modes.
    """

    name = "pyamg-cg"

    def __init__(self, indptr, indices, coords=None, rtol: float = 1e-10, maxiter: int = 2000):
        super().__init__(indptr, indices)
        self.coords = coords
        self.rtol, self.maxiter = rtol, maxiter
        self.iterations = 0

    def _factor(self, data):
        import pyamg
        self._A = self.matrix(data)
        B = None
        if self.coords is not None:
            X = np.asarray(self.coords, dtype=float)
            n = X.shape[0]
            B = np.zeros((3 * n, 6))
            for c in range(3):
                B[c::3, c] = 1.0
            x, y, z = X[:, 0] - X[:, 0].mean(), X[:, 1] - X[:, 1].mean(), X[:, 2] - X[:, 2].mean()
            B[0::3, 3], B[1::3, 3] = -y, x
            B[1::3, 4], B[2::3, 4] = -z, y
            B[0::3, 5], B[2::3, 5] = z, -x
        self._ml = pyamg.smoothed_aggregation_solver(self._A, B=B, symmetry="symmetric",
                                                     max_coarse=500)

    def _solve(self, b):
        M = self._ml.aspreconditioner(cycle="V")
        it = [0]

        def cb(_x):
            it[0] += 1
        x, info = spla.cg(self._A, b, rtol=self.rtol, maxiter=self.maxiter, M=M, callback=cb)
        self.iterations = it[0]
        if info != 0:
            raise LinearSolverError(f"pyamg-cg did not converge (info={info})")
        return x


def pardiso_available() -> bool:
    try:
        from pypardiso.pardiso_wrapper import PyPardisoSolver
        PyPardisoSolver()
        return True
    except Exception:
        return False


def make_linear_solver(name: str, indptr, indices, **kw):
    """'auto' | 'pardiso' (sym. indefinite) | 'pardiso-spd' | 'pardiso-lu' |
    'splu' | 'splu-mmd' | 'spsolve' | 'pyamg'."""
    if name == "auto":
        if pardiso_available():
            return PardisoSolver(indptr, indices, mtype=-2)
        return SuperLUSolver(indptr, indices, "MMD_AT_PLUS_A")
    if name in ("pardiso", "pardiso-sym"):
        return PardisoSolver(indptr, indices, mtype=-2)
    if name == "pardiso-spd":
        return PardisoSolver(indptr, indices, mtype=2)
    if name == "pardiso-lu":
        return PardisoSolver(indptr, indices, mtype=11)
    if name == "splu":
        return SuperLUSolver(indptr, indices, "COLAMD")
    if name == "splu-mmd":
        return SuperLUSolver(indptr, indices, "MMD_AT_PLUS_A")
    if name == "spsolve":
        return SpsolveSolver(indptr, indices)
    if name == "pyamg":
        return AMGCGSolver(indptr, indices, **kw)
    raise ValueError(f"unknown linear solver {name!r}")
