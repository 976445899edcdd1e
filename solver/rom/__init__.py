"""Reduced-order model: geometrically exact rods with fibre sections (numba kernels).

Public API:
    simulate_rom(scene, protocol, *, elements_per_unit=2, equilibrium=True, **options)
        -> solver.result.Result
    RomModel(scene, *, batch_size=1, ...)   reset(), step(pH, T, dt_s) -> StepStatus,
        state accessors (centerline_mm, curvature_per_mm, gel_effective_pH, ...)
    build_sections(scene, elements_per_unit, rule)  the fibre arrays

Modules: ``_gel_fiber`` (confined gel fibres, tables), ``_section`` (fibre sections),
``_planar`` (Reissner beam), ``_rod3d`` (Simo-Reissner rod, contact), ``_linalg``
(block-tridiagonal solver), ``_stimulus`` (gel kinetics, SMP coefficients);
``section``, ``gel_tables``, ``model``, ``simulate`` are the Python holders.
"""
from .model import RomModel, StepStatus
from .section import SectionData, build_sections
from .simulate import simulate_rom

__all__ = ["RomModel", "SectionData", "StepStatus", "build_sections", "simulate_rom"]
