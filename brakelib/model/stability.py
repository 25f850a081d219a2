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
decoupled mode m_i s^2 + c_i s + k_i = 0 has two roots s; sigma_i = max Re(s) (1/s)
does not depend on any normalisation and is checked against the eigenvalues of the
full 4 x 4 system in the tests. With complex modes m_i is complex, so eq. (13)'s
"Re(...) 2 m_i" needs a real mass: c_si = -2 m_si sigma_i, with m_si chosen by
:data:`NORMALISATIONS` (see there for the three that eq. (7) allows and the evidence
that chose the default, :data:`DEFAULT_NORMALISATION`).

The arithmetic runs in small compiled kernels on plain floats (:func:`modal_kernel`,
:func:`discriminant_kernel`); the functions here validate, call them once and return
dataclasses. A quantity that overflows double precision raises ``ValueError`` naming
the parameters of the equation, never a silent inf or NaN.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import brentq

from brakelib.model.equations import first_order_matrix, linearise
from brakelib.model.friction import k_mu1, k_mu2, zeta_c
from brakelib.model.presets import Params

__all__ = ["NORMALISATIONS", "DEFAULT_NORMALISATION", "spragging_factor", "discriminant", "modal_analysis",
           "ModalAnalysis", "effective_damping", "EffectiveDamping", "full_eigenvalues", "hopf_mu", "eigen_scan",
           "EigenScan", "modal_kernel", "discriminant_kernel", "structural_vector", "normalisation_code",
           "check_finite", "squeal_frequency"]

#: The real modal mass m_si in c_si = -2 m_si sigma_i (eq. 13) for complex modes, by
#: name. Eq. (7) fixes the eigenvectors only up to a complex factor per mode, and
#: eq. (21) is invariant only in the ratio m_i / k_Fi, which is complex under
#: stiffness coupling (k_F1 = 1 in eq. 7's scaling). The three real masses it allows:
#:
#: - ``"modulus"``: m_si = |m_i| with eq. (7)'s scaling, the mass a mode must have to
#:   grow at sigma_i with damping -c_si;
#: - ``"real"``: m_si = Re(m_i), eq. (13) read literally ("Re(...) 2 m_i" with the
#:   imaginary part of 2 m_i dropped);
#: - ``"mass"``: mass-normalised eigenvectors (p_L^T M p = I, so m_i = 1 and
#:   k_Fi -> k_Fi / m_i); eq. (21) with Re(k_Fi / m_i) then equals eq. (7)'s form with
#:   m_si = Re(k_Fi) / Re(k_Fi / m_i), which is |m_1|^2 / Re(m_1) for the sprag mode.
#:
#: For real modes (viscous coupling) all three reduce to the first line of eq. (13),
#: c_si = c_i, where m_i > 0 (|m_i| is kept for "modulus").
NORMALISATIONS: tuple[str, ...] = ("modulus", "real", "mass")

#: The normalisation used unless one is named: ``"real"``, chosen by the evidence of
#: every row of Table 2 (real brake at 10% damping, negative-sliding criterion,
#: k_mu2 held; :func:`brakelib.book.table2.table2_normalisations`; no
#: parameter tuned, the same brake and search under each):
#:
#: - within 10% of the paper's value: modulus 14 of 20, real 16 of 20, mass 14 of 20;
#: - closest to the paper (*): modulus 3 cells, real 13, mass 2;
#: - "possible" / "not possible" as in the paper: modulus 27 of 28, real 27, mass 26.
#:
#: (*) of the 18 cells where the three differ. Rows: "real" is closest for m_a (both
#: directions), m_b +, k_a +, k_b +, c_a, c_b, k_H (both; k_H + is +2295% against the
#: paper's +2300%, "modulus" gives +2784%), k_mu2 (-740346% against -789700%), N +
#: (+7270% against +6100%) and p; "modulus" for m_b -, k_a -, theta -; "mass" for
#: theta + and V, and under "mass" the k_mu2 row becomes "not possible". The p row
#: differs from the paper under all three (its pressure law is not given). "real" is
#: also eq. (13) read literally (the real part of "Re(...) 2 m_i"), and it moves the
#: fundamental model's c_si at mu_s = 0.85 (sec. 3.1: -0.11 N s/m) from -1.60
#: ("modulus") to -1.19 N s/m ("mass": -2.16). "modulus" was the default before
#: (it reproduces the earlier Table 2 and criteria values exactly).
DEFAULT_NORMALISATION = "real"

# Layout of the complex output vector of modal_kernel.
(O_F, O_WA2, O_WB2, O_DELTA, O_LAM2, _O_LAM2B, O_P1, O_P2, O_PL1, O_PL2, O_M, _O_M2, O_K, _O_K2, O_C, _O_C2,
 O_ROOTS, _R12, _R21, _R22, O_GROWTH, _O_G2, O_KF, _O_KF2, O_MS, _O_MS2, O_CS, _O_CS2, O_MODE) = range(29)
NOUT = 29
# Layout of the float vector of the structural parameters (structural_vector).
S_MA, S_MB, S_KA, S_KB, S_CA, S_CB, S_KH, S_ST, S_CT, S_TN, S_DA = range(11)
NSTRUCT = 11
# Kernel status codes.
OK, EXCEPTIONAL, NONFINITE = 0, 1, 2

_NORM_CODES = {name: i for i, name in enumerate(NORMALISATIONS)}
_STRUCT_FIELDS = ("m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "theta", "delta_a")


def normalisation_code(normalisation: str) -> int:
    """The kernel's integer code of a :data:`NORMALISATIONS` name (ValueError otherwise)."""
    try:
        return _NORM_CODES[normalisation]
    except (KeyError, TypeError):
        raise ValueError(f"normalisation={normalisation!r}: must be one of {', '.join(NORMALISATIONS)}") from None


def structural_vector(params: Params) -> np.ndarray:
    """The float64 vector of eq. (8)'s parameters that the kernels read (SI units):
    m_a, m_b, k_a, k_b, c_a, c_b, k_H, sin(theta), cos(theta), tan(theta), delta_a."""
    q = np.empty(NSTRUCT)
    q[S_MA], q[S_MB], q[S_KA], q[S_KB] = params.m_a, params.m_b, params.k_a, params.k_b
    q[S_CA], q[S_CB], q[S_KH] = params.c_a, params.c_b, params.k_H
    q[S_ST], q[S_CT], q[S_TN] = math.sin(params.theta), math.cos(params.theta), math.tan(params.theta)
    q[S_DA] = params.delta_a
    return q


def _involved(params: Params, names=_STRUCT_FIELDS) -> str:
    return ", ".join(f"{k}={getattr(params, k):.6g}" for k in names)


def check_finite(what: str, value: float, params: Params, names=_STRUCT_FIELDS) -> float:
    """``value`` if finite, else ValueError saying that ``what`` overflows double
    precision for the parameters ``names`` of ``params`` (with their values)."""
    if not math.isfinite(value):
        raise ValueError(f"{what} is not finite ({value!r}) for {_involved(params, names)}: "
                         "these magnitudes overflow double precision")
    return value


# ---------------------------------------------------------------------------
# compiled kernels (plain floats, no allocation)
@njit(cache=True)
def discriminant_kernel(q, mu):
    """Delta of eq. (8), (rad/s)^4, from the structural vector ``q`` at friction ``mu``."""
    s = q[S_ST]
    f = s * s * (1.0 + q[S_DA] * mu / q[S_TN])
    wa2 = (q[S_KA] + q[S_KH] * f) / q[S_MA]
    wb2 = (q[S_KB] + q[S_KH]) / q[S_MB]
    return (wa2 - wb2) ** 2 + 4.0 * f * q[S_KH] ** 2 / (q[S_MA] * q[S_MB])


@njit(cache=True)
def _real_mass(norm, coupled, m, kf):
    """m_si of :data:`NORMALISATIONS` (code ``norm``) for a mode of modal mass ``m``."""
    if norm == 0:
        return abs(m)
    if not coupled or norm == 1:
        return m.real
    return kf.real / (kf / m).real


@njit(cache=True)
def modal_kernel(q, mu, norm, out):
    """Eqs. (7), (8), (12), (13) at friction ``mu`` into the complex vector ``out``
    (layout O_*); ``norm`` a :func:`normalisation_code`. Returns OK, EXCEPTIONAL
    (Delta = 0 or f = 0: modes not separable) or NONFINITE (an overflow)."""
    ma, mb, kH = q[S_MA], q[S_MB], q[S_KH]
    s = q[S_ST]
    f = s * s * (1.0 + q[S_DA] * mu / q[S_TN])
    K11 = q[S_KA] + kH * f
    K12 = -kH * (s + q[S_DA] * mu * q[S_CT])
    K21 = -kH * s
    K22 = q[S_KB] + kH
    wa2 = K11 / ma
    wb2 = K22 / mb
    delta = (wa2 - wb2) ** 2 + 4.0 * f * kH ** 2 / (ma * mb)
    out[O_F], out[O_WA2], out[O_WB2], out[O_DELTA] = f, wa2, wb2, delta
    if delta == 0.0 or f == 0.0:
        return EXCEPTIONAL
    if not (math.isfinite(delta) and math.isfinite(wa2) and math.isfinite(wb2)):
        return NONFINITE
    sq = complex(0.0, math.sqrt(-delta)) if delta < 0.0 else complex(math.sqrt(delta), 0.0)
    lam1 = (wa2 + wb2 - sq) / 2.0
    lam2 = (wa2 + wb2 + sq) / 2.0
    p1 = (lam1 * ma - K11) / K12
    p2 = (lam2 * mb - K22) / K21
    pL1 = (lam1 * ma - K11) / K21
    pL2 = (lam2 * mb - K22) / K12
    out[O_LAM2], out[O_LAM2 + 1] = lam1, lam2
    out[O_P1], out[O_P2], out[O_PL1], out[O_PL2] = p1, p2, pL1, pL2
    # eq. (12): diagonals of p_L^T X p, mode 1 = columns [1, p_1], [1, p_L1]
    out[O_M] = ma + pL1 * mb * p1
    out[O_M + 1] = pL2 * ma * p2 + mb
    out[O_K] = K11 + K12 * p1 + pL1 * (K21 + K22 * p1)
    out[O_K + 1] = pL2 * (K11 * p2 + K12) + (K21 * p2 + K22)
    out[O_C] = q[S_CA] + pL1 * q[S_CB] * p1
    out[O_C + 1] = pL2 * q[S_CA] * p2 + q[S_CB]
    coupled = delta < 0.0
    out[O_KF] = 1.0
    kf2 = pL2 * p2
    out[O_KF + 1] = kf2 if coupled else kf2.real
    for i in range(2):
        m, c, k = out[O_M + i], out[O_C + i], out[O_K + i]
        disc = cmath.sqrt(c * c - 4.0 * m * k)
        r1 = (-c + disc) / (2.0 * m)
        r2 = (-c - disc) / (2.0 * m)
        out[O_ROOTS + 2 * i], out[O_ROOTS + 2 * i + 1] = r1, r2
        g = max(r1.real, r2.real)
        out[O_GROWTH + i] = g
        ms = _real_mass(norm, coupled, m, out[O_KF + i])
        out[O_MS + i] = ms
        out[O_CS + i] = -2.0 * ms * g
    out[O_MODE] = 0.0 if coupled or out[O_GROWTH].real >= out[O_GROWTH + 1].real else 1.0
    for j in range(NOUT):
        if not (math.isfinite(out[j].real) and math.isfinite(out[j].imag)):
            return NONFINITE
    return OK


# ---------------------------------------------------------------------------
def spragging_factor(params: Params, mu: float | None = None) -> float:
    """f(mu, theta) = sin^2(theta) (1 + delta_a mu / tan(theta)) of eq. (8), dimensionless.
    Negative exactly when Spurr's spragging condition tan(theta) < -delta_a mu holds."""
    mu = params.mu_s if mu is None else mu
    s = math.sin(params.theta)
    return s * s * (1.0 + params.delta_a * mu / math.tan(params.theta))


def discriminant(params: Params, mu: float | None = None) -> float:
    """Delta of eq. (8), (rad/s)^4: negative means stiffness mode coupling.
    Raises ValueError where it overflows double precision."""
    mu = params.mu_s if mu is None else float(mu)
    return check_finite(f"Delta of eq. (8) at mu={mu:.6g}", float(discriminant_kernel(structural_vector(params), mu)),
                        params)


@dataclass(frozen=True)
class ModalAnalysis:
    """Result of :func:`modal_analysis` at friction coefficient ``mu``.

    ``lam2`` undamped eigenvalues lambda_i^2 ((rad/s)^2, complex), ``p``/``p_L`` the
    2 x 2 right/left eigenvector matrices of eq. (7), ``m``, ``k``, ``c`` the modal
    mass (kg), stiffness (N/m) and damping (N s/m) of eq. (12) (complex arrays),
    ``roots`` the two roots s (1/s) of each decoupled mode, ``growth_rate`` sigma_i =
    max Re(s) (1/s), ``m_s`` the real modal mass m_si of ``normalisation`` (kg, see
    :data:`NORMALISATIONS`), ``c_s`` c_si = -2 m_si sigma_i of eq. (13) (N s/m),
    ``k_F`` the friction participation factors of eq. (11) (k_F1 = 1, k_F2 = p_L2
    p_2), ``coupling`` "viscous" (Delta > 0) or "stiffness" (Delta < 0),
    ``unstable_mode`` the mode the criteria use (0 or 1): under stiffness coupling
    the two complex modes are twins with the same growth rate, and mode 1 (the sprag
    mode, k_F1 = 1, on which friction acts directly) is used; under viscous
    coupling, the least stable mode.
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
    m_s: np.ndarray
    normalisation: str

    @property
    def c_si(self) -> float:
        """c_si of the least stable mode, N s/m."""
        return float(self.c_s[self.unstable_mode])

    @property
    def frequency_hz(self) -> float:
        """The linear squeal frequency, Hz: sqrt|lambda^2| of the mode the criteria use
        (``unstable_mode``) over 2 pi, as eq. (13) writes it (:func:`squeal_frequency`)."""
        return math.sqrt(abs(self.lam2[self.unstable_mode].real)) / (2 * math.pi)

    @property
    def sigma(self) -> float:
        """Largest modal growth rate max Re(s), 1/s."""
        return float(self.growth_rate[self.unstable_mode])


def _raise_for_status(status: int, params: Params, mu: float) -> None:
    if status == EXCEPTIONAL:
        raise ValueError(f"mu={mu!r}: exceptional point (Delta = 0 or f = 0), modes not separable")
    if status == NONFINITE:
        check_finite(f"the modal analysis of eqs. (8), (12), (13) at mu={mu:.6g}", math.inf, params)


def squeal_frequency(params: Params) -> tuple[float | None, str | None]:
    """The brake's linear squeal frequency at its mu_s, Hz, or None with the reason.

    One definition for the outputs that print the criteria's frequency (``brakelib
    criteria``, "linear, eq. 13"; the own-brake report's criteria section; the sound's
    comparison): the undamped frequency of the mode the criteria use,
    sqrt|Re lambda^2| / 2 pi from eq. (7), the frequency of eq. (13)'s decoupled mode
    (:attr:`ModalAnalysis.frequency_hz`). The explorer, which shows the eigenvalues of
    the full linearisation (:func:`full_eigenvalues`), gives |Im s| / 2 pi of the least
    stable one beside them; the two differ by the damping's and friction slope's
    shift: 0.06% for the paper's fundamental model and 0.5% for its real brake.

    Parameters
    ----------
    params : Params
        The brake.

    Returns
    -------
    frequency : float or None
        Hz; None where eq. (7) has no modes at these parameters (an exceptional point)
        or the value is not finite.
    reason : str or None
        Why ``frequency`` is None.

    Examples
    --------
    >>> import brakelib
    >>> f, why = squeal_frequency(brakelib.real())
    >>> round(f, 1), why
    (2848.1, None)
    """
    try:
        f = modal_analysis(params).frequency_hz
    except (ValueError, ArithmeticError) as e:
        return None, str(e)
    return (f, None) if math.isfinite(f) else (None, "not finite for these parameters")


def modal_analysis(params: Params, mu: float | None = None,
                   normalisation: str = DEFAULT_NORMALISATION) -> ModalAnalysis:
    """Eqs. (7), (8), (12), (13) at friction coefficient ``mu`` (default mu_s), with
    c_si under ``normalisation`` (:data:`NORMALISATIONS`).

    Raises ``ValueError`` at the exceptional points where the undamped modes merge
    (Delta = 0 exactly, the eigenvectors are not independent) or where f = 0, and
    where a quantity overflows double precision (naming the parameters).
    """
    mu = params.mu_s if mu is None else float(mu)
    out = np.empty(NOUT, dtype=complex)
    _raise_for_status(modal_kernel(structural_vector(params), mu, normalisation_code(normalisation), out),
                      params, mu)
    delta = out[O_DELTA].real
    return ModalAnalysis(
        mu=mu, f=out[O_F].real, omega_a2=out[O_WA2].real, omega_b2=out[O_WB2].real, Delta=delta,
        coupling="stiffness" if delta < 0 else "viscous", lam2=out[O_LAM2:O_LAM2 + 2].copy(),
        p=np.array([[1.0, out[O_P2]], [out[O_P1], 1.0]]), p_L=np.array([[1.0, out[O_PL2]], [out[O_PL1], 1.0]]),
        m=out[O_M:O_M + 2].copy(), k=out[O_K:O_K + 2].copy(), c=out[O_C:O_C + 2].copy(),
        roots=out[O_ROOTS:O_ROOTS + 4].reshape(2, 2).copy(), growth_rate=out[O_GROWTH:O_GROWTH + 2].real.copy(),
        c_s=out[O_CS:O_CS + 2].real.copy(), k_F=out[O_KF:O_KF + 2].copy(), unstable_mode=int(out[O_MODE].real),
        m_s=out[O_MS:O_MS + 2].real.copy(), normalisation=normalisation,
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


def effective_damping(params: Params, mu: float | None = None,
                      normalisation: str = DEFAULT_NORMALISATION) -> EffectiveDamping:
    """Eqs. (11) and (14) with k_mu1, k_mu2 from eq. (22) and zeta_c from eq. (10), N s/m.
    Raises ValueError where a term overflows double precision (naming the parameters)."""
    ma = modal_analysis(params, mu, normalisation)
    kF = float(ma.k_F[ma.unstable_mode].real)
    names = _STRUCT_FIELDS + ("mu_s", "mu_k", "alpha_mu", "beta_mu", "theta_A", "N", "V")
    scale = check_finite("the friction-slope damping k_F N / (zeta_c V) of eq. (11)",
                         kF * params.N / (zeta_c(params) * params.V), params, names)
    s1 = check_finite("the stick-branch damping of eq. (11)", k_mu1(params) * scale, params, names)
    s2 = check_finite("the sliding-branch damping of eq. (11)", k_mu2(params) * scale, params, names)
    c1 = check_finite("c_eff (stick) of eq. (11)", ma.c_si + s1, params, names)
    c2 = check_finite("c_eff (sliding) of eq. (11)", ma.c_si + s2, params, names)
    return EffectiveDamping(c_si=ma.c_si, slope_stick=s1, slope_sliding=s2, c_eff_stick=c1, c_eff_sliding=c2,
                            squeal=bool(c2 < 0))


def hopf_mu(params: Params, mu_lo: float = 0.0, mu_hi: float = 5.0, friction_slope: bool = False,
            n_grid: int = 1001) -> float | None:
    """The smallest friction coefficient at which the linearised system loses stability
    (largest real part of the 4 x 4 eigenvalues crosses zero): the Hopf bifurcation of
    section 3.1.

    Without ``friction_slope`` (the paper's basis): structural damping only (c_si = 0
    of eq. 13), the stiffness K(mu) at mu, the rest of ``params`` fixed. With
    ``friction_slope``: the exact linearisation of eqs. (1)-(5) about the equilibrium
    of ``params`` at mu_s = mu, so that the equilibrium, its friction mu_0 = mu(zeta_0)
    and the falling-friction damping cos^2(theta) (N + F_N) mu'(zeta_0) / V all follow
    mu_s: the Hopf point that continuation in mu_s finds
    (:func:`brakelib.dynamics.continuation.continue_equilibria`). Holding that damping
    at the preset's mu_s while mu varies would mix two friction levels.

    The first upward zero crossing of the largest real part on an ``n_grid`` grid
    of [mu_lo, mu_hi] is refined by Brent's method (xtol 1e-13); a stability window
    narrower than the grid spacing is not seen.

    Parameters
    ----------
    params : Params
        The brake.
    mu_lo, mu_hi : float
        The friction range searched (with ``friction_slope``, mu_lo is at least 1e-6).
    friction_slope : bool
        Include the falling-friction damping (the exact linearisation at mu_s = mu).
    n_grid : int
        Points of the coarse grid.

    Returns
    -------
    float or None
        The friction coefficient at the Hopf point, or None if stable over
        [mu_lo, mu_hi].

    See Also
    --------
    eigen_scan, brakelib.model.criteria.critical_curve

    Examples
    --------
    >>> import brakelib
    >>> round(hopf_mu(brakelib.fundamental()), 4), round(hopf_mu(brakelib.fundamental(), friction_slope=True), 4)
    (0.5365, 0.3215)
    """
    def rate(m: float) -> float:
        if friction_slope:
            return float(np.max(np.linalg.eigvals(linearise(params.replace(mu_s=m)).A).real))
        return float(full_eigenvalues(params, m)[0].real)

    if friction_slope:
        mu_lo = max(mu_lo, 1e-6)  # mu_s must be > 0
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


def eigen_scan(params: Params, mus, normalisation: str = DEFAULT_NORMALISATION) -> EigenScan:
    """Closed-form and numerical stability on a grid of friction coefficients.

    Evaluates :func:`modal_analysis`, :func:`effective_damping` and
    :func:`full_eigenvalues` with mu_s set to each value.

    Parameters
    ----------
    params : Params
        The brake.
    mus : array_like
        The friction coefficients (mu_s values).
    normalisation : {"modulus", "real", "mass"}
        The modal normalisation of eq. (13) (:data:`NORMALISATIONS`).

    Returns
    -------
    EigenScan
        Per mu: ``sigma_closed`` (1/s) and ``omega_closed`` (rad/s) of the unstable
        mode, ``eig`` (len(mus), 4) numerical eigenvalues, ``Delta``, ``c_si`` and
        ``c_eff`` (N s/m; c_si where theta_A = 0), ``coupling``.

    Raises
    ------
    ValueError
        An unknown normalisation, or a term that overflows (named).

    See Also
    --------
    hopf_mu

    Examples
    --------
    >>> import brakelib
    >>> scan = eigen_scan(brakelib.fundamental(), [0.2, 0.85])
    >>> scan.eig.shape, scan.coupling
    ((2, 4), ['viscous', 'stiffness'])
    """
    mus = np.asarray(mus, dtype=float)
    sig, om, ev, dl, cs, ce, cp = [], [], [], [], [], [], []
    for m in mus:
        pm = params.replace(mu_s=float(m))
        ma = modal_analysis(pm, normalisation=normalisation)
        i = ma.unstable_mode
        r = ma.roots[i][np.argmax(ma.roots[i].real)]
        sig.append(r.real)
        om.append(abs(r.imag))
        ev.append(full_eigenvalues(pm))
        dl.append(ma.Delta)
        cs.append(ma.c_si)
        ce.append(effective_damping(pm, normalisation=normalisation).c_eff_sliding if pm.theta_A > 0 else ma.c_si)
        cp.append(ma.coupling)
    return EigenScan(mu=mus, sigma_closed=np.array(sig), omega_closed=np.array(om), eig=np.array(ev),
                     Delta=np.array(dl), c_si=np.array(cs), c_eff=np.array(ce), coupling=cp)
