"""Parameters of the pH-sensitive polyelectrolyte gel (Marcombe et al. 2010).

Units: stresses in MPa (mm-N-MPa system of the package), concentrations of the bath
in mol/L, everything else dimensionless. Inside the kernels, ion densities are
normalised by the solvent molecular volume, x = v * c (dimensionless).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from .._validate import check_scalar

AVOGADRO = 6.02214076e23      # 1/mol (the paper rounds to 6.023e23)
V_SOLVENT_M3 = 1e-28          # volume of one water molecule, m^3
KT_J = 4e-21                  # thermal energy used by the paper, J (T cancels at fixed chi)
MOLAR_TO_X = 1e3 * AVOGADRO * V_SOLVENT_M3   # mol/L -> x = v c  (0.0602)


@dataclass(frozen=True)
class GelParams:
    """Free-energy parameters of one gel.

    Attributes:
        Nv: crosslink density times solvent volume (N v), dimensionless, > 0.
        chi: Flory-Huggins interaction parameter, dimensionless.
        f: acid groups per monomer (per reference volume v), in [0, 1].
        Ka: acid dissociation constant, mol/L.
        salt_molar: salt cation concentration of the bath, mol/L (the anion
            concentration follows from bath electroneutrality).
        kT_over_v_MPa: kT / v in MPa (40 MPa for the paper's kT = 4e-21 J, v = 1e-28 m^3).
    """

    Nv: float = 1e-3
    chi: float = 0.1
    f: float = 0.03
    Ka: float = 10 ** -4.3
    salt_molar: float = 0.005
    kT_over_v_MPa: float = KT_J / V_SOLVENT_M3 * 1e-6

    def __post_init__(self):
        check_scalar("Nv", self.Nv, 0.0, 10.0, lo_open=True)
        check_scalar("chi", self.chi, -5.0, 5.0)
        check_scalar("f", self.f, 0.0, 1.0)
        check_scalar("Ka", self.Ka, 0.0, 1e3, lo_open=True)
        check_scalar("salt_molar", self.salt_molar, 1e-9, 10.0)
        check_scalar("kT_over_v_MPa", self.kT_over_v_MPa, 0.0, 1e6, lo_open=True)

    @property
    def shear_modulus_MPa(self) -> float:
        """Network shear modulus N k T of the dry network, MPa."""
        return self.Nv * self.kT_over_v_MPa

    def with_(self, **changes) -> "GelParams":
        return replace(self, **changes)


#: The paper's main PAA set (Nv 1e-3, chi 0.1, f 0.03, Ka 10^-4.3, 0.005 M salt).
PAA_PAPER = GelParams()


def fig3a_validation(Nv: float) -> GelParams:
    """The Fig. 3a validation set (Eichenbaum et al.): salt 0.03 M, Ka 10^-4.7, f 0.35.

    The paper does not state chi for this set; the main set's 0.1 is kept.
    """
    return GelParams(Nv=Nv, chi=0.1, f=0.35, Ka=10 ** -4.7, salt_molar=0.03)


GEL_PRESETS = {
    "paper": PAA_PAPER,
    "validation_nv006": fig3a_validation(0.06),
    "validation_nv010": fig3a_validation(0.10),
    "validation_nv015": fig3a_validation(0.15),
}
