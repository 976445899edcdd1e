"""The envs' ``section_law`` kwarg reaches the ROM, its targets and the vector env."""
import gymnasium as gym
import numpy as np
import pytest

import morph_env  # noqa: F401
from agents.scripted import EquilibriumPolicy


@pytest.mark.parametrize("env_id", ["morph_env/Bend-v0", "morph_env/Curl-v0"])
def test_compliant_law_changes_the_physics_and_the_targets(env_id):
    tips = {}
    for law in ("confined", "compliant"):
        env = gym.make(env_id, section_law=law)
        u = env.unwrapped
        assert u.core.model.section_law == law
        env.reset(seed=3)
        a = np.ones(env.action_space.shape, dtype=np.float32)
        for _ in range(3):
            obs, r, term, trunc, info = env.step(a)
            assert np.all(np.isfinite(obs)) and info["solver_converged"]
        tips[law] = info["tip_position_mm"]
    # the compliant cores give part of their swelling to the walls: less elongation
    assert tips["compliant"][0][2] < tips["confined"][0][2] - 1.0


@pytest.mark.parametrize("env_id", ["morph_env/Bend-v0", "morph_env/Curl-v0",
                                    "morph_env/Grasp-v0"])
def test_envs_default_to_the_fem_checked_law(env_id):
    assert gym.make(env_id).unwrapped.core.model.section_law == "compliant"


def test_vector_env_and_policy_follow_the_law():
    from morph_env.vector import CurlVectorEnv
    venv = CurlVectorEnv(num_envs=2, section_law="compliant")
    assert venv.core.model.section_law == "compliant"
    env = gym.make("morph_env/Curl-v0", section_law="compliant")
    assert EquilibriumPolicy(env).section_law == "compliant"


def test_bad_section_law_names_the_parameter():
    with pytest.raises(ValueError, match="section_law"):
        gym.make("morph_env/Bend-v0", section_law="rigid")
