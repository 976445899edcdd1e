"""ROM against the converged full model with one column actuated (the envs' control
mode; tests/data/fem_column_reference.json, ``python -m experiments.column_actuation
--write-reference``).

The reference stores its protocol (``experiments.column_actuation.one_column``): column
``column`` of the block goes from pH 2 to 8 at 360 K with the others at pH 2, is cooled
to 295 K ("actuated", after step 7), then every column returns to pH 2 at 295 K
("unload", after step 8). The FEM values are the reference mesh's corrected for its
time steps (``angle_deg_converged``); the ROM runs as in test_accuracy.py. Targets as
there: angle within 3 % of the FEM's, tip within 3 % of the FEM's tip displacement.
"""
from __future__ import annotations

import functools
import json
from pathlib import Path

import pytest

from solver.materials import fig3a_validation
from solver.scenes import Protocol, Step

from ._fem_compare import assert_matches_fem, case_params, make_scene as _make_scene

REF_PATH = Path(__file__).resolve().parents[2] / "data" / "fem_column_reference.json"
REGEN = "python -m experiments.column_actuation --write-reference"
REF = json.loads(REF_PATH.read_text())       # checked in; a missing file fails collection
GEL = fig3a_validation(0.10)
ANGLE_TOL, TIP_TOL = 0.03, 0.03
ROM_SUBSTEPS = 24
STATES = {"actuated": 6, "unload": 7}

#: (case, state, quantity) -> measured relative error (``python -m
#: experiments.column_actuation`` prints them). Why: on the 4-layer blocks the ROM's tip
#: lies 0.23-0.33 mm too far along the bending direction (of 3.2-3.9 mm; 0.6-0.8 % of
#: the length) while its face angle is within 1.0-2.5 %. The FEM's section centroids
#: follow the rod to 0.05 mm up to the top layer and fall behind it there, where the
#: columns' lateral displacements spread apart (consistent with the actuated cell
#: widening toward its free top): a free-top effect the end zones (axial face offsets)
#: do not carry (``experiments/column_actuation.py``). The miss shrinks with the length:
#: 2.4-2.6 % on 2 x 8, 2.1-2.2 % on Curl-v0's 2 x 10 curling block, 1.4 % on Bend-v0's
#: 2 x 20 block.
KNOWN_MISSES = {
    ("B2x4t05c0", "actuated", "tip"): 0.073,
    ("B2x4t05c0", "unload", "tip"): 0.072,
    ("B2x4t05c1", "actuated", "tip"): 0.077,
    ("B2x4t05c1", "unload", "tip"): 0.076,
    ("C2x4d1c0", "actuated", "tip"): 0.084,
    ("C2x4d1c0", "unload", "tip"): 0.083,
}


def make_scene(spec):
    return _make_scene(spec, GEL, REF["smp"], zones="column")


def protocol(entry):
    """The reference's protocol (its steps: pH per zone = column, T, duration)."""
    return Protocol(tuple(Step(pH=tuple(st["pH"]), T_K=st["T_K"], duration_s=st["duration_s"])
                          for st in entry["protocol"]))


@functools.lru_cache(maxsize=None)
def rom_history(case):
    from solver.rom import simulate_rom
    e = REF["cases"][case]
    sc = make_scene(e["spec"])
    r = simulate_rom(sc, protocol(e), ramp=True, time_substeps=ROM_SUBSTEPS, end_zones=True)
    assert r.converged, r.message
    return sc, r.history


@pytest.mark.parametrize("case", ["B2x20t05c0", "C2x10d1c0"])
def test_the_reference_has_the_envs_blocks(case):
    """Bend-v0's block (2 x 20, xi_t 0.5) and Curl-v0's (2 x 10 curling, xi_d 1, xi_t
    0.5) are among the cases, time-converged."""
    e = REF["cases"].get(case)
    assert e is not None, f"{case} missing from {REF_PATH}: {REGEN}"
    assert all("angle_deg_converged" in e[s] for s in STATES)


def _params():
    return case_params(REF["cases"], STATES, KNOWN_MISSES, {"angle": ANGLE_TOL, "tip": TIP_TOL},
                       "experiments/column_actuation.py")


@pytest.mark.parametrize("case,state,qty", _params())
def test_rom_matches_fem_with_one_column_actuated(case, state, qty):
    sc, h = rom_history(case)
    assert_matches_fem(sc, h, STATES[state], REF["cases"][case][state], qty, ANGLE_TOL, TIP_TOL,
                       REGEN)
