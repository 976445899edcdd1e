"""``simulate_rom``: run a scene through a protocol with the ROM and return a Result."""
from __future__ import annotations

import time

import numpy as np

from ..result import Result
from ..scenes.protocol import Protocol, table1
from ..scenes.scene import Scene
from .._validate import check_int
from .model import RomModel


def simulate_rom(scene: Scene, protocol: Protocol | None = None, *, elements_per_unit: int = 2,
                 equilibrium: bool = True, time_substeps: int = 12, ramp: bool = False,
                 end_zones: bool = False, on_step=None, on_substep=None, **options) -> Result:
    """Step ``scene`` through ``protocol`` (None: Table 1) with one ``RomModel`` copy.

    ``equilibrium=True`` (default, the paper's quasi-static reading): the gel is at
    once in equilibrium with each step's bath; the SMP still relaxes over each step's
    ``duration_s``. Each protocol step is split into ``time_substeps`` implicit steps of
    geometrically growing length (ratio 2: the first is duration / (2^n - 1)), so that
    the instantaneous (glassy) response to the stimulus jump at the step's start and the
    relaxation that follows are both resolved: one implicit step assumes the strain grows
    linearly over the step, which for a 1 h step at 360 K (relaxation 15 s) would leave
    ~5 % of each increment in the Maxwell branch. Further ``options`` go to ``RomModel``
    (e.g. ``tau_gel_s``, ``kernel``).
    The bending angle is that of rod 0: the angle between its tip tangent and its
    undeformed axis (+z; for a gripper finger 0's own axis, per-finger values in
    ``extras``), i.e. ``solver.result.tip_angle_deg`` of the tip tangent in the rod's
    frame. Stops at the first step that fails to converge (``converged=False``).
    ``on_step(k, model, end_zones)``, if given, is called after each converged protocol
    step k with the live model and end-zone object (None without end zones): for
    diagnostics that read state the Result does not carry; ``on_substep(model, dt)``
    after each converged sub-step of dt seconds (e.g. to drive further ``EndZones``).
    """
    protocol = table1() if protocol is None else protocol
    if not isinstance(protocol, Protocol):
        raise ValueError(f"protocol={protocol!r} must be a solver.scenes.Protocol or None")
    n_sub = check_int("time_substeps", time_substeps, 1, 240 if ramp else 60)
    fr = 2.0 ** np.arange(n_sub)
    fr = fr / fr.sum()
    t0 = time.perf_counter()
    options.setdefault("section_law", "compliant")
    model = RomModel(scene, elements_per_unit=elements_per_unit, equilibrium=equilibrium,
                     **options)
    ez = None
    if end_zones:
        from .end_zones import EndZones
        ez = EndZones(model)

    def tip_angle():
        if ez is None:
            return model.tip_position_mm()[0, 0], float(model.bending_angle_deg()[0, 0])
        pos, _, ang = ez.tip()
        return pos, ang
    nz = scene.n_zones
    hist = {k: [] for k in ("time_s", "pH", "T_K", "bending_angle_deg", "tip_position_mm",
                            "converged", "iterations", "substeps")}
    converged, message = True, ""
    pH_prev = np.full(nz, float(scene.ref_pH))
    T_prev = protocol.steps[0].T_per_zone(nz)
    F_prev = np.asarray(scene.tip_force_N, dtype=float)
    for k, st in enumerate(protocol.steps):
        F = st.tip_force_N if st.tip_force_N is not None else scene.tip_force_N
        its, subs, ok = 0, 0, True
        pH_k, T_k, F_k = st.pH_per_zone(nz), st.T_per_zone(nz), np.asarray(F, dtype=float)
        if ramp:
            a1 = np.arange(1, n_sub + 1) / n_sub
            plan = [(pH_prev + a * (pH_k - pH_prev),
                     T_prev + (a - 0.5 / n_sub) * (T_k - T_prev),
                     F_prev + a * (F_k - F_prev), st.duration_s / n_sub) for a in a1]
        else:
            plan = [(pH_k, T_k, F, st.duration_s * f) for f in fr]
        pH_prev, T_prev, F_prev = pH_k, T_k, F_k
        for pH_s, T_s, F_s, dt_s in plan:
            status = model.step(pH_s, T_s, dt_s, F_s)
            if ez is not None and status.converged[0]:
                ez.update(dt_s, model.temperatures_K()[0])
            if on_substep is not None and status.converged[0]:
                on_substep(model, dt_s)
            its += int(status.iterations[0])
            subs += int(status.substeps[0])
            if not status.converged[0]:
                ok = False
                break
        hist["time_s"].append(float(model.time_s[0]))
        hist["pH"].append(st.pH_per_zone(nz))
        hist["T_K"].append(st.T_per_zone(nz))
        tip_k, ang_k = tip_angle()
        hist["bending_angle_deg"].append(ang_k)
        hist["tip_position_mm"].append(tip_k)
        hist["converged"].append(ok)
        hist["iterations"].append(its)
        hist["substeps"].append(subs)
        if ok and on_step is not None:
            on_step(k, model, ez)
        if not ok:
            converged = False
            message = (f"step {k} (pH {st.pH}, T {st.T_K} K, {st.duration_s} s) did not "
                       f"converge after {its} iterations; the model keeps the last "
                       f"converged state")
            break
    history = {k: np.array(v) for k, v in hist.items()}
    extras = {"kernel": model.kernel, "elements_per_unit": elements_per_unit,
              "equilibrium": equilibrium, "time_substeps": n_sub, "ramp": bool(ramp),
              "section_law": model.section_law,
              "finger_bending_angle_deg": model.bending_angle_deg()[0],
              "finger_tip_position_mm": model.tip_position_mm()[0],
              "contact_force_N": model.contact_force_N()[0],
              "gel_effective_pH": model.gel_effective_pH()[0],
              "node_positions_mm": model.node_positions_mm()[0]}
    extras["end_zones"] = ez is not None
    extras["rod_tip_position_mm"] = model.tip_position_mm()[0, 0]
    extras["rod_bending_angle_deg"] = float(model.bending_angle_deg()[0, 0])
    tip_f, ang_f = tip_angle()
    cl = model.centerline_mm(0)[0]
    if ez is not None:
        cl = ez.centerline(cl)
        cl[-1] = tip_f
    return Result(model="rom", bending_angle_deg=ang_f, tip_position_mm=tip_f,
                  centerline_mm=cl,
                  wall_time_s=time.perf_counter() - t0, converged=converged,
                  message=message, history=history, extras=extras)
