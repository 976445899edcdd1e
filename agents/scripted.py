"""Scripted and model-based policies for the morph_env tasks (no learning, no torch).

``EquilibriumPolicy`` is model-based: at each reset it searches, with batched ROM
equilibrium solves, for the zone pH pattern whose equilibrium shape best matches the
episode's target, applies it with the SMP rubbery, and cools every zone (locks) once
the slowly swelling structure is within half the task tolerance of the target.
``Table1Policy`` replays the paper's Table 1 protocol (pH 2 -> 8 at 360 K, then 295 K).
"""
from __future__ import annotations

import numpy as np

from morph_env.stimulus import stimulus_to_action
from morph_env.tasks import equilibrium_shapes, signed_plane_angle_deg


def _pose_cost(task, model, targets):
    """(B,) task error of each equilibrium copy against one target."""
    if hasattr(task, "library"):                   # Curl
        tip = model.tip_position_mm()[:, 0] / task.L
        tan = model.tip_tangent()[:, 0]
        d = np.linalg.norm(tip - targets[:3], axis=1)
        c = np.clip(tan @ targets[3:], -1, 1)
        return d + 0.5 * (1 - c)
    phi = signed_plane_angle_deg(model.tip_tangent()[:, 0], task.plane)
    return np.abs(phi - targets[0]) / abs(task.phi_max)


class EquilibriumPolicy:
    """Model-based controller: plan the pH pattern, actuate, then lock."""

    def __init__(self, env, n_candidates: int = 256, n_rounds: int = 4, seed: int = 0):
        u = env.unwrapped
        self.scene, self.task, self.ranges = u.scene, u.task, u.ranges
        self.core = u.core
        self.section_law = u.section_law
        self.nz = self.scene.n_zones
        self.n_candidates, self.n_rounds = n_candidates, n_rounds
        self.rng = np.random.default_rng(seed)
        self.pattern = None
        self.locking = False

    def plan(self, target) -> np.ndarray:
        r = self.ranges
        best, best_cost = None, np.inf
        cand = self.rng.uniform(r.pH_min, r.pH_max, (self.n_candidates, self.nz))
        scale = 0.5 * (r.pH_max - r.pH_min)
        for _ in range(self.n_rounds):
            m, ok = equilibrium_shapes(self.scene, cand, r.T_max_K,
                                       section_law=self.section_law)
            cost = np.where(ok, _pose_cost(self.task, m, target), np.inf)
            i = int(np.argmin(cost))
            if cost[i] < best_cost:
                best, best_cost = cand[i].copy(), float(cost[i])
            scale *= 0.4
            cand = np.clip(best + self.rng.normal(0, scale, cand.shape), r.pH_min, r.pH_max)
            cand[0] = best
        self.plan_cost = best_cost
        return best

    def reset(self, info):
        self.pattern = self.plan(np.asarray(info["target"]))
        self.locking = False

    def _close_enough(self) -> bool:
        t = self.task
        if hasattr(t, "library"):
            d, c = t.errors(self.core)
            return bool(d[0] <= 0.5 * t.pos_tol and c[0] >= np.cos(0.5 * np.arccos(t.cos_tol)))
        return bool(abs(t.angle(self.core)[0] - self.core.targets[0, 0]) <= 0.5 * t.tol)

    def __call__(self, obs=None, info=None) -> np.ndarray:
        if self.pattern is None:
            raise RuntimeError("call reset(info) at the start of each episode")
        r = self.ranges
        if not self.locking and self._close_enough():
            self.locking = True
        T = np.full(self.nz, r.T_min_K if self.locking else r.T_max_K)
        return stimulus_to_action(self.pattern, T, r)


class Table1Policy:
    """The paper's Table 1: pH 3, 4, ..., 8 at 360 K (one step each), then 295 K."""

    def __init__(self, env):
        u = env.unwrapped
        self.ranges, self.nz = u.ranges, u.scene.n_zones
        self.k = 0

    def reset(self, info=None):
        self.k = 0

    def __call__(self, obs=None, info=None) -> np.ndarray:
        self.k += 1
        pH = min(2.0 + self.k, 8.0)
        T = 360.0 if self.k <= 6 else 295.0
        pH = float(np.clip(pH, self.ranges.pH_min, self.ranges.pH_max))
        T = float(np.clip(T, self.ranges.T_min_K, self.ranges.T_max_K))
        return stimulus_to_action(np.full(self.nz, pH), np.full(self.nz, T), self.ranges)


def run_episode(env, policy, seed=None, render=False, max_steps=10_000):
    """Roll one episode; returns (total reward, steps, success, frames, last info)."""
    obs, info = env.reset(seed=seed)
    policy.reset(info)
    frames = [env.render()] if render else []
    total, steps = 0.0, 0
    while steps < max_steps:
        obs, r, term, trunc, info = env.step(policy(obs, info))
        total += r
        steps += 1
        if render:
            frames.append(env.render())
        if term or trunc:
            break
    return total, steps, bool(info.get("is_success", False)), frames, info
