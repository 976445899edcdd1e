"""Material presets of the envs.

The paper-faithful set (PAA main gel, PLA with the paper's WLF constants) barely
moves: its 100 MPa rubbery PLA wall swallows the gel's ~15 kPa swelling pressure, so a
20-layer block bends well under 1 deg (measured with the ROM, see the issue notes),
and the paper's weak WLF shift lets a "locked" shape creep back within ~2 h, shorter
than one gel swelling time. The envs therefore default to the ``"actuator"`` set:

* gel: the paper's Fig. 3a validation set with Nv = 0.10 (f = 0.35, Ka = 10^-4.7,
  0.03 M salt), swelling pressure ~0.5 MPa;
* SMP: the ``liu`` preset (Tg 343 K, C1 14.8, C2 317.4 K; 1.5 GPa glassy, 10 MPa
  rubbery): 40 MPa at 360 K, locks for weeks at 295 K.

``material="paper"`` restores the paper set (PAA main gel, PLA).
"""
from solver.materials import PAA_PAPER, fig3a_validation

MATERIALS = {
    "actuator": dict(gel=fig3a_validation(0.10), smp="liu"),
    "paper": dict(gel=PAA_PAPER, smp="pla"),
}

#: physical control interval of the envs: the gel's diffusive swelling time for the
#: 16 mm core is tau = R^2 / D = 36 h (D = 5e-10 m^2/s), so 4 h steps let a 40-step
#: episode (160 h) swell, lock and unload.
CONTROL_INTERVAL_S = 4 * 3600.0

#: Newton tolerance of the envs' ROM (max-norm residual relative to the glassy E0 x
#: section area; the solver's default is 1e-10). Over 30 random-stimulus steps of
#: Curl-v0's block (64 copies, compliant law) the tip stays within 0.18 um of the
#: 1e-13 solution (0.03 um at 1e-10, 19 um at 1e-8) on a 100 mm block, orders below
#: the ROM's model error, for 14 % fewer Newton iterations than at 1e-10 (the confined
#: law: 0.58 / 0.10 / 4.8 um, 9 % fewer; tests/morph_env/test_tolerance.py).
NEWTON_TOL = 1e-9

#: the ROM section law the envs step by default: "compliant", the one checked against the
#: full FEM (README, "ROM vs full model"); "confined" (each gel core held at its
#: reference lateral stretch) bends 71-92 % more than the FEM after Table 1 and is kept
#: for speed studies (1.2-1.5 x the steps/s of a single env, 1.3-2.2 x at 256 copies:
#: ``python -m experiments.bench_env``, two runs, each law in the same process).
SECTION_LAW = "compliant"
