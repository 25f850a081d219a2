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
first sign change above the onset of stiffness coupling, then ``scipy.optimize.brentq``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from brakelib.model.friction import k_mu1, k_mu2, zeta_c
from brakelib.model.limit_cycle import negative_sliding_phase
from brakelib.model.presets import Params
from brakelib.model.stability import discriminant, modal_analysis

__all__ = ["Criterion", "mu_crit_stiffness", "mu_crit_stiffness_numeric", "mu_crit_negative_sliding",
           "negative_sliding_balance", "criteria_summary", "critical_curve", "CriticalCurve"]

MU_MAX = 5.0  # upper end of the friction range searched by the numerical criteria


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
    """Eq. (19): closed-form friction coefficient at the onset of stiffness mode coupling."""
    name = "stiffness mode coupling (eq. 19)"
    ra, rb, h = params.k_a / params.m_a, params.k_b / params.m_b, params.k_H / params.m_b
    if ra <= rb:
        return Criterion(name, None, "k_a/m_a <= k_b/m_b: eq. (19) has no real root (square root of a negative)")
    s, c = math.sin(params.theta), math.cos(params.theta)
    g = params.m_a / params.k_H * (2.0 * math.sqrt(h * (ra - rb)) - (h + ra - rb))
    mu = (g - s * s) / (params.delta_a * c * s)
    if mu <= 0:
        return Criterion(name, None, f"eq. (19) gives mu = {mu:.4g} <= 0: no stiffness coupling for "
                         f"delta_a = {params.delta_a:+.0f} (Spurr's condition tan(theta) < -delta_a mu fails)")
    return Criterion(name, float(mu))


def mu_crit_stiffness_numeric(params: Params, mu_max: float = MU_MAX, n_grid: int = 2001) -> Criterion:
    """The first root of Delta(mu) = 0 (eq. 18) by grid scan and brentq: the
    numerical reference for eq. (19)."""
    name = "stiffness mode coupling (root of Delta)"
    grid = np.linspace(0.0, mu_max, n_grid)
    d = np.array([discriminant(params, m) for m in grid])
    idx = np.nonzero((d[:-1] > 0) & (d[1:] <= 0))[0]
    if idx.size == 0:
        return Criterion(name, None, f"Delta(mu) > 0 for all mu in [0, {mu_max}]")
    i = idx[0]
    return Criterion(name, float(brentq(lambda m: discriminant(params, m), grid[i], grid[i + 1], xtol=1e-14)))


def negative_sliding_balance(params: Params, mu: float, k_mu2_fixed: float | None = None,
                             zeta_c_fixed: float | None = None) -> float:
    """c_si(mu) minus the right side of eq. (21), N s/m; its zero is mu_crit.

    The friction slopes at static friction mu: k_mu1 = mu(zeta_c) and, unless
    ``k_mu2_fixed`` is given, k_mu2 of eq. (22), both evaluated with mu_s = mu.
    ``zeta_c_fixed`` replaces eq. (10)'s zeta_c in eq. (21) (the phase
    acos(1 - zeta_c V / V_c,o) and the denominator zeta_c V) as an independent
    parameter; k_mu1 and k_mu2 stay those of the friction law.
    """
    pm = params.replace(mu_s=mu)
    ma = modal_analysis(pm, mu)
    i = ma.unstable_mode
    if zeta_c_fixed is None:
        x = negative_sliding_phase(pm)
        zc = zeta_c(pm)
    else:
        zc = float(zeta_c_fixed)
        if not (zc > 0 and pm.V_c > zc * pm.V):
            raise ValueError(f"zeta_c={zc!r}: eq. (21) needs 0 < zeta_c V < V_c,o = {pm.V_c:.4g} m/s")
        x = math.acos(1.0 - zc * pm.V / pm.V_c)
    k1 = k_mu1(pm)
    k2 = k_mu2(pm) if k_mu2_fixed is None else k_mu2_fixed
    rhs = ma.k_F[i].real * pm.N * ((math.sin(2 * x) - 2 * x) * (k1 - k2) / (2 * math.pi) - k2) / (zc * pm.V)
    return ma.c_si - rhs


def mu_crit_negative_sliding(params: Params, hold_k_mu2: bool = False, mu_max: float = MU_MAX,
                             n_grid: int = 400, k_mu2_fixed: float | None = None,
                             zeta_c_fixed: float | None = None) -> Criterion:
    """Eq. (21): the smallest mu_s above the onset of stiffness coupling at which the
    eq. (15) limit cycle reaches negative sliding.

    ``hold_k_mu2`` keeps k_mu2 at the value of ``params`` as mu varies (as Table 2
    does); by default k_mu2 follows eq. (22) at each mu. ``k_mu2_fixed`` holds k_mu2
    at that value instead (implies holding); ``zeta_c_fixed`` overrides zeta_c in
    eq. (21) (see :func:`negative_sliding_balance`).
    """
    name = "negative sliding (eq. 21)"
    try:
        if zeta_c_fixed is None:
            negative_sliding_phase(params)
        elif not (zeta_c_fixed > 0 and params.V_c > zeta_c_fixed * params.V):
            raise ValueError(f"V_c,o = V sin(theta_A) = {params.V_c:.4g} m/s <= zeta_c V = "
                             f"{zeta_c_fixed * params.V:.4g} m/s: the bilinear limit cycle cannot reach "
                             "negative sliding (eq. 20)")
    except ValueError as e:
        return Criterion(name, None, str(e))
    stiff = mu_crit_stiffness_numeric(params, mu_max=mu_max)
    if not stiff.exists:
        return Criterion(name, None, "no stiffness mode coupling below mu = %g, so c_si stays positive" % mu_max)
    if k_mu2_fixed is not None:
        k2 = float(k_mu2_fixed)
    else:
        k2 = k_mu2(params) if hold_k_mu2 else None
    lo = stiff.value * (1 + 1e-9) + 1e-12
    grid = np.linspace(lo, mu_max, n_grid)
    vals = np.array([negative_sliding_balance(params, m, k2, zeta_c_fixed) for m in grid])
    idx = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    if vals[0] <= 0:
        return Criterion(name, float(lo), "satisfied from the onset of stiffness coupling")
    if idx.size == 0:
        return Criterion(name, None, f"c_si never reaches the negative-sliding damping for mu in "
                         f"({stiff.value:.4g}, {mu_max}] (normal load N too large or damping too high)")
    i = idx[0]
    root = brentq(lambda m: negative_sliding_balance(params, m, k2, zeta_c_fixed), grid[i], grid[i + 1],
                  xtol=1e-13, rtol=1e-13)
    return Criterion(name, float(root))


def criteria_summary(params: Params) -> dict:
    """All quantities printed by ``brakelib criteria``: zeta_c, k_mu1, k_mu2, Delta at
    mu_s, the coupling type, c_si and c_eff (N s/m), and both mu_crit."""
    from brakelib.model.stability import effective_damping

    ma = modal_analysis(params)
    s = mu_crit_stiffness(params)
    n = mu_crit_negative_sliding(params)
    try:
        km2, km2_reason = k_mu2(params), None
    except ValueError as e:  # theta_A = 0: eq. (22) is 0/0, and so is c_eff of eq. (11)
        km2, km2_reason = None, str(e)
    c_eff = None if km2 is None else effective_damping(params).c_eff_sliding
    return {
        "zeta_c": zeta_c(params),
        "k_mu1": k_mu1(params),
        "k_mu2": km2,
        "k_mu2_reason": km2_reason,
        "Delta": ma.Delta,
        "coupling": ma.coupling,
        "c_si": ma.c_si,
        "c_eff": c_eff,
        "c_eff_reason": km2_reason,
        "mu_crit_stiffness": s.value,
        "mu_crit_stiffness_reason": s.reason or None,
        "mu_crit_negative_sliding": n.value,
        "mu_crit_negative_sliding_reason": n.reason or None,
    }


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


def critical_curve(params: Params, param: str, values) -> CriticalCurve:
    """Evaluate eqs. (19) and (21) with ``param`` set to each of ``values`` (any
    :meth:`Params.replace` name, e.g. ``theta_deg`` or ``p``)."""
    values = np.asarray(values, dtype=float)
    s, n = [], []
    for v in values:
        pv = params.replace(**{param: float(v)})
        s.append(mu_crit_stiffness(pv).value)
        n.append(mu_crit_negative_sliding(pv).value)
    return CriticalCurve(param=param, values=values, stiffness=s, negative_sliding=n)
