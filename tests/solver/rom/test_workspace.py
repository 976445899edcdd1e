"""The kernels' persistent work buffers (``solver.rom._workspace``) give the results of a
fresh zero buffer every call, bit for bit: nothing is read before it is written within a
call except entries that stay zero."""
import numpy as np
import pytest

from solver import scenes
from solver.materials import fig3a_validation
from solver.rom import RomModel

VAL = fig3a_validation(0.1)

STATE = ("_e", "_h", "_g", "_hs", "_sr", "_cq", "_cqh", "_pH", "_T", "_F", "_t")


@pytest.mark.parametrize("builder,kernel", [
    (lambda: scenes.bending_block(2, 4, 0.5, gel=VAL, smp="liu", zones="column"), "planar"),
    (lambda: scenes.curling_block(3, 1.0, Lh=2, gel=VAL, smp="liu"), "3d"),
    (lambda: scenes.gripper(2, Lv=3, gel=VAL, smp="liu"), "3d"),
])
@pytest.mark.parametrize("law", ["confined", "compliant"])
def test_persistent_buffers_equal_fresh_ones(builder, kernel, law):
    sc = builder()
    B = 2
    rng = np.random.default_rng(1)
    models = [RomModel(sc, batch_size=B, elements_per_unit=1, kernel=kernel, section_law=law,
                       tau_gel_s=600.0, max_iterations=3, max_cutbacks=1) for _ in range(2)]
    fresh = models[1]
    statuses = [[], []]
    for k in range(8):
        # harsh steps now and then, so that cut-backs and failed steps leave their
        # partial results in the persistent buffers
        harsh = k % 3 == 2
        pH = np.where(rng.random((B, sc.n_zones)) < 0.5, 1.0, 12.0) if harsh else \
            rng.uniform(2, 8, (B, sc.n_zones))
        T = rng.choice([295.0, 360.0], (B, sc.n_zones))
        dt = 1e6 if harsh else 600.0
        for i, m in enumerate(models):
            if m is fresh:          # an empty buffer: the kernel allocates a zero one
                m._wrow, m._irow = np.zeros(0), np.zeros(0, dtype=np.int64)
            st = m.step(pH, T, dt)
            statuses[i].append((st.converged.copy(), st.iterations.copy()))
    assert any(not c.all() for c, _ in statuses[0]) or any(
        (it > 1).any() for _, it in statuses[0])          # the harsh steps did bite
    for (c0, i0), (c1, i1) in zip(*statuses):
        np.testing.assert_array_equal(c0, c1)
        np.testing.assert_array_equal(i0, i1)
    names = STATE + (("_Q",) if kernel == "planar" else ("_X", "_q", "_fc"))
    for nm in names:
        np.testing.assert_array_equal(getattr(models[0], nm), getattr(fresh, nm), err_msg=nm)
    assert np.abs(models[0].node_positions_mm()).max() > 0.0
    assert np.any(models[0]._wrow != 0.0)        # the buffer did persist between calls
