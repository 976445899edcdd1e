"""Scene builders: geometry follows the paper's equations and bad input is refused."""
import math

import numpy as np
import pytest

from solver import scenes


def test_bending_block_diameters_follow_eq16():
    s = scenes.bending_block(Lh=3, Lv=4, xi_t_mm=0.5)
    assert s.n_cells == 12 and s.Lh == 3 and s.Lv == 4 and s.plane == "xz"
    d = {(c.column, c.layer): c.d_bottom_mm for c in s.cells}
    for j in range(4):
        assert d[(1, j)] - d[(0, j)] == pytest.approx(0.5)
        assert d[(2, j)] - d[(1, j)] == pytest.approx(0.5)
    assert s.length_mm == pytest.approx(40.0)
    assert s.n_zones == 4            # default: one zone per layer


def test_curling_block_frustums_follow_eq17():
    s = scenes.curling_block(Lv=5, xi_d_mm=0.8)
    for c in s.cells:
        assert c.d_top_mm - c.d_bottom_mm == pytest.approx(0.8)
        # back generatrix vertical: -y edge at the same place on both faces
        assert c.offset_top_mm[1] - 0.5 * c.d_top_mm + 0.5 * c.d_bottom_mm == pytest.approx(0.0)


def test_s_shape_reverses_upper_half():
    s = scenes.s_shape(Lv=6, xi_d_mm=1.0)
    signs = [math.copysign(1, c.offset_top_mm[1]) for c in s.cells]
    assert signs == [1, 1, 1, -1, -1, -1]


def test_gripper_fingers_point_down_and_curl_inward():
    s = scenes.gripper(n_fingers=3, Lv=6)
    assert len(s.fingers) == 3 and s.obj is not None
    for f in s.fingers:
        R = np.array(f.rotation)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R[:, 2], [0, 0, -1])
        # local +y points away from the axis
        assert np.dot(R[:, 1], np.array(f.base_mm)) > 0


@pytest.mark.parametrize("call,name", [
    (lambda: scenes.bending_block(Lh=0), "Lh"),
    (lambda: scenes.bending_block(Lv=2.5), "Lv"),
    (lambda: scenes.bending_block(Lh=3, xi_t_mm=2.0), "d0_mm"),
    (lambda: scenes.bending_block(xi_t_mm=-0.1), "xi_t_mm"),
    (lambda: scenes.unit(d_mm=19.9), "d_mm"),
    (lambda: scenes.unit(d_mm=-1.0), "d_mm"),
    (lambda: scenes.unit(d_mm=17, offset_mm=(1.5, 0)), "d_mm"),
    (lambda: scenes.unit(D_mm=0.0), "D_mm"),
    (lambda: scenes.curling_block(Lv=10, xi_d_mm=float("nan")), "xi_d_mm"),
    (lambda: scenes.gripper(n_fingers=5), "n_fingers"),
    (lambda: scenes.gripper(object_radius_mm=35.0), "object_radius_mm"),
    (lambda: scenes.bending_block(zones="pixel"), "zones"),
    (lambda: scenes.bending_block(smp="steel"), "steel"),
])
def test_bad_input_is_refused_with_the_parameter_named(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_protocol_table1_and_validation():
    p = scenes.table1()
    assert [s.pH for s in p.steps] == [3, 4, 5, 6, 7, 8, 8]
    assert [s.T_K for s in p.steps] == [360] * 6 + [295]
    st = scenes.Step(pH=(2.0, 8.0), T_K=360.0)
    np.testing.assert_array_equal(st.pH_per_zone(2), [2.0, 8.0])
    with pytest.raises(ValueError, match="pH"):
        st.pH_per_zone(3)
    with pytest.raises(ValueError, match="pH"):
        scenes.Step(pH=15.0, T_K=300.0).pH_per_zone(1)
    with pytest.raises(ValueError, match="duration_s"):
        scenes.Protocol((scenes.Step(pH=2.0, T_K=300.0, duration_s=-1.0),))
