"""The accuracy tests' shared pieces: a reference case's scene, and the comparison of a
ROM history with a time-converged FEM state."""
import numpy as np
import pytest

from solver import scenes


def make_scene(spec, gel, smp, **zones):
    """The block of a reference entry's ``spec`` (kind, Lh, Lv, xi_t[, xi_d])."""
    if spec["kind"] == "bending":
        return scenes.bending_block(spec["Lh"], spec["Lv"], spec["xi_t"], gel=gel, smp=smp,
                                    **zones)
    return scenes.curling_block(spec["Lv"], spec["xi_d"], Lh=spec["Lh"], xi_t_mm=spec["xi_t"],
                                gel=gel, smp=smp, **zones)


def assert_matches_fem(sc, h, i, fem, qty, angle_tol, tip_tol, regen):
    """ROM history ``h`` after protocol step i against the FEM reference state ``fem``:
    the angle within angle_tol of the FEM's, or the tip within tip_tol of the FEM's tip
    displacement (from the undeformed top-face centre)."""
    assert "angle_deg_converged" in fem, f"no time-converged FEM value: {regen}"
    if qty == "angle":
        a_r, a_f = float(h["bending_angle_deg"][i]), fem["angle_deg_converged"]
        err = abs(a_r - a_f) / abs(a_f)
        assert err < angle_tol, f"angle ROM {a_r:.4f} FEM {a_f:.4f} deg: {100 * err:.2f} %"
    else:
        t_r, t_f = np.asarray(h["tip_position_mm"][i]), np.asarray(fem["tip_mm_converged"])
        X = np.array([0.5 * (sc.Lh - 1) * sc.D_mm, 0.0, sc.length_mm])
        err = np.linalg.norm(t_r - t_f) / np.linalg.norm(t_f - X)
        assert err < tip_tol, f"tip ROM {t_r} FEM {t_f}: {100 * err:.2f} % of the displacement"


def case_params(cases, states, known_misses, tols, where, skip=None):
    """pytest params (case, state, quantity) over the reference's cases, a known miss
    (``known_misses[(case, state, qty)]``: its measured error) as a strict xfail saying
    so; ``skip(case, state, qty)`` drops a combination; ``tols`` {qty: tolerance}."""
    out = []
    for case in cases:
        for state in states:
            for qty in ("angle", "tip"):
                if skip is not None and skip(case, state, qty):
                    continue
                err = known_misses.get((case, state, qty))
                marks = [] if err is None else [pytest.mark.xfail(strict=True, reason=(
                    f"ROM {qty} error {100 * err:.1f} % > {100 * tols[qty]:.0f} % "
                    f"(measured; see {where})"))]
                out.append(pytest.param(case, state, qty, marks=marks,
                                        id=f"{case}-{state}-{qty}"))
    return out
