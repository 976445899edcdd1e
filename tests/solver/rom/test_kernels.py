"""Rod kernels against NumPy references: energy gradients, tangents, block solver."""
import numpy as np
import pytest

from solver.rom import _linalg, _planar, _rod3d


def _quat(v):
    a = np.linalg.norm(v)
    return np.r_[np.cos(a / 2), np.sin(a / 2) * v / a] if a > 0 else np.array([1.0, 0, 0, 0])


def _qmul(a, b):
    return np.r_[a[0] * b[0] - a[1:] @ b[1:], a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])]


L = 5.0
rng = np.random.default_rng(1)
C0 = rng.normal(size=(6, 6))
C0 = C0 @ C0.T + 6 * np.eye(6)


def _strains3(X, q):
    Psi, Lm, st = np.zeros((1, 3)), np.zeros((1, 3, 3)), np.zeros((1, 6))
    _rod3d.kinematics(X, q, 0, 1, L, Psi, Lm, st)
    return Psi, Lm, st


def _energy3(X, q):
    st = _strains3(X, q)[2][0]
    return 0.5 * L * st @ C0 @ st


def _res3(X, q):
    Psi, Lm, st = _strains3(X, q)
    sres = (C0 @ st[0])[None]
    res, Kd = np.zeros((2, 6)), np.zeros((2, 6, 6))
    Ku, Kl = Kd.copy(), Kd.copy()
    _rod3d.element_forces(X, 0, 1, L, Psi, Lm, sres, sres, C0[None].copy(), res, Kd, Ku, Kl,
                          True, np.zeros((_rod3d.N_WK, 3, _rod3d.NC)))
    K = np.block([[Kd[0], Ku[0]], [Kl[1], Kd[1]]])
    return res.ravel(), K


def _perturb3(X, q, d):
    X2, q2 = X.copy(), q.copy()
    for i in range(2):
        X2[i] += d[6 * i:6 * i + 3]
        _rod3d.rotate_quat(q, i, *d[6 * i + 3:6 * i + 6], q2)
    return X2, q2


@pytest.mark.parametrize("rot", [1e-4, 3e-3, 0.2, 1.5])
def test_rod3d_element_force_is_energy_gradient_and_tangent_close(rot):
    X = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 5.1]])
    q = np.array([_quat(np.array([0.2, -0.1, 0.3])),
                  _quat(np.array([0.2, -0.1, 0.3]) + rot * np.array([0.3, 0.9, 0.7]))])
    f, K = _res3(X, q)
    h = 1e-6
    g, Kfd = np.zeros(12), np.zeros((12, 12))
    for j in range(12):
        d = np.zeros(12)
        d[j] = h
        Xp, qp = _perturb3(X, q, d)
        Xm, qm = _perturb3(X, q, -d)
        g[j] = (_energy3(Xp, qp) - _energy3(Xm, qm)) / (2 * h)
        Kfd[:, j] = (_res3(Xp, qp)[0] - _res3(Xm, qm)[0]) / (2 * h)
    assert np.abs(f - g).max() < 1e-8 * np.abs(g).max()
    assert np.abs(K - Kfd).max() < 1e-7 * np.abs(Kfd).max()


def test_rod3d_strains_are_objective_and_exact_for_an_arc():
    X = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 5.1]])
    q = np.array([_quat(np.array([0.2, -0.1, 0.3])), _quat(np.array([0.25, 0.05, 0.45]))])
    Q = _quat(np.array([0.7, -0.4, 1.1]))
    Rm = np.zeros((1, 3, 3))
    _rod3d.quat_to_rot(Q[None], 0, Rm, 0)
    X2 = X @ Rm[0].T + np.array([1.0, 2.0, 3.0])
    q2 = np.array([_qmul(Q, q[0]), _qmul(Q, q[1])])
    np.testing.assert_allclose(_strains3(X2, q2)[2], _strains3(X, q)[2], atol=1e-14)
    # chord of an arc bent about y: curvature exact, axial strain = chord/L - 1
    k = 0.1
    X = np.array([[0, 0, 0], [(1 - np.cos(k * L)) / k, 0, np.sin(k * L) / k]])
    q = np.array([_quat(np.zeros(3)), _quat(np.array([0.0, k * L, 0.0]))])
    st = _strains3(X, q)[2][0]
    np.testing.assert_allclose(st, [0, 0, 2 * np.sin(k * L / 2) / (k * L) - 1, 0, k, 0],
                               atol=1e-14)


def test_planar_tangent_is_derivative_of_residual():
    n_el, Le = 3, 4.0
    Q0 = np.array([[0, 0, 0], [0.4, 4.1, 0.15], [1.2, 7.9, 0.3], [2.0, 11.5, 0.5]])
    Cm = np.array([[3e3, 0, 4e2], [0, 1e3, 0], [4e2, 0, 5e4]])    # (eps, gam, kap)

    def res(Q):
        st = np.zeros((n_el, 6))
        for e in range(n_el):
            du, dz = Q[e + 1, :2] - Q[e, :2]
            th = 0.5 * (Q[e, 2] + Q[e + 1, 2])
            st[e, 0] = (du * np.cos(th) - dz * np.sin(th)) / Le
            st[e, 2] = (du * np.sin(th) + dz * np.cos(th)) / Le - 1
            st[e, 4] = (Q[e + 1, 2] - Q[e, 2]) / Le
        v = st[:, [2, 0, 4]] @ Cm.T                     # (N, V, M)
        sres = np.zeros((n_el, 6))
        sres[:, 2], sres[:, 0], sres[:, 4] = v[:, 0], v[:, 1], v[:, 2]
        Cs = np.zeros((n_el, 6, 6))
        idx = [2, 0, 4]
        for a in range(3):
            for b in range(3):
                Cs[:, idx[a], idx[b]] = Cm[a, b]
        r, Kd = np.zeros((n_el + 1, 3)), np.zeros((n_el + 1, 3, 3))
        Ku, Kl = Kd.copy(), Kd.copy()
        _planar.elements(Q, 0, n_el, Le, st, sres, sres, Cs, r, Kd, Ku, Kl, True)
        K = np.zeros((3 * (n_el + 1),) * 2)
        for i in range(n_el + 1):
            K[3 * i:3 * i + 3, 3 * i:3 * i + 3] = Kd[i]
            if i < n_el:
                K[3 * i:3 * i + 3, 3 * i + 3:3 * i + 6] = Ku[i]
            if i > 0:
                K[3 * i:3 * i + 3, 3 * i - 3:3 * i] = Kl[i]
        return r.ravel(), K

    r0, K = res(Q0)
    h = 1e-6
    Kfd = np.zeros_like(K)
    for j in range(K.shape[0]):
        Qp, Qm = Q0.copy(), Q0.copy()
        Qp.ravel()[j] += h
        Qm.ravel()[j] -= h
        Kfd[:, j] = (res(Qp)[0] - res(Qm)[0]) / (2 * h)
    np.testing.assert_allclose(K, Kfd, rtol=1e-6, atol=1e-6 * np.abs(Kfd).max())


@pytest.mark.parametrize("nd", [3, 6])
def test_block_tridiagonal_solver_matches_dense(nd):
    n = 7
    r = np.random.default_rng(nd)
    Kd = r.normal(size=(n, nd, nd)) + 8 * np.eye(nd)
    Ku, Kl = r.normal(size=(n, nd, nd)), r.normal(size=(n, nd, nd))
    rhs = r.normal(size=(n, nd))
    x = np.zeros((n, nd))
    ok = _linalg.block_tridiag_solve(Kd, Ku, Kl, rhs, x, n, nd, np.zeros((nd, nd)),
                                     np.zeros(nd, np.int64), np.zeros((n, nd, nd)),
                                     np.zeros((n, nd)))
    A = np.zeros(((n - 1) * nd,) * 2)
    for i in range(1, n):
        s = slice((i - 1) * nd, i * nd)
        A[s, s] = Kd[i]
        if i < n - 1:
            A[s, i * nd:(i + 1) * nd] = Ku[i]
        if i > 1:
            A[s, (i - 2) * nd:(i - 1) * nd] = Kl[i]
    assert ok
    np.testing.assert_allclose(x[1:].ravel(), np.linalg.solve(A, rhs[1:].ravel()), rtol=1e-10,
                               atol=1e-12)
    Kd[3] = 0.0
    Ku[2] = 0.0
    Kl[3] = 0.0
    assert not _linalg.block_tridiag_solve(Kd, Ku, Kl, rhs, x, n, nd, np.zeros((nd, nd)),
                                           np.zeros(nd, np.int64), np.zeros((n, nd, nd)),
                                           np.zeros((n, nd)))
