"""Suppression of brake squeal chaos by changing one parameter: paper section 3.4, Table 2.

For each parameter of Table 2 the question is: by how much (in % of its nominal
value, decrease and increase separately) must it change, all else fixed, so that the
critical static friction coefficient of a chaos criterion rises to ``target``
(Table 2: mu_crit > 1)? The criteria are those of :mod:`brakelib.criteria`:
negative sliding (eq. 21, the paper's choice for Table 2, with k_mu2 held constant
as mu varies) or stiffness mode coupling (eq. 19). Nothing of the physics is
re-implemented here; this module only scales one parameter and root-finds.

Method (:func:`required_change`). The change is written ``factor = 1 + pct/100``.
For each direction the size s = |factor - 1| is scanned outward on a log-spaced grid
until mu_crit(s) >= target; the bracket is then refined with ``scipy.optimize.brentq``
(to mu_crit = target within 1e-6) where mu_crit is continuous, or by bisection to the
edge where the criterion stops predicting chaos (``kind = "vanishes"``: e.g. the
stiffness coupling disappears, so mu_crit jumps from below target to "none"), or to
a jump of mu_crit across the target (``kind = "jump"``). No crossing over the whole
searched range gives ``None`` ("not possible").

Treatment of "no mu_crit". mu_crit = None from the criterion means that no chaos is
predicted for mu up to ``criteria.MU_MAX`` (no stiffness coupling, or c_si never
reaches the negative-sliding damping): counted as suppressed. The one other case,
V_c,o = V sin(theta_A) <= zeta_c V (the limit cycle cannot reach negative sliding,
eq. 20), is counted as suppressed by default (``no_negative_sliding="suppressed"``),
which reproduces Table 2's theta_A row; ``"not-suppressed"`` treats it as "criterion
not applicable, chaos not excluded" (which reproduces the zeta_c row instead; the
paper is not consistent between the two rows, see ``PAPER_NOTES``).

Parameter meanings (Table 2). Structural parameters m_a, m_b, k_a, k_b, c_a, c_b,
k_H and theta are scaled alone ("for sprag angle theta constant"); p goes through
:meth:`Params.replace`, i.e. the pressure model of :mod:`brakelib.presets` (eq. 29
for k_H, m_b and k_b fixed by default); V is scaled at fixed theta_A. zeta_c and
k_mu2 are derived quantities: they are overridden in eq. (21) through
``criteria.mu_crit_negative_sliding(..., zeta_c_fixed=, k_mu2_fixed=)``, every other
quantity (k_mu1 = mu(zeta_c) of the law, k_mu2 when zeta_c varies) staying at its
nominal value. k_mu2 may change sign (a decrease beyond -100%), as in Table 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

import numpy as np
from scipy.optimize import brentq, minimize

from brakelib.model import criteria as _criteria
from brakelib.model.friction import k_mu2 as _k_mu2
from brakelib.model.friction import zeta_c as _zeta_c
from brakelib.book.paper import PAPER_TABLE2
from brakelib.model.presets import Params

__all__ = [
    "TABLE2_PARAMETERS",
    "CRITERIA",
    "PAPER_TABLE2",
    "PAPER_NOTES",
    "mu_crit_negative_sliding_with",
    "mu_crit_of",
    "required_change",
    "Change",
    "SuppressionRow",
    "SuppressionTable",
    "suppression_table",
    "design_margin",
    "CombinedChange",
    "smallest_combined_change",
]

#: Table 2's parameters, in the paper's order.
TABLE2_PARAMETERS: tuple[str, ...] = (
    "m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "p", "theta",
    "zeta_c", "k_mu2", "theta_A", "V", "N",
)
_FIELD_PARAMETERS = ("m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "p", "theta", "theta_A", "V", "N")
_OVERRIDES = ("zeta_c", "k_mu2")
_SIGN_CHANGING = ("k_mu2",)  # may pass through zero: decrease unbounded below -100%

CRITERIA = ("negative-sliding", "stiffness")

PAPER_NOTES: dict[str, str] = {
    "zeta_c": "paper: 'Not Possible' (falling friction secondary to stiffness coupling)",
    "k_mu2": "paper: -789700% = sign change with |k_mu2| x 7896 (text: '>7898x')",
    "theta_A": "paper: -95%; in our model the negative-sliding criterion ceases to exist at "
               "sin(theta_A) = zeta_c (-92.5%), the same condition as zeta_c x 13.3",
    "p": "paper's pressure law also changes m_b, k_b ([18], not given); ours: eq. (29) only",
}


# ---------------------------------------------------------------------------
# criteria with overrides
def mu_crit_negative_sliding_with(params: Params, zeta_c: float | None = None, k_mu2: float | None = None,
                                  hold_k_mu2: bool = True, n_grid: int = 400) -> _criteria.Criterion:
    """Eq. (21) mu_crit with zeta_c and/or k_mu2 overridden (None: from the friction law).

    A given ``k_mu2`` is held constant as mu varies (whatever ``hold_k_mu2``); a given
    ``zeta_c`` replaces eq. (10)'s value in eq. (21). Calls
    :func:`brakelib.criteria.mu_crit_negative_sliding` only.
    """
    return _criteria.mu_crit_negative_sliding(params, hold_k_mu2=hold_k_mu2, n_grid=n_grid,
                                              k_mu2_fixed=k_mu2, zeta_c_fixed=zeta_c)


def _check_criterion(criterion: str) -> None:
    if criterion not in CRITERIA:
        raise ValueError(f"criterion={criterion!r}: must be one of {', '.join(CRITERIA)}")


def _check_parameter(parameter: str) -> None:
    if parameter not in TABLE2_PARAMETERS:
        raise ValueError(f"unknown parameter {parameter!r}; valid: {', '.join(TABLE2_PARAMETERS)}")


def _check_target(target: float) -> float:
    try:
        t = float(target)
    except (TypeError, ValueError):
        raise ValueError(f"target={target!r}: must be a positive finite number") from None
    if not (math.isfinite(t) and t > 0):
        raise ValueError(f"target={target!r}: must be a positive finite number")
    return t


def _apply(params: Params, factors: dict[str, float]) -> tuple[Params, dict[str, float]]:
    """Params with the field parameters scaled, and the overrides (zeta_c, k_mu2)."""
    changes = {k: getattr(params, k) * f for k, f in factors.items() if k in _FIELD_PARAMETERS}
    over = {}
    if "zeta_c" in factors:
        over["zeta_c"] = _zeta_c(params) * factors["zeta_c"]
    if "k_mu2" in factors:
        over["k_mu2"] = _k_mu2(params) * factors["k_mu2"]
    if "p" in changes and "k_H" in changes:
        # scale k_H on top of the pressure law, not instead of it
        changes["k_H"] = params.at_pressure(changes["p"]).k_H * factors["k_H"]
    return (params.replace(**changes) if changes else params), over


def mu_crit_of(params: Params, factors: dict[str, float] | None = None, criterion: str = "negative-sliding",
               hold_k_mu2: bool = True, n_grid: int = 400,
               no_negative_sliding: str = "suppressed") -> tuple[float, str]:
    """mu_crit with the parameters of ``factors`` (name -> scale factor) scaled.

    Returns ``(value, reason)``: ``value`` is mu_crit, ``math.inf`` where the
    criterion predicts no chaos for mu <= criteria.MU_MAX (or, with
    ``no_negative_sliding="suppressed"``, where negative sliding cannot occur at all),
    ``-math.inf`` where negative sliding cannot occur and that is counted as not
    suppressed. Raises ValueError for parameters outside their allowed ranges.
    """
    _check_criterion(criterion)
    prm, over = _apply(params, dict(factors or {}))
    if criterion == "stiffness":
        c = _criteria.mu_crit_stiffness(prm)
        return (c.value, "") if c.exists else (math.inf, c.reason)
    zc = over.get("zeta_c", _zeta_c(prm))
    if not prm.V_c > zc * prm.V:
        reason = (f"V_c,o = {prm.V_c:.4g} m/s <= zeta_c V = {zc * prm.V:.4g} m/s: no negative sliding (eq. 20)")
        if no_negative_sliding == "suppressed":
            return math.inf, reason
        if no_negative_sliding == "not-suppressed":
            return -math.inf, reason
        raise ValueError(f"no_negative_sliding={no_negative_sliding!r}: must be 'suppressed' or 'not-suppressed'")
    c = mu_crit_negative_sliding_with(prm, zeta_c=over.get("zeta_c"), k_mu2=over.get("k_mu2"),
                                      hold_k_mu2=hold_k_mu2, n_grid=n_grid)
    return (c.value, c.reason) if c.exists else (math.inf, c.reason)


# ---------------------------------------------------------------------------
# one parameter, one direction
@dataclass(frozen=True)
class Change:
    """The smallest change of one parameter in one direction that gives mu_crit >= target.

    ``pct`` signed % change (None: not possible in the searched range), ``factor`` =
    1 + pct/100, ``kind`` "root" (mu_crit = target there, continuous), "vanishes"
    (the criterion stops predicting chaos there: mu_crit jumps from below target to
    none), "jump" (mu_crit jumps across target), "nominal" (already >= target),
    "none" (no crossing); ``mu_crit`` the value reached (inf: no chaos predicted),
    ``mu_crit_before`` the value just short of the change, ``searched`` the range of
    pct scanned, ``reason`` a note.
    """

    parameter: str
    direction: str
    pct: float | None
    factor: float | None
    kind: str
    mu_crit: float | None
    mu_crit_before: float | None
    searched: tuple[float, float]
    reason: str = ""

    def as_dict(self) -> dict[str, Any]:
        fin = lambda v: None if v is None or not math.isfinite(v) else v  # noqa: E731
        return {"pct": self.pct, "factor": self.factor, "kind": self.kind, "mu_crit": fin(self.mu_crit),
                "mu_crit_before": fin(self.mu_crit_before), "searched_pct": list(self.searched),
                "reason": self.reason or None}


def _s_limits(params: Params, parameter: str, direction: str, min_factor: float, max_factor: float) -> float:
    """Largest |factor - 1| searched in ``direction`` (valid-range aware)."""
    if direction == "decrease":
        if parameter in _SIGN_CHANGING:
            return max_factor
        return 1.0 - min_factor
    s = max_factor - 1.0
    if parameter in ("theta", "theta_A"):
        s = min(s, (math.pi / 2) / getattr(params, parameter) * (1 - 1e-9) - 1.0)
    return s


def _s_grid(s_max: float, direction: str, parameter: str, per_decade: int) -> np.ndarray:
    s_min = min(1e-3, s_max / 10)
    n = max(int(math.ceil(per_decade * math.log10(s_max / s_min))), 2) + 1
    g = np.geomspace(s_min, s_max, n)
    if direction == "decrease" and parameter not in _SIGN_CHANGING:
        # factor -> 0 needs log spacing in the factor itself
        fmin = 1.0 - s_max
        nf = max(int(math.ceil(per_decade * math.log10(0.5 / fmin))), 2) + 1
        g = np.union1d(g, 1.0 - np.geomspace(fmin, 0.5, nf))
    return np.unique(g)


def required_change(params: Params, parameter: str, target: float = 1.0, criterion: str = "negative-sliding",
                    direction: str = "both", max_factor: float = 1e4, min_factor: float = 1e-4,
                    hold_k_mu2: bool = True, no_negative_sliding: str = "suppressed", per_decade: int = 12,
                    n_grid: int = 60) -> dict[str, Change] | Change:
    """The % change of ``parameter`` alone that brings mu_crit up to ``target``.

    ``direction`` "decrease", "increase" or "both" (a dict of the two). Decreases
    scan factor in [min_factor, 1) (k_mu2: down to 1 - max_factor, through a change
    of sign), increases (1, max_factor] (theta, theta_A: below pi/2). ``n_grid`` is
    the mu grid of eq. (21) used while searching; every result is re-checked with
    the criterion's default grid (400) and the search is redone on that grid if the
    two disagree. Returns :class:`Change` (``pct`` None: not possible).
    """
    _check_parameter(parameter)
    _check_criterion(criterion)
    target = _check_target(target)
    if not (max_factor > 1 and 0 < min_factor < 1):
        raise ValueError("need max_factor > 1 and 0 < min_factor < 1")
    if direction == "both":
        return {d: required_change(params, parameter, target, criterion, d, max_factor, min_factor, hold_k_mu2,
                                   no_negative_sliding, per_decade, n_grid)
                for d in ("decrease", "increase")}
    if direction not in ("decrease", "increase"):
        raise ValueError(f"direction={direction!r}: must be 'decrease', 'increase' or 'both'")
    res = _search(params, parameter, target, criterion, direction, max_factor, min_factor, hold_k_mu2,
                  no_negative_sliding, per_decade, n_grid)
    if criterion == "negative-sliding" and n_grid != 400 and res.factor is not None and res.kind == "root":
        fine, _ = mu_crit_of(params, {parameter: res.factor}, criterion, hold_k_mu2, 400, no_negative_sliding)
        if not abs(fine - res.mu_crit) <= 1e-9:
            res = _search(params, parameter, target, criterion, direction, max_factor, min_factor, hold_k_mu2,
                          no_negative_sliding, per_decade, 400)
    return res


def _search(params, parameter, target, criterion, direction, max_factor, min_factor, hold_k_mu2,
            no_negative_sliding, per_decade, n_grid) -> Change:
    sign = -1.0 if direction == "decrease" else 1.0
    s_max = _s_limits(params, parameter, direction, min_factor, max_factor)
    searched = (0.0, sign * 100.0 * s_max) if direction == "increase" else (sign * 100.0 * s_max, 0.0)
    cache: dict[float, tuple[float, str]] = {}

    def mc(s: float) -> tuple[float, str]:
        if s not in cache:
            cache[s] = mu_crit_of(params, {parameter: 1.0 + sign * s}, criterion, hold_k_mu2, n_grid,
                                  no_negative_sliding)
        return cache[s]

    def done(s, before, kind, reason=""):
        return Change(parameter, direction, sign * 100.0 * s, 1.0 + sign * s, kind, mc(s)[0], mc(before)[0],
                      searched, reason)

    v0, _ = mc(0.0)
    if v0 >= target:
        return Change(parameter, direction, 0.0, 1.0, "nominal", v0, None, searched, "already at or above target")
    s_prev = 0.0
    hit = None
    for s in _s_grid(s_max, direction, parameter, per_decade):
        v, _ = mc(float(s))
        if v >= target:
            hit = float(s)
            break
        s_prev = float(s)
    if hit is None:
        vmax = max(mc(float(s))[0] for s in cache)
        return Change(parameter, direction, None, None, "none", None, None, searched,
                      f"not possible: mu_crit stays below {target:g} over the searched range (max {vmax:.4g})")
    a, b = s_prev, hit  # mu_crit(a) < target <= mu_crit(b)
    g = lambda s: mc(s)[0] - target  # noqa: E731
    while True:
        ga, gb = g(a), g(b)
        if math.isfinite(ga) and math.isfinite(gb):
            try:
                r = brentq(g, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            except ValueError:
                r = None
            if r is not None:
                # brentq returns one end of a final bracket; take the side at or above target if needed
                if abs(g(r)) <= 1e-7:
                    return done(r, a, "root")
            break
        if b - a <= 1e-13 * max(b, 1e-3):
            break
        m = 0.5 * (a + b)
        if g(m) >= 0:
            b = m
        else:
            a = m
    # discontinuity: bisect to the edge
    while b - a > 1e-12 * max(b, 1e-3):
        m = 0.5 * (a + b)
        if g(m) >= 0:
            b = m
        else:
            a = m
    vb, why = mc(b)
    if math.isinf(vb):
        return done(b, a, "vanishes", f"criterion predicts no chaos beyond this change ({why})")
    return done(b, a, "jump", f"mu_crit jumps from {mc(a)[0]:.4g} to {vb:.4g} here")


# ---------------------------------------------------------------------------
# the table
@dataclass(frozen=True)
class SuppressionRow:
    parameter: str
    decrease_pct: float | None
    increase_pct: float | None
    mu_crit: float | None  # at nominal
    reason: str
    decrease: Change
    increase: Change


@dataclass(frozen=True)
class SuppressionTable:
    """Table 2 for ``params``: one row per parameter (see :func:`suppression_table`)."""

    target: float
    criterion: str
    rows: tuple[SuppressionRow, ...]
    mu_crit_nominal: float | None
    mu_s: float
    hold_k_mu2: bool
    no_negative_sliding: str
    runtime_s: float = field(default=0.0, compare=False)

    @property
    def margin(self) -> float | None:
        """mu_crit - mu_s of the design as it stands (negative: chaos possible at mu_s)."""
        return None if self.mu_crit_nominal is None else self.mu_crit_nominal - self.mu_s

    def as_dict(self) -> dict[str, Any]:
        fin = lambda v: None if v is None or not math.isfinite(v) else v  # noqa: E731
        return {
            "target": self.target,
            "criterion": self.criterion,
            "rows": [{"parameter": r.parameter, "decrease_pct": r.decrease_pct, "increase_pct": r.increase_pct}
                     for r in self.rows],
            "mu_crit_nominal": fin(self.mu_crit_nominal),
            "mu_s": self.mu_s,
            "margin": fin(self.margin),
            "hold_k_mu2": self.hold_k_mu2,
            "no_negative_sliding": self.no_negative_sliding,
            "details": {r.parameter: {"decrease": r.decrease.as_dict(), "increase": r.increase.as_dict(),
                                      "reason": r.reason or None} for r in self.rows},
            "paper": {k: {"decrease_pct": v[0], "increase_pct": v[1]} for k, v in PAPER_TABLE2.items()},
            "runtime_s": self.runtime_s,
        }

    def text(self, paper: bool = True) -> str:
        def pct(v):
            return "not possible" if v is None else f"{v:+.1f}%"

        def ppct(v):
            return "-" if v is None else f"{v:+.0f}%"

        mc = "none" if self.mu_crit_nominal is None else f"{self.mu_crit_nominal:.4f}"
        mg = "n/a" if self.margin is None else f"{self.margin:+.4f}"
        lines = [f"criterion: {self.criterion}   target: mu_crit >= {self.target:g}   "
                 f"(k_mu2 held: {self.hold_k_mu2})",
                 f"nominal mu_crit = {mc}, mu_s = {self.mu_s:g}, margin mu_crit - mu_s = {mg}"]
        head = f"{'parameter':<9} {'decrease':>14} {'increase':>14}"
        if paper:
            head += f" {'paper dec':>10} {'paper inc':>10}"
        lines += [head + "  note", "-" * (len(head) + 6)]
        for r in self.rows:
            line = f"{r.parameter:<9} {pct(r.decrease_pct):>14} {pct(r.increase_pct):>14}"
            if paper:
                pd, pi = PAPER_TABLE2.get(r.parameter, (None, None))
                line += f" {ppct(pd):>10} {ppct(pi):>10}"
            lines.append(line + (f"  {r.reason}" if r.reason else ""))
        return "\n".join(lines)


def _row_reason(dec: Change, inc: Change) -> str:
    notes = []
    for c in (dec, inc):
        if c.kind in ("vanishes", "jump"):
            notes.append(f"{c.direction}: {c.kind}")
    if dec.kind == "none" and inc.kind == "none":
        notes.append("not possible either way")
    return "; ".join(notes)


def suppression_table(params: Params, target: float = 1.0, criterion: str = "negative-sliding",
                      parameters: Sequence[str] = TABLE2_PARAMETERS, hold_k_mu2: bool = True,
                      max_factor: float = 1e4, min_factor: float = 1e-4,
                      no_negative_sliding: str = "suppressed", n_grid: int = 60) -> SuppressionTable:
    """Table 2 for ``params`` (the paper uses ``real().with_damping(0.1)``)."""
    import time

    t0 = time.perf_counter()
    _check_criterion(criterion)
    target = _check_target(target)
    parameters = tuple(parameters)
    for p in parameters:
        _check_parameter(p)
    nominal, _ = mu_crit_of(params, None, criterion, hold_k_mu2, 400, no_negative_sliding)
    rows = []
    for name in parameters:
        both = required_change(params, name, target, criterion, "both", max_factor, min_factor, hold_k_mu2,
                               no_negative_sliding, n_grid=n_grid)
        dec, inc = both["decrease"], both["increase"]
        rows.append(SuppressionRow(name, dec.pct, inc.pct, nominal if math.isfinite(nominal) else None,
                                   _row_reason(dec, inc), dec, inc))
    return SuppressionTable(target, criterion, tuple(rows), nominal if math.isfinite(nominal) else None,
                            params.mu_s, hold_k_mu2, no_negative_sliding, time.perf_counter() - t0)


def design_margin(params: Params, criterion: str = "negative-sliding", hold_k_mu2: bool = True) -> float | None:
    """mu_crit - mu_s for the design as it stands; None where no mu_crit exists."""
    v, _ = mu_crit_of(params, None, criterion, hold_k_mu2)
    return v - params.mu_s if math.isfinite(v) else None


# ---------------------------------------------------------------------------
# beyond the paper: smallest combined change
@dataclass(frozen=True)
class CombinedChange:
    """Result of :func:`smallest_combined_change`: ``changes_pct`` name -> % change,
    ``mu_crit`` achieved (inf: no chaos predicted), ``norm`` the Euclidean norm of the
    log-factors, ``feasible`` whether mu_crit >= target within the bounds."""

    parameters: tuple[str, ...]
    changes_pct: dict[str, float] | None
    mu_crit: float | None
    norm: float | None
    feasible: bool
    target: float
    criterion: str
    message: str

    def as_dict(self) -> dict[str, Any]:
        mc = self.mu_crit if self.mu_crit is None or math.isfinite(self.mu_crit) else None
        return {"parameters": list(self.parameters), "changes_pct": self.changes_pct, "mu_crit": mc,
                "norm": self.norm, "feasible": self.feasible, "target": self.target, "criterion": self.criterion,
                "message": self.message}


def smallest_combined_change(params: Params, parameters: Sequence[str] = ("m_a", "k_a", "k_b"),
                             bounds: tuple[float, float] = (-50.0, 50.0), target: float = 1.0,
                             criterion: str = "negative-sliding", hold_k_mu2: bool = True,
                             no_negative_sliding: str = "suppressed", n_grid: int = 60,
                             starts: Iterable[Sequence[float]] | None = None) -> CombinedChange:
    """Minimise ||ln(factor)|| over several parameters subject to mu_crit >= target.

    ``bounds`` are % changes applied to every parameter. SLSQP from several starting
    points (the single-parameter solutions inside the bounds, the corners of the
    box); the constraint uses min(mu_crit, MU_MAX) so that "no chaos" is finite.
    """
    target = _check_target(target)
    _check_criterion(criterion)
    parameters = tuple(parameters)
    if not parameters:
        raise ValueError("give at least one parameter")
    for p in parameters:
        _check_parameter(p)
        if p in _SIGN_CHANGING:
            raise ValueError(f"{p}: may change sign, not supported by the log-change minimisation")
    lo, hi = bounds
    if not (-100 < lo < 0 < hi):
        raise ValueError(f"bounds={bounds!r}: need -100 < lower < 0 < upper (%)")
    ulo, uhi = math.log1p(lo / 100), math.log1p(hi / 100)
    cap = _criteria.MU_MAX
    cache: dict[tuple, float] = {}

    def mu_at(u) -> float:
        key = tuple(np.round(np.asarray(u, float), 14))
        if key not in cache:
            try:
                v, _ = mu_crit_of(params, {p: math.exp(x) for p, x in zip(parameters, key)}, criterion, hold_k_mu2,
                                  n_grid, no_negative_sliding)
            except ValueError:
                v = -math.inf
            cache[key] = v
        return cache[key]

    def con(u):
        v = mu_at(u)
        return min(v, cap) - target if v > -math.inf else -target

    n = len(parameters)
    x0s: list[np.ndarray] = []
    if starts is not None:
        x0s += [np.log1p(np.asarray(s, float) / 100) for s in starts]
    for j, p in enumerate(parameters):
        for c in required_change(params, p, target, criterion, "both", hold_k_mu2=hold_k_mu2,
                                 no_negative_sliding=no_negative_sliding, n_grid=n_grid).values():
            if c.pct is not None and lo <= c.pct <= hi:
                x = np.zeros(n)
                x[j] = math.log(c.factor)
                x0s.append(x)
    x0s.append(np.full(n, 0.5 * uhi))
    x0s.append(np.full(n, 0.5 * ulo))
    best = None
    for x0 in x0s:
        res = minimize(lambda u: float(np.dot(u, u)), x0, jac=lambda u: 2 * np.asarray(u), method="SLSQP",
                       bounds=[(ulo, uhi)] * n, constraints=[{"type": "ineq", "fun": con}],
                       options={"maxiter": 200, "ftol": 1e-12, "eps": 1e-7})
        u = np.clip(res.x, ulo, uhi)
        if con(u) >= -1e-6 and (best is None or np.dot(u, u) < np.dot(best, best)):
            best = u
    if best is None:
        return CombinedChange(parameters, None, None, None, False, target, criterion,
                              f"infeasible: no combination within {lo:+g}%..{hi:+g}% found with mu_crit >= {target:g}")
    v = mu_at(best)
    return CombinedChange(parameters, {p: 100 * math.expm1(x) for p, x in zip(parameters, best)}, v,
                          float(np.linalg.norm(best)), True, target, criterion,
                          "ok" if math.isfinite(v) else "ok (criterion predicts no chaos at the optimum)")
