"""End zones of a ROM block: the free top and the clamped base (post-processing).

Plane sections hold away from the ends. The full model (``solver.fem``) shows two end
effects that a plane-section rod cannot have, and its tip is the reference-area
centroid and least-squares plane of the whole top face (gel and wall):

* free top: the gel core pushes its wall up through the interface shear only; at the
  free face both are traction free, so near the top the self-equilibrated pair
  (gel compressed by N*, wall pulled by N*) decays and the gel top rises above the rod
  section while the wall top stays below it (pH 8: gel +1.5 mm, wall -1 mm on a 16 mm
  core). After locking and unloading at pH 2 the gel pulls back into the locked wall
  and its top sinks: most of the FEM's "unloading" is this.
* clamped base: the clamp holds the gel laterally at z = 0, so near the base the core
  pushes axially like the laterally confined law: a small extra elongation per column
  (where the columns differ, a local warp that does not rotate the rod: "Base" below).

Model (one per column i of the top / base element, linear shear lag with the cell law's
own tangents, updated after every committed step; the wall parts go through the SMP's
Prony law, so a glassy wall locks what it holds and a rubbery one relaxes):
  top:  gel and wall as two axial bars EA_g, EA_w tied by an interface shear stiffness
        k_s = BETA_TOP G_eff (G_eff = G / J^(1/3), the swollen gel's shear modulus) per
        unit length; over a column of length L clamped at the base the gel top moves by
        delta_g = N* f / EA_g and the wall top by delta_w = -N* f / EA_w relative to the
        rod, f = l tanh(L / l), l = (k_s (1/EA_g + 1/EA_w))^(-1/2) (EA_w with the SMP's
        effective modulus E_eff(T); EA_g with the section's gel modulus, "Relief
        modulus" below). The gel part is integrated with its tangent
        (d delta_g = dN* f / EA_g), the wall part as a Prony "fibre" loaded by the
        stress -N* f / A_w.
  base: extra elongation u_b of a Prony fibre (plus the gel's tangent) loaded by
        BETA_BASE R (N_g - N_conf) / A, N_conf the gel force of the laterally held core
        (the ``confined`` law at the same fibre stretch), A the cell area.
The top face offsets (gel region delta_g, wall region delta_w of every column) shift the
tip centroid and tilt the face normal by their least-squares slope (second moment of
the whole section); the base offsets' area-weighted mean translates the rod. The wall's
offset tilts the face about the hole centre, not about the wall's own centroid: the gel
sheds its force into the wall through the interface all around its perimeter, so a
wall sector's pull-down goes inversely with its thickness and the sectors' area-weighted
first moment is the perimeter's, centred on the hole. For a centred hole both are the
cell centre (bending blocks unchanged); for the eccentric curling core the thin side is
pulled down most, so the wall top tilts against the bending (FEM, 1 x 4 curling column
at pH 8: wall top 0.72 deg below the ROM's rod; a uniform offset about the wall's
centroid had it 1.2 deg above, and the face angle 75 % high, now 2 %).
The FEM fits the face plane to the *deformed* nodes, which the cores have pushed out
laterally (the FEM's top face: dx/dX = 1.19 after Table 1, 1.18 unloaded, B2x4; the
ROM's top element mu = 1.16), so an offset pattern tilts it by its reference slope over
that lateral stretch; the ROM divides its slopes by the mu of its own deformed lever
arms (``_cell_law``). Measured (48 sub-steps, against the uniform 3 mm FEM meshes of the
time; the gel-refined references now in use are in the README), angle
errors after Table 1 / after unloading, without -> with it: B2x2 +7.7 / -12.6 -> +6.4 /
+5.8 %, B2x4 +3.7 / -8.6 -> +3.1 / -2.3 %, B2x8 +2.9 / -2.4 -> +2.5 / +0.3 %, xi_t 0.5
+6.3 / -9.3 -> +5.6 / -2.7 %, curling column +5.6 / -23.8 -> +4.1 / -7.6 %. Single
columns (no tilt) and the fitted constants are unchanged.

Base (session 11): the columns' different base offsets do not rotate the rod. The FEM's
section planes (``python -m experiments.end_zone_planes``, reference meshes, after Table
1) leave the rod by +0.024 / +0.023 / +0.011 deg at z = 2.5 mm on the 2 x 4 / 2 x 8 /
xi_t 0.5 blocks and are back on it by z = 10 mm (within 0.001-0.004 deg): the clamp's
differential push is a local warp that the frame takes back within a layer. The rigid
rotation this model applied until then (+0.019 / +0.019 / +0.009 deg) carried to the
face; without it the angle errors after Table 1 / after unloading (24 sub-steps) went
B2x2 +11.1 / +15.7 -> +8.3 / +9.3 %, B2x4 +4.7 / -0.1 -> +3.3 / -1.9 %, B2x8 +4.2 / +2.1
-> +3.5 / +1.3 %, xi_t 0.5 +7.2 / -0.6 -> +5.8 / -2.5 % (``python -m
experiments.end_zone_variants``; single columns and the curling column are unchanged).

Relief modulus (session 11): the gel bar's modulus is the section's, EA_g = E_bar A_g
with E_bar the top element's condensed gel tangents summed over its columns per unit of
their gel area, not each column's own. The FEM's gel tops rise in proportion to their
axial stress N* / A_g under a common modulus: after Table 1 the 17 mm core's top over the
16 mm core's is 0.955 (2 x 4 block) against a stress ratio of 0.959, 0.979 against 0.983
(xi_t 0.5), 0.936 against 0.959 (2 x 8); with each column's own tangent the bars put
them level (ratio 0.99, ``experiments/end_zone_regions.py``). That tangent falls with
the core (8.95 / 8.67 / 8.39 MPa for 15 / 16 / 17 mm) because a thinner wall lets the
interior core expand more, a section property the free top's relief does not share; it
made two thirds of the blocks' excess tilt (session 10). Angle errors after Table 1 /
after unloading (24 sub-steps): B2x2 +8.3 / +9.3 -> +3.9 / +9.7 %, B2x4 +3.3 / -1.9 ->
+0.9 / -2.4 %, B2x8 +3.5 / +1.3 -> +2.2 / +1.1 %, xi_t 0.5 +5.8 / -2.5 -> +3.2 / -3.0 %
(``python -m experiments.end_zone_variants``, variant ``column-tangent`` the model
before); with the neo-Hookean SMP law the same change lowers every block's Table 1
error by 0.4-2.3 points and moves the unloaded ones by +0.1-1.3. Single columns are
unchanged, so their FEM compliances, flat in the core size (gel top per unit N* / A_g:
1.03 / 1.04 / 0.99 mm/MPa) where the bars' grow (1.18 / 1.25 / 1.33), stay unfollowed.

Step size (session 12): the relief modulus above (and the base's gel tangent) is the
condensed gel tangent of the wall's hoop restraint at E_eff(T), the modulus the wall bar
uses, not the kernel's tangent of the step (``_relief_tangents``). The kernel's
condensed tangent carries the step's algorithmic wall modulus E_inf + sum_b gE_b, which grows as the step shrinks (at
360 K 86 / 162 / 564 MPa for 300 / 150 / 37.5 s steps, against E_eff 39.6): it made the
end zones depend on the sub-step count, first order in it (2 x 2 block, error after
unloading +9.7 / +10.8 / +11.2 % at 24 / 48 / 96 sub-steps, its limit ~+11.7 %). The
condensed tangent itself moves little with the hoop modulus (1.2 % while swelling at
360 K, nothing when glassy), but the bars' net compliance c_g - c_w is a difference of
near-equal terms. The gel's offset is also integrated by the trapezoidal rule over each
step (with the step's end tangent alone the 2 x 2 block's unloaded face is 0.3198 /
0.3256 deg at 24 / 96 sub-steps, with the rule 0.3274 / 0.3276). The end zones' angles
now move by < 0.07 % of the angle from 24 to 96 sub-steps.
Against the FEM's references, now corrected for their own time steps
(``experiments/rom_vs_fem.py``, TIME_SPLITS), angle errors after Table 1 / after
unloading at 24 sub-steps, step tangent -> E_eff: B2x2 +3.4 / +11.0 -> +4.0 / +12.4 %,
B2x4 +0.5 / -2.4 -> +0.8 / -1.9 %, B2x8 +1.8 / +0.8 -> +1.9 / +1.0 %, xi_t 0.5 +2.7 /
-3.0 -> +3.1 / -2.5 %, curling column +9.7 / +2.0 -> +10.4 / +3.2 %
(``python -m experiments.end_zone_variants``, its docstring table): the stiffer hoop
scored better, but it is not a modulus of the process (an hour-long ramp at 360 K,
where the wall relaxes in 15 s).

BETA_TOP and BETA_BASE are the two constants of this model, fitted to the FEM's single
columns (bending_block(1, Lv) with Lv = 2, 4, 8: 16 mm cores in 20 mm frames, validation
gel Nv 0.1, liu SMP; tip z after Table 1 and after unloading, 1.5 mm mesh, corrected
for the FEM's time steps since session 12): with (6.0, 0.2) all six are within 1.7 % of
the FEM's tip displacement (``python -m experiments.end_zone_fit``; the grid's next best,
(6, 0.1), 1.9 %). The gel-top minus
wall-top split they imply is too large: 1 x 4 column 3.04 / 0.60 mm after Table 1 /
unloaded against the FEM's 2.58 / 0.22, and no (BETA_TOP, BETA_BASE) fits it (a scan
over 4-10 x 0-0.4: at BETA_TOP 10 the unloaded split is still 0.47 mm, with the pH 8
one already below the FEM's and the tips 4-14 % off), so the shear-lag bars miss the
split's physics rather than its constants. Everything else (two-column bending,
curling, the angles) is a check (``experiments/rom_vs_fem.py``). Physically k_s = 6
G_eff gives l ~ 9 mm ~ R; the classical parabolic shear-lag profile would give
k_s = 8 pi G (it assumes l >> R).
They are not calibrated for other wall/core ratios or gels: there the model is an
estimate. Nor for the neo-Hookean SMP law (``SMPParams.strain_law``; a warning says so):
against its FEM no (BETA_TOP, BETA_BASE) puts the three single columns within 3 %
(``python -m experiments.end_zone_fit --smp-law neo_hookean``, 2-10 x 0-0.4: best (4, 0)
with 8.5 %; for svk the same script gives (6, 0.2) with 1.1 %).

What the bars miss, measured region by region (``experiments/end_zone_regions.py``: the
FEM's gel-region and wall-region mean top z per column against the ROM's rod plane;
offsets x area / N* as compliances): after Table 1 (rubbery wall) the FEM's compliances
do not grow with the core (gel 1.03 / 1.04 / 0.99, wall 0.87 / 0.85 / 0.83 for 15 / 16 /
17 mm cores) while the bars' grow with its radius (1.18 / 1.25 / 1.33 and 0.96 / 1.01 /
1.05 since session 12, 1.16 / 1.23 / 1.30 and 0.97 / 1.02 / 1.06 before): the relief
length is the cell's, not the core's. On unloading (glassy wall) the gel's sink
compliance scales with the core in both (FEM 1.41 / 1.56 / 1.71, ROM 1.48 / 1.61 /
1.74; before 1.50 / 1.62 / 1.75). The block figures that follow are session 9's, with the rod plane read
at each region's deformed x (before, at the columns' reference x i D, the rod's tilt
times the frame's lateral spread, ~0.045 mm per column on the 2 x 4 block, had entered
the offsets and doubled the pattern term below). On the 2 x 4 block after Table 1 the
FEM's wall tops are -1.06 / -1.18 mm (16 / 17 mm cores), its gel tops +1.34 / +1.28,
where the per-column bars put the walls 0.40 mm apart (-1.35 / -1.75) and the gels
+1.62 / +1.63; the tilt formula fed with the FEM's own region means gives 1.531 / 1.103
deg against the FEM's face 1.405 / 1.000 after Table 1 / unloading, so the face also
depends on the pattern inside the regions (outer walls lower than the shared one, gel
domes riding on their rims). That pattern term (formula with the FEM's means minus the
FEM's face) is locked through unloading: +0.13 / +0.10 deg (2 x 4), +0.07 / +0.05 (xi_t
0.5), +0.14 / +0.11 (2 x 8), curling column +0.16 / +0.01. A faithful face needs it: a
linear 3D boundary layer (``experiments/end_zone_linear3d.py``) gets the wall top's
tilt within 0.04-0.08 deg but only part of the pattern term (+0.09 of the 2 x 4 block's,
against the old reading's +0.26).

Since session 9's section law (the interiors within 0.2-1.6 % of the FEM's cyclic layer,
``_cell_law``) the rod alone is within -0.8 / +1.3 % of the 2 x 4 / 2 x 8 blocks' FEM
faces after Table 1 (+3.1 % for the 1 x 4 curling column), and this model's tilt there,
+0.077 deg (+0.136 curling), is the miss. The FEM's section planes follow the rod up to
the top layer's middle (2 x 4, 3 mm, actuated: 0.347 / 0.674 / 1.029 / 1.225 deg at z =
10 / 20 / 30 / 35 mm against the rod's ~0.34 / 0.68 / 1.02 / 1.19), and its face is
+0.03 deg over the rod there, whose lateral stretch (1.19) the least-squares plane in
deformed coordinates divides out (the plane fitted on reference x: 1.666 deg, on the
affine image 1.398, the non-affine lateral part -0.02). This model's unloading drop
matches (-0.35 to -0.39 deg against the FEM's -0.37 to -0.44; curling -0.85 against
-0.87). The tilt comes from the columns' mean offsets alone (a gel / wall split that
keeps each column's mean leaves it unchanged).

Session 10, where the +0.077 deg comes from (``python -m experiments.end_zone_planes``,
the reference meshes; ``experiments.end_zone_variants`` for the candidate changes):

* The FEM's section planes against the rod (2 x 4 after Table 1): +0.024 deg at z = 2.5
  mm, back to ~0 by z = 12.5 (this model's base rotation then: +0.019, rigid), within -0.010 /
  +0.003 up to z = 30, then +0.026 / +0.034 at z = 35 / 37.5 and +0.011 at the face. After
  unloading the planes fall below the rod over the top 15 mm (-0.05 / -0.10 / -0.20 /
  -0.39 deg at z = 25 / 30 / 35 / 40): the locked gel's sink reaches a layer and a half
  down. The 2 x 2 block: +0.025 to +0.040 from z = 2.5 up, +0.002 at the face (this
  model: +0.019 base, +0.060 top).
* The face estimator is not the cause: the FEM's principal-axis plane and this model's
  first-moment slope agree in the rod frame (in the scene frame a regression slope is
  1.3 % lower after Table 1: the gel bulge's z-scatter over the lateral spread, 0.013).
* The top's excess is the bars' per-column net compliance c_g - c_w growing with the core
  (0.19 / 0.21 / 0.24 for 15 / 16 / 17 mm; the FEM's single columns 0.16 / 0.18 / 0.16):
  two thirds of the 2 x 4 block's top tilt is N* times that growth, a third the columns'
  N* difference. The growth is the gel's tangent falling with the core (8.95 / 8.67 /
  8.39 MPa), amplified by c_g - c_w being a difference of near-equal compliances. Taking
  the wall's step modulus in the relief length (relaxed 10 MPa when hot) makes l the
  same for all three cores (8.45 / 8.49 / 8.46 mm) and c_w the FEM's (0.85), but leaves
  that growth and worsens every block (2 x 4 +5.9 % after Table 1). Sharing the gel
  relief compliance across the columns while the wall is soft puts the 2 x 4 / 2 x 8
  blocks at +2.6 / +3.1 % after Table 1 but -2.9 / +0.9 % unloaded (now -0.1 / +2.1):
  the bars' unloading drop is 17 % too large (-0.46 deg against the FEM's -0.39; the
  single curling column's is right), and it compensates the excess at pH 8.
* A scalar anti-plane shear lag on the true section (``experiments/end_zone_antiplane``:
  E w_zz + div(G grad w) = 0 on the hexes, relief tractions at the top, no fitted
  constant) has the FEM's trends with the core (rubbery c_g flat, glassy sink growing) at
  half its magnitude, but tilts the 2 x 4 face +0.040 deg (~+0.08 at the FEM's magnitude,
  more than the bars' +0.055): the FEM's smaller tilt needs the Poisson
  coupling, which the linear 3D solve of ``experiments/end_zone_linear3d`` has (+0.010
  against the FEM's +0.011-0.018 after Table 1, but -0.30 against -0.39 on unloading).
* The curling column's face (1.952 deg) tilts far more than its gel-only (0.778) or its
  wall-only top plane (1.102): it is the gel-over-wall step (2.7 mm) seen across the
  frustum's 0.5 mm offset core, a mixing of large terms the region means do not carry.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from ..materials import _smp_kernels as _smpk
from . import _planar, _section
from ._cell_law import gel_cell_point, lateral_stretch
from ._wall_law import LAWS, fibre_many, tau_many
from .gel_tables import confined_stress

BETA_TOP = 6.0
BETA_BASE = 0.2


class EndZones:
    """End-zone state of copy 0 of a ``RomModel`` (compliant law, rod 0, no fingers)."""

    def __init__(self, model, beta_top: float | None = None, beta_base: float | None = None):
        if model.section_law != "compliant":
            raise ValueError("end zones need section_law='compliant'")
        if model.scene.fingers:
            raise ValueError("end zones: gripper fingers are not supported")
        self.m = model
        if model.smp.strain_law != "svk":
            warnings.warn(f"end zones: BETA_TOP / BETA_BASE are fitted for the SMP strain law "
                          f"'svk', not {model.smp.strain_law!r} (solver/rom/end_zones.py)",
                          stacklevel=2)
        sc, s = model.scene, model.sec
        self.beta_top = float(BETA_TOP if beta_top is None else beta_top)
        self.beta_base = float(BETA_BASE if beta_base is None else beta_base)
        self.L = sc.length_mm
        self.planar = model.kernel == "planar"
        self.g_top, self.g_base = s.n_el - 1, 0
        Lh = sc.Lh
        D = sc.D_mm
        circle = sc.outer == "circle"
        self.cols = []
        for g, layer, face in ((self.g_top, sc.Lv - 1, "top"), (self.g_base, 0, "bottom")):
            pts = np.arange(s.pt_off[g], s.pt_off[g + 1])
            col = np.array([sc.cells[c].column for c in s.pt_cell[pts]])
            gel = pts[s.pt_wg[pts] > 0]
            wall = pts[s.pt_ws[pts] != 0]
            per = []
            for i in range(Lh):
                gi = gel[col[s.pt_wg[pts] > 0] == i]
                # the face's own gel region (a frustum's top / bottom disc), not the end
                # element's quadrature section: the result must not depend on the
                # element count
                cell = sc.cells[int(s.rod_cells[0, layer, i])]
                d = cell.d_top_mm if face == "top" else cell.d_bottom_mm
                ox, oy = cell.offset_top_mm if face == "top" else cell.offset_bottom_mm
                cx = i * D - 0.5 * (Lh - 1) * D
                Ag = math.pi * d * d / 4.0
                xg, yg = cx + ox, oy
                Ac = math.pi * D * D / 4 if circle else D * D
                Aw = Ac - Ag
                per.append(dict(gel=gi, Ag=Ag, xg=xg, yg=yg, Aw=Aw, R=math.sqrt(Ag / math.pi)))
            self.cols.append(dict(per=per, wall=wall))
        if circle:
            self.Iu = self.Iv = math.pi * D ** 4 / 64
        else:
            self.Iu = Lh * D ** 4 / 12 + D * D * sum(
                (i * D - 0.5 * (Lh - 1) * D) ** 2 for i in range(Lh))
            self.Iv = Lh * D ** 4 / 12
        self.A = sum(c["Ag"] + c["Aw"] for c in self.cols[0]["per"])
        self.dg = np.zeros(Lh)        # top: gel / wall offsets along the tip tangent
        self.dw = np.zeros(Lh)
        self.ub = np.zeros(Lh)        # base: extra elongation per column
        self.cg = np.full(Lh, np.nan)  # top: the gel's relief compliance at the last step
        nb = len(model.smp.prony_E_MPa)
        self.hw = np.zeros((Lh, nb))  # Prony state of the top wall offsets
        self.hb = np.zeros((Lh, nb))  # and of the base offsets
        p = model.smp
        self._smp = p
        self._law = LAWS[p.strain_law]
        self.Nstar = None
        self.Nbase = None

    # ----------------------------------------------------------------- state
    def _prony(self, dt, T):
        """Per zone: decay (nz, nb), gE (nz, nb) of the step and the effective modulus
        E_eff(T) of the preset (its t_obs reading), MPa."""
        p = self._smp
        nz, nb = len(T), len(p.prony_E_MPa)
        decay, gE = np.empty((nz, nb)), np.empty((nz, nb))
        for z, Tz in enumerate(T):
            dxi = dt * 10.0 ** (-_smpk.log10_shift(float(Tz), p.Tg_K, p.C1, p.C2_K))
            for b, (Eb, tb) in enumerate(zip(p.prony_E_MPa, p.prony_tau_s)):
                x = dxi / tb
                decay[z, b] = math.exp(-x)
                gE[z, b] = Eb * (1.0 if x < 1e-12 else -math.expm1(-x) / x)
        Eeff = self.m.smp_modulus_MPa()[0]
        return decay, gE, Eeff

    def _element(self, k, Eeff, Pc=None):
        """Per column of element k (0 top, 1 base): gel force, gel and wall tangents, G_eff,
        and the laterally held core's force. ``Pc``: the relief tangents per point
        (``_relief_tangents``; None: computed here)."""
        m, s = self.m, self.m.sec
        cq = m._cq[0]
        E = self._smp.E_inf_MPa
        w = self.cols[k]["wall"]
        lam_w = np.ascontiguousarray(1.0 + m._e[0, w])
        f, f1 = np.empty_like(lam_w), np.empty_like(lam_w)
        fibre_many(lam_w, self._smp.nu, self._law, f, f1)     # SVK: E_zz, lam
        S = E * f + m._h[0, w].sum(axis=-1)
        z = s.cell_zone[s.pt_cell[w]]
        kw = (np.abs(s.pt_ws[w]) * (lam_w * f1 * Eeff[z] + S)).sum() / np.abs(s.pt_ws[w]).sum()
        gp = m.gp
        lam03 = gp[0] ** 3
        nu = self._smp.nu
        pH = m.gel_effective_pH()[0]
        if Pc is None:
            Pc = self._relief_tangents(Eeff, k)
        out = []
        for c in self.cols[k]["per"]:
            gi = c["gel"]
            wg = s.pt_wg[gi]
            Ng = (wg * cq[gi, 4]).sum()
            EAg = (wg * Pc[gi]).sum()
            lam = np.ascontiguousarray(cq[gi, 2])
            tau = np.empty_like(lam)
            tau_many(lam, nu, self._law, tau)
            J = lam03 * (tau + cq[gi, 1]) ** 2 * lam
            Geff = gp[1] / np.mean(J) ** (1.0 / 3.0)
            sc_, _, _ = confined_stress(lam, pH[s.pt_cell[gi]], m.scene.gel, m.scene.ref_pH)
            Nconf = (wg * sc_).sum()
            out.append((Ng, EAg, kw * c["Aw"], Geff, Nconf, int(s.cell_zone[s.pt_cell[gi[0]]])))
        return out

    def _relief_tangents(self, Eeff, k=None):
        """Per point of copy 0: the gel's condensed tangent (MPa) with its wall's hoop
        restraint at Eeff (per zone; E_eff(T) in the model, module doc, "Step size"), not
        the step's algorithmic modulus E_inf + sum_b gE_b that the kernel's Newton uses:
        that one grows as the step shrinks (at 360 K 162 MPa for 150 s steps, 564 MPa for
        37.5 s), which made the end zones depend on the sub-step count. At the gel
        points of end element k (0 top, 1 base; None: both), 0 elsewhere."""
        m, s = self.m, self.m.sec
        cq, cqh = m._cq[0], m._cqh[0]
        out = np.zeros(s.n_pts)
        nc = m.n_cells
        gi0, gw, gxH = np.zeros(nc, np.int64), np.zeros((nc, 4)), np.zeros(nc)
        _section.cell_gel_weights(np.ascontiguousarray(m.gel_effective_pH()[0]), m.gp,
                                  m.PI.shape[0], gi0, gw, gxH)
        use_table = m.opts[_planar.OP_TABLE] != 0.0
        Einf, nu, nb = self._smp.E_inf_MPa, self._smp.nu, m.nb
        for kk in ((0, 1) if k is None else (k,)):
            for col in self.cols[kk]["per"]:
                gi = col["gel"]
                if len(gi) == 0:
                    continue
                p = int(gi[0])          # a core's gel points share one lateral state
                c, z = s.pt_cell[p], s.cell_zone[s.pt_cell[p]]
                k11, gam = m.pt_cc[p, 0], cq[p, 0]
                # the same hoop stress Q = k11 (E_inf gam + sum_b h_b), split as
                # Q = E_eff k11 gam + C0 (so the lateral solve stays where it is)
                C0 = k11 * (cqh[p, :nb].sum() + (Einf - Eeff[z]) * gam)
                r = gel_cell_point(cq[p, 2], cq[p, 1], k11, m.pt_cc[p, 1], m.pt_cc[p, 2],
                                   m.pt_cc[p, 3], Eeff[z], C0, m.gp, gi0[c], gw[c, 0],
                                   gw[c, 1], gw[c, 2], gw[c, 3], m.PI, m.PIv, use_table,
                                   gxH[c], nu, self._law,
                                   np.ascontiguousarray(m.pt_cc[p, 13:20]))
                out[gi] = r[4] if r[0] else cq[gi, 5]
        return out

    def update(self, dt, T_zone):
        """After a committed step of dt seconds at zone temperatures T_zone."""
        decay, gE, Eeff = self._prony(dt, np.asarray(T_zone, dtype=float))
        Einf = self._smp.E_inf_MPa
        Pc = self._relief_tangents(Eeff)      # both end elements, one table look-up
        top = self._element(0, Eeff, Pc)
        base = self._element(1, Eeff, Pc)
        Nstar = np.array([-t[0] for t in top])
        Nb = np.array([b[0] - b[4] for b in base])
        if self.Nstar is None:
            self.Nstar = np.zeros_like(Nstar)
            self.Nbase = np.zeros_like(Nb)
        self._update_top(top, Nstar, Nstar - self.Nstar, decay, gE, Einf)
        self._update_base(base, Nb, decay, gE, Einf)
        self.Nstar, self.Nbase = Nstar, Nb

    def _update_top(self, top, Nstar, dN, decay, gE, Einf):
        """The top's gel and wall offsets after a step: N* per column now and its change."""
        for i, rel in enumerate(self._relief(top)):
            if rel is None:
                continue
            cg, f = rel
            z = top[i][5]
            # gel (elastic, nonlinear): incremental with its tangent, by the trapezoidal
            # rule over the step (the end tangent alone is first order in the step: 1.8 %
            # of the 2 x 2 block's unloaded angle from 24 to 96 sub-steps; module doc)
            cg0 = self.cg[i] if np.isfinite(self.cg[i]) else cg
            self.dg[i] += dN[i] * 0.5 * (cg0 + cg)
            self.cg[i] = cg
            # wall (viscoelastic): the end-zone "stress" -N* f / A_w through the Prony law
            sig = -Nstar[i] * f / self.cols[0]["per"][i]["Aw"]
            self.dw[i], self.hw[i] = self._prony_strain(sig, self.dw[i], self.hw[i],
                                                        decay[z], gE[z], Einf)

    def _update_base(self, base, Nb, decay, gE, Einf):
        """The base's extra elongation per column after a step (Nb: the core's extra push)."""
        for i, (Ng, EAg, EAw, Geff, _, z) in enumerate(base):
            R = self.cols[1]["per"][i]["R"]
            A = self.cols[1]["per"][i]["Ag"] + self.cols[1]["per"][i]["Aw"]
            # base: the extra push of the laterally held core on the whole column
            sig = self.beta_base * R * Nb[i] / A
            self.ub[i], self.hb[i] = self._prony_strain(sig, self.ub[i], self.hb[i],
                                                        decay[z], gE[z], Einf,
                                                        extra=EAg / A)

    def _relief(self, top):
        """Per top column: (gel offset per unit N*, f = l tanh(L / l)) of the shear-lag
        bars (module doc), None where a bar has no stiffness. The gel bar's modulus is
        the section's: its columns' condensed tangents per unit area, averaged (module
        doc, "Relief modulus")."""
        per = self.cols[0]["per"]
        ok = [i for i, t in enumerate(top) if t[1] > 0 and t[2] > 0]
        Ebar = (sum(top[i][1] for i in ok) / sum(per[i]["Ag"] for i in ok)) if ok else 0.0
        return [self._bar(Ebar * per[i]["Ag"], t[2], t[3]) if i in ok else None
                for i, t in enumerate(top)]

    def _bar(self, EAr, EAw, Geff):
        """(gel offset per unit N*, f = l tanh(L / l)) of the shear-lag bars with gel and
        wall stiffnesses EAr, EAw (N) and the gel's shear modulus Geff (module doc)."""
        ell = 1.0 / math.sqrt(self.beta_top * Geff * (1.0 / EAr + 1.0 / EAw))
        f = ell * math.tanh(self.L / ell)
        return f / EAr, f

    @staticmethod
    def _prony_strain(sig, x_old, h_old, decay, gE, Einf, extra=0.0):
        """x with sig = (E_inf + extra) x + sum_b h_b, h_b = decay h_b,old + gE (x - x_old)."""
        Et = Einf + extra + gE.sum()
        x = (sig - (decay * h_old).sum() + gE.sum() * x_old) / Et
        return x, decay * h_old + gE * (x - x_old)

    # ----------------------------------------------------------------- output
    def corrections(self):
        """(tip offset along the tangent, face slopes (u, v), base translation) in the
        rod frame."""
        per = self.cols[0]["per"]
        dwm = sum(c["Ag"] * self.dg[i] + c["Aw"] * self.dw[i] for i, c in enumerate(per)) / self.A
        # the wall's offset acts about the hole centre, not its own centroid (module doc)
        su = sum((c["Ag"] * self.dg[i] + c["Aw"] * self.dw[i]) * c["xg"]
                 for i, c in enumerate(per)) / self.Iu
        sv = sum((c["Ag"] * self.dg[i] + c["Aw"] * self.dw[i]) * c["yg"]
                 for i, c in enumerate(per)) / self.Iv
        # the FEM fits the face plane in deformed coordinates: per unit offset the slope
        # is the reference one over the top section's lateral stretch (module doc)
        mux, muy = self._lateral_stretch()
        su, sv = su / mux, sv / muy
        # the base: the columns' mean extra elongation translates the rod; their
        # difference is a local warp, not a rotation (module doc, "Base")
        pb = self.cols[1]["per"]
        wts = np.array([c["Ag"] + c["Aw"] for c in pb])
        ub = float((wts * self.ub).sum() / wts.sum())
        return dwm, su, sv, ub

    def _lateral_stretch(self):
        """(mu_x, mu_y): the top element's mean lateral stretch along the section's x and
        y axes (the kernel's deformed lever arms, ``_cell_law.lateral_stretch``, at the
        element's area-weighted mean fibre strain)."""
        m, s = self.m, self.m.sec
        p0, p1 = int(s.pt_off[self.g_top]), int(s.pt_off[self.g_top + 1])
        w = np.abs(s.pt_ws[p0:p1]) + s.pt_wg[p0:p1]
        eps = float((w * m._e[0, p0:p1]).sum() / w.sum())
        mu = lateral_stretch(p0, p1, s.pt_wg, m.pt_cc, m._cq[0], eps, self._smp.nu)
        return mu[::-1] if self.planar and s.plane == "yz" else mu   # kernel's x is y

    def centerline(self, cl):
        """Scene-frame points (k, 3) of rod 0 moved by the base translation."""
        ub = self.corrections()[3]
        Rr, o, a = self.m.sec.rod_rot[0], self.m.sec.rod_origin[0], self.m.sec.axis_offset
        loc = (np.asarray(cl) - o) @ Rr - a
        loc = loc + np.array([0.0, 0.0, ub])
        return (loc + a) @ Rr.T + o

    def tip(self):
        """Corrected (tip position (3,), tip tangent (3,), bending angle deg), scene frame."""
        m = self.m
        dwm, su, sv, ub = self.corrections()
        P, t = m._local_nodes()
        r = P[0, 0, -1].copy()
        t = t[0, 0, -1].copy()
        if self.planar:
            iu = m.iu
            th = math.atan2(t[iu], t[2])
            du = np.zeros(3)
            du[iu], du[2] = math.cos(th), -math.sin(th)
            # slope along the in-plane axis u; the section x axis is u for 'xz', y for 'yz'
            s_u = su if iu == 0 else sv
            n = t - s_u * du
        else:
            q = m._q[0, 0, -1]
            w, x, y, z = q
            R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                          [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                          [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
            n = t - su * R[:, 0] - sv * R[:, 1]
        n /= np.linalg.norm(n)
        r = r + np.array([0.0, 0.0, ub]) + dwm * n
        ang = math.degrees(math.acos(max(-1.0, min(1.0, n[2]))))
        Rr = m.sec.rod_rot[0]
        pos = Rr @ (r + m.sec.axis_offset) + m.sec.rod_origin[0]
        return pos, Rr @ n, ang
