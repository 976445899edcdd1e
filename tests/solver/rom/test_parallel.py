"""Multi-thread batch stepping gives the serial loop's results bit for bit."""
import numpy as np
import pytest

from solver import scenes
from solver.materials import fig3a_validation
from solver.rom import RomModel


@pytest.mark.parametrize("builder", [
    lambda: scenes.bending_block(2, 6, 0.5, gel=fig3a_validation(0.1), smp="liu",
                                 zones="segment", n_segments=2),
    lambda: scenes.curling_block(4, 1.0, Lh=2, gel=fig3a_validation(0.1), smp="liu",
                                 zones="segment", n_segments=2),
])
@pytest.mark.parametrize("law", ["confined", "compliant"])
def test_parallel_equals_serial(builder, law):
    s = builder()
    B = 20
    rng = np.random.default_rng(0)
    pH = rng.uniform(2, 8, (5, B, s.n_zones))
    T = rng.uniform(295, 360, (5, B, s.n_zones))
    out = []
    for par in (False, True):
        m = RomModel(s, batch_size=B, elements_per_unit=1, T0_K=360.0, parallel=par,
                     section_law=law)
        assert (m._n_chunks() > 1) == (par and __import__("numba").get_num_threads() > 1)
        for k in range(5):
            assert m.step(pH[k], T[k], 3600.0).ok
        out.append(m.node_positions_mm())
    np.testing.assert_array_equal(out[0], out[1])
