"""Plane-strain wall modes: symmetry of the Poisson-force offsets (``_cell_law``,
"Poisson force"); their magnitude is checked against the FEM through the interior
rotation tests of test_accuracy."""
import numpy as np
import pytest

from solver.rom.wall_modes import solve_row_nonlinear


def _offset(row, sigma, i=0):
    c = solve_row_nonlinear(row, 20.0, "square", 0.35)[i]
    return np.array([c[11] * sigma + c[12] * sigma ** 2, c[13] * sigma + c[14] * sigma ** 2])


def test_centred_hole_has_no_offset():
    assert np.abs(_offset(((16.0, 0.0, 0.0),), 0.2)).max() < 1e-6


def test_eccentric_hole_offset_points_to_the_thick_wall_and_mirrors():
    up = _offset(((16.5, 0.0, 0.25),), 0.19)
    down = _offset(((16.5, 0.0, -0.25),), 0.19)
    side = _offset(((16.5, 0.25, 0.0),), 0.19)
    assert abs(up[0]) < 1e-6 and up[1] < -0.05          # thin wall at +y: shifts to -y
    np.testing.assert_allclose(down, -up, atol=1e-6)
    # the same cell turned by 90 deg (the O-grid is not exactly symmetric: ~1e-3 mm)
    assert side[0] == pytest.approx(up[1], rel=1e-3) and abs(side[1]) < 0.01 * abs(up[1])
