"""Robust suppression: the change of one parameter's mean that makes an outcome rare
under scatter, beside Table 2's deterministic change.

For each parameter (default :data:`ROBUST_PARAMETERS`, the structural rows of
Table 2) and each direction, the smallest relative change r of its mean (all of its
samples multiplied by 1 + r, so its CoV is kept; the other parameters' draws
unchanged: common random numbers) at which the 95% Wilson upper bound of the
occurrence of the outcome (:mod:`brakelib.studies.linear`) is below ``target``
(default 1%). The outcome is one of :data:`ROBUST_OUTCOMES`: ``instability`` (an
eigenvalue with a positive real part, the default), ``stiffness_coupling`` (eq. 19)
or ``negative_sliding`` (eq. 21), evaluated at each sample's own mu_s or, with
``mu_s=``, at one friction level for all: ``outcome="negative_sliding", mu_s=1.0`` is
the paper's own question of Table 2 (mu_crit of eq. 21 above 1) asked of a scattered
brake. Found by an outward log-spaced scan of |r| up to the
searched range, then bisection of the first bracket (the occurrence is a step
function of r, so the bisection stops at a resolution of 1e-3 of |r|). "Not
possible" (pct None) where no change in the range reaches the target.

The deterministic change beside it is :func:`brakelib.design.suppression.required_change`
for the brake's own values: with the stiffness criterion (instability, stiffness
coupling) the change that lifts eq. (19)'s mu_crit above the friction level (no
stiffness coupling there), with the negative-sliding criterion eq. (21)'s (k_mu2 held,
as Table 2 holds it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brakelib.dynamics.solver import take_options
from brakelib.studies.linear import eigenvalues, linear_outputs
from brakelib.studies.occurrence import Occurrence, occurrence

__all__ = ["ROBUST_PARAMETERS", "ROBUST_OUTCOMES", "RobustChange", "robust_change", "robust_suppression",
           "change_under_scatter"]

ROBUST_PARAMETERS = ("m_a", "m_b", "k_a", "k_b", "k_H", "theta")
#: The outcomes a robust change can bring below its target, and the criterion of the
#: deterministic change beside it.
ROBUST_OUTCOMES = {"instability": "stiffness", "stiffness_coupling": "stiffness",
                   "negative_sliding": "negative-sliding"}
_EQ = {"stiffness": "eq. (19)", "negative-sliding": "eq. (21)"}
_RESOLUTION = 1e-3


@dataclass(frozen=True)
class RobustChange:
    """``parameter``, ``direction`` ("decrease"/"increase"), ``pct`` the % change of
    its mean (None: not possible within ``searched_pct``), ``occurrence`` of
    ``outcome`` there (an :class:`Occurrence`; at the largest change searched when
    not possible), ``deterministic_pct`` the change of
    :func:`brakelib.design.suppression.required_change` by ``criterion`` (None: not
    possible) and its ``deterministic_kind``; ``mu_s`` the friction level every
    sample was evaluated at (None: its own)."""

    parameter: str
    direction: str
    pct: float | None
    occurrence: Occurrence
    searched_pct: float
    deterministic_pct: float | None
    deterministic_kind: str
    target: float
    outcome: str = "instability"
    mu_s: float | None = None

    @property
    def criterion(self) -> str:
        """The deterministic change's criterion ("stiffness" or "negative-sliding")."""
        return ROBUST_OUTCOMES[self.outcome]

    def as_dict(self) -> dict:
        return {"parameter": self.parameter, "direction": self.direction, "pct": self.pct,
                "occurrence": self.occurrence.occurrence, "ci_high": self.occurrence.ci_high,
                "n": self.occurrence.n, "searched_pct": self.searched_pct, "target": self.target,
                "outcome": self.outcome, "mu_s": self.mu_s, "criterion": self.criterion,
                "deterministic_pct": self.deterministic_pct, "deterministic_kind": self.deterministic_kind}

    def text(self) -> str:
        fmt = lambda v: "not possible" if v is None else f"{v:+.1f}%"  # noqa: E731
        return (f"{self.parameter:<6} {self.direction:<8} robust {fmt(self.pct):>13} ({self.outcome} "
                f"{100 * self.occurrence.occurrence:.2f}%, upper {100 * self.occurrence.ci_high:.2f}%)   "
                f"{_EQ[self.criterion]} {fmt(self.deterministic_pct):>13}")


def _check_outcome(outcome: str, mu_s) -> None:
    if outcome not in ROBUST_OUTCOMES:
        raise ValueError(f"outcome={outcome!r}: must be one of {', '.join(ROBUST_OUTCOMES)}")
    if mu_s is not None and not (isinstance(mu_s, (int, float)) and math.isfinite(mu_s) and mu_s > 0):
        raise ValueError(f"mu_s={mu_s!r}: must be a finite friction level > 0, or None (each sample's own)")


def _occ(samples, parameter: str, factor: float, outcome: str = "instability", mu_s: float | None = None) -> Occurrence:
    v = dict(samples.values)
    v[parameter] = samples.values[parameter] * factor
    return _evaluate(v, samples.n, outcome, mu_s)


def change_under_scatter(samples, changes_pct, outcome: str = "instability", mu_s: float | None = None) -> Occurrence:
    """The occurrence of ``outcome`` (one of :data:`ROBUST_OUTCOMES`, at ``mu_s``; None:
    each sample's own) once the mean of each parameter in ``changes_pct`` (name -> %
    change) has moved by its change, every sample of it scaled so its CoV is kept: a
    deterministic design change, e.g. the combined change of
    :func:`brakelib.design.suppression.smallest_combined_change`, checked under scatter.
    ValueError for a parameter that is not a field of the samples or a change <= -100%."""
    _check_outcome(outcome, mu_s)
    v = dict(samples.values)
    for k, pct in changes_pct.items():
        if k not in v:
            raise ValueError(f"changes_pct: {k!r} is not a brake parameter of the samples")
        if not (math.isfinite(pct) and pct > -100.0):
            raise ValueError(f"changes_pct[{k!r}]={pct!r}: must be a finite change > -100 (%)")
        v[k] = samples.values[k] * (1.0 + pct / 100.0)
    return _evaluate(v, samples.n, outcome, mu_s)


def _evaluate(v, n: int, outcome: str, mu_s) -> Occurrence:
    if mu_s is not None:
        v["mu_s"] = np.full(n, float(mu_s))
    if outcome == "instability":
        return occurrence(outcome, eigenvalues(v)[:, 0].real > 0)
    lin = linear_outputs(v, eq21=outcome == "negative_sliding")
    defined = lin.negative_sliding_defined if outcome == "negative_sliding" else None
    return occurrence(outcome, getattr(lin, outcome), defined)


#: :func:`robust_change`'s search keywords and their defaults
_SEARCH = {"max_factor": 100.0, "min_factor": 0.01, "per_decade": 4}


def robust_change(samples, parameter: str, direction: str, target: float = 0.01, *, outcome: str = "instability",
                  mu_s: float | None = None, **options) -> tuple[float | None, Occurrence, float]:
    """(pct, occurrence there, largest pct searched) for one parameter and direction
    (see the module docstring).

    Parameters
    ----------
    samples : Samples
        The scatter's samples (:class:`~brakelib.studies.scatter.Samples`).
    parameter : str
        The changed parameter.
    direction : {"decrease", "increase"}
        The change's sign.
    target : float
        The occurrence to reach, a fraction in (0, 1).
    outcome : str
        One of :data:`ROBUST_OUTCOMES`.
    mu_s : float, optional
        The friction it is evaluated at (None: each sample's own).
    **options
        The search: ``max_factor`` (the largest increase, a factor; default 100),
        ``min_factor`` (the largest decrease, to this factor; default 0.01),
        ``per_decade`` (grid points per decade of change; default 4).

    Returns
    -------
    tuple
        (pct: the change in percent, None if not found; the occurrence there; the
        largest change searched, percent).

    Raises
    ------
    ValueError
        An unknown outcome or direction, or a target outside (0, 1).
    TypeError
        An unknown keyword.
    """
    _, kw = take_options("robust_change", options, plain=_SEARCH, solver_fields=())
    max_factor, min_factor, per_decade = kw["max_factor"], kw["min_factor"], kw["per_decade"]
    _check_outcome(outcome, mu_s)
    if direction not in ("decrease", "increase"):
        raise ValueError(f"direction={direction!r}: must be 'decrease' or 'increase'")
    if not 0 < target < 1:
        raise ValueError(f"target={target!r}: must be > 0 and < 1 (a fraction of the samples)")
    sign = 1.0 if direction == "increase" else -1.0
    s_max = (max_factor - 1.0) if sign > 0 else (1.0 - min_factor)
    if parameter in ("theta", "theta_A") and sign > 0:
        s_max = min(s_max, (math.pi / 2) / float(np.max(samples.values[parameter])) * (1 - 1e-9) - 1.0)
    ok = lambda o: o.ci_high < target  # noqa: E731
    occ_at = lambda f: _occ(samples, parameter, f, outcome, mu_s)  # noqa: E731
    o0 = occ_at(1.0)
    if ok(o0):
        return 0.0, o0, 100 * sign * s_max
    s_min = min(1e-3, s_max / 10)
    grid = np.geomspace(s_min, s_max, max(2, int(math.ceil(per_decade * math.log10(s_max / s_min)))) + 1)
    prev, hit, o_hit = 0.0, None, o0
    for s in grid:
        o = occ_at(1.0 + sign * s)
        if ok(o):
            hit, o_hit = s, o
            break
        prev, o_hit = s, o
    if hit is None:
        return None, o_hit, 100 * sign * s_max
    lo, hi = prev, hit
    while hi - lo > _RESOLUTION * max(hi, 1e-3):
        mid = 0.5 * (lo + hi)
        o = occ_at(1.0 + sign * mid)
        if ok(o):
            hi, o_hit = mid, o
        else:
            lo = mid
    return 100 * sign * hi, o_hit, 100 * sign * s_max


def robust_suppression(samples, parameters=ROBUST_PARAMETERS, target: float = 0.01,
                       max_samples: int = 2048, outcome: str = "instability",
                       mu_s: float | None = None) -> list[RobustChange]:
    """:class:`RobustChange` for each parameter and direction, on the first
    ``max_samples`` samples, beside the deterministic change of the brake
    (``samples.brake``: eq. (19)'s mu_crit, or eq. (21)'s for ``negative_sliding``,
    raised above ``mu_s``, default the brake's own).

    Examples
    --------
    The paper's Table 2 question (eq. 21's mu_crit above 1) for a scattered real brake
    at 10% damping, for its modal mass m_b:

    >>> import brakelib
    >>> from brakelib.studies.scatter import sample, scatter_from_mapping
    >>> brake = brakelib.real().with_damping(0.1)
    >>> sc = scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.25}}, brake)
    >>> rows = robust_suppression(sample(sc, brake, 1024), ["m_b"], outcome="negative_sliding", mu_s=1.0)
    >>> [(r.direction, round(r.pct), round(r.deterministic_pct)) for r in rows]  # % robust, % eq. (21) alone
    [('decrease', -23, -22), ('increase', 755, 166)]
    """
    from brakelib.design.suppression import required_change

    _check_outcome(outcome, mu_s)
    criterion = ROBUST_OUTCOMES[outcome]

    sub = samples
    if samples.n > max_samples:
        sub = type(samples)({k: v[:max_samples] for k, v in samples.values.items()}, samples.u[:max_samples],
                            samples.names, samples.cell[:max_samples], samples.cells, samples.sampler, samples.seed,
                            samples.brake)
    brake = samples.brake
    out = []
    for p in parameters:
        det = required_change(brake, p, target=brake.mu_s if mu_s is None else float(mu_s), criterion=criterion,
                              direction="both")
        for d in ("decrease", "increase"):
            pct, occ, searched = robust_change(sub, p, d, target, outcome=outcome, mu_s=mu_s)
            out.append(RobustChange(p, d, pct, occ, searched, det[d].pct, det[d].kind, target, outcome, mu_s))
    return out
