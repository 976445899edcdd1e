"""Public, validated interface to the SMP law (kernels in ``_smp_kernels``).

Parameters and the meaning of the "effective modulus" are in ``smp_params``.
"""
from __future__ import annotations

import math

import numpy as np

from .._validate import check_array, check_int, check_scalar
from . import _smp_kernels as _k
from .smp_params import (PLA_C1, PLA_C2_K, PLA_T_OBS_S, PLA_TG_K, SMPParams,
                         get_smp_preset)

EPS_PROGRAM_MAX = 0.2    # the law is small-strain; beyond this it is not the model


def _check_T(T_K):
    if np.ndim(T_K) == 0:
        return np.float64(check_scalar("T_K", T_K, 0.0, math.inf, lo_open=True, hi_open=True))
    return check_array("T_K", T_K, 0.0, math.inf, lo_open=True, hi_open=True)


def _prony(p: SMPParams):
    return np.array(p.prony_E_MPa), np.array(p.prony_tau_s)


def _log10_aT(T, p: SMPParams) -> np.ndarray:
    flat = np.ascontiguousarray(np.asarray(T, dtype=np.float64).reshape(-1))
    out = np.empty_like(flat)
    _k.log10_shift_many(flat, p.Tg_K, p.C1, p.C2_K, out)
    return out.reshape(np.shape(T))


def _scalar_or_array(x, like):
    return float(x) if np.ndim(like) == 0 else x


def shift_factor(T_K, params_or_name="pla"):
    """WLF shift factor a_T (relaxation times at T are a_T tau_i); a_T(Tg) = 1."""
    p = get_smp_preset(params_or_name)
    T = _check_T(T_K)
    return _scalar_or_array(10.0 ** _log10_aT(T, p), T_K)


def smp_modulus_MPa(T_K, preset="pla"):
    """Effective modulus E_eff(T) = E_inf + sum E_i exp(-t_obs / (a_T tau_i)), MPa.

    T_K: temperature(s) in K, finite and in (0, inf); preset: name or SMPParams.
    """
    p = get_smp_preset(preset)
    T = _check_T(T_K)
    flat = np.ascontiguousarray(np.asarray(T, dtype=np.float64).reshape(-1))
    out = np.empty_like(flat)
    E, tau = _prony(p)
    _k.effective_modulus_many(flat, p.Tg_K, p.C1, p.C2_K, p.E_inf_MPa, E, tau, p.t_obs_s, out)
    return _scalar_or_array(out.reshape(np.shape(T)), T_K)


def modulus_curve(preset, T_K_array) -> np.ndarray:
    """E_eff over an array of temperatures (for the Fig. 3b script)."""
    return np.asarray(smp_modulus_MPa(np.asarray(T_K_array, dtype=float), preset))


def fit_pla_prony(E298_MPa=1000.0, ETg_MPa=400.0, ratio_295_360=10.0, *,
                  Tg_K=PLA_TG_K, C1=PLA_C1, C2_K=PLA_C2_K, t_obs_s=PLA_T_OBS_S):
    """Re-derive the one-branch PLA constants (E_inf, E_1, tau_1) of ``smp_params``.

    For fixed r = t_obs / tau_1 the conditions E_eff(298) = E298 and E_eff(Tg) = ETg
    are linear in (E_inf, E_1); E_eff(295) = ratio * E_eff(360) then leaves one scalar
    equation in r, cross-multiplied so that it has no pole, and bracketed in
    [1e-3, 10] to exclude the unphysical root near r = 75.
    """
    from scipy.optimize import brentq   # only this offline fit needs scipy

    def p(T, r):
        return math.exp(-r * 10.0 ** (-float(_k.log10_shift(T, Tg_K, C1, C2_K))))

    def moduli(r):
        E1 = (E298_MPa - ETg_MPa) / (p(298.0, r) - p(Tg_K, r))
        return ETg_MPa - E1 * p(Tg_K, r), E1

    def resid(r):
        Einf, E1 = moduli(r)
        return (Einf + E1 * p(295.0, r)) - ratio_295_360 * (Einf + E1 * p(360.0, r))

    r = brentq(resid, 1e-3, 10.0, xtol=1e-14, rtol=1e-15)
    Einf, E1 = moduli(r)
    if not (Einf > 0.0 and E1 > 0.0):
        raise ValueError(f"fit gave E_inf={Einf!r}, E_1={E1!r}; both must be > 0")
    return {"E_inf_MPa": Einf, "prony_E_MPa": (E1,), "prony_tau_s": (t_obs_s / r,),
            "r": r}


class SMPLaw:
    """The SMP law on arrays of points: thin holder that validates, then calls kernels.

    State per point: committed Green-Lagrange strain E (6,) (for ``strain_law``
    "neo_hookean": the unit law's stress S0, see ``_smp_kernels.smp_pk2_nh``) and branch
    stresses h (nb, 6); ``pk2`` returns the trial state, which the caller commits on
    convergence.
    """

    def __init__(self, params="pla"):
        self.params = get_smp_preset(params)
        self._E, self._tau = _prony(self.params)

    @property
    def n_branches(self) -> int:
        return self.params.n_branches

    def modulus(self, T_K):
        return smp_modulus_MPa(T_K, self.params)

    def reduced_time_increment(self, dt_s, T_K):
        """dxi = dt / a_T(T): the step length in the time of the reference temperature."""
        dt = check_scalar("dt_s", dt_s, 0.0, math.inf)
        T = _check_T(T_K)
        return _scalar_or_array(dt * 10.0 ** (-_log10_aT(T, self.params)), T_K)

    def initial_state(self, shape=()):
        """Zero (E, h) for points of leading shape ``shape``."""
        shape = (int(shape),) if isinstance(shape, (int, np.integer)) else tuple(shape)
        return np.zeros(shape + (6,)), np.zeros(shape + (self.n_branches, 6))

    def pk2(self, F, E_old, h_old, dt_s, T_K):
        """(S, D, E_new, h_new) for F (..., 3, 3), MPa; T_K scalar or per point."""
        F = check_array("F", F, shape_tail=(3, 3))
        lead = F.shape[:-2]
        E_old = check_array("E_old", E_old)
        h_old = check_array("h_old", h_old)
        if E_old.shape != lead + (6,):
            raise ValueError(f"E_old has shape {E_old.shape}; expected {lead + (6,)}")
        if h_old.shape != lead + (self.n_branches, 6):
            raise ValueError(f"h_old has shape {h_old.shape}; expected "
                             f"{lead + (self.n_branches, 6)}")
        T = _check_T(T_K)
        try:
            T = np.broadcast_to(T, lead)
        except ValueError:
            raise ValueError(f"T_K has shape {np.shape(T_K)}; expected () or {lead}") from None
        n = int(np.prod(lead, dtype=np.int64))
        dxi = np.ascontiguousarray(
            np.asarray(self.reduced_time_increment(dt_s, T.reshape(-1)), dtype=float).reshape(n))
        S, E_new = np.empty((n, 6)), np.empty((n, 6))
        D, h_new = np.empty((n, 6, 6)), np.empty((n, self.n_branches, 6))
        p = self.params
        _k.pk2_kernel(p.strain_law)(
            np.ascontiguousarray(F.reshape(n, 3, 3)), np.ascontiguousarray(E_old.reshape(n, 6)),
            np.ascontiguousarray(h_old.reshape(n, self.n_branches, 6)),
            dxi, p.E_inf_MPa, self._E, self._tau, p.nu, S, D, E_new, h_new)
        return (S.reshape(lead + (6,)), D.reshape(lead + (6, 6)),
                E_new.reshape(lead + (6,)), h_new.reshape(lead + (self.n_branches, 6)))


def simulate_shape_memory_cycle(params="pla", eps_program=0.05, T_high_K=360.0, T_low_K=295.0,
                                t_load_s=10.0, t_program_s=300.0, t_cool_s=120.0,
                                t_hold_s=300.0, t_heat_s=60.0, t_reheat_s=1500.0,
                                n_steps=100):
    """1D shape memory cycle: strain-controlled programming, then stress-free.

    Phases (n_steps steps each, unload is one instantaneous step):
    load (ramp strain to eps_program at T_high), program (hold so branches relax),
    cool (fixed strain, T_high -> T_low), unload (instantly to sigma = 0), hold
    (stress-free at T_low: creep-back), heat (stress-free, T_low -> T_high),
    recover (stress-free at T_high). Nothing about fixity is imposed: the stress-free
    strain is solved from sigma = 0 at every step with the same recursion.

    PLA defaults: relaxation at 360 K takes 15 s, so 300 s programming relaxes fully;
    the 295 K creep-back time is ~6e3 s, so a 300 s hold loses ~5 % of the fixed
    strain; the 360 K recovery time is ~225 s, so 1500 s reheat recovers > 99 %.
    Returns arrays time_s, T_K, strain, stress_MPa, step (labels) and scalars fixity,
    recovery, fixity_theory (1 - E_inf / E_0), strain_after_hold.
    """
    law = SMPLaw(params)
    p = law.params
    eps_p = check_scalar("eps_program", eps_program, 0.0, EPS_PROGRAM_MAX, lo_open=True)
    Th = float(_check_T(T_high_K))
    Tl = float(_check_T(T_low_K))
    durations = {k: check_scalar(k, v, 0.0, 1e12) for k, v in [
        ("t_load_s", t_load_s), ("t_program_s", t_program_s), ("t_cool_s", t_cool_s),
        ("t_hold_s", t_hold_s), ("t_heat_s", t_heat_s), ("t_reheat_s", t_reheat_s)]}
    n = check_int("n_steps", n_steps, 1, 10**6)
    # (label, duration, T start, T end, strain target at end or None = stress-free)
    phases = [("load", durations["t_load_s"], Th, Th, eps_p),
              ("program", durations["t_program_s"], Th, Th, eps_p),
              ("cool", durations["t_cool_s"], Th, Tl, eps_p),
              ("unload", 0.0, Tl, Tl, None),
              ("hold", durations["t_hold_s"], Tl, Tl, None),
              ("heat", durations["t_heat_s"], Tl, Th, None),
              ("recover", durations["t_reheat_s"], Th, Th, None)]
    E, tau = law._E, law._tau
    h, h_new = np.zeros(p.n_branches), np.zeros(p.n_branches)
    t, eps = 0.0, 0.0
    rec = {"time_s": [0.0], "T_K": [Th], "strain": [0.0], "stress_MPa": [0.0],
           "step": ["initial"]}
    marks = {}
    for label, dur, T0, T1, target in phases:
        m = 1 if label == "unload" else n
        eps0 = eps
        for s in range(1, m + 1):
            dt = dur / m
            # a_T at the step's mid temperature: second-order in the T ramp per step.
            Tm = T0 + (T1 - T0) * (s - 0.5) / m
            dxi = dt * 10.0 ** (-_k.log10_shift(Tm, p.Tg_K, p.C1, p.C2_K))
            if target is not None:
                eps_new = eps0 + (target - eps0) * s / m
            else:
                # sigma is linear in eps_new: one Newton step from d_eps = 0 is exact.
                sig0, tan = _k.prony_update_1d(0.0, h, E, tau, p.E_inf_MPa, eps, dxi, h_new)
                eps_new = eps - sig0 / tan
            sig, _ = _k.prony_update_1d(eps_new - eps, h, E, tau, p.E_inf_MPa, eps_new, dxi,
                                        h_new)
            h, h_new = h_new, h
            eps, t = eps_new, t + dt
            for key, v in (("time_s", t), ("T_K", T0 + (T1 - T0) * s / m),
                           ("strain", eps), ("stress_MPa", sig), ("step", label)):
                rec[key].append(v)
        marks[label] = eps
    out = {k: np.array(v) for k, v in rec.items()}
    out["fixity"] = marks["unload"] / eps_p
    out["strain_after_hold"] = marks["hold"]
    out["recovery"] = 1.0 - eps / eps_p
    out["fixity_theory"] = 1.0 - p.E_inf_MPa / p.E0_MPa
    return out
