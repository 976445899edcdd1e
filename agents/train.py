"""Train a stable-baselines3 agent on a morph_env task.

    python -m agents.train --env morph_env/Curl-v0 --algo sac --timesteps 20000 [--seed 0]

Writes runs/<env>_<algo>_s<seed>/: the model (model.zip), the hyperparameters and the
command used (config.json), evaluation logs (evaluations.npz from EvalCallback) and
checkpoints. Needs the ``rl`` extra (torch CPU build first: pip install torch==2.13.0).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .config import ALGOS, load_hyperparams


def make_model(algo, env, hp, seed, verbose=0):
    import stable_baselines3 as sb3
    cls = {"sac": sb3.SAC, "ppo": sb3.PPO, "td3": sb3.TD3}[algo]
    return cls("MlpPolicy", env, seed=seed, verbose=verbose, device="cpu", **hp)


def train(env_id: str, algo: str, timesteps: int, seed: int = 0, out_dir="runs",
          eval_freq: int = 2000, n_eval_episodes: int = 5, env_kwargs=None, verbose=0):
    from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
    from stable_baselines3.common.env_util import make_vec_env

    import morph_env  # noqa: F401

    hp = load_hyperparams(env_id, algo)
    n_envs = int(hp.pop("n_envs", 1))
    run = Path(out_dir) / f"{env_id.split('/')[-1]}_{algo}_s{seed}"
    run.mkdir(parents=True, exist_ok=True)
    (run / "config.json").write_text(json.dumps(
        {"command": " ".join(sys.argv), "env": env_id, "algo": algo, "timesteps": timesteps,
         "seed": seed, "n_envs": n_envs, "hyperparams": hp, "env_kwargs": env_kwargs or {}},
        indent=1))
    env = make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs)
    eval_env = make_vec_env(env_id, n_envs=1, seed=seed + 10_000, env_kwargs=env_kwargs)
    model = make_model(algo, env, hp, seed, verbose)
    cbs = [EvalCallback(eval_env, n_eval_episodes=n_eval_episodes,
                        eval_freq=max(1, eval_freq // n_envs), log_path=str(run),
                        best_model_save_path=str(run), deterministic=True),
           CheckpointCallback(save_freq=max(1, 10 * eval_freq // n_envs), save_path=str(run / "ckpt"))]
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=cbs)
    model.save(run / "model")
    print(f"trained {algo} on {env_id} for {timesteps} steps in {time.perf_counter() - t0:.1f} s "
          f"-> {run}")
    return run


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="morph_env/Bend-v0")
    ap.add_argument("--algo", default="sac", choices=ALGOS)
    ap.add_argument("--timesteps", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out-dir", default="runs")
    ap.add_argument("--eval-freq", type=int, default=2000)
    args = ap.parse_args(argv)
    train(args.env, args.algo, args.timesteps, args.seed, args.out_dir, args.eval_freq, verbose=1)


if __name__ == "__main__":
    main()
