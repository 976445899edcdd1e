"""Verification of the total-Lagrangian FEM core (solver.fem.solver / _hex8 / materials).

Every reference here is independent of the solver: finite differences, closed forms
(homogeneous swelling, SVK uniaxial stretch, Timoshenko bilayer and beam, Prony
relaxation), a scalar brentq solve of the gel kernel, and scikit-fem on the same mesh.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from solver.fem import _hex8
from solver.fem._box import box_mesh, ring_mesh
from solver.fem._verify import (fit_circle_2d, skfem_linear_elastic,
                                timoshenko_bilayer_curvature, timoshenko_cantilever_tip)
from solver.fem.materials import GelAdapter, MaterialContext, SMPAdapter, SVKAdapter
from solver.fem.solver import FEMSolver
from solver.materials import _gel_stress, free_swelling_stretch
from solver.materials.gel import GelLaw, ph_to_x
from solver.materials.smp_params import get_smp_preset

TOL = 1e-9


def _one(X, H, mat, element="auto", **kw):
    return FEMSolver(X, H, np.zeros(len(H), int), {0: mat}, element=element, **kw)


# ----------------------------------------------------------------- element level
@pytest.mark.parametrize("nenh", [0, 3])
@pytest.mark.parametrize("law", ["svk", "gel", "smp", "smp_nh"])
def test_element_tangent_matches_finite_differences(nenh, law):
    rng = np.random.default_rng(1)
    X, H = box_mesh(1, 1, 1, 1.0, 1.2, 0.8)
    X = X[H[0]] + 0.08 * rng.standard_normal((8, 3))      # distorted, local = global
    H = np.arange(8)[None]
    mat = {"svk": lambda: SVKAdapter(100.0, 0.3, stretch0=1.02),
           "gel": lambda: GelAdapter(ref_pH=2.0),
           "smp": lambda: SMPAdapter.from_params("pla"),
           "smp_nh": lambda: SMPAdapter.from_params(
               get_smp_preset("pla").with_(strain_law="neo_hookean"))}[law]().bind(8)
    if law in ("smp", "smp_nh"):
        mat.E_old[:] = 1e-3 * rng.standard_normal((8, 6))
        mat.h_old[:] = 0.5 * rng.standard_normal(mat.h_old.shape)
    ctx = MaterialContext(np.full(8, 5.0), np.full(8, 340.0), np.full(8, 330.0), dt=30.0)
    dNdX, wdet, G = np.zeros((1, 8, 8, 3)), np.zeros((1, 8)), np.zeros((1, 8, 3, 3))
    ne = np.array([nenh])
    assert _hex8.precompute_geometry(X, H, _hex8.GAUSS_POINTS, _hex8.GAUSS_WEIGHTS, ne,
                                     dNdX, wdet, G) == 0
    nen = 8 + nenh
    nd = 3 * nen

    def ev(q):
        a = np.zeros((1, 3, 3))
        a[0].flat[:3 * nenh] = q[24:]
        F = np.zeros((1, 8, 3, 3))
        _hex8.deformation_gradients(q[:24].reshape(8, 3), a, H, dNdX, G, ne, F)
        S, D, nb = mat.evaluate(F.reshape(-1, 3, 3), ctx)
        assert nb == 0
        Ke, fe = np.zeros((nd, nd)), np.zeros(nd)
        _hex8.element_matrices(0, H, dNdX, wdet, G, nenh, F, S.reshape(1, 8, 6).copy(),
                               D.reshape(1, 8, 6, 6).copy(), True, Ke, fe,
                               np.zeros((nen, 6, 3)), np.zeros((nen, 6, 3)))
        return fe, Ke

    q0 = np.concatenate([0.05 * rng.standard_normal(24), 0.02 * rng.standard_normal(3 * nenh)])
    _, K0 = ev(q0)
    Kfd = np.empty_like(K0)
    h = 1e-6
    for j in range(nd):
        dq = np.zeros(nd)
        dq[j] = h
        Kfd[:, j] = (ev(q0 + dq)[0] - ev(q0 - dq)[0]) / (2 * h)
    assert np.abs(Kfd - K0).max() <= 1e-6 * np.abs(K0).max()
    assert np.abs(K0 - K0.T).max() <= 1e-12 * np.abs(K0).max()


@pytest.mark.parametrize("element", ["hex8", "hex8i", "mixed"])
def test_condensed_global_tangent_matches_finite_differences(element):
    """Assembled CSR tangent = d f_int / dU with the modes at local equilibrium.

    "mixed": gel element (hex8 by default) tied to an SVK element (hex8i)."""
    rng = np.random.default_rng(2)
    X, H = box_mesh(2, 1, 1, 2.0, 1.0, 1.0)
    X = X + 0.05 * rng.standard_normal(X.shape)
    if element == "mixed":
        sol = FEMSolver(X, H, [1, 0], {0: GelAdapter(ref_pH=2.0), 1: SVKAdapter(0.05, 0.3)})
        assert sol.element == {0: "hex8", 1: "hex8i"}
        assert sorted(sol._nenh.tolist()) == [0, 3]
    else:
        sol = _one(X, H, GelAdapter(ref_pH=2.0), element=element)
    ctxs = sol._contexts(np.full(sol.n_elem, 6.0), sol.T, sol.T, 0.0, 0.0)
    duc = np.zeros(sol.ndof)
    U0 = 0.03 * rng.standard_normal(sol.U.shape)

    def equilibrated(U):
        a = np.zeros_like(sol.alpha)
        for _ in range(8 if sol.has_modes else 0):      # Newton on r_a(U, alpha) = 0
            sol._evaluate(U, a, ctxs, duc)
            _hex8.update_modes(a.copy(), 1.0, duc, sol.hexes, sol._Hc, sol._hc, sol._nenh, a)
        sol._evaluate(U, a, ctxs, duc)
        assert np.abs(sol._ra).max() <= 1e-12 * np.abs(sol._fint).max()
        return sol._fint.copy()

    equilibrated(U0)
    K = sol._ls.matrix(sol._data).toarray()
    h = 1e-6
    Kfd = np.empty_like(K)
    for j in range(sol.ndof):
        dU = np.zeros(sol.ndof)
        dU[j] = h
        Kfd[:, j] = (equilibrated(U0 + dU.reshape(-1, 3)) -
                     equilibrated(U0 - dU.reshape(-1, 3))) / (2 * h)
    assert np.abs(Kfd - K).max() <= 1e-6 * np.abs(K).max()


@pytest.mark.parametrize("element", ["hex8", "hex8i"])
def test_patch_test_distorted_mesh_finite_strain(element):
    rng = np.random.default_rng(3)
    X, H = box_mesh(3, 3, 3, 3.0, 3.0, 3.0)
    bnd = np.any((X < 1e-9) | (X > 3 - 1e-9), axis=1)
    X[~bnd] += 0.25 * rng.uniform(-1, 1, (int((~bnd).sum()), 3))
    A = np.array([[0.10, 0.03, -0.02], [0.01, -0.05, 0.04], [0.02, 0.00, 0.08]])
    sol = _one(X, H, SVKAdapter(200.0, 0.3), element=element)
    b = np.flatnonzero(bnd)
    sol.add_dirichlet("skin", b)
    st = sol.solve_step(prescribed={"skin": (X[b] @ A.T).reshape(-1)})
    assert st.converged
    err = np.abs(sol.U - X @ A.T).max()
    assert err < 1e-10
    assert np.abs(sol.alpha).max() < 1e-10


def test_svk_uniaxial_stretch_prescribed_displacement_and_reaction():
    E, nu, lam, L = 500.0, 0.3, 1.3, 4.0
    X, H = box_mesh(4, 1, 1, L, 1.0, 1.0)
    sol = _one(X, H, SVKAdapter(E, nu))
    sol.add_dirichlet("x0", np.flatnonzero(X[:, 0] < TOL), (0,))
    sol.add_dirichlet("o", [0], (1, 2))
    sol.add_dirichlet("oy", np.flatnonzero((X[:, 0] < TOL) & (X[:, 1] > 1 - TOL) &
                                           (X[:, 2] < TOL)), (2,))
    sol.add_dirichlet("pull", np.flatnonzero(X[:, 0] > L - TOL), (0,))
    st = sol.solve_step(prescribed={"pull": (lam - 1) * L})
    assert st.converged and st.n_cuts == 0
    E11 = 0.5 * (lam * lam - 1)
    lam2 = math.sqrt(1 - 2 * nu * E11)
    P = lam * E * E11 * 1.0                    # first Piola * reference area
    assert sol.reaction("pull")[0] == pytest.approx(P, rel=1e-8)
    assert sol.reaction("x0")[0] == pytest.approx(-P, rel=1e-8)
    x = X + sol.U
    assert (x[:, 1].max() - x[:, 1].min()) == pytest.approx(lam2, rel=1e-9)


# --------------------------------------------------------------------- the gel
@pytest.mark.parametrize("pH", [3.0, 5.0, 8.0])
def test_free_gel_block_swells_homogeneously(pH):
    X, H = box_mesh(2, 2, 2, 2.0, 3.0, 1.5)
    sol = _one(X, H, GelAdapter(ref_pH=2.0))
    sol.suppress_rigid_body()
    st = sol.solve_step(pH=pH)                  # one step from the reference pH 2
    assert st.converged
    lam = free_swelling_stretch(pH) / free_swelling_stretch(2.0)
    x = X + sol.U
    ext = (x.max(0) - x.min(0)) / np.array([2.0, 3.0, 1.5])
    np.testing.assert_allclose(ext, lam, rtol=1e-6)
    np.testing.assert_allclose(sol.U, X * (lam - 1), atol=1e-6 * lam)
    np.testing.assert_allclose(sol.element_fields()["J"], lam ** 3, rtol=1e-6)


def _confined_axial_stretch(pH, ref_pH=2.0):
    law = GelLaw(ref_pH=ref_pH)
    xH = np.array([float(ph_to_x(pH))])
    S, D = np.empty((1, 6)), np.empty((1, 6, 6))

    def szz(lz):
        F = np.diag([1.0, 1.0, lz])[None]
        _gel_stress.gel_pk2(F, xH, law.lam0, *law._args, law.params.kT_over_v_MPa, S, D)
        return S[0, 2]
    return brentq(szz, 0.5, 5.0, xtol=1e-14, rtol=1e-14)


@pytest.mark.parametrize("pH", [5.0, 8.0])
def test_laterally_confined_gel_matches_1d_constrained_swelling(pH):
    Lz = 3.0
    X, H = box_mesh(2, 2, 3, 1.0, 1.0, Lz)
    sol = _one(X, H, GelAdapter(ref_pH=2.0))
    sol.add_dirichlet("wx", np.flatnonzero((X[:, 0] < TOL) | (X[:, 0] > 1 - TOL)), (0,))
    sol.add_dirichlet("wy", np.flatnonzero((X[:, 1] < TOL) | (X[:, 1] > 1 - TOL)), (1,))
    sol.add_dirichlet("base", np.flatnonzero(X[:, 2] < TOL), (2,))
    st = sol.solve_step(pH=pH)
    assert st.converged
    lz = _confined_axial_stretch(pH)
    assert lz > free_swelling_stretch(pH) / free_swelling_stretch(2.0)   # escapes axially
    np.testing.assert_allclose(sol.U[:, 2], (lz - 1) * X[:, 2], atol=1e-6 * lz * Lz)
    np.testing.assert_allclose(sol.U[:, :2], 0.0, atol=1e-12)


# -------------------------------------------------------------- elastic checks
@pytest.mark.parametrize("m_ratio,n_ratio", [(0.5, 3.0), (1.0, 1.0)])
def test_bilayer_curvature_matches_timoshenko(m_ratio, n_ratio):
    de, h2, L = 1e-3, 0.8, 24.0
    h1 = m_ratio * h2
    E2 = 400.0
    E1 = n_ratio * E2
    nz1, nz2 = 2, 4
    z = np.concatenate([np.linspace(0, h1, nz1 + 1), np.linspace(h1, h1 + h2, nz2 + 1)[1:]])
    from solver.fem._box import grid_mesh
    X, H = grid_mesh(np.linspace(0, L, 49), np.array([0.0, 1.0]), z)
    zc = X[H].mean(1)[:, 2]
    region = (zc > h1).astype(int)             # layer 1 (z < h1) expands by de
    sol = FEMSolver(X, H, region, {0: SVKAdapter(E1, 0.0, stretch0=1 + de),
                                   1: SVKAdapter(E2, 0.0)})
    sol.suppress_rigid_body()
    st = sol.solve_step()
    assert st.converged
    x = X + sol.U
    sel = (X[:, 2] < TOL) & (X[:, 1] < TOL) & (X[:, 0] > 0.25 * L) & (X[:, 0] < 0.75 * L)
    _, zc0, R = fit_circle_2d(x[sel, 0], x[sel, 2])
    kappa = 1.0 / R
    ref = timoshenko_bilayer_curvature(de, h1, h2, E1, E2)
    assert kappa == pytest.approx(ref, rel=0.02)
    assert zc0 > x[sel, 2].mean()              # expanding layer 1 on the convex (bottom) side


def _cantilever(nx, ny, nz, nu, element, P=1e-3, E=1000.0, L=20.0):
    X, H = box_mesh(nx, ny, nz, L, 1.0, 1.0)
    tip = np.flatnonzero(X[:, 0] > L - TOL)
    F = np.zeros_like(X)
    F[tip, 2] = -P / len(tip)
    sol = _one(X, H, SVKAdapter(E, nu), element=element)
    sol.add_dirichlet("clamp", np.flatnonzero(X[:, 0] < TOL))
    return sol, X, H, F, tip


def test_linear_cantilever_matches_skfem_and_locking_is_measured():
    E, nu, L = 1000.0, 0.3, 20.0
    ref = timoshenko_cantilever_tip(1e-3, L, 1.0, 1.0, E, nu)
    out = {}
    for el in ("hex8", "hex8i"):
        sol, X, H, F, tip = _cantilever(20, 1, 1, nu, el)
        assert sol.solve_step(loads=F).converged
        out[el] = -sol.U[tip, 2].mean()
    cons = [(lambda x: x[0] < TOL, (0, 1, 2))]
    sk1 = -skfem_linear_elastic(X, H, E, nu, cons, F, order=1)[tip, 2].mean()
    sk2 = -skfem_linear_elastic(X, H, E, nu, cons, F, order=2)[tip, 2].mean()
    assert out["hex8"] == pytest.approx(sk1, rel=1e-3)       # same space: same answer
    assert out["hex8"] < 0.7 * ref                             # hex8 shear-locks
    assert out["hex8i"] == pytest.approx(sk2, rel=0.01)        # hex8i ~ quadratic hexes
    assert out["hex8i"] == pytest.approx(ref, rel=0.01)


def test_thin_ring_locking():
    E, Rm, t, Hh, P = 1000.0, 9.5, 1.0, 2.0, 1e-3
    X, H = ring_mesh(Rm - t / 2, Rm + t / 2, Hh, 1, 12, 1, (0.0, np.pi / 2))
    f0 = np.flatnonzero(np.abs(X[:, 1]) < TOL)
    f90 = np.flatnonzero(np.abs(X[:, 0]) < TOL)
    F = np.zeros_like(X)
    F[f0, 0] = -(P / 2) / len(f0)
    res = {}
    for el in ("hex8", "hex8i"):
        sol = _one(X, H, SVKAdapter(E, 0.0), element=el)
        sol.add_dirichlet("sy", f0, (1,))
        sol.add_dirichlet("sx", f90, (0,))
        sol.add_dirichlet("z", np.flatnonzero(X[:, 2] < TOL), (2,))
        assert sol.solve_step(loads=F).converged
        res[el] = sol.U[f90, 1].mean()
    cons = [(lambda x: np.abs(x[1]) < TOL, (1,)), (lambda x: np.abs(x[0]) < TOL, (0,)),
            (lambda x: x[2] < TOL, (2,))]
    ref = skfem_linear_elastic(X, H, E, 0.0, cons, F, order=2)[f90, 1].mean()
    thin = (1 / math.pi - 0.25) * P * Rm ** 3 / (E * Hh * t ** 3 / 12)
    assert ref == pytest.approx(thin, rel=0.03)
    assert res["hex8"] < 0.7 * ref
    assert res["hex8i"] == pytest.approx(ref, rel=0.02)


# ------------------------------------------------------------------- Newton
def test_newton_converges_quadratically_large_deflection():
    sol, X, H, F, tip = _cantilever(20, 1, 2, 0.3, "hex8i", P=0.25)
    st = sol.solve_step(loads=F)
    assert st.converged and st.n_cuts == 0
    r = np.array(st.residual_history[-1])
    assert -sol.U[tip, 2].mean() > 0.2 * 20.0                # really nonlinear (> 20 % of L)
    rel = r / r[0]
    # quadratic: once in the asymptotic range, r_{k+1} <= C r_k^2
    k = [i for i in range(len(rel) - 1) if 1e-9 < rel[i] < 1e-2]
    assert k, rel
    for i in k:
        assert rel[i + 1] <= 50.0 * rel[i] ** 2, rel
    assert len(r) <= 12


def test_cutback_recovers_and_matches_fine_stepping():
    P = 1.0
    sol, X, H, F, tip = _cantilever(16, 1, 2, 0.3, "hex8i", P=P)
    st = sol.solve_step(loads=F, max_iter=6)
    assert st.converged and st.n_cuts >= 1
    assert any(not a["converged"] for a in st.attempts)
    ref, *_ = _cantilever(16, 1, 2, 0.3, "hex8i", P=P)
    for k in range(1, 21):
        assert ref.solve_step(loads=F * k / 20).converged
    np.testing.assert_allclose(sol.U, ref.U, atol=1e-7 * np.abs(ref.U).max())


def _smp_bar():
    X, H = box_mesh(4, 1, 1, 4.0, 1.0, 1.0)
    sol = _one(X, H, SMPAdapter.from_params("pla"), T0=360.0)
    sol.add_dirichlet("x0", np.flatnonzero(X[:, 0] < TOL), (0,))
    sol.add_dirichlet("o", [0], (1, 2))
    sol.add_dirichlet("oy", np.flatnonzero((X[:, 0] < TOL) & (X[:, 1] > 1 - TOL) &
                                           (X[:, 2] < TOL)), (2,))
    sol.add_dirichlet("pull", np.flatnonzero(X[:, 0] > 4.0 - TOL), (0,))
    return sol, X


def test_failed_step_leaves_committed_state_unchanged():
    sol, X = _smp_bar()
    assert sol.solve_step(prescribed={"pull": 0.04}, T=360.0, dt=20.0).converged
    smp = sol.materials[0]
    before = dict(U=sol.U.copy(), alpha=sol.alpha.copy(), E_old=smp.E_old.copy(),
                  h_old=smp.h_old.copy(), fext=sol.fext.copy(), pH=sol.pH.copy(),
                  T=sol.T.copy(), time=sol.time, reac=sol.reactions.copy(),
                  pull=sol.dirichlet["pull"][1].copy())
    assert np.abs(before["h_old"]).max() > 0
    # pushing the end face past the clamped one has no valid end state
    st = sol.solve_step(prescribed={"pull": -4.5}, T=300.0, dt=50.0, max_cuts=3, max_iter=8)
    assert not st.converged and st.n_cuts >= 1 and "restored" in st.message
    after = dict(U=sol.U, alpha=sol.alpha, E_old=smp.E_old, h_old=smp.h_old, fext=sol.fext,
                 pH=sol.pH, T=sol.T, time=sol.time, reac=sol.reactions,
                 pull=sol.dirichlet["pull"][1])
    for k, v in before.items():
        assert np.array_equal(np.asarray(after[k]), np.asarray(v)), k
    # and the model continues normally from there
    assert sol.solve_step(prescribed={"pull": 0.08}, T=360.0, dt=20.0).converged


def test_smp_relaxation_through_the_adapter():
    """Uniaxial hold: the reaction follows E_inf + E_1 g(x0) exp(-x) (exact recursion)."""
    sol, X = _smp_bar()
    p = sol.materials[0].params
    T = 360.0                                  # _smp_bar starts at 360 K: T constant
    eps_lin = 0.01
    dt0 = 1.0
    assert sol.solve_step(prescribed={"pull": 4.0 * eps_lin}, T=T, dt=dt0).converged
    lam = 1 + eps_lin
    E11 = 0.5 * (lam * lam - 1)
    aT = 10.0 ** (-p.C1 * (T - p.Tg_K) / (p.C2_K + T - p.Tg_K))     # WLF, physics.md 2
    tau = p.prony_tau_s[0] * aT
    E1 = p.prony_E_MPa[0]
    x0 = dt0 / tau
    g0 = -math.expm1(-x0) / x0
    t_hold = 0.0
    for dt in (5.0, 20.0, 100.0):
        assert sol.solve_step(dt=dt).converged
        t_hold += dt
        Erel = p.E_inf_MPa + E1 * g0 * math.exp(-t_hold / tau)
        assert sol.reaction("pull")[0] == pytest.approx(lam * Erel * E11, rel=1e-6)
    # stress output re-evaluated at the committed state (dt = 0) = the committed stress
    lam2_sq = 1 - 2 * p.nu * E11
    sig = sol.element_fields()["cauchy"]
    np.testing.assert_allclose(sig[:, 0, 0], lam * Erel * E11 / lam2_sq, rtol=1e-6)


class _FlakySVK(SVKAdapter):
    """SVK that raises on its n-th evaluation (to test exception safety)."""

    def __init__(self, *a, fail_at=10**9, **kw):
        super().__init__(*a, **kw)
        self.calls, self.fail_at = 0, fail_at

    def evaluate(self, F, ctx):
        self.calls += 1
        if self.calls == self.fail_at:
            raise RuntimeError("material failure")
        return super().evaluate(F, ctx)


def test_exception_inside_a_step_rolls_back_committed_substeps():
    sol, X, H, F, tip = _cantilever(16, 1, 2, 0.3, "hex8i", P=1.0)
    mat = _FlakySVK(1000.0, 0.3)
    sol = FEMSolver(X, H, np.zeros(len(H), int), {0: mat})
    sol.add_dirichlet("clamp", np.flatnonzero(X[:, 0] < TOL))
    assert sol.solve_step(loads=0.01 * F).converged
    U0, f0 = sol.U.copy(), sol.fext.copy()
    mat.fail_at = mat.calls + 40            # after some substeps have been committed
    with pytest.raises(RuntimeError, match="material failure"):
        sol.solve_step(loads=F, max_iter=6)
    assert np.array_equal(sol.U, U0) and np.array_equal(sol.fext, f0)


def test_write_vtu_roundtrip(tmp_path):
    import meshio
    X, H = box_mesh(2, 1, 1, 2.0, 1.0, 1.0)
    sol = FEMSolver(X, H, [1, 0], {0: GelAdapter(ref_pH=2.0), 1: SVKAdapter(1.0, 0.3)})
    sol.suppress_rigid_body()
    assert sol.solve_step(pH=4.0).converged
    path = tmp_path / "state.vtu"
    sol.write_vtu(str(path))
    m = meshio.read(str(path))
    np.testing.assert_allclose(m.point_data["u"], sol.U)
    np.testing.assert_array_equal(m.cell_data["region"][0], [1, 0])      # input order
    np.testing.assert_allclose(m.cell_data["pH"][0], 4.0)


def test_linear_solvers_agree_and_auto_falls_back(monkeypatch):
    from solver.fem import linsolve
    tips = {}
    for name in ("auto", "pardiso-spd", "pardiso-lu", "splu", "splu-mmd", "pyamg"):
        sol, X, H, F, tip = _cantilever(10, 1, 2, 0.3, "hex8i")
        sol = FEMSolver(X, H, np.zeros(len(H), int), {0: SVKAdapter(1000.0, 0.3)},
                        linear_solver=name)
        sol.add_dirichlet("clamp", np.flatnonzero(X[:, 0] < TOL))
        assert sol.solve_step(loads=F).converged, name
        tips[name] = sol.U[tip, 2].mean()
    for name, v in tips.items():
        assert v == pytest.approx(tips["auto"], rel=1e-7), name
    monkeypatch.setattr(linsolve, "pardiso_available", lambda: False)
    ls = linsolve.make_linear_solver("auto", sol._indptr, sol._indices)
    assert isinstance(ls, linsolve.SuperLUSolver)
