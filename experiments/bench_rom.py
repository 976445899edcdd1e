"""Warm time of one ROM control step (single copy and a batch of 256).

Scenes: a 20-unit curling block (``curling_block(20, 0.5)``: 3 columns with frustum
cores, non-planar -> 3D Cosserat kernel; target < 100 us per step) and the 3 x 20
bending block (``bending_block(3, 20, 0.5)``: planar kernel; target < 50 us).

A "control step" is what an env does per ``env.step``: new pH and temperature setpoints
per zone (a random policy: pH ~ U(2, 8), T flipping between 295 and 360 K now and
then), one implicit step of dt = 600 s, gel kinetics on. Two gel time constants:
the default R^2 / D (~36 h, the gel barely moves per step) and a fast gel
(tau = 600 s, every step a large swelling increment). Times are medians over the
measured steps after a warm-up, in thread CPU time (``time.thread_time``: on this
2-core shared machine wall time mostly measures the other processes), best median of
``--repeats`` runs. ``step()`` includes
the Python-side input checks; ``kernel`` is the numba batch call alone. The section law
is the envs' (``morph_env.presets.SECTION_LAW``, compliant) unless ``--section-law``
says otherwise.

Beside each scene's ROM figures: the full model's time for the same control step
(``fem_step``: ``solver.fem`` on a ``--fem-mesh`` mesh, the same policy's temperatures
and dt, and the gel's effective pH per cell taken from a ROM copy stepped alongside,
since the FEM's gel is in equilibrium with the pH it is given), wall time (its sparse
factorisation is multi-threaded), median of ``--fem-steps`` steps after 3 warm-up steps.

    python -m experiments.bench_rom [--steps 200] [--repeats 3] [--section-law confined]
                                    [--fem-mesh 3] [--fem-steps 4] [--profile] [--out F.json]
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
from numba import njit

from morph_env.presets import SECTION_LAW
from solver import scenes
from solver.rom import RomModel, _linalg

SCENES = {
    "curl20 (3D)": (lambda: scenes.curling_block(20, 0.5), 100.0),
    "bend3x20 (planar)": (lambda: scenes.bending_block(3, 20, 0.5), 50.0),
}


def _policy(rng, n_steps, B, nz):
    pH = rng.uniform(2.0, 8.0, (n_steps, B, nz))
    hot = (np.cumsum(rng.random((n_steps, B, nz)) < 0.1, axis=0) % 2) == 0
    T = np.where(hot, 360.0, 295.0)
    return pH, T


def bench(scene, epu, B, n_steps, tau, repeats, dt=600.0, section_law=SECTION_LAW):
    best_step, best_kernel, iters = np.inf, np.inf, []
    for rep in range(repeats):
        m = RomModel(scene, batch_size=B, elements_per_unit=epu, tau_gel_s=tau,
                     section_law=section_law)
        rng = np.random.default_rng(rep)
        pH, T = _policy(rng, n_steps + 10, B, scene.n_zones)
        for k in range(10):                           # warm-up (JIT load, state)
            m.step(pH[k], T[k], dt)
        ts, tk = [], []
        for k in range(10, n_steps + 10):
            t0 = time.thread_time()
            st = m.step(pH[k], T[k], dt)
            ts.append(time.thread_time() - t0)
            if not st.ok:
                raise RuntimeError(f"step {k} failed: {st}")
            iters.append(st.iterations.mean())
        # kernel alone (same stimuli, replayed on a fresh model)
        m2 = RomModel(scene, batch_size=B, elements_per_unit=epu, tau_gel_s=tau,
                      section_law=section_law)
        conv = np.zeros(B, np.bool_)
        it = np.zeros(B, np.int64)
        ns = np.zeros(B, np.int64)
        act = np.ones(B, np.bool_)
        dtv = np.full(B, dt)
        F = np.zeros((B, 3))
        for k in range(n_steps + 10):
            pk = np.ascontiguousarray(np.broadcast_to(pH[k], (B, scene.n_zones)))
            Tk = np.ascontiguousarray(np.broadcast_to(T[k], (B, scene.n_zones)))
            t0 = time.thread_time()
            m2._run(pk, Tk, dtv, F, act, conv, it, ns)
            if k >= 10:
                tk.append(time.thread_time() - t0)
        best_step = min(best_step, float(np.median(ts)))
        best_kernel = min(best_kernel, float(np.median(tk)))
    return best_step * 1e6, best_kernel * 1e6, float(np.mean(iters))


def fem_step(scene, mesh_mm, n_steps=4, n_warm=3, dt=600.0, seed=0):
    """The full model's wall time (s) for bench's control step on ``scene`` (module doc):
    dict with its median over ``n_steps`` steps after ``n_warm``, the Newton iterations
    per step, DOFs and elements."""
    from solver.fem.simulate import build_solver, scene_mesh
    m = RomModel(scene, elements_per_unit=1, section_law=SECTION_LAW)
    mesh = scene_mesh(scene, mesh_mm)
    zc = scene.zone_of_cell()
    sol = build_solver(scene, mesh, T0_K=m.T0_K)
    pH, T = _policy(np.random.default_rng(seed), n_warm + n_steps, 1, scene.n_zones)
    ts, its = [], []
    for k in range(n_warm + n_steps):
        if not m.step(pH[k], T[k], dt).ok:
            raise RuntimeError(f"ROM step {k} failed")
        t0 = time.perf_counter()
        st = sol.solve_step(pH_cell=m.gel_effective_pH()[0], T_cell=m.temperatures_K()[0][zc],
                            dt=dt)
        if not st.converged:
            raise RuntimeError(f"FEM step {k} failed: {st.message}")
        if k >= n_warm:
            ts.append(time.perf_counter() - t0)
            its.append(st.iterations)
    return dict(mesh_mm=mesh_mm, dofs=3 * sol.n_nodes, elements=int(mesh.n_elements),
                step_s=float(np.median(ts)), iterations=float(np.mean(its)))


@njit
def _solve3(Kd, Ku, Kl, res, dx, n, S, piv, Cp, dp):
    return _linalg.block_tridiag_solve(Kd, Ku, Kl, res, dx, n, 3, S, piv, Cp, dp)


@njit
def _solve6(Kd, Ku, Kl, res, dx, n, S, piv, Cp, dp):
    return _linalg.block_tridiag_solve(Kd, Ku, Kl, res, dx, n, 6, S, piv, Cp, dp)


def profile(scene, epu, tau=600.0, n=300, section_law=SECTION_LAW):
    """Time of the kernel pieces of one assembly at a representative state."""
    from solver.materials._smp_kernels import log10_shift
    from solver.rom import _cell_law, _planar, _rod3d, _section
    m = RomModel(scene, elements_per_unit=epu, tau_gel_s=tau, section_law=section_law)
    for pH in (3.0, 5.0, 7.0):
        m.step(pH, 360.0, 600.0)
    s, nb, nz, nc = m.sec, m.nb, m.n_zones, m.n_cells
    ng, n = s.n_el, m.n_nodes
    dxi = np.full(nz, 600.0 / 10 ** log10_shift(360.0, *m.sp[1:4]))
    decay, gE, Et = np.zeros((nz, nb)), np.zeros((nz, nb)), np.zeros(nz)
    _section.smp_zone_coeffs(dxi, m.pE, m.ptau, m.sp[0], decay, gE, Et)
    gi0, gw, gxH = np.zeros(nc, np.int64), np.zeros((nc, 4)), np.zeros(nc)
    _section.cell_gel_weights(np.full(nc, 5.37), m.gp, m.P.shape[0], gi0, gw, gxH)
    st, sres, C = np.zeros((ng, 6)), np.zeros((ng, 6)), np.zeros((ng, 6, 6))
    e0, h0 = m._e[0].copy(), m._h[0].copy()
    g0, hs0 = m._g[0].copy(), m._hs[0].copy()
    planar = m.kernel == "planar"
    nd = 3 if planar else 6
    x = s.pt_u if planar else s.pt_x
    y = np.zeros(s.n_pts) if planar else s.pt_y
    out = {}

    def t(f):
        f()
        best = np.inf
        for _ in range(5):
            t0 = time.thread_time()
            for _ in range(n):
                f()
            best = min(best, (time.thread_time() - t0) / n)
        return best * 1e6

    if planar:
        Q = m._Q[0, 0].copy()
        for e in range(ng):
            st[e, 2] = 0.01
    else:
        X, q = m._X[0, 0].copy(), m._q[0, 0].copy()
        Psi, Lm = np.zeros((ng, 3)), np.zeros((ng, 3, 3))
        out["kinematics"] = t(lambda: _rod3d.kinematics(X, q, 0, ng, s.Le, Psi, Lm, st))
    if section_law == "compliant":
        cq0, cqh0 = m._cq[0].copy(), m._cqh[0].copy()
        cqt, cqht = cq0.copy(), cqh0.copy()
        out["sections"] = t(lambda: _cell_law.sections_cl(
            0, ng, st, s.pt_off, x, y, s.pt_ws, s.pt_wg, s.pt_cell, s.cell_zone, m.sp[0],
            m.smp.nu, decay, gE, Et, e0, h0, e0.copy(), h0.copy(), cq0, cqh0, cqt, cqht,
            m.pt_cc, m.gp, m.PI, m.PIv, gi0, gw, gxH, True, s.sh_off, s.sh_cell, s.sh_As,
            s.sh_Ag, s.sh_Jw, s.sh_Jg, 0.37, 0.01, g0, g0.copy(), hs0, hs0.copy(), sres, C))
    else:
        out["sections"] = t(lambda: _section.sections(
            0, ng, st, s.pt_off, x, y, s.pt_ws, s.pt_wg, s.pt_cell, s.cell_zone, m.sp[0],
            decay, gE, Et, e0, h0, e0.copy(), h0.copy(), m.gp, m.P, m.Pu, gi0, gw, gxH, True,
            s.sh_off, s.sh_cell, s.sh_As, s.sh_Ag, s.sh_Jw, s.sh_Jg, 0.37, 0.01, g0,
            g0.copy(), hs0, hs0.copy(), sres, C))
    res, Kd = np.zeros((n, nd)), np.zeros((n, nd, nd))
    Ku, Kl = Kd.copy(), Kd.copy()
    if planar:
        out["elements+tangent"] = t(lambda: _planar.elements(Q, 0, ng, s.Le, st, sres, sres, C,
                                                             res, Kd, Ku, Kl, True))
        out["elements"] = t(lambda: _planar.elements(Q, 0, ng, s.Le, st, sres, sres, C, res, Kd,
                                                     Ku, Kl, False))
    else:
        wk = np.zeros((_rod3d.N_WK, 3, _rod3d.NC))
        out["elements+tangent"] = t(lambda: _rod3d.element_forces(
            X, 0, ng, s.Le, Psi, Lm, sres, sres, C, res, Kd, Ku, Kl, True, wk))
        out["elements"] = t(lambda: _rod3d.element_forces(
            X, 0, ng, s.Le, Psi, Lm, sres, sres, C, res, Kd, Ku, Kl, False, wk))
    for i in range(n):
        Kd[i] += np.eye(nd) * 1e4
    dx = np.zeros((n, nd))
    solve = _solve3 if nd == 3 else _solve6
    out["block solve"] = t(lambda: solve(Kd, Ku, Kl, res, dx, n, np.zeros((nd, nd)),
                                         np.zeros(nd, np.int64), np.zeros((n, nd, nd)),
                                         np.zeros((n, nd))))
    out["n_fibre_points"] = int(s.n_pts)
    out["n_gel_points"] = int((s.pt_wg > 0).sum())
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--section-law", default=SECTION_LAW, choices=("confined", "compliant"),
                    help=f"the ROM's section law (the envs' default: {SECTION_LAW})")
    ap.add_argument("--fem-mesh", type=float, default=3.0,
                    help="mesh size (mm) of the full model's step beside the ROM's; 0: skip")
    ap.add_argument("--fem-steps", type=int, default=4)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    rows, fem = [], {}
    print(f"{'scene':18s} {'epu':>3s} {'gel tau':>8s} {'B':>4s} {'step() us':>10s} "
          f"{'kernel us':>10s} {'us/env':>8s} {'iters':>5s} {'target us':>9s}")
    for name, (make, target) in SCENES.items():
        sc = make()
        for epu in (2, 1):
            for tau_name, tau in (("R^2/D", None), ("600 s", 600.0)):
                for B in sorted({1, a.batch}):
                    n = a.steps if B == 1 else max(5, a.steps // 20)
                    t_step, t_kern, it = bench(sc, epu, B, n, tau, a.repeats,
                                               section_law=a.section_law)
                    rows.append(dict(scene=name, elements_per_unit=epu, gel_tau=tau_name,
                                     batch=B, step_us=t_step, kernel_us=t_kern,
                                     us_per_env=t_kern / B, iterations=it, target_us=target))
                    print(f"{name:18s} {epu:3d} {tau_name:>8s} {B:4d} {t_step:10.1f} "
                          f"{t_kern:10.1f} {t_kern / B:8.1f} {it:5.2f} {target:9.0f}")
        if a.fem_mesh > 0:
            f = fem_step(sc, a.fem_mesh, n_steps=a.fem_steps)
            fem[name] = f
            rom = next(r["step_us"] for r in rows if r["scene"] == name and r["batch"] == 1
                       and r["elements_per_unit"] == 1 and r["gel_tau"] == "R^2/D")
            print(f"{name:18s} full model, {a.fem_mesh:g} mm mesh ({f['dofs']} DOFs): "
                  f"{f['step_s']:.2f} s per step ({f['iterations']:.1f} Newton iterations), "
                  f"{f['step_s'] * 1e6 / rom:.0f} x the ROM's step() at 1 element per unit")
    result = {"section_law": a.section_law, "rows": rows, "fem": fem}
    if a.profile:
        result["profile"] = {}
        for name, (make, _) in SCENES.items():
            for epu in (2, 1):
                p = profile(make(), epu, section_law=a.section_law)
                result["profile"][f"{name} epu={epu}"] = p
                print(f"profile {name} epu={epu} (one assembly, us): " +
                      ", ".join(f"{k} {v:.1f}" if isinstance(v, float) else f"{k} {v}"
                                for k, v in p.items()))
    if a.out:
        with open(a.out, "w") as f:
            json.dump(result, f, indent=2)
    return result


if __name__ == "__main__":
    main()
