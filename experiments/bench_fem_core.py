"""Benchmark of the FEM core: assembly and linear solves on elastic / gel boxes.

    python -m experiments.bench_fem_core            # ~50k and ~200k DOF, default solvers
    python -m experiments.bench_fem_core --all      # also SuperLU / spsolve at 200k (slow)

Prints one table: for each box, the set-up time (pattern), the time of one
assembly (F, material law, element loop + condensation + scatter) for the SVK and
the gel law, and for each linear solver the factor and solve times and the
relative residual of the solve. Box: unit-aspect hex8i cells, bottom face clamped,
top face loaded (tangent at a loaded, deformed state).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from solver.fem._box import box_mesh
from solver.fem.linsolve import LinearSolverError, make_linear_solver
from solver.fem.materials import GelAdapter, SVKAdapter
from solver.fem.solver import FEMSolver

SIZES = {"50k": (24, 24, 27), "200k": (40, 40, 40)}


def _box(n, mat, element="hex8i"):
    nx, ny, nz = n
    X, H = box_mesh(nx, ny, nz, nx * 1.0, ny * 1.0, nz * 1.0)
    sol = FEMSolver(X, H, np.zeros(len(H), int), {0: mat}, element=element,
                    linear_solver="splu")   # the solver's own LS is not used here
    sol.add_dirichlet("bottom", np.flatnonzero(X[:, 2] < 1e-9))
    return sol, X


def _assembly_time(sol, ctxs, reps=3):
    duc = np.zeros(sol.ndof)
    sol._evaluate(sol.U, sol.alpha, ctxs, duc)        # warm-up (JIT cache load)
    t = time.perf_counter()
    for _ in range(reps):
        sol._evaluate(sol.U, sol.alpha, ctxs, duc)
    return (time.perf_counter() - t) / reps


def run(sizes, solvers_small, solvers_large, element="hex8i"):
    rows = []
    for tag, n in sizes.items():
        t0 = time.perf_counter()
        sol, X = _box(n, SVKAdapter(1000.0, 0.3), element)
        t_setup = time.perf_counter() - t0
        rng = np.random.default_rng(0)
        sol.U[:] = 1e-3 * rng.standard_normal(sol.U.shape) * (X[:, 2:3] > 0)
        ctxs = sol._contexts(sol.pH, sol.T, sol.T, 0.0, 0.0)
        t_svk = _assembly_time(sol, ctxs)
        data = sol._data.copy()
        rhs = -(sol._fcond.copy())
        rhs[sol._fixed == 1] = 0.0
        A = None
        gel, _ = _box(n, GelAdapter(ref_pH=2.0), "auto")      # the gel's default: hex8
        gctx = gel._contexts(np.full(gel.n_elem, 5.0), gel.T, gel.T, 0.0, 0.0)
        t_gel = _assembly_time(gel, gctx)
        del gel
        res = {"tag": tag, "ndof": sol.ndof, "nelem": sol.n_elem, "nnz": sol.nnz,
               "setup": t_setup, "asm_svk": t_svk, "asm_gel": t_gel, "ls": {}}
        for name in (solvers_small if tag == "50k" else solvers_large):
            kw = {"coords": X} if name == "pyamg" else {}
            try:
                ls = make_linear_solver(name, sol._indptr, sol._indices, **kw)
                t = time.perf_counter()
                ls.factor(data)
                tf = time.perf_counter() - t
                t = time.perf_counter()
                x = ls.solve(rhs)
                ts = time.perf_counter() - t
                tf2 = np.nan
                if name.startswith("pardiso"):      # re-factorisation (pattern reused)
                    t = time.perf_counter()
                    ls.factor(data * 1.0001)
                    tf2 = time.perf_counter() - t
                if A is None:
                    A = ls.matrix(data)
                rr = float(np.linalg.norm(A @ x - rhs) / np.linalg.norm(rhs))
                res["ls"][name] = (tf, tf2, ts, rr)
                ls.release()
                del ls
            except (LinearSolverError, MemoryError, RuntimeError) as exc:
                res["ls"][name] = (np.nan, np.nan, np.nan, str(exc)[:40])
        rows.append(res)
        del sol
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--all", action="store_true", help="also run SciPy solvers at 200k")
    ap.add_argument("--element", default="hex8i", choices=["hex8", "hex8i"],
                    help="element of the SVK box (the gel box uses its default, hex8)")
    ap.add_argument("--only", default=None, choices=list(SIZES))
    a = ap.parse_args(argv)
    small = ["pardiso", "pardiso-spd", "pardiso-lu", "splu", "splu-mmd", "spsolve", "pyamg"]
    large = ["pardiso", "pardiso-spd", "pardiso-lu", "pyamg"]
    if a.all:
        large += ["splu", "splu-mmd"]
    sizes = SIZES if a.only is None else {a.only: SIZES[a.only]}
    rows = run(sizes, small, large, a.element)
    print(f"\nFEM core benchmark ({a.element}, 2x2x2 Gauss; seconds)")
    print(f"{'box':>5} {'DOFs':>8} {'elems':>7} {'nnz':>10} {'setup':>7} "
          f"{'asm SVK':>8} {'asm gel':>8}")
    for r in rows:
        print(f"{r['tag']:>5} {r['ndof']:>8d} {r['nelem']:>7d} {r['nnz']:>10d} "
              f"{r['setup']:>7.2f} {r['asm_svk']:>8.3f} {r['asm_gel']:>8.3f}")
    print("\nfactor = first factorisation (incl. ordering/analysis), refactor = numerical"
          "\nfactorisation only (what each later Newton iteration pays), total = factor + solve")
    print(f"{'box':>5} {'linear solver':>16} {'factor':>8} {'refactor':>9} {'solve':>8} "
          f"{'total':>8} {'rel.res':>9}")
    for r in rows:
        for name, (tf, tf2, ts, rr) in r["ls"].items():
            rrs = f"{rr:9.1e}" if isinstance(rr, float) else rr
            print(f"{r['tag']:>5} {name:>16} {tf:>8.2f} {tf2:>9.2f} {ts:>8.3f} "
                  f"{tf + ts:>8.2f} {rrs}")


if __name__ == "__main__":
    main()
