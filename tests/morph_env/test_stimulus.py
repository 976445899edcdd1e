import numpy as np
import pytest

from morph_env.stimulus import StimulusRanges, action_to_stimulus, stimulus_to_action


def test_action_maps_to_documented_ranges_and_back():
    r = StimulusRanges()
    a = np.array([-1.0, 0.0, 1.0, 1.0, 0.0, -1.0])
    pH, T = action_to_stimulus(a, 3, r, np.full(3, 5.0), np.full(3, 330.0))
    np.testing.assert_allclose(pH, [2.0, 5.0, 8.0])
    np.testing.assert_allclose(T, [360.0, 327.5, 295.0])
    np.testing.assert_allclose(stimulus_to_action(pH, T, r), a, atol=1e-6)


def test_rate_limit_and_bad_values():
    r = StimulusRanges(max_dpH_per_step=0.5, max_dT_K_per_step=5.0)
    pH, T = action_to_stimulus(np.array([1.0, np.nan]), 1, r, np.array([2.0]), np.array([360.0]))
    assert pH[0] == pytest.approx(2.5) and T[0] == pytest.approx(355.0)
    pH, _ = action_to_stimulus(np.array([7.0, 0.0]), 1, StimulusRanges(), np.array([2.0]),
                               np.array([300.0]))
    assert pH[0] == pytest.approx(8.0)     # clipped to +1


def test_ranges_validated():
    with pytest.raises(ValueError, match="pH_max"):
        StimulusRanges(pH_min=8.0, pH_max=2.0)
    with pytest.raises(ValueError, match="T_min_K"):
        StimulusRanges(T_min_K=-3.0)
