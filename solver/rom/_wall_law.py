"""The SMP wall's finite-strain unit law for the compliant cell law (numba, scalars).

``SMPParams.strain_law`` (the full model's ``_smp_kernels``): LAW_SVK (St Venant-Kirchhoff
unit law, the Prony recursion on Green-Lagrange strain) or LAW_NH (compressible
neo-Hookean unit law, Simo's finite viscoelasticity), E = 1, Poisson ratio nu.

Uniaxial stress (a wall fibre). The lateral stretch tau that makes the unit law's
lateral stress vanish depends on the axial stretch lam only:
    SVK: tau^2 = 1 - 2 nu E_zz = 1 - nu (lam^2 - 1);
    NH:  mu (tau^2 - 1) + l ln(tau^2 lam) = 0   (mu, l the unit Lame constants).
Every Prony branch shares the unit law, so along such a path all branch stresses stay
uniaxial and the fibre's PK2 stress is the 1D recursion on the unit measure
    SVK: f = E_zz = (lam^2 - 1) / 2;   NH: f = S0_zz = mu (1 - tau^2 / lam^2)
(tested against the 3D kernels in tests/solver/materials/test_smp.py).

In-plane field of the wall. On x_inplane = tau (X + sigma U(X)), F' = I + sigma grad U,
j' = det F', the unit energy minus the uniaxial one is exactly (the cross terms vanish
by the lateral condition above)
    SVK: tau^4 W_ps(F'),   W_ps the plane-strain SVK energy of F';
    NH:  tau^2 W_dev(F') + W_vol(j'),  W_dev = mu / 2 (tr C' - 2 - 2 ln j'),
         W_vol = l / 2 (ln j')^2.
With the row solve's fits (``wall_modes``) this is 1/2 k11 gamma^2, gamma = sigma sqrt(rho),
    SVK: rho = tau^4 r(sigma);   NH: rho = tau^2 a_d r_d(sigma) + (1 - a_d) r_v(sigma),
r = 1 + c1 sigma + c2 sigma^2 + c3 sigma^3 the stiffening ratios (``hoop_phi``: phi =
sigma sqrt(r), extended linearly outside [S_LO, S_HI]), a_d the deviatoric share of the
small-strain energy.
"""
import math

from numba import njit

LAW_SVK = 0
LAW_NH = 1
LAWS = {"svk": LAW_SVK, "neo_hookean": LAW_NH}

#: validity range of the fitted stiffening ratio (``wall_modes.S_LO``, ``S_HI``)
S_LO = -0.025
S_HI = 0.3


@njit(cache=True, inline="always")
def hoop_phi(x, c1, c2, c3):
    """phi(x) = x sqrt(r(x)), r = 1 + c1 x + c2 x^2 + c3 x^3, and phi', phi'' (linear
    extension outside [S_LO, S_HI])."""
    xb = x
    if x < S_LO:
        xb = S_LO
    elif x > S_HI:
        xb = S_HI
    r = 1.0 + xb * (c1 + xb * (c2 + xb * c3))
    r1 = c1 + xb * (2.0 * c2 + 3.0 * xb * c3)
    r2 = 2.0 * c2 + 6.0 * xb * c3
    if r < 1e-3:
        r = 1e-3
    q = math.sqrt(r)
    iq = 1.0 / q
    f = xb * q
    f1 = q + 0.5 * xb * r1 * iq
    f2 = iq * (r1 + xb * (0.5 * r2 - 0.25 * r1 * r1 * iq * iq))
    if xb != x:
        return f + f1 * (x - xb), f1, 0.0
    return f, f1, f2


@njit(cache=True, inline="always")
def nh_tau2(lam, nu):
    """NH uniaxial lateral stretch squared t2(lam) and its derivatives dt2, d2t2."""
    mu = 0.5 / (1.0 + nu)
    lm = nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    lnl = math.log(lam)
    t2 = math.exp(-2.0 * nu * lnl)          # Hencky guess
    for _ in range(30):
        r = mu * (t2 - 1.0) + lm * (math.log(t2) + lnl)
        dt = -r / (mu + lm / t2)
        t2 += dt
        if t2 <= 1e-12:
            t2 = 1e-12
        if abs(dt) <= 1e-15 * t2:
            break
    den = lam * (mu * t2 + lm)
    h = -lm * t2 / den
    dden = mu * t2 + lm + lam * mu * h
    h1 = -lm * (h * den - t2 * dden) / (den * den)
    return t2, h, h1


@njit(cache=True, inline="always")
def wall_tau(lam, nu, law):
    """(ok, tau, dtau/dlam, d2tau/dlam2) of the uniaxial wall fibre."""
    if law == LAW_NH:
        if not (lam > 0.05):
            return False, 1.0, 0.0, 0.0
        t2, h, h1 = nh_tau2(lam, nu)
        tau = math.sqrt(t2)
        return True, tau, 0.5 * h / tau, 0.5 * h1 / tau - 0.25 * h * h / (tau * t2)
    rad = 1.0 - nu * (lam * lam - 1.0)
    if not (rad > 0.05) or not (lam > 0.05):
        return False, 1.0, 0.0, 0.0
    tau = math.sqrt(rad)
    itau = 1.0 / tau
    return True, tau, -nu * lam * itau, -nu * itau - nu * nu * lam * lam * itau * itau * itau


@njit(cache=True, inline="always")
def free_tau(lam, nu, law):
    """tau(lam), 0.1 where it would vanish (lever arms and Poisson offsets)."""
    if law == LAW_NH:
        if not (lam > 0.05):
            return 0.1
        return math.sqrt(nh_tau2(lam, nu)[0])
    t = 1.0 - nu * (lam * lam - 1.0)
    return math.sqrt(t) if t > 0.01 else 0.1


@njit(cache=True, inline="always")
def fibre_measure(lam, nu, law):
    """Unit axial stress measure f(lam) of a uniaxial wall fibre and df/dlam (NH: lam
    clamped to >= 0.05, where the caller has already flagged the fibre as invalid)."""
    if law == LAW_NH:
        if not (lam > 0.05):
            lam = 0.05
        mu = 0.5 / (1.0 + nu)
        t2, h, _ = nh_tau2(lam, nu)
        il2 = 1.0 / (lam * lam)
        return mu * (1.0 - t2 * il2), mu * (2.0 * t2 * il2 / lam - h * il2)
    return 0.5 * (lam * lam - 1.0), lam


@njit(cache=True, inline="always")
def _ratio(u, c1, c2, c3):
    """R(u) = (phi(u) / u)^2 of ``hoop_phi`` (r on [S_LO, S_HI], from phi's linear
    extension outside); R, R', R''."""
    if u >= S_LO and u <= S_HI:
        r = 1.0 + u * (c1 + u * (c2 + u * c3))
        if r < 1e-3:
            r = 1e-3
        return r, c1 + u * (2.0 * c2 + 3.0 * u * c3), 2.0 * c2 + 6.0 * u * c3
    ph, f1, _ = hoop_phi(u, c1, c2, c3)
    iu = 1.0 / u
    R = ph * ph * iu * iu
    R1 = 2.0 * ph * f1 * iu * iu - 2.0 * ph * ph * iu * iu * iu
    R2 = 2.0 * f1 * f1 * iu * iu - 8.0 * ph * f1 * iu * iu * iu + 6.0 * ph * ph * iu ** 4
    return R, R1, R2


@njit(cache=True, inline="always")
def hoop_gamma_nh(s, tau, taup, taupp, ad, cd1, cd2, cd3, cv1, cv2, cv3):
    """NH hoop measure gamma(s, lam) = u sqrt(rho(tau, u)), u = s / tau (module doc):
    (gamma, g_s, g_ss, g_l, g_sl, g_ll), l-derivatives at fixed s through tau(lam)."""
    u = s / tau
    Rd, Rd1, Rd2 = _ratio(u, cd1, cd2, cd3)
    Rv, Rv1, Rv2 = _ratio(u, cv1, cv2, cv3)
    av = 1.0 - ad
    t2 = tau * tau
    rho = t2 * ad * Rd + av * Rv
    if rho < 1e-6:
        rho = 1e-6
    ru = t2 * ad * Rd1 + av * Rv1
    ruu = t2 * ad * Rd2 + av * Rv2
    rt = 2.0 * tau * ad * Rd
    rtt = 2.0 * ad * Rd
    rut = 2.0 * tau * ad * Rd1
    q = math.sqrt(rho)
    iq = 1.0 / q
    iq3 = iq / rho
    g = u * q
    gu = q + 0.5 * u * ru * iq
    gt = 0.5 * u * rt * iq
    guu = ru * iq + u * (0.5 * ruu * iq - 0.25 * ru * ru * iq3)
    gut = 0.5 * rt * iq + u * (0.5 * rut * iq - 0.25 * ru * rt * iq3)
    gtt = u * (0.5 * rtt * iq - 0.25 * rt * rt * iq3)
    it = 1.0 / tau
    w = u * it
    G = gt - w * gu
    dG = gtt - 2.0 * w * gut + 2.0 * w * it * gu + w * w * guu
    g_s = gu * it
    g_ss = guu * it * it
    g_l = taup * G
    g_sl = taup * ((gut - guu * w) * it - gu * it * it)
    g_ll = taupp * G + taup * taup * dG
    return g, g_s, g_ss, g_l, g_sl, g_ll


@njit(cache=True)
def fibre_many(lam, nu, law, f, f1):
    """``fibre_measure`` over an array of stretches (outputs preallocated)."""
    for i in range(lam.shape[0]):
        f[i], f1[i] = fibre_measure(lam[i], nu, law)


@njit(cache=True)
def tau_many(lam, nu, law, out):
    """``free_tau`` over an array of stretches (output preallocated)."""
    for i in range(lam.shape[0]):
        out[i] = free_tau(lam[i], nu, law)
