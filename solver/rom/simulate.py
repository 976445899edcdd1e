"""``simulate_rom``: run a scene through a protocol with the ROM and return a Result."""
from __future__ import annotations

import time

import numpy as np

from ..result import Result, tip_angle_deg
from ..scenes.protocol import Protocol, table1
from ..scenes.scene import Scene
from .model import RomModel


def simulate_rom(scene: Scene, protocol: Protocol | None = None, *, elements_per_unit: int = 2,
                 equilibrium: bool = True, **options) -> Result:
    """Step ``scene`` through ``protocol`` (None: Table 1) with one ``RomModel`` copy.

    ``equilibrium=True`` (default, the paper's quasi-static reading): the gel is at
    once in equilibrium with each step's bath; the SMP still relaxes over each step's
    ``duration_s``. Further ``options`` go to ``RomModel`` (e.g. ``tau_gel_s``, ``kernel``).
    The bending angle is that of rod 0 (finger 0 of a gripper; per-finger values in
    ``extras``). Stops at the first step that fails to converge (``converged=False``).
    """
    protocol = table1() if protocol is None else protocol
    if not isinstance(protocol, Protocol):
        raise ValueError(f"protocol={protocol!r} must be a solver.scenes.Protocol or None")
    t0 = time.perf_counter()
    model = RomModel(scene, elements_per_unit=elements_per_unit, equilibrium=equilibrium,
                     **options)
    nz = scene.n_zones
    hist = {k: [] for k in ("time_s", "pH", "T_K", "bending_angle_deg", "tip_position_mm",
                            "converged", "iterations", "substeps")}
    converged, message = True, ""
    for k, st in enumerate(protocol.steps):
        F = st.tip_force_N if st.tip_force_N is not None else scene.tip_force_N
        status = model.step(st.pH_per_zone(nz), st.T_per_zone(nz), st.duration_s, F)
        ok = bool(status.converged[0])
        hist["time_s"].append(float(model.time_s[0]))
        hist["pH"].append(st.pH_per_zone(nz))
        hist["T_K"].append(st.T_per_zone(nz))
        hist["bending_angle_deg"].append(tip_angle_deg(model.tip_tangent()[0, 0]))
        hist["tip_position_mm"].append(model.tip_position_mm()[0, 0])
        hist["converged"].append(ok)
        hist["iterations"].append(int(status.iterations[0]))
        hist["substeps"].append(int(status.substeps[0]))
        if not ok:
            converged = False
            message = (f"step {k} (pH {st.pH}, T {st.T_K} K, {st.duration_s} s) did not "
                       f"converge after {int(status.iterations[0])} iterations; state of "
                       f"step {k - 1} kept")
            break
    history = {k: np.array(v) for k, v in hist.items()}
    extras = {"kernel": model.kernel, "elements_per_unit": elements_per_unit,
              "equilibrium": equilibrium,
              "finger_bending_angle_deg": model.bending_angle_deg()[0],
              "finger_tip_position_mm": model.tip_position_mm()[0],
              "contact_force_N": model.contact_force_N()[0],
              "gel_effective_pH": model.gel_effective_pH()[0],
              "model": model}
    return Result(model="rom", bending_angle_deg=tip_angle_deg(model.tip_tangent()[0, 0]),
                  tip_position_mm=model.tip_position_mm()[0, 0],
                  centerline_mm=model.centerline_mm(0)[0],
                  wall_time_s=time.perf_counter() - t0, converged=converged,
                  message=message, history=history, extras=extras)
