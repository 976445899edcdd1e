"""Full 3D finite-strain continuum FEM of unit and block geometry (mm, N, MPa)."""


def simulate_fem(scene, protocol, **options):
    """Full 3D FEM run of ``protocol`` on ``scene``; see ``solver.fem.simulate``."""
    from .simulate import simulate_fem as _run
    return _run(scene, protocol, **options)
