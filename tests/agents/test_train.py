"""SB3 training entry point runs end to end and records its configuration."""
import json

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("yaml")

from agents.config import load_hyperparams  # noqa: E402
from agents.train import train  # noqa: E402


def test_hyperparams_merge_env_over_default():
    hp = load_hyperparams("morph_env/Grasp-v0", "sac")
    assert hp["gamma"] == 0.99 and hp["batch_size"] == 256 and hp["n_envs"] == 4
    with pytest.raises(ValueError, match="algo"):
        load_hyperparams("morph_env/Bend-v0", "dqn")


def test_train_smoke(tmp_path):
    run = train("morph_env/Bend-v0", "ppo", timesteps=256, out_dir=tmp_path, eval_freq=128,
                n_eval_episodes=1)
    cfg = json.loads((run / "config.json").read_text())
    assert cfg["algo"] == "ppo" and cfg["timesteps"] == 256
    assert (run / "model.zip").exists() and (run / "evaluations.npz").exists()
