"""The friction law: eq. (5), its bilinear approximation eq. (9), the critical
sliding ratio eq. (10) and the bilinear slopes eq. (22).

All quantities are dimensionless: the sliding ratio zeta = sliding velocity / V
and the friction coefficient mu. Slopes k_mu1, k_mu2 are per unit of the scaled
sliding ratio zeta' = zeta / zeta_c, as in eq. (9).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import brentq
from scipy.special import lambertw

from brakelib.model.params import Params

__all__ = ["mu", "dmu_dzeta", "zeta_c", "zeta_c_exact", "k_mu1", "k_mu2", "bilinear", "BilinearLaw", "bilinear_law"]


def _mu(z, mu_s, mu_k, alpha, beta):
    """Eq. (5): mu(z) = mu_s tanh(alpha z) [mu_k + (1 - mu_k) sech(beta z)]."""
    return mu_s * np.tanh(alpha * z) * (mu_k + (1.0 - mu_k) / np.cosh(beta * z))


def _dmu(z, mu_s, mu_k, alpha, beta):
    """d mu / d zeta of eq. (5)."""
    th = np.tanh(alpha * z)
    sech = 1.0 / np.cosh(beta * z)
    return mu_s * (alpha * (1.0 - th * th) * (mu_k + (1.0 - mu_k) * sech) - th * (1.0 - mu_k) * beta * sech * np.tanh(beta * z))


# The same expressions serve numpy arrays (below) and the compiled model kernels.
mu_kernel = njit(cache=True, inline="always")(_mu)
dmu_kernel = njit(cache=True, inline="always")(_dmu)


def _law(fn, zeta, params: Params):
    with np.errstate(over="ignore"):  # cosh(beta z) -> inf is exact here: sech -> 0
        out = fn(np.asarray(zeta, dtype=float), params.mu_s, params.mu_k, params.alpha_mu, params.beta_mu)
    return float(out) if np.ndim(out) == 0 else out


def mu(zeta, params: Params):
    """Eq. (5), the smooth friction law, at sliding ratio ``zeta`` (scalar or array)."""
    return _law(_mu, zeta, params)


def dmu_dzeta(zeta, params: Params):
    """Derivative of eq. (5) with respect to the sliding ratio (scalar or array), 1/1."""
    return _law(_dmu, zeta, params)


def zeta_c(params: Params) -> float:
    """Eq. (10): zeta_c ~ W0(8 (alpha/beta)^2 / (1 - mu_k)) / (2 alpha), dimensionless.

    Derived from tanh(x) ~ 1 - 2 e^(-2x) and sech(x) ~ 1 - x^2/2 near the peak; the
    paper quotes it as valid within 5% for beta/alpha <= 0.25. Uses the principal
    branch W0 (``scipy.special.lambertw(k=0)``).
    """
    a, b = params.alpha_mu, params.beta_mu
    try:
        arg = 8.0 * (a / b) ** 2 / (1.0 - params.mu_k)
    except OverflowError:
        arg = math.inf
    z = float(lambertw(arg, 0).real / (2.0 * a)) if math.isfinite(arg) else math.inf
    if not (math.isfinite(z) and z > 0):
        raise ValueError(f"zeta_c of eq. (10) is not finite and positive ({z!r}) for alpha_mu={a:.6g}, "
                         f"beta_mu={b:.6g}, mu_k={params.mu_k:.6g}: these magnitudes overflow double precision")
    return z


def zeta_c_exact(params: Params) -> float:
    """The exact sliding ratio of the peak of eq. (5): the root of d mu/d zeta = 0.

    Bracketed between 0 (where the slope is mu_s alpha > 0) and the first zeta at
    which the slope is negative, found by doubling from eq. (10)'s estimate.
    """
    z_hi = 2.0 * zeta_c(params)
    while dmu_dzeta(z_hi, params) > 0:
        z_hi *= 2.0
        if z_hi > 1e6:
            raise ValueError("friction law has no peak (check alpha_mu, beta_mu, mu_k)")
    return float(brentq(lambda z: dmu_dzeta(z, params), 1e-15, z_hi, xtol=1e-15, rtol=1e-14))


def k_mu1(params: Params) -> float:
    """Eq. (22): stick slope k_mu1 ~ mu(zeta_c), with zeta_c from eq. (10)."""
    k1 = mu(zeta_c(params), params)
    if not math.isfinite(k1):
        raise ValueError(f"k_mu1 of eq. (22) is not finite ({k1!r}) for mu_s={params.mu_s:.6g}: "
                         "this magnitude overflows double precision")
    return k1


def k_mu2(params: Params) -> float:
    """Eq. (22): sliding slope k_mu2 ~ (mu(2 theta_A) - mu_s) zeta_c / (2 theta_A).

    The chord of eq. (5) from the static value mu_s to 2 theta_A, scaled to the
    units of zeta' = zeta / zeta_c. Raises for theta_A = 0, where eq. (22) is 0/0.
    """
    if params.theta_A <= 0:
        raise ValueError("theta_A=0: eq. (22) for k_mu2 is 0/0; give theta_A > 0")
    t2 = 2.0 * params.theta_A
    k2 = (mu(t2, params) - params.mu_s) * zeta_c(params) / t2
    if not math.isfinite(k2):
        raise ValueError(f"k_mu2 of eq. (22) is not finite ({k2!r}) for mu_s={params.mu_s:.6g}, "
                         f"theta_A={params.theta_A:.6g}, alpha_mu={params.alpha_mu:.6g}, "
                         f"beta_mu={params.beta_mu:.6g}: these magnitudes overflow double precision")
    return k2


@dataclass(frozen=True)
class BilinearLaw:
    """Eq. (9): mu = k_mu1 zeta' for zeta' <= 1, k_mu1 + k_mu2 (zeta' - 1) above,
    with zeta' = zeta / zeta_c (dimensionless)."""

    zeta_c: float
    k_mu1: float
    k_mu2: float

    def __call__(self, zeta):
        zp = np.asarray(zeta, dtype=float) / self.zeta_c
        out = np.where(zp <= 1.0, self.k_mu1 * zp, self.k_mu1 + self.k_mu2 * (zp - 1.0))
        return float(out) if out.ndim == 0 else out


def bilinear_law(params: Params) -> BilinearLaw:
    """The bilinear approximation eq. (9) with eq. (10) and eq. (22) slopes."""
    return BilinearLaw(zeta_c(params), k_mu1(params), k_mu2(params))


def bilinear(zeta, params: Params):
    """Eq. (9) evaluated at ``zeta`` (scalar or array)."""
    return bilinear_law(params)(zeta)
