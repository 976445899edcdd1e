"""Checks of the structured O-grid hex meshes (solver.fem.mesh)."""
import math
import warnings

import meshio
import numpy as np
import pytest
from scipy.spatial import cKDTree

from solver.fem.mesh import (GEL, WALL, HexMesh, build_block_mesh, build_unit_mesh,
                             write_vtu)

D, H = 20.0, 10.0
# VTK hexahedron faces (outward normals)
FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                  [3, 0, 4, 7]])


def polygon_area(r, N):
    """Area of the regular N-gon inscribed in a circle of radius r."""
    return 0.5 * N * r * r * math.sin(2.0 * math.pi / N)


def frustum_volume(area_b, area_t, h):
    return h / 3.0 * (area_b + area_t + math.sqrt(area_b * area_t))


def bending_cells(Lh, Lv, d0=16.0, xi=0.5, shuffle=False):
    cells = [dict(column=i, layer=j, d_bottom_mm=d0 + i * xi, d_top_mm=d0 + i * xi)
             for i in range(Lh) for j in range(Lv)]
    if shuffle:
        cells = [cells[k] for k in np.random.default_rng(0).permutation(len(cells))]
    return cells


def face_table(mesh):
    """Unique faces (sorted node ids), their multiplicity, and one (element, face) each."""
    f = mesh.hexes[:, FACES].reshape(-1, 4)
    key = np.sort(f, axis=1)
    _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    return f[first], counts


def quad_areas(nodes, quads):
    """Areas of bilinear quads by 2x2 Gauss quadrature."""
    X = nodes[quads]                                    # (q, 4, 3)
    g = 1.0 / math.sqrt(3.0)
    area = np.zeros(len(quads))
    for a in (-g, g):
        for b in (-g, g):
            dNa = 0.25 * np.array([-(1 - b), (1 - b), (1 + b), -(1 + b)])
            dNb = 0.25 * np.array([-(1 - a), -(1 + a), (1 + a), (1 - a)])
            ta = np.einsum("k,qkc->qc", dNa, X)
            tb = np.einsum("k,qkc->qc", dNb, X)
            area += np.linalg.norm(np.cross(ta, tb), axis=1)
    return area


# ------------------------------------------------------------------------------ volumes
def test_cylinder_in_ring_volumes_exact_polygon_and_second_order():
    r, R = 8.0, 10.0
    errs_gel, errs_wall = [], []
    Ns = (16, 32, 64)
    for N in Ns:
        m = build_unit_mesh(16.0, mesh_size_mm=2.0, n_circ=N)
        v = m.element_volumes()
        vg, vw = v[m.region == GEL].sum(), v[m.region == WALL].sum()
        # exact for the polygonal geometry
        assert vg == pytest.approx(polygon_area(r, N) * H, rel=1e-12)
        assert vw == pytest.approx((polygon_area(R, N) - polygon_area(r, N)) * H, rel=1e-12)
        errs_gel.append(abs(vg / (math.pi * r * r * H) - 1.0))
        errs_wall.append(abs(vw / (math.pi * (R * R - r * r) * H) - 1.0))
    for errs in (errs_gel, errs_wall):
        assert errs[-1] < 2e-3
        orders = [math.log(errs[k] / errs[k + 1]) / math.log(Ns[k + 1] / Ns[k])
                  for k in range(len(Ns) - 1)]
        assert all(1.9 < p < 2.1 for p in orders), orders


def test_frustum_volumes_second_order():
    rb, rt, R = 7.0, 9.0, 10.0
    exact_gel = math.pi * H / 3.0 * (rb * rb + rb * rt + rt * rt)
    errs = []
    for N in (16, 32, 64):
        m = build_unit_mesh(14.0, 18.0, mesh_size_mm=2.0, n_circ=N, nz_per_layer=3)
        v = m.element_volumes()
        vg = v[m.region == GEL].sum()
        assert vg == pytest.approx(
            frustum_volume(polygon_area(rb, N), polygon_area(rt, N), H), rel=1e-12)
        vw = v[m.region == WALL].sum()
        assert vw + vg == pytest.approx(polygon_area(R, N) * H, rel=1e-12)
        errs.append(abs(vg / exact_gel - 1.0))
    orders = [math.log(errs[k] / errs[k + 1]) / math.log(2.0) for k in range(2)]
    assert all(1.9 < p < 2.1 for p in orders), orders


def test_square_frame_volumes():
    for N in (16, 32):
        m = build_unit_mesh(16.0, outer="square", mesh_size_mm=2.0, n_circ=N)
        v = m.element_volumes()
        assert v.sum() == pytest.approx(D * D * H, rel=1e-12)
        assert v[m.region == WALL].sum() == pytest.approx(
            (D * D - polygon_area(8.0, N)) * H, rel=1e-12)
    # analytic square minus circle to polygon accuracy
    m = build_unit_mesh(16.0, outer="square", mesh_size_mm=1.0)
    vw = m.element_volumes()[m.region == WALL].sum()
    assert vw == pytest.approx((D * D - math.pi * 64.0) * H, rel=2e-3)


def test_block_per_cell_gel_volumes_and_total():
    Lh, Lv = 3, 2
    cells = bending_cells(Lh, Lv, shuffle=True)
    m = build_block_mesh(cells, mesh_size_mm=2.5)
    v = m.element_volumes()
    assert v.sum() == pytest.approx(Lh * D * D * Lv * H, rel=1e-12)
    N = m.n_circ
    for n, c in enumerate(cells):
        sel = m.cell_index == n
        assert np.all(m.column[sel] == c["column"]) and np.all(m.layer[sel] == c["layer"])
        vg = v[sel & (m.region == GEL)].sum()
        assert vg == pytest.approx(polygon_area(c["d_bottom_mm"] / 2, N) * H, rel=1e-12)
        assert v[sel].sum() == pytest.approx(D * D * H, rel=1e-12)
        # cell elements sit inside the cell's box
        X = m.nodes[m.hexes[sel]]
        assert X[..., 0].min() >= c["column"] * D - D / 2 - 1e-9
        assert X[..., 0].max() <= c["column"] * D + D / 2 + 1e-9
        assert X[..., 2].min() >= c["layer"] * H - 1e-9
        assert X[..., 2].max() <= (c["layer"] + 1) * H + 1e-9


# ---------------------------------------------------------------------------- validity
CASES = {
    "ring": dict(d_bottom_mm=16.0),
    "thin_ring": dict(d_bottom_mm=19.5, mesh_size_mm=0.8),
    "frame": dict(d_bottom_mm=16.0, outer="square"),
    "frustum": dict(d_bottom_mm=12.0, d_top_mm=18.0),
    "eccentric_frustum": dict(d_bottom_mm=14.0, d_top_mm=17.0, offset_mm=(1.0, 0.5)),
    "eccentric_frame": dict(d_bottom_mm=16.0, offset_mm=(1.9, -0.5), outer="square"),
    "diagonal_eccentric_frame": dict(d_bottom_mm=16.0, offset_mm=(1.9, 1.9), outer="square"),
    "eccentric_thin_ring": dict(d_bottom_mm=18.0, offset_mm=(0.0, -0.9), mesh_size_mm=0.8),
    "corner_core_frame": dict(d_bottom_mm=4.0, offset_mm=(7.0, -7.0), outer="square"),
    "small_gel": dict(d_bottom_mm=2.0, outer="square"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_positive_corner_jacobians(name):
    kw = dict(mesh_size_mm=1.5)
    kw.update(CASES[name])
    m = build_unit_mesh(**kw)
    J = m.corner_jacobians()
    assert J.shape == (m.n_elements, 8)
    assert J.min() > 0.0
    assert m.hexes.dtype == np.int64 and m.nodes.dtype == np.float64
    assert m.region.dtype == np.int8


def test_block_jacobians_positive_curling_frustums():
    Lv = 4
    cells = [dict(column=0, layer=j, d_bottom_mm=15.0 + 0.5 * j, d_top_mm=15.5 + 0.5 * j)
             for j in range(Lv)]
    m = build_block_mesh(cells, mesh_size_mm=2.0)
    assert m.corner_jacobians().min() > 0.0
    v = m.element_volumes()
    N = m.n_circ
    want = sum(frustum_volume(polygon_area(c["d_bottom_mm"] / 2, N),
                              polygon_area(c["d_top_mm"] / 2, N), H) for c in cells)
    assert v[m.region == GEL].sum() == pytest.approx(want, rel=1e-12)


def test_vtk_node_order_bottom_face_ccw_from_above():
    m = build_unit_mesh(16.0, mesh_size_mm=2.0)
    X = m.nodes[m.hexes]
    assert np.allclose(X[:, 4:, 2] - X[:, :4, 2], X[:, 4:5, 2] - X[:, 0:1, 2])  # 4-7 above
    assert np.all(X[:, 4, 2] > X[:, 0, 2])
    b = X[:, :4, :2]
    area2 = np.sum(b[:, :, 0] * np.roll(b[:, :, 1], -1, axis=1)
                   - np.roll(b[:, :, 0], -1, axis=1) * b[:, :, 1], axis=1)
    assert area2.min() > 0.0


# ------------------------------------------------------------------------- conformity
def test_no_duplicate_nodes_and_all_nodes_used():
    m = build_block_mesh(bending_cells(3, 3), mesh_size_mm=2.5)
    pairs = cKDTree(m.nodes).query_pairs(1e-6 * D)
    assert len(pairs) == 0
    used = np.zeros(m.n_nodes, bool)
    used[m.hexes.ravel()] = True
    assert used.all()


def test_block_conforming_faces_and_boundary_area():
    Lh, Lv = 3, 3
    m = build_block_mesh(bending_cells(Lh, Lv), mesh_size_mm=2.5)
    faces, counts = face_table(m)
    assert counts.max() == 2
    bnd = faces[counts == 1]
    want = 2 * (Lh * D * D) + 2 * (Lh * D * Lv * H) + 2 * (D * Lv * H)
    assert quad_areas(m.nodes, bnd).sum() == pytest.approx(want, rel=1e-12)
    # Euler-type count: 6 m = 2 n_interior + n_boundary
    assert 6 * m.n_elements == 2 * (counts == 2).sum() + (counts == 1).sum()


def test_ring_boundary_area_polygon_exact_and_close_to_circle():
    N = 48
    m = build_unit_mesh(16.0, mesh_size_mm=2.0, n_circ=N)
    faces, counts = face_table(m)
    assert counts.max() == 2
    area = quad_areas(m.nodes, faces[counts == 1]).sum()
    R = D / 2
    side = 2 * R * math.sin(math.pi / N)
    assert area == pytest.approx(2 * polygon_area(R, N) + N * side * H, rel=1e-12)
    assert area == pytest.approx(2 * math.pi * R * R + 2 * math.pi * R * H, rel=3e-3)


def test_columns_share_x_faces():
    m = build_block_mesh(bending_cells(2, 2), mesh_size_mm=2.5)
    on_face = np.flatnonzero(np.abs(m.nodes[:, 0] - D / 2) < 1e-9)
    nz_tot = m.n_layers * m.nz_per_layer
    assert len(on_face) == (m.n_circ // 4 + 1) * (nz_tot + 1)
    for col in (0, 1):
        used = np.unique(m.hexes[m.column == col])
        assert np.isin(on_face, used).all()


def test_layers_share_nodes_gel_on_gel_wall_on_wall():
    cells = bending_cells(1, 2)
    m = build_block_mesh(cells, mesh_size_mm=2.5)
    for reg in (GEL, WALL):
        lo = np.unique(m.hexes[(m.layer == 0) & (m.region == reg)])
        hi = np.unique(m.hexes[(m.layer == 1) & (m.region == reg)])
        shared = np.intersect1d(lo, hi)
        assert len(shared) > 0
        assert np.allclose(m.nodes[shared, 2], H)


def test_gel_wall_interface_nodes_shared():
    m = build_unit_mesh(12.0, 18.0, offset_mm=(0.5, -0.3), mesh_size_mm=1.5)
    gel_nodes = np.unique(m.hexes[m.region == GEL])
    wall_nodes = np.unique(m.hexes[m.region == WALL])
    shared = np.intersect1d(gel_nodes, wall_nodes)
    np.testing.assert_array_equal(shared, m.gel_wall_interface)
    assert len(shared) == m.n_circ * (m.nz_per_layer + 1)
    p = m.nodes[shared]
    r = np.hypot(p[:, 0] - 0.5, p[:, 1] + 0.3)
    np.testing.assert_allclose(r, 6.0 + 3.0 * p[:, 2] / H, rtol=0, atol=1e-12)


def test_eccentric_core_centroid_and_wall_thickness():
    ex, ey = 1.5, -0.5
    m = build_unit_mesh(16.0, offset_mm=(ex, ey), mesh_size_mm=1.5)
    v = m.element_volumes()
    gel = m.region == GEL
    cen = (m.nodes[m.hexes[gel]].mean(axis=1) * v[gel, None]).sum(axis=0) / v[gel].sum()
    # element centroids are not exact volume centroids, but the core is symmetric
    assert cen[0] == pytest.approx(ex, abs=1e-2) and cen[1] == pytest.approx(ey, abs=1e-2)
    assert v[gel].sum() == pytest.approx(polygon_area(8.0, m.n_circ) * H, rel=1e-12)
    assert m.corner_jacobians().min() > 0.0
    # outer boundary stays centred on the unit: outer nodes at radius D/2
    rr = np.hypot(m.nodes[:, 0], m.nodes[:, 1])
    assert rr.max() == pytest.approx(D / 2, abs=1e-12)
    assert np.sum(np.isclose(rr, D / 2)) == m.n_circ * (m.nz_per_layer + 1)


# ------------------------------------------------------------------------- node sets
def test_node_sets():
    m = build_block_mesh(bending_cells(2, 2), mesh_size_mm=2.5)
    z = m.nodes[:, 2]
    np.testing.assert_array_equal(m.bottom, np.flatnonzero(z == 0.0))
    np.testing.assert_array_equal(m.top, np.flatnonzero(np.isclose(z, 2 * H)))
    assert np.isin(m.gel_surface_top, m.top).all()
    assert np.isin(m.gel_surface_bottom, m.bottom).all()
    gel_nodes = np.unique(m.hexes[m.region == GEL])
    np.testing.assert_array_equal(m.gel_surface_top, np.intersect1d(gel_nodes, m.top))
    np.testing.assert_array_equal(m.gel_surface_bottom, np.intersect1d(gel_nodes, m.bottom))


def test_counts_from_mesh_size():
    m = build_unit_mesh(18.5, mesh_size_mm=0.5)      # 0.75 mm wall
    assert m.n_circ % 4 == 0 and m.n_wall_radial >= 2
    assert m.nz_per_layer == 20
    m = build_unit_mesh(19.5, mesh_size_mm=2.0)      # 0.25 mm wall
    assert m.n_wall_radial >= 1 and m.n_circ >= 8
    m = build_unit_mesh(16.0, mesh_size_mm=1.0, n_circ=40, n_gel_radial=2,
                        n_wall_radial=3, nz_per_layer=4)
    assert (m.n_circ, m.n_gel_radial, m.n_wall_radial, m.nz_per_layer) == (40, 2, 3, 4)
    assert m.n_elements == 4 * (10 * 10 + 40 * 5)


def test_layer_interface_mismatch_takes_cell_below():
    cells = [dict(column=0, layer=0, d_bottom_mm=16.0, d_top_mm=16.0),
             dict(column=0, layer=1, d_bottom_mm=15.0, d_top_mm=15.0)]
    with pytest.warns(UserWarning, match="interface"):
        m = build_block_mesh(cells, mesh_size_mm=2.5, interface="below")
    p = m.nodes[m.gel_wall_interface]
    at = np.isclose(p[:, 2], H)
    np.testing.assert_allclose(np.hypot(p[at, 0], p[at, 1]), 8.0, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        build_block_mesh(bending_cells(1, 2), mesh_size_mm=2.5)


# --------------------------------------------------------------------------- output
def test_meshio_and_vtu_roundtrip(tmp_path):
    m = build_block_mesh(bending_cells(2, 1), mesh_size_mm=3.0)
    mm = m.to_meshio()
    assert mm.cells[0].type == "hexahedron"
    np.testing.assert_array_equal(mm.cell_data["region"][0], m.region)
    path = tmp_path / "block.vtu"
    u = m.nodes[:, 2] * 0.01
    write_vtu(m, path, point_data={"uz": u}, cell_data={"vol": m.element_volumes()})
    back = meshio.read(path)
    np.testing.assert_allclose(back.points, m.nodes)
    np.testing.assert_array_equal(back.cells_dict["hexahedron"], m.hexes)
    np.testing.assert_array_equal(back.cell_data["cell_index"][0], m.cell_index)
    np.testing.assert_allclose(back.point_data["uz"], u)
    with pytest.raises(ValueError, match="point_data"):
        write_vtu(m, path, point_data={"bad": np.zeros(3)})
    with pytest.raises(ValueError, match="cell_data"):
        m.to_meshio(cell_data={"bad": np.zeros(m.n_elements + 1)})


def test_to_skfem_volume_and_subdomains():
    from skfem import Basis, ElementHex1, Functional

    m = build_unit_mesh(16.0, outer="square", mesh_size_mm=2.5)
    sk = m.to_skfem()
    vol = Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(Basis(sk, ElementHex1()))
    assert vol == pytest.approx(D * D * H, rel=1e-12)
    assert len(sk.subdomains["gel"]) == int((m.region == GEL).sum())


def test_arrays_read_only_and_repr():
    m = build_unit_mesh(16.0, mesh_size_mm=3.0)
    assert isinstance(m, HexMesh)
    with pytest.raises(ValueError):
        m.nodes[0, 0] = 1.0
    assert "hexes" in repr(m) and len(repr(m)) < 300


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, param", [
    (dict(d_bottom_mm=0.0), "d_bottom_mm"),
    (dict(d_bottom_mm=-3.0), "d_bottom_mm"),
    (dict(d_bottom_mm=19.95), "d_bottom_mm"),
    (dict(d_bottom_mm=16.0, d_top_mm=20.0), "d_top_mm"),
    (dict(d_bottom_mm=16.0, offset_mm=(2.0, 0.0)), "d_bottom_mm"),
    (dict(d_bottom_mm=4.0, offset_mm=(9.96, 0.0)), "offset_mm"),
    (dict(d_bottom_mm=4.0, offset_mm=(7.05, 7.05)), "offset_mm"),
    (dict(d_bottom_mm=4.0, offset_mm=(1.0,)), "offset_mm"),
    (dict(d_bottom_mm=16.0, mesh_size_mm=0.0), "mesh_size_mm"),
    (dict(d_bottom_mm=16.0, mesh_size_mm=float("nan")), "mesh_size_mm"),
    (dict(d_bottom_mm=16.0, D_mm=-1.0), "D_mm"),
    (dict(d_bottom_mm=16.0, h_mm=0.0), "h_mm"),
    (dict(d_bottom_mm=16.0, outer="hex"), "outer"),
    (dict(d_bottom_mm=16.0, n_circ=10), "n_circ"),
    (dict(d_bottom_mm=16.0, n_circ=4), "n_circ"),
    (dict(d_bottom_mm=16.0, n_circ=12.5), "n_circ"),
    (dict(d_bottom_mm=16.0, n_gel_radial=0), "n_gel_radial"),
    (dict(d_bottom_mm=16.0, n_wall_radial=-1), "n_wall_radial"),
    (dict(d_bottom_mm=16.0, nz_per_layer=0), "nz_per_layer"),
    (dict(d_bottom_mm=16.0, mesh_size_mm=0.01), "mesh_size_mm"),
])
def test_bad_unit_input_names_parameter(kwargs, param):
    with pytest.raises(ValueError, match=param):
        build_unit_mesh(**kwargs)


def test_extreme_eccentricity_rejected_not_inverted():
    # fits with a 0.1 mm wall, but the structured O-grid of the core would invert
    with pytest.raises(ValueError, match="offset_mm.*inverted"):
        build_unit_mesh(2.0, offset_mm=(8.85, 8.85), outer="square", mesh_size_mm=1.0)


def test_eccentric_frame_lines_are_rays_from_gel_axis():
    c = np.array([1.5, -1.0])
    m = build_unit_mesh(16.0, offset_mm=tuple(c), outer="square", mesh_size_mm=2.0)
    p = m.nodes[m.nodes[:, 2] == 0.0][:, :2]
    # every outer node's ray from the gel axis carries the gel-circle and wall nodes
    outer = p[np.isclose(np.abs(p).max(axis=1), D / 2)]
    iface = m.nodes[m.gel_wall_interface][:, :2]
    iface = iface[np.isclose(m.nodes[m.gel_wall_interface][:, 2], 0.0)]
    d_out = (outer - c) / np.linalg.norm(outer - c, axis=1, keepdims=True)
    d_if = (iface - c) / np.linalg.norm(iface - c, axis=1, keepdims=True)
    assert len(d_out) == len(d_if) == m.n_circ
    # each interface direction matches exactly one outer direction
    assert np.allclose(np.sort(np.arctan2(d_out[:, 1], d_out[:, 0])),
                       np.sort(np.arctan2(d_if[:, 1], d_if[:, 0])), atol=1e-12)


def test_square_frame_allows_diagonal_eccentricity_circle_does_not():
    m = build_unit_mesh(4.0, offset_mm=(7.0, 7.0), outer="square", mesh_size_mm=3.0)
    assert m.corner_jacobians().min() > 0.0
    with pytest.raises(ValueError, match="d_bottom_mm"):   # radial eccentricity 9.9 mm
        build_unit_mesh(4.0, offset_mm=(7.0, 7.0), outer="circle", mesh_size_mm=3.0)


@pytest.mark.parametrize("cells, kwargs, param", [
    ([], {}, "cells"),
    ({"column": 0}, {}, "cells"),
    ([dict(column=0, layer=0, d_bottom_mm=16), dict(column=0, layer=0, d_bottom_mm=16)],
     {}, "repeats"),
    ([dict(column=0, layer=0, d_bottom_mm=16), dict(column=1, layer=1, d_bottom_mm=16)],
     {}, "missing"),
    ([dict(column=-1, layer=0, d_bottom_mm=16)], {}, "column"),
    ([dict(column=0, layer=0.5, d_bottom_mm=16)], {}, "layer"),
    ([dict(column=0, layer=0)], {}, "d_bottom_mm"),
    ([dict(column=0, layer=0, d_bottom_mm=16, D_mm=20),
      dict(column=0, layer=1, d_bottom_mm=16, D_mm=21)], {}, "D_mm"),
    (bending_cells(2, 1), dict(outer="circle"), "outer"),
])
def test_bad_block_input_names_parameter(cells, kwargs, param):
    with pytest.raises(ValueError, match=param):
        build_block_mesh(cells, mesh_size_mm=2.0, **kwargs)


def test_layer_interface_transition_for_stacked_asymmetric_frustums():
    # stacked curling frustums: top of one cell (d 17, shifted +0.5 y) sits on the
    # bottom of the next (d 16, centred): the interface takes the mean section and
    # each cell regains its own sections one element layer in
    cells = [dict(column=0, layer=j, d_bottom_mm=16.0, d_top_mm=17.0,
                  offset_bottom_mm=(0.0, 0.0), offset_top_mm=(0.0, 0.5)) for j in range(3)]
    m = build_block_mesh(cells, mesh_size_mm=1.0, nz_per_layer=5)
    assert m.corner_jacobians().min() > 0.0
    p = m.nodes[m.gel_wall_interface]
    for z, r_exp, cy in ((H, 8.25, 0.25), (H + 2.0, 8.0, 0.0), (2 * H - 2.0, 8.5, 0.5)):
        at = np.isclose(p[:, 2], z)
        assert at.any()
        np.testing.assert_allclose(np.hypot(p[at, 0], p[at, 1] - cy), r_exp, rtol=2e-2)
    # the gel volume matches the sum of the cells' frustums up to the transition layers
    v = m.element_volumes()
    frustum = math.pi * H / 3 * (8.0 ** 2 + 8.0 * 8.5 + 8.5 ** 2)
    assert v[m.region == GEL].sum() == pytest.approx(3 * frustum, rel=0.03)
    with pytest.raises(ValueError, match="nz_per_layer"):
        build_block_mesh(cells, mesh_size_mm=5.0, nz_per_layer=2)


def test_transition_layers_of_given_height():
    """``transition_mm``: the sawtooth's transition element layers are that high, the
    others share the rest of the layer."""
    cells = [dict(column=0, layer=j, d_bottom_mm=16.0, d_top_mm=17.0,
                  offset_bottom_mm=(0.0, 0.0), offset_top_mm=(0.0, 0.5)) for j in range(3)]
    for t in (1.0, 0.5, 0.25):
        m = build_block_mesh(cells, mesh_size_mm=1.0, nz_per_layer=5, transition_mm=t)
        assert m.corner_jacobians().min() > 0.0
        z = np.unique(np.round(m.nodes[:, 2], 9))
        np.testing.assert_allclose(z[:6], [0.0, t, t + (H - 2 * t) / 3,
                                           t + 2 * (H - 2 * t) / 3, H - t, H], atol=1e-9)
        p = m.nodes[m.gel_wall_interface]
        at = np.isclose(p[:, 2], H + t)               # the upper cell's own bottom section
        np.testing.assert_allclose(np.hypot(p[at, 0], p[at, 1]), 8.0, rtol=2e-2)
    with pytest.raises(ValueError, match="transition_mm"):
        build_block_mesh(cells, mesh_size_mm=1.0, nz_per_layer=5, transition_mm=4.0)
