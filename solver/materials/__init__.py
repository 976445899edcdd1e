"""Material laws: pH-sensitive gel (Marcombe et al. 2010) and SMP (Prony + WLF)."""
from .gel import (GelLaw, donnan_ratio, free_swelling_J_of, free_swelling_stretch,
                  osmotic_pressure_MPa, ph_to_x)
from .gel_params import GEL_PRESETS, PAA_PAPER, GelParams, fig3a_validation

__all__ = [
    "GelLaw", "GelParams", "GEL_PRESETS", "PAA_PAPER", "fig3a_validation",
    "donnan_ratio", "free_swelling_J_of", "free_swelling_stretch",
    "osmotic_pressure_MPa", "ph_to_x",
]
