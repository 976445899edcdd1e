"""Env contract: Gymnasium and SB3 checkers, determinism, pickling, vector equality,
finite observations under random and extreme actions, scripted success."""
import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import morph_env  # noqa: F401  (registers the ids)

IDS = ["morph_env/Bend-v0", "morph_env/Curl-v0", "morph_env/Grasp-v0"]


@pytest.fixture(scope="module", params=IDS)
def env_id(request):
    return request.param


def test_gymnasium_check_env(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


def test_sb3_check_env(env_id):
    sb3_env_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3_env_checker.check_env(gym.make(env_id).unwrapped, warn=True)


def _rollout(env, seed, n=25):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rng = np.random.default_rng(123)
    for _ in range(n):
        obs, r, te, tr, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append(np.append(obs, r))
        if te or tr:
            break
    return out


def test_same_seed_same_rollout(env_id):
    a = _rollout(gym.make(env_id), seed=7)
    b = _rollout(gym.make(env_id), seed=7)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_different_seed_different_target():
    e = gym.make("morph_env/Bend-v0")
    t = {float(e.reset(seed=s)[1]["target"][0]) for s in range(5)}
    assert len(t) > 1


def test_pickle_round_trip(env_id):
    env = gym.make(env_id)
    env.reset(seed=1)
    env.step(env.action_space.sample())
    env2 = pickle.loads(pickle.dumps(env))
    a = np.full(env.action_space.shape, 0.3, dtype=np.float32)
    o1 = env.step(a)[0]
    o2 = env2.step(a)[0]
    np.testing.assert_array_equal(o1, o2)


def test_dict_observation_variant():
    env = gym.make("morph_env/Curl-v0", obs_mode="dict")
    obs, _ = env.reset(seed=0)
    assert isinstance(env.observation_space, gym.spaces.Dict)
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_matches_single_envs(env_id):
    N = 3
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point",
                        max_episode_steps=12)
    envs = [gym.make(env_id, max_episode_steps=12) for _ in range(N)]
    ov, _ = venv.reset(seed=11)
    np.testing.assert_array_equal(ov, np.stack([e.reset(seed=11 + i)[0] for i, e in enumerate(envs)]))
    rng = np.random.default_rng(5)
    done = [False] * N
    for _ in range(30):                       # crosses the 12-step limit: autoreset
        a = rng.uniform(-1, 1, (N,) + envs[0].action_space.shape).astype(np.float32)
        ov, rv, tv, trv, _ = venv.step(a)
        for i, e in enumerate(envs):
            if done[i]:
                o, r, te, tr = e.reset()[0], 0.0, False, False
            else:
                o, r, te, tr, _ = e.step(a[i])
            done[i] = te or tr
            np.testing.assert_array_equal(o, ov[i])
            assert r == rv[i] and te == tv[i] and tr == trv[i]


@pytest.mark.parametrize("env_id", IDS)
def test_random_and_extreme_actions_stay_finite(env_id):
    N = 16
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    space = venv.single_observation_space
    for t in range(150):                      # 2400 env steps, several episodes each
        kind = t % 3
        if kind == 0:
            a = rng.uniform(-1, 1, (N,) + venv.single_action_space.shape)
        elif kind == 1:
            a = rng.choice([-1.0, 1.0], (N,) + venv.single_action_space.shape)
        else:
            a = rng.normal(0, 100, (N,) + venv.single_action_space.shape)   # out of the box
        obs, r, te, tr, info = venv.step(a.astype(np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(r))
        assert all(space.contains(o) for o in obs)


def test_bad_kwargs_name_the_parameter():
    with pytest.raises(ValueError, match="material"):
        gym.make("morph_env/Bend-v0", material="steel")
    with pytest.raises(ValueError, match="control_interval_s"):
        gym.make("morph_env/Bend-v0", control_interval_s=-1.0)
    with pytest.raises(ValueError, match="pH_max"):
        gym.make("morph_env/Curl-v0", pH_range=(8.0, 2.0))
    env = gym.make("morph_env/Bend-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(3, dtype=np.float32))


@pytest.mark.parametrize("section_law", ["compliant", "confined"])
def test_grasp_is_reachable_by_actuate_then_lock(section_law):
    # the default geometry must let the fingers reach the object under either law
    # (with the compliant law's smaller curl, the former 8-layer fingers stopped 2 mm short)
    env = gym.make("morph_env/Grasp-v0", section_law=section_law)
    nz = env.unwrapped.scene.n_zones
    env.reset(seed=0)
    for k in range(40):
        T = 1.0 if k < 20 else -1.0             # 20 steps hot at pH 8, then cool
        obs, r, te, tr, info = env.step(np.r_[np.ones(nz), np.full(nz, T)].astype(np.float32))
        if te or tr:
            break
    assert te and info["reward_hold"] > 0, info
    assert np.all(info["contact_force_N"] > 0)
