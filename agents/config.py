"""Hyperparameters from ``hyperparams.yml``: the env's block merged over ``default``."""
from __future__ import annotations

import copy
from pathlib import Path

HERE = Path(__file__).resolve().parent
ALGOS = ("sac", "ppo", "td3")


def load_hyperparams(env_id: str, algo: str, path: str | Path | None = None) -> dict:
    import yaml
    if algo not in ALGOS:
        raise ValueError(f"algo={algo!r} is not one of {list(ALGOS)}")
    with open(path or HERE / "hyperparams.yml") as fh:
        table = yaml.safe_load(fh)
    base = copy.deepcopy(table.get("default", {}))
    env = table.get(env_id, {})
    out = {"n_envs": env.get("n_envs", base.get("n_envs", 1))}
    out.update(base.get(algo, {}))
    out.update(env.get(algo, {}))
    return out
