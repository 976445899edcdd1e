"""Tiny structured hex8 meshes for verification (boxes, rings); VTK/C3D8 node order.

Production meshes of units and blocks come from ``solver.fem.mesh``; these helpers
exist so the solver core and its tests do not depend on it.
"""
from __future__ import annotations

import numpy as np


def _grid_hexes(nx: int, ny: int, nz: int, periodic_y: bool = False) -> np.ndarray:
    """Connectivity of an (nx, ny, nz)-cell grid whose nodes are numbered i + (nx+1)(j + NY k).

    With ``periodic_y`` the node layer j = ny is identified with j = 0 (NY = ny).
    """
    NX = nx + 1
    NY = ny if periodic_y else ny + 1
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    i, j, k = i.ravel(order="F"), j.ravel(order="F"), k.ravel(order="F")
    j1 = (j + 1) % NY if periodic_y else j + 1

    def nid(ii, jj, kk):
        return ii + NX * (jj + NY * kk)

    return np.stack([nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j1, k), nid(i, j1, k),
                     nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j1, k + 1),
                     nid(i, j1, k + 1)], axis=1).astype(np.int64)


def box_mesh(nx: int, ny: int, nz: int, Lx: float = 1.0, Ly: float = 1.0, Lz: float = 1.0,
             origin=(0.0, 0.0, 0.0)):
    """Box [0, Lx] x [0, Ly] x [0, Lz] (shifted by ``origin``) split into nx*ny*nz hexes.

    Returns ``(nodes (n, 3), hexes (m, 8))``; node (i, j, k) has id i + (nx+1)(j + (ny+1) k).
    Coordinates may also be given as arrays of grid lines via :func:`grid_mesh`.
    """
    return grid_mesh(np.linspace(0.0, Lx, nx + 1) + origin[0],
                     np.linspace(0.0, Ly, ny + 1) + origin[1],
                     np.linspace(0.0, Lz, nz + 1) + origin[2])


def grid_mesh(x, y, z):
    """Tensor-product hex mesh on the (increasing) grid lines x, y, z."""
    x, y, z = (np.asarray(a, dtype=float) for a in (x, y, z))
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    nodes = np.stack([X.ravel(order="F"), Y.ravel(order="F"), Z.ravel(order="F")], axis=1)
    return nodes, _grid_hexes(len(x) - 1, len(y) - 1, len(z) - 1)


def ring_mesh(r_in: float, r_out: float, height: float, nr: int, nth: int, nz: int,
              theta_range=None):
    """Annulus r_in..r_out extruded over z in [0, height].

    ``theta_range=None`` gives the closed ring (nth cells around); ``(t0, t1)`` gives an
    open arc. Node (i, j, k) is radius index i, angle index j, height index k.
    """
    r = np.linspace(r_in, r_out, nr + 1)
    z = np.linspace(0.0, height, nz + 1)
    closed = theta_range is None
    if closed:
        th = np.linspace(0.0, 2 * np.pi, nth + 1)[:-1]
    else:
        th = np.linspace(theta_range[0], theta_range[1], nth + 1)
    R, TH, Z = np.meshgrid(r, th, z, indexing="ij")
    R, TH, Z = R.ravel(order="F"), TH.ravel(order="F"), Z.ravel(order="F")
    nodes = np.stack([R * np.cos(TH), R * np.sin(TH), Z], axis=1)
    return nodes, _grid_hexes(nr, nth, nz, periodic_y=closed)


def nodes_where(nodes: np.ndarray, mask) -> np.ndarray:
    """Indices of nodes for which the boolean ``mask`` (array or callable(nodes)) holds."""
    m = mask(nodes) if callable(mask) else np.asarray(mask)
    return np.flatnonzero(m)
