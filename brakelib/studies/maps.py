"""Maps of the largest Lyapunov exponent and the Poincare period over two parameters,
and the simulated chaos onsets read off them (Figure 11's markers; the maps
themselves go beyond the paper).

Each grid point is one Poincare section followed by one Lyapunov spectrum on the same
trajectory (:func:`map_point`), evaluated through :func:`brakelib.sweep.sweep`, so a
map runs on a local process pool or a Dask cluster with identical results. The onset
along a column is the smallest value of the row parameter at which the motion is
chaotic, known to within the grid spacing, by either of two definitions: lambda_1 > 2
stderr (:mod:`brakelib.lyapunov`), or an aperiodic section (the paper's "non-closed
limit cycle" of section 3.3).
"""
from __future__ import annotations

import dataclasses
import time
import warnings
from dataclasses import dataclass
from functools import partial
from typing import NamedTuple, Sequence

import numpy as np

from brakelib.dynamics.bifurcation import estimate_period
from brakelib.dynamics.lyapunov import INDICATOR_RTOL, lyapunov_spectrum
from brakelib.model.equations import equilibrium
from brakelib.dynamics.poincare import poincare_section
from brakelib.model.presets import Params
from brakelib.dynamics.solver import take_options
from brakelib.dynamics.store import Variable, open_store, sweep_to_store
from brakelib.dynamics.sweep import FAILED, OK, UNBOUNDED, sweep
from brakelib.dynamics.system import Periods

__all__ = ["map_point", "MapPoint", "MAP_VARIABLES", "LyapunovMap", "lyapunov_map", "prediction_errors",
           "largest_error"]


class MapPoint(NamedTuple):
    """One point of a map (see :func:`map_point`)."""

    lambda1: float
    stderr: float
    chaotic: bool
    unbounded: bool
    period: int
    sum_rule_ok: bool


#: How a map's points are stored (:mod:`brakelib.dynamics.store`).
MAP_VARIABLES = (
    Variable("lambda1", "float64", "1/s", "largest Lyapunov exponent"),
    Variable("stderr", "float64", "1/s", "standard error of lambda1"),
    Variable("chaotic", "bool", "", "lambda1 > 2 stderr"),
    Variable("unbounded", "bool", "", "the trajectory escaped to infinity"),
    Variable("period", "int64", "", "Poincare period (0 aperiodic, -1 plane not reached, -2 transient)"),
    Variable("sum_rule_ok", "bool", "", "spectrum sum within 1% of the mean Jacobian trace"),
)


def map_point(base: Params, t_transient: float, t_total: float, dt: float | None = None, n_points: int = 64,
              rtol: float | None = None, **values) -> MapPoint:
    """:class:`MapPoint` (lambda_1 in 1/s, its standard error, chaotic, unbounded,
    period, sum_rule_ok) at ``base.replace(**values)``: ``n_points`` Poincare
    crossings (both directions) of the plane y_b = static equilibrium y_b after ``t_transient`` s, then the spectrum
    over ``t_total`` s continuing the same trajectory. The plane follows the
    equilibrium because the paper's fixed planes (y_b = 0.6 fundamental, 0 real) lie
    at the equilibrium of its nominal cases only: at 0.8% of the normal load the
    fundamental model's equilibrium is at y_b ~ 0.005 m and y_b = 0.6 is never
    reached. Period (:func:`brakelib.bifurcation.estimate_period`): -1 the plane is
    not reached, -2 a transient (still contracting, or crossings that never repeat
    while every Lyapunov exponent is negative, i.e. a slow decay onto the equilibrium:
    a motion on a cycle, torus or strange attractor has a zero exponent), 0 aperiodic
    (the paper's "non-closed limit cycle", its criterion for the onset of chaos in
    section 3.3). The spectrum is lambda_1 alone (one tangent vector, adaptive) unless
    a fixed RK4 step ``dt`` is given (then the full spectrum, as before); ``rtol`` is the
    adaptive engine's relative tolerance (None: the section's default and, for
    lambda_1, :data:`brakelib.dynamics.lyapunov.INDICATOR_RTOL`). ``sum_rule_ok``
    is False where a full spectrum's sum missed the mean Jacobian trace by more than 1%
    (the step under-resolves the fastest contraction; lambda_1 is much less affected),
    so a map reports such points instead of printing a warning for each; the
    lambda_1-only path has no sum rule and reports True.

    A trajectory that escapes to infinity (possible in the bilateral-contact model when
    the static load N is small: the tensile contact force reverses the friction and
    pumps energy) is reported as unbounded, with lambda_1 = stderr = 0, chaotic False
    and period -1, instead of aborting the whole map. Module-level so that sweeps can
    pickle it.
    """
    prm = base.replace(**values)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RuntimeWarning)
            sec = poincare_section(prm, "y_b", float(equilibrium(prm).y[1]), 0, t_transient=t_transient,
                                   n_points=n_points, dt=dt, rtol=rtol)
            spec = lyapunov_spectrum(prm, t_transient=0.0, t_total=t_total, dt=dt, y0=sec.final_state,
                                     n_vectors=1 if dt is None else None,
                                     rtol=INDICATOR_RTOL if rtol is None else rtol)
    except RuntimeError as e:
        if "diverged" not in str(e):
            raise
        return MapPoint(0.0, 0.0, False, True, -1, True)
    sum_ok = not any("sum of exponents" in str(w.message) for w in caught)
    period = estimate_period(sec.points, sec.index, K=n_points // 2)
    if period == 0 and spec.exponents[0] < 0:
        period = -2  # no zero exponent: a decay onto the equilibrium, not a non-closed orbit
    return MapPoint(float(spec.exponents[0]), float(spec.stderr[0]), bool(spec.chaotic), False, int(period), sum_ok)


@dataclass(frozen=True)
class LyapunovMap:
    """lambda_1 (1/s) on the grid ``x`` (columns, parameter ``x_name``) by ``y`` (rows,
    ``y_name``): arrays of shape (len(y), len(x)); ``period`` the Poincare period
    (see :func:`map_point`), ``sum_rule_ok`` whether each spectrum passed the sum-rule
    check; ``unbounded`` marks points whose
    trajectory escaped to infinity (lambda_1 = 0 there, see :func:`map_point`);
    ``seconds`` wall time (0 when read from a store); ``status`` per point ("ok",
    "failed", "unbounded", "missing"; None: all ok), failed points hold NaN,
    False and -1. :meth:`to_store` and :meth:`from_store` write and read the
    labelled Zarr store of :mod:`brakelib.dynamics.store`."""

    x_name: str
    x: np.ndarray
    y_name: str
    y: np.ndarray
    lambda1: np.ndarray
    stderr: np.ndarray
    chaotic: np.ndarray
    unbounded: np.ndarray
    period: np.ndarray
    sum_rule_ok: np.ndarray
    seconds: float
    t_transient: float
    t_total: float
    status: np.ndarray | None = None

    @property
    def counts(self) -> dict[str, int]:
        """Points per status: ok, failed, unbounded, missing."""
        st = self.status if self.status is not None else np.where(self.unbounded, UNBOUNDED, OK)
        return {s: int(np.count_nonzero(st == s)) for s in (OK, FAILED, UNBOUNDED, "missing")}

    @classmethod
    def from_store(cls, path) -> "LyapunovMap":
        """Read a map from its store (written by :func:`lyapunov_map` with ``store=``,
        by :meth:`to_store` or by ``brakelib map``)."""
        from brakelib.dynamics.store import STATUS_CODES

        ds = open_store(path)
        y_name, x_name = ds["lambda1"].dims
        names = {code: name for name, code in STATUS_CODES.items()}
        status = np.vectorize(names.get, otypes=[object])(ds["status"].values).astype(str)
        settings = ds.attrs.get("brakelib_sweep", {}).get("settings", {})
        return cls(x_name=x_name, x=ds[x_name].values, y_name=y_name, y=ds[y_name].values,
                   lambda1=ds["lambda1"].values, stderr=ds["stderr"].values, chaotic=ds["chaotic"].values,
                   unbounded=ds["unbounded"].values, period=ds["period"].values,
                   sum_rule_ok=ds["sum_rule_ok"].values, seconds=0.0,
                   t_transient=float(settings.get("t_transient", np.nan)),
                   t_total=float(settings.get("t_total", np.nan)), status=status)

    def to_store(self, path, base: Params | None = None, dt: float | None = None, n_points: int | None = None):
        """Write this map to a new store at ``path`` (an existing one is refused);
        ``base``, ``dt`` and ``n_points`` complete its recorded identity."""
        from brakelib.dynamics.store import SweepStore
        from brakelib.dynamics.sweep import Outcome

        ident = _identity(base, self.t_transient, self.t_total, dt, n_points)
        with SweepStore(path, {self.y_name: self.y, self.x_name: self.x}, MAP_VARIABLES, ident,
                        axis_units=_units(self.y_name, self.x_name)) as st:
            status = self.status if self.status is not None else np.where(self.unbounded, UNBOUNDED, OK)
            for i, s in enumerate(status.reshape(-1)):
                if s == "missing":
                    continue
                idx = np.unravel_index(i, self.lambda1.shape)
                point = MapPoint(*(getattr(self, v.name)[idx] for v in MAP_VARIABLES))
                st.record(Outcome(i, str(s), None if s == FAILED else point, "" if s != FAILED else "failed"))

    def onsets(self, by: str = "lyapunov") -> list:
        """Per column: the smallest y at which the motion is chaotic (``by`` =
        "lyapunov": lambda_1 > 2 stderr) or aperiodic on the section (``by`` =
        "section": the paper's non-closed orbit), or None."""
        if by not in ("lyapunov", "section"):
            raise ValueError(f"by={by!r}: must be 'lyapunov' or 'section'")
        mask = self.chaotic if by == "lyapunov" else (self.period == 0)
        out = []
        for j in range(self.x.size):
            rows = np.nonzero(mask[:, j])[0]
            out.append(float(self.y[rows[0]]) if rows.size else None)
        return out

    @property
    def resolution(self) -> float:
        """Grid spacing of y: the onsets' uncertainty."""
        return float(np.min(np.diff(np.sort(self.y)))) if self.y.size > 1 else float("inf")


def _warm_kernels(base: Params, dt: float | None, rtol: float | None) -> None:
    """One :func:`map_point` at ``base`` over a few squeal periods: compiles (or loads)
    the kernels of every point in the process that forks the sweep's workers."""
    sys_ = base.as_system()
    map_point(base, sys_.seconds(Periods(2)), sys_.seconds(Periods(4)), dt, 4, rtol)


def _identity(base, t_transient, t_total, dt, n_points, rtol=None) -> dict:
    params = None if base is None else {f.name: getattr(base, f.name) for f in dataclasses.fields(base)}
    return {"function": f"{__name__}.map_point", "params": params,
            "settings": {"t_transient": t_transient, "t_total": t_total, "dt": dt, "n_points": n_points,
                         **({} if rtol is None else {"rtol": rtol})}}


def _units(*names) -> dict:
    from brakelib.model.params import FIELDS

    return {n: ("deg" if n.endswith("_deg") else (FIELDS[n].unit if n in FIELDS else "")) for n in names}


#: :func:`lyapunov_map`'s keyword shortcuts and their defaults (besides ``dt`` and ``rtol``)
_MAP_PLAIN = {"n_points": 64, "backend": "local", "client": None, "n_workers": None, "progress": False,
              "store": None, "resume": False, "on_outcome": None}


def lyapunov_map(base: Params, x_name: str, x, y_name: str, y, *, t_transient: float, t_total: float,
                 **options) -> LyapunovMap:
    """lambda_1 over the grid x by y, with the Poincare period of each point
    (:func:`map_point`), through :func:`brakelib.dynamics.sweep.sweep`.

    A point that raises is recorded as failed (see ``status``), not fatal.

    Parameters
    ----------
    base : Params
        The brake at the map's other parameters.
    x_name, y_name : str
        The columns' and the rows' parameter: any :meth:`Params.replace` name, e.g.
        "theta_deg" and "mu_s".
    x, y : array_like
        Their values, in the parameters' units.
    t_transient, t_total : float
        Discarded time before the section and time averaged for lambda_1, s.
    **options
        ``solver`` (a :class:`~brakelib.dynamics.solver.SolverOptions` with ``dt``
        and ``rtol`` only) or its shortcuts ``dt`` (a fixed RK4 step for every
        point, s, which also makes the spectrum RK4's full one; default: the
        adaptive engine, lambda_1 alone) and ``rtol`` (the adaptive engine's
        relative tolerance for the section and the spectrum; default: each tool's
        own, lambda_1 at :data:`~brakelib.dynamics.lyapunov.INDICATOR_RTOL`);
        ``n_points`` (section crossings per point, >= 4; default 64);
        ``backend``, ``client``, ``n_workers``, ``progress`` (as
        :func:`brakelib.dynamics.sweep.sweep`); ``store`` (a ``.zarr`` path: each
        point is streamed there as it finishes, :mod:`brakelib.dynamics.store`, and
        the map is read back from it); ``resume`` (continue an existing store of
        the same map, computing only its missing or failed points; a store of
        another map is refused); ``on_outcome`` (a callable receiving each
        :class:`~brakelib.dynamics.sweep.Outcome` as it finishes).

    Returns
    -------
    LyapunovMap
        lambda_1 (1/s), its standard error, the chaos verdict, the period and the
        status of every point, shape (len(y), len(x)); :meth:`LyapunovMap.onsets` reads
        the onsets off it.

    Raises
    ------
    ValueError
        ``n_points`` below 4; a bad sweep setting (see :func:`~brakelib.dynamics.sweep.sweep`);
        a field given both in ``solver`` and as a shortcut.
    TypeError
        An unknown keyword (a solver field other than ``dt`` and ``rtol`` too).

    See Also
    --------
    prediction_errors : the criteria against the onsets of a map.
    """
    solver = options.pop("solver", None)
    solver, kw = take_options("lyapunov_map", options, solver, plain=_MAP_PLAIN, solver_fields=("dt", "rtol"))
    dt, rtol = solver.dt, solver.rtol
    n_points, store, resume = kw.pop("n_points"), kw.pop("store"), kw.pop("resume")
    if not (isinstance(n_points, (int, np.integer)) and n_points >= 4):
        raise ValueError(f"n_points={n_points!r}: must be an integer >= 4 (the period is read off the last "
                         "n_points // 2 section crossings)")
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    t0 = time.perf_counter()
    func = partial(map_point, base, t_transient, t_total, dt, n_points, rtol)
    kw["warmup"] = partial(_warm_kernels, base, dt, rtol)
    if store is not None:
        sweep_to_store(func, {y_name: y, x_name: x}, store, MAP_VARIABLES,
                       _identity(base, t_transient, t_total, dt, n_points, rtol), resume=resume,
                       axis_units=_units(y_name, x_name), **kw)
        return dataclasses.replace(LyapunovMap.from_store(store), seconds=time.perf_counter() - t0)
    res = sweep(func, {y_name: y, x_name: x}, **kw)
    fill = MapPoint(np.nan, np.nan, False, False, -1, False)
    arr = np.array([fill if r is None else r for r in res.results], dtype=object).reshape(y.size, x.size, 6)
    return LyapunovMap(x_name=x_name, x=x, y_name=y_name, y=y, lambda1=arr[..., 0].astype(float),
                       stderr=arr[..., 1].astype(float), chaotic=arr[..., 2].astype(bool),
                       unbounded=arr[..., 3].astype(bool), period=arr[..., 4].astype(int),
                       sum_rule_ok=arr[..., 5].astype(bool),
                       seconds=time.perf_counter() - t0, t_transient=t_transient, t_total=t_total,
                       status=np.array(res.status).reshape(y.size, x.size))


def prediction_errors(curve, onsets: Sequence, criterion: str) -> list:
    """(mu_crit - onset) / onset at each point of a :class:`~brakelib.criteria.CriticalCurve`
    for ``criterion`` "stiffness" (eq. 19) or "negative-sliding" (eq. 21); None where
    either is missing. Negative: the criterion is conservative (predicts chaos early)."""
    if criterion not in ("stiffness", "negative-sliding"):
        raise ValueError(f"criterion={criterion!r}: must be 'stiffness' or 'negative-sliding'")
    pred = curve.stiffness if criterion == "stiffness" else curve.negative_sliding
    return [None if (p is None or o is None) else (p - o) / o for p, o in zip(pred, onsets)]


def largest_error(errors: Sequence) -> tuple[float | None, int]:
    """(max |error| over the points that have one, how many have one)."""
    e = [abs(x) for x in errors if x is not None]
    return (max(e) if e else None), len(e)
