"""Stimulus of one step: gel effective pH per cell, SMP coefficients per zone (numba).

Gel kinetics (per cell c, time constant tau_c): the gel's free-swelling volume ratio
relaxes first-order toward the bath's,
    J_c(t + dt) = J_bath + (J_c(t) - J_bath) exp(-dt / tau_c),
and the fibres see the "effective pH" whose free-swelling J equals J_c (inverse of the
monotone J_free(pH) table). ``equilibrium`` skips the kinetics (J_c = J_bath at once).
Within a step split into sub-steps (cut-back), ln J_c is interpolated linearly between
its start and end-of-step values; the end value is reached exactly at alpha = 1.

Temperature: zone setpoints apply at once (tau_T = 0) or through a first-order lag;
the SMP sees the reduced time int dt / a_T(T(t)) of each sub-step (``zone_dxi``).
"""
import math

from numba import njit

from ._gel_fiber import jfree_inv, jfree_ln


@njit(cache=True)
def gel_step_targets(pH_c, pH_bath, cell_zone, cell_tau, dt, equilibrium, jph0, jdph, lnJ,
                     pH_end, lnJ0, lnJ1):
    """End-of-step effective pH per cell (pH_end) and ln J_free at start/end."""
    for c in range(pH_c.shape[0]):
        pb = pH_bath[cell_zone[c]]
        p0 = pH_c[c]
        lnJ0[c] = jfree_ln(p0, jph0, jdph, lnJ)
        if equilibrium or p0 == pb:
            pH_end[c] = pb
        else:
            tau = cell_tau[c]
            a = math.exp(-dt / tau) if tau > 0.0 else 0.0
            if a <= 1e-15:
                pH_end[c] = pb
            elif a >= 1.0:
                pH_end[c] = p0
            else:
                Jb = math.exp(jfree_ln(pb, jph0, jdph, lnJ))
                J0 = math.exp(lnJ0[c])
                pH_end[c] = jfree_inv(math.log(Jb + (J0 - Jb) * a), jph0, jdph, lnJ)
        lnJ1[c] = jfree_ln(pH_end[c], jph0, jdph, lnJ)


@njit(cache=True)
def gel_substep_pH(alpha, pH0, pH1, lnJ0, lnJ1, jph0, jdph, lnJ, out):
    """Effective pH per cell at the fraction alpha of the step."""
    for c in range(pH0.shape[0]):
        if alpha >= 1.0 or pH0[c] == pH1[c]:
            out[c] = pH1[c]
        elif alpha <= 0.0:
            out[c] = pH0[c]
        else:
            out[c] = jfree_inv((1.0 - alpha) * lnJ0[c] + alpha * lnJ1[c], jph0, jdph, lnJ)
