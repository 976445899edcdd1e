"""Where a gel core's axial force acts in its hole: constants from the nonlinear section.

The compliant law (``_cell_law``) puts each gel fibre at the affine image mu X of its
reference position. Two effects move a core off that image, measured exactly on the
2D nonlinear section (``gps_cell``: the full model's gel and wall laws in generalized
plane strain), whose free eccentric column (16.5 mm core 0.25 mm off centre, the
curling cell's mean section) turns 0.4979 deg/layer relaxed at pH 8 (converged in its
mesh), where the 3D FEM's cyclic layer gives 0.4898 / 0.4942 at 1.5 / 1 mm
(``tests/solver/rom/test_core_shift.py``; the table of sections against the ROM:
``python -m experiments.exact_section``):

* Rollers shift. An eccentric core (or one in an unequal row) expands toward its thin
  wall: 0.0034 mm at the validation gel's hole strain 0.31 (the 3D rollers cell 0.0033);
  nonlinear, the shift per unit hole strain falls from 0.041 mm at small strain to 0.011
  (the thin wall stiffens first; an empty hole under pressure moves ~10x as far: the
  core is a solid about as stiff as the rubbery wall). Fitted per core and axis as a
  cubic in the hole strain s along the free section's pH path (``rollers_shift_fit``).
* Curvature. In a bent column the axial stress of every fibre loads its section in
  plane, sigma_zz kappa per unit volume toward the centre of curvature: the compressed
  core is pushed out, its tensioned wall in, and the core moves relative to its wall
  by its load compliance C times F_g kappa (F_g the core's own axial force): in the free
  eccentric section 0.0031 mm of its 0.0082 (``GPSCell.body_load`` False: 0.0050, the
  rotation 0.4870 against 0.4965 deg/layer, so this load alone turns it 2 % more). C
  (mm per N/mm: uniform loads on the core and the opposite on the wall, axial force
  held) from the section's tangent at the path's last state
  (``GPSCell.load_compliance``; 0.0092 at E_inf 10 MPa, 0.0101 unloaded: the prestress
  barely changes it). The kernel takes it through the wall's Prony law, so a glassy
  wall locks it.

* Neo-Hookean wall's Poisson force (``poisson_fit``). Its axial stress l ln j' / lam acts
  where the wall's in-plane area change ln j' is centred, which for a gel-filled hole is
  not the empty hole's (``wall_modes._poisson_offsets``): fitted along the same path as
  delta / tau = d0 + d1 sigma + d2 sigma^2 (d0 != 0: the filled hole's load is off-centre
  from the start), and its second moment about the core over the core's own, rho
  (``_cell_law``, "Poisson force"). The SVK wall keeps the row solve's offsets (see
  there why).

The kernel applies both shifts as the moment of the core's force relative to the wall's mean
stress (the affine fit's residual has zero area-weighted mean, so the wall moves the
other way by the core's area share): dM = sum_k (F_k - A_gk N_w / A_w) delta_k.
"""
from __future__ import annotations

import functools
import math
import warnings

import numpy as np

#: pH path of the rollers shift (from the reference pH; its hole strains are the fit's
#: range, beyond it the cubic extends linearly)
PH_PATH_END = 12.0
PH_PATH_STEPS = 12


def _measure(c):
    """``GPSCell.measure`` per core and, for the neo-Hookean wall, the Poisson-force data
    of the core (module doc, "Poisson force"): sigma = s / tau, the centroid of the
    wall's Poisson weight ln j' (the in-plane area change beyond tau^2; its axial stress
    is l ln j' / lam) minus the core's area centroid, over tau (x, y), and the weight's
    second moment about the core's centroid over the core's own (mean of x and y), rho."""
    m = c.measure()
    if c.wall_law == "svk":
        return m
    from ._wall_law import LAWS, free_tau
    tau = free_tau(float(c.z[c.ndof]), c.nu, LAWS[c.wall_law])
    U = c.U
    x = c.X + U
    F = np.eye(2) + np.einsum("mak,mai->mik", c.g, U[c.T])
    lnj = np.log(F[:, 0, 0] * F[:, 1, 1] - F[:, 0, 1] * F[:, 1, 0]) - 2.0 * math.log(tau)
    xc = x[c.T].mean(1)
    A = c.A
    wall = c.reg == 0
    # each core's wall: the wall elements of its own cell square (cell i centred at i D)
    col = np.clip(np.floor(c.X[c.T].mean(1)[:, 0] / c.D + 0.5).astype(int), 0,
                  c.n_cells - 1)
    for k, mk in enumerate(m):
        core = c.reg == 1 + k
        ww = wall & (col == k)
        cc = (A[core, None] * xc[core]).sum(0) / A[core].sum()
        w = A[ww] * lnj[ww]
        pc = (w[:, None] * xc[ww]).sum(0) / w.sum()
        Iw = (w[:, None] * (xc[ww] - cc) ** 2).sum(0) / w.sum()
        Ic = (A[core, None] * (xc[core] - cc) ** 2).sum(0) / A[core].sum()
        mk["sigma"] = mk["s"] / tau
        mk["poisson"] = (pc - cc) / tau
        mk["rho"] = float(np.mean(Iw / Ic))
    return m


#: fewest states of a truncated path the fits accept (three coefficients per cubic)
MIN_PATH_STATES = 3


def _path(cells, D, outer, nu, gel, ref_pH, E_wall_MPa, law="svk"):
    """The nonlinear section (``gps_cell``) swelling from the reference pH toward
    ``PH_PATH_END`` at zero axial force, no bending: the cell and its states. If it fails
    there and again on the way to pH 8, the states reached before pH 8 serve (a warning
    says so: the fits' range ends there and the cubics extend linearly beyond); fewer
    than MIN_PATH_STATES of them is an error."""
    from .gps_cell import GPSCell
    c = GPSCell(cells, D, outer, gel, ref_pH, E_wall_MPa, nu, N=48, n_r=3, n_disc=8,
                wall_law=law)
    try:
        path = c.path(PH_PATH_END, PH_PATH_STEPS, lam=None, k=0.0,
                      measure=lambda: _measure(c))
    except RuntimeError:
        c = GPSCell(cells, D, outer, gel, ref_pH, E_wall_MPa, nu, N=48, n_r=3, n_disc=8,
                    wall_law=law)
        path = c.path(8.0, PH_PATH_STEPS // 2, lam=None, k=0.0,
                      measure=lambda: _measure(c), partial=True)
        if c.failed_pH is not None:
            where = (f"the 2D section of the cell row (core diameter, offset x, y in mm: "
                     f"{list(cells)}; {law} wall, nu {nu}) fails to converge at pH "
                     f"{c.failed_pH:.3f}")
            if len(path) < MIN_PATH_STATES:
                raise RuntimeError(f"core_shift: {where}, after {len(path)} states; the "
                                   "compliant section law needs its core-shift constants "
                                   "(use section_law='confined' for this geometry)")
            warnings.warn(f"core_shift: {where}; its core-shift constants are fitted up "
                          f"to pH {path[-1][0]:.3f} and extended linearly beyond",
                          stacklevel=2)
    return c, path


def rollers_shift_fit(path, n_cells):
    """(Lh, 2, 3) cubic coefficients (a1, a2, a3) per core and axis of its centroid shift
    beyond the affine image, delta = a1 s + a2 s^2 + a3 s^3 (mm), s its hole strain,
    along ``_path``'s states; and (Lh, 2) the s range."""
    s = np.array([[m["s"] for m in st[3]] for st in path])            # (steps, Lh)
    d = np.array([[m["shift"] for m in st[3]] for st in path])        # (steps, Lh, 2)
    coef = np.zeros((n_cells, 2, 3))
    rng = np.zeros((n_cells, 2))
    for i in range(n_cells):
        V = np.stack([s[:, i], s[:, i] ** 2, s[:, i] ** 3], 1)
        for ax in range(2):
            coef[i, ax] = np.linalg.lstsq(V, d[:, i, ax], rcond=None)[0]
        rng[i] = (min(0.0, s[:, i].min()), s[:, i].max())
    coef[np.abs(coef) < 1e-12] = 0.0
    return coef, rng


def poisson_fit(path, n_cells):
    """(Lh, 9) per core of a neo-Hookean wall (``_measure``): its Poisson-force offset
    over tau, delta / tau = d0 + d1 sigma + d2 sigma^2 along x (3) and y (3), and
    rho - 1 = r0 + r1 sigma + r2 sigma^2 (3), least squares along ``_path``'s states."""
    out = np.zeros((n_cells, 9))
    for i in range(n_cells):
        sg = np.array([st[3][i]["sigma"] for st in path])
        d = np.array([st[3][i]["poisson"] for st in path])             # (steps, 2)
        rho = np.array([st[3][i]["rho"] for st in path])
        V = np.stack([np.ones_like(sg), sg, sg ** 2], 1)
        for ax in range(2):
            out[i, 3 * ax:3 * ax + 3] = np.linalg.lstsq(V, d[:, ax], rcond=None)[0]
        out[i, 6:9] = np.linalg.lstsq(V, rho - 1.0, rcond=None)[0]
    return out


#: columns of ``solve_constants``
N_CONST = 21


def solve_constants(cells, D, outer, nu, gel, ref_pH, E_wall_MPa, law="svk"):
    """(Lh, N_CONST) per core: the rollers shift cubic along x and y (6,
    ``rollers_shift_fit``), its fitted hole-strain range (2), and its load compliance
    (Cxx, Cxy, Cyx, Cyy) times the wall modulus (``gps_cell.GPSCell.load_compliance`` at
    the path's last state: mm per N/mm at 1 MPa); then, for the neo-Hookean wall, the
    Poisson-force offsets and second-moment ratio of ``poisson_fit`` (9; 0 for SVK)."""
    c, path = _path(cells, D, outer, nu, gel, ref_pH, E_wall_MPa, law)
    coef, rng = rollers_shift_fit(path, len(cells))
    out = np.zeros((len(cells), N_CONST))
    if law != "svk":
        out[:, 12:21] = poisson_fit(path, len(cells))
    out[:, 0:6] = coef.reshape(len(cells), 6)
    out[:, 6:8] = rng
    Ct = c.load_compliance() * E_wall_MPa
    out[:, 8:12] = Ct.reshape(len(cells), 4)
    # mirror symmetry of the row: no shift across it and no coupling (the solve's
    # triangulation leans one way, which leaves ~1e-5 mm of noise there)
    cols = {"x": [0, 1, 2, 9, 10, 12, 13, 14], "y": [3, 4, 5, 9, 10, 15, 16, 17]}
    if len(cells) == 1 and abs(cells[0][1]) < 1e-12:
        out[:, cols["x"]] = 0.0
    if all(abs(c_[2]) < 1e-12 for c_ in cells):
        out[:, cols["y"]] = 0.0
    return out


@functools.lru_cache(maxsize=1024)
def _cached(key, D, outer, nu, gel, ref_pH, E_wall_MPa, law):
    return solve_constants(key, D, outer, nu, gel, ref_pH, E_wall_MPa, law)


def core_constants(cells, D, outer, nu, gel, ref_pH, E_wall_MPa, law="svk"):
    """``solve_constants`` cached on the geometry (rounded to 1e-9 mm), materials and the
    wall's finite-strain law (``SMPParams.strain_law``)."""
    key = tuple((round(float(d), 9), round(float(ox), 9), round(float(oy), 9))
                for d, ox, oy in cells)
    return _cached(key, float(D), str(outer), float(nu), gel, float(ref_pH),
                   float(E_wall_MPa), str(law))
