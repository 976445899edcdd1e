"""Full 3D FEM on the scene builders: Table 1 runs, symmetry / sign of the shapes, mesh
convergence of a bending angle, glassy / rubbery stiffness ratio (paper Eq. 20).

Meshes are coarse (explicit O-grid division counts, see ``solver.fem.mesh``) so the
whole file runs in well under 90 s; ``pytest -s`` prints the convergence table and the
stiffness numbers. Larger meshes: ``experiments/fem_convergence.py``.

Materials. With the paper's presets (PAA gel, PLA walls) the SMP frame of a 2x2
bending block turns by ~1e-4 deg (perimeter tilt, converged, see
experiments/fem_convergence.py --scene paper), with a mesh-dependent sign at coarse
meshes (physics.md sec. 3: "with a stiff ring even the sign depends..."); simulate()'s
least-squares tip angle (-0.19 deg there) is the tilt of the gels' unequal free-top
bulges. So the paper set is only checked for running to completion. Shape signs are
checked with a gel-dominated set: the Fig. 3a validation gel (Nv = 0.1) in the soft
"liu" SMP (10 MPa rubbery), where the side holding more gel lengthens more and the
structure turns away from it (both tip measures agree on the sign there).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver.materials import GelParams, fig3a_validation, get_smp_preset, osmotic_pressure_MPa
from solver.materials.gel import free_swelling_J_of
from solver.scenes import (Protocol, Step, bending_block, curling_block, elongation_block, ring,
                           s_shape, table1, unit)
from solver.simulate import simulate

GEL = fig3a_validation(0.1)
SOFT = dict(gel=GEL, smp="liu")
#: coarsest O-grid with 3 element layers per unit (the stacked-frustum transition needs 3)
COARSE = dict(mesh_size_mm=4.0, n_circ=8, n_gel_radial=1, n_wall_radial=1, nz_per_layer=3)


def _signed_deg(t, axis):
    """In-plane tilt of a tip tangent t toward +x (axis 0) or +y (axis 1), degrees."""
    return math.degrees(math.atan2(t[axis], t[2]))


# ------------------------------------------------------------ every builder, Table 1
BUILDERS = {
    "unit": lambda **kw: unit(**kw),
    "bending_block": lambda **kw: bending_block(2, 2, 0.5, **kw),
    "curling_block_Lh1": lambda **kw: curling_block(Lv=2, Lh=1, **kw),
    "curling_block_Lh2": lambda **kw: curling_block(Lv=2, Lh=2, **kw),
    "ring": lambda **kw: ring(Lv=3, **kw),
    "s_shape": lambda **kw: s_shape(Lv=2, **kw),
    "elongation_block": lambda **kw: elongation_block(Lv=1, **kw),
}

_cache = {}


def _run(name, soft):
    key = (name, soft)
    if key not in _cache:
        sc = BUILDERS[name](**(SOFT if soft else {}))
        _cache[key] = (sc, simulate(sc, table1(), model="fem", **COARSE))
    return _cache[key]


def _check_common(sc, r):
    assert r.converged, r.message
    assert r.model == "fem"
    assert len(r.history["time_s"]) == len(table1().steps)
    assert r.centerline_mm.shape == (sc.Lv + 1, 3)
    for v in (r.bending_angle_deg, *r.tip_position_mm, *r.centerline_mm.ravel()):
        assert math.isfinite(v)
    t = r.extras["tip_tangent"]
    assert abs(np.linalg.norm(t) - 1.0) < 1e-12
    # the base section stays clamped at z = 0; every interface stays in order along z
    assert np.all(np.abs(r.centerline_mm[0, 2]) < 1e-12)
    assert np.all(np.diff(r.centerline_mm[:, 2]) > 0.5 * sc.h_mm)
    np.testing.assert_allclose(r.tip_position_mm, r.centerline_mm[-1])


@pytest.mark.parametrize("name", list(BUILDERS))
def test_builder_runs_table1_paper_presets(name):
    sc, r = _run(name, soft=False)
    _check_common(sc, r)
    # the paper gel swells from pH 2 to 8: every structure ends longer than it started
    assert r.centerline_mm[-1, 2] > sc.length_mm * 1.005


@pytest.mark.parametrize("name", list(BUILDERS))
def test_builder_shape_gel_dominated(name):
    sc, r = _run(name, soft=True)
    _check_common(sc, r)
    cl, t, tp = r.centerline_mm, r.extras["tip_tangent"], r.extras["tip_tangent_perimeter"]
    d = cl[-1] - cl[0]
    L = sc.length_mm
    assert d[2] > 1.02 * L                  # axial growth
    if name in ("unit", "elongation_block"):
        # symmetric in x and y: no lateral motion, no tilt
        assert abs(d[0]) < 1e-9 * L and abs(d[1]) < 1e-9 * L
        assert abs(t[0]) < 1e-9 and abs(t[1]) < 1e-9
    elif name == "bending_block":
        # in-plane (xz) by the y-symmetry of the block; the wider gel column (x = 20)
        # lengthens more, so the top face turns toward -x
        assert abs(d[1]) < 1e-9 * L and abs(t[1]) < 1e-9 and abs(tp[1]) < 1e-9
        assert _signed_deg(t, 0) < -0.1 and _signed_deg(tp, 0) < -0.05
    else:
        # curling frustums: the +y (front) side holds more gel, lengthens more and the
        # structure turns toward -y, out of the xz plane of the columns; the tip moves to
        # -y. (In 2-3 layers the tip displacement is the small sum of the bending
        # deflection and the larger lateral bulge of the gel-rich side: at this mesh the
        # bending wins; at mesh_size_mm=4 with n_circ=20 a 2-layer column's tip centroid
        # moves +y while it still turns -y. The tilt is the robust sign.)
        ty = _signed_deg(t, 1)
        assert d[1] < 0.0, d
        if name == "s_shape":
            # upper half reversed: its +y turn cancels most of the lower half's -y turn
            # in simulate()'s tip angle. (Not in the frame's perimeter tilt, -0.42 deg
            # here: in two layers the top face's own deformation dominates both.)
            _, r1 = _run("curling_block_Lh1", soft=True)
            assert abs(ty) < 0.2 * abs(_signed_deg(r1.extras["tip_tangent"], 1)), ty
            assert cl[1, 1] < 0.0
        else:
            assert ty < -0.1 and _signed_deg(tp, 1) < -0.05, (ty, tp)
        if name in ("curling_block_Lh1", "ring", "s_shape"):
            assert abs(d[0]) < 1e-9 * L and abs(t[0]) < 1e-9      # planar (yz)
        if name == "curling_block_Lh2":
            assert _signed_deg(t, 0) < -0.1       # xi_t also turns it toward -x
        if name == "ring":
            # xi_d = 1 mm over 3 layers: well beyond the 2-layer xi_d = 0.5 mm column
            _, r1 = _run("curling_block_Lh1", soft=True)
            assert ty < 2.0 * _signed_deg(r1.extras["tip_tangent"], 1)


# ------------------------------------------------------------ mesh convergence
CONV_SCENE = dict(Lh=2, Lv=2, xi_t_mm=3.0, d0_mm=13.0, gel=fig3a_validation(0.15), smp="liu")


def conv_level(k):
    """Refinement level k: every division count doubles (element size ratio 2)."""
    return dict(mesh_size_mm=4.0, n_circ=8 * 2 ** k, n_gel_radial=2 ** k,
                n_wall_radial=2 ** k, nz_per_layer=2 ** k)


def richardson(a):
    """Observed order p and extrapolated value from three values at size ratio 2."""
    d1, d2 = a[1] - a[0], a[2] - a[1]
    p = math.log(abs(d1 / d2)) / math.log(2.0)
    a_inf = a[2] + d2 / (2.0 ** p - 1.0)
    return p, a_inf


def test_bending_angle_mesh_convergence():
    """Three levels at size ratio 2. Both tip angles: simulate()'s bending angle (least-
    squares plane of the top face, gel included) and the frame's perimeter tilt."""
    sc = bending_block(**CONV_SCENE)
    rows = []
    for k in (0, 1, 2):
        r = simulate(sc, table1(), model="fem", **conv_level(k))
        assert r.converged, (k, r.message)
        rows.append((k, r.extras["n_dofs"], _signed_deg(r.extras["tip_tangent"], 0),
                     _signed_deg(r.extras["tip_tangent_perimeter"], 0)))
        assert abs(r.bending_angle_deg - abs(rows[-1][2])) < 1e-9
    print("\nbending block 2x2 (d 13/16 mm, validation gel Nv 0.15, liu SMP), Table 1:")
    for k, n, a1, a2 in rows:
        print(f"  level {k}: {n:6d} DOFs, tip angle {a1:+.5f} deg (perimeter {a2:+.5f})")
    for col, name in ((2, "tip angle"), (3, "perimeter")):
        a = [x[col] for x in rows]
        p, a_inf = richardson(a)
        print(f"  {name}: differences {a[1] - a[0]:+.5f}, {a[2] - a[1]:+.5f}; observed order "
              f"p = {p:.3f}; Richardson {a_inf:+.5f} deg (error estimate of the finest "
              f"{abs(a_inf - a[2]):.5f} deg)")
        assert all(x < -0.1 for x in a)                       # it bends, toward -x
        assert abs(a[2] - a[1]) < abs(a[1] - a[0])            # differences shrink
        assert (a[1] - a[0]) * (a[2] - a[1]) > 0              # monotone sequence
        assert p > 0.0
        assert abs(a_inf - a[2]) < 0.7 * abs(a[2])


# ------------------------------------------------------------ stiffness ratio (Eq. 20)
def _gel_modulus_at_reference(g: GelParams, pH: float = 2.0):
    """Small-strain drained (E, nu) of the gel about its free-swollen pH state, by hand.

    Swollen reference F = lam0 I, stress free: J Pi = G (lam0^2 - 1). The tangent
    2 (G + J Pi) I_{C^-1} - J (Pi + J Pi') C^-1 x C^-1 (dry reference) pushed to the
    swollen one gives mu = G / lam0 and lambda = -(Pi + J dPi/dJ), with dPi/dJ by a
    central difference of the osmotic pressure."""
    J = free_swelling_J_of(pH, g)
    lam0 = J ** (1.0 / 3.0)
    G = g.Nv * g.kT_over_v_MPa
    h = 1e-5 * J
    Pi = osmotic_pressure_MPa(J, pH, g)[0]
    dPi = (osmotic_pressure_MPa(J + h, pH, g)[0] - osmotic_pressure_MPa(J - h, pH, g)[0]) / (2 * h)
    mu, lam = G / lam0, -(Pi + J * dPi)
    assert abs(J * Pi - G * (lam0 ** 2 - 1.0)) < 1e-6 * G * lam0 ** 2   # stress free
    return mu * (3 * lam + 2 * mu) / (lam + mu), lam / (2 * (lam + mu))


def _sls_ramp_stiffness(K_inf, K_1, tau, t_load):
    """Apparent stiffness M/kappa at the end of a linear moment ramp over t_load of a
    standard linear solid section (K_inf in parallel with a Maxwell branch K_1, tau):
    creep function J(t) = 1/K_inf - K_1/(K_inf (K_inf + K_1)) exp(-t/tau_c),
    tau_c = tau (K_inf + K_1)/K_inf, convolved with the ramp."""
    tc = tau * (K_inf + K_1) / K_inf
    kap = t_load / K_inf - K_1 * tc * (-math.expm1(-t_load / tc)) / (K_inf * (K_inf + K_1))
    return t_load / kap


def test_glassy_rubbery_stiffness_ratio():
    """S = F L sin(beta) / theta (Eq. 20) at 360 K and 295 K, straight block at pH 2.

    Tip force F along x (beta = 90 deg), theta = tip rotation it causes. Rubbery: the
    force ramps over 3600 s at 360 K and is held 3600 s more, so the SMP branch fully
    relaxes (E_inf). Glassy: after cooling, the force ramps over t_obs = 60 s at 295 K
    (the preset's observation time). Expected by hand: Euler-Bernoulli S = 2 EI / L
    with the section stiffness EI = E_wall I_wall + E_gel I_gel of the square frame
    (side D) around the gel circle (d), E_wall = E_inf (360 K) or the standard-linear-
    solid response to the 60 s ramp at 295 K.
    """
    d, Lv = 16.0, 5
    sc = bending_block(1, Lv, 0.0, d0_mm=d, gel=GEL, smp="pla")
    P = get_smp_preset("pla")
    F, L = 1.0, sc.length_mm
    S_fem = {}
    for T, dt_load, dt_hold in ((360.0, 3600.0, 3600.0), (295.0, P.t_obs_s, 0.0)):
        steps = [Step(2.0, 360.0, 3600.0), Step(2.0, T, 3600.0),
                 Step(2.0, T, dt_load, tip_force_N=(F, 0.0, 0.0))]
        if dt_hold:
            steps.append(Step(2.0, T, dt_hold, tip_force_N=(F, 0.0, 0.0)))
        r = simulate(sc, Protocol(tuple(steps)), model="fem", mesh_size_mm=4.0)
        assert r.converged, r.message
        for key in ("tip_tangent", "tip_tangent_perimeter"):
            tt = r.history[key]
            theta = math.atan2(tt[-1][0], tt[-1][2]) - math.atan2(tt[1][0], tt[1][2])
            assert theta > 0.0                      # turns with the force
            assert abs(tt[-1][1]) < 1e-12           # in plane
            S_fem[key, T] = F * L * math.sin(math.pi / 2) / theta
    # ---- by hand
    D = sc.D_mm
    I_g = math.pi * d ** 4 / 64.0
    I_w = D ** 4 / 12.0 - I_g
    E_g, nu_g = _gel_modulus_at_reference(GEL)
    E1, tau1 = P.prony_E_MPa[0], P.prony_tau_s[0]

    def a_T(T):
        dT = T - P.Tg_K
        return 10.0 ** (-P.C1 * dT / (P.C2_K + dT))

    K_r = P.E_inf_MPa * I_w + E_g * I_g
    K_g = _sls_ramp_stiffness(K_r, E1 * I_w, a_T(295.0) * tau1, P.t_obs_s)
    S_hand = {360.0: 2 * K_r / L, 295.0: 2 * K_g / L}
    ratio_hand = K_g / K_r
    ratio_wall = (K_g - E_g * I_g) / (K_r - E_g * I_g)

    def E_eff(T):
        return P.E_inf_MPa + E1 * math.exp(-P.t_obs_s / (a_T(T) * tau1))
    r_eff = E_eff(295.0) / E_eff(360.0)
    r_eff_gel = (E_eff(295.0) * I_w + E_g * I_g) / (E_eff(360.0) * I_w + E_g * I_g)
    print(f"\nstiffness, column 1x{Lv} (d = {d} mm, validation gel E = {E_g:.3f} MPa, "
          f"nu = {nu_g:.3f}; PLA walls), tip force {F} N, S in N mm/rad:")
    for key in ("tip_tangent", "tip_tangent_perimeter"):
        ratio_fem = S_fem[key, 295.0] / S_fem[key, 360.0]
        print(f"  theta from {key}: S(360 K) = {S_fem[key, 360.0]:.4g}, S(295 K) = "
              f"{S_fem[key, 295.0]:.4g}, ratio {ratio_fem:.3f}")
    print(f"  by hand (2EI/L): S(360 K) = {S_hand[360.0]:.4g}, S(295 K) = {S_hand[295.0]:.4g}, "
          f"ratio {ratio_hand:.3f} (walls alone {ratio_wall:.3f})")
    print(f"  preset E_eff(295)/E_eff(360) = {r_eff:.3f} ({r_eff_gel:.3f} with the gel's share): "
          f"E_eff is the relaxation modulus after a strain held t_obs = {P.t_obs_s:g} s; the "
          f"force-controlled rubbery test creeps to E_inf")
    assert ratio_hand < ratio_wall              # the gel's share lowers the ratio
    for key in ("tip_tangent", "tip_tangent_perimeter"):
        ratio_fem = S_fem[key, 295.0] / S_fem[key, 360.0]
        assert abs(ratio_fem / ratio_hand - 1.0) < 0.15, (key, ratio_fem, ratio_hand)
        for T in (360.0, 295.0):
            assert abs(S_fem[key, T] / S_hand[T] - 1.0) < 0.15, (key, T, S_fem[key, T])
