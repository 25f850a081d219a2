"""Suppression of brake squeal chaos by changing one parameter: paper section 3.4, Table 2.

For each parameter of Table 2 the question is: by how much (in % of its nominal
value, decrease and increase separately) must it change, all else fixed, so that the
critical static friction coefficient of a chaos criterion rises to ``target``
(Table 2: mu_crit > 1)? The criteria are those of :mod:`brakelib.criteria`:
negative sliding (eq. 21, the paper's choice for Table 2, with k_mu2 held constant
as mu varies) or stiffness mode coupling (eq. 19). Nothing of the physics is
re-implemented here; this module only scales one parameter and root-finds (eq. 21
itself runs in the compiled kernels of :mod:`brakelib.model.criteria`).

Method (:func:`required_change`). The change is written ``factor = 1 + pct/100``.
For each direction the size s = |factor - 1| is scanned outward on a log-spaced grid
until mu_crit(s) >= target; the bracket is then refined with ``scipy.optimize.brentq``
(to mu_crit = target within 1e-6) where mu_crit is continuous, or by bisection to the
edge where the criterion stops predicting chaos (``kind = "vanishes"``: e.g. the
stiffness coupling disappears, so mu_crit jumps from below target to "none"), or to
a jump of mu_crit across the target (``kind = "jump"``). No crossing over the whole
searched range gives ``None`` ("not possible"). The settings of a search are one
record, :class:`SearchSettings`.

Treatment of "no mu_crit". mu_crit = None from the criterion means that no chaos is
predicted for mu up to ``criteria.MU_MAX`` (no stiffness coupling, or c_si never
reaches the negative-sliding damping): counted as suppressed. The one other case,
V_c,o = V sin(theta_A) <= zeta_c V (the limit cycle cannot reach negative sliding,
eq. 20), is counted as suppressed by default (``no_negative_sliding="suppressed"``),
which reproduces Table 2's theta_A row; ``"not-suppressed"`` treats it as "criterion
not applicable, chaos not excluded" (which reproduces the zeta_c row instead; the
paper is not consistent between the two rows, see
:data:`brakelib.book.table2.PAPER_NOTES`).

Parameter meanings (Table 2). Structural parameters m_a, m_b, k_a, k_b, c_a, c_b,
k_H and theta are scaled alone ("for sprag angle theta constant"); p goes through
:meth:`Params.replace`, i.e. the pressure model of :mod:`brakelib.presets` (eq. 29
for k_H, m_b and k_b fixed by default); V is scaled at fixed theta_A. zeta_c and
k_mu2 are derived quantities: they are overridden in eq. (21) through
``criteria.mu_crit_negative_sliding(..., zeta_c_fixed=, k_mu2_fixed=)``, every other
quantity (k_mu1 = mu(zeta_c) of the law, k_mu2 when zeta_c varies) staying at its
nominal value. k_mu2 may change sign (a decrease beyond -100%), as in Table 2.

Modal-mass normalisation. c_si of complex modes needs a real modal mass (eq. 13);
``normalisation`` chooses it (:data:`brakelib.model.stability.NORMALISATIONS`, the
evidence for the default is documented there), and
:func:`brakelib.book.table2.table2_normalisations` computes Table 2 under all of them
beside the paper's values (the comparison with the paper is the book's, not this
module's: nothing here knows the paper's numbers).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np
from scipy.optimize import brentq, minimize

from brakelib.dynamics.solver import take_options
from brakelib.model import criteria as _criteria
from brakelib.model.friction import k_mu2 as _k_mu2
from brakelib.model.friction import zeta_c as _zeta_c
from brakelib.model.presets import Params
from brakelib.model.stability import DEFAULT_NORMALISATION, normalisation_code

__all__ = [
    "TABLE2_PARAMETERS",
    "CRITERIA",
    "SearchSettings",
    "mu_crit_of",
    "required_change",
    "Change",
    "SuppressionRow",
    "SuppressionTable",
    "suppression_table",
    "design_margin",
    "CombinedChange",
    "smallest_combined_change",
    "Table2Sensitivity",
    "table2_sensitivity",
]

#: Table 2's parameters, in the paper's order.
TABLE2_PARAMETERS: tuple[str, ...] = (
    "m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "p", "theta",
    "zeta_c", "k_mu2", "theta_A", "V", "N",
)
_FIELD_PARAMETERS = ("m_a", "m_b", "k_a", "k_b", "c_a", "c_b", "k_H", "p", "theta", "theta_A", "V", "N")
_SIGN_CHANGING = ("k_mu2",)  # may pass through zero: decrease unbounded below -100%
_NO_NEGATIVE_SLIDING = ("suppressed", "not-suppressed")
_FINE_GRID = 400  # the criterion's own mu grid, used to re-check every root

CRITERIA = ("negative-sliding", "stiffness")
_EQUATION = {"negative-sliding": "eq. 21", "stiffness": "eq. 19"}

# ---------------------------------------------------------------------------
# validation and settings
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


def _check_no_negative_sliding(value: str) -> None:
    if value not in _NO_NEGATIVE_SLIDING:
        raise ValueError(f"no_negative_sliding={value!r}: must be 'suppressed' or 'not-suppressed'")


@dataclass(frozen=True)
class SearchSettings:
    """How a Table 2 search runs (validated on construction).

    ``target`` mu_crit to reach (dimensionless, > 0); ``criterion`` one of
    :data:`CRITERIA`; ``hold_k_mu2`` keep k_mu2 at its nominal value as mu varies
    (Table 2 does); ``no_negative_sliding`` how V_c,o <= zeta_c V counts
    ("suppressed" or "not-suppressed"); ``normalisation`` c_si's real modal mass
    (:data:`brakelib.model.stability.NORMALISATIONS`); ``max_factor`` > 1 and
    ``min_factor`` in (0, 1) the range of scale factors searched; ``per_decade``
    points of the outward log grid per decade of |factor - 1|; ``n_grid`` the mu grid
    of eq. (21) while searching (results are re-checked on the criterion's 400).
    """

    target: float = 1.0
    criterion: str = "negative-sliding"
    hold_k_mu2: bool = True
    no_negative_sliding: str = "suppressed"
    normalisation: str = DEFAULT_NORMALISATION
    max_factor: float = 1e4
    min_factor: float = 1e-4
    per_decade: int = 12
    n_grid: int = 60

    def __post_init__(self) -> None:
        object.__setattr__(self, "target", _check_target(self.target))
        _check_criterion(self.criterion)
        _check_no_negative_sliding(self.no_negative_sliding)
        normalisation_code(self.normalisation)
        if not (self.max_factor > 1 and 0 < self.min_factor < 1):
            raise ValueError("need max_factor > 1 and 0 < min_factor < 1")
        if not (int(self.per_decade) == self.per_decade >= 1 and int(self.n_grid) == self.n_grid >= 2):
            raise ValueError(f"per_decade={self.per_decade!r}, n_grid={self.n_grid!r}: need integers >= 1 and >= 2")

    def with_grid(self, n_grid: int) -> "SearchSettings":
        return dataclasses.replace(self, n_grid=n_grid)


#: the :class:`SearchSettings` fields the Table 2 functions take as keywords, with their
#: defaults (``target`` and ``criterion`` are their own parameters)
_SEARCH_KEYWORDS = {f.name: f.default for f in dataclasses.fields(SearchSettings)
                    if f.name not in ("target", "criterion")}


def _search_settings(where: str, target: float, criterion: str, options) -> SearchSettings:
    """The :class:`SearchSettings` of a call: ``target``, ``criterion`` and the keywords."""
    _, kw = take_options(where, options, plain=_SEARCH_KEYWORDS, solver_fields=())
    return SearchSettings(target, criterion, **kw)


# ---------------------------------------------------------------------------
# mu_crit with some parameters scaled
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
               hold_k_mu2: bool = True, n_grid: int = _FINE_GRID, no_negative_sliding: str = "suppressed",
               normalisation: str = DEFAULT_NORMALISATION) -> tuple[float, str]:
    """mu_crit (dimensionless) with the parameters of ``factors`` (name -> scale factor) scaled.

    Returns ``(value, reason)``: ``value`` is mu_crit, ``math.inf`` where the
    criterion predicts no chaos for mu <= criteria.MU_MAX (or, with
    ``no_negative_sliding="suppressed"``, where negative sliding cannot occur at all),
    ``-math.inf`` where negative sliding cannot occur and that is counted as not
    suppressed. Raises ValueError for parameters outside their allowed ranges.
    """
    _check_criterion(criterion)
    _check_no_negative_sliding(no_negative_sliding)
    prm, over = _apply(params, dict(factors or {}))
    if criterion == "stiffness":
        c = _criteria.mu_crit_stiffness(prm)
        return (c.value, "") if c.exists else (math.inf, c.reason)
    zc = over.get("zeta_c", _zeta_c(prm))
    if not prm.V_c > zc * prm.V:
        reason = f"V_c,o = {prm.V_c:.4g} m/s <= zeta_c V = {zc * prm.V:.4g} m/s: no negative sliding (eq. 20)"
        return (math.inf if no_negative_sliding == "suppressed" else -math.inf), reason
    c = _criteria.mu_crit_negative_sliding(prm, hold_k_mu2=hold_k_mu2, n_grid=n_grid, k_mu2_fixed=over.get("k_mu2"),
                                           zeta_c_fixed=over.get("zeta_c"), normalisation=normalisation)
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


class _MuCritCurve:
    """mu_crit as a function of the size s = |factor - 1| of one parameter's change in
    one direction (cached), and the :class:`Change` records built from it."""

    def __init__(self, params: Params, parameter: str, direction: str, settings: SearchSettings):
        self.params, self.parameter, self.direction, self.settings = params, parameter, direction, settings
        self.sign = -1.0 if direction == "decrease" else 1.0
        self.s_max = _s_limits(params, parameter, direction, settings.min_factor, settings.max_factor)
        edge = self.sign * 100.0 * self.s_max
        self.searched = (0.0, edge) if direction == "increase" else (edge, 0.0)
        self.cache: dict[float, tuple[float, str]] = {}

    def __call__(self, s: float) -> tuple[float, str]:
        if s not in self.cache:
            st = self.settings
            self.cache[s] = mu_crit_of(self.params, {self.parameter: 1.0 + self.sign * s}, st.criterion, st.hold_k_mu2,
                                       st.n_grid, st.no_negative_sliding, st.normalisation)
        return self.cache[s]

    def gap(self, s: float) -> float:
        """mu_crit(s) - target."""
        return self(s)[0] - self.settings.target

    def change(self, s: float, before: float, kind: str, reason: str = "") -> Change:
        """The change of size ``s`` (mu_crit there and at ``before``, just short of it)."""
        return Change(self.parameter, self.direction, self.sign * 100.0 * s, 1.0 + self.sign * s, kind, self(s)[0],
                      self(before)[0], self.searched, reason)

    def not_possible(self) -> Change:
        vmax = max(v for v, _ in self.cache.values())
        return Change(self.parameter, self.direction, None, None, "none", None, None, self.searched,
                      f"not possible: mu_crit stays below {self.settings.target:g} over the searched range "
                      f"(max {vmax:.4g})")


def _scan_outward(curve: _MuCritCurve) -> tuple[float, float] | None:
    """The first grid step (a, b) of s with mu_crit(a) < target <= mu_crit(b), or None."""
    s_prev = 0.0
    for s in _s_grid(curve.s_max, curve.direction, curve.parameter, curve.settings.per_decade):
        if curve.gap(float(s)) >= 0:
            return s_prev, float(s)
        s_prev = float(s)
    return None


def _bisect(g: Callable[[float], float], a: float, b: float) -> tuple[float, float]:
    """One bisection step keeping g(a) < 0 <= g(b)."""
    m = 0.5 * (a + b)
    return (a, m) if g(m) >= 0 else (m, b)


def _continuous_root(curve: _MuCritCurve, a: float, b: float) -> tuple[float | None, float, float]:
    """Brent's root of mu_crit(s) = target in [a, b] where mu_crit is finite at both
    ends (bisecting towards finite ends first); (root or None, a, b)."""
    g = curve.gap
    while True:
        if math.isfinite(g(a)) and math.isfinite(g(b)):
            try:
                r = brentq(g, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            except ValueError:
                return None, a, b
            # brentq returns one end of a final bracket: a jump there is not a root
            return (r if abs(g(r)) <= 1e-7 else None), a, b
        if b - a <= 1e-13 * max(b, 1e-3):
            return None, a, b
        a, b = _bisect(g, a, b)


def _edge(curve: _MuCritCurve, a: float, b: float) -> Change:
    """Bisect to the discontinuity in [a, b]: the criterion vanishes or mu_crit jumps there."""
    while b - a > 1e-12 * max(b, 1e-3):
        a, b = _bisect(curve.gap, a, b)
    vb, why = curve(b)
    if math.isinf(vb):
        return curve.change(b, a, "vanishes", f"criterion predicts no chaos beyond this change ({why})")
    return curve.change(b, a, "jump", f"mu_crit jumps from {curve(a)[0]:.4g} to {vb:.4g} here")


def _search(params: Params, parameter: str, direction: str, settings: SearchSettings) -> Change:
    """The smallest change of ``parameter`` in ``direction`` reaching the target (see the module doc)."""
    curve = _MuCritCurve(params, parameter, direction, settings)
    v0, _ = curve(0.0)
    if v0 >= settings.target:
        return Change(parameter, direction, 0.0, 1.0, "nominal", v0, None, curve.searched, "already at or above target")
    bracket = _scan_outward(curve)
    if bracket is None:
        return curve.not_possible()
    root, a, b = _continuous_root(curve, *bracket)
    if root is not None:
        return curve.change(root, a, "root")
    return _edge(curve, a, b)


def _one_direction(params: Params, parameter: str, direction: str, settings: SearchSettings) -> Change:
    """:func:`_search`, redone on the criterion's own mu grid if a root found on the
    coarse search grid does not hold on it."""
    res = _search(params, parameter, direction, settings)
    if (settings.criterion == "negative-sliding" and settings.n_grid != _FINE_GRID and res.factor is not None
            and res.kind == "root"):
        fine, _ = mu_crit_of(params, {parameter: res.factor}, settings.criterion, settings.hold_k_mu2, _FINE_GRID,
                             settings.no_negative_sliding, settings.normalisation)
        if not abs(fine - res.mu_crit) <= 1e-9:
            res = _search(params, parameter, direction, settings.with_grid(_FINE_GRID))
    return res


def required_change(params: Params, parameter: str, target: float = 1.0, criterion: str = "negative-sliding",
                    direction: str = "both", **options) -> dict[str, Change] | Change:
    """The % change of ``parameter`` alone that brings mu_crit up to ``target``.

    ``direction`` "decrease", "increase" or "both" (a dict of the two). Decreases
    scan factor in [min_factor, 1) (k_mu2: down to 1 - max_factor, through a change
    of sign), increases (1, max_factor] (theta, theta_A: below pi/2). ``n_grid`` is
    the mu grid of eq. (21) used while searching; every result is re-checked with
    the criterion's default grid (400) and the search is redone on that grid if the
    two disagree. ``**options`` are the other fields of :class:`SearchSettings`
    (``hold_k_mu2``, ``no_negative_sliding``, ``normalisation``, ``max_factor``,
    ``min_factor``, ``per_decade``, ``n_grid``; its defaults); an unknown keyword is
    a TypeError. Returns :class:`Change` (``pct`` None: not possible).
    """
    _check_parameter(parameter)
    settings = _search_settings("required_change", target, criterion, options)
    if direction == "both":
        return {d: _one_direction(params, parameter, d, settings) for d in ("decrease", "increase")}
    if direction not in ("decrease", "increase"):
        raise ValueError(f"direction={direction!r}: must be 'decrease', 'increase' or 'both'")
    return _one_direction(params, parameter, direction, settings)


# ---------------------------------------------------------------------------
# the table
@dataclass(frozen=True)
class SuppressionRow:
    """One row of Table 2: the % decrease and increase of ``parameter`` (None: not
    possible), mu_crit at nominal, a note, and the two :class:`Change` records."""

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
    normalisation: str = DEFAULT_NORMALISATION
    runtime_s: float = field(default=0.0, compare=False)

    @property
    def margin(self) -> float | None:
        """mu_crit - mu_s of the design as it stands (negative: chaos possible at mu_s)."""
        return None if self.mu_crit_nominal is None else self.mu_crit_nominal - self.mu_s

    def as_dict(self, reference: Mapping[str, tuple] | None = None) -> dict[str, Any]:
        """Every field as JSON-ready values; ``reference`` (parameter -> (decrease %,
        increase %), e.g. the paper's Table 2, :data:`brakelib.book.paper.PAPER_TABLE2`)
        goes along as ``"paper"`` when given."""
        fin = lambda v: None if v is None or not math.isfinite(v) else v  # noqa: E731
        out = {
            "target": self.target,
            "criterion": self.criterion,
            "rows": [{"parameter": r.parameter, "decrease_pct": r.decrease_pct, "increase_pct": r.increase_pct}
                     for r in self.rows],
            "mu_crit_nominal": fin(self.mu_crit_nominal),
            "mu_s": self.mu_s,
            "margin": fin(self.margin),
            "hold_k_mu2": self.hold_k_mu2,
            "no_negative_sliding": self.no_negative_sliding,
            "normalisation": self.normalisation,
            "details": {r.parameter: {"decrease": r.decrease.as_dict(), "increase": r.increase.as_dict(),
                                      "reason": r.reason or None} for r in self.rows},
            "runtime_s": self.runtime_s,
        }
        if reference is not None:
            out["paper"] = {k: {"decrease_pct": v[0], "increase_pct": v[1]} for k, v in reference.items()}
        return out

    def text(self, reference: Mapping[str, tuple] | None = None) -> str:
        """The table as text; with ``reference`` (parameter -> (decrease %, increase %),
        e.g. :data:`brakelib.book.paper.PAPER_TABLE2`) two more columns beside ours."""
        def pct(v):
            return "not possible" if v is None else f"{v:+.1f}%"

        def ppct(v):
            return "-" if v is None else f"{v:+.0f}%"

        mc = "none" if self.mu_crit_nominal is None else f"{self.mu_crit_nominal:.4f}"
        mg = "n/a" if self.margin is None else f"{self.margin:+.4f}"
        norm = "" if self.normalisation == DEFAULT_NORMALISATION else f"   (c_si: {self.normalisation})"
        lines = [f"criterion: {self.criterion}   target: mu_crit >= {self.target:g}   "
                 f"(k_mu2 held: {self.hold_k_mu2}){norm}",
                 f"nominal mu_crit ({_EQUATION[self.criterion]}) = {mc}, mu_s = {self.mu_s:g}, "
                 f"margin mu_crit - mu_s = {mg}"]
        head = f"{'parameter':<9} {'decrease':>14} {'increase':>14}"
        if reference is not None:
            head += f" {'paper dec':>10} {'paper inc':>10}"
        lines += [head + "  note", "-" * (len(head) + 6)]
        for r in self.rows:
            line = f"{r.parameter:<9} {pct(r.decrease_pct):>14} {pct(r.increase_pct):>14}"
            if reference is not None:
                pd, pi = reference.get(r.parameter, (None, None))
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
                      parameters: Sequence[str] = TABLE2_PARAMETERS, *,
                      progress: Callable[[str], None] | None = None, **options) -> SuppressionTable:
    """Table 2 for ``params`` (the paper uses ``real().with_damping(0.1)``): the %
    change of each of ``parameters`` that lifts mu_crit to ``target``.

    ``**options`` are the other fields of :class:`SearchSettings` (``hold_k_mu2``,
    ``no_negative_sliding``, ``normalisation``, ``max_factor``, ``min_factor``,
    ``per_decade``, ``n_grid``; its defaults; an unknown keyword is a TypeError);
    ``progress``, if given, is called with each parameter's name once its row is done.
    """
    t0 = time.perf_counter()
    settings = _search_settings("suppression_table", target, criterion, options)
    hold_k_mu2, no_negative_sliding, normalisation = (settings.hold_k_mu2, settings.no_negative_sliding,
                                                      settings.normalisation)
    parameters = tuple(parameters)
    for p in parameters:
        _check_parameter(p)
    nominal, _ = mu_crit_of(params, None, criterion, hold_k_mu2, _FINE_GRID, no_negative_sliding, normalisation)
    nominal_or_none = nominal if math.isfinite(nominal) else None
    rows = []
    for name in parameters:
        dec, inc = (_one_direction(params, name, d, settings) for d in ("decrease", "increase"))
        rows.append(SuppressionRow(name, dec.pct, inc.pct, nominal_or_none, _row_reason(dec, inc), dec, inc))
        if progress is not None:
            progress(name)
    return SuppressionTable(settings.target, criterion, tuple(rows), nominal_or_none, params.mu_s, hold_k_mu2,
                            no_negative_sliding, normalisation, time.perf_counter() - t0)


def design_margin(params: Params, criterion: str = "negative-sliding", hold_k_mu2: bool = True,
                  normalisation: str = DEFAULT_NORMALISATION) -> float | None:
    """mu_crit - mu_s for the design as it stands (dimensionless); None where no mu_crit exists."""
    v, _ = mu_crit_of(params, None, criterion, hold_k_mu2, normalisation=normalisation)
    return v - params.mu_s if math.isfinite(v) else None


# ---------------------------------------------------------------------------
# how firm the table is: the target and the damping moved
@dataclass(frozen=True)
class Table2Sensitivity:
    """Table 2 again with the target and the damping moved by +- ``step`` (a fraction),
    from :func:`table2_sensitivity`: ``base`` the table itself, ``tables`` the four
    variants keyed "target -10%", "target +10%", "damping -10%", "damping +10%"."""

    step: float
    base: SuppressionTable
    tables: dict[str, SuppressionTable]

    def entries(self, parameter: str, direction: str) -> list[float | None]:
        """One entry's % change (None: not possible) in the base table and in each
        variant, for ``direction`` "decrease" or "increase"."""
        if direction not in ("decrease", "increase"):
            raise ValueError(f"direction={direction!r}: must be 'decrease' or 'increase'")
        out = []
        for t in (self.base, *self.tables.values()):
            row = next((r for r in t.rows if r.parameter == parameter), None)
            if row is None:
                raise ValueError(f"parameter={parameter!r}: not a row of this table")
            out.append(row.decrease_pct if direction == "decrease" else row.increase_pct)
        return out

    def spread(self, parameter: str, direction: str) -> tuple[float | None, float | None]:
        """(smallest, largest) of :meth:`entries`; (None, None) where no variant has a
        possible change, and None bounds are never mixed with numbers: an entry
        possible in some variants only gives the range of those."""
        vals = [v for v in self.entries(parameter, direction) if v is not None]
        return (min(vals), max(vals)) if vals else (None, None)

    def possible_everywhere(self, parameter: str, direction: str) -> bool:
        """Whether the entry is possible in the base table and in every variant."""
        return all(v is not None for v in self.entries(parameter, direction))


def table2_sensitivity(params: Params, target: float = 1.0, step: float = 0.1, **table_kwargs) -> Table2Sensitivity:
    """Table 2 (:func:`suppression_table`) for ``params`` and for the target and both
    modal dampings moved by -step and +step: how much each required change moves
    when the goal or the damping (the least certain inputs of a real brake) is off by
    ``step`` (default 10%).

    Parameters
    ----------
    params : Params
        The brake (the paper's Table 2: ``real().with_damping(0.1)``).
    target : float
        mu_crit to reach (dimensionless), > 0.
    step : float
        Relative move of the target and of the damping, 0 < step < 1.
    **table_kwargs
        Passed to :func:`suppression_table` (criterion, parameters, ...).

    Returns
    -------
    Table2Sensitivity
        The table and its four variants.

    Raises
    ------
    ValueError
        For a step outside (0, 1) or a bad target (see :func:`suppression_table`).
    """
    if not (isinstance(step, (int, float, np.floating)) and math.isfinite(step) and 0 < step < 1):
        raise ValueError(f"step={step!r}: must be in (0, 1) (a fraction: 0.1 moves target and damping by 10%)")
    target = _check_target(target)
    base = suppression_table(params, target=target, **table_kwargs)
    pct = f"{100 * step:.0f}%"
    tables = {f"target -{pct}": suppression_table(params, target=target * (1 - step), **table_kwargs),
              f"target +{pct}": suppression_table(params, target=target * (1 + step), **table_kwargs),
              f"damping -{pct}": suppression_table(params.with_damping(1 - step), target=target, **table_kwargs),
              f"damping +{pct}": suppression_table(params.with_damping(1 + step), target=target, **table_kwargs)}
    return Table2Sensitivity(float(step), base, tables)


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

    def applied(self, params: Params) -> Params:
        """``params`` with the combined change made, for simulating the brake after it.

        Raises
        ------
        ValueError
            If the change is not feasible, or changes a parameter that is not a field of
            :class:`~brakelib.Params` (zeta_c, k_mu2: friction-law overrides).
        """
        if not self.feasible or self.changes_pct is None:
            raise ValueError(f"combined change: not feasible ({self.message}); nothing to apply")
        factors = {k: 1.0 + v / 100.0 for k, v in self.changes_pct.items()}
        changed, over = _apply(params, factors)
        if over:
            raise ValueError(f"combined change of {', '.join(over)}: friction-law overrides, not Params fields; "
                             "it cannot be simulated")
        return changed

    def as_dict(self) -> dict[str, Any]:
        mc = self.mu_crit if self.mu_crit is None or math.isfinite(self.mu_crit) else None
        return {"parameters": list(self.parameters), "changes_pct": self.changes_pct, "mu_crit": mc,
                "norm": self.norm, "feasible": self.feasible, "target": self.target, "criterion": self.criterion,
                "message": self.message}


def _combined_parameters(parameters: Sequence[str]) -> tuple[str, ...]:
    parameters = tuple(parameters)
    if not parameters:
        raise ValueError("give at least one parameter")
    for p in parameters:
        _check_parameter(p)
        if p in _SIGN_CHANGING:
            raise ValueError(f"{p}: may change sign, not supported by the log-change minimisation")
    return parameters


def _log_box(bounds: tuple[float, float]) -> tuple[float, float]:
    """The % bounds as bounds on u = ln(factor)."""
    lo, hi = bounds
    if not (-100 < lo < 0 < hi):
        raise ValueError(f"bounds={bounds!r}: need -100 < lower < 0 < upper (%)")
    return math.log1p(lo / 100), math.log1p(hi / 100)


class _CombinedProblem:
    """mu_crit as a function of the log-factors u of several parameters (cached), and
    the constraint min(mu_crit, MU_MAX) - target >= 0 ("no chaos" counts as MU_MAX)."""

    def __init__(self, params: Params, parameters: tuple[str, ...], settings: SearchSettings):
        self.params, self.parameters, self.settings = params, parameters, settings
        self.cache: dict[tuple, float] = {}

    def mu_at(self, u) -> float:
        key = tuple(np.round(np.asarray(u, float), 14))
        if key not in self.cache:
            st = self.settings
            try:
                v, _ = mu_crit_of(self.params, {p: math.exp(x) for p, x in zip(self.parameters, key)}, st.criterion,
                                  st.hold_k_mu2, st.n_grid, st.no_negative_sliding, st.normalisation)
            except ValueError:
                v = -math.inf
            self.cache[key] = v
        return self.cache[key]

    def constraint(self, u) -> float:
        v = self.mu_at(u)
        return min(v, _criteria.MU_MAX) - self.settings.target if v > -math.inf else -self.settings.target


def _starting_points(params: Params, parameters: tuple[str, ...], bounds: tuple[float, float],
                     settings: SearchSettings, starts: Iterable[Sequence[float]] | None) -> list[np.ndarray]:
    """The given ``starts`` (%), each single-parameter solution inside the % ``bounds``,
    and two points on the box's diagonal (half way to each corner in ln(factor))."""
    n = len(parameters)
    lo, hi = bounds
    box = _log_box(bounds)
    x0s = [np.log1p(np.asarray(s, float) / 100) for s in (starts or ())]
    for j, p in enumerate(parameters):
        for d in ("decrease", "increase"):
            c = _one_direction(params, p, d, settings)
            if c.pct is not None and lo <= c.pct <= hi:
                x = np.zeros(n)
                x[j] = math.log(c.factor)
                x0s.append(x)
    x0s.append(np.full(n, 0.5 * box[1]))
    x0s.append(np.full(n, 0.5 * box[0]))
    return x0s


def _best_feasible(problem: _CombinedProblem, x0s: list[np.ndarray], box: tuple[float, float]) -> np.ndarray | None:
    """SLSQP from each start; the feasible end point of least ||u||, or None."""
    n = len(problem.parameters)
    best = None
    for x0 in x0s:
        res = minimize(lambda u: float(np.dot(u, u)), x0, jac=lambda u: 2 * np.asarray(u), method="SLSQP",
                       bounds=[box] * n, constraints=[{"type": "ineq", "fun": problem.constraint}],
                       options={"maxiter": 200, "ftol": 1e-12, "eps": 1e-7})
        u = np.clip(res.x, *box)
        if problem.constraint(u) >= -1e-6 and (best is None or np.dot(u, u) < np.dot(best, best)):
            best = u
    return best


def smallest_combined_change(params: Params, parameters: Sequence[str] = ("m_a", "k_a", "k_b"),
                             bounds: tuple[float, float] = (-50.0, 50.0), target: float = 1.0,
                             criterion: str = "negative-sliding", *,
                             starts: Iterable[Sequence[float]] | None = None, **options) -> CombinedChange:
    """Minimise ||ln(factor)|| over several parameters subject to mu_crit >= target.

    ``bounds`` are % changes applied to every parameter. SLSQP from several starting
    points (the single-parameter solutions inside the bounds, two points on the
    box's diagonal, and ``starts`` in %); the constraint uses min(mu_crit, MU_MAX)
    so that "no chaos" is finite. ``**options`` are the other fields of
    :class:`SearchSettings` (``hold_k_mu2``, ``no_negative_sliding``,
    ``normalisation``, ``n_grid``, ...; its defaults; an unknown keyword is a
    TypeError).
    """
    settings = _search_settings("smallest_combined_change", target, criterion, options)
    parameters = _combined_parameters(parameters)
    box = _log_box(bounds)
    problem = _CombinedProblem(params, parameters, settings)
    best = _best_feasible(problem, _starting_points(params, parameters, bounds, settings, starts), box)
    if best is None:
        return CombinedChange(parameters, None, None, None, False, settings.target, criterion,
                              f"infeasible: no combination within {bounds[0]:+g}%..{bounds[1]:+g}% found with "
                              f"mu_crit >= {settings.target:g}")
    v = problem.mu_at(best)
    return CombinedChange(parameters, {p: 100 * math.expm1(x) for p, x in zip(parameters, best)}, v,
                          float(np.linalg.norm(best)), True, settings.target, criterion,
                          "ok" if math.isfinite(v) else "ok (criterion predicts no chaos at the optimum)")
