"""``RomModel``: holds the arrays of B copies of one scene's rods and calls the kernels.

Stepping: ``step(pH_per_zone, T_per_zone, dt_s, tip_force_N=None, active=None)``
advances every (active) copy by one implicit quasi-static step of dt_s seconds with the
bath at the given pH and temperature per zone (scalars, (n_zones,) or (B, n_zones)) and
returns a ``StepStatus`` (arrays ``converged``, ``iterations``, ``substeps`` of shape
(B,); ``bool(status)`` is True when all converged). A copy whose step fails keeps its
committed state untouched. ``reset(indices=None)`` returns copies to the stress-free
straight reference at ``scene.ref_pH``; ``copy_state(src, dst)`` clones a copy.

State accessors (leading batch axis B; R rods = gripper fingers, else 1; scene frame,
mm, deg, K): ``node_positions_mm()`` (B, R, n_nodes, 3), ``centerline_mm(rod)``
(B, Lv + 1, 3) at the layer interfaces, ``tip_position_mm()`` / ``tip_tangent()``
(B, R, 3), ``bending_angle_deg()`` (B, R), ``curvature_per_mm()`` (B, R, n_el, 3)
material (Kx, Ky, Kz) per element, ``gel_effective_pH()`` / ``gel_swelling_ratio()``
(B, n_cells), ``temperatures_K()`` (B, n_zones), ``smp_modulus_MPa()`` (B, n_zones)
effective modulus at the zone temperature, ``smp_locked_stress_MPa()`` (B,) RMS of the
Maxwell-branch stress (what holds a locked shape), ``contact_force_N()`` (B, R),
``time_s`` (B,).

Time scales (physical units, for choosing an env's control interval):
* gel swelling: tau_gel = R^2 / D per cell (R = mean gel radius, D = 5e-10 m^2/s by
  default), 1.28e5 s = 36 h for R = 8 mm; ``tau_gel_s`` overrides it for all cells;
  ``equilibrium=True`` skips the kinetics (the gel is at once in equilibrium with the
  bath, the paper's quasi-static reading).
* SMP: relaxation a_T(T) tau_i (PLA preset: 15 s at 360 K, 429 s at 295 K); creep-back
  of a locked shape at 295 K ~ a_T tau E_0 / E_inf ~ 6e3 s.
* temperature: instantaneous by default (``tau_thermal_s=0``); a first-order lag
  otherwise.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import check_choice, check_int, check_scalar
from ..materials import _smp_kernels as _smpk
from ..materials.smp_params import get_smp_preset
from ..scenes.scene import Scene
from . import _planar
from . import _rod3d
from ._entry import compiled_entry
from ._inputs import first_outside, stage
from .gel_tables import gel_tables, pi_tables
from .section import CC_SIZE, build_sections, cell_constants

#: section laws (``section_law``): see the class docstring
SECTION_LAWS = ("compliant", "confined")

PH_RANGE = (0.0, 14.0)
T_RANGE_K = (200.0, 450.0)
DT_MAX_S = 1e12


@dataclass(frozen=True)
class StepStatus:
    """Outcome of one ``RomModel.step`` per copy: arrays of shape (B,)."""

    converged: np.ndarray
    iterations: np.ndarray
    substeps: np.ndarray

    @property
    def ok(self) -> bool:
        return bool(np.all(self.converged))

    def __bool__(self) -> bool:
        return self.ok


def _per_zone(name, value, B, nz, lo, hi, out):
    """Broadcast a scalar, (nz,) or (B, nz) stimulus into ``out`` (B, nz) and check it."""
    if isinstance(value, (float, int)) and not isinstance(value, bool):
        if not (lo <= value <= hi):
            raise ValueError(f"{name}={value!r} is outside the valid range [{lo}, {hi}]")
        out.fill(value)
        return out
    a = value if type(value) is np.ndarray and value.dtype == np.float64 else \
        np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        out[...] = a
        i = first_outside(out, lo, hi)
    else:                  # copy and check in one numba call; -2: neither (nz,) nor (B, nz)
        i = stage(a, out, lo, hi) if a.ndim <= 2 else -2
    if i == -2:
        raise ValueError(f"{name} has shape {a.shape}; expected a scalar, ({nz},) or ({B}, {nz})")
    if i >= 0:
        raise ValueError(f"{name} has entry {float(out.ravel()[i])!r} outside the valid range "
                         f"[{lo}, {hi}]")
    return out


class RomModel:
    """Reduced-order rod model of ``scene`` with ``batch_size`` independent copies.

    Args:
        scene: a ``solver.scenes.Scene``.
        batch_size: number of independent copies B (leading axis of every state array).
        elements_per_unit: two-node elements per unit layer (1, 2, 4 or 8).
        equilibrium: skip gel swelling kinetics (gel in equilibrium with the bath).
        tau_gel_s: gel time constant for every cell, s (None: R^2 / D per cell).
        gel_diffusivity_m2_s: D of tau = R^2 / D when ``tau_gel_s`` is None.
        tau_thermal_s: first-order thermal lag of the zones, s (0: instantaneous).
        kernel: 'auto' (planar for planar scenes), 'planar' or '3d'.
        rule: fibre rule, 'compact' (default; exact for the SMP, degree-3 gel rule),
            'compact5' (degree-5 gel rule) or 'dense' (verification).
        exact_gel: evaluate the Donnan law at every gel fibre instead of the table.
        section_law: 'confined' (default here, for the closed-form tests; the envs
            pass 'compliant', ``morph_env.presets.SECTION_LAW``): gel held at its
            reference lateral stretch, wall fibres linear in the engineering strain
            (``_section``), whatever the SMP's ``strain_law``. 'compliant' (the default
            of ``simulate_rom``): gel cores expand laterally against the nonlinear
            plane-strain response of their wall, wall fibres follow the FEM's Prony law
            in its finite-strain form (``SMPParams.strain_law``, ``_wall_law``) in
            uniaxial stress (``_cell_law``); checked against the FEM in
            ``experiments/rom_vs_fem.py``.
            About 2x the kernel time of 'confined'; the first model of a geometry also
            solves its wall sections (~1-3 s per distinct row, cached per process; a
            row whose 2D section stops converging before pH 8, e.g. three columns with
            xi_t >= 1 mm and the validation gel, takes 30-60 s and warns that its
            core-shift constants come from the states reached, ``core_shift``).
        newton_tol: residual tolerance (max norm), relative to E_0 * section area for
            forces and E_0 * area * width for moments (E_0: instantaneous SMP modulus).
            The default 1e-10 leaves strain errors ~1e-10 and tip-position errors
            ~1e-5 relative in the most flexible scenes; the closed-form tests use 1e-13.
        max_iterations, max_line_search, max_cutbacks: solver limits per (sub)step.
        T0_K: temperature of every zone after ``reset``.
        parallel: step batches of >= PARALLEL_MIN_BATCH copies on all numba threads
            (bit-identical to the serial loop: each copy is computed alone). Off by
            default: on the 2-core dev machine under load it was slower (measure with
            ``python -m experiments.bench_env``).
    """

    def __init__(self, scene: Scene, *, batch_size: int = 1, elements_per_unit: int = 2,
                 equilibrium: bool = False, tau_gel_s: float | None = None,
                 gel_diffusivity_m2_s: float = 5e-10, tau_thermal_s: float = 0.0,
                 kernel: str = "auto", rule: str = "compact", exact_gel: bool = False,
                 section_law: str = "confined",
                 newton_tol: float = 1e-10, max_iterations: int = 25,
                 max_line_search: int = 8, max_cutbacks: int = 12, T0_K: float = 295.0,
                 penalty_N_per_mm: float | None = None, penalty_onset_mm: float = 0.05,
                 parallel: bool = False):
        if not isinstance(scene, Scene):
            raise ValueError(f"scene={scene!r} must be a solver.scenes.Scene")
        self.scene = scene
        self.B = check_int("batch_size", batch_size, 1, 10**6)
        check_choice("elements_per_unit", elements_per_unit, (1, 2, 4, 8))
        check_choice("kernel", kernel, ("auto", "planar", "3d"))
        check_choice("rule", rule, ("compact", "compact5", "dense"))
        self.section_law = check_choice("section_law", section_law, SECTION_LAWS)
        self.equilibrium = bool(equilibrium)
        self.parallel = bool(parallel)
        self.tau_thermal_s = check_scalar("tau_thermal_s", tau_thermal_s, 0.0, 1e9)
        self.T0_K = check_scalar("T0_K", T0_K, *T_RANGE_K)
        if kernel == "auto":
            kernel = "planar" if (scene.planar and not scene.fingers) else "3d"
        if kernel == "planar" and (not scene.planar or scene.fingers):
            raise ValueError(f"kernel='planar' needs a planar scene without fingers "
                             f"(scene.plane={scene.plane!r})")
        self.kernel = kernel
        self.sec = build_sections(scene, elements_per_unit, rule, planar=(kernel == "planar"))
        s = self.sec
        self.n_el = s.n_el
        self.n_nodes = s.n_el + 1
        self.n_rods = s.n_rods
        self.n_zones = scene.n_zones
        self.n_cells = scene.n_cells
        # materials
        self.gp, self.P, self.Pu, self.lnJ = gel_tables(scene.gel, float(scene.ref_pH))
        self.smp = get_smp_preset(scene.smp)
        self.sp = np.array([self.smp.E_inf_MPa, self.smp.Tg_K, self.smp.C1, self.smp.C2_K,
                            self.smp.nu])
        self.pE = np.array(self.smp.prony_E_MPa)
        self.ptau = np.array(self.smp.prony_tau_s)
        self.nb = self.pE.shape[0]
        if tau_gel_s is None:
            Dg = check_scalar("gel_diffusivity_m2_s", gel_diffusivity_m2_s, 0.0, 1.0,
                              lo_open=True) * 1e6          # mm^2/s
            self.cell_tau = np.ascontiguousarray(s.cell_radius ** 2 / Dg)
        else:
            self.cell_tau = np.full(self.n_cells, check_scalar("tau_gel_s", tau_gel_s, 0.0,
                                                               1e15))
        E0 = self.smp.E0_MPa
        obj = scene.obj
        kpen = (obj.penalty_N_per_mm if obj is not None else 0.0) \
            if penalty_N_per_mm is None else check_scalar("penalty_N_per_mm",
                                                          penalty_N_per_mm, 0.0, 1e9)
        self.opts = np.zeros(_planar.OP_SIZE)
        self.opts[_planar.OP_TOL] = check_scalar("newton_tol", newton_tol, 1e-16, 1e-3)
        self.opts[_planar.OP_MAXIT] = check_int("max_iterations", max_iterations, 1, 1000)
        self.opts[_planar.OP_MAXLS] = check_int("max_line_search", max_line_search, 1, 60)
        self.opts[_planar.OP_MAXCUT] = check_int("max_cutbacks", max_cutbacks, 0, 60)
        self.opts[_planar.OP_TAUT] = self.tau_thermal_s
        self.opts[_planar.OP_EQUIL] = 1.0 if self.equilibrium else 0.0
        self.opts[_planar.OP_TABLE] = 0.0 if exact_gel else 1.0
        if self.section_law == "compliant":
            self.opts[_planar.OP_LAW] = 1.0
            self.PI, self.PIv = pi_tables(scene.gel, float(scene.ref_pH))
            self.pt_cc = cell_constants(scene, s, self.smp.nu, self.smp.strain_law,
                                        self.smp.E_inf_MPa)
        else:
            self.PI, self.PIv = self.P, self.Pu
            self.pt_cc = np.zeros((s.n_pts, CC_SIZE))
        self.opts[_planar.OP_FREF] = E0 * s.area_mm2
        self.opts[_planar.OP_LREF] = s.width_mm
        self.opts[_planar.OP_KPEN] = kpen
        self.opts[_planar.OP_DPEN] = check_scalar("penalty_onset_mm", penalty_onset_mm, 0.0,
                                                  100.0, lo_open=True)
        self.iu = 0 if s.plane == "xz" else 1
        self._y0 = np.zeros(s.n_pts)
        self._setup_contact()
        self._args = None
        self._alloc()
        self.reset()

    # ----------------------------------------------------------------- set-up
    def _setup_contact(self):
        """Object in every rod's local frame: centre (R, 3), axis (R, 3), kind, radius."""
        R = self.n_rods
        self.obj_c = np.zeros((R, 3))
        self.obj_a = np.zeros((R, 3))
        self.obj_kind = 0          # 0 none, 1 sphere, 2 cylinder
        self.obj_r = 0.0
        obj = self.scene.obj
        if obj is None or self.kernel != "3d":
            return
        self.obj_kind = 1 if obj.shape == "sphere" else 2
        self.obj_r = float(obj.radius_mm) + 0.5 * self.scene.D_mm
        c = np.asarray(obj.center_mm, dtype=float)
        a = np.asarray(obj.axis, dtype=float)
        a = a / np.linalg.norm(a)
        for r in range(R):
            Rm = self.sec.rod_rot[r]
            self.obj_c[r] = Rm.T @ (c - self.sec.rod_origin[r]) - self.sec.axis_offset
            self.obj_a[r] = Rm.T @ a

    def _alloc(self):
        B, s = self.B, self.sec
        n = self.n_nodes
        if self.kernel == "planar":
            self._Q = np.zeros((B, 1, n, 3))
        else:
            self._X = np.zeros((B, self.n_rods, n, 3))
            self._q = np.zeros((B, self.n_rods, n, 4))
            self._fc = np.zeros((B, self.n_rods, n))
        self._e = np.zeros((B, s.n_pts))
        self._h = np.zeros((B, s.n_pts, self.nb))
        self._g = np.zeros((B, self.n_rods * s.n_el, 3))
        self._hs = np.zeros((B, int(s.sh_off[-1]), 3, self.nb))
        self._sr = np.zeros((B, self.n_rods * s.n_el, 6))
        # gel state (gamma, s, lam, ds/dlam, P, dP, dgam, dkx, dky) and its Prony branch
        # stresses / k11 (core hoop, gradient, curvature shift x, y; ``_cell_law``)
        self._cq = np.zeros((B, s.n_pts, 9))
        self._cqh = np.zeros((B, s.n_pts, 4 * self.nb))
        self._pH = np.zeros((B, self.n_cells))
        self._in_pH = np.zeros((B, self.n_zones))
        self._in_T = np.zeros((B, self.n_zones))
        self._in_dt = np.zeros(B)
        self._in_F = np.zeros((B, 3))
        self._all = np.ones(B, dtype=np.bool_)
        self._act = np.ones(B, dtype=np.bool_)
        self._entry = None
        F = np.asarray(self.scene.tip_force_N, dtype=float)
        if F.shape != (3,) or not np.all(np.isfinite(F)):
            raise ValueError(f"scene.tip_force_N={self.scene.tip_force_N!r} must be 3 finite "
                             "numbers (N)")
        if self.kernel == "planar" and F[1 - self.iu] != 0.0:
            raise ValueError("scene.tip_force_N has an out-of-plane component; use "
                             "kernel='3d'")
        self._scene_F = F
        self._F_is_scene = False
        self._T = np.zeros((B, self.n_zones))
        self._F = np.zeros((B, 3))
        self._t = np.zeros(B)
        self._wbuf = self._ibuf = None
        self._work(1)

    def _work(self, nch):
        """Work buffers of the batch kernel (``_workspace``), >= nch rows (one per chunk);
        zero when allocated, and never written outside the kernels."""
        if self._wbuf is None or self._wbuf.shape[0] < nch:
            s = self.sec
            dims = (s.n_pts, self.nb, self._g.shape[1], self._hs.shape[1],
                    self._cq.shape[2], self._cqh.shape[2], self.n_cells, self.n_zones)
            if self.kernel == "planar":
                nf, ni = _planar.work_sizes(self.n_nodes, *dims)
            else:
                nf, ni = _rod3d.work_sizes(self.n_rods, self.n_nodes, *dims)
            self._wbuf = np.zeros((nch, nf))
            self._ibuf = np.zeros((nch, ni), dtype=np.int64)
            self._wrow, self._irow = self._wbuf[0], self._ibuf[0]
        return self._wbuf, self._ibuf

    def reset(self, indices=None, T_K: float | None = None):
        """Stress-free straight reference at ref_pH for all copies or ``indices``."""
        idx = slice(None) if indices is None else np.asarray(indices, dtype=np.int64)
        T0 = self.T0_K if T_K is None else check_scalar("T_K", T_K, *T_RANGE_K)
        z = np.arange(self.n_nodes) * self.sec.Le
        if self.kernel == "planar":
            self._Q[idx] = 0.0
            self._Q[idx, :, :, 1] = z
        else:
            self._X[idx] = 0.0
            self._X[idx, :, :, 2] = z
            self._q[idx] = 0.0
            self._q[idx, :, :, 0] = 1.0
            self._fc[idx] = 0.0
        for a in (self._e, self._h, self._g, self._hs, self._sr, self._cq, self._cqh,
                  self._F, self._t):
            a[idx] = 0.0
        self._cq[idx, :, 2] = 1.0                   # predictor base: lam = 1
        self._pH[idx] = float(self.scene.ref_pH)
        self._T[idx] = T0

    # ----------------------------------------------------------------- stepping
    def step(self, pH_per_zone, T_per_zone, dt_s, tip_force_N=None, active=None) -> StepStatus:
        """One implicit step of dt_s seconds for every active copy (see module doc).

        pH_per_zone, T_per_zone: scalar, (n_zones,) or (B, n_zones); dt_s: scalar or
        (B,), in [0, 1e12] s; tip_force_N: (3,) or (B, 3) dead load at the tip (N,
        scene frame; None: scene.tip_force_N), reached linearly over the step; active:
        optional (B,) bool mask (inactive copies are left untouched).
        """
        B, nz = self.B, self.n_zones
        pH = _per_zone("pH_per_zone", pH_per_zone, B, nz, *PH_RANGE, self._in_pH)
        T = _per_zone("T_per_zone", T_per_zone, B, nz, *T_RANGE_K, self._in_T)
        dt = self._in_dt
        if isinstance(dt_s, (float, int)) and not isinstance(dt_s, bool):
            ok = 0.0 <= dt_s <= DT_MAX_S
            dt.fill(dt_s if ok else 0.0)
        else:
            try:
                dt[...] = dt_s
            except (ValueError, TypeError):
                raise ValueError(f"dt_s must be a scalar or ({B},) array, got {dt_s!r}") \
                    from None
            ok = 0.0 <= dt.min() and dt.max() <= DT_MAX_S
        if not ok:
            raise ValueError(f"dt_s must be finite and in [0, {DT_MAX_S:g}] s, got {dt_s!r}")
        F = self._in_F
        if tip_force_N is None:
            if not self._F_is_scene:
                F[...] = self._scene_F
                self._F_is_scene = True
        else:
            self._F_is_scene = False
            try:
                F[...] = tip_force_N
            except (ValueError, TypeError):
                raise ValueError(f"tip_force_N must be a (3,) or ({B}, 3) array, "
                                 f"got {tip_force_N!r}") from None
            if not np.all(np.isfinite(F)):
                raise ValueError(f"tip_force_N must be finite, got {tip_force_N!r}")
            if self.kernel == "planar" and np.any(F[:, 1 - self.iu] != 0.0):
                raise ValueError("tip_force_N has an out-of-plane component; build the "
                                 "model with kernel='3d'")
        if active is None:
            act = self._all
        else:
            act = self._act
            act[...] = np.broadcast_to(np.asarray(active, dtype=np.bool_), (B,))
        conv = np.zeros(B, dtype=np.bool_)
        iters = np.zeros(B, dtype=np.int64)
        nsub = np.zeros(B, dtype=np.int64)
        self._run(pH, T, dt, F, act, conv, iters, nsub, own=True)
        if active is not None:
            conv[~act] = True
        return StepStatus(conv, iters, nsub)

    #: smallest batch split across threads (below it thread start-up costs more)
    PARALLEL_MIN_BATCH = 16

    def _n_chunks(self) -> int:
        """Chunks for the multi-core path: one per numba thread for large batches."""
        if self.B < self.PARALLEL_MIN_BATCH or not self.parallel:
            return 1
        import numba
        return int(min(numba.get_num_threads(), self.B))

    def _static_args(self):
        s = self.sec
        if self.kernel == "planar":
            return (s.n_el, s.Le, self.iu, s.pt_off, s.pt_u, self._y0, s.pt_ws, s.pt_wg,
                    s.pt_cell, s.sh_off, s.sh_cell, s.sh_As, s.sh_Ag, s.sh_Jw, s.sh_Jg,
                    self.pt_cc, s.cell_zone, self.cell_tau, self.gp, self.PI, self.PIv,
                    self.lnJ, self.sp, self.pE, self.ptau, self.opts)
        return (s.n_el, s.Le, s.pt_off, s.pt_x, s.pt_y, s.pt_ws, s.pt_wg, s.pt_cell,
                s.sh_off, s.sh_cell, s.sh_As, s.sh_Ag, s.sh_Jw, s.sh_Jg, self.pt_cc,
                s.cell_zone, self.cell_tau, self.gp, self.PI, self.PIv, self.lnJ, self.sp,
                self.pE,
                self.ptau, self.opts, s.rod_rot, self.obj_kind, self.obj_r, self.obj_c,
                self.obj_a)

    def _run(self, pH, T, dt, F, act, conv, iters, nsub, own=False):
        """Call the batch kernel. ``own``: the inputs are ``step``'s own staging arrays
        (``_in_*``, ``_all`` / ``_act``) and fresh status arrays, so the argument types
        never change and, after the first call, the compiled overload's entry point is
        called directly: numba's dispatch (typing ~55 arguments) cost ~2 us a step."""
        if self._args is None:
            self._args = self._static_args()
        nch = self._n_chunks()
        if nch > 1:
            from . import _parallel
            wb, ib = self._work(nch)
            if self.kernel == "planar":
                _parallel.planar_chunks(nch, self._Q, self._e, self._h, self._g, self._hs,
                                        self._sr, self._cq, self._cqh, self._pH, self._T,
                                        self._F, self._t, pH, T, dt, F, act, *self._args,
                                        conv, iters, nsub, wb, ib)
            else:
                _parallel.rod3d_chunks(nch, self._X, self._q, self._fc, self._e, self._h,
                                       self._g, self._hs, self._sr, self._cq, self._cqh,
                                       self._pH, self._T,
                                       self._F, self._t, pH, T, dt, F, act, *self._args,
                                       conv, iters, nsub, wb, ib)
            return
        if self.kernel == "planar":
            kern = _planar.batch_step
            a = (self._Q, self._e, self._h, self._g, self._hs, self._sr, self._cq, self._cqh,
                 self._pH, self._T, self._F, self._t, pH, T, dt, F, act, *self._args,
                 conv, iters, nsub, self._wrow, self._irow)
        else:
            kern = _rod3d.batch_step
            a = (self._X, self._q, self._fc, self._e, self._h, self._g, self._hs, self._sr,
                 self._cq, self._cqh, self._pH, self._T, self._F, self._t, pH, T, dt, F,
                 act, *self._args, conv, iters, nsub, self._wrow, self._irow)
        if own and self._entry:
            self._entry(*a)
            return
        kern(*a)
        if own and self._entry is None:
            self._entry = compiled_entry(kern, a)

    # ----------------------------------------------------------------- accessors
    @property
    def time_s(self) -> np.ndarray:
        return self._t.copy()

    def _local_nodes(self):
        """Node positions (B, R, n, 3) and tangents (B, R, n, 3) in the rods' frames,
        relative to the rod axis origin."""
        if self.kernel == "planar":
            Q = self._Q
            P = np.zeros(Q.shape[:3] + (3,))
            t = np.zeros_like(P)
            P[..., self.iu] = Q[..., 0]
            P[..., 2] = Q[..., 1]
            t[..., self.iu] = np.sin(Q[..., 2])
            t[..., 2] = np.cos(Q[..., 2])
            return P, t
        q = self._q
        w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
        t = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], -1)
        return self._X.copy(), t

    def _to_global(self, P, vec=False):
        R = self.sec.rod_rot                    # (R, 3, 3)
        out = np.einsum("rij,brnj->brni", R, P if vec else P + self.sec.axis_offset)
        if not vec:
            out += self.sec.rod_origin[None, :, None, :]
        return out

    def node_positions_mm(self) -> np.ndarray:
        """(B, R, n_nodes, 3) rod-axis node positions, scene frame, mm."""
        return self._to_global(self._local_nodes()[0])

    def centerline_mm(self, rod: int = 0) -> np.ndarray:
        """(B, Lv + 1, 3) section centres at the layer interfaces, scene frame, mm."""
        return self.node_positions_mm()[:, rod, ::self.sec.elements_per_unit]

    def tip_position_mm(self) -> np.ndarray:
        """(B, R, 3)."""
        return self.node_positions_mm()[:, :, -1]

    def tip_tangent(self) -> np.ndarray:
        """(B, R, 3) unit tip tangent (end-face normal), scene frame."""
        return self._to_global(self._local_nodes()[1], vec=True)[:, :, -1]

    def bending_angle_deg(self) -> np.ndarray:
        """(B, R) angle between the tip tangent and the rod's undeformed axis, deg."""
        t = self._local_nodes()[1][:, :, -1]
        return np.degrees(np.arccos(np.clip(t[..., 2] / np.linalg.norm(t, axis=-1), -1, 1)))

    def curvature_per_mm(self) -> np.ndarray:
        """(B, R, n_el, 3) material curvature (Kx, Ky, Kz) at the element midpoints."""
        if self.kernel == "planar":
            k = np.diff(self._Q[..., 2], axis=-1) / self.sec.Le
            out = np.zeros(k.shape + (3,))
            if self.iu == 0:
                out[..., 1] = k
            else:
                out[..., 0] = -k
            return out
        qa, qb = self._q[:, :, :-1], self._q[:, :, 1:]
        # relative rotation conj(qa) * qb
        w = np.sum(qa * qb, axis=-1)
        v = (qa[..., :1] * qb[..., 1:] - qb[..., :1] * qa[..., 1:]
             - np.cross(qa[..., 1:], qb[..., 1:]))
        sgn = np.where(w < 0, -1.0, 1.0)[..., None]
        v, w = v * sgn, np.abs(w)
        nv = np.linalg.norm(v, axis=-1, keepdims=True)
        ang = 2 * np.arctan2(nv, w[..., None])
        psi = np.where(nv > 1e-300, v / np.maximum(nv, 1e-300) * ang, 2 * v)
        return psi / self.sec.Le

    def gel_effective_pH(self) -> np.ndarray:
        """(B, n_cells) pH each cell's gel is in equilibrium with (kinetics state)."""
        return self._pH.copy()

    def gel_swelling_ratio(self) -> np.ndarray:
        """(B, n_cells) free-swelling linear stretch at the effective pH relative to the
        reference (ref_pH) state: (J_free(pH_eff) / J_free(ref_pH))^(1/3)."""
        from ._gel_fiber import jfree_ln
        ph0, dph = self.gp[12], self.gp[13]
        ref = jfree_ln(float(self.scene.ref_pH), ph0, dph, self.lnJ)
        v = np.vectorize(lambda p: jfree_ln(p, ph0, dph, self.lnJ))(self._pH)
        return np.exp((v - ref) / 3.0)

    def temperatures_K(self) -> np.ndarray:
        """(B, n_zones) zone temperatures."""
        return self._T.copy()

    def smp_modulus_MPa(self) -> np.ndarray:
        """(B, n_zones) effective SMP modulus E_eff(T) (the preset's t_obs definition)."""
        flat = np.ascontiguousarray(self._T.reshape(-1))
        out = np.empty_like(flat)
        p = self.smp
        _smpk.effective_modulus_many(flat, p.Tg_K, p.C1, p.C2_K, p.E_inf_MPa, self.pE,
                                     self.ptau, p.t_obs_s, out)
        return out.reshape(self._T.shape)

    def smp_locked_stress_MPa(self) -> np.ndarray:
        """(B,) RMS over the wall points of the branch (non-equilibrium) SMP stress:
        the stress that holds a locked shape; ~0 when rubbery and relaxed."""
        w = np.abs(self.sec.pt_ws)
        hs = self._h.sum(axis=-1)
        return np.sqrt((w * hs ** 2).sum(axis=-1) / max(w.sum(), 1e-300))

    def contact_force_N(self) -> np.ndarray:
        """(B, R) total normal contact force on each rod (3D kernel with an object)."""
        if self.kernel != "3d":
            return np.zeros((self.B, self.n_rods))
        return self._fc.sum(axis=-1)

    def copy_state(self, src: int, dst: int):
        """Copy the committed state of copy ``src`` into copy ``dst``."""
        names = ["_e", "_h", "_g", "_hs", "_sr", "_cq", "_cqh", "_pH", "_T", "_F", "_t"]
        names += ["_Q"] if self.kernel == "planar" else ["_X", "_q", "_fc"]
        for nm in names:
            a = getattr(self, nm)
            a[dst] = a[src]
