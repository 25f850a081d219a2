"""Boundaries in a parameter plane built from curves continued as curves: where a
period-doubling cascade accumulates, and where two curves cross.

Accumulation (Feigenbaum 1978; Kuznetsov, *Elements of Applied Bifurcation Theory*,
3rd ed., sec. 10.3). Along a cascade the doubling values mu_k approach the
accumulation point mu_inf geometrically, mu_inf - mu_k ~ C delta^-k with Feigenbaum's
delta = 4.6692..., so two successive doublings give

    mu_inf ~ mu_k + (mu_k - mu_(k-1)) / (delta - 1),

exact for an exactly geometric sequence and with an error that falls like
(delta_k - delta) / delta^k otherwise. :func:`cascade_accumulation` applies it at each
value of the second parameter to the last two period-doubling curves of a cascade
(:func:`brakelib.dynamics.cycle_curves.continue_cycle_curve`), interpolated linearly
along each curve onto a common grid.

Crossings. :func:`curve_crossings` finds where two curves of the same parameter plane
cross (the sign changes of their difference on a fine grid of the second parameter,
refined by linear interpolation): a Neimark-Sacker curve of a cycle and the Hopf curve
of the equilibrium may cross in the plane without meeting in the state space, which
the cycle's amplitude at the crossing shows.

Curves are any objects with arrays ``a`` (the first parameter) and ``b`` (the second)
in arclength order; a curve must be single-valued in b over the range used, and
:func:`pieces` cuts one that turns back in b (a fold-of-cycles curve through its cusp)
into stretches that are.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brakelib.dynamics.continuation import FEIGENBAUM_DELTA, analyse
from brakelib.dynamics.cycle_curves import continue_cycle_curve

__all__ = ["Accumulation", "Crossing", "ChaosBoundary", "Piece", "value_at", "pieces", "cascade_accumulation",
           "curve_crossings", "chaos_boundary"]


@dataclass(frozen=True)
class Accumulation:
    """The accumulation curve of a cascade: ``a`` (mu_inf) at each ``b``, from the
    doublings ``last`` and ``previous`` at the same ``b``, with the ``delta`` used."""

    b: np.ndarray
    a: np.ndarray
    previous: np.ndarray
    last: np.ndarray
    delta: float


@dataclass(frozen=True)
class Crossing:
    """Where one curve crosses another: the second and first parameter ``b`` and ``a``,
    the first curve's ``point`` nearest it (None where it has no ``points``), and
    whether the first curve lies below the other beyond it (``below_after``: at
    larger b)."""

    b: float
    a: float
    point: object
    below_after: bool


def value_at(curve, b) -> np.ndarray:
    """A curve's first parameter at values ``b`` of its second.

    Parameters
    ----------
    curve : curve
        Arrays ``a`` and ``b`` in arclength order, single-valued in b.
    b : array_like
        Values of the second parameter.

    Returns
    -------
    ndarray
        a at ``b``, linearly interpolated between the curve's points (NaN outside).

    Raises
    ------
    ValueError
        The curve turns back in b.
    """
    return _on(curve, np.asarray(b, dtype=float))


@dataclass(frozen=True)
class Piece:
    """A stretch of a curve that is single-valued in its second parameter: ``b`` and
    ``a`` in the curve's arclength order (:func:`pieces`)."""

    b: np.ndarray
    a: np.ndarray


def pieces(curve) -> list[Piece]:
    """Cut a curve where it turns back in its second parameter b.

    Parameters
    ----------
    curve : curve
        Arrays ``a`` and ``b`` in arclength order (at least two points).

    Returns
    -------
    list of Piece
        The stretches between the turns, in arclength order, each single-valued in b
        (so :func:`value_at` applies); the point at a turn belongs to both stretches
        it joins. A curve without a turn is one piece.

    Raises
    ------
    ValueError
        Fewer than two points.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> v = SimpleNamespace(b=np.array([3.0, 1.0, 0.0, 1.0, 3.0]), a=np.array([-2.0, -1.0, 0.0, 1.0, 2.0]))
    >>> [pc.b.tolist() for pc in pieces(v)]
    [[3.0, 1.0, 0.0], [0.0, 1.0, 3.0]]
    """
    cb, ca = np.asarray(curve.b, float), np.asarray(curve.a, float)
    if cb.size < 2:
        raise ValueError(f"curve: needs at least two points, has {cb.size}")
    turns, last = [], 0.0
    for i, di in enumerate(np.sign(np.diff(cb))):
        if di != 0 and last != 0 and di != last:
            turns.append(i)  # b turns back at point i
        last = di or last
    ends = [0, *turns, cb.size - 1]
    return [Piece(b=cb[i:j + 1], a=ca[i:j + 1]) for i, j in zip(ends[:-1], ends[1:])]


def _on(curve, b: np.ndarray) -> np.ndarray:
    """The curve's a at ``b``, linearly interpolated (NaN outside its b range)."""
    cb, ca = np.asarray(curve.b, float), np.asarray(curve.a, float)
    step = np.diff(cb)
    if not (np.all(step > 0) or np.all(step < 0)):
        raise ValueError("curve: not single-valued in its second parameter (it turns back in b along its arclength)")
    o = np.argsort(cb)
    return np.interp(b, cb[o], ca[o], left=np.nan, right=np.nan)


def cascade_accumulation(curves, b, delta: float = FEIGENBAUM_DELTA) -> Accumulation:
    """Where a period-doubling cascade accumulates, along its continued PD curves.

    Parameters
    ----------
    curves : sequence of curves
        Successive period-doubling curves of one cascade (at least two, e.g. the
        first and second doubling of a cycle), each with arrays ``a`` and ``b``.
    b : array_like
        Values of the second parameter at which to evaluate.
    delta : float, optional
        The ratio of successive doubling intervals (default Feigenbaum's 4.6692...).

    Returns
    -------
    Accumulation
        mu_inf = mu_k + (mu_k - mu_(k-1)) / (delta - 1) from the last two curves at
        each ``b`` (NaN where either curve does not reach).

    Raises
    ------
    ValueError
        Fewer than two curves, a curve that turns back in b, or delta <= 1.

    Examples
    --------
    An exactly geometric cascade mu_k = 1 - 0.5 delta^-k is extrapolated exactly:

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> b = np.linspace(0.0, 1.0, 5)
    >>> d = 4.669201609102990
    >>> pd = [SimpleNamespace(b=b, a=1 - 0.5 * d ** -k + 0 * b) for k in (1, 2)]
    >>> round(float(cascade_accumulation(pd, [0.5]).a[0]), 12)
    1.0
    """
    if len(curves) < 2:
        raise ValueError(f"curves: need at least two successive period-doubling curves, got {len(curves)}")
    if not (np.isfinite(delta) and delta > 1):
        raise ValueError(f"delta={delta!r}: must be a finite number > 1")
    b = np.asarray(b, dtype=float)
    prev, last = _on(curves[-2], b), _on(curves[-1], b)
    return Accumulation(b=b, a=last + (last - prev) / (delta - 1.0), previous=prev, last=last, delta=float(delta))


def curve_crossings(curve, other, n_grid: int = 2000) -> list:
    """Where ``curve`` crosses ``other`` in their common parameter plane.

    Parameters
    ----------
    curve : curve
        A curve with arrays ``a``, ``b`` and, optionally, ``points`` (its points, in
        the same order: the one nearest each crossing is returned with it).
    other : curve
        The other curve (arrays ``a`` and ``b``).
    n_grid : int, optional
        Grid of the second parameter (log-spaced where both ranges are positive).

    Returns
    -------
    list of Crossing
        Each crossing's second and first parameter, ``curve``'s point nearest it in b
        (None when ``curve`` has no ``points``) and which curve lies below beyond it,
        in increasing b.

    Raises
    ------
    ValueError
        A curve that turns back in b, or ``n_grid`` < 10.

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> b = np.linspace(0.0, 2.0, 21)
    >>> [(round(x.b, 6), x.below_after) for x in curve_crossings(SimpleNamespace(b=b, a=b), SimpleNamespace(b=b, a=1 + 0 * b))]
    [(1.0, False)]
    """
    if int(n_grid) < 10:
        raise ValueError(f"n_grid={n_grid!r}: must be >= 10")
    lo = max(np.min(curve.b), np.min(other.b))
    hi = min(np.max(curve.b), np.max(other.b))
    if not lo < hi:
        return []
    grid = np.geomspace(lo, hi, int(n_grid)) if lo > 0 else np.linspace(lo, hi, int(n_grid))
    d = _on(curve, grid) - _on(other, grid)
    out = []
    for i in np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0):
        b_x = grid[i] - d[i] * (grid[i + 1] - grid[i]) / (d[i + 1] - d[i])
        a_x = float(_on(curve, np.array([b_x]))[0])
        pts = getattr(curve, "points", None)
        near = pts[int(np.argmin(np.abs(np.asarray(curve.b) - b_x)))] if pts else None
        out.append(Crossing(float(b_x), a_x, near, bool(d[i + 1] < 0)))
    return out


@dataclass(frozen=True)
class ChaosBoundary:
    """The route into chaos of one cycle in a parameter plane (:func:`chaos_boundary`):
    its first and second period-doubling curves (``pd_curves``, continued as curves)
    and the curve where its cascade accumulates (``accumulation``)."""

    pd_curves: tuple
    accumulation: Accumulation

    @property
    def first(self):
        """The first period-doubling curve: where the route to chaos starts."""
        return self.pd_curves[0]


#: Points of the accumulation curve over the second parameter's range (:func:`chaos_boundary`).
ACCUMULATION_POINTS = 81


def chaos_boundary(base, param, lam_range, param2, range2, *, at: float, approach_from: float | None = None,
                   plane="v_a") -> ChaosBoundary:
    """The exact boundaries of a period-doubling route to chaos in two parameters.

    The cycle a simulation settles on at ``param`` = ``at`` (swept there from
    ``approach_from``) is followed in ``param`` through its first period doubling and
    its doubled orbit's (:func:`brakelib.dynamics.continuation.analyse`); both points
    are continued as curves in (``param``, ``param2``)
    (:func:`brakelib.dynamics.cycle_curves.continue_cycle_curve`), and the accumulation
    curve is Feigenbaum's extrapolation of the two (:func:`cascade_accumulation`).

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    param, param2 : str or int
        The continued parameter (e.g. "mu_s") and the second one (e.g. "theta_deg").
    lam_range, range2 : (float, float)
        Their ranges, in their units (``range2`` containing the base value).
    at : float
        Where the cycle is converged from a simulation.
    approach_from : float, optional
        Where the simulation starts its sweep to ``at`` (the attractor a brute-force
        sweep follows).
    plane : str or int, optional
        The section coordinate of the cycles.

    Returns
    -------
    ChaosBoundary
        The two period-doubling curves and the accumulation curve (at
        :data:`ACCUMULATION_POINTS` values of ``param2`` over ``range2``).

    Raises
    ------
    RuntimeError
        Fewer than two period doublings of the cycle in ``lam_range``.
    ValueError
        Bad ranges or parameters (as :func:`~brakelib.dynamics.cycle_curves.continue_cycle_curve`).

    See Also
    --------
    brakelib.dynamics.continuation.period_doubling_cascade : the cascade in one parameter.
    """
    res = analyse(base, param, lam_range, start="orbit", at=at, approach_from=approach_from, plane=plane,
                  max_doublings=1, downwards=False)
    if len(res.cascade) < 2:
        raise RuntimeError(f"chaos_boundary: {len(res.cascade)} period doubling(s) of the cycle at {param} = {at:g} "
                           f"in {tuple(lam_range)}; two are needed (a wider range, or another cycle)")
    curves = tuple(continue_cycle_curve(base, s, param, lam_range, param2, range2) for s in res.cascade[:2])
    grid = np.linspace(min(range2), max(range2), ACCUMULATION_POINTS)
    return ChaosBoundary(pd_curves=curves, accumulation=cascade_accumulation(curves, grid))
