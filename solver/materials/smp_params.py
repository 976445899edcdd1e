"""Parameters of the shape memory polymer law: generalized Maxwell (Prony) + WLF.

Units: moduli MPa, times s, temperatures K (package system mm-N-MPa-s-K).

Naming follows physics.md sec. 2, not the paper's Eq. 13-14 (which swap the names):
E_inf is the equilibrium (rubbery, t -> inf) modulus, E_0 = E_inf + sum E_i the
instantaneous one. The Prony relaxation times are given at the WLF reference
temperature Tr = Tg; at T they are a_T(T) * tau_i.

The "modulus" the paper quotes at a temperature (1000 MPa at 298 K, Fig. 3b curves)
is not a Prony constant; we read it as the effective modulus after a loading time
t_obs:  E_eff(T) = E_inf + sum_i E_i exp(-t_obs / (a_T tau_i)).
Only t_obs / tau_i enters E_eff, so t_obs fixes the absolute time scale of the law.

PLA preset ("pla"), paper: Tg = 334 K, C1 = 6.14, C2 = 293 K. The three statements
    E_eff(298 K) = 1000 MPa,  E_eff(Tg) = 400 MPa ("decreases by 60 %"),
    E_eff(295 K) / E_eff(360 K) = 10 ("glassy ~10x rubbery")
are three equations; ONE Prony branch has exactly three unknowns (E_inf, E_1,
r = t_obs / tau_1), so the fit is a solve, not a least-squares choice. The first two
conditions are linear in (E_inf, E_1) for fixed r; the third leaves a scalar equation
in r, solved with scipy.optimize.brentq on r in [1e-3, 10]. It has a second root
(r ~ 75, E_1 ~ 1.8e7 MPa) that is unphysical and excluded by the bracket. The
constants below were produced once by ``solver.materials.smp.fit_pla_prony()``,
which a test re-runs and compares (r = 1.2257096822594).
More branches would only be fitted to data the paper does not give.

Time scale (our choice, the paper gives none): t_obs = 60 s, a quasi-static one-minute
loading. Then tau_1 = 48.95 s at Tg, 15.5 s at 360 K (programming relaxes in well
under a minute) and 429 s at 295 K. The paper's weak WLF (C2 = 293 K) shifts only
a_T(295)/a_T(360) = 27.7, so the lock is kinetic: a stress-free PLA part at 295 K
creeps back with time constant a_T tau_1 E_0 / E_inf ~ 6.3e3 s (1.7 h), against
225 s at 360 K. Fixity on unloading is 1 - E_inf / E_0 = 0.931.

Poisson ratio: constant 0.35 for all presets (typical glassy PLA / epoxy value); a
constant nu lets every branch share one isotropic matrix. Rubbery polymers are closer
to 0.5, so lateral strains above Tg are underestimated. This is a model choice.

"liu" (Liu et al. 2006, epoxy / tBA-type SMP, Tg 343 K, C1 14.8, C2 317.4 K) and "qi"
(Qi et al. 2008, Tg 297 K, C1 7, C2 297 K) use the paper's WLF constants with moduli
that are ORDER-OF-MAGNITUDE choices, not digitised from Fig. 3b: glassy E_0 ~ 1.5 GPa
and rubbery 10 MPa (liu), glassy ~ 1 GPa and rubbery 3 MPa (qi). One branch each with
tau_1 = t_obs / ln 2 at Tg, i.e. half of the branch has relaxed at Tg after t_obs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .._validate import check_choice, check_scalar

LOG10_AT_MAX = 30.0      # clamp of log10 a_T (WLF is singular at T = Tg - C2)
STRAIN_LAWS = ("svk", "neo_hookean")

# --- PLA one-branch fit, from fit_pla_prony() (see module docstring) -------------
PLA_TG_K, PLA_C1, PLA_C2_K = 334.0, 6.14, 293.0
PLA_T_OBS_S = 60.0
PLA_E_INF_MPA = 80.24142621553307
PLA_E1_MPA = 1089.2840628900424
PLA_TAU1_S = 48.95123279878117
PLA_NU = 0.35


@dataclass(frozen=True)
class SMPParams:
    """Generalized Maxwell + WLF parameters of one SMP.

    Attributes:
        name: label.
        Tg_K: glass transition = WLF reference temperature, K.
        C1: WLF constant, dimensionless, > 0.
        C2_K: WLF constant, K, > 0.
        E_inf_MPa: equilibrium (rubbery) modulus, MPa, > 0 (needed for recovery).
        prony_E_MPa: branch moduli E_i, MPa, each > 0.
        prony_tau_s: branch relaxation times at Tg, s, each > 0.
        nu: Poisson ratio, constant, in (-1, 0.5).
        t_obs_s: loading time that defines the effective modulus E_eff(T), s.
        strain_law: finite-strain form of the law, one of ``STRAIN_LAWS``: "svk"
            (default; the Prony recursion on Green-Lagrange strain / PK2 stress, i.e. a
            St Venant-Kirchhoff unit law, physics.md sec. 2, meant for small strains) or
            "neo_hookean" (the same recursion on the stress of a unit compressible
            neo-Hookean law, Simo 1987; equal to "svk" to first order in the strain,
            but it stiffens in compression where SVK's nominal stress peaks at a stretch
            of 1/sqrt(3) and falls to zero). Both models (the ROM's compliant section
            law; its confined law's wall is linear whatever this is);
            ``experiments/smp_law_study.py`` measures what it changes.
    """

    name: str
    Tg_K: float
    C1: float
    C2_K: float
    E_inf_MPa: float
    prony_E_MPa: tuple
    prony_tau_s: tuple
    nu: float = PLA_NU
    t_obs_s: float = PLA_T_OBS_S
    strain_law: str = "svk"

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name={self.name!r} must be a non-empty string")
        check_scalar("Tg_K", self.Tg_K, 0.0, 2000.0, lo_open=True)
        check_scalar("C1", self.C1, 0.0, 100.0, lo_open=True)
        check_scalar("C2_K", self.C2_K, 0.0, 2000.0, lo_open=True)
        check_scalar("E_inf_MPa", self.E_inf_MPa, 0.0, 1e6, lo_open=True)
        check_scalar("nu", self.nu, -1.0, 0.5, lo_open=True, hi_open=True)
        check_scalar("t_obs_s", self.t_obs_s, 0.0, 1e12, lo_open=True)
        check_choice("strain_law", self.strain_law, STRAIN_LAWS)
        # Coerce to tuples of floats so the frozen object is hashable and lists work.
        Es = tuple(float(check_scalar(f"prony_E_MPa[{i}]", e, 0.0, 1e6, lo_open=True))
                   for i, e in enumerate(self.prony_E_MPa))
        taus = tuple(float(check_scalar(f"prony_tau_s[{i}]", t, 0.0, 1e15, lo_open=True))
                     for i, t in enumerate(self.prony_tau_s))
        if not 1 <= len(Es) <= 64 or len(Es) != len(taus):
            raise ValueError(f"prony_E_MPa (len {len(Es)}) and prony_tau_s (len {len(taus)}) "
                             "must have the same length in [1, 64]")
        object.__setattr__(self, "prony_E_MPa", Es)
        object.__setattr__(self, "prony_tau_s", taus)

    @property
    def E0_MPa(self) -> float:
        """Instantaneous (glassy, t -> 0) modulus E_inf + sum E_i, MPa."""
        return self.E_inf_MPa + sum(self.prony_E_MPa)

    @property
    def n_branches(self) -> int:
        return len(self.prony_E_MPa)

    def with_(self, **changes) -> "SMPParams":
        return replace(self, **changes)


PLA_PAPER = SMPParams("pla", PLA_TG_K, PLA_C1, PLA_C2_K, PLA_E_INF_MPA,
                      (PLA_E1_MPA,), (PLA_TAU1_S,))

SMP_PRESETS = {
    "pla": PLA_PAPER,
    "liu": SMPParams("liu", 343.0, 14.8, 317.4, 10.0, (1490.0,),
                     (PLA_T_OBS_S / math.log(2.0),)),
    "qi": SMPParams("qi", 297.0, 7.0, 297.0, 3.0, (1000.0,),
                    (PLA_T_OBS_S / math.log(2.0),)),
}


def get_smp_preset(name_or_params) -> SMPParams:
    """Return ``SMPParams`` for a preset name (see ``SMP_PRESETS``) or pass one through."""
    if isinstance(name_or_params, SMPParams):
        return name_or_params
    if not isinstance(name_or_params, str):
        raise ValueError(f"preset={name_or_params!r} must be an SMPParams or one of "
                         f"{sorted(SMP_PRESETS)}")
    return SMP_PRESETS[check_choice("preset", name_or_params.lower(), SMP_PRESETS)]
