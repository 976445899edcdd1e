"""Planar geometrically exact (Reissner) rod: element, Newton solver, step (numba).

Node DOFs (u, z, theta) in the rod's plane: u is the in-plane transverse axis (scene x
for plane 'xz', y for 'yz'), theta the section rotation, positive when the tangent
t = (sin theta, cos theta) turns from +z toward +u. Two-node elements, one midpoint
quadrature point, theta_m = (theta_a + theta_b) / 2 (exact in 2D: rotations commute):
    eps = r'.t - 1,  gam = r'.n,  kap = (theta_b - theta_a) / L,   n = (cos, -sin)
with r' = (x_b - x_a) / L. Constant-curvature arcs are represented with an O(h^2)
chord error, no shear locking (reduced integration). Tangent: material part
L B^T C B plus the geometric part L (N d2eps + Q d2gam), exact and symmetric.

Solver (``batch_step``, per copy of the leading batch axis): one implicit
quasi-static step. Newton (``newton``) with the line search of
``_linalg.line_search_next``; the first iteration of a (sub)step takes its geometric
stiffness from the base state's equilibrated resultants (a gel stress jump puts a
large unbalanced axial force into a slender rod, whose geometric stiffness would
spoil the predictor); the last, converged evaluation builds no tangent. On failure
the stimulus increment is halved (sub-steps, up to ``max_cut`` halvings) and re-grown
after success. Trial and committed arrays are separate, and a copy's committed arrays
are written only when its whole step has converged: the first sub-step reads them as its
base (the kernels never write a base), a later one reads private copies of the previous
sub-step's result, and the last sub-step's trial state is committed directly (one copy
of each state array per step instead of three, same results to the bit). Work arrays are
views of the model's preallocated buffers (``_workspace``); the hot loops make no calls with array
arguments per fibre (a non-inlined call costs ~10 ns per array in reference counting).
Node 0 is clamped (bottom face of layer 0); a dead tip force acts at the last node.

Measured (2 shared cores, warm, thread CPU time): one assembly of the 3 x 20 bending
block at 2 elements per unit ~15 us (sections 11, elements 1-3, solve 4); one control
step (1 Newton iteration) ~35-40 us, see ``experiments/bench_rom.py``.
"""
import math

from numba import njit

from ._linalg import (_copy1, _copy2, block_tridiag_solve, copy_material_state,
                      dot_nodes, line_search_next)
from ._workspace import (fit_buffers, material_size, material_views, newton_size,
                         newton_views, stimulus_size, stimulus_views, take1, take2)
from ._section import (SP_EINF, SP_NU, cell_gel_weights, sections, smp_zone_coeffs, zone_dxi,
                       zone_temperature)
from ._stimulus import gel_step_targets, gel_substep_pH
from ._gel_fiber import GP_G, GP_JDPH, GP_JPH0, GP_LAM0
from ._cell_law import sections_cl

# option pack layout (float64 array), shared with _rod3d
OP_TOL, OP_MAXIT, OP_MAXLS, OP_MAXCUT, OP_TAUT, OP_EQUIL, OP_TABLE, OP_FREF, OP_LREF = range(9)
OP_KPEN, OP_DPEN = 9, 10
OP_LAW = 11               # section law: 0 confined (``_section``), 1 compliant (``_cell_law``)
OP_SIZE = 12


@njit(cache=True)
def elements(Q, g0, n_el, Le, st, sres, sgeo, Csec, res, Kd, Ku, Kl, want_K):
    """Zero res (and K) and add the internal forces (and tangents) of all elements from
    the strains st and section resultants/tangents (sres, Csec) of elements g0..;
    the geometric stiffness uses the resultants ``sgeo`` (``sres`` for exact Newton)."""
    n = n_el + 1
    iL = 1.0 / Le
    for i in range(n):
        for a in range(3):
            res[i, a] = 0.0
            if want_K:
                for b in range(3):
                    Kd[i, a, b] = 0.0
                    Ku[i, a, b] = 0.0
                    Kl[i, a, b] = 0.0
    for e in range(n_el):
        g = g0 + e
        th = 0.5 * (Q[e, 2] + Q[e + 1, 2])
        s = math.sin(th)
        c = math.cos(th)
        gam = st[g, 0]
        eps = st[g, 2]
        N = sres[g, 2]
        V = sres[g, 0]
        M = sres[g, 4]
        # internal force: L (N B_eps + V B_gam + M B_kap)
        fu = N * s + V * c
        fz = N * c - V * s
        ft = 0.5 * Le * (N * gam - V * (1.0 + eps))
        res[e, 0] -= fu
        res[e, 1] -= fz
        res[e, 2] += ft - M
        res[e + 1, 0] += fu
        res[e + 1, 1] += fz
        res[e + 1, 2] += ft + M
        if want_K:
            Cee = Csec[g, 2, 2]
            Cek = Csec[g, 2, 4]
            Ckk = Csec[g, 4, 4]
            Cgg = Csec[g, 0, 0]
            # B rows, DOF order (ua, za, ta, ub, zb, tb); translations enter through
            # dx = x_b - x_a (sign -1 on node a), rotations through theta_m (1/2 each)
            # for eps and gam and through +-1/L for kap:
            #   B_eps = (-s/L, -c/L, gam/2, s/L, c/L, gam/2)
            #   B_gam = (-c/L, s/L, -(1+eps)/2, c/L, -s/L, -(1+eps)/2)
            #   B_kap = (0, 0, -1/L, 0, 0, 1/L)
            be_u = s * iL
            be_z = c * iL
            be_t = 0.5 * gam
            bg_u = c * iL
            bg_z = -s * iL
            bg_t = -0.5 * (1.0 + eps)
            bk_t = iL
            # geometric part: N d2eps + V d2gam per unit d(dx_u), d(dx_z), d(theta_m)
            Ng = sgeo[g, 2]
            Vg = sgeo[g, 0]
            gu = (Ng * c - Vg * s) * iL
            gz = (-Ng * s - Vg * c) * iL
            gt = -Ng * (1.0 + eps) - Vg * gam
            for A in range(2):
                sA = -1.0 if A == 0 else 1.0
                for Bn in range(2):
                    sB = -1.0 if Bn == 0 else 1.0
                    for a in range(3):
                        if a == 0:
                            ea, ga, ka = sA * be_u, sA * bg_u, 0.0
                        elif a == 1:
                            ea, ga, ka = sA * be_z, sA * bg_z, 0.0
                        else:
                            ea, ga, ka = be_t, bg_t, sA * bk_t
                        for b in range(3):
                            if b == 0:
                                eb, gb, kb = sB * be_u, sB * bg_u, 0.0
                            elif b == 1:
                                eb, gb, kb = sB * be_z, sB * bg_z, 0.0
                            else:
                                eb, gb, kb = be_t, bg_t, sB * bk_t
                            v = (ea * (Cee * eb + Cek * kb) + ga * Cgg * gb
                                 + ka * (Cek * eb + Ckk * kb))
                            if a == 2 and b == 2:
                                v += 0.25 * gt
                            elif a == 2:
                                v += 0.5 * sB * (gu if b == 0 else gz)
                            elif b == 2:
                                v += 0.5 * sA * (gu if a == 0 else gz)
                            v *= Le
                            if A == 0 and Bn == 0:
                                Kd[e, a, b] += v
                            elif A == 1 and Bn == 1:
                                Kd[e + 1, a, b] += v
                            elif A == 0:
                                Ku[e, a, b] += v
                            else:
                                Kl[e + 1, a, b] += v


@njit(cache=True)
def assemble(Q, r0, n_el, Le, Fu, Fz,
             pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell, cell_zone,
             E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
             cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
             gp, P, Pu, gi0, gw, gxH, use_table,
             sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
             st, sres, Csec, res, Kd, Ku, Kl, want_K, Fref, Lref):
    """Residual (internal - external) and block tangent of rod r0 at nodes Q (n, 3).

    Returns (n_bad, max scaled |res| over free DOFs, scaled 2-norm^2).
    """
    n = n_el + 1
    g0 = r0 * n_el
    iL = 1.0 / Le
    for e in range(n_el):
        g = g0 + e
        du = Q[e + 1, 0] - Q[e, 0]
        dz = Q[e + 1, 1] - Q[e, 1]
        th = 0.5 * (Q[e, 2] + Q[e + 1, 2])
        s = math.sin(th)
        c = math.cos(th)
        st[g, 0] = (du * c - dz * s) * iL           # gam
        st[g, 1] = 0.0
        st[g, 2] = (du * s + dz * c) * iL - 1.0     # eps
        st[g, 3] = 0.0
        st[g, 4] = (Q[e + 1, 2] - Q[e, 2]) * iL     # kap
        st[g, 5] = 0.0
    if law == 0:
        nbad = sections(g0, n_el, st, pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell, cell_zone,
                        E_inf, decay, gE, Et, e_b, h_b, e_t, h_t, gp, P, Pu, gi0, gw, gxH,
                        use_table, sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                        g_b, g_t, hs_b, hs_t, sres, Csec)
    else:
        nbad = sections_cl(g0, n_el, st, pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell,
                           cell_zone, E_inf, nu, decay, gE, Et, e_b, h_b, e_t, h_t, cq_b,
                           cqh_b, cq_t, cqh_t, pt_cc, gp, P, Pu, gi0, gw, gxH, use_table,
                           sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b,
                           g_t, hs_b, hs_t, sres, Csec)
    elements(Q, g0, n_el, Le, st, sres, sres, Csec, res, Kd, Ku, Kl, want_K)
    res[n - 1, 0] -= Fu
    res[n - 1, 1] -= Fz
    rmax = 0.0
    r2 = 0.0
    for i in range(1, n):
        for a in range(3):
            v = res[i, a] / (Fref if a < 2 else Fref * Lref)
            if not math.isfinite(v):
                return nbad + 1, math.inf, math.inf
            r2 += v * v
            if abs(v) > rmax:
                rmax = abs(v)
    return nbad, rmax, r2


@njit(cache=True)
def newton(Qb, Qit, Qtry, r0, n_el, Le, Fu, Fz,
           pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell, cell_zone,
           E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
           cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
           gp, P, Pu, gi0, gw, gxH, use_table,
           sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
           st, sres, sr_b, Csec, res, rs, Kd, Ku, Kl, dx, S, piv, Cp, dp, opts):
    """Newton from Qb; on success Qit holds the solution and the trial states match it.

    Line search: ``_linalg.line_search_next`` (residual-norm decrease or the
    projected-residual energy condition; secant/halving otherwise). Returns
    (converged, iters).
    """
    n = n_el + 1
    tol = opts[OP_TOL]
    max_it = int(opts[OP_MAXIT])
    max_ls = int(opts[OP_MAXLS])
    Fref = opts[OP_FREF]
    Lref = opts[OP_LREF]
    for i in range(n):
        for a in range(3):
            Qit[i, a] = Qb[i, a]
    nbad, rmax, r2 = assemble(Qit, r0, n_el, Le, Fu, Fz, pt_off, pt_u, pt_y0, pt_ws, pt_wg,
                              pt_cell, cell_zone, E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
                              cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
                              gp, P, Pu, gi0, gw, gxH, use_table, sh_off, sh_cell, sh_As,
                              sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_b, g_t, hs_b, hs_t,
                              st, sres, Csec, res, Kd, Ku, Kl, False, Fref, Lref)
    if nbad > 0:
        return False, 0
    g0 = r0 * n_el
    for it in range(max_it):
        if rmax <= tol:
            return True, it
        # Tangent only when needed (the last, converged evaluation never builds it).
        # First iteration: geometric stiffness from the base state's (equilibrated)
        # resultants sr_b, not from the unbalanced ones of the new stimulus: a jump of
        # the gel stress puts a large spurious axial force in a slender rod, whose
        # geometric stiffness (far beyond its buckling load) would spoil the step.
        elements(Qit, g0, n_el, Le, st, sres, sr_b if it == 0 else sres, Csec, rs, Kd, Ku,
                 Kl, True)
        for i in range(n):
            for a in range(3):
                res[i, a] = -res[i, a]
        if not block_tridiag_solve(Kd, Ku, Kl, res, dx, n, 3, S, piv, Cp, dp):
            return False, it + 1
        alpha = 1.0
        accepted = False
        r2_old = r2
        rmax_old = rmax
        gd0 = -dot_nodes(dx, res, n, 3)          # res holds -r(0) here
        for ls in range(max_ls):
            for i in range(n):
                for a in range(3):
                    Qtry[i, a] = Qit[i, a] + alpha * dx[i, a]
            nbad, rmax, r2 = assemble(Qtry, r0, n_el, Le, Fu, Fz, pt_off, pt_u, pt_y0, pt_ws,
                                      pt_wg, pt_cell, cell_zone, E_inf, decay, gE, Et, e_b,
                                      h_b, e_t, h_t, cq_b, cqh_b, cq_t, cqh_t, pt_cc, law,
                                      nu, gp, P, Pu, gi0, gw, gxH, use_table,
                                      sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                                      g_b, g_t, hs_b, hs_t, st, sres, Csec, res, Kd, Ku, Kl,
                                      False, Fref, Lref)
            g = dot_nodes(dx, res, n, 3) if nbad == 0 else 0.0
            accepted, alpha_next = line_search_next(alpha, gd0, g, r2, r2_old, rmax, rmax_old,
                                                    tol, nbad)
            if accepted:
                break
            alpha = alpha_next
        if not accepted:
            return False, it + 1
        for i in range(n):
            for a in range(3):
                Qit[i, a] = Qtry[i, a]
        if rmax_old < 1e3 * tol and rmax < 1e3 * tol and rmax >= 0.5 * rmax_old:
            return True, it + 1          # stagnated at round-off level
    return rmax <= tol, max_it


@njit(cache=True)
def work_sizes(n, n_pts, nb, n_g, n_sh, n_cq, n_cqh, n_cells, n_z):
    """(floats, ints) of ``batch_step``'s work buffers (n: nodes)."""
    nf = (9 * n + material_size(n_pts, nb, n_g, n_sh, n_cq, n_cqh)
          + stimulus_size(n_cells, n_z, nb) + newton_size(n, 3, n_g))
    return nf, n_cells + 3


@njit(cache=True)
def batch_step(Qc_all, e_c_all, h_c_all, g_c_all, hs_c_all, sr_c_all, cq_c_all, cqh_c_all,
               pH_c_all, T_c_all, F_c_all, t_c,
               pH_bath_all, T_set_all, dt, F_new_all, active,
               n_el, Le, iu,
               pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell, sh_off, sh_cell, sh_As, sh_Ag,
               sh_Jw, sh_Jg, pt_cc, cell_zone, cell_tau, gp, P, Pu, lnJ, sp, pE, ptau, opts,
               conv, iters, nsub, wbuf, ibuf):
    """One step for every active copy b of the leading batch axis (sub-steps with
    cut-back; a copy's committed arrays change only when its whole step converged).
    wbuf, ibuf: float and int work buffers (``_workspace``; zero where never written)."""
    B = Qc_all.shape[0]
    n = n_el + 1
    n_pts = e_c_all.shape[1]
    nb = h_c_all.shape[2]
    n_g = g_c_all.shape[1]
    n_sh = hs_c_all.shape[1]
    n_cq = cq_c_all.shape[2]
    n_cqh = cqh_c_all.shape[2]
    n_cells = pH_c_all.shape[1]
    n_z = T_c_all.shape[1]
    nf, ni = work_sizes(n, n_pts, nb, n_g, n_sh, n_cq, n_cqh, n_cells, n_z)
    wbuf, ibuf = fit_buffers(wbuf, ibuf, nf, ni)
    Qs, o = take2(wbuf, 0, n, 3)
    Qit, o = take2(wbuf, o, n, 3)
    Qtry, o = take2(wbuf, o, n, 3)
    (e_s, e_t, h_s, h_t, g_s, g_t, hs_s, hs_t, cq_s, cq_t, cqh_s, cqh_t,
     o) = material_views(wbuf, o, n_pts, nb, n_g, n_sh, n_cq, n_cqh)
    (pH_end, lnJ0, lnJ1, pH_sub, gw, gxH, T_end, dxi, decay, gE, Et,
     o) = stimulus_views(wbuf, o, n_cells, n_z, nb)
    # st's out-of-plane strains stay zero
    res, rs, Kd, Ku, Kl, dx, S, Cp, dp, st, sres, sr_s, Csec, o = newton_views(wbuf, o, n, 3,
                                                                              n_g)
    gi0, oi = take1(ibuf, 0, n_cells)
    piv, oi = take1(ibuf, oi, 3)
    equil = opts[OP_EQUIL] != 0.0
    use_table = opts[OP_TABLE] != 0.0
    tau_T = opts[OP_TAUT]
    max_cut = int(opts[OP_MAXCUT])
    E_inf = sp[SP_EINF]
    Gfac = 0.5 / (1.0 + sp[SP_NU])
    Ggel = gp[GP_G] / gp[GP_LAM0]
    n_pH = P.shape[0]
    law = int(opts[OP_LAW])
    nu = sp[SP_NU]
    for b in range(B):
        if not active[b]:
            continue
        Qc = Qc_all[b]
        e_c = e_c_all[b]
        h_c = h_c_all[b]
        g_c = g_c_all[b]
        hs_c = hs_c_all[b]
        sr_c = sr_c_all[b]
        cq_c = cq_c_all[b]
        cqh_c = cqh_c_all[b]
        pH_c = pH_c_all[b]
        T_c = T_c_all[b]
        F_c = F_c_all[b]
        pH_bath = pH_bath_all[b]
        T_set = T_set_all[b]
        dt_b = dt[b]
        F_new = F_new_all[b]
        failed = False
        gel_step_targets(pH_c, pH_bath, cell_zone, cell_tau, dt_b, equil, gp[GP_JPH0],
                         gp[GP_JDPH], lnJ, pH_end, lnJ0, lnJ1)
        for z in range(n_z):
            T_end[z] = zone_temperature(T_c[z], T_set[z], tau_T, dt_b)
        # base state of the sub-steps: the committed arrays themselves (the kernels only
        # read a base) until a sub-step short of the step's end converges, then the
        # private copies *_s; the committed arrays are written once, when the whole step
        # has converged (a copy of each state array per step instead of three)
        Qb = Qc[0]
        e_b = e_c
        h_b = h_c
        g_b = g_c
        hs_b = hs_c
        sr_b = sr_c
        cq_b = cq_c
        cqh_b = cqh_c
        if law != 0:                # the lateral state exists for the compliant law only
            _copy2(cq_c, cq_t)      # warm start of the lateral solves: this copy's state
        alpha = 0.0
        dalpha = 1.0
        cuts = 0
        it_total = 0
        nsub_b = 0
        while alpha < 1.0:
            a1 = alpha + dalpha
            if a1 > 1.0 - 1e-12:
                a1 = 1.0
            gel_substep_pH(a1, pH_c, pH_end, lnJ0, lnJ1, gp[GP_JPH0], gp[GP_JDPH], lnJ,
                           pH_sub)
            cell_gel_weights(pH_sub, gp, n_pH, gi0, gw, gxH)
            for z in range(n_z):
                dxi[z] = zone_dxi(T_c[z], T_set[z], tau_T, alpha * dt_b, a1 * dt_b, sp)
            smp_zone_coeffs(dxi, pE, ptau, E_inf, decay, gE, Et)
            Fu = F_c[iu] + a1 * (F_new[iu] - F_c[iu])
            Fz = F_c[2] + a1 * (F_new[2] - F_c[2])
            ok, it = newton(Qb, Qit, Qtry, 0, n_el, Le, Fu, Fz,
                            pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell, cell_zone,
                            E_inf, decay, gE, Et, e_b, h_b, e_t, h_t,
                            cq_b, cqh_b, cq_t, cqh_t, pt_cc, law, nu,
                            gp, P, Pu, gi0, gw, gxH, use_table,
                            sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel,
                            g_b, g_t, hs_b, hs_t, st, sres, sr_b, Csec, res, rs, Kd, Ku,
                            Kl, dx, S, piv, Cp, dp, opts)
            it_total += it
            if ok:
                alpha = a1
                nsub_b += 1
                dalpha = min(2.0 * dalpha, 1.0)
                if alpha < 1.0:
                    # the next sub-step's base: this one's trial state
                    _copy2(Qit, Qs)
                    copy_material_state(e_t, h_t, g_t, hs_t, sres, cq_t, cqh_t, e_s, h_s,
                                        g_s, hs_s, sr_s, cq_s, cqh_s, law)
                    Qb = Qs
                    e_b = e_s
                    h_b = h_s
                    g_b = g_s
                    hs_b = hs_s
                    sr_b = sr_s
                    cq_b = cq_s
                    cqh_b = cqh_s
            else:
                cuts += 1
                if cuts > max_cut:
                    failed = True
                    break
                dalpha *= 0.5
                if law != 0:
                    _copy2(cq_b, cq_t)
        conv[b] = not failed
        iters[b] = it_total
        nsub[b] = nsub_b
        if failed:
            continue
        # commit the last sub-step's trial state (it matches Qit, ``newton``)
        for i in range(n):
            for a in range(3):
                Qc[0, i, a] = Qit[i, a]
        copy_material_state(e_t, h_t, g_t, hs_t, sres, cq_t, cqh_t, e_c, h_c, g_c, hs_c,
                            sr_c, cq_c, cqh_c, law)
        _copy1(pH_end, pH_c)
        _copy1(T_end, T_c)
        _copy1(F_new, F_c)
        t_c[b] += dt_b
