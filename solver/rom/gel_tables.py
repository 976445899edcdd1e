"""Per-gel-parameter tables for the ROM's confined gel fibres (built once, cached).

``gel_tables(params, ref_pH)`` returns the parameter pack, the confined-stress tables
S(lam, pH), dS/dlam and the free-swelling table used by ``_gel_fiber`` (see its
docstring for the law). Grids: pH 0..14 every ``DPH`` (0.05); axial stretch lam from
max(0.1, 1.1 / lam0^3) to ``LAM_MAX`` (2) every ``DLAM`` (0.002), lam = 1 on a node;
ln J_free on pH 0..14 every ``JDPH`` (0.005). Building takes ~0.2-0.4 s per parameter
set (~2.7e5 Donnan solves); results are cached per process.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..materials.gel import free_swelling_J_of
from ..materials.gel_params import MOLAR_TO_X, GelParams
from . import _gel_fiber as _gf

DPH = 0.05
DLAM = 0.002
LAM_MIN = 0.1
LAM_MAX = 2.0
JDPH = 0.005
PH_MAX = 14.0
#: osmotic table of the compliant cell law: v = ln(J / lam0^3) from ln(max(V_MIN,
#: 1.05 / lam0^3)) to ln(V_MAX) every DV (cubic Hermite: interpolation error ~1e-12 of
#: the pressure scale)
DV = 0.004
V_MIN = 0.1
V_MAX = 8.0


@functools.lru_cache(maxsize=16)
def gel_tables(params: GelParams, ref_pH: float):
    """(gp, S, S_lam, lnJfree) for ``params`` with the swollen reference at ``ref_pH``."""
    lam0 = free_swelling_J_of(float(ref_pH), params) ** (1.0 / 3.0)
    xplus = MOLAR_TO_X * params.salt_molar
    k = MOLAR_TO_X * params.Ka
    n_pH = int(round(PH_MAX / DPH)) + 1
    lam_min = max(LAM_MIN, 1.1 / lam0 ** 3)
    n_lo = int(math.floor((1.0 - lam_min) / DLAM))
    lam_lo = 1.0 - n_lo * DLAM                       # lam = 1 is node n_lo
    n_lam = n_lo + int(math.ceil((LAM_MAX - 1.0) / DLAM)) + 1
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
    gp[_gf.GP_L0] = lam_lo
    gp[_gf.GP_DL] = DLAM
    gp[_gf.GP_IDL] = 1.0 / DLAM
    gp[_gf.GP_JPH0] = 0.0
    gp[_gf.GP_JDPH] = JDPH
    gp[_gf.GP_ILAM0] = 1.0 / lam0
    gp[_gf.GP_ILAM03] = lam0 ** -3
    gp[_gf.GP_LNLAM03] = 3.0 * math.log(lam0)
    v_lo = math.log(max(V_MIN, 1.05 / lam0 ** 3))
    gp[_gf.GP_V0] = v_lo
    gp[_gf.GP_DV] = DV
    gp[_gf.GP_IDV] = 1.0 / DV
    P = np.empty((n_pH, n_lam))
    Pu = np.empty((n_pH, n_lam))
    _gf.build_stress_table(0.0, DPH, lam_lo, DLAM, gp, P, Pu)
    for a in (gp, P, Pu, lnJ):
        a.setflags(write=False)
    return gp, P, Pu, lnJ


@functools.lru_cache(maxsize=16)
def pi_tables(params: GelParams, ref_pH: float):
    """(PI, PI_v): osmotic pressure Pi (MPa) and dPi/dv on the pH grid of ``gel_tables``
    (rows) x v = ln(J / lam0^3) from gp[GP_V0] every DV (columns), for the compliant
    cell law. Built on first use (~0.1-0.2 s per parameter set), cached per process."""
    gp = gel_tables(params, float(ref_pH))[0]
    n_pH = int(round(PH_MAX / DPH)) + 1
    n_v = int(math.ceil((math.log(V_MAX) - gp[_gf.GP_V0]) / DV)) + 1
    PI = np.empty((n_pH, n_v))
    PIv = np.empty((n_pH, n_v))
    _gf.build_pi_table(0.0, DPH, gp[_gf.GP_V0], DV, gp, PI, PIv)
    for a in (PI, PIv):
        a.setflags(write=False)
    return PI, PIv


def confined_stress(lam, pH, params: GelParams, ref_pH: float = 2.0, exact: bool = False):
    """Axial stress (MPa) and tangent of a laterally confined gel fibre (arrays)."""
    gp, P, Pu, _ = gel_tables(params, float(ref_pH))
    lam = np.ascontiguousarray(np.atleast_1d(np.asarray(lam, dtype=float)))
    pH = np.ascontiguousarray(np.broadcast_to(np.asarray(pH, dtype=float), lam.shape))
    s = np.empty_like(lam)
    ds = np.empty_like(lam)
    nbad = _gf.gel_confined_many(lam, gp, pH, P, Pu, not exact, s, ds)
    return s, ds, int(nbad)
