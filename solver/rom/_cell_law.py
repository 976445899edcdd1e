"""Compliant cell law of the fibre sections (numba): gel cores that expand laterally
against their wall, St Venant-Kirchhoff wall fibres.

Why. The ``confined`` law (``_section.sections``) holds every gel core at its reference
lateral stretch, so all of its swelling goes axial, and treats the wall as linear in the
engineering strain. The full model (``solver.fem``) shows the validation gel pushing a
rubbery (10 MPa) frame out by ~25 % laterally: a laterally held core overestimates the
axial strain of a column by ~75 % (18.2 % against 10.3 % for a 16 mm core, pH 8).

Model (per gel fibre point, per unit reference gel area A_h; lam = 1 + e the fibre
stretch, plane sections). The gel is homogeneous in its core: F' = diag(mu, mu, lam)
on the swollen reference, a = mu^2 its area ratio, J = lam0^3 a lam. The wall of the
cell is in generalized plane strain at axial stretch lam: its free Poisson contraction
tau (1/2 (tau^2 - 1) = -nu E_zz, E_zz = 1/2 (lam^2 - 1)) plus an in-plane field that
changes the hole area to A = A_h (tau + s)^2 (s: the hole's equivalent radial strain,
a = (tau + s)^2). For a St Venant-Kirchhoff / Prony wall with a constant Poisson ratio
(the FEM's law) the Green-Lagrange strain is E_uni(lam) + tau^2 E'(sigma), sigma = s / tau,
E' the in-plane field of the plane-strain problem at hole strain sigma; the cross terms
with the uniaxial state vanish exactly (S_uni has only a zz part, E' none; the in-plane
stress of E' contracts to zero with E_uni's (-nu, -nu, 1) pattern). So the uniaxial part
stays in the wall fibres (S = E(t) * E_zz, P = lam S, exactly the FEM's 1D law) and each
cell adds the wall energy tau^4 W_ps(sigma) = 1/2 k11 gamma^2 with the hoop measure
    gamma = tau^2 phi(sigma),  phi = sigma sqrt(1 + c1 sigma + c2 sigma^2 + c3 sigma^3)
from the nonlinear plane-strain solve of the row (``wall_modes.solve_row_nonlinear``;
phi extends linearly outside [S_LO, S_HI]). Viscoelastic wall: one Prony recursion on
gamma per gel point (the in-plane field's shape held fixed, as the wall fibres do),
    Q = E_inf k11 gamma + sum_b h_b,  h_b <- decay_b h_b + gE_b k11 (gamma - gamma_old).
Energy per A_h (incremental potential of the step):
    Pi(lam, s) = W'(a, lam) + W_Q(gamma)
with the gel's W'_a = lam sigma_r = G/lam0 - G/(lam0^3 a) - lam Pi(J) and
W'_lam = a sigma_z = G lam/lam0 - G/(lam0^3 lam) - a Pi(J) (Marcombe law, nominal).
The lateral unknown s solves Pi_s = 0 per fibre (safeguarded Newton from the committed
s); the fibre stress is Pi_lam and its tangent the condensed Pi_ll - Pi_ls^2 / Pi_ss,
so the rod's Newton stays consistent. Linear limit: the composite cylinder,
p = (2 E / kappa) (mu - 1 + nu e) and the wall's extra axial force 2 nu A_h p, with
kappa = 4 / k11 the plane-strain hole compliance of the real frame section.

Pi(J, pH) comes from a table in v = ln(J / lam0^3) (cubic Hermite) x pH (cubic
Lagrange, the pH weights of ``cell_gel_weights``), or the exact Donnan kernel off the
table / with ``use_table`` False.

Lever arms. Sections stay plane in the deformed configuration, not in the reference
one: the FEM's interior sections of a two-column block fit a plane in deformed
coordinates to 5e-4 mm rms against 2e-2 mm in reference coordinates, because the cores
push the frame out laterally by ~11 %. So a fibre's axial strain is
e = eps - Ky xi + Kx eta with its deformed lateral position xi = mu_x x, eta = mu_y y,
mu = tau(eps) + sum beta_p s_p / sum alpha_p: the wall's Poisson contraction plus the
section's area-weighted least-squares lateral slope from the hole strains s of its
gel points (weights alpha, beta from ``section.cell_constants`` and
``wall_modes.solve_row``, stored in pt_cc[p, 4:8] in the kernel's own (x, y) order;
measured on the FEM's 2 x 16 block: slope 1.129). With reference lever arms the rod's curvature is
mu times the true one (the fibre strains are the same for an affine map; measured:
2 x 8 block, mu = 1.12 turns 0.398 into 0.355 deg/layer at the same axial strain).
mu comes from the lateral state of the previous evaluation (q_new, the committed state
at a step's first iteration) and eps, and is left out of the tangent: at convergence the
lateral state no longer changes, so the converged state is consistent.

Cores. The gel points of one cell in one element (contiguous in the point order) share
one mean lateral state: s is solved once at their gel-weighted mean stretch lam_bar.
Each point's deviation dl = lam_p - lam_bar relaxes laterally by its own ds = (ds/dlam)
dl - (gamma_s / Pi_ss) C_d, linearised about the core's state, against the gel and the
wall's hoop stiffness (C_d the history of its hoop strain deviation dgamma = gamma_s ds
+ gamma_l dl, its own Prony recursion per point), so its stress is P(lam_bar) + P_cond
dl + C_d (gamma_l + ds/dlam gamma_s) and the section tangent P_cond on every point.
Measured against the exact 2D section (``gps_cell``, the relaxed eccentric interior,
``python -m experiments.exact_section``):
a gradient held at the core's lateral state (the tangent at fixed s, as until session
9) leaves the section 5 % too stiff in bending at nu 0.35 (0.2 % at nu 0.2), the
relaxed one is within 0.5 % at nu 0 / 0.2 / 0.35 (+1.0 / +0.2 / -0.2 % against the
section's 96-division mesh). The Prony history keeps it step-independent (a 2 x 4 block
held 6 h at pH 8, 360 K: 1.2947 / 1.2941 / 1.2941 deg in 6 / 60 / 600 steps; the
condensed tangent as a total stress instead: 1.2942 / 1.2948 / 1.3280).

Poisson force. Pi_lam - W'_lam is the wall's axial force from its in-plane field (nu
(S_xx + S_yy) of the plane-strain wall; W'_lam is the gel's own axial stress). It acts
where the in-plane stress sum is centred, not at the core: in the deformed eccentric
cell the sum shifts toward the thick wall (plane-strain SVK solve of the 16.5 mm core
0.25 mm off centre: -0.123 mm from the deformed hole centroid at hole strain 0.19; the
FEM's eccentric column, with its bending: -0.161 / -0.172 mm at 2.5 / 1.5 mm). Each core
therefore adds the moment W (Pi_lam - W'_lam) delta(sigma), delta = tau (d1 sigma + d2
sigma^2) the row solve's offset (``wall_modes._poisson_offsets``, pt_cc[p, 8:12]);
residual only, like the lever arms (Newton iterations unchanged, measured). Measured:
eccentric column interior 0.400 -> 0.451 deg/layer (FEM 0.469), long curling column
0.412 -> 0.466 (FEM 0.472 / 0.489 / 0.496 at 2.5 / 2 / 1.5 mm), 2 x 16 block 0.3476 ->
0.3412 (FEM 0.3395 at 1.5 mm, ~0.341 extrapolated); centred holes in symmetric rows are unchanged.
Neo-Hookean wall (its Poisson stress l ln j' / lam, ``_wall_law``). The empty hole's
uniform pressure (``wall_modes._poisson_offsets``) is not the gel-filled hole's load: in
the exact section (``gps_cell``) the ln j' centroid of the eccentric 16.5 mm core's wall
sits off the core's centroid toward the thick wall already at vanishing swelling, and
farther than the row solve's at pH 8. So its offset delta = tau (d0 + d1 sigma + d2
sigma^2) comes from the exact section's pH path (``core_shift.poisson_fit``, pt_cc[p,
32:34] and 8:12). And its bending stiffness (the condensed Pi_ll less the gel's own
dW'_lam/dlam: negative for this wall) acts in the wall, whose ln j' has rho ~2.4 times
the core's second moment about the core's centre, not at the gel points: the gradient
adds (rho - 1) times its part of each point's deviation stress across the core's points
(no axial force; rho - 1 a quadratic in sigma, pt_cc[p, 34:37]), with that deviation's
Prony history, so a hold does not depend on the step size, in the residual and the
bending tangent. Measured against the
exact section (``python -m experiments.exact_section``): the relaxed eccentric interior
at nu 0 / 0.2 / 0.35 +3.0 / -1.4 / -4.6 % before, +3.0 / +3.1 / +2.3 % after (the exact
rotation grows with nu, the ROM's fell); the centred column's EI at nu 0.35 +2.3 ->
+1.2 %; the 2 x 16 row +0.2 -> -0.9 % (its unequal cores' offsets, not checked
further). The ~+3 % left at every nu is law-independent (SVK at nu 0: +1.0 %, with EI
+1.5 %): the gel's own force acts a little toward the thick wall from the core's area
centroid, and one lateral stretch for all lever arms overstates the wall's second
moment against the core's. SVK keeps the row solve's offsets and rho = 1 (+1.0 / +0.2 /
-0.2 % at nu 0 / 0.2 / 0.35): its two Poisson errors (a scratch decomposition of the
exact section, issue 4's session-10 note: offset 0.19 against 0.23 mm, the Poisson
bending stiffness a third of the exact one) cancel those law-independent ones, so the
Poisson corrections alone make it worse; fixing all four together is the route for
both laws.

Core shift. The cores' axial forces do not act at the affine image of their reference
positions (``core_shift``, constants from the exact nonlinear section ``gps_cell``):
an eccentric core (or one in an unequal row) expands toward its thin wall (rollers
shift, a cubic in its hole strain s: 0.0036 mm for the 16.5 mm core 0.25 mm off centre
at s = 0.31), and in a bent section the curved fibres' axial stress pushes the
compressed core against its tensioned wall (curvature shift: the load F_g (Ky, -Kx)
on the core, F_g its own axial force, times its load compliance C, through the
wall's Prony law, so a glassy wall locks it: 0.0030 mm in the relaxed eccentric
interior, the exact section's 0.0031). The points' forces (their Poisson part with
them: its offset is taken from the core) act there, and the wall's mean stress the
other way by the cores' area: dM = sum_k (F_k - A_gk N_w / A_w) delta_k; the curvature
part's stiffness (a compressed core softens the section) in the tangent.

Measured, both changes of session 9 (core shifts, relaxed gradient) against the FEM's
cyclic layer on the same history (``experiments/cyclic_interior``, finest mesh): long
curling column -6.6 -> -1.6 % (0.75 mm, whose FEM still rises), eccentric column -5.6
-> -0.8 %, 2 x 16 block -1.1 -> -0.2 %, the other sections within +-1.6 %; with the
neo-Hookean SMP law 2 x 16 -1.5 -> -0.8 %, curling column -11.3 -> -6.6 % (its relaxed
eccentric interior 4.6 % below the exact neo-Hookean section; after session 10's
neo-Hookean Poisson force, above, -1.6 % and +0.6 %).

State per gel point p: q[p] = (gamma, s, lam, ds/dlam, stress, tangent, dgam, dkx, dky)
(lam and ds/dlam: a linear predictor for the next solve; the fibre's stress and
condensed tangent, read by ``end_zones``; dgam the gradient's hoop strain deviation; dk
the core's curvature shift) and qh[p, b] (b < nb: the core's hoop branches, nb + b: the
gradient's, 2 nb + b / 3 nb + b: the curvature shift's in x / y), committed / trial.

"""
import math

from numba import njit

from ..materials._donnan import osmotic_pressure
from ._gel_fiber import (GP_CHI, GP_F, GP_G, GP_IDV, GP_ILAM0, GP_ILAM03, GP_K, GP_KTV,
                         GP_LNLAM03, GP_NV, GP_V0, GP_DV, GP_XPLUS, hermite_rows)
from ._section import write_section
from ._wall_law import (LAW_NH, fibre_measure, free_tau, hoop_gamma_nh, hoop_phi,
                        wall_tau)

#: local Newton: tolerance on the lateral amplitude s (the last step is applied to the
#: results to first order, so their error is ~S_TOL^2), iteration cap, step cap
S_TOL = 1e-6
S_MAXIT = 40
S_STEP = 0.2
A_MIN_EXCESS = 1e-9      # J > 1 + this (the Donnan law is singular at J = 1)

@njit(cache=True, inline="always")
def _pi_at(v, i0, w0, w1, w2, w3, v0, dv, idv, PI, PIv, use_table, xH, gp):
    """Pi (MPa) and dPi/dv at v = ln(J / lam0^3): table or exact kernel."""
    t = (v - v0) * idv
    if use_table and t >= 0.0 and t < PI.shape[1] - 1:
        # ph_weights keeps i0 + 3 in range
        return hermite_rows(PI, PIv, i0, w0, w1, w2, w3, t, dv, idv)
    J = math.exp(gp[GP_LNLAM03] + v)
    p, dpJ = osmotic_pressure(J, xH, gp[GP_XPLUS] + xH, gp[GP_NV], gp[GP_CHI], gp[GP_F],
                              gp[GP_K])
    return gp[GP_KTV] * p, gp[GP_KTV] * dpJ * J


@njit(cache=True, inline="always")
def gel_cell_point(lam, s0, k11, c1, c2, c3, Et, C0, gp, i0, w0, w1, w2, w3, PI, PIv,
                   use_table, xH, nu, law, nhc):
    """Lateral solve of one gel fibre: returns (ok, s, gamma, Pi_lam, condensed tangent,
    ds/dlam, tangent at fixed s, W'_lam, dgamma/dlam at fixed s, dgamma/ds, Pi_ss,
    dW'_lam/dlam along the lateral solution, dW'_lam/ds). W'_lam is the gel's own
    axial stress; the rest of Pi_lam, Pi_lam - W'_lam, is the wall's Poisson force (its
    in-plane field's energy change with lam, and the gel pressure's work on the wall's
    Poisson contraction). Last: the wall's free contraction tau(lam) (``free_tau``'s value
    wherever the solve succeeds; 1 where it fails).

    ``Et`` is the wall's tangent modulus of the step and C0 the history part of the hoop
    stress: Q = Et k11 gamma + C0. ``s0`` the start value of s. Newton stops when the
    step ds is below S_TOL (1 + |s|); that last step is applied to s, gamma and Pi_lam to
    first order (Pi_lam + Pi_ls ds), which leaves errors O(ds^2).

    ``law`` LAW_NH (``_wall_law``): the neo-Hookean wall's tau(lam) and hoop measure,
    ``nhc`` its row constants (a_d, r_d cubic, r_v cubic) = pt_cc[p, 13:20].
    """
    G = gp[GP_G]
    il0 = gp[GP_ILAM0]
    il03 = gp[GP_ILAM03]
    v0 = gp[GP_V0]
    dv = gp[GP_DV]
    idv = gp[GP_IDV]
    vmin = -gp[GP_LNLAM03] + A_MIN_EXCESS       # J > 1
    okt, tau, taup, taupp = wall_tau(lam, nu, law)
    if not okt:
        return False, s0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0
    itau = 1.0 / tau
    nh = law == LAW_NH
    gl = 0.0
    gsl = 0.0
    gll = 0.0
    kE = Et * k11
    s = s0
    s_prev = s0
    ok = False
    a = 0.0
    P = 0.0
    Pv = 0.0
    Wa = 0.0
    Waa = 0.0
    Q = 0.0
    Pss = 0.0
    gam = 0.0
    f = 0.0
    f1 = 0.0
    f2 = 0.0
    sig = 0.0
    for it in range(S_MAXIT):
        ts = tau + s
        a = ts * ts
        bad = not (ts > 0.0)
        v = 0.0
        if not bad:
            v = math.log(a * lam)        # ln J / lam0^3 (one log per iterate)
            bad = not (v > vmin)
        if bad:
            if it == 0:
                return False, s0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0
            s = 0.5 * (s + s_prev)     # back toward the last valid iterate
            continue
        P, Pv = _pi_at(v, i0, w0, w1, w2, w3, v0, dv, idv, PI, PIv, use_table, xH, gp)
        ia = 1.0 / a
        Wa = G * il0 - G * il03 * ia - lam * P
        Waa = ia * (G * il03 * ia - lam * Pv)
        sig = s * itau
        if nh:
            gam, gs, gss, gl, gsl, gll = hoop_gamma_nh(s, tau, taup, taupp, nhc[0], nhc[1],
                                                      nhc[2], nhc[3], nhc[4], nhc[5],
                                                      nhc[6])
        else:
            f, f1, f2 = hoop_phi(sig, c1, c2, c3)
            gam = tau * tau * f
            gs = tau * f1
            gss = f2
        Q = kE * gam + C0
        As = 2.0 * ts
        R = Wa * As + Q * gs
        Pss = Waa * As * As + 2.0 * Wa + kE * gs * gs + Q * gss
        if not (Pss > 0.0):
            return False, s, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0
        ds = -R / Pss
        if ds > S_STEP:
            ds = S_STEP
        elif ds < -S_STEP:
            ds = -S_STEP
        if abs(ds) <= S_TOL * (1.0 + abs(s)):
            ok = True
            break
        s_prev = s
        s += ds
    if not ok:
        return False, s, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0
    ds_last = ds
    # resultant and condensed tangent at the converged s (values of the last evaluation)
    ts = tau + s
    At = 2.0 * ts
    As = 2.0 * ts
    if not nh:
        gs = tau * f1
        gl = taup * (2.0 * tau * f - s * f1)
        gsl = taup * (f1 - sig * f2)
        gll = taup * taup * (2.0 * f - 2.0 * sig * f1 + sig * sig * f2) + taupp * (
            2.0 * tau * f - s * f1)
    Wl = G * lam * il0 - G * il03 / lam - a * P
    Wal = -P - Pv
    Wll = G * il0 + G * il03 / (lam * lam) - a * Pv / lam
    Pl = Wa * At * taup + Wl + Q * gl
    Psl = Waa * As * At * taup + Wal * As + Wa * 2.0 * taup + kE * gs * gl + Q * gsl
    Pll = (Waa * At * At * taup * taup + 2.0 * Wal * At * taup +
           Wa * (2.0 * taup * taup + At * taupp) + Wll + kE * gl * gl + Q * gll)
    r_sl = Psl / Pss
    return (True, s + ds_last, gam + gs * ds_last, Pl + Psl * ds_last,
            Pll - Psl * r_sl, -r_sl, Pll, Wl + Wal * As * ds_last, gl, gs, Pss,
            Wll + Wal * At * (taup - r_sl), Wal * At, tau)


@njit(cache=True, inline="always")
def lateral_stretch(p0, p1, pt_wg, pt_cc, q, eps, nu):
    """(mu_x, mu_y) of the section of points p0 .. p1-1 at axial strain eps: tau(eps) +
    sum beta s / sum alpha over its gel points (module doc, "Lever arms"; s = q[p, 1]),
    in the kernel's own (x, y) order; 1 where there is no gel or it leaves (0.2, 5)."""
    mux = 1.0
    muy = 1.0
    awx = 0.0
    awy = 0.0
    sx = 0.0
    sy = 0.0
    for p in range(p0, p1):
        if pt_wg[p] != 0.0:
            sp = q[p, 1]
            awx += pt_cc[p, 4]
            sx += pt_cc[p, 5] * sp
            awy += pt_cc[p, 6]
            sy += pt_cc[p, 7] * sp
    if awx > 0.0 or awy > 0.0:
        tau0 = free_tau(1.0 + eps, nu, int(pt_cc[p0, 12]))
        mux = tau0 + sx / awx if awx > 0.0 else tau0
        muy = tau0 + sy / awy if awy > 0.0 else tau0
        if not (0.2 < mux < 5.0):
            mux = 1.0
        if not (0.2 < muy < 5.0):
            muy = 1.0
    return mux, muy


@njit(cache=True, inline="always")
def _cubic_ext(s, a1, a2, a3, lo, hi):
    """a1 s + a2 s^2 + a3 s^3 on [lo, hi], extended linearly beyond."""
    c = min(max(s, lo), hi)
    return c * (a1 + c * (a2 + c * a3)) + (a1 + c * (2.0 * a2 + 3.0 * c * a3)) * (s - c)


@njit(cache=True)
def sections_cl(g0, n_el, st, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, cell_zone,
                E_inf, nu, decay, gE, Et, e_old, h_old, e_new, h_new,
                q_old, qh_old, q_new, qh_new, pt_cc,
                gp, PI, PIv, gi0, gw, gxH, use_table,
                sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, Gfac, Ggel, g_old, g_new,
                hs_old, hs_new, res, C):
    """``_section.sections`` with the compliant cell law (module doc): same outputs, plus
    the trial lateral state (q_new, qh_new) of the gel points. Returns the bad count."""
    nb = decay.shape[1]
    nbad = 0
    for g in range(g0, g0 + n_el):
        eps = st[g, 2]
        Kx = st[g, 3]
        Ky = st[g, 4]
        N = 0.0
        Mx = 0.0
        My = 0.0
        k00 = 0.0
        k0x = 0.0
        k0y = 0.0
        kxx = 0.0
        kxy = 0.0
        kyy = 0.0
        # deformed lever arms (module doc, "Lever arms"): the section's mean lateral
        # stretch from the last evaluated lateral state of its gel points
        mux, muy = lateral_stretch(pt_off[g], pt_off[g + 1], pt_wg, pt_cc, q_new, eps, nu)
        law = int(pt_cc[pt_off[g], 12]) if pt_off[g + 1] > pt_off[g] else 0
        grp_end = -1            # one past the current core's gel points
        grp_W = 0.0
        grp_sg = 0.0
        grp_Pcond = 0.0
        grp_cP = 0.0
        grp_rho1 = 0.0
        grp_WalAt = 0.0
        grp_xb = 0.0
        grp_yb = 0.0
        lam_bar = 1.0
        grp_gl = 0.0
        grp_k11 = 0.0
        gdx = 0.0
        gdy = 0.0
        dkx = 0.0
        dky = 0.0
        sh_Fx = 0.0
        sh_Fy = 0.0
        sh_Wx = 0.0
        sh_Wy = 0.0
        sh_Nw = 0.0
        sh_Aw = 0.0
        sh_T1x = 0.0
        sh_T2x = 0.0
        sh_T1y = 0.0
        sh_T2y = 0.0
        for p in range(pt_off[g], pt_off[g + 1]):
            x = mux * pt_x[p]
            y = muy * pt_y[p]
            e = eps - Ky * x + Kx * y
            if not (abs(e) < 0.9):
                nbad += 1
            c = pt_cell[p]
            z = cell_zone[c]
            s = 0.0
            k = 0.0
            lam = 1.0 + e
            ws = pt_ws[p]
            if ws != 0.0:
                # uniaxial wall fibre: S = E(t) * f(lam), P = lam S (the FEM's law in
                # uniaxial stress, ``_wall_law``; SVK: f = E_zz)
                eo = e_old[p]
                if law == LAW_NH:
                    Egl, fl = fibre_measure(lam, nu, law)
                    dE = Egl - fibre_measure(1.0 + eo, nu, law)[0]
                else:
                    Egl = e + 0.5 * e * e
                    fl = lam
                    dE = Egl - (eo + 0.5 * eo * eo)
                Sm = E_inf * Egl
                for b in range(nb):
                    hb = decay[z, b] * h_old[p, b] + gE[z, b] * dE
                    h_new[p, b] = hb
                    Sm += hb
                e_new[p] = e
                s = ws * lam * Sm
                k = ws * (lam * fl * Et[z] + Sm)
            wg = pt_wg[p]
            if wg != 0.0:
                if p >= grp_end:
                    # a new core: its gel points (contiguous, same cell) share one
                    # lateral state, solved at their mean stretch (module doc, "Cores")
                    grp_end = p
                    grp_W = 0.0
                    lsum = 0.0
                    grp_xb = 0.0
                    grp_yb = 0.0
                    while (grp_end < pt_off[g + 1] and pt_wg[grp_end] != 0.0
                           and pt_cell[grp_end] == c):
                        xq = mux * pt_x[grp_end]
                        yq = muy * pt_y[grp_end]
                        lsum += pt_wg[grp_end] * (1.0 + eps - Ky * xq + Kx * yq)
                        grp_xb += pt_wg[grp_end] * xq
                        grp_yb += pt_wg[grp_end] * yq
                        grp_W += pt_wg[grp_end]
                        grp_end += 1
                    lam_bar = lsum / grp_W
                    grp_xb /= grp_W
                    grp_yb /= grp_W
                    k11 = pt_cc[p, 0]
                    gEs = Et[z] - E_inf
                    H = 0.0
                    for b in range(nb):
                        H += decay[z, b] * qh_old[p, b]
                    g_o = q_old[p, 0]
                    C0 = k11 * (H - gEs * g_o)
                    i0 = gi0[c]
                    # warm start: this copy's last trial s, extrapolated linearly in lam
                    # (the driver resets the trial state to the base state at the start
                    # of every copy's step); the base state's s if that is not usable
                    s0 = q_new[p, 1] + q_new[p, 3] * (lam_bar - q_new[p, 2])
                    if not (abs(s0) < 2.0):
                        s0 = q_old[p, 1]
                    (ok, sl, gam, grp_sg, grp_Pcond, slope, _, Wl, grp_gl, grp_gs,
                     grp_Pss, dWl, grp_WalAt, tb) = gel_cell_point(
                        lam_bar, s0, k11, pt_cc[p, 1], pt_cc[p, 2], pt_cc[p, 3], Et[z], C0,
                        gp, i0, gw[c, 0], gw[c, 1], gw[c, 2], gw[c, 3], PI, PIv, use_table,
                        gxH[c], nu, law, pt_cc[p, 13:20])
                    if not ok:
                        nbad += 1
                        tb = free_tau(lam_bar, nu, law)
                        sl = q_old[p, 1]
                        gam = g_o
                        grp_sg = 0.0
                        grp_Pcond = 0.0
                        slope = 0.0
                        Wl = 0.0
                        grp_gl = 0.0
                        grp_gs = 0.0
                        grp_Pss = 1.0
                        dWl = 0.0
                        grp_WalAt = 0.0
                    grp_k11 = k11
                    # the wall's Poisson force acts at its in-plane stress centroid, off
                    # the core's centre in an eccentric or unequal row (module doc,
                    # "Poisson force"); residual only, like the lever arms
                    sgm = sl / tb
                    if law == LAW_NH:
                        # offsets from the exact gel-filled section, finite at sigma 0
                        # (pt_cc[p, 32:34]); the Poisson part of the core's stiffness
                        # acts where the Poisson stress is: in bending, about the
                        # core's centre, at rho times the core's second moment
                        FpW = grp_W * (grp_sg - Wl) * tb
                        Mx += FpW * (pt_cc[p, 33] + sgm * (pt_cc[p, 10] + pt_cc[p, 11] * sgm))
                        My -= FpW * (pt_cc[p, 32] + sgm * (pt_cc[p, 8] + pt_cc[p, 9] * sgm))
                        grp_rho1 = pt_cc[p, 34] + sgm * (pt_cc[p, 35] + sgm * pt_cc[p, 36])
                        grp_cP = grp_rho1 * (grp_Pcond - dWl)
                    else:
                        FpW = grp_W * (grp_sg - Wl) * tb * sgm
                        Mx += FpW * (pt_cc[p, 10] + pt_cc[p, 11] * sgm)
                        My -= FpW * (pt_cc[p, 8] + pt_cc[p, 9] * sgm)
                    # the core's shift in its hole (module doc, "Core shift"): rollers
                    # part from its hole strain, curvature part from the curved fibres'
                    # in-plane load on it, through the wall's Prony law
                    gdx = _cubic_ext(sl, pt_cc[p, 20], pt_cc[p, 21], pt_cc[p, 22],
                                     pt_cc[p, 26], pt_cc[p, 27])
                    gdy = _cubic_ext(sl, pt_cc[p, 23], pt_cc[p, 24], pt_cc[p, 25],
                                     pt_cc[p, 26], pt_cc[p, 27])
                    Fown = grp_W * Wl
                    fx = Fown * Ky
                    fy = -Fown * Kx
                    Etz = Et[z]
                    gEs = Etz - E_inf
                    Hx = 0.0
                    Hy = 0.0
                    for b in range(nb):
                        Hx += decay[z, b] * qh_old[p, 2 * nb + b]
                        Hy += decay[z, b] * qh_old[p, 3 * nb + b]
                    dkx = (pt_cc[p, 28] * fx + pt_cc[p, 29] * fy - Hx + gEs * q_old[p, 7]) / Etz
                    dky = (pt_cc[p, 30] * fx + pt_cc[p, 31] * fy - Hy + gEs * q_old[p, 8]) / Etz
                    gdx += dkx
                    gdy += dky
                    Ftot = grp_W * grp_sg
                    cxx = pt_cc[p, 28] * Fown / Etz
                    cyy = pt_cc[p, 31] * Fown / Etz
                    sh_T1x += Ftot * cxx
                    sh_T2x += grp_W * cxx
                    sh_T1y -= Ftot * cyy
                    sh_T2y -= grp_W * cyy
                    dg = gam - g_o
                    for q in range(p, grp_end):
                        q_new[q, 0] = gam
                        q_new[q, 1] = sl
                        q_new[q, 2] = lam_bar
                        q_new[q, 3] = slope
                        q_new[q, 4] = grp_sg
                        q_new[q, 5] = grp_Pcond
                        q_new[q, 7] = dkx
                        q_new[q, 8] = dky
                        for b in range(nb):
                            qh_new[q, b] = decay[z, b] * qh_old[q, b] + gE[z, b] * dg
                            qh_new[q, 2 * nb + b] = (decay[z, b] * qh_old[q, 2 * nb + b] +
                                                     gE[z, b] * (dkx - q_old[q, 7]))
                            qh_new[q, 3 * nb + b] = (decay[z, b] * qh_old[q, 3 * nb + b] +
                                                     gE[z, b] * (dky - q_old[q, 8]))
                # the stretch gradient across the core (module doc, "Cores"): each point
                # relaxes laterally by ds off the core's s, linearised about the core's
                # state, with the wall's hoop part of its deviation dgam = gs ds + gl dl
                # through its own Prony recursion, so it relaxes like the rest of the
                # wall whatever the step size
                dl = lam - lam_bar
                Cd = 0.0
                for b in range(nb):
                    Cd += decay[z, b] * qh_old[p, nb + b]
                Cd = grp_k11 * (Cd - (Et[z] - E_inf) * q_old[p, 6])
                dsp = slope * dl - grp_gs * Cd / grp_Pss
                dgam = grp_gs * dsp + grp_gl * dl
                for b in range(nb):
                    qh_new[p, nb + b] = (decay[z, b] * qh_old[p, nb + b] +
                                         gE[z, b] * (dgam - q_old[p, 6]))
                q_new[p, 6] = dgam
                s += wg * (grp_sg + grp_Pcond * dl + Cd * (grp_gl + slope * grp_gs))
                k += wg * grp_Pcond
                if grp_cP != 0.0:
                    # the Poisson stiffness beyond the core's own second moment (module
                    # doc, "Neo-Hookean wall"): no axial force, bending terms about the
                    # core; (rho - 1) times the deviation's wall part, its Prony history
                    # (Cd) included, so a hold relaxes it whatever the step size
                    s += wg * (grp_cP * dl + grp_rho1 * Cd * (
                        grp_gl + slope * grp_gs + grp_WalAt * grp_gs / grp_Pss))
                    xr = x - grp_xb
                    yr = y - grp_yb
                    kxx += wg * grp_cP * yr * yr
                    kyy += wg * grp_cP * xr * xr
                    kxy -= wg * grp_cP * xr * yr
                sh_Fx += s * gdx
                sh_Fy += s * gdy
                sh_Wx += wg * gdx
                sh_Wy += wg * gdy
            elif ws != 0.0:
                sh_Nw += s
                sh_Aw += ws
            N += s
            Mx += s * y
            My -= s * x
            k00 += k
            k0x += k * y
            k0y -= k * x
            kxx += k * y * y
            kxy -= k * x * y
            kyy += k * x * x
        if sh_Aw > 0.0:
            # the cores' forces at their shifted centroids, the wall's mean stress the
            # other way by the cores' area (the affine fit's residual has zero mean)
            pw = sh_Nw / sh_Aw
            Mx += sh_Fy - pw * sh_Wy
            My -= sh_Fx - pw * sh_Wx
            # the curvature part's tangent (a compressed core softens the section)
            kxx += sh_T1y - pw * sh_T2y
            kyy -= sh_T1x - pw * sh_T2x
        write_section(g, N, Mx, My, k00, k0x, k0y, kxx, kxy, kyy, st, E_inf, decay, gE, Et,
                      sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, cell_zone, Gfac, Ggel,
                      g_old, g_new, hs_old, hs_new, res, C)
    return nbad
