"""Poincare sections on a coordinate plane z[k] = value (section 3: y_b = 0.6 for the
fundamental model, y_b = 0 for the real brake).

A crossing is detected when the plane coordinate changes sign relative to ``value``
over one integrator step (``direction`` +1: from below to above, -1: from above to
below, 0: both). It is then located inside the step by bisection to 1e-13 of the
step on the step's interpolant, with no extra right-hand-side calls: the adaptive
method's (default "dopri5", tolerances ``rtol``/``atol``) 4th-order dense output
(:func:`brakelib.dynamics.integrate.dopri_dense`), or for fixed-step RK4 the cubic
Hermite interpolant of the step's end points and derivatives
(:func:`brakelib.dynamics.integrate.hermite_between`), O(h^4) like RK4. The returned
points have the plane coordinate set to exactly ``value``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from brakelib.dynamics import integrate as _int
from brakelib.dynamics import kernels as _kernels
from brakelib.dynamics.solver import SolverDefaults, SolverOptions, resolve, take_options
from brakelib.dynamics.system import Periods, System, as_system

__all__ = ["PoincareSection", "poincare_section", "poincare_section_system", "poincare_kernel", "default_plane_value"]

S_TOL = 1e-13
#: Storage cap when only t_total is given (crossings beyond it are not recorded).
MAX_POINTS = 200_000


@njit(cache=True, inline="always")
def _interp(ws, z, i, h, s, method):
    """Component i at the fraction s of the last step: DOPRI5's 4th-order dense
    output, or for RK4 the cubic Hermite interpolant of the step's end points."""
    if method == _int.RK4:
        return _int.hermite_between(ws[8, i], ws[9, i], z[i], ws[0, i], h, s)
    return _int.dopri_dense(ws, i, h, s)


@njit(cache=True, inline="always")
def _g(ws, z, k, h, s, value, method):
    return _interp(ws, z, k, h, s, method) - value


@njit(cache=False)  # takes rhs/jac as arguments: see brakelib.integrate._CACHE_SYSTEM_ARGS
def poincare_kernel(rhs, jac, n, z, p, h, method, rtol, atol, hmin, limit, t_transient, t_max, k, value,
                    direction, max_steps, pts_out, t_out, ws, J):
    """Integrate z (length n, state only) from t = 0 to at most ``t_max`` and record
    crossings of z[k] = value after ``t_transient`` into ``pts_out`` (rows, n columns)
    and ``t_out``, until pts_out is full or ``max_steps`` steps. Returns (status,
    n_points, t_end, steps)."""
    _int.init_workspace(rhs, jac, n, 0, z, p, ws, J)
    npts = 0
    cap = pts_out.shape[0]
    t = 0.0
    steps = 0
    while t < t_max and npts < cap:
        if steps >= max_steps:
            return _int.STEP_LIMIT, npts, t, steps
        h_taken, h_next = _int.advance(rhs, jac, n, 0, z, p, h, method, rtol, atol, hmin, ws, J)
        if h_taken < 0:
            return _int.STEP_UNDERFLOW, npts, t, steps
        steps += 1
        if _int.diverged(z, n, limit):
            return _int.DIVERGED, npts, t, steps
        t_new = t + h_taken
        if t_new > t_transient:
            g0 = ws[8, k] - value
            g1 = z[k] - value
            up = g0 < 0.0 and g1 >= 0.0
            down = g0 > 0.0 and g1 <= 0.0
            if (up and direction >= 0) or (down and direction <= 0):
                # bisection on the cubic: g(lo) has the sign of g0, g(hi) of g1
                lo = 0.0
                hi = 1.0
                while hi - lo > S_TOL:
                    mid = 0.5 * (lo + hi)
                    gm = _g(ws, z, k, h_taken, mid, value, method)
                    if (gm < 0.0) == (g0 < 0.0) and gm != 0.0:
                        lo = mid
                    else:
                        hi = mid
                s = 0.5 * (lo + hi)
                tc = t + s * h_taken
                if tc >= t_transient:
                    for i in range(n):
                        pts_out[npts, i] = _interp(ws, z, i, h_taken, s, method)
                    pts_out[npts, k] = value
                    t_out[npts] = tc
                    npts += 1
        t = t_new
        if method != _int.RK4:
            h = h_next
    return _int.OK, npts, t, steps


@dataclass(frozen=True)
class PoincareSection:
    """Crossings of the plane z[``index``] = ``value`` in ``direction``.

    ``points`` (N, n) full state at each crossing (column ``index`` equals ``value``),
    ``times`` (s), ``plane`` name, ``final_state`` where the integration stopped,
    ``t_end``, ``steps``, settings ``t_transient``, ``dt``, ``method``.
    """

    points: np.ndarray
    times: np.ndarray
    index: int
    plane: str
    value: float
    direction: int
    t_transient: float
    t_end: float
    dt: float
    method: str
    steps: int
    final_state: np.ndarray = field(repr=False)

    def __len__(self) -> int:
        return self.points.shape[0]


#: the section engine's solver defaults: rtol 1e-9, atol 1e-12 as given, the first step
#: estimated over the horizon, the minimum step 1e-14 x max(horizon, 1)
_ENGINE_RULES = SolverDefaults(rtol=1e-9, scale_atol=False, first_step="estimate", hmin_floor=1.0)
_ENGINE_ATOL = 1e-12
_ENGINE_PLAIN = {"direction": 1, "t_transient": 0.0, "n_points": None, "t_total": None, "limit": math.inf,
                 "plane_name": None, "label": "system"}
#: :func:`poincare_section`'s: the system's rtol and atol (not rescaled), first step its
#: dt, adaptive runs bounded by budget.adaptive_step_bound at the system's rtol
_SECTION_RULES = SolverDefaults(scale_atol=False, step_bound=True)


def _check_section(n: int, index: int, value: float, kw: dict) -> None:
    """The section engine's plane, count and horizons, each refused by name."""
    direction, n_points, t_total, t_transient = kw["direction"], kw["n_points"], kw["t_total"], kw["t_transient"]
    if direction not in (-1, 0, 1):
        raise ValueError(f"direction={direction!r}: must be +1, -1 or 0 (both)")
    if not 0 <= index < n:
        raise ValueError(f"index={index!r}: must be in 0..{n - 1}")
    if not math.isfinite(value):
        raise ValueError(f"value={value!r}: the plane must be a finite number")
    if n_points is None and t_total is None:
        raise ValueError("give n_points or t_total")
    if n_points is not None and int(n_points) < 1:
        raise ValueError(f"n_points={n_points!r}: must be >= 1")
    if t_total is not None and not (t_total > 0 and math.isfinite(t_total)):
        raise ValueError(f"t_total={t_total!r}: must be finite and > 0")
    if not (t_transient >= 0 and math.isfinite(t_transient)):
        raise ValueError(f"t_transient={t_transient!r}: must be finite and >= 0")


def poincare_section_system(rhs, jac, y0, p, *, index: int, value: float, solver: SolverOptions | None = None,
                            **options) -> PoincareSection:
    """Poincare section of any compiled system (see :func:`poincare_section`).

    Parameters
    ----------
    rhs, jac : callable
        Compiled ``rhs(y, p, out)`` and ``jac(y, p, J)`` (:mod:`brakelib.dynamics.system`).
    y0 : array_like, shape (n,)
        Start state.
    p : array_like
        The float64 parameter vector.
    index : int
        The plane coordinate, 0..n-1.
    value : float
        The plane's value (finite), in that coordinate's unit.
    solver : SolverOptions, optional
        Default "rk4" when ``dt`` is given, else "dopri5" (``dt`` then is the first
        trial step, default :func:`brakelib.dynamics.integrate.initial_step`); rtol
        default 1e-9, atol 1e-12; minimum step 1e-14 x max(horizon, 1); ``max_steps``
        default :data:`brakelib.dynamics.budget.MAX_STEPS`.
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); and ``direction`` ({1, -1, 0}: +1
        increasing, -1 decreasing, 0 both; default 1), ``t_transient`` (discarded
        time, >= 0, s; default 0), ``n_points`` (crossings to collect, >= 1),
        ``t_total`` (time after the transient at which to stop, > 0, s; at least one
        of ``n_points`` and ``t_total`` is required; with ``t_total`` alone at most
        min(t_total / dt / 2 + 16, :data:`MAX_POINTS`) crossings are stored),
        ``limit`` (blow-up bound on |y|, default inf), ``plane_name`` (the plane's
        name in the result, default "z[index]"), ``label`` (how error messages name
        the system).

    Returns
    -------
    PoincareSection
        The crossings, their times and the settings (see :func:`poincare_section`).

    Raises
    ------
    ValueError
        A bad direction, index, value, count, horizon, step or tolerance (named), or
        a field given both in ``solver`` and as a shortcut.
    TypeError
        An unknown keyword.
    RuntimeError
        Divergence, step underflow or the step bound.
    """
    from brakelib.dynamics import budget

    solver, kw = take_options("poincare_section_system", options, solver, plain=_ENGINE_PLAIN)
    y = np.array(y0, dtype=float).ravel()
    n = y.size
    _check_section(n, index, value, kw)
    n_points, t_total, t_transient = kw["n_points"], kw["t_total"], kw["t_transient"]
    t_max = t_transient + (t_total if t_total is not None else math.inf)
    pa = np.ascontiguousarray(p, dtype=float)
    t_ref = t_max if math.isfinite(t_max) else max(t_transient, 1.0)
    rs = resolve(solver, System(rhs=rhs, jac=jac, p=pa, y0=y, dt=math.nan, atol=_ENGINE_ATOL), t_ref, _ENGINE_RULES)
    budget.check_step(rs.h, t_ref)
    if rs.code == _int.RK4 and math.isfinite(t_max):
        budget.check_steps(t_max, rs.h, name="t_transient + t_total")
    if n_points is None:
        cap = int(min(t_total / rs.h / 2 + 16, MAX_POINTS))
    else:
        cap = budget.check_samples(int(n_points), n, name="n_points")
    ws, J = _int.new_workspace(n, 0)
    pts = np.empty((cap, n))
    ts = np.empty(cap)
    kern = _kernels.kernel("poincare", poincare_kernel, rhs, jac, n)
    status, npts, t_end, steps = kern(y, pa, *rs.kernel_args(), float(kw["limit"]), float(t_transient),
                                      float(t_max), int(index), float(value), int(kw["direction"]), rs.max_steps,
                                      pts, ts, ws, J)
    if status != _int.OK:
        raise RuntimeError(f"poincare_section({kw['label']}): {_int.STATUS_MESSAGES[status]} (t = {t_end:.6g})")
    return PoincareSection(points=pts[:npts].copy(), times=ts[:npts].copy(), index=int(index),
                           plane=kw["plane_name"] or f"z[{index}]", value=float(value),
                           direction=int(kw["direction"]), t_transient=float(t_transient), t_end=float(t_end),
                           dt=rs.h, method=rs.method, steps=int(steps), final_state=y.copy())


def default_plane_value(system, plane="y_b") -> float:
    """The default section value of ``plane`` for ``system``.

    For the paper's presets the paper's plane y_b: 0.6 m fundamental, 0 real brake,
    from :data:`brakelib.model.presets.PRESET_DEFAULTS`.

    Parameters
    ----------
    system : System or Params
        The system (its :attr:`~brakelib.dynamics.system.System.plane_defaults`).
    plane : str or int
        A coordinate name or index.

    Returns
    -------
    float
        The plane value, in the coordinate's unit (m or m/s for the brake).

    Raises
    ------
    ValueError
        An unknown plane, or a system with no default for it.
    """
    sys_ = as_system(system)
    _, name = sys_.plane_index(plane)
    value = sys_.plane_defaults.get(name)
    if value is None:
        raise ValueError(f"plane value for {name!r} is required for {sys_.label} (no default for this system)")
    return float(value)


def poincare_section(system, plane="y_b", value: float | None = None, direction: int = 1, *,
                     t_transient=Periods(200), n_points: int | None = 200, solver: SolverOptions | None = None,
                     **options) -> PoincareSection:
    """Poincare section of ``system`` on the plane ``plane`` = ``value`` (section 3).

    After the transient, collects the crossings of the plane in ``direction``, each
    located inside its step on the integrator's interpolant (module docstring). If
    ``n_points`` is given without ``t_total``, the time is capped at 20 periods of
    the system's time scale per point; fewer points are returned when the motion
    crosses less often.

    Parameters
    ----------
    system : System or Params
        A :class:`~brakelib.dynamics.system.System`, or the brake's
        :class:`brakelib.Params`.
    plane : str or int
        A coordinate name (for the brake "y_a", "y_b", "v_a", "v_b") or an index
        into the state.
    value : float, optional
        The plane's value, in the coordinate's unit (m or m/s for the brake);
        default the system's plane default (the paper's y_b: 0.6 m fundamental, 0
        real brake, :func:`default_plane_value`); required where there is none.
    direction : {1, -1, 0}
        +1 crossings with the coordinate increasing, -1 decreasing, 0 both.
    t_transient : float or Periods
        Discarded time before the first crossing is recorded, s or
        :class:`~brakelib.dynamics.system.Periods` of the system's time scale (the
        brake's squeal period); default 200 periods.
    n_points : int or None
        Crossings to collect (>= 1); None: all crossings in ``t_total``.
    solver : SolverOptions, optional
        Default "dopri5" (adaptive) unless ``dt`` (RK4: the fixed step, s) is given;
        DOPRI5's first trial step default the system's step; rtol and atol default
        the system's (atol not rescaled); ``max_steps`` default for an adaptive run
        :func:`brakelib.dynamics.budget.adaptive_step_bound` of t_transient +
        t_total, else :data:`brakelib.dynamics.budget.MAX_STEPS`.
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); and ``t_total`` (float or Periods:
        time after the transient at which to stop, s or Periods; required when
        ``n_points`` is None), ``y0`` (start state; default the system's).

    Returns
    -------
    PoincareSection
        ``points`` (N, n): the full state at each crossing, column ``index`` equal to
        ``value``; ``times`` (N,), s; ``index``, ``plane`` (name), ``value``,
        ``direction``; ``final_state`` and ``t_end`` where the integration stopped;
        ``steps``; the settings ``t_transient``, ``dt``, ``method``.

    Raises
    ------
    ValueError
        An unknown plane, no plane value, a bad direction, neither ``n_points`` nor
        ``t_total``, a horizon, step or tolerance out of range (the message names it),
        or a field given both in ``solver`` and as a shortcut.
    TypeError
        An unknown keyword.
    RuntimeError
        The trajectory diverged, the adaptive step underflowed, or ``max_steps`` was
        reached.

    See Also
    --------
    poincare_section_system : the same for bare compiled functions.
    brakelib.dynamics.bifurcation.bifurcation_diagram : sections along a parameter.
    brakelib.dynamics.bifurcation.estimate_period : the period of a section's points.

    Examples
    --------
    The Stuart-Landau limit cycle r = 1 crosses y = 0 upwards at x = 1 once per
    period 2 pi / (omega + b r^2) = 2 pi / 2.5:

    >>> import numpy as np
    >>> from brakelib.dynamics import systems
    >>> sec = poincare_section(systems.stuart_landau_system(), "y", 0.0, t_transient=20.0, n_points=5)
    >>> len(sec), np.round(sec.points[:, 0], 4), np.round(np.diff(sec.times), 4)
    (5, array([1., 1., 1., 1., 1.]), array([2.5133, 2.5133, 2.5133, 2.5133]))
    """
    solver, kw = take_options("poincare_section", options, solver, plain={"t_total": None, "y0": None})
    sys_ = as_system(system)
    k, name = sys_.plane_index(plane)
    value = default_plane_value(sys_, name) if value is None else value
    y = np.array(sys_.y0 if kw["y0"] is None else kw["y0"], dtype=float)
    t_transient, t_total = sys_.seconds(t_transient, "t_transient"), kw["t_total"]
    if t_total is None and n_points is not None:
        t_total = 20.0 * sys_.time_scale * int(n_points)
    elif t_total is not None:
        t_total = sys_.seconds(t_total, "t_total")
    rs = resolve(solver, sys_, t_transient + (math.inf if t_total is None else t_total), _SECTION_RULES)
    if rs.method == "rk4":
        sys_.check_fixed_step(rs.h)
    return poincare_section_system(sys_.rhs, sys_.jac, y, sys_.p, index=k, value=float(value),
                                   solver=replace(rs.options(), min_step=solver.min_step), direction=direction,
                                   t_transient=t_transient, n_points=n_points, t_total=t_total, limit=sys_.limit,
                                   plane_name=name, label=sys_.label)
