"""Single entry point that runs either fidelity on a scene."""
from __future__ import annotations

from ._validate import check_choice
from .result import Result
from .scenes.protocol import Protocol, table1
from .scenes.scene import Scene

MODELS = ("rom", "fem")


def simulate(scene: Scene, protocol: Protocol | None = None, model: str = "rom",
             **options) -> Result:
    """Run ``scene`` through ``protocol`` (None: the paper's Table 1) with ``model``.

    ``model="rom"``: the numba reduced-order rod model (options: ``elements_per_unit``).
    ``model="fem"``: the full 3D finite-strain model (options: ``mesh_size_mm``,
    ``vtu_dir``).
    """
    if not isinstance(scene, Scene):
        raise ValueError(f"scene={scene!r} must be a solver.scenes.Scene")
    check_choice("model", model, MODELS)
    protocol = table1() if protocol is None else protocol
    if not isinstance(protocol, Protocol):
        raise ValueError(f"protocol={protocol!r} must be a solver.scenes.Protocol or None")
    if model == "rom":
        from .rom import simulate_rom
        return simulate_rom(scene, protocol, **options)
    from .fem import simulate_fem
    return simulate_fem(scene, protocol, **options)
