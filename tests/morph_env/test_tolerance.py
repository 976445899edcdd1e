"""The envs' looser Newton tolerance does not move the physics."""
import numpy as np

from morph_env.presets import CONTROL_INTERVAL_S, MATERIALS, NEWTON_TOL, SECTION_LAW
from solver import scenes
from solver.rom import RomModel


def _tips(scene, tol, pH, T):
    m = RomModel(scene, batch_size=pH.shape[1], equilibrium=False, elements_per_unit=1,
                 T0_K=360.0, newton_tol=tol, section_law=SECTION_LAW)
    tips = []
    for k in range(pH.shape[0]):
        assert m.step(pH[k], T[k], CONTROL_INTERVAL_S).ok
        tips.append(m.tip_position_mm())
    return np.array(tips)


def test_env_tolerance_tip_within_2e_5_of_length_of_tight_solution():
    # Curl-v0's default block under random zone stimuli (the bench's random actions):
    # with the envs' law, measured: 0.18 um at 1e-9; at 1e-8 the tip is off by 19 um
    # (2e-4 of the length) and this bound fails
    sc = scenes.curling_block(10, 1.0, Lh=2, xi_t_mm=0.5, zones="segment", n_segments=2,
                              **MATERIALS["actuator"])
    rng = np.random.default_rng(1)
    B, n = 64, 30
    pH = rng.uniform(2.0, 8.0, (n, B, sc.n_zones))
    T = rng.uniform(295.0, 360.0, (n, B, sc.n_zones))
    ref = _tips(sc, 1e-13, pH, T)
    env = _tips(sc, NEWTON_TOL, pH, T)
    length = np.linalg.norm(ref[0, 0])
    dev = np.linalg.norm(env - ref, axis=-1).max()
    assert dev < 2e-5 * length, (dev, length)
