"""Fibre sections: exact wall moments, compact vs dense rules, SMP recursion."""
import math

import numpy as np
import pytest

from solver import scenes
from solver.materials import _smp_kernels as smpk
from solver.materials import fig3a_validation
from solver.rom import RomModel, build_sections
from solver.rom import _section


def _wall_gel_moments(scene, zeta, planar_axis=None):
    """Closed-form wall and gel (A, S_x, I_xx, S_y, I_yy) of layer 0 at height zeta."""
    D = scene.D_mm
    xc = 0.5 * (scene.Lh - 1) * D
    out = np.zeros((2, 5))
    for c in scene.cells:
        if c.layer != 0:
            continue
        d = c.d_bottom_mm + zeta * (c.d_top_mm - c.d_bottom_mm)
        ox = c.offset_bottom_mm[0] + zeta * (c.offset_top_mm[0] - c.offset_bottom_mm[0])
        oy = c.offset_bottom_mm[1] + zeta * (c.offset_top_mm[1] - c.offset_bottom_mm[1])
        R = d / 2
        cx = c.column * D - xc
        Ag = math.pi * R * R
        gel = np.array([Ag, Ag * (cx + ox), math.pi * R ** 4 / 4 + Ag * (cx + ox) ** 2,
                        Ag * oy, math.pi * R ** 4 / 4 + Ag * oy ** 2])
        outer = np.array([D * D, D * D * cx, D ** 4 / 12 + D * D * cx * cx, 0.0, D ** 4 / 12])
        out[0] += outer - gel
        out[1] += gel
    return out


@pytest.mark.parametrize("scene", [scenes.bending_block(3, 2, 0.5),
                                   scenes.curling_block(2, 0.8)])
@pytest.mark.parametrize("rule", ["compact", "compact5", "dense"])
def test_area_moments_are_exact(scene, rule):
    s = build_sections(scene, 2, rule, planar=False)
    for e, zeta in ((0, 0.25), (1, 0.75)):
        sl = slice(s.pt_off[e], s.pt_off[e + 1])
        x, y = s.pt_x[sl], s.pt_y[sl]
        for k, w in enumerate((s.pt_ws[sl], s.pt_wg[sl])):
            got = [w.sum(), (w * x).sum(), (w * x * x).sum(), (w * y).sum(), (w * y * y).sum()]
            np.testing.assert_allclose(got, _wall_gel_moments(scene, zeta)[k], rtol=1e-9,
                                       atol=1e-8)


def _section_eval(model, st_row, pH=6.0, dt=1e9, T=360.0):
    """Resultants and tangent of element 0 at strains st_row, from a fresh state."""
    s = model.sec
    nz, nb, nc = model.n_zones, model.nb, model.n_cells
    dxi = np.full(nz, dt * 10 ** -smpk.log10_shift(T, *model.sp[1:4]))
    decay, gE, Et = np.zeros((nz, nb)), np.zeros((nz, nb)), np.zeros(nz)
    _section.smp_zone_coeffs(dxi, model.pE, model.ptau, model.sp[0], decay, gE, Et)
    gi0, gw, gxH = np.zeros(nc, np.int64), np.zeros((nc, 4)), np.zeros(nc)
    _section.cell_gel_weights(np.full(nc, pH), model.gp, model.P.shape[0], gi0, gw, gxH)
    ng = s.n_el
    st = np.zeros((ng, 6))
    st[0] = st_row
    res, C = np.zeros((ng, 6)), np.zeros((ng, 6, 6))
    e0, h0 = np.zeros(s.n_pts), np.zeros((s.n_pts, nb))
    g0, hs0 = np.zeros((ng, 3)), np.zeros((int(s.sh_off[-1]), 3, nb))
    x = s.pt_u if model.kernel == "planar" else s.pt_x
    y = np.zeros(s.n_pts) if model.kernel == "planar" else s.pt_y
    nbad = _section.sections(0, 1, st, s.pt_off, x, y, s.pt_ws, s.pt_wg, s.pt_cell,
                             s.cell_zone, model.sp[0], decay, gE, Et, e0, h0, e0.copy(),
                             h0.copy(), model.gp, model.P, model.Pu, gi0, gw, gxH, True,
                             s.sh_off, s.sh_cell, s.sh_As, s.sh_Ag, s.sh_Jw, s.sh_Jg,
                             0.5 / (1 + model.sp[4]), model.gp[1] / model.gp[0], g0, g0.copy(),
                             hs0, hs0.copy(), res, C)
    assert nbad == 0
    return res[0], C[0]


@pytest.mark.parametrize("kernel", ["planar", "3d"])
def test_compact_rule_matches_dense(kernel):
    sc = scenes.bending_block(3, 2, 0.5, gel=fig3a_validation(0.1))
    strains = np.array([0.0, 0.0, 0.03, 2e-4, 1.5e-3, 0.0])
    if kernel == "planar":
        strains[3] = 0.0
    out = {}
    for rule in ("compact", "dense"):
        m = RomModel(sc, rule=rule, kernel=kernel)
        out[rule] = _section_eval(m, strains)
    (rc, Cc), (rd, Cd) = out["compact"], out["dense"]
    scale_N = np.abs(rd[2])
    assert abs(rc[2] - rd[2]) < 1e-6 * scale_N
    assert np.abs(rc[3:5] - rd[3:5]).max() < 1e-6 * scale_N * 30.0
    np.testing.assert_allclose(Cc[2:5, 2:5], Cd[2:5, 2:5], rtol=1e-6,
                               atol=1e-6 * np.abs(Cd[2:5, 2:5]).max())


def test_smp_fibre_recursion_matches_prony_update_1d():
    """Wall resultant of ``sections`` under a uniform strain history with varying T and dt
    equals wall area x the 1D ``prony_update_1d`` stress (gel fibres switched off)."""
    sc = scenes.unit(17.0)
    m = RomModel(sc, kernel="3d")
    s = m.sec
    nb, nc = m.nb, m.n_cells
    wg0 = np.zeros(s.n_pts)
    A_wall = s.pt_ws[s.pt_off[0]:s.pt_off[1]].sum()
    gi0, gw, gxH = np.zeros(nc, np.int64), np.zeros((nc, 4)), np.zeros(nc)
    e_old, h_old = np.zeros(s.n_pts), np.zeros((s.n_pts, nb))
    g_old, hs_old = np.zeros((s.n_el, 3)), np.zeros((int(s.sh_off[-1]), 3, nb))
    h1, h1_new = np.zeros(nb), np.zeros(nb)
    eps_old = 0.0
    rng = np.random.default_rng(3)
    for k in range(8):
        T = rng.uniform(295.0, 360.0)
        dt = 10 ** rng.uniform(-1, 4)
        eps = rng.uniform(-0.01, 0.01)
        dxi = dt * 10 ** -smpk.log10_shift(T, *m.sp[1:4])
        sig, tan = smpk.prony_update_1d(eps - eps_old, h1, m.pE, m.ptau, m.sp[0], eps, dxi,
                                        h1_new)
        decay, gE, Et = np.zeros((1, nb)), np.zeros((1, nb)), np.zeros(1)
        _section.smp_zone_coeffs(np.array([dxi]), m.pE, m.ptau, m.sp[0], decay, gE, Et)
        st = np.zeros((s.n_el, 6))
        st[:, 2] = eps
        res, C = np.zeros((s.n_el, 6)), np.zeros((s.n_el, 6, 6))
        e_new, h_new = e_old.copy(), h_old.copy()
        _section.sections(0, s.n_el, st, s.pt_off, s.pt_x, s.pt_y, s.pt_ws, wg0, s.pt_cell,
                          s.cell_zone, m.sp[0], decay, gE, Et, e_old, h_old, e_new, h_new,
                          m.gp, m.P, m.Pu, gi0, gw, gxH, True, s.sh_off, s.sh_cell, s.sh_As,
                          s.sh_Ag, s.sh_Jw, s.sh_Jg, 0.37, 0.0, g_old, g_old.copy(), hs_old,
                          hs_old.copy(), res, C)
        assert res[0, 2] == pytest.approx(A_wall * sig, rel=1e-12)
        assert C[0, 2, 2] == pytest.approx(A_wall * tan, rel=1e-12)
        e_old, h_old = e_new, h_new
        h1, h1_new = h1_new.copy(), h1
        eps_old = eps
