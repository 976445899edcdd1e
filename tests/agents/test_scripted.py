"""The model-based scripted policy reaches and locks Bend and Curl targets."""
import gymnasium as gym
import numpy as np
import pytest

import morph_env  # noqa: F401
from agents.scripted import EquilibriumPolicy, Table1Policy, run_episode


@pytest.mark.parametrize("env_id,seed", [("morph_env/Bend-v0", 0), ("morph_env/Bend-v0", 3),
                                         ("morph_env/Curl-v0", 0), ("morph_env/Curl-v0", 5)])
def test_equilibrium_policy_succeeds(env_id, seed):
    env = gym.make(env_id)
    total, steps, success, _, info = run_episode(env, EquilibriumPolicy(env), seed=seed)
    assert success, f"no success in {steps} steps: {info}"
    assert info["locked"]
    assert steps < 40


def test_random_policy_does_not_succeed_by_chance():
    # the success test needs tracking AND locking: random stimuli rarely satisfy both
    env = gym.make("morph_env/Bend-v0")
    rng = np.random.default_rng(0)
    wins = 0
    for ep in range(3):
        env.reset(seed=100 + ep)
        for _ in range(40):
            _, _, te, tr, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
            wins += te
            if te or tr:
                break
    assert wins <= 1


def test_table1_policy_follows_the_paper_protocol():
    env = gym.make("morph_env/Bend-v0")
    pol = Table1Policy(env)
    env.reset(seed=0)
    pol.reset()
    pHs, Ts = [], []
    for _ in range(8):
        _, _, _, _, info = env.step(pol())
        pHs.append(info["pH"].mean())
        Ts.append(info["T_K"].mean())
    np.testing.assert_allclose(pHs, [3, 4, 5, 6, 7, 8, 8, 8], atol=1e-5)
    np.testing.assert_allclose(Ts, [360] * 6 + [295] * 2, atol=1e-3)
