"""Material adapters of the FEM solver: one per element region, one common interface.

    adapter.bind(npts, S_out=None, D_out=None)   # once, by the solver
    S, D, nbad = adapter.evaluate(F (npts,3,3), ctx)   # PK2 Voigt (npts,6), dS/dE (npts,6,6)
    adapter.commit()                              # accept the last evaluate (history laws)
    st = adapter.get_state(); adapter.set_state(st)   # snapshot / roll back

``evaluate`` never changes the committed state: history laws compute the trial state
from the committed one and keep it until ``commit``. ``ctx`` is a
:class:`MaterialContext` of per-point arrays of the adapter's own points.
Voigt order (11, 22, 33, 12, 23, 13), engineering shear strains (dS = D dE).
``nbad`` counts points where the law is outside its domain (gel J <= 1, det F <= 0):
the solver treats nbad > 0 as a failed trial and cuts its step.
"""
from __future__ import annotations


import numpy as np

from ..materials import _gel_stress
from ..materials.gel import GelLaw, ph_to_x
from ..materials.gel_params import PAA_PAPER, GelParams


class MaterialContext:
    """Per-point loading of one region for one (sub)step.

    pH, T, T_old: (npts,) arrays (pH at the end of the step, temperature at the start
    and end of the step, K); dt: step length, s; time: time at the end of the step, s.
    """

    __slots__ = ("pH", "T", "T_old", "dt", "time")

    def __init__(self, pH, T, T_old, dt=0.0, time=0.0):
        self.pH = pH
        self.T = T
        self.T_old = T_old
        self.dt = float(dt)
        self.time = float(time)


class MaterialAdapter:
    """Base class: buffers and the no-history defaults."""

    has_history = False
    name = "material"
    #: element used for this region when the solver is built with element="auto"
    default_element = "hex8i"

    def bind(self, npts: int, S_out=None, D_out=None):
        self.npts = int(npts)
        self.S = np.zeros((npts, 6)) if S_out is None else S_out
        self.D = np.zeros((npts, 6, 6)) if D_out is None else D_out
        return self

    def evaluate(self, F, ctx):  # pragma: no cover - interface
        raise NotImplementedError

    def commit(self):
        pass

    def get_state(self):
        return None

    def set_state(self, state):
        pass

    def describe(self) -> str:
        return self.name


def _det3(F):
    return (F[:, 0, 0] * (F[:, 1, 1] * F[:, 2, 2] - F[:, 1, 2] * F[:, 2, 1])
            - F[:, 0, 1] * (F[:, 1, 0] * F[:, 2, 2] - F[:, 1, 2] * F[:, 2, 0])
            + F[:, 0, 2] * (F[:, 1, 0] * F[:, 2, 1] - F[:, 1, 1] * F[:, 2, 0]))


def isotropic_voigt_D(E: float, nu: float) -> np.ndarray:
    """6x6 isotropic elasticity matrix (engineering shear), MPa."""
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[[0, 1, 2], [0, 1, 2]] += 2 * mu
    D[[3, 4, 5], [3, 4, 5]] = mu
    return D


class SVKAdapter(MaterialAdapter):
    """St Venant-Kirchhoff (E, nu) with an optional isotropic eigenstretch F = F_e F_0.

    F_0 = s I with s = stretch0 * (1 + alpha (T - T_ref)) (thermal-like mismatch; T from
    the context). With W = s^3 W_e(E_e), E_e = (C / s^2 - I) / 2:
    S = s S_e, D = D_e / s. For verification and simple elastic parts.
    """

    name = "svk"

    def __init__(self, E: float, nu: float, *, stretch0: float = 1.0, alpha: float = 0.0,
                 T_ref: float = 293.15):
        if not (E > 0 and -1 < nu < 0.5):
            raise ValueError(f"SVK needs E > 0 and -1 < nu < 0.5, got E={E}, nu={nu}")
        self.E, self.nu = float(E), float(nu)
        self.stretch0, self.alpha, self.T_ref = float(stretch0), float(alpha), float(T_ref)
        self.D0 = isotropic_voigt_D(E, nu)

    def describe(self):
        return f"svk(E={self.E:g} MPa, nu={self.nu:g})"

    def evaluate(self, F, ctx):
        S, D = self.S, self.D
        if self.alpha != 0.0:
            s = self.stretch0 * (1.0 + self.alpha * (np.asarray(ctx.T) - self.T_ref))
        else:
            s = np.full(F.shape[0], self.stretch0)
        C = np.einsum("nki,nkj->nij", F, F)
        is2 = 1.0 / (s * s)
        Ee = np.empty((F.shape[0], 6))
        Ee[:, 0] = 0.5 * (C[:, 0, 0] * is2 - 1.0)
        Ee[:, 1] = 0.5 * (C[:, 1, 1] * is2 - 1.0)
        Ee[:, 2] = 0.5 * (C[:, 2, 2] * is2 - 1.0)
        Ee[:, 3] = C[:, 0, 1] * is2
        Ee[:, 4] = C[:, 1, 2] * is2
        Ee[:, 5] = C[:, 0, 2] * is2
        np.matmul(Ee, self.D0.T, out=S)
        S *= s[:, None]
        D[:] = self.D0[None] / s[:, None, None]
        nbad = int(np.count_nonzero(~(_det3(F) > 0.0)))
        return S, D, nbad


class GelAdapter(MaterialAdapter):
    """pH gel (Marcombe et al.) on the swollen reference of ``ref_pH``.

    The mesh geometry is the free-swollen geometry at ``ref_pH``; ctx.pH (per point)
    is the bath pH. Calls the raw kernel ``_gel_stress.gel_pk2`` (no validation per
    iteration; pH is validated once per step by the solver).
    """

    name = "gel"
    # hex8i gel elements lose stability in laterally confined swelling (measured, see
    # solver.fem._hex8); the gel is compressible (nu ~ 0.2) and 1e4x softer than the
    # walls, so plain hex8 costs it nothing in bending
    default_element = "hex8"

    def __init__(self, params: GelParams = PAA_PAPER, ref_pH: float = 2.0, law: GelLaw = None):
        self.law = law if law is not None else GelLaw(params, ref_pH)
        self.params = self.law.params
        self.lam0 = self.law.lam0
        self._args = self.law._args
        self._kTv = self.params.kT_over_v_MPa

    def describe(self):
        p = self.params
        return (f"gel(Nv={p.Nv:g}, chi={p.chi:g}, f={p.f:g}, Ka={p.Ka:.3g}, "
                f"salt={p.salt_molar:g} M, ref_pH={self.law.ref_pH:g})")

    def evaluate(self, F, ctx):
        xH = np.ascontiguousarray(ph_to_x(ctx.pH), dtype=float)
        if xH.ndim == 0:
            xH = np.full(F.shape[0], float(xH))
        Fc = F if F.flags.c_contiguous else np.ascontiguousarray(F)
        nbad = _gel_stress.gel_pk2(Fc, xH, self.lam0, *self._args, self._kTv, self.S, self.D)
        return self.S, self.D, int(nbad)


def wlf_shift(T, Tg: float, C1: float, C2: float):
    """WLF shift factor a_T (log10 a_T = -C1 (T - Tg) / (C2 + T - Tg)); T in K."""
    dT = np.asarray(T, dtype=float) - Tg
    return np.power(10.0, -C1 * dT / (C2 + dT))


class SMPAdapter(MaterialAdapter):
    """Generalised-Maxwell SMP with WLF shift, via the kernel

        smp_pk2(F, E_old, h_old, dxi, E_inf, E, tau, nu, S, D, E_new, h_new)

    of ``solver.materials._smp_kernels`` (imported lazily on first use; pass
    ``kernel=`` to supply another implementation with the same signature).
    State per point: Green-Lagrange strain E (npts,6) and branch stresses h
    (npts,nb,6) at the last commit. Reduced time increment dxi = dt / a_T(T_mid),
    T_mid = (T_old + T) / 2, a_T from ``shift`` (callable T -> a_T) or WLF(Tg, C1, C2).
    """

    name = "smp"
    has_history = True

    def __init__(self, E_inf: float, E_branches, tau_branches, nu: float, *,
                 shift=None, wlf=None, kernel=None):
        self.E_inf = float(E_inf)
        self.E_br = np.ascontiguousarray(E_branches, dtype=float).reshape(-1)
        self.tau = np.ascontiguousarray(tau_branches, dtype=float).reshape(-1)
        if self.E_br.shape != self.tau.shape:
            raise ValueError("E_branches and tau_branches must have the same length")
        self.nu = float(nu)
        if shift is None:
            if wlf is None:
                raise ValueError("SMPAdapter needs shift=callable(T)->a_T or wlf=(Tg, C1, C2)")
            Tg, C1, C2 = wlf
            shift = lambda T: wlf_shift(T, Tg, C1, C2)  # noqa: E731
        self.shift = shift
        self._kernel = kernel

    @classmethod
    def from_params(cls, p="pla", kernel=None):
        """From an ``SMPParams`` or preset name of ``solver.materials.smp_params``
        (E_inf_MPa, prony_E_MPa, prony_tau_s, nu, WLF Tg_K/C1/C2_K with the law's
        clamp of log10 a_T, and its ``strain_law``'s kernel), imported lazily."""
        from ..materials import _smp_kernels as _k
        from ..materials.smp_params import get_smp_preset
        P = get_smp_preset(p)

        def shift(T, P=P):
            T = np.ascontiguousarray(np.atleast_1d(np.asarray(T, dtype=float)))
            out = np.empty(T.shape[0])
            _k.log10_shift_many(T, P.Tg_K, P.C1, P.C2_K, out)
            return np.power(10.0, out)

        ad = cls(P.E_inf_MPa, P.prony_E_MPa, P.prony_tau_s, P.nu, shift=shift,
                 kernel=_k.pk2_kernel(P.strain_law) if kernel is None else kernel)
        ad.params = P
        return ad

    def describe(self):
        return f"smp(E_inf={self.E_inf:g} MPa, {self.E_br.size} branches, nu={self.nu:g})"

    @property
    def kernel(self):
        if self._kernel is None:
            from ..materials._smp_kernels import smp_pk2   # lazy: written elsewhere
            self._kernel = smp_pk2
        return self._kernel

    def bind(self, npts, S_out=None, D_out=None):
        super().bind(npts, S_out, D_out)
        nb = self.E_br.size
        self.E_old = np.zeros((npts, 6))
        self.h_old = np.zeros((npts, nb, 6))
        self.E_new = np.zeros((npts, 6))
        self.h_new = np.zeros((npts, nb, 6))
        return self

    def evaluate(self, F, ctx):
        Tm = 0.5 * (np.asarray(ctx.T, dtype=float) + np.asarray(ctx.T_old, dtype=float))
        aT = np.asarray(self.shift(Tm), dtype=float)
        dxi = np.ascontiguousarray(np.broadcast_to(ctx.dt / aT, (F.shape[0],)), dtype=float)
        Fc = F if F.flags.c_contiguous else np.ascontiguousarray(F)
        r = self.kernel(Fc, self.E_old, self.h_old, dxi, self.E_inf, self.E_br, self.tau,
                        self.nu, self.S, self.D, self.E_new, self.h_new)
        nbad = int(r) if r is not None else 0
        nbad += int(np.count_nonzero(~(_det3(F) > 0.0)))
        return self.S, self.D, nbad

    def commit(self):
        self.E_old[:] = self.E_new
        self.h_old[:] = self.h_new

    def get_state(self):
        return (self.E_old.copy(), self.h_old.copy())

    def set_state(self, state):
        self.E_old[:] = state[0]
        self.h_old[:] = state[1]
