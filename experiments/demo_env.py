"""Main demo: the model-based policy bends Bend-v0 to its target and locks it.

Run:  python -m experiments.demo_env [--env morph_env/Bend-v0] [--seed 0]
Writes experiments/results/demo_<env>.gif (every step) and demo_<env>.png (a strip of
frames), and prints the episode step by step.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import morph_env  # noqa: F401
from agents.scripted import EquilibriumPolicy


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="morph_env/Bend-v0")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out-dir", default="experiments/results")
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    env = gym.make(args.env, render_mode="rgb_array")
    policy = EquilibriumPolicy(env)
    obs, info = env.reset(seed=args.seed)
    policy.reset(info)
    frames = [env.render()]
    print(f"{args.env}: target {np.round(info['target'], 3)}; planned pH per zone "
          f"{np.round(policy.pattern, 2)} (equilibrium error {policy.plan_cost:.4f})")
    total = 0.0
    for k in range(1, 200):
        obs, r, term, trunc, info = env.step(policy(obs, info))
        total += r
        frames.append(env.render())
        shape = (f"angle {info['bending_angle_deg']:7.2f} deg" if "bending_angle_deg" in info
                 else f"tip error {info.get('tip_error_mm', float('nan')):7.2f} mm")
        print(f"step {k:3d}  t = {info['time_s'] / 3600:6.1f} h  {shape}  T = "
              f"{info['T_K'].mean():5.1f} K  locked {info['locked']!s:5}  reward {r:7.3f}")
        if term or trunc:
            break
    name = args.env.split("/")[-1].replace("-", "_").lower()
    from morph_env.render import save_gif
    save_gif(frames, out / f"demo_{name}.gif", fps=4)
    pick = np.linspace(0, len(frames) - 1, 4).round().astype(int)
    import matplotlib
    matplotlib.use("Agg")
    from PIL import Image
    Image.fromarray(np.concatenate([frames[i] for i in pick], axis=1)).save(out / f"demo_{name}.png")
    print(f"{'success' if info.get('is_success') else 'no success'} after {k} steps, "
          f"return {total:.2f}; wrote {out / f'demo_{name}.gif'} and .png")
    return info.get("is_success", False)


if __name__ == "__main__":
    main()
