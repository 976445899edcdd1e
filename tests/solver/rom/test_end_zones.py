"""The ROM's end zones (solver/rom/end_zones.py): their relief modulus and step size."""
import numpy as np
import pytest

from solver import scenes
from solver.materials import fig3a_validation
from solver.rom import simulate_rom

GEL = fig3a_validation(0.10)


def _block():
    return scenes.bending_block(2, 2, 1.0, gel=GEL, smp="liu")


def test_relief_tangent_at_the_steps_modulus_is_the_kernels():
    """The relief tangent re-solves each core's lateral state with another hoop modulus,
    keeping its hoop stress; at the step's own algorithmic modulus it must give back the
    kernel's condensed tangent (so the split of the hoop stress is right)."""
    seen = []

    def on_step(k, m, ez):
        if k not in (2, 6, 7):     # swelling (rubbery), locked after Table 1, unloaded
            return
        T = m.temperatures_K()[0]
        dt = 3600.0 / 12                   # the last sub-step of the ramped reading
        decay, gE, Eeff = ez._prony(dt, T)
        Et = ez._smp.E_inf_MPa + gE.sum(axis=1)
        gel = m.sec.pt_wg > 0
        top_base = np.zeros_like(gel)
        for k2 in (0, 1):
            for c in ez.cols[k2]["per"]:
                top_base[c["gel"]] = True
        sel = gel & top_base
        got = ez._relief_tangents(Et)[sel]
        ref = m._cq[0][sel, 5]
        np.testing.assert_allclose(got, ref, rtol=1e-7)
        # and the relaxed one differs where the wall is rubbery (Et >> E_eff at 360 K)
        seen.append((k, float(np.max(np.abs(ez._relief_tangents(Eeff)[sel] / ref - 1.0)))))

    r = simulate_rom(_block(), scenes.lock_and_unload(), ramp=True, time_substeps=12,
                     end_zones=True, on_step=on_step)
    assert r.converged
    d = dict(seen)
    assert d[2] > 0.005, d          # rubbery: the relief modulus is not the step's
    assert d[6] < 1e-4 and d[7] < 1e-4, d   # glassy: E_eff(295 K) ~ E_inf + E_1, the same


@pytest.mark.parametrize("state", [6, 7])
def test_face_angle_does_not_depend_on_the_substep_count(state):
    """With the step's algorithmic modulus in the relief the 2 x 2 block's face moved by
    0.13 % (Table 1) and 0.27 % (unloaded) of its angle from 24 to 48 sub-steps (now
    0.0 / 0.04 %)."""
    a = [simulate_rom(_block(), scenes.lock_and_unload(), ramp=True, time_substeps=n,
                      end_zones=True).history["bending_angle_deg"][state] for n in (24, 48)]
    assert abs(a[1] / a[0] - 1.0) < 1e-3, a
