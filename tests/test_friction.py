"""Friction law eq. (5), its derivative, eq. (10) zeta_c, eq. (22) slopes and the
bilinear law eq. (9).

Independent references: eq. (5) and (10) re-typed here from the paper, central
finite differences, scipy's bounded scalar minimiser for the friction peak, and
the numbers of Table 1.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.special import lambertw

from brakelib import friction as fr
from brakelib import presets

PRESETS = ["fundamental", "real"]
EPS = np.finfo(float).eps


def mu_ref(z, p):
    """Eq. (5) re-typed from the paper."""
    z = np.asarray(z, dtype=float)
    return p.mu_s * np.tanh(p.alpha_mu * z) * (p.mu_k + (1 - p.mu_k) / np.cosh(p.beta_mu * z))


def zeta_c_ref(p):
    """Eq. (10) re-typed from the paper (principal branch of Lambert W)."""
    a, b = p.alpha_mu, p.beta_mu
    return lambertw(8 * (a / b) ** 2 / (1 - p.mu_k), 0).real / (2 * a)


def _grid(p):
    zc = zeta_c_ref(p)
    return np.concatenate([np.linspace(-0.5, 0.5, 401), np.linspace(-5 * zc, 5 * zc, 401),
                           zc * (1 + np.linspace(-1e-3, 1e-3, 21)), [0.0, 2 * p.theta_A, 3.0]])


# ---------------------------------------------------------------------------
# eq. (5) and its derivative
@pytest.mark.parametrize("name", PRESETS)
def test_mu_matches_eq5(name):
    p = presets.preset(name)
    z = _grid(p)
    np.testing.assert_allclose(fr.mu(z, p), mu_ref(z, p), rtol=4 * EPS, atol=4 * EPS * p.mu_s)
    assert isinstance(fr.mu(0.01, p), float)
    assert fr.mu(0.0, p) == 0.0
    np.testing.assert_allclose(fr.mu(-z, p), -fr.mu(z, p), rtol=0, atol=0)  # odd in zeta
    # far on the sliding branch friction tends to the kinetic value mu_s mu_k
    assert fr.mu(60.0, p) == pytest.approx(p.mu_s * p.mu_k, rel=1e-12)


@pytest.mark.parametrize("name", PRESETS)
def test_dmu_dzeta_against_central_differences(name):
    p = presets.preset(name)
    z = _grid(p)
    h = 1e-5 / p.alpha_mu  # the law varies on the scale 1/alpha_mu
    fd = (mu_ref(z + h, p) - mu_ref(z - h, p)) / (2 * h)
    # error budget of the central difference: truncation h^2 |mu'''| / 6 with
    # |mu'''| <~ 2 mu_s alpha^3, plus rounding ~ eps mu_s / h
    tol = h**2 * 2 * p.mu_s * p.alpha_mu**3 / 6 + 10 * EPS * p.mu_s / h
    err = np.abs(fr.dmu_dzeta(z, p) - fd)
    assert err.max() / tol < 1.0, (err.max(), tol)
    # the peak slope at zeta = 0 is mu_s alpha_mu exactly
    assert fr.dmu_dzeta(0.0, p) == pytest.approx(p.mu_s * p.alpha_mu, rel=1e-15)
    # even function
    np.testing.assert_allclose(fr.dmu_dzeta(-z, p), fr.dmu_dzeta(z, p), rtol=0, atol=0)


def test_dmu_dzeta_of_other_shapes():
    """Derivative check away from the presets (mild and very steep laws)."""
    base = presets.real()
    for alpha, beta, mu_k in [(4.0, 1.0, 0.3), (50.0, 2.0, 0.6), (3000.0, 0.5, 0.95)]:
        p = base.replace(alpha_mu=alpha, beta_mu=beta, mu_k=mu_k)
        z = np.linspace(-3 / beta, 3 / beta, 301)
        h = 1e-5 / alpha
        fd = (mu_ref(z + h, p) - mu_ref(z - h, p)) / (2 * h)
        tol = h**2 * 2 * p.mu_s * alpha**3 / 6 + 10 * EPS * p.mu_s / h
        assert np.abs(fr.dmu_dzeta(z, p) - fd).max() / tol < 1.0


# ---------------------------------------------------------------------------
# eq. (10): zeta_c
@pytest.mark.parametrize("name,paper", [("fundamental", 0.021), ("real", 0.00748)])
def test_zeta_c_matches_table1(name, paper):
    p = presets.preset(name)
    zc = fr.zeta_c(p)
    assert abs(zc / paper - 1) < 0.01, zc
    assert zc == pytest.approx(zeta_c_ref(p), rel=1e-14)


@pytest.mark.parametrize("name", PRESETS)
def test_zeta_c_exact_is_the_peak(name):
    p = presets.preset(name)
    z_star = fr.zeta_c_exact(p)
    # a zero of d mu / d zeta, in units of the slope scale mu_s alpha times the
    # root's precision: |mu'(z*)| <= |mu''| dz with |mu''| <~ mu_s alpha^2, dz ~ 1e-14 z*
    assert abs(fr.dmu_dzeta(z_star, p)) <= p.mu_s * p.alpha_mu**2 * 1e-13 * z_star
    assert fr.dmu_dzeta(z_star * (1 - 1e-6), p) > 0 > fr.dmu_dzeta(z_star * (1 + 1e-6), p)
    # independent: the maximiser of eq. (5) found by scipy
    zc = zeta_c_ref(p)
    res = minimize_scalar(lambda z: -mu_ref(z, p), bounds=(0.2 * zc, 5 * zc), method="bounded",
                          options={"xatol": 1e-12 * zc})
    assert z_star == pytest.approx(res.x, rel=1e-5)
    # and it is the global maximum of the law
    z = np.linspace(0, 50, 200001)
    assert fr.mu(z_star, p) >= mu_ref(z, p).max() - 1e-15


@pytest.mark.parametrize("name", PRESETS)
def test_eq10_within_5_percent_of_exact_peak(name):
    """The paper's claim: eq. (10) is within 5 % of the peak."""
    p = presets.preset(name)
    rel = abs(fr.zeta_c(p) / fr.zeta_c_exact(p) - 1)
    assert rel < 0.05
    # in fact far better at Table 1's steep laws (alpha/beta = 300, 1000)
    assert rel < 1e-4


@pytest.mark.parametrize("ratio", [4.0, 5.0, 10.0, 30.0, 100.0, 1000.0])
@pytest.mark.parametrize("mu_k", [0.1, 0.5, 0.83])
def test_eq10_claim_over_its_stated_range(ratio, mu_k):
    """Eq. (10) within 5 % for beta/alpha <= 0.25 (checked for mu_k <= 0.83;
    at alpha/beta = 4 the error exceeds 5 % once mu_k >~ 0.85)."""
    p = presets.real().replace(alpha_mu=ratio * 2.0, beta_mu=2.0, mu_k=mu_k)
    assert abs(fr.zeta_c(p) / fr.zeta_c_exact(p) - 1) < 0.05


def test_zeta_c_exact_of_a_shallow_law():
    """mu_k < 1 always gives a falling branch, so a peak exists even for a shallow
    law where eq. (10) is far off (beta/alpha = 2): the bracket search must find it."""
    p = presets.real().replace(alpha_mu=0.5, beta_mu=1.0, mu_k=0.99)
    z = fr.zeta_c_exact(p)
    assert abs(fr.dmu_dzeta(z, p)) < 1e-12


# ---------------------------------------------------------------------------
# eq. (22): slopes
@pytest.mark.parametrize("name", PRESETS)
def test_k_mu1_is_mu_at_zeta_c(name):
    p = presets.preset(name)
    assert fr.k_mu1(p) == pytest.approx(float(mu_ref(zeta_c_ref(p), p)), rel=1e-14)
    # Table 1: stick slope k_mu1 = 0.5 and 0.8 (= mu_s)
    assert fr.k_mu1(p) == pytest.approx({"fundamental": 0.5, "real": 0.8}[name], rel=1e-3)


def test_real_k_mu2_matches_table1():
    p = presets.real()
    k2 = fr.k_mu2(p)
    assert abs(k2 / -1.0e-4 - 1) < 0.01, k2
    ref = (mu_ref(2 * p.theta_A, p) - p.mu_s) * zeta_c_ref(p) / (2 * p.theta_A)
    assert k2 == pytest.approx(float(ref), rel=1e-13)


def test_fundamental_k_mu2_matches_table1_for_kmu2_candidate():
    p = presets.fundamental("kmu2")
    assert fr.k_mu2(p) == pytest.approx(-5.62e-5, rel=1e-9)
    ref = (mu_ref(2 * p.theta_A, p) - p.mu_s) * zeta_c_ref(p) / (2 * p.theta_A)
    assert fr.k_mu2(p) == pytest.approx(float(ref), rel=1e-13)


def test_k_mu2_raises_for_theta_A_zero():
    with pytest.raises(ValueError, match="theta_A"):
        fr.k_mu2(presets.fundamental("table"))
    with pytest.raises(ValueError, match="theta_A"):
        fr.bilinear_law(presets.real(theta_A=0.0))


def test_k_mu2_scales_with_mu_s():
    """Eq. (5) is proportional to mu_s, hence so are k_mu1 and k_mu2 (zeta_c is not)."""
    p = presets.real()
    q = p.replace(mu_s=0.4)
    assert fr.zeta_c(q) == fr.zeta_c(p)
    assert fr.k_mu1(q) == pytest.approx(fr.k_mu1(p) / 2, rel=1e-14)
    assert fr.k_mu2(q) == pytest.approx(fr.k_mu2(p) / 2, rel=1e-12)


# ---------------------------------------------------------------------------
# eq. (9): the bilinear law
@pytest.mark.parametrize("name", PRESETS)
def test_bilinear_law_continuity_and_slopes(name):
    p = presets.preset(name)
    law = fr.bilinear_law(p)
    zc, k1, k2 = law.zeta_c, law.k_mu1, law.k_mu2
    assert (zc, k1, k2) == (fr.zeta_c(p), fr.k_mu1(p), fr.k_mu2(p))
    assert law(0.0) == 0.0
    assert law(zc) == pytest.approx(k1, rel=1e-15)
    # continuity at zeta' = 1: the jump over [1 - e, 1 + e] is the slope times e
    for e in (1e-3, 1e-6, 1e-9):
        jump = law(zc * (1 + e)) - law(zc * (1 - e))
        assert abs(jump - (k2 + k1) * e) <= 8 * EPS * k1
    # slopes per unit zeta' on each side (exact for a piecewise linear law)
    zp = np.array([0.1, 0.5, 0.9])
    s1 = (law(zp * zc + 0.05 * zc) - law(zp * zc)) / 0.05
    np.testing.assert_allclose(s1, k1, rtol=1e-12)
    zp = np.array([1.1, 3.0, 50.0])
    s2 = (law(zp * zc + 0.05 * zc) - law(zp * zc)) / 0.05
    np.testing.assert_allclose(s2, k2, rtol=1e-7)
    # eq. (9) evaluated directly
    z = np.linspace(-zc, 20 * zc, 777)
    zpr = z / zc
    want = np.where(zpr <= 1, k1 * zpr, k1 + k2 * (zpr - 1))
    np.testing.assert_allclose(law(z), want, rtol=1e-15, atol=1e-300)
    np.testing.assert_array_equal(fr.bilinear(z, p), law(z))
    assert isinstance(law(0.3 * zc), float)


def test_bilinear_approximates_eq5_near_the_peak():
    """On the stick branch eq. (9) follows eq. (5) loosely: at zeta_c they coincide
    and the tangent at 0 of eq. (5) is steeper (the chord lies below)."""
    for name in PRESETS:
        p = presets.preset(name)
        law = fr.bilinear_law(p)
        assert law(law.zeta_c) == pytest.approx(fr.mu(law.zeta_c, p), rel=1e-15)
        z = np.linspace(0.05, 0.95, 19) * law.zeta_c
        assert np.all(fr.mu(z, p) >= law(z))


@pytest.mark.parametrize("change,names", [({"alpha_mu": 1e308}, "alpha_mu=1e\\+308"), ({"beta_mu": 1e-308}, "beta_mu=1e-308"),
                                          ({"alpha_mu": 1e-308}, "alpha_mu=1e-308")])
def test_zeta_c_overflow_is_an_error_naming_the_parameters(change, names):
    p = presets.real().replace(**change)
    with pytest.raises(ValueError, match=names):
        fr.zeta_c(p)
    with pytest.raises(ValueError, match="zeta_c"):
        fr.k_mu1(p)


def test_k_mu2_overflow_is_an_error():
    p = presets.real().replace(mu_s=1e308, theta_A=1e-300)
    with pytest.raises(ValueError, match="k_mu2 .*theta_A=1e-300"):
        fr.k_mu2(p)
    assert math.isfinite(fr.k_mu2(presets.real().replace(theta_A=1e-308)))  # large but finite: returned
