"""Public, validated interface to the pH-gel law (kernels in ``_donnan``/``_gel_stress``)."""
from __future__ import annotations

import math

import numpy as np

from .._validate import check_array, check_scalar
from . import _donnan, _gel_stress
from .gel_params import MOLAR_TO_X, PAA_PAPER, GelParams

PH_RANGE = (0.0, 14.0)
SALT_RANGE = (1e-6, 1.0)
J_MAX = 1e4 * 1.000001


def ph_to_x(pH):
    """Normalised bath H+ density x = v c_H for pH (scalar or array)."""
    return MOLAR_TO_X * np.power(10.0, -np.asarray(pH, dtype=float))


def _params(Nv, chi, f, Ka, salt_molar) -> GelParams:
    check_scalar("salt_molar", salt_molar, *SALT_RANGE)
    check_scalar("Nv", Nv, 0.0, 10.0, lo_open=True)
    check_scalar("f", f, 0.0, 1.0)
    check_scalar("Ka", Ka, 0.0, 1e3, lo_open=True)
    return GelParams(Nv=Nv, chi=chi, f=f, Ka=Ka, salt_molar=salt_molar)


def _kernel_args(p: GelParams):
    xplus = MOLAR_TO_X * p.salt_molar
    return xplus, p.Nv, p.chi, p.f, MOLAR_TO_X * p.Ka


def free_swelling_J_of(pH: float, params: GelParams = PAA_PAPER) -> float:
    """Free-swelling volume ratio J (relative to the dry network) at bath pH."""
    check_scalar("pH", pH, *PH_RANGE)
    xH = float(ph_to_x(pH))
    xplus, Nv, chi, f, k = _kernel_args(params)
    return float(_donnan.free_swelling_J(xH, xplus + xH, Nv, chi, f, k))


def free_swelling_stretch(pH: float, *, Nv: float = PAA_PAPER.Nv, chi: float = PAA_PAPER.chi,
                          f: float = PAA_PAPER.f, Ka: float = PAA_PAPER.Ka,
                          salt_molar: float = PAA_PAPER.salt_molar) -> float:
    """Linear stretch lambda = J^(1/3) of the free gel relative to its dry state.

    Defaults are the paper's main PAA set. pH in [0, 14], salt in [1e-6, 1] mol/L.
    """
    return free_swelling_J_of(pH, _params(Nv, chi, f, Ka, salt_molar)) ** (1.0 / 3.0)


def donnan_ratio(J: float, pH: float, params: GelParams = PAA_PAPER) -> float:
    """Donnan ratio r = c_H(inside) / c_H(bath) at swelling J (dry reference)."""
    check_scalar("J", J, 1.0, J_MAX, lo_open=True)
    check_scalar("pH", pH, *PH_RANGE)
    xH = float(ph_to_x(pH))
    xplus, _Nv, _chi, f, k = _kernel_args(params)
    return math.exp(_donnan.donnan_log_ratio(J, xH, xplus + xH, f, k))


def osmotic_pressure_MPa(J: float, pH: float, params: GelParams = PAA_PAPER):
    """(Pi, dPi/dJ) in MPa: solvent mixing plus mobile-ion (Donnan) pressure."""
    check_scalar("J", J, 1.0, J_MAX, lo_open=True)
    check_scalar("pH", pH, *PH_RANGE)
    xH = float(ph_to_x(pH))
    xplus, Nv, chi, f, k = _kernel_args(params)
    p, dp = _donnan.osmotic_pressure(J, xH, xplus + xH, Nv, chi, f, k)
    return params.kT_over_v_MPa * p, params.kT_over_v_MPa * dp


class GelLaw:
    """The gel law on a swollen reference F = lam0 F' (lam0 = free stretch at ``ref_pH``).

    Thin holder: validates inputs once, then calls the array kernels.
    """

    def __init__(self, params: GelParams = PAA_PAPER, ref_pH: float = 2.0):
        self.params = params
        self.ref_pH = check_scalar("ref_pH", ref_pH, *PH_RANGE)
        self.lam0 = free_swelling_J_of(ref_pH, params) ** (1.0 / 3.0)
        self._args = _kernel_args(params)

    def _prep(self, Fp, pH):
        Fp = check_array("F", Fp, shape_tail=(3, 3))
        flat = np.ascontiguousarray(Fp.reshape(-1, 3, 3))
        pH = check_array("pH", pH, *PH_RANGE)
        xH = np.ascontiguousarray(np.broadcast_to(ph_to_x(pH), Fp.shape[:-2]).reshape(-1))
        return Fp.shape[:-2], flat, xH

    def cauchy(self, Fp, pH):
        """Cauchy stress (MPa), shape (..., 3, 3), and the count of invalid points."""
        shape, flat, xH = self._prep(Fp, pH)
        out = np.empty_like(flat)
        nbad = _gel_stress.gel_cauchy(flat, xH, self.lam0, *self._args,
                                      self.params.kT_over_v_MPa, out)
        return out.reshape(shape + (3, 3)), int(nbad)

    def pk1(self, Fp, pH):
        """First Piola stress (..., 3, 3) and tangent dP/dF (..., 3, 3, 3, 3), MPa."""
        shape, flat, xH = self._prep(Fp, pH)
        P = np.empty_like(flat)
        A = np.empty((flat.shape[0], 3, 3, 3, 3))
        nbad = _gel_stress.gel_pk1(flat, xH, self.lam0, *self._args,
                                   self.params.kT_over_v_MPa, P, A)
        return P.reshape(shape + (3, 3)), A.reshape(shape + (3, 3, 3, 3)), int(nbad)

    def pk2(self, Fp, pH):
        """PK2 stress (..., 6) and tangent dS/dE (..., 6, 6), Voigt, MPa."""
        shape, flat, xH = self._prep(Fp, pH)
        S = np.empty((flat.shape[0], 6))
        D = np.empty((flat.shape[0], 6, 6))
        nbad = _gel_stress.gel_pk2(flat, xH, self.lam0, *self._args,
                                   self.params.kT_over_v_MPa, S, D)
        return S.reshape(shape + (6,)), D.reshape(shape + (6, 6)), int(nbad)
