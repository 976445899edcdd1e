"""Per-gel-parameter tables for the ROM's confined gel fibres (built once, cached).

``gel_tables(params, ref_pH)`` returns the parameter pack and the osmotic-pressure and
free-swelling tables used by ``_gel_fiber`` (see its docstring for the law). Grids:
pH 0..14 every ``DPH`` (0.05) for Pi(u, pH); u = ln J from about ln 1.1 to ln 2e4 every
``DU`` (0.02), shifted so that the reference J0 = lam0^3 is a node; ln J_free on pH 0..14 every ``JDPH`` (0.005). Building takes ~0.1 s
per parameter set (about 2.3e5 Donnan solves); results are cached per process.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..materials.gel import free_swelling_J_of
from ..materials.gel_params import MOLAR_TO_X, GelParams
from . import _gel_fiber as _gf

DPH = 0.05
DU = 0.02
U_MIN = math.log(1.1)
U_MAX = math.log(2e4)
JDPH = 0.005
PH_MAX = 14.0


@functools.lru_cache(maxsize=16)
def gel_tables(params: GelParams, ref_pH: float):
    """(gp, P, Pu, lnJfree) for ``params`` with the swollen reference at ``ref_pH``."""
    lam0 = free_swelling_J_of(float(ref_pH), params) ** (1.0 / 3.0)
    xplus = MOLAR_TO_X * params.salt_molar
    k = MOLAR_TO_X * params.Ka
    n_pH = int(round(PH_MAX / DPH)) + 1
    # put the reference J0 = lam0^3 on a grid node, so the reference (lam = 1 at a
    # grid pH such as ref_pH = 2) is stress-free to round-off
    u_ref = 3.0 * math.log(lam0)
    u0 = u_ref - math.ceil((u_ref - U_MIN) / DU) * DU
    n_u = int(math.ceil((U_MAX - u0) / DU)) + 1
    P = np.empty((n_pH, n_u))
    Pu = np.empty((n_pH, n_u))
    _gf.build_pi_table(0.0, DPH, u0, DU, xplus, params.Nv, params.chi, params.f, k,
                       params.kT_over_v_MPa, P, Pu)
    lnJ = np.empty(int(round(PH_MAX / JDPH)) + 1)
    _gf.build_jfree_table(0.0, JDPH, xplus, params.Nv, params.chi, params.f, k, lnJ)
    gp = np.zeros(_gf.GP_SIZE)
    gp[_gf.GP_LAM0] = lam0
    gp[_gf.GP_G] = params.shear_modulus_MPa
    gp[_gf.GP_XPLUS] = xplus
    gp[_gf.GP_NV] = params.Nv
    gp[_gf.GP_CHI] = params.chi
    gp[_gf.GP_F] = params.f
    gp[_gf.GP_K] = k
    gp[_gf.GP_KTV] = params.kT_over_v_MPa
    gp[_gf.GP_PH0] = 0.0
    gp[_gf.GP_DPH] = DPH
    gp[_gf.GP_U0] = u0
    gp[_gf.GP_DU] = DU
    gp[_gf.GP_JPH0] = 0.0
    gp[_gf.GP_JDPH] = JDPH
    gp[_gf.GP_ILAM0] = 1.0 / lam0
    gp[_gf.GP_ILAM03] = lam0 ** -3
    gp[_gf.GP_LNLAM03] = 3.0 * math.log(lam0)
    for a in (gp, P, Pu, lnJ):
        a.setflags(write=False)
    return gp, P, Pu, lnJ


def confined_stress(lam, pH, params: GelParams, ref_pH: float = 2.0, exact: bool = False):
    """Axial stress (MPa) and tangent of a laterally confined gel fibre (arrays)."""
    gp, P, Pu, _ = gel_tables(params, float(ref_pH))
    lam = np.ascontiguousarray(np.atleast_1d(np.asarray(lam, dtype=float)))
    pH = np.ascontiguousarray(np.broadcast_to(np.asarray(pH, dtype=float), lam.shape))
    s = np.empty_like(lam)
    ds = np.empty_like(lam)
    nbad = _gf.gel_confined_many(lam, gp, pH, P, Pu, not exact, s, ds)
    return s, ds, int(nbad)
