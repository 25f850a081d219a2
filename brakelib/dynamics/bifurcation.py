"""Bifurcation diagrams of Poincare points (Figures 6a and 10a): sweep one parameter,
discard a transient, collect section points, estimate the period, label the motion.

Period estimate (:func:`estimate_period`): the last K section points are grouped
greedily into clusters whose members agree with the cluster's first point to within
``tol`` times the spread (max - min) of those points, per coordinate (plane
coordinate excluded; the spread is floored at 1e-6 of the coordinate's magnitude). Before
clustering, a record that is still approaching or leaving a cycle geometrically is a
transient (period -2, :func:`section_drift`): its points never repeat to ``tol``, so
clustering would read a slow approach (a return-map multiplier near +-1, as near a
period doubling) or the slow departure from the unstable cycle a subcritical doubling
leaves behind as aperiodic (the paper's mark of chaos), or as a spurious long period. Otherwise the period is the number of clusters if it is at most K / 2
(every cluster then recurs at least twice), else the motion is aperiodic on this
record (period 0), or, when that aperiodic record is still contracting, a transient
(period -2). Labels: "periodic" (period >= 1), "no crossing" (fewer than 2
points), "transient" (period -2), and for aperiodic records "chaotic" when lambda_1 is computed and
:attr:`brakelib.lyapunov.LyapunovSpectrum.chaotic` holds, "quasi-periodic" when it
is computed and does not hold, "aperiodic" when lambda_1 was not computed.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from functools import partial
from typing import Callable

import numpy as np

from brakelib.dynamics.poincare import default_plane_value, poincare_section
from brakelib.dynamics.solver import SolverOptions, take_options
from brakelib.dynamics.system import Periods, as_system

__all__ = ["estimate_period", "section_drift", "Drift", "BifurcationPoint", "BifurcationDiagram", "bifurcation_point", "bifurcation_diagram",
           "param_setter", "SWEEP_PARAMS"]

#: Named sweep parameters of the brake (:mod:`brakelib.model.families`); any system's
#: own names (:meth:`~brakelib.dynamics.system.System.vary`) or indices work the same way.
SWEEP_PARAMS = ("mu_s", "damping", "theta", "theta_deg", "p", "any Params field")


def _member(name, base, value):
    return as_system(base).vary(name).system_at(float(value))


def param_setter(name_or_callable) -> Callable:
    """(base, value) -> the system at ``value``.

    Parameters
    ----------
    name_or_callable : str, int or callable
        A parameter the base's system names (:meth:`~brakelib.dynamics.system.System.vary`;
        for the brake "damping", "p", "theta_deg" or any Params field), an index into its
        parameter vector, or a callable (base, value) -> system, returned as is.

    Returns
    -------
    callable
        (base, value) -> :class:`~brakelib.dynamics.system.System` (or what the callable returns).
    """
    if callable(name_or_callable):
        return name_or_callable
    return partial(_member, name_or_callable)


def _scale(q: np.ndarray) -> np.ndarray:
    """Per-coordinate spread of the points q, floored at 1e-6 of the coordinate's
    magnitude so that a period-1 record (spread = round-off) is not split by its own noise."""
    scale = np.maximum(np.ptp(q, axis=0), 1e-6 * np.abs(q).max(axis=0))
    return np.where(scale > 0, scale, 1.0)


@dataclass(frozen=True)
class Drift:
    """How a record of section points moves against a cycle (:func:`section_drift`).

    Attributes
    ----------
    period : int
        The cycle's period p in crossings; 0 when the record drifts geometrically
        against no cycle of period <= max_period.
    ratio : float
        The mean factor by which |x_(k+p) - x_k| changes per p crossings (along the
        residue class of the largest drift): below 1
        the record approaches the cycle (it is attracting), above 1 it leaves it
        (an unstable cycle, e.g. the one a subcritical period doubling left behind).
    """

    period: int
    ratio: float

    @property
    def approaching(self) -> bool:
        """Whether the record is converging onto the cycle (a Newton start for it)."""
        return self.period > 0 and self.ratio < 1.0


def section_drift(points: np.ndarray, index: int | None = None, K: int = 64, tol: float = 1e-3,
                  max_period: int = 8, max_ratio: float = 1.25) -> Drift:
    """Whether a record of section points is still approaching, or still leaving, a
    cycle geometrically: a transient, whose points never repeat to ``tol``.

    With d_k = max over coordinates of |x_(k+p) - x_k| / spread (k = 0 .. K - p - 1),
    read along each residue class k = j mod p (each point of the cycle drifts at its
    own size), the record approaches a period-p cycle when no class of d grows except
    below ``tol`` (where round-off may jitter it) and one class starts above ``tol``
    (the approach is resolvable: a settled record is left to clustering) and falls by
    more than 0.1% over the record; it leaves one when, symmetrically, no class falls
    except below ``tol`` and one ends above ``tol`` and grows by more than 0.1%. Near a
    cycle whose return map over p crossings has a real multiplier r (either sign),
    d_k ~ |r|^(k / p); a chaotic or quasi-periodic record has no p for which every
    class moves monotonically over K points. Only slow drifts count, a ratio per p
    crossings within ``max_ratio`` of 1, and classes of at least 6 terms (p <= K / 7):
    a record that spends all of its K crossings near the cycle. A chaotic record shadows
    an unstable cycle for a few crossings and leaves it fast (ratios of 1.6-2.5 per
    cycle on the fundamental model at mu_s = 0.83-0.87), and such short monotone runs
    are chaos, not a transient. A
    spiral approach (complex multipliers) is not recognised here; the spread test of
    :func:`estimate_period` catches the fast ones. The smallest such p <= ``max_period``
    is returned.

    Parameters
    ----------
    points : array_like, shape (N, n)
        Section points in time order.
    index : int, optional
        The plane coordinate, excluded from the comparison.
    K : int
        How many of the last points are read.
    tol : float
        The clustering tolerance of :func:`estimate_period`, relative to each coordinate's spread.
    max_period : int
        The longest period tried (at most K / 7, so that each residue class has 6 terms).
    max_ratio : float
        The fastest drift counted: a ratio per p crossings in [1 / max_ratio, max_ratio].

    Returns
    -------
    Drift
        The cycle's period (0: no geometric drift) and the ratio per p crossings.

    Raises
    ------
    ValueError
        ``max_period`` below 1 or ``max_ratio`` not above 1 (a finite number).

    See Also
    --------
    estimate_period : which reads a drifting record as a transient (-2).

    Examples
    --------
    >>> import numpy as np
    >>> k = np.arange(64)
    >>> d = section_drift(np.c_[np.zeros(64), 1 + 0.3 * (-0.995) ** k], index=0)
    >>> d.period, round(d.ratio, 3), d.approaching
    (1, 0.995, True)
    >>> section_drift(np.c_[np.zeros(64), np.tile([0.0, 1.0], 32) + 0.1 * 0.99 ** k], index=0).period
    2
    >>> section_drift(np.random.default_rng(0).uniform(size=(64, 2)), index=0).period
    0
    """
    if not (isinstance(max_period, (int, np.integer)) and max_period >= 1):
        raise ValueError(f"max_period={max_period!r}: must be an integer >= 1 (crossings)")
    if not (math.isfinite(max_ratio) and max_ratio > 1.0):
        raise ValueError(f"max_ratio={max_ratio!r}: must be a finite number > 1 (the fastest drift per cycle)")
    pts = np.asarray(points, dtype=float)
    if index is not None:
        pts = np.delete(pts, index, axis=1)
    q = pts[-K:]
    scale = _scale(q)
    for p in range(1, min(int(max_period), q.shape[0] // 7) + 1):
        d = np.max(np.abs(q[p:] - q[:-p]) / scale, axis=1)
        # each point of the cycle drifts at its own size: d is monotone along every residue class mod p
        subs = [d[j::p] for j in range(p)]
        big = max(subs, key=lambda x: x.max())
        rate = float((big[-1] / max(big[0], 1e-300)) ** (1.0 / (big.size - 1)))
        if not 1.0 / max_ratio <= rate <= max_ratio:
            continue
        if (all(not ((x[1:] > x[:-1] * (1.0 + 1e-9)) & (x[1:] > tol)).any() for x in subs)
                and any(x[0] > tol and x[-1] < 0.999 * x[0] for x in subs)):
            return Drift(p, rate)
        if (all(not ((x[1:] < x[:-1] * (1.0 - 1e-9)) & (x[:-1] > tol)).any() for x in subs)
                and any(x[-1] > tol and x[-1] > 1.001 * x[0] for x in subs)):
            return Drift(p, rate)
    return Drift(0, 1.0)


def estimate_period(points: np.ndarray, index: int | None = None, K: int = 64, tol: float = 1e-3) -> int:
    """The period of a record of section points: the number of distinct points among the last K.

    The points are clustered as the module docstring says. 0 when aperiodic on the
    record, -1 if fewer than 2 points, -2 when the record is a transient, which must
    not be read as chaos or as a long period: still approaching or leaving a cycle
    geometrically (:func:`section_drift`), or aperiodic and contracting (the
    spread of its second half below half that of its first half, e.g. a spiral decay
    onto the equilibrium).

    Parameters
    ----------
    points : array_like, shape (N, n)
        Section points in time order (e.g. :attr:`PoincareSection.points
        <brakelib.dynamics.poincare.PoincareSection>`).
    index : int, optional
        The plane coordinate, excluded from the comparison (it equals the plane
        value at every point).
    K : int
        How many of the last points are read.
    tol : float
        Two points are one when every coordinate agrees within ``tol`` times that
        coordinate's spread over the K points.

    Returns
    -------
    int
        The period (>= 1), 0 (aperiodic), -1 (fewer than 2 points) or -2 (transient).

    Raises
    ------
    ValueError
        K below 2 (one point has no period) or tol not positive.

    See Also
    --------
    section_drift, bifurcation_point, brakelib.dynamics.poincare.poincare_section

    Examples
    --------
    >>> import numpy as np
    >>> estimate_period(np.array([[0.0, 1.0], [0.0, 2.0]] * 20), index=0)
    2
    >>> estimate_period(np.random.default_rng(0).uniform(size=(64, 2)), index=0)
    0
    >>> estimate_period(np.ones((1, 2)))
    -1
    """
    if not (isinstance(K, (int, np.integer)) and K >= 2):
        raise ValueError(f"K={K!r}: must be an integer >= 2 (the last K section points are read)")
    if not tol > 0:
        raise ValueError(f"tol={tol!r}: must be > 0")
    pts = np.asarray(points, dtype=float)
    if pts.shape[0] < 2:
        return -1
    if index is not None:
        pts = np.delete(pts, index, axis=1)
    q = pts[-K:]
    if section_drift(q, K=K, tol=tol).period:
        return -2
    scale = _scale(q)
    reps: list[np.ndarray] = []
    for x in q:
        for r in reps:
            if np.all(np.abs(x - r) <= tol * scale):
                break
        else:
            reps.append(x)
    nc = len(reps)
    if nc <= q.shape[0] // 2:
        return nc
    h = q.shape[0] // 2
    first, second = (np.ptp(part, axis=0) / scale for part in (q[:h], q[h:]))
    return -2 if second.max() < 0.5 * first.max() else 0


@dataclass(frozen=True)
class BifurcationPoint:
    """One parameter value: ``value``, section ``points`` (N, n; n = 4 for the brake), ``period`` (see
    :func:`estimate_period`), ``label``, ``lambda1`` (1/s, NaN if not computed) and its
    ``lambda1_stderr``, ``final_state``."""

    value: float
    points: np.ndarray
    period: int
    label: str
    lambda1: float
    lambda1_stderr: float
    final_state: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class BifurcationDiagram:
    """``values`` (parameter), ``param`` (name), ``points`` list of (N_i, n) arrays
    (n = 4 for the brake), ``periods``, ``labels``, ``lambda1`` (1/s) and
    ``lambda1_stderr``, and the section settings ``plane``, ``plane_value``,
    ``direction``."""

    param: str
    values: np.ndarray
    points: list
    periods: np.ndarray
    labels: list
    lambda1: np.ndarray
    lambda1_stderr: np.ndarray
    plane: str
    plane_value: float
    direction: int

    def scatter(self, coord: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(parameter values, coordinate) pairs for plotting the diagram."""
        xs = np.concatenate([np.full(len(p), v) for v, p in zip(self.values, self.points)]) if self.points else np.empty(0)
        ys = np.concatenate([p[:, coord] for p in self.points]) if self.points else np.empty(0)
        return xs, ys


#: :func:`bifurcation_point`'s keyword shortcuts and their defaults (the period
#: estimate, the optional lambda_1; :func:`bifurcation_diagram` takes those but
#: ``y0`` and ``lyap_kwargs``)
_POINT_PLAIN = {"n_points": 128, "K": 64, "tol": 1e-3, "lyapunov": False, "lyap_t_total": Periods(700), "y0": None,
                "lyap_kwargs": None}


def bifurcation_point(params, value=None, *, plane="y_b", plane_value=None, direction=1, t_transient=Periods(200),
                      solver: SolverOptions | None = None, **options) -> BifurcationPoint:
    """Section, period, label and optionally lambda_1 of one parameter set.

    Parameters
    ----------
    params : System or Params
        The system at this parameter value.
    value : float, optional
        The parameter value, recorded in the result (NaN if None).
    plane, plane_value, direction
        The section (see :func:`~brakelib.dynamics.poincare.poincare_section`).
    t_transient : float or Periods
        Discarded time, s or :class:`~brakelib.dynamics.system.Periods`.
    solver : SolverOptions, optional
        Integrator settings as :func:`~brakelib.dynamics.poincare.poincare_section`
        (also used for lambda_1; its ``rtol`` default is
        :data:`brakelib.dynamics.lyapunov.INDICATOR_RTOL`).
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); and ``n_points`` (section points to
        collect, default 128), ``y0`` (start state; default the system's), ``K``
        and ``tol`` (the period estimate, :func:`estimate_period`; default 64 and
        1e-3), ``lyapunov`` (also measure lambda_1, one tangent vector, from the
        section's final state; default False), ``lyap_t_total`` (its measured
        time, s or Periods; default 700 periods), ``lyap_kwargs`` (a dict of
        further keywords of :func:`~brakelib.dynamics.lyapunov.lyapunov_spectrum`).

    Returns
    -------
    BifurcationPoint
        ``value``, ``points``, ``period``, ``label`` (module docstring), ``lambda1``
        and ``lambda1_stderr`` (1/s, NaN unless ``lyapunov``), ``final_state``.

    Raises
    ------
    ValueError, RuntimeError
        As :func:`~brakelib.dynamics.poincare.poincare_section` (and
        :func:`~brakelib.dynamics.lyapunov.lyapunov_spectrum`).
    TypeError
        An unknown keyword.
    """
    solver, kw = take_options("bifurcation_point", options, solver, plain=_POINT_PLAIN)
    sec = poincare_section(params, plane, plane_value, direction, t_transient=t_transient, n_points=kw["n_points"],
                           y0=kw["y0"], solver=solver)
    per = estimate_period(sec.points, sec.index, K=kw["K"], tol=kw["tol"])
    lam, err = math.nan, math.nan
    chaotic = None
    if kw["lyapunov"]:
        from brakelib.dynamics.lyapunov import INDICATOR_RTOL, lyapunov_spectrum

        lyap = asdict(replace(solver, rtol=INDICATOR_RTOL if solver.rtol is None else solver.rtol))
        r = lyapunov_spectrum(params, t_transient=0.0, t_total=kw["lyap_t_total"], y0=sec.final_state,
                              **{"n_vectors": 1, **lyap, **(kw["lyap_kwargs"] or {})})
        lam, err, chaotic = r.lambda1, float(r.stderr[0]), r.chaotic
    if per == -2:
        label = "transient"
    elif per < 0:
        label = "no crossing"
    elif per > 0:
        label = "periodic"
    elif chaotic is None:
        label = "aperiodic"
    else:
        label = "chaotic" if chaotic else "quasi-periodic"
    return BifurcationPoint(value=float("nan") if value is None else float(value), points=sec.points, period=per,
                            label=label, lambda1=lam, lambda1_stderr=err, final_state=sec.final_state)


#: :func:`bifurcation_diagram`'s keyword shortcuts and their defaults
_DIAGRAM_PLAIN = {"t_transient": Periods(200),
                  **{k: v for k, v in _POINT_PLAIN.items() if k not in ("y0", "lyap_kwargs")},
                  "continuation": False, "t_transient_continued": None, "progress": False}


def _quarter(t):
    return Periods(t.n / 4) if isinstance(t, Periods) else t / 4


def bifurcation_diagram(base, param, values, *, plane="y_b", plane_value=None, direction=1,
                        solver: SolverOptions | None = None, **options) -> BifurcationDiagram:
    """Bifurcation diagram of Poincare points: sweep ``param`` over ``values`` (Figures 6a and 10a).

    At each value: a section, its period and label (:func:`bifurcation_point`).
    For parallel sweeps without continuation use
    :func:`brakelib.dynamics.sweep.sweep` with :func:`bifurcation_point`.

    Parameters
    ----------
    base : System or Params
        The system the sweep starts from.
    param : str, int or callable
        The swept parameter: a name or index (see :func:`param_setter`; the brake's
        are listed in :data:`SWEEP_PARAMS`), or a callable (base, v) -> system.
    values : array_like
        The parameter values, in the parameter's unit (e.g. psi for ``p``, deg for
        ``theta_deg``, a fraction for ``damping``).
    plane, plane_value, direction
        The section (see :func:`~brakelib.dynamics.poincare.poincare_section`).
    solver : SolverOptions, optional
        Integrator settings as :func:`~brakelib.dynamics.poincare.poincare_section`
        (default adaptive "dopri5" unless ``dt`` is given).
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); ``t_transient`` (discarded time at
        each value, s or :class:`~brakelib.dynamics.system.Periods` of each point's
        time scale, the brake's squeal period; default 200 periods); ``n_points``,
        ``K``, ``tol``, ``lyapunov`` (labels "chaotic" / "quasi-periodic"),
        ``lyap_t_total`` as :func:`bifurcation_point`; ``continuation`` (start each
        value from the previous value's final state instead of the system's start
        state, the brake's :func:`brakelib.model.initial_state`; default False),
        ``t_transient_continued`` (with ``continuation``, the transient after the
        first value; default ``t_transient`` / 4), ``progress`` (a tqdm progress
        bar).

    Returns
    -------
    BifurcationDiagram
        ``param`` (name), ``values``, per value ``points``, ``periods``, ``labels``,
        ``lambda1`` and ``lambda1_stderr`` (1/s, NaN unless ``lyapunov``), and
        ``plane``, ``plane_value``, ``direction``; :meth:`BifurcationDiagram.scatter`
        for plotting.

    Raises
    ------
    ValueError
        An unknown parameter or plane, or a setting out of range (named).
    TypeError
        An unknown keyword.
    RuntimeError
        A value whose trajectory diverged or exceeded the step bound.

    See Also
    --------
    bifurcation_point, estimate_period, brakelib.dynamics.poincare.poincare_section

    Examples
    --------
    The Stuart-Landau limit cycle at two values of mu (p[0]): period 1 at both.

    >>> from brakelib.dynamics import systems
    >>> d = bifurcation_diagram(systems.stuart_landau_system(), 0, [0.5, 1.0], plane="y", plane_value=0.0,
    ...                         t_transient=60.0, n_points=16)
    >>> d.periods.tolist(), d.labels
    ([1, 1], ['periodic', 'periodic'])
    """
    solver, kw = take_options("bifurcation_diagram", options, solver, plain=_DIAGRAM_PLAIN)
    t_transient = kw.pop("t_transient")
    continuation, t_continued, progress = kw.pop("continuation"), kw.pop("t_transient_continued"), kw.pop("progress")
    setter = param_setter(param)
    name = param if isinstance(param, str) else getattr(param, "__name__", "param")
    k, pname = as_system(base).plane_index(plane)
    values = np.asarray(values, dtype=float)
    pts, pers, labs, lams, errs = [], [], [], [], []
    y0 = None
    it = values
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(values, desc=f"bifurcation {name}")
    pv = plane_value
    for i, v in enumerate(it):
        prm = setter(base, float(v))
        ttr = t_transient if (not continuation or i == 0) else (
            _quarter(t_transient) if t_continued is None else t_continued)
        bp = bifurcation_point(prm, v, plane=plane, plane_value=plane_value, direction=direction, t_transient=ttr,
                               solver=solver, y0=y0 if continuation else None, **kw)
        if pv is None:
            pv = default_plane_value(prm, pname)
        if continuation:
            y0 = bp.final_state
        pts.append(bp.points)
        pers.append(bp.period)
        labs.append(bp.label)
        lams.append(bp.lambda1)
        errs.append(bp.lambda1_stderr)
    return BifurcationDiagram(param=name, values=values, points=pts, periods=np.array(pers, dtype=int), labels=labs,
                              lambda1=np.array(lams), lambda1_stderr=np.array(errs), plane=pname,
                              plane_value=float(pv) if pv is not None else float("nan"), direction=int(direction))
