"""The two conservative analytical criteria for brake squeal chaos, eqs. (18)-(21).

Stiffness mode coupling, eqs. (18)-(19): chaos is possible once mu_s exceeds the mu
at which Delta(mu) = 0, in closed form

    mu_crit = {m_a/k_H [2 sqrt(k_H/m_b (k_a/m_a - k_b/m_b)) - (k_H/m_b + k_a/m_a - k_b/m_b)]
               - sin^2(theta)} / (delta_a cos(theta) sin(theta))

(the first root of Delta; real only when k_a/m_a > k_b/m_b).

Negative sliding, eq. (21): chaos is possible once the limit cycle of eq. (15) is
large enough to reach negative sliding (eq. 20), i.e. at the mu_s where

    c_si(mu) = k_Fi N [(sin(2x) - 2x)(k_mu1 - k_mu2(mu)) / (2 pi) - k_mu2(mu)] / (zeta_c V),
    x = acos(1 - zeta_c V / V_c,o)

c_si from eq. (13) at f(mu, theta); k_mu1 = mu(zeta_c) and k_mu2 (eq. 22) scale with
mu_s unless held fixed (Table 2 holds k_mu2 constant). Solved by a grid scan for the
first sign change above the onset of stiffness coupling, then Brent's method, all in
compiled kernels (:func:`negative_sliding_kernel`; the same steps and tolerances as
``scipy.optimize.brentq``, against which the tests check it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from brakelib.model.friction import k_mu1, k_mu2, zeta_c
from brakelib.model.limit_cycle import negative_sliding_phase
from brakelib.model.presets import Params
from brakelib.model.stability import (DEFAULT_NORMALISATION, NONFINITE, NOUT, NSTRUCT, O_CS, O_KF, O_MODE, OK,
                                      check_finite, discriminant_kernel, effective_damping, modal_analysis,
                                      modal_kernel, normalisation_code, structural_vector)

__all__ = ["Criterion", "mu_crit_stiffness", "mu_crit_stiffness_numeric", "mu_crit_negative_sliding",
           "negative_sliding_balance", "criteria_summary", "lowest_mu_crit", "MECHANISMS", "critical_curve",
           "CriticalCurve", "MU_MAX",
           "brent_kernel", "stiffness_onset_kernel", "negative_sliding_kernel"]

MU_MAX = 5.0  # upper end of the friction range searched by the numerical criteria
ONSET_GRID = 2001  # grid of the stiffness-coupling onset scan over [0, mu_max]
_RTOL_MIN = 4 * np.finfo(float).eps  # scipy.optimize.brentq's default (and smallest) rtol

# Layout of the eq. (21) vector: the structural vector of brakelib.model.stability, then these.
(B_N, B_V, B_X, B_ZC, B_ZCL, B_TH1, B_G1, B_TH2, B_G2, B_T2, B_K2, B_HOLD, B_NORM) = range(NSTRUCT, NSTRUCT + 13)
NEQ21 = NSTRUCT + 13
# Kernel status codes beyond stability's OK, EXCEPTIONAL, NONFINITE.
NOCONV, NOROOT, AT_ONSET, NO_COUPLING = 3, 4, 5, 6
# objectives of brent_kernel
F_DELTA, F_BALANCE = 0, 1


@dataclass(frozen=True)
class Criterion:
    """A critical friction coefficient. ``criterion`` names the equation,
    ``value`` is mu_crit (dimensionless) or None, in which case ``reason`` says why."""

    criterion: str
    value: float | None
    reason: str = ""

    @property
    def exists(self) -> bool:
        return self.value is not None

    def as_dict(self) -> dict:
        return {"criterion": self.criterion, "value": self.value, "reason": self.reason or None}


def mu_crit_stiffness(params: Params) -> Criterion:
    """Eq. (19): closed-form friction coefficient at the onset of stiffness mode coupling
    (dimensionless). Undefined (value None, with the reason) where eq. (19) has no
    real positive root or its terms overflow double precision."""
    name = "stiffness mode coupling (eq. 19)"
    ra, rb, h = params.k_a / params.m_a, params.k_b / params.m_b, params.k_H / params.m_b
    if not all(map(math.isfinite, (ra, rb, h, ra - rb, h + ra - rb))):
        return Criterion(name, None, "eq. (19) overflows double precision for m_a={:.6g}, m_b={:.6g}, k_a={:.6g}, "
                         "k_b={:.6g}, k_H={:.6g}".format(params.m_a, params.m_b, params.k_a, params.k_b, params.k_H))
    if ra <= rb:
        return Criterion(name, None, "k_a/m_a <= k_b/m_b: eq. (19) has no real root (square root of a negative)")
    s, c = math.sin(params.theta), math.cos(params.theta)
    g = params.m_a / params.k_H * (2.0 * math.sqrt(h * (ra - rb)) - (h + ra - rb))
    mu = (g - s * s) / (params.delta_a * c * s)
    if not math.isfinite(mu):
        return Criterion(name, None, f"eq. (19) gives mu = {mu!r}: its terms overflow double precision for "
                         f"m_a={params.m_a:.6g}, m_b={params.m_b:.6g}, k_a={params.k_a:.6g}, k_b={params.k_b:.6g}, "
                         f"k_H={params.k_H:.6g}, theta={params.theta:.6g}")
    if mu <= 0:
        return Criterion(name, None, f"eq. (19) gives mu = {mu:.4g} <= 0: no stiffness coupling for "
                         f"delta_a = {params.delta_a:+.0f} (Spurr's condition tan(theta) < -delta_a mu fails)")
    return Criterion(name, float(mu))


# ---------------------------------------------------------------------------
# compiled kernels
@njit(cache=True)
def balance_kernel(q, mu, w):
    """c_si(mu) minus the right side of eq. (21), N s/m, from the eq. (21) vector ``q``
    (scratch ``w``: complex, NOUT). Returns (value, status)."""
    st = modal_kernel(q, mu, int(q[B_NORM]), w)
    if st != OK:
        return math.nan, st
    i = int(w[O_MODE].real)
    k1 = mu * q[B_TH1] * q[B_G1]
    k2 = q[B_K2] if q[B_HOLD] != 0.0 else (mu * q[B_TH2] * q[B_G2] - mu) * q[B_ZCL] / q[B_T2]
    x = q[B_X]
    rhs = w[O_KF + i].real * q[B_N] * ((math.sin(2 * x) - 2 * x) * (k1 - k2) / (2 * math.pi) - k2) / (q[B_ZC] * q[B_V])
    v = w[O_CS + i].real - rhs
    return v, (OK if math.isfinite(v) else NONFINITE)


@njit(cache=True)
def _objective(which, q, x, w):
    if which == F_DELTA:
        d = discriminant_kernel(q, x)
        return d, (OK if math.isfinite(d) else NONFINITE)
    return balance_kernel(q, x, w)


@njit(cache=True)
def brent_kernel(which, q, w, xa, xb, xtol, rtol, maxiter):
    """Brent's root of objective ``which`` (F_DELTA: Delta of eq. 8, F_BALANCE: eq. 21)
    in [xa, xb], the algorithm of ``scipy.optimize.brentq`` (inverse quadratic
    extrapolation with bisection safeguard, tolerance xtol + rtol |x|). Returns
    (root, status); NONFINITE where the objective is not finite."""
    xpre, xcur = xa, xb
    xblk = fblk = spre = scur = 0.0
    fpre, st = _objective(which, q, xpre, w)
    if st != OK:
        return xpre, st
    fcur, st = _objective(which, q, xcur, w)
    if st != OK:
        return xcur, st
    if fpre * fcur > 0:
        return math.nan, NOROOT
    if fpre == 0:
        return xpre, OK
    if fcur == 0:
        return xcur, OK
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and (fpre < 0) != (fcur < 0):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur, OK
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # secant
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # inverse quadratic
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur, st = _objective(which, q, xcur, w)
        if st != OK:
            return xcur, st
    return xcur, NOCONV


@njit(cache=True)
def _grid_point(i, n, lo, hi, step):
    """Point i of numpy.linspace(lo, hi, n) (the same arithmetic: i step + lo, last = hi)."""
    return hi if i == n - 1 else i * step + lo


@njit(cache=True)
def _sign(v):
    return 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)


@njit(cache=True)
def stiffness_onset_kernel(q, mu_max, n_grid, w):
    """The first mu in [0, mu_max] where Delta (eq. 8) turns from > 0 to <= 0: grid scan
    of ``n_grid`` points, then Brent (xtol 1e-14). Returns (mu, status); NOROOT if none."""
    step = mu_max / (n_grid - 1)
    d_prev = discriminant_kernel(q, 0.0)
    if not math.isfinite(d_prev):
        return 0.0, NONFINITE
    for i in range(1, n_grid):
        m = _grid_point(i, n_grid, 0.0, mu_max, step)
        d = discriminant_kernel(q, m)
        if not math.isfinite(d):
            return m, NONFINITE
        if d_prev > 0 and d <= 0:
            return brent_kernel(F_DELTA, q, w, _grid_point(i - 1, n_grid, 0.0, mu_max, step), m, 1e-14, _RTOL_MIN,
                                100)
        d_prev = d
    return math.nan, NOROOT


@njit(cache=True)
def negative_sliding_kernel(q, mu_max, n_grid, w):
    """Eq. (21)'s mu_crit: the onset of stiffness coupling (NO_COUPLING if none below
    mu_max), then the first sign change of the balance on ``n_grid`` points from just
    above it to mu_max, refined by Brent (xtol = rtol = 1e-13). Returns (mu, status):
    OK, AT_ONSET (balance <= 0 from the onset on; mu = that point), NOROOT (no sign
    change), or a failure (EXCEPTIONAL, NONFINITE, NOCONV) at mu."""
    onset, st = stiffness_onset_kernel(q, mu_max, ONSET_GRID, w)
    if st == NOROOT:
        return math.nan, NO_COUPLING
    if st != OK:
        return onset, st
    lo = onset * (1 + 1e-9) + 1e-12
    step = (mu_max - lo) / (n_grid - 1)
    v_prev, st = balance_kernel(q, lo, w)
    if st != OK:
        return lo, st
    if v_prev <= 0:
        return lo, AT_ONSET
    for i in range(1, n_grid):
        m = _grid_point(i, n_grid, lo, mu_max, step)
        v, st = balance_kernel(q, m, w)
        if st != OK:
            return m, st
        if _sign(v) != _sign(v_prev):
            return brent_kernel(F_BALANCE, q, w, _grid_point(i - 1, n_grid, lo, mu_max, step), m, 1e-13, 1e-13, 100)
        v_prev = v
    return onset, NOROOT


# ---------------------------------------------------------------------------
_FRICTION_FIELDS = ("m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "theta", "delta_a", "mu_k", "alpha_mu",
                    "beta_mu", "theta_A", "N", "V")


def _fail(status: int, what: str, mu: float, params: Params):
    """ValueError for a failed kernel status (naming the parameters)."""
    if status == NONFINITE:
        check_finite(f"{what} at mu={mu:.6g}", math.inf, params, _FRICTION_FIELDS)
    if status == NOCONV:
        raise ValueError(f"{what}: Brent's method did not converge at mu={mu:.6g}")
    raise ValueError(f"{what}: mu={mu!r} is an exceptional point (Delta = 0 or f = 0), modes not separable")


def mu_crit_stiffness_numeric(params: Params, mu_max: float = MU_MAX, n_grid: int = ONSET_GRID) -> Criterion:
    """The first root of Delta(mu) = 0 (eq. 18) by grid scan and Brent's method: the
    numerical reference for eq. (19) (dimensionless). Raises ValueError where Delta
    overflows double precision (naming the parameters)."""
    name = "stiffness mode coupling (root of Delta)"
    mu, st = stiffness_onset_kernel(structural_vector(params), float(mu_max), int(n_grid), np.empty(NOUT, complex))
    if st == NOROOT:
        return Criterion(name, None, f"Delta(mu) > 0 for all mu in [0, {mu_max}]")
    if st != OK:
        _fail(st, "Delta of eq. (8)", mu, params)
    return Criterion(name, float(mu))


def _eq21_vector(params: Params, zc: float, x: float, k2_fixed: float | None, normalisation: str) -> np.ndarray:
    """The float vector balance_kernel reads: eq. (8)'s parameters, then N, V, the phase
    x, zeta_c of eq. (21), the law's zeta_c, the friction law's factors at zeta_c and
    2 theta_A (so that k_mu1(mu) = mu tanh(alpha zeta_c) (mu_k + (1 - mu_k)
    sech(beta zeta_c)) exactly as eq. (5) evaluates it), k_mu2 if held, the normalisation."""
    q = np.empty(NEQ21)
    q[:NSTRUCT] = structural_vector(params)
    zl = zeta_c(params)
    a, b, mk = params.alpha_mu, params.beta_mu, params.mu_k
    t2 = 2.0 * params.theta_A
    q[B_N], q[B_V], q[B_X], q[B_ZC], q[B_ZCL] = params.N, params.V, x, zc, zl
    q[B_TH1], q[B_G1] = np.tanh(a * zl), mk + (1.0 - mk) / np.cosh(b * zl)
    q[B_TH2], q[B_G2], q[B_T2] = np.tanh(a * t2), mk + (1.0 - mk) / np.cosh(b * t2), t2
    q[B_K2], q[B_HOLD] = (math.nan, 0.0) if k2_fixed is None else (float(k2_fixed), 1.0)
    q[B_NORM] = normalisation_code(normalisation)
    return q


def _phase(params: Params, zeta_c_fixed: float | None) -> tuple[float, float]:
    """(zeta_c, x) of eq. (21): the law's zeta_c or ``zeta_c_fixed``, x = acos(1 - zeta_c V / V_c,o).
    ValueError where V_c,o <= zeta_c V (eq. 20: no negative sliding)."""
    if zeta_c_fixed is None:
        return zeta_c(params), negative_sliding_phase(params)
    zc = float(zeta_c_fixed)
    if not (zc > 0 and params.V_c > zc * params.V):
        raise ValueError(f"V_c,o = V sin(theta_A) = {params.V_c:.4g} m/s <= zeta_c V = {zc * params.V:.4g} m/s: the "
                         "bilinear limit cycle cannot reach negative sliding (eq. 20)")
    return zc, math.acos(1.0 - zc * params.V / params.V_c)


def negative_sliding_balance(params: Params, mu: float, k_mu2_fixed: float | None = None,
                             zeta_c_fixed: float | None = None,
                             normalisation: str = DEFAULT_NORMALISATION) -> float:
    """c_si(mu) minus the right side of eq. (21), N s/m; its zero is mu_crit.

    The friction slopes at static friction mu: k_mu1 = mu(zeta_c) and, unless
    ``k_mu2_fixed`` is given, k_mu2 of eq. (22), both evaluated with mu_s = mu.
    ``zeta_c_fixed`` replaces eq. (10)'s zeta_c in eq. (21) (the phase
    acos(1 - zeta_c V / V_c,o) and the denominator zeta_c V) as an independent
    parameter; k_mu1 and k_mu2 stay those of the friction law. c_si under
    ``normalisation`` (:data:`brakelib.model.stability.NORMALISATIONS`).
    """
    if zeta_c_fixed is not None and not (zeta_c_fixed > 0 and params.V_c > zeta_c_fixed * params.V):
        raise ValueError(f"zeta_c={zeta_c_fixed!r}: eq. (21) needs 0 < zeta_c V < V_c,o = {params.V_c:.4g} m/s")
    zc, x = _phase(params, zeta_c_fixed)
    v, st = balance_kernel(_eq21_vector(params, zc, x, k_mu2_fixed, normalisation), float(mu), np.empty(NOUT, complex))
    if st != OK:
        _fail(st, "the balance of eq. (21)", float(mu), params)
    return float(v)


def mu_crit_negative_sliding(params: Params, hold_k_mu2: bool = False, mu_max: float = MU_MAX,
                             n_grid: int = 400, k_mu2_fixed: float | None = None,
                             zeta_c_fixed: float | None = None,
                             normalisation: str = DEFAULT_NORMALISATION) -> Criterion:
    """Eq. (21): the smallest mu_s above the onset of stiffness coupling at which the
    eq. (15) limit cycle reaches negative sliding (dimensionless).

    ``hold_k_mu2`` keeps k_mu2 at the value of ``params`` as mu varies (as Table 2
    does); by default k_mu2 follows eq. (22) at each mu. ``k_mu2_fixed`` holds k_mu2
    at that value instead (implies holding); ``zeta_c_fixed`` overrides zeta_c in
    eq. (21) (see :func:`negative_sliding_balance`); ``normalisation`` chooses c_si's
    real modal mass (:data:`brakelib.model.stability.NORMALISATIONS`). Value None
    (with the reason) where negative sliding cannot occur or no root exists below
    ``mu_max``; ValueError (naming the parameters) where eq. (21) overflows.
    """
    name = "negative sliding (eq. 21)"
    try:
        zc, x = _phase(params, zeta_c_fixed)
    except ValueError as e:
        return Criterion(name, None, str(e))
    if k_mu2_fixed is None and hold_k_mu2:
        k_mu2_fixed = k_mu2(params)
    q = _eq21_vector(params, zc, x, k_mu2_fixed, normalisation)
    mu, st = negative_sliding_kernel(q, float(mu_max), int(n_grid), np.empty(NOUT, complex))
    if st == OK:
        return Criterion(name, float(mu))
    if st == AT_ONSET:
        return Criterion(name, float(mu), "satisfied from the onset of stiffness coupling")
    if st == NO_COUPLING:
        return Criterion(name, None, "no stiffness mode coupling below mu = %g, so c_si stays positive" % mu_max)
    if st == NOROOT:
        return Criterion(name, None, f"c_si never reaches the negative-sliding damping for mu in "
                         f"({mu:.4g}, {mu_max}] (normal load N too large or damping too high)")
    _fail(st, "eq. (21)", mu, params)


def _entry(fn):
    """(value, None) or (None, reason): a ValueError or a non-finite number becomes the reason."""
    try:
        v = fn()
    except ValueError as e:
        return None, str(e)
    if isinstance(v, float) and not math.isfinite(v):
        return None, f"not finite ({v!r}): these parameters overflow double precision"
    return v, None


def criteria_summary(params: Params, normalisation: str = DEFAULT_NORMALISATION) -> dict:
    """All quantities printed by ``brakelib criteria``: zeta_c, k_mu1, k_mu2, Delta at
    mu_s ((rad/s)^4), the coupling type, c_si and c_eff (N s/m), and both mu_crit.

    Every entry ``key`` has a ``key_reason``: None where the value is defined, else
    the reason it is not (the value is then None, never inf or NaN).
    """
    out: dict = {}

    def put(key, fn):
        out[key], out[key + "_reason"] = _entry(fn)

    put("zeta_c", lambda: zeta_c(params))
    put("k_mu1", lambda: k_mu1(params))
    put("k_mu2", lambda: k_mu2(params))
    ma, ma_reason = _entry(lambda: modal_analysis(params, normalisation=normalisation))
    put("Delta", lambda: ma.Delta if ma is not None else _raise(ma_reason))
    put("coupling", lambda: ma.coupling if ma is not None else _raise(ma_reason))
    put("c_si", lambda: ma.c_si if ma is not None else _raise(ma_reason))
    put("c_eff", lambda: effective_damping(params, normalisation=normalisation).c_eff_sliding)
    for key, fn in (("mu_crit_stiffness", mu_crit_stiffness),
                    ("mu_crit_negative_sliding", lambda p: mu_crit_negative_sliding(p, normalisation=normalisation))):
        c, why = _entry(lambda: fn(params))
        out[key], out[key + "_reason"] = (None, why) if c is None else (c.value, c.reason or None)
    return out


#: The two closed-form criteria of section 3 and the mechanism each stands for.
MECHANISMS = {"eq. 19": "stiffness coupling", "eq. 21": "negative sliding"}


def lowest_mu_crit(mu_crit_stiffness: float | None, mu_crit_negative_sliding: float | None) -> tuple:
    """The criteria's critical friction: the lower of eq. (19)'s and eq. (21)'s that exist.

    Both are necessary conditions for chaotic squeal (section 3, eqs. 18-21), so chaos
    is possible once mu_s exceeds either: the verdict of ``brakelib criteria``, of the
    explorer and of the report's criteria section.

    Parameters
    ----------
    mu_crit_stiffness, mu_crit_negative_sliding : float or None
        mu_crit of eq. (19) and of eq. (21) (:func:`mu_crit_stiffness`,
        :func:`mu_crit_negative_sliding`); None or a non-finite number where it does not exist.

    Returns
    -------
    value : float or None
        The lower mu_crit, None where neither exists.
    equation : {"eq. 19", "eq. 21"} or None
        Which gives it (:data:`MECHANISMS` names the mechanism).

    Examples
    --------
    >>> lowest_mu_crit(0.52, 0.57), lowest_mu_crit(None, 0.57), lowest_mu_crit(None, float("nan"))
    ((0.52, 'eq. 19'), (0.57, 'eq. 21'), (None, None))
    """
    found = [(float(v), eq) for v, eq in ((mu_crit_stiffness, "eq. 19"), (mu_crit_negative_sliding, "eq. 21"))
             if isinstance(v, (int, float)) and math.isfinite(v)]
    return min(found) if found else (None, None)


def _raise(reason: str):
    raise ValueError(reason)


@dataclass(frozen=True)
class CriticalCurve:
    """Both criteria along one parameter (Figure 11): ``values`` of ``param`` and the
    eq. (19) and eq. (21) mu_crit at each (None where the criterion does not exist)."""

    param: str
    values: np.ndarray
    stiffness: list
    negative_sliding: list

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The two curves as float arrays with NaN for "does not exist" (for plotting only)."""
        f = lambda xs: np.array([np.nan if x is None else x for x in xs], dtype=float)  # noqa: E731
        return f(self.stiffness), f(self.negative_sliding)


def critical_curve(params: Params, param: str, values, normalisation: str = DEFAULT_NORMALISATION) -> CriticalCurve:
    """Evaluate eqs. (19) and (21) with ``param`` set to each of ``values`` (any
    :meth:`Params.replace` name, e.g. ``theta_deg`` or ``p``)."""
    values = np.asarray(values, dtype=float)
    s, n = [], []
    for v in values:
        pv = params.replace(**{param: float(v)})
        s.append(mu_crit_stiffness(pv).value)
        n.append(mu_crit_negative_sliding(pv, normalisation=normalisation).value)
    return CriticalCurve(param=param, values=values, stiffness=s, negative_sliding=n)
