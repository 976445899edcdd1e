"""Targets, rewards and success tests of the three tasks, vectorised over copies.

Each task draws targets only from generators handed to it (the envs' ``np_random``)
and returns every reward term by name so the envs can put them in ``info``.
Reachable targets come from the model itself: at construction each task runs the ROM
to equilibrium under stimulus patterns inside the action ranges, so a target is never
asked of the structure that its stimuli cannot produce.
"""
from __future__ import annotations

import numpy as np

from solver.rom import RomModel

from ._envk import pose_errors
from .presets import SECTION_LAW

SUCCESS_BONUS = 10.0
EQUILIBRIUM_DT_S = 1e6     # one long step: gel and SMP at equilibrium with the bath


def equilibrium_shapes(scene, pH: np.ndarray, T_K: float, elements_per_unit: int = 1,
                       section_law: str = SECTION_LAW):
    """Run B = len(pH) copies to equilibrium under pH (B, n_zones) at T_K (with the env's
    ROM section law, so targets are reachable by the env's own physics).

    Returns (model, converged) with the model holding the B equilibrium states.
    """
    pH = np.atleast_2d(np.asarray(pH, dtype=float))
    m = RomModel(scene, batch_size=pH.shape[0], equilibrium=True,
                 elements_per_unit=elements_per_unit, T0_K=T_K, section_law=section_law)
    st = m.step(pH, T_K, EQUILIBRIUM_DT_S)
    return m, st.converged


def signed_plane_angle_deg(tangent: np.ndarray, plane: str | None) -> np.ndarray:
    """(B,) signed rotation of the tip tangent from +z inside ``plane`` ('xz' or 'yz')."""
    u = tangent[..., 0] if plane != "yz" else tangent[..., 1]
    return np.degrees(np.arctan2(u, tangent[..., 2]))


class BendTask:
    """Reach a target bending angle phi* (deg) and lock it (all zones below Tg - 10 K)."""

    target_dim = 1

    def __init__(self, scene, ranges, *, target_fraction=(0.2, 0.9), tolerance_deg=None,
                 elements_per_unit=1, section_law=SECTION_LAW):
        m, ok = equilibrium_shapes(scene, np.full((1, scene.n_zones), ranges.pH_max),
                                   ranges.T_max_K, elements_per_unit, section_law)
        if not ok.all():
            raise RuntimeError("Bend task: the ROM did not converge at full actuation")
        self.plane = scene.plane
        self.phi_max = float(signed_plane_angle_deg(m.tip_tangent()[:, 0], self.plane)[0])
        if abs(self.phi_max) < 1.0:
            raise ValueError(f"the scene bends only {self.phi_max:.3f} deg at full actuation "
                             f"(pH {ranges.pH_max}); choose a preset with larger deformation")
        self.lo, self.hi = target_fraction
        self.tol = max(1.0, 0.03 * abs(self.phi_max)) if tolerance_deg is None else tolerance_deg

    def sample_target(self, rng) -> np.ndarray:
        return np.array([self.phi_max * rng.uniform(self.lo, self.hi)])

    def target_obs(self, targets):
        return targets / abs(self.phi_max)

    def angle(self, core) -> np.ndarray:
        return signed_plane_angle_deg(core.tan[:, 0], self.plane)

    def evaluate(self, core):
        err = np.abs(self.angle(core) - core.targets[:, 0])
        success = (err <= self.tol) & core._locked
        terms = {"reward_tracking": -err / abs(self.phi_max),
                 "reward_success": SUCCESS_BONUS * success}
        return terms, success


class CurlTask:
    """Reach a target tip pose (position and tangent) and lock it.

    Targets are equilibrium poses of the same structure under random zone pH patterns
    (a library of ``n_targets`` drawn once with a fixed seed, so the task is the same
    for every env instance); each episode picks one with the env's generator.
    """

    target_dim = 6

    def __init__(self, scene, ranges, *, n_targets=64, library_seed=0, pos_tol=0.05,
                 angle_tol_deg=10.0, elements_per_unit=1, patterns=None,
                 section_law=SECTION_LAW):
        rng = np.random.default_rng(library_seed)
        if patterns is None:
            patterns = rng.uniform(ranges.pH_min, ranges.pH_max, size=(n_targets, scene.n_zones))
            patterns[0] = ranges.pH_max            # the fully actuated pose is always in
        m, ok = equilibrium_shapes(scene, patterns, ranges.T_max_K, elements_per_unit,
                                   section_law)
        L = scene.length_mm
        tip = m.tip_position_mm()[:, 0] / L
        tan = m.tip_tangent()[:, 0]
        lib = np.concatenate([tip, tan], axis=1)[ok]
        if lib.shape[0] == 0:
            raise RuntimeError("Curl task: no target pose converged")
        base_tip = np.array([0.0, 0.0, 1.0])
        spread = np.linalg.norm(lib[:, :3] - base_tip, axis=1).max()
        if spread < 0.02:
            raise ValueError(f"the scene's tip moves only {spread * L:.3f} mm at most; choose a "
                             "preset with larger deformation")
        self.library = lib
        self.L = L
        self.pos_tol = pos_tol
        self.cos_tol = np.cos(np.radians(angle_tol_deg))

    def sample_target(self, rng) -> np.ndarray:
        return self.library[rng.integers(self.library.shape[0])].copy()

    def target_obs(self, targets):
        return targets

    def errors(self, core):
        B = core.tip.shape[0]
        d, c = np.empty(B), np.empty(B)
        pose_errors(core.tip[:, 0], core.tan[:, 0], core.targets, 1.0 / self.L, d, c)
        return d, c

    def evaluate(self, core):
        d, c = self.last_errors = self.errors(core)
        success = (d <= self.pos_tol) & (c >= self.cos_tol) & core._locked
        terms = {"reward_position": -d, "reward_orientation": -0.5 * (1.0 - c),
                 "reward_success": SUCCESS_BONUS * success}
        return terms, success


class GraspTask:
    """Close the fingers on the object, lock, and hold it against a pull.

    Hold (quasi-static, the object is fixed in the model): after locking, the pull
    force F_pull is resisted by friction, capacity mu * sum(normal contact forces); the
    grasp holds when every finger touches the object and the capacity exceeds F_pull.
    The pull is applied (``pull_on``) once every zone is locked.
    """

    target_dim = 1

    def __init__(self, scene, ranges, *, pull_force_N=0.3, contact_threshold_N=1e-3):
        if scene.obj is None or not scene.fingers:
            raise ValueError("GraspTask needs a gripper scene with an object")
        self.mu = max(scene.obj.friction, 1e-6)
        self.F_pull = float(pull_force_N)
        self.fmin = float(contact_threshold_N)

    def sample_target(self, rng) -> np.ndarray:
        return np.array([self.F_pull])

    def target_obs(self, targets):
        return targets / max(self.F_pull, 1e-9)

    def evaluate(self, core):
        fc = core.model.contact_force_N()                       # (B, R)
        touching = fc > self.fmin
        enclose = touching.mean(axis=1)
        capacity = self.mu * fc.sum(axis=1)
        pull_on = core._locked
        hold = pull_on & touching.all(axis=1) & (capacity >= self.F_pull)
        terms = {"reward_enclose": enclose,
                 "reward_contact": np.minimum(capacity / max(self.F_pull, 1e-9), 1.0),
                 "reward_hold": 2.0 * hold,
                 "reward_success": SUCCESS_BONUS * hold}
        return terms, hold
