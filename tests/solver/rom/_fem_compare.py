"""The accuracy tests' comparison of a ROM history with a time-converged FEM state."""
import numpy as np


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
