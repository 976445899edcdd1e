"""Cyclic-periodic layer (solver.fem.cyclic) against closed forms of prismatic bars."""
import math

import numpy as np
import pytest

from solver.fem._box import box_mesh
from solver.fem.cyclic import CyclicSolver, match_faces, rotation_vector, _expm_so3
from solver.fem.materials import SVKAdapter

B, E, NU = 10.0, 100.0, 0.3


def _prism(n, h, nz=2, stretch0=1.0):
    X, H = box_mesh(n, n, nz, B, B, h, origin=(-B / 2, -B / 2, 0.0))
    bo, to = match_faces(X, 0.0, h)
    sol = CyclicSolver(X, H, np.zeros(len(H)), {0: SVKAdapter(E, NU, stretch0=stretch0)},
                       bottom=bo, top=to, element="hex8i")
    sol.pin_bottom()
    return sol


def _step(sol, **kw):
    st = sol.solve_step(dt=1.0, loads=np.zeros((sol.n_nodes, 3)), **kw)
    assert st.converged, st.message
    return st


def test_rotation_vector_inverts_the_exponential():
    w = np.array([0.3, -1.1, 0.7])
    np.testing.assert_allclose(rotation_vector(_expm_so3(w)), w, rtol=1e-12)


def test_pure_bending_rotates_each_layer_by_M_h_over_EI():
    """Constant moment across the cut: rotation per layer M h / (E I), the cut carries
    exactly M and no force, and the pins carry nothing (the column is free)."""
    h, M = 10.0, 10.0
    sol = _prism(4, h, nz=4)
    st = _step(sol, moment_Nmm=[0.0, M, 0.0])
    assert st.iterations <= 4                      # the consistent tangent: quadratic
    rot = math.radians(sol.rotation_deg_per_layer()[1])
    assert rot == pytest.approx(M * h / (E * B ** 4 / 12), rel=1e-3)
    force, moment = sol.last_cut
    np.testing.assert_allclose(moment, [0.0, M, 0.0], atol=1e-6 * M)
    assert np.abs(force).max() < 1e-6
    assert np.abs(sol.pin_reactions()).max() < 1e-6


def test_free_swelling_and_axial_force_give_the_bar_strain():
    """A free column with an isotropic eigenstretch s0 is stress-free at chord strain
    s0 - 1; an axial force F adds F / (E A) (small-strain limit)."""
    h = 5.0
    sol = _prism(3, h, stretch0=1.02)
    _step(sol)
    assert sol.t[2] / h - 1.0 == pytest.approx(0.02, abs=1e-10)
    assert np.abs(sol.rotation_deg_per_layer()).max() < 1e-10
    sol = _prism(3, h)
    F = 1.0
    _step(sol, force_N=[0.0, 0.0, F])
    assert sol.t[2] / h - 1.0 == pytest.approx(F / (E * B * B), rel=2e-3)


def test_torsion_warps_the_faces_freely():
    """Saint-Venant torsion of a square bar: J = 0.1406 b^4 when the sections warp
    freely; sections held plane would give the polar moment b^4 / 6 (18.6 % stiffer).
    Measured J / b^4 on n x n meshes: 0.1479 / 0.1425 / 0.1414 for n = 4 / 8 / 12."""
    h, Tq = 5.0, 10.0
    sol = _prism(8, h)
    _step(sol, moment_Nmm=[0.0, 0.0, Tq])
    theta = math.radians(sol.rotation_deg_per_layer()[2])
    J = Tq * h / (E / (2 * (1 + NU)) * theta)
    assert J / B ** 4 == pytest.approx(0.1406, rel=0.02)


def test_faces_must_match():
    X, H = box_mesh(2, 2, 2, 1.0, 1.0, 1.0)
    X = X.copy()
    X[np.argmax(X[:, 2] + X[:, 0]), 0] += 0.1        # move one top node off its partner
    with pytest.raises(ValueError, match="no bottom partner"):
        match_faces(X, 0.0, 1.0)
