"""Env throughput: steps/s of each env and of its vector env, beside Pendulum-v1.

Run:  python -m experiments.bench_env [--out FILE.json] [--quick]
Random actions, autoreset; warm JIT (one warm-up run first). "vector-2thr" rows split
the batch over numba's threads (``parallel=True``). Every row steps the envs' default
section law (``morph_env.presets.SECTION_LAW``) but one single-env and one 256-copy
vector row per env with the faster ``confined`` law beside it. Ratios are against
gymnasium's Pendulum-v1 measured in the same process, since the machine is noisy.
"""
from __future__ import annotations

import argparse
import json
import platform
import time

import gymnasium as gym
import numpy as np

import morph_env  # noqa: F401
from morph_env.presets import SECTION_LAW

IDS = ["morph_env/Bend-v0", "morph_env/Curl-v0", "morph_env/Grasp-v0"]


def single_rate(env_id, seconds, **make_kw):
    env = gym.make(env_id, **make_kw)
    env.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1, 1, (1024,) + env.action_space.shape).astype(np.float32)
    for a in acts[:20]:
        env.step(a)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(50):
            _, _, te, tr, _ = env.step(acts[n % 1024])
            n += 1
            if te or tr:
                env.reset()
    return n / (time.perf_counter() - t0)


def vector_rate(env_id, N, seconds, parallel=False, **make_kw):
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point",
                        parallel=parallel, **make_kw)
    venv.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1, 1, (8, N) + venv.single_action_space.shape).astype(np.float32)
    for a in acts[:3]:
        venv.step(a)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        venv.step(acts[n % 8])
        n += 1
    return n * N / (time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args(argv)
    sec = 0.5 if args.quick else args.seconds
    Ns = (1, 16) if args.quick else (1, 16, 256, 1024)
    pend = single_rate("Pendulum-v1", sec)
    rows = [{"env": "Pendulum-v1", "mode": "single", "num_envs": 1, "steps_per_s": pend,
             "ratio_to_pendulum": 1.0}]
    for env_id in IDS:
        for law in (SECTION_LAW, "confined"):
            r = single_rate(env_id, sec, section_law=law)
            rows.append({"env": env_id, "mode": "single", "num_envs": 1, "section_law": law,
                         "steps_per_s": r, "ratio_to_pendulum": r / pend})
        for N in Ns:
            for par in ((False, True) if N >= 256 else (False,)):
                r = vector_rate(env_id, N, sec, par)
                rows.append({"env": env_id, "mode": "vector-2thr" if par else "vector",
                             "num_envs": N, "section_law": SECTION_LAW, "steps_per_s": r,
                             "ratio_to_pendulum": r / pend})
        N = Ns[-1] if args.quick else 256
        r = vector_rate(env_id, N, sec, section_law="confined")
        rows.append({"env": env_id, "mode": "vector", "num_envs": N, "section_law": "confined",
                     "steps_per_s": r, "ratio_to_pendulum": r / pend})
    print(f"{'env':22s} {'mode':11s} {'law':9s} {'N':>5s} {'env-steps/s':>12s} "
          f"{'x Pendulum':>10s}")
    for r in rows:
        print(f"{r['env']:22s} {r['mode']:11s} {r.get('section_law', ''):9s} "
              f"{r['num_envs']:5d} {r['steps_per_s']:12.0f} {r['ratio_to_pendulum']:10.3f}")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump({"machine": platform.processor() or platform.machine(),
                       "seconds_per_case": sec, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
