"""Where the time of one ROM control step goes (bench_rom's scenes, one copy, warm JIT).

Run:  python -m experiments.rom_step_breakdown [--section-law compliant|confined]
                                             [--repeats 2] [--out F.json]

(~50 s per repeat.)

``experiments/bench_rom`` times whole steps against issue 4's targets (curl20 < 100 us,
bend3x20 < 50 us). This splits a step of its random policy (dt 600 s, gel tau R^2 / D,
one Newton iteration: two residual evaluations, one tangent and solve) at the state
those steps reach (20 of them), each piece timed in a numba loop (no Python in it) in
thread CPU time, best of 5:

* ``call + work arrays``: the batch kernel called from Python for an inactive copy (the
  dispatch of its ~45 array arguments and the ~40 work arrays it allocates), median of
  single calls;
* ``stimulus set-up``: gel kinetics and pH-table weights per cell, SMP coefficients per
  zone, for a new bath (one sub-step);
* ``sections, first evaluation``: the section kernel after that stimulus change with
  the lateral state reset to the committed one (the step's first residual; compliant
  law: each core's lateral solve starts from its last step), the reset copy subtracted;
* ``sections, converged``: the same evaluated again at its own lateral solution (the
  step's last residual, one lateral iteration per core);
* ``sections without the lateral solve``: the converged evaluation with each core's
  solve replaced by its result (compliant law only; the cost of everything else);
* ``kinematics``, ``elements``, ``elements+tangent``, ``block solve``: from
  ``bench_rom.profile`` (single calls from Python, so each carries ~1 us of call);
* ``step (measured)``: the kernel's median over 60 steps, best of 3 runs of 60 (bench_rom's
  ``kernel``). This machine has slow phases of tens of seconds (2 x the time), so every
  piece is a best of several.

Single calls are timed with ``time.thread_time``, whose own reading (~1 us, a system
call; bench_rom's figures include it) is subtracted here.

The pieces' sum for a one-iteration step is printed beside the measured step; the
rest is the state copies between trial, sub-step and committed arrays and the line
search's bookkeeping.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
from numba import njit

from experiments.bench_rom import SCENES, _policy, profile
from morph_env.presets import SECTION_LAW
from solver.rom import RomModel, _cell_law, _rod3d, _section, _stimulus
from solver.rom._linalg import _copy2
from solver.rom._gel_fiber import GP_G, GP_JDPH, GP_JPH0, GP_LAM0

N_WARM = 20
N_LOOP = 2000


@njit
def _loop_sections(n, law, reset, q_c, q_t, args_cl, args_conf):
    """n section evaluations; ``reset``: the lateral trial state reset to the committed
    one before each (law 1) or the reset alone (law -1)."""
    for _ in range(n):
        if reset:
            _copy2(q_c, q_t)
        if law == 1:
            _cell_law.sections_cl(*args_cl)
        elif law == 0:
            _section.sections(*args_conf)


@njit
def _loop_setup(n, pH_c, pH_bath, cell_zone, cell_tau, dt, gp, lnJ, pH_end, lnJ0, lnJ1,
                n_pH, gi0, gw, gxH, T_c, T_set, sp, dxi, pE, ptau, decay, gE, Et):
    for _ in range(n):
        _stimulus.gel_step_targets(pH_c, pH_bath, cell_zone, cell_tau, dt, False,
                                   gp[GP_JPH0], gp[GP_JDPH], lnJ, pH_end, lnJ0, lnJ1)
        _stimulus.gel_substep_pH(1.0, pH_c, pH_end, lnJ0, lnJ1, gp[GP_JPH0], gp[GP_JDPH],
                                 lnJ, pH_end)
        _section.cell_gel_weights(pH_end, gp, n_pH, gi0, gw, gxH)
        for z in range(T_c.shape[0]):
            dxi[z] = _section.zone_dxi(T_c[z], T_set[z], 0.0, 0.0, dt, sp)
        _section.smp_zone_coeffs(dxi, pE, ptau, sp[0], decay, gE, Et)


def _best(f, n=N_LOOP):
    f(1)
    best = np.inf
    for _ in range(5):
        t0 = time.thread_time()
        f(n)
        best = min(best, (time.thread_time() - t0) / n)
    return best * 1e6


def _timer_cost():
    """Median cost of one ``time.thread_time`` reading (a system call, ~1 us), s."""
    ts = []
    for _ in range(2000):
        t0 = time.thread_time()
        ts.append(time.thread_time() - t0)
    return float(np.median(ts))


def _strains(m):
    """Section strains (n_el, 6) of copy 0's current configuration."""
    s = m.sec
    st = np.zeros((s.n_el, 6))
    if m.kernel == "planar":
        Q = m._Q[0, 0]
        du, dz = np.diff(Q[:, 0]), np.diff(Q[:, 1])
        th = 0.5 * (Q[:-1, 2] + Q[1:, 2])
        st[:, 0] = (du * np.cos(th) - dz * np.sin(th)) / s.Le
        st[:, 2] = (du * np.sin(th) + dz * np.cos(th)) / s.Le - 1.0
        st[:, 4] = np.diff(Q[:, 2]) / s.Le
    else:
        Psi, Lm = np.zeros((s.n_el, 3)), np.zeros((s.n_el, 3, 3))
        _rod3d.kinematics(m._X[0, 0], m._q[0, 0], 0, s.n_el, s.Le, Psi, Lm, st)
    return st


def breakdown(scene, law, dt=600.0, seed=0):
    m = RomModel(scene, batch_size=1, elements_per_unit=1, section_law=law)
    rng = np.random.default_rng(seed)
    pH, T = _policy(rng, N_WARM + 200, 1, scene.n_zones)
    for k in range(N_WARM):
        m.step(pH[k], T[k], dt)
    out = {}
    # the next step's stimulus, as batch_step sets it up
    s, nc, nz, nb = m.sec, m.n_cells, m.n_zones, m.nb
    pH_end, lnJ0, lnJ1 = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    gi0, gw, gxH = np.zeros(nc, np.int64), np.zeros((nc, 4)), np.zeros(nc)
    dxi, decay, gE, Et = np.zeros(nz), np.zeros((nz, nb)), np.zeros((nz, nb)), np.zeros(nz)
    pH_c, T_c = m._pH[0].copy(), m._T[0].copy()
    bath, T_set = pH[N_WARM, 0], T[N_WARM, 0]
    setup = (pH_c, bath, s.cell_zone, m.cell_tau, dt, m.gp, m.lnJ, pH_end, lnJ0, lnJ1,
             m.P.shape[0], gi0, gw, gxH, T_c, T_set, m.sp, dxi, m.pE, m.ptau, decay, gE, Et)
    out["stimulus set-up"] = _best(lambda n: _loop_setup(n, *setup))
    # sections at the current configuration under that stimulus
    st = _strains(m)
    x, y = (s.pt_u, m._y0) if m.kernel == "planar" else (s.pt_x, s.pt_y)
    e_c, h_c, g_c, hs_c = m._e[0], m._h[0], m._g[0], m._hs[0]
    e_t, h_t, g_t, hs_t = e_c.copy(), h_c.copy(), g_c.copy(), hs_c.copy()
    q_c, qh_c = m._cq[0], m._cqh[0]
    q_t, qh_t = q_c.copy(), qh_c.copy()
    res, C = np.zeros((s.n_el, 6)), np.zeros((s.n_el, 6, 6))
    Gfac = 0.5 / (1.0 + m.smp.nu)
    Ggel = m.gp[GP_G] / m.gp[GP_LAM0]
    sh = (s.sh_off, s.sh_cell, s.sh_As, s.sh_Ag, s.sh_Jw, s.sh_Jg, Gfac, Ggel,
          g_c, g_t, hs_c, hs_t, res, C)
    common = (0, s.n_el, st, s.pt_off, x, y, s.pt_ws, s.pt_wg, s.pt_cell, s.cell_zone,
              m.sp[0])
    args_cl = common + (m.smp.nu, decay, gE, Et, e_c, h_c, e_t, h_t, q_c, qh_c, q_t, qh_t,
                        m.pt_cc, m.gp, m.PI, m.PIv, gi0, gw, gxH, True) + sh
    args_conf = common + (decay, gE, Et, e_c, h_c, e_t, h_t, m.gp, m.P, m.Pu, gi0, gw, gxH,
                          True) + sh
    lawi = 1 if law == "compliant" else 0
    reset = _best(lambda n: _loop_sections(n, -1, True, q_c, q_t, args_cl, args_conf))
    out["sections, first evaluation"] = _best(
        lambda n: _loop_sections(n, lawi, True, q_c, q_t, args_cl, args_conf)) - reset
    out["sections, converged"] = _best(
        lambda n: _loop_sections(n, lawi, False, q_c, q_t, args_cl, args_conf))
    if law == "compliant":
        out["sections without the lateral solve"] = _without_lateral(args_cl)
    # the whole step, as bench_rom's kernel column (the model's arrays timed above are
    # views of its state: every piece is measured before these steps move it on)
    conv, it, ns = np.zeros(1, np.bool_), np.zeros(1, np.int64), np.zeros(1, np.int64)
    act, off = np.ones(1, np.bool_), np.zeros(1, np.bool_)
    dtv, F = np.full(1, dt), np.zeros((1, 3))
    tick = _timer_cost()
    meds = []
    for rep in range(3):
        ts = []
        for k in range(200):
            t0 = time.thread_time()
            m._run(pH[N_WARM], T[N_WARM], dtv, F, off, conv, it, ns)
            ts.append(time.thread_time() - t0)
        meds.append(np.median(ts))
    out["call + work arrays"] = (float(min(meds)) - tick) * 1e6
    meds = []
    for rep in range(3):
        ts = []
        for k in range(N_WARM + 60 * rep, N_WARM + 60 * (rep + 1)):
            t0 = time.thread_time()
            m._run(pH[k], T[k], dtv, F, act, conv, it, ns)
            ts.append(time.thread_time() - t0)
        meds.append(np.median(ts))
    out["step (measured)"] = (float(min(meds)) - tick) * 1e6
    prof = profile(scene, 1, section_law=law)
    for k in ("kinematics", "elements", "elements+tangent", "block solve"):
        if k in prof:
            out[k] = prof[k]
    out["n_cores"] = _n_cores(s)
    out["one-iteration step (sum of the pieces)"] = _step_sum(out)
    return out


def _step_sum(b):
    """A one-iteration step from its pieces: two residual evaluations (kinematics,
    sections, element forces), one tangent (with its own element forces) and solve."""
    return (b["call + work arrays"] + b["stimulus set-up"] + b["sections, first evaluation"]
            + b["sections, converged"] + 2 * (b.get("kinematics", 0.0) + b["elements"])
            + b["elements+tangent"] + b["block solve"])


def _n_cores(s):
    """Lateral solves per evaluation: one per core (cell) and element."""
    n = 0
    for g in range(s.n_el):
        p = np.arange(s.pt_off[g], s.pt_off[g + 1])
        n += len(np.unique(s.pt_cell[p[s.pt_wg[p] > 0]]))
    return n


def _without_lateral(args_cl):
    """The converged section evaluation with every lateral solve replaced by its result:
    ``gel_cell_point`` swapped for a look-up of the values it returned (a copy of
    ``sections_cl`` compiled against the stub)."""
    import inspect
    import textwrap
    src = textwrap.dedent(inspect.getsource(_cell_law.sections_cl.py_func))
    src = src.replace("gel_cell_point(", "_stub_point(").replace("@njit(cache=True)\n", "")
    ns = dict(vars(_cell_law))

    @njit
    def _stub_point(lam, s0, k11, c1, c2, c3, Et, C0, gp, i0, w0, w1, w2, w3, PI, PIv,
                    use_table, xH, nu, law, nhc):
        # the converged values a core keeps (its trial state): s, slope and stresses
        return (True, s0, 0.01 * lam, 0.1 * lam, 8.6, 0.05, 0.0, 0.05 * lam, 0.1, 0.2, 1.0,
                0.1, 0.1, 1.0 - 0.35 * (lam - 1.0))

    ns["_stub_point"] = _stub_point
    exec(compile(src, "<sections_cl without lateral solve>", "exec"), ns)
    stub = njit(ns["sections_cl"])

    @njit
    def loop(n, args):
        for _ in range(n):
            stub(*args)
    return _best(lambda n: loop(n, args_cl))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--section-law", default=SECTION_LAW, choices=("confined", "compliant"))
    ap.add_argument("--repeats", type=int, default=2,
                    help="whole breakdowns per scene; each piece's minimum is kept")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    result = {"section_law": a.section_law, "scenes": {}}
    for name, (make, target) in SCENES.items():
        runs = [breakdown(make(), a.section_law, seed=r) for r in range(a.repeats)]
        b = {k: min(r[k] for r in runs) for k in runs[0]}
        b["one-iteration step (sum of the pieces)"] = _step_sum(b)
        b["target_us"] = target
        result["scenes"][name] = b
        print(f"{name} ({a.section_law} law, 1 element per unit, {b['n_cores']} lateral "
              f"solves per evaluation; us):")
        for k, v in b.items():
            if k not in ("n_cores", "target_us"):
                print(f"  {k:42s} {v:7.1f}")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(result, f, indent=1)
    return result


if __name__ == "__main__":
    main()
