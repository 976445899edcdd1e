"""Reduced-order model: geometrically exact rods with fibre sections (numba kernels).

Public API:
    simulate_rom(scene, protocol=None, *, elements_per_unit=2, equilibrium=True,
                 time_substeps=12, ramp=False, end_zones=False,
                 **RomModel_options) -> solver.result.Result
    RomModel(scene, *, batch_size=1, elements_per_unit=2, equilibrium=False, ...)
        reset(indices=None), step(pH_per_zone, T_per_zone, dt_s, tip_force_N=None,
        active=None) -> StepStatus, state accessors (see ``model``)
    build_sections(scene, elements_per_unit, rule) -> SectionData (fibre arrays)

Model (design fixed by the architect, details documented per module):
* kinematics: one geometrically exact rod per column stack (whole layer section = one
  rod section), clamped at the bottom face of layer 0, free tip with an optional dead
  tip force; planar Reissner beam (``_planar``) for planar scenes, Simo-Reissner /
  Cosserat rod with quaternions (``_rod3d``) otherwise and for gripper fingers (each in
  its finger frame, penalty contact with the object, frictionless). Two-node elements,
  ``elements_per_unit`` per layer, one quadrature point each.
* sections (``section``, ``_section``): plane sections, fibre strain
  e = eps - Ky x + Kx y; SMP wall fibres (1D Prony/WLF recursion per fibre, exact
  positive rule per zone) and gel core fibres (degree-3 disc rules), frustum/eccentric
  cores interpolated in z; viscoelastic shear and torsion resultants. Two section laws
  (``RomModel(section_law=...)``):
  - 'confined' (``RomModel``'s default): laterally confined uniaxial gel law, wall
    fibres linear in the engineering strain;
  - 'compliant' (``simulate_rom``'s default; ``_cell_law``, ``wall_modes``): each gel
    fibre expands laterally against the nonlinear plane-strain response of its cell's
    wall (a per-row FE solve, cached), one lateral unknown per core condensed out,
    the wall's hoop part through the SMP's Prony law, wall fibres St Venant-Kirchhoff
    on the Green-Lagrange strain (the FEM's law). Matches the FEM's periodic
    long-column strain and curvature to ~0.5 % / ~3 %, where the confined law is 65 %
    off (``experiments/rom_vs_fem.py``).
* end zones (``end_zones``, ``simulate_rom(end_zones=...)``): the free top (gel
  bulging above / sinking into its wall) and the clamped base, as the FEM measures the
  tip (whole top face), from a shear-lag model with the cell law's tangents.
* gel (``_gel_fiber``, ``gel_tables``): s = G/J (lam0^2 lam^2 - 1) - Pi(J), J = lam0^3
  lam, relative to the swollen reference at ref_pH (nominal = Cauchy here), tabulated
  (confined law), and Pi(J, pH) tabulated in ln J (compliant law); kinetics:
  first-order relaxation of the free-swelling J toward the bath with
  tau = R^2 / D (``_stimulus``).
* solver: implicit quasi-static steps, Newton with line search and stimulus cut-back,
  trial / sub-step / committed state separated; B independent copies per call.
"""
# stale numba caches across modules are cleared by solver._numba_cache (solver/__init__)

from .model import RomModel, StepStatus  # noqa: E402
from .section import SectionData, build_sections  # noqa: E402
from .simulate import simulate_rom  # noqa: E402

__all__ = ["RomModel", "SectionData", "StepStatus", "build_sections", "simulate_rom"]
