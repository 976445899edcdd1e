"""Material laws: pH-sensitive gel (Marcombe et al. 2010) and SMP (Prony + WLF)."""
from .gel import (GelLaw, donnan_ratio, free_swelling_J_of, free_swelling_stretch,
                  osmotic_pressure_MPa, ph_to_x)
from .gel_params import GEL_PRESETS, PAA_PAPER, GelParams, fig3a_validation

__all__ = [
    "GelLaw", "GelParams", "GEL_PRESETS", "PAA_PAPER", "fig3a_validation",
    "donnan_ratio", "free_swelling_J_of", "free_swelling_stretch",
    "osmotic_pressure_MPa", "ph_to_x",
]

from .smp import (SMPLaw, fit_pla_prony, modulus_curve, shift_factor,  # noqa: E402
                  simulate_shape_memory_cycle, smp_modulus_MPa)
from .smp_params import SMP_PRESETS, SMPParams, get_smp_preset  # noqa: E402

__all__ += ["SMPLaw", "SMPParams", "SMP_PRESETS", "fit_pla_prony", "get_smp_preset",
            "modulus_curve", "shift_factor", "simulate_shape_memory_cycle", "smp_modulus_MPa"]
