"""Closed-form local stability of the linearised model, eqs. (6)-(8) and (11)-(14).

Linearising eqs. (3)-(4) about the equilibrium at a friction coefficient mu gives
M y'' + C y' + K y = 0 with M = diag(m_a, m_b), C = diag(c_a, c_b) and the
friction-coupled, non-symmetric stiffness::

    K = [[k_a + k_H f(mu, theta), -k_H (sin(theta) + delta_a mu cos(theta))],
         [-k_H sin(theta),          k_b + k_H]],
    f(mu, theta) = sin^2(theta) (1 + delta_a mu / tan(theta))          (eq. 8)

The undamped eigenvalues are lambda^2 = (omega_a^2 + omega_b^2 -/+ sqrt(Delta)) / 2
with Delta = (omega_a^2 - omega_b^2)^2 + 4 f k_H^2 / (m_a m_b): Delta > 0 gives
real modes (viscous coupling), Delta < 0 complex modes (stiffness coupling).

Eigenvector normalisation (eq. 7): right vectors p = [[1, p_2], [p_1, 1]], left
vectors p_L = [[1, p_L2], [p_L1, 1]], i.e. mode 1 is scaled to unit y_a component
and mode 2 to unit y_b component; mode 1 is the root with -sqrt(Delta), which makes
p_1 the paper's expression [omega_a^2 - omega_b^2 + sqrt(Delta)] / [2 f k_H / (m_a
sin theta)]. The left vectors are the true left eigenvectors of (K, M)
(p_L1 = (lambda_1^2 m_a - K_11) / K_21, p_L2 = (lambda_2^2 m_b - K_22) / K_12);
the paper's printed shortcuts p_2 = 1/conj(p_1), p_L1, p_L2 hold only for complex
modes (stiffness coupling), where they coincide with these.

Modal quantities eq. (12): m_i, k_i, c_i are the diagonals of p_L^T M p etc. Each
decoupled mode m_i s^2 + c_i s + k_i = 0 has two roots s. With complex modes m_i is
complex, so eq. (13)'s "Re(...) 2 m_i" needs a real mass: we define

    c_si = -2 |m_i| max Re(s)

which is c_i for an underdamped real mode with m_i > 0 (first line of eq. 13) and
is the damping a mode of mass |m_i| must have to grow at the same rate. The rate
sigma = max Re(s) (1/s) itself does not depend on the normalisation and is checked
against the eigenvalues of the full 4 x 4 system in the tests.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from brakelib.model.friction import k_mu1, k_mu2, zeta_c
from brakelib.model.equations import first_order_matrix, linearise
from brakelib.model.presets import Params

__all__ = ["spragging_factor", "discriminant", "modal_analysis", "ModalAnalysis", "effective_damping",
           "EffectiveDamping", "full_eigenvalues", "hopf_mu", "eigen_scan", "EigenScan"]


def spragging_factor(params: Params, mu: float | None = None) -> float:
    """f(mu, theta) = sin^2(theta) (1 + delta_a mu / tan(theta)) of eq. (8), dimensionless.
    Negative exactly when Spurr's spragging condition tan(theta) < -delta_a mu holds."""
    mu = params.mu_s if mu is None else mu
    s = math.sin(params.theta)
    return s * s * (1.0 + params.delta_a * mu / math.tan(params.theta))


def discriminant(params: Params, mu: float | None = None) -> float:
    """Delta of eq. (8), (rad/s)^4: negative means stiffness mode coupling."""
    f = spragging_factor(params, mu)
    wa2 = (params.k_a + params.k_H * f) / params.m_a
    wb2 = (params.k_b + params.k_H) / params.m_b
    return (wa2 - wb2) ** 2 + 4.0 * f * params.k_H**2 / (params.m_a * params.m_b)


@dataclass(frozen=True)
class ModalAnalysis:
    """Result of :func:`modal_analysis` at friction coefficient ``mu``.

    ``lam2`` undamped eigenvalues lambda_i^2 ((rad/s)^2, complex), ``p``/``p_L`` the
    2 x 2 right/left eigenvector matrices of eq. (7), ``m``, ``k``, ``c`` the modal
    mass (kg), stiffness (N/m) and damping (N s/m) of eq. (12) (complex arrays),
    ``roots`` the two roots s (1/s) of each decoupled mode, ``growth_rate`` sigma_i =
    max Re(s) (1/s), ``c_s`` c_si of eq. (13) (N s/m), ``k_F`` the friction
    participation factors of eq. (11) (k_F1 = 1, k_F2 = p_L2 p_2), ``coupling``
    "viscous" (Delta > 0) or "stiffness" (Delta < 0), ``unstable_mode`` the mode the
    criteria use (0 or 1): under stiffness coupling the two complex modes are
    twins with the same growth rate, and mode 1 (the sprag mode, k_F1 = 1, on which
    friction acts directly) is used; under viscous coupling, the least stable mode.
    """

    mu: float
    f: float
    omega_a2: float
    omega_b2: float
    Delta: float
    coupling: str
    lam2: np.ndarray
    p: np.ndarray
    p_L: np.ndarray
    m: np.ndarray
    k: np.ndarray
    c: np.ndarray
    roots: np.ndarray
    growth_rate: np.ndarray
    c_s: np.ndarray
    k_F: np.ndarray
    unstable_mode: int

    @property
    def c_si(self) -> float:
        """c_si of the least stable mode, N s/m."""
        return float(self.c_s[self.unstable_mode])

    @property
    def sigma(self) -> float:
        """Largest modal growth rate max Re(s), 1/s."""
        return float(self.growth_rate[self.unstable_mode])


def modal_analysis(params: Params, mu: float | None = None) -> ModalAnalysis:
    """Eqs. (7), (8), (12), (13) at friction coefficient ``mu`` (default mu_s).

    Raises ``ValueError`` at the exceptional points where the undamped modes merge
    (Delta = 0 exactly, the eigenvectors are not independent) or where f = 0.
    """
    mu = params.mu_s if mu is None else float(mu)
    lin = linearise(params, mu_value=mu)
    K, M, C = lin.K, lin.M, lin.C_structural
    f = spragging_factor(params, mu)
    wa2 = K[0, 0] / params.m_a
    wb2 = K[1, 1] / params.m_b
    Delta = (wa2 - wb2) ** 2 + 4.0 * f * params.k_H**2 / (params.m_a * params.m_b)
    if Delta == 0.0 or f == 0.0:
        raise ValueError(f"mu={mu!r}: exceptional point (Delta = 0 or f = 0), modes not separable")
    sq = cmath.sqrt(Delta)
    lam2 = np.array([(wa2 + wb2 - sq) / 2.0, (wa2 + wb2 + sq) / 2.0], dtype=complex)
    p1 = (lam2[0] * params.m_a - K[0, 0]) / K[0, 1]
    p2 = (lam2[1] * params.m_b - K[1, 1]) / K[1, 0]
    pL1 = (lam2[0] * params.m_a - K[0, 0]) / K[1, 0]
    pL2 = (lam2[1] * params.m_b - K[1, 1]) / K[0, 1]
    P = np.array([[1.0, p2], [p1, 1.0]], dtype=complex)
    PL = np.array([[1.0, pL2], [pL1, 1.0]], dtype=complex)
    m = np.diag(PL.T @ M @ P).copy()
    k = np.diag(PL.T @ K @ P).copy()
    c = np.diag(PL.T @ C @ P).copy()
    roots = np.empty((2, 2), dtype=complex)
    for i in range(2):
        disc = cmath.sqrt(c[i] ** 2 - 4.0 * m[i] * k[i])
        roots[i] = [(-c[i] + disc) / (2 * m[i]), (-c[i] - disc) / (2 * m[i])]
    growth = roots.real.max(axis=1)
    c_s = -2.0 * np.abs(m) * growth
    k_F = np.array([1.0, (pL2 * p2).real if Delta > 0 else pL2 * p2], dtype=complex)
    return ModalAnalysis(
        mu=mu, f=f, omega_a2=wa2, omega_b2=wb2, Delta=Delta, coupling="stiffness" if Delta < 0 else "viscous",
        lam2=lam2, p=P, p_L=PL, m=m, k=k, c=c, roots=roots, growth_rate=growth, c_s=c_s, k_F=k_F,
        unstable_mode=0 if Delta < 0 else int(np.argmax(growth)),
    )


def full_eigenvalues(params: Params, mu: float | None = None, friction_slope: bool = False) -> np.ndarray:
    """Eigenvalues (1/s) of the full 4 x 4 linearised system by ``numpy.linalg.eig``,
    sorted by decreasing real part: the numerical reference for eq. (13).

    With ``friction_slope=False`` (default) C is the structural damping alone, as in
    eq. (13); with True the friction-slope damping at the equilibrium is included.
    """
    mu = params.mu_s if mu is None else float(mu)
    lin = linearise(params, mu_value=mu)
    A = lin.A if friction_slope else first_order_matrix(lin.M, lin.C_structural, lin.K)
    ev = np.linalg.eigvals(A)
    return ev[np.argsort(-ev.real, kind="stable")]


@dataclass(frozen=True)
class EffectiveDamping:
    """Eq. (11)/(14): c_eff = c_si + k_Fi k_mu N / (zeta_c V) for the least stable mode,
    on the stick branch (k_mu1) and the sliding branch (k_mu2). N s/m throughout.
    ``squeal`` is True when the sliding-branch c_eff is negative (eq. 14)."""

    c_si: float
    slope_stick: float
    slope_sliding: float
    c_eff_stick: float
    c_eff_sliding: float
    squeal: bool


def effective_damping(params: Params, mu: float | None = None) -> EffectiveDamping:
    """Eqs. (11) and (14) with k_mu1, k_mu2 from eq. (22) and zeta_c from eq. (10)."""
    ma = modal_analysis(params, mu)
    i = ma.unstable_mode
    kF = ma.k_F[i].real
    scale = kF * params.N / (zeta_c(params) * params.V)
    s1 = k_mu1(params) * scale
    s2 = k_mu2(params) * scale
    return EffectiveDamping(c_si=ma.c_si, slope_stick=s1, slope_sliding=s2, c_eff_stick=ma.c_si + s1,
                            c_eff_sliding=ma.c_si + s2, squeal=bool(ma.c_si + s2 < 0))


def hopf_mu(params: Params, mu_lo: float = 0.0, mu_hi: float = 5.0, friction_slope: bool = False,
            n_grid: int = 1001) -> float | None:
    """The smallest friction coefficient at which the linearised system loses stability
    (largest real part of the 4 x 4 eigenvalues crosses zero): the Hopf bifurcation of
    section 3.1. With ``friction_slope`` the falling-friction damping at the
    equilibrium is included (eq. 14), else structural damping only (c_si = 0).
    Returns None if stable over [mu_lo, mu_hi]."""
    from scipy.optimize import brentq

    def rate(m: float) -> float:
        return float(full_eigenvalues(params, m, friction_slope=friction_slope)[0].real)

    grid = np.linspace(mu_lo, mu_hi, n_grid)
    vals = np.array([rate(m) for m in grid])
    idx = np.nonzero((vals[:-1] < 0) & (vals[1:] >= 0))[0]
    if idx.size == 0:
        return None
    i = idx[0]
    return float(brentq(rate, grid[i], grid[i + 1], xtol=1e-13))


@dataclass(frozen=True)
class EigenScan:
    """Closed-form (eq. 13) and numerical (4 x 4 ``numpy.linalg.eig``) stability over a
    range of friction coefficients ``mu``: ``sigma_closed`` max modal growth rate and
    ``omega_closed`` its frequency (1/s, rad/s), ``eig`` all four numerical
    eigenvalues (sorted by real part), ``Delta``, ``c_si`` and ``c_eff`` (N s/m,
    sliding branch) and the ``coupling`` type at each mu."""

    mu: np.ndarray
    sigma_closed: np.ndarray
    omega_closed: np.ndarray
    eig: np.ndarray
    Delta: np.ndarray
    c_si: np.ndarray
    c_eff: np.ndarray
    coupling: list


def eigen_scan(params: Params, mus) -> EigenScan:
    """Evaluate :func:`modal_analysis`, :func:`effective_damping` and
    :func:`full_eigenvalues` on a grid of friction coefficients (mu_s set to each)."""
    mus = np.asarray(mus, dtype=float)
    sig, om, ev, dl, cs, ce, cp = [], [], [], [], [], [], []
    for m in mus:
        pm = params.replace(mu_s=float(m))
        ma = modal_analysis(pm)
        i = ma.unstable_mode
        r = ma.roots[i][np.argmax(ma.roots[i].real)]
        sig.append(r.real)
        om.append(abs(r.imag))
        ev.append(full_eigenvalues(pm))
        dl.append(ma.Delta)
        cs.append(ma.c_si)
        ce.append(effective_damping(pm).c_eff_sliding if pm.theta_A > 0 else ma.c_si)
        cp.append(ma.coupling)
    return EigenScan(mu=mus, sigma_closed=np.array(sig), omega_closed=np.array(om), eig=np.array(ev),
                     Delta=np.array(dl), c_si=np.array(cs), c_eff=np.array(ce), coupling=cp)
