"""Evaluate a trained model (or the scripted policy) on a morph_env task.

    python -m agents.evaluate --env morph_env/Bend-v0 --model runs/Bend-v0_sac_s0/model.zip
    python -m agents.evaluate --env morph_env/Bend-v0 --scripted
"""
from __future__ import annotations

import argparse
import json

import numpy as np


def evaluate(env_id, policy_fn, n_episodes=10, seed=1000, reset_fn=None):
    import gymnasium as gym

    import morph_env  # noqa: F401
    env = gym.make(env_id)
    returns, successes, lengths = [], [], []
    for ep in range(n_episodes):
        obs, info = env.reset(seed=seed + ep)
        if reset_fn is not None:
            reset_fn(env, info)
        total, k = 0.0, 0
        while True:
            obs, r, te, tr, info = env.step(policy_fn(obs, info))
            total += r
            k += 1
            if te or tr:
                break
        returns.append(total)
        successes.append(bool(te))
        lengths.append(k)
    return {"env": env_id, "episodes": n_episodes, "mean_return": float(np.mean(returns)),
            "success_rate": float(np.mean(successes)), "mean_length": float(np.mean(lengths))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="morph_env/Bend-v0")
    ap.add_argument("--model", default=None)
    ap.add_argument("--scripted", action="store_true")
    ap.add_argument("--episodes", type=int, default=10)
    args = ap.parse_args(argv)
    if args.scripted:
        from .scripted import EquilibriumPolicy
        holder = {}

        def reset_fn(env, info):
            holder["p"] = EquilibriumPolicy(env)
            holder["p"].reset(info)
        res = evaluate(args.env, lambda o, i: holder["p"](o, i), args.episodes, reset_fn=reset_fn)
    else:
        import stable_baselines3 as sb3
        path = args.model
        algo = next(a for a in ("sac", "ppo", "td3") if f"_{a}_" in path)
        model = {"sac": sb3.SAC, "ppo": sb3.PPO, "td3": sb3.TD3}[algo].load(path, device="cpu")
        res = evaluate(args.env, lambda o, i: model.predict(o, deterministic=True)[0], args.episodes)
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
