"""Candidate changes to the ROM's end zones scored against the FEM reference (negative
results kept reproducible).

Run:  python -m experiments.end_zone_variants [--cases B2x2 B2x4 ...] [--out FILE.json]

One ROM run per reference case (``tests/data/fem_reference.json``, the accuracy tests'
protocol: compliant law, ramps, 24 sub-steps) drives one ``EndZones`` per variant
(``end_zone_fit.end_zone_tips``), so every variant sees the same rod. Per case and variant: the face angle and its error after Table 1 and after unloading,
and the tip error (% of the FEM's tip displacement), as ``test_accuracy`` computes them.

Variants (``solver.rom.end_zones`` has the model and its constants):

* ``bars``: the module as it is;
* ``step-tangent`` (6, 0.2): the bars before session 12, the gel's relief modulus the
  kernel's condensed tangent at the step's algorithmic wall modulus (E_inf + sum_b gE_b:
  86 / 162 / 564 MPa at 360 K for 300 / 150 / 37.5 s steps), so its answers depend on the
  sub-step count (first order; the figures below are at 24);
* ``instantaneous-hoop``: that tangent's limit of vanishing steps, the hoop restraint of
  the unrelaxed wall (E_inf + sum_b E_b) at every temperature;
* ``relaxed-hoop``: the fully relaxed wall (E_inf) in that hoop restraint at every
  temperature: the slow-ramp limit of a gel bar with its own hoop Prony memory (the
  hour-long ramps at 360 K are ~240 relaxation times), which while the wall is rubbery
  lies between it and ``bars``' E_eff; BETA not refitted;
* ``column-tangent``: the bars before session 11's relief modulus, each column's gel bar
  with its own condensed tangent;
* ``step-modulus`` (BETA_TOP, BETA_BASE): the wall's modulus in the relief length taken as
  the step's algorithmic one (E_inf + sum_b gE_b: relaxed over a slow rubbery step, glassy
  when cold) instead of the preset's t_obs reading. Its relief length is the same for 15,
  16 and 17 mm cores (8.45 / 8.49 / 8.46 mm after Table 1), as the FEM's single columns
  suggest (``end_zone_regions``: compliances flat in the core size), but the gel's own
  tangent falls with the core (8.95 / 8.67 / 8.39 MPa), so the columns' net compliance
  still grows with it;
* ``shared-rubbery``: each column's gel relief compliance replaced, in proportion to how
  soft the wall is (w = min(1, 2 EA_g / (EA_g + EA_w))), by the section's area-weighted
  mean: a soft wall relieves as one body with its cores, a glassy one each core in its
  own tube;
* ``held-gel``: the gel's relief stiffness (relief length and offset) its own axial
  tangent at its current lateral stretch (W'_lam,lam at fixed hole size, "laterally
  held") instead of the cell law's condensed tangent, which falls with the core because
  a thinner wall lets it expand more;
* ``own-force`` (BETA_TOP, BETA_BASE): the face releases the gel's own axial force
  A_g W'_lam, not N* (which also carries the wall's Poisson force: 2 x 4 block after
  Table 1, 389 / 411 N against N* 265 / 288 N; unloaded -242 / -292 N against -29 / -42
  N), and the gel relaxes to its zero-stress stretch at its lateral state (secant: 0.29 /
  0.28 after Table 1, -0.22 / -0.23 unloaded, where N* / EA_g is 0.15 / -0.04); scanned
  with BETA_TOP 6 / 20 / 40 (the relief shorter for the larger secant strain);
* ``own-centroids`` (session 16): each column's wall offset at the wall's own centroid
  instead of the hole centre, the natural split of ``end_zone_moments`` (only eccentric
  cores change);
* ``unbend (f)`` (session 16): the face normal turned back by the rod's top curvature
  times the bars' relief length f (area-weighted), as a rigid rotation of the top: the
  un-bending ``end_zone_moments`` measures (8.5-13.6 mm);
* ``own-centroids + unbend (f)``: both.

Measured (session 12, 24 sub-steps, against the FEM's time-converged references;
angle error after Table 1 / after unloading, %, and the largest of the single columns'
six tip errors, % of their displacement; the variants change the current ``bars`` unless
they say otherwise):

| variant | B2x2 | B2x4 | B2x8 | B2x4t05 | C1x4d1 | single columns' tips (max) |
| --- | --- | --- | --- | --- | --- | --- |
| bars | +4.0 / +12.4 | +0.8 / -1.9 | +1.9 / +1.0 | +3.1 / -2.5 | +10.4 / +3.2 | 1.7 |
| step-tangent (6, 0.2) | +3.4 / +11.0 | +0.5 / -2.4 | +1.8 / +0.8 | +2.7 / -3.0 | +9.7 / +2.0 | 1.5 |
| instantaneous-hoop | +3.1 / +10.3 | +0.3 / -2.6 | +1.7 / +0.7 | +2.5 / -3.2 | +9.3 / +1.3 | 1.7 |
| relaxed-hoop (session 13) | +4.8 / +10.8 | +1.3 / -2.1 | +2.2 / +1.0 | +3.6 / -2.7 | +11.5 / +3.2 | 1.7 |
| column-tangent | +8.9 / +13.1 | +3.5 / -1.1 | +3.3 / +1.4 | +5.9 / -1.6 | +10.4 / +3.2 | 1.7 |
| step-modulus (6, 0.2) | +5.2 / +15.3 | +1.5 / -0.9 | +2.3 / +1.4 | +3.7 / -1.5 | +10.6 / +3.6 | 1.7 |
| step-modulus (5, 0.1) | +5.7 / +8.3 | +1.8 / -4.5 | +2.4 / -0.2 | +4.0 / -5.5 | +11.4 / -3.1 | 6.9 |
| shared-rubbery | +1.2 / +6.1 | -0.9 / -4.1 | +1.1 / +0.1 | +1.4 / -4.7 | +10.4 / +3.2 | 1.7 |
| held-gel | +8.9 / +13.7 | +3.5 / -0.8 | +3.3 / +1.5 | +5.9 / -1.2 | +12.7 / +6.6 | 5.6 |
| own-force (6, 0.2) | +12.3 / -88.7 | +5.2 / -40.9 | +4.2 / -15.7 | +7.7 / -37.8 | +20.2 / -70.9 | 74.4 |
| own-force (20, 0.2) | +6.4 / -11.9 | +2.3 / -5.2 | +2.7 / -0.3 | +4.5 / -2.1 | +12.3 / -4.9 | 7.7 |
| own-force (40, 0.2) | +4.2 / +30.6 | +1.2 / +7.5 | +2.2 / +5.1 | +3.3 / +10.7 | +9.5 / +18.6 | 18.1 |
| own-centroids (session 16) | +4.0 / +12.4 | +0.8 / -1.9 | +1.9 / +1.0 | +3.1 / -2.5 | +69.8 / +104.8 | 1.7 |
| unbend (f) | -51.3 / -80.1 | -28.7 / -29.5 | -13.2 / -10.8 | -26.6 / -30.3 | -37.3 / -51.1 | 1.7 |
| own-centroids + unbend (f) | -51.3 / -80.1 | -28.7 / -29.5 | -13.2 / -10.8 | -26.6 / -30.3 | +22.1 / +50.4 | 1.7 |

A stiffer hoop restraint in the relief (step-tangent, instantaneous-hoop) scores better
here, the wall's E_eff (bars) worse, the relaxed wall worse again after Table 1 (6
misses, as bars): a gel bar with its own hoop memory, between the two, would not reach
the target either, so it was not built. The bars are kept at E_eff because it is the
modulus of the process (an hour-long ramp at 360 K, where the wall relaxes in 15 s) and
the one the wall bar already uses; the unrelaxed wall's is not, and the step's is not a
modulus of the physics at all.
``shared-rubbery`` leaves the bars' glassy sink as it is, whose unloading drop is 7-18 %
too large on the two-column blocks (the end zones' change B2x4 -0.427 against the FEM's
-0.394 deg, ``end_zone_linear3d``), which its lower Table 1 angles no longer hide.
``held-gel`` and ``own-force`` also put the single columns' tips off (1 x 2 unloaded: 6.0
% / 6.3 % at BETA_TOP 20, 20 % at 40).
The session-16 variants take ``end_zone_moments``' two pieces one at a time into the
bars. With the wall at its own centroid the curling column's face carries the whole
gel-over-wall step across the core's offset. The FEM's un-bending (-1.00 deg at pH 8)
cancels that step there; the bars' does not. Their step is 27 % too large and they
un-bend only as a variant, so the face ends 70 % high. Adding the un-bending brings it
to +22 %, about the step's excess. As a rigid rotation, though, the un-bending takes
13-51 % off every two-column block, whose bars land within 4 % after Table 1. Then either the
blocks' un-bending is not a turn of the whole top, or the bars overstate their other
terms by as much: the moments' split cannot tell these apart on the blocks
(``end_zone_moments``, its docstring). So neither piece can go into the bars alone. The
step's size, the un-bending per region and the within-column patterns have to be built
together.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from experiments import rom_vs_fem as R
from experiments.end_zone_fit import STATES, end_zone_tips
from solver.materials.gel import ph_to_x
from solver.rom._cell_law import _pi_at
from solver.rom._gel_fiber import GP_G, GP_ILAM0, GP_ILAM03
from solver.rom._wall_law import tau_many
from solver.rom.end_zones import EndZones

REF_PATH = Path(__file__).resolve().parents[1] / "tests" / "data" / "fem_reference.json"


class ColumnTangent(EndZones):
    def _relief(self, top):
        return [self._bar(EAg, EAw, Geff) if EAg > 0 and EAw > 0 else None
                for _, EAg, EAw, Geff, _, _ in top]


class StepTangent(EndZones):
    def _relief_tangents(self, Eeff, k=None):
        return self.m._cq[0][:, 5].copy()       # the kernel's, at the step's Et


class InstantHoop(EndZones):
    def _relief_tangents(self, Eeff, k=None):
        p = self._smp                           # the unrelaxed wall, at every T
        return super()._relief_tangents(np.full_like(Eeff, p.E_inf_MPa + sum(p.prony_E_MPa)),
                                        k)


class RelaxedHoop(EndZones):
    def _relief_tangents(self, Eeff, k=None):
        # the fully relaxed wall (E_inf) at every T: the limit of slow loading that a
        # gel bar with its own hoop Prony memory would reach while the wall is rubbery
        return super()._relief_tangents(np.full_like(Eeff, self._smp.E_inf_MPa), k)


class StepModulus(EndZones):
    def _prony(self, dt, T):
        decay, gE, _ = super()._prony(dt, T)
        return decay, gE, self._smp.E_inf_MPa + gE.sum(axis=1)


class SharedRubbery(EndZones):
    def _relief(self, top):
        rel = super()._relief(top)
        per = self.cols[0]["per"]
        ok = [i for i, r in enumerate(rel) if r is not None]
        if not ok:
            return rel
        A = np.array([per[i]["Ag"] + per[i]["Aw"] for i in ok])
        cbar = float((A * [rel[i][0] * per[i]["Ag"] for i in ok]).sum() / A.sum())
        out = list(rel)
        for i in ok:
            EAg, EAw = top[i][1], top[i][2]
            w = min(1.0, 2.0 * EAg / (EAg + EAw))
            cg = rel[i][0]
            out[i] = ((1.0 - w) * cg + w * cbar / per[i]["Ag"], rel[i][1])
        return out


def _gel_own(m, lam, a, xH):
    """The gel's own axial stress W'_lam (MPa, nominal) and its tangent at fixed lateral
    stretch, at axial stretch lam and hole area ratio a (``_cell_law.gel_cell_point``)."""
    gp = m.gp
    P, Pv = _pi_at(math.log(a * lam), 0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, m.PI, m.PIv,
                   False, xH, gp)
    G, i0, i3 = gp[GP_G], gp[GP_ILAM0], gp[GP_ILAM03]
    return G * lam * i0 - G * i3 / lam - a * P, G * i0 + G * i3 / (lam * lam) - a * Pv / lam


def top_gel_states(ez):
    """Per top column: (own axial force N, held tangent EA N, secant stretch to its zero
    axial stress) of the gel, its lateral state held."""
    m, s = ez.m, ez.m.sec
    cq, pH = m._cq[0], m.gel_effective_pH()[0]
    out = []
    for c in ez.cols[0]["per"]:
        gi = c["gel"]
        wg = s.pt_wg[gi]
        lam = np.ascontiguousarray(cq[gi, 2])
        tau = np.empty_like(lam)
        tau_many(lam, ez._smp.nu, ez._law, tau)
        a = (tau + cq[gi, 1]) ** 2
        xH = float(ph_to_x(pH[s.pt_cell[gi[0]]]))
        own = np.array([_gel_own(m, lam[p], a[p], xH) for p in range(len(gi))])
        lb, ab = float((wg * lam).sum() / wg.sum()), float((wg * a).sum() / wg.sum())
        try:
            l0 = brentq(lambda x: _gel_own(m, x, ab, xH)[0], 0.3 * lb, 4.0 * lb)
        except ValueError:          # no zero in range: no secant relief
            l0 = lb
        out.append((float(wg @ own[:, 0]), float(wg @ own[:, 1]), l0 - lb))
    return out


class HeldGel(EndZones):
    def _relief(self, top):
        return [self._bar(EAh, EAw, Geff) if EAg > 0 and EAw > 0 and EAh > 0 else None
                for (_, EAg, EAw, Geff, _, _), (_, EAh, _) in zip(top, top_gel_states(self))]


class OwnForce(EndZones):
    def __init__(self, *args):
        super().__init__(*args)
        self.dl = np.zeros(len(self.cols[0]["per"]))    # the gels' secant stretch

    def _update_top(self, top, Nstar, dN, decay, gE, Einf):
        # the gel's own force and secant stretch at the top, in place of N*
        for i, ((_, EAg, EAw, Geff, _, z), (Fg, _, dls)) in enumerate(
                zip(top, top_gel_states(self))):
            if not (EAg > 0 and EAw > 0):
                continue
            f = self._bar(EAg, EAw, Geff)[1]
            self.dg[i] += f * (dls - self.dl[i])
            self.dl[i] = dls
            self.dw[i], self.hw[i] = self._prony_strain(
                Fg * f / self.cols[0]["per"][i]["Aw"], self.dw[i], self.hw[i], decay[z],
                gE[z], Einf)



class OwnCentroids(EndZones):
    """Each column's wall offset at the wall's own centroid, the gel's at the hole centre
    (``end_zone_moments``: the natural split of the face)."""

    def __init__(self, model, *args):
        super().__init__(model, *args)
        sc = model.scene
        D, Lh = sc.D_mm, sc.Lh
        Ac = math.pi * D * D / 4 if sc.outer == "circle" else D * D
        self._wc = [((Ac * (i * D - 0.5 * (Lh - 1) * D) - c["Ag"] * c["xg"]) / c["Aw"],
                     -c["Ag"] * c["yg"] / c["Aw"]) for i, c in enumerate(self.cols[0]["per"])]

    def corrections(self):
        dwm, _, _, ub = super().corrections()
        per = self.cols[0]["per"]
        su = sum(c["Ag"] * self.dg[i] * c["xg"] + c["Aw"] * self.dw[i] * self._wc[i][0]
                 for i, c in enumerate(per)) / self.Iu
        sv = sum(c["Ag"] * self.dg[i] * c["yg"] + c["Aw"] * self.dw[i] * self._wc[i][1]
                 for i, c in enumerate(per)) / self.Iv
        mux, muy = self._lateral_stretch()
        return dwm, su / mux, sv / muy, ub


class _Unbend:
    """The top un-bends: the face normal turned back by the rod's top curvature times the
    bars' relief length f (area-weighted over the columns), as if the curvature fell with
    N* over the relief zone (``end_zone_moments``: measured 8.5-13.6 mm)."""

    def _relief(self, top):
        rel = super()._relief(top)
        per = self.cols[0]["per"]
        w = [(c["Ag"] + c["Aw"], r[1]) for c, r in zip(per, rel) if r is not None]
        self._f = sum(a * f for a, f in w) / sum(a for a, _ in w) if w else 0.0
        return rel

    def tip(self):
        m = self.m
        P, t = m._local_nodes()
        tt = t[0, 0]
        keep = tt[-1].copy()
        tt[-1] = keep - getattr(self, "_f", 0.0) * (keep - tt[-2]) / m.sec.Le
        orig = m._local_nodes
        m._local_nodes = lambda: (P, t)
        try:
            return super().tip()
        finally:
            m._local_nodes = orig


class UnbendBars(_Unbend, EndZones):
    pass


class UnbendOwn(_Unbend, OwnCentroids):
    pass


VARIANTS = {
    "bars": lambda m: EndZones(m),
    "step-tangent (6, 0.2)": lambda m: StepTangent(m, 6.0, 0.2),
    "instantaneous-hoop": lambda m: InstantHoop(m),
    "relaxed-hoop": lambda m: RelaxedHoop(m),
    "column-tangent": lambda m: ColumnTangent(m),
    "step-modulus (6, 0.2)": lambda m: StepModulus(m, 6.0, 0.2),
    "step-modulus (5, 0.1)": lambda m: StepModulus(m, 5.0, 0.1),
    "shared-rubbery": lambda m: SharedRubbery(m),
    "held-gel": lambda m: HeldGel(m),
    "own-centroids": lambda m: OwnCentroids(m),
    "unbend (f)": lambda m: UnbendBars(m),
    "own-centroids + unbend (f)": lambda m: UnbendOwn(m),
    **{f"own-force ({b:g}, 0.2)": (lambda m, b=b: OwnForce(m, b, 0.2)) for b in (6.0, 20.0, 40.0)},
}


def score(ref, case, variants):
    """{variant: {state: (angle deg, angle error, tip error)}} of one reference case."""
    e = ref["cases"][case]
    if ref["smp"] != R.SMP:
        raise ValueError(f"reference SMP {ref['smp']!r} is not rom_vs_fem's {R.SMP!r}")
    sc = R.make_scene(e["spec"])
    tips = end_zone_tips(sc, {v: VARIANTS[v] for v in variants})
    X = R.tip_origin(sc)
    out = {}
    for v in variants:
        out[v] = {}
        for k, st in STATES.items():
            pos, _, ang = tips[v][k]
            # the FEM's time-converged values, as test_accuracy reads them
            af, tf = e[st]["angle_deg_converged"], np.asarray(e[st]["tip_mm_converged"])
            ea = (ang - af) / abs(af) if abs(af) > 1e-3 else None     # a straight column
            out[v][st] = (float(ang), ea, float(np.linalg.norm(pos - tf) / np.linalg.norm(tf - X)))
    return out


def _pct(e):
    return "     -" if e is None else f"{100 * e:+6.2f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ref = json.loads(REF_PATH.read_text())
    ap.add_argument("--cases", nargs="*", default=list(ref["cases"]))
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS))
    ap.add_argument("--out", default="experiments/results/end_zone_variants.json")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = {c: score(ref, c, a.variants) for c in a.cases}
    for v in a.variants:
        print(f"== {v}   (angle error / tip error, % ; after Table 1 | after unloading)")
        for c in a.cases:
            t, u = res[c][v]["table1"], res[c][v]["unload"]
            print(f"  {c:8s} {t[0]:.4f} {_pct(t[1])} / {100 * t[2]:4.2f} | "
                  f"{u[0]:.4f} {_pct(u[1])} / {100 * u[2]:4.2f}")
    Path(a.out).write_text(json.dumps(dict(
        command="python -m experiments.end_zone_variants", reference=str(REF_PATH.name),
        results=res, wall_time_s=time.perf_counter() - t0), indent=1))
    print(f"wrote {a.out} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
