"""One record of the integrator's settings, and the one place they are decided.

The integrating functions take ``solver``, a :class:`SolverOptions` (method, fixed or
first step, tolerances, minimum step, step bound; each None for "the default"), and
accept its fields as keyword shortcuts (``rtol=1e-9`` is
``solver=SolverOptions(rtol=1e-9)``), merged by :func:`take_options`: the Lyapunov
functions (:mod:`brakelib.dynamics.lyapunov`), the Poincare sections
(:mod:`brakelib.dynamics.poincare`), the bifurcation diagrams
and points (:mod:`brakelib.dynamics.bifurcation`), the chaos onset
(:func:`brakelib.dynamics.onset.chaos_onset`), the brake's simulation
(:func:`brakelib.model.equations.simulate`) and its sound
(:func:`brakelib.model.sound.squeal_audio`). The periodic orbits
(:mod:`brakelib.dynamics.orbits`) keep their own record,
:class:`~brakelib.dynamics.orbits.OrbitSettings` (its tolerances are the Newton
solve's as well as the integrator's), and refuse these shortcuts by name;
:func:`brakelib.dynamics.integrate.flow_and_monodromy` takes its tolerances one by one
(this module is built on that one, which so cannot import it).
:func:`resolve` turns a record into the scalars the compiled
kernels get (:class:`ResolvedSolver`): it alone decides RK4 against DOPRI5, the default
tolerances, the rescaling of the system's absolute tolerance and the minimum step.

The call sites decided these in different ways before the record existed, and a
changed first step, tolerance or minimum step changes the last bits of a trajectory
(and a chaotic one's printed spectrum), so each site's rule is kept as it was, named
by a :class:`SolverDefaults`: the default method, the default rtol, whether the
system's atol is rescaled to the rtol used, how the first step is chosen, the floor of
the minimum step's horizon and whether adaptive runs get a step bound.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any, Iterable, Mapping

import numpy as np

from brakelib.dynamics import budget
from brakelib.dynamics import integrate as _int

__all__ = ["SolverOptions", "SolverDefaults", "ResolvedSolver", "resolve", "take_options", "HMIN_FACTOR"]

#: the minimum step is this fraction of the horizon (:attr:`SolverDefaults.hmin_floor`)
HMIN_FACTOR = 1e-14


def _number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _check_field(name: str, value, ok: bool, allowed: str) -> None:
    if value is not None and not (_number(value) and ok):
        raise ValueError(f"{name}={value!r}: must be {allowed}")


@dataclass(frozen=True)
class SolverOptions:
    """How to integrate: each field None means "the default of the function called".

    Parameters
    ----------
    method : {"rk4", "dopri5"}, optional
        Fixed-step RK4 or adaptive DOPRI5 (default of most functions: "rk4" when
        ``dt`` is given, else "dopri5").
    dt : float, optional
        RK4: the fixed step; DOPRI5: the first trial step; > 0 (the system's time unit).
    rtol : float, optional
        Relative tolerance of DOPRI5, in [1e-15, 1).
    atol : float, optional
        Absolute tolerance of DOPRI5, finite and >= 0 (state units; default most
        often the system's, scaled by rtol / :attr:`System.rtol`).
    min_step : float, optional
        The smallest step DOPRI5 may take before it reports an underflow, > 0
        (default 1e-14 x the horizon).
    max_steps : int, optional
        Bound on the steps of one run, >= 1.

    Raises
    ------
    ValueError
        A field out of its range; the message names the field and the range.

    See Also
    --------
    resolve : the kernel scalars of a record for one system and horizon.
    take_options : a record merged with keyword shortcuts.

    Examples
    --------
    >>> SolverOptions(rtol=1e-9).rtol
    1e-09
    >>> try:
    ...     SolverOptions(rtol=2.0)
    ... except ValueError as e:
    ...     print(e)
    rtol=2.0: must be in [1e-15, 1)
    """

    method: str | None = None
    dt: float | None = None
    rtol: float | None = None
    atol: float | None = None
    min_step: float | None = None
    max_steps: int | None = None

    def __post_init__(self):
        if self.method is not None and self.method not in _int.METHODS:
            raise ValueError(f"method={self.method!r}: must be one of {', '.join(_int.METHODS)}")
        _check_field("dt", self.dt, _number(self.dt) and math.isfinite(self.dt) and self.dt > 0, "finite and > 0")
        _check_field("rtol", self.rtol, _number(self.rtol) and math.isfinite(self.rtol) and 1e-15 <= self.rtol < 1,
                     "in [1e-15, 1)")
        _check_field("atol", self.atol, _number(self.atol) and math.isfinite(self.atol) and self.atol >= 0,
                     "finite and >= 0")
        _check_field("min_step", self.min_step,
                     _number(self.min_step) and math.isfinite(self.min_step) and self.min_step > 0, "finite and > 0")
        _check_field("max_steps", self.max_steps, isinstance(self.max_steps, (int, np.integer))
                     and self.max_steps >= 1, "an integer >= 1")


@dataclass(frozen=True)
class SolverDefaults:
    """A call site's rule for the fields a :class:`SolverOptions` leaves None (see the
    module docstring: each rule is the one that site used before the record).

    Parameters
    ----------
    method : {"rk4", "dopri5"}, optional
        The default method; None: "rk4" when ``dt`` is given, else "dopri5".
    rtol : float, optional
        The default rtol; None: the system's :attr:`System.rtol`.
    scale_atol : bool
        True: the default atol is the system's x rtol / :attr:`System.rtol` (as is
        when that is 0); False: the system's atol as is.
    first_step : {"system", "estimate", "time_scale"}
        The step when ``dt`` is None: "system": :attr:`System.dt`; "estimate":
        :func:`brakelib.dynamics.integrate.initial_step` over the horizon; "time_scale":
        RK4 :attr:`System.dt`, DOPRI5 1e-3 x :attr:`System.time_scale`.
    hmin_floor : float
        The minimum step is :data:`HMIN_FACTOR` x max(horizon, hmin_floor).
    step_bound : bool
        True: an adaptive run's default ``max_steps`` is
        :func:`brakelib.dynamics.budget.adaptive_step_bound` of the horizon; False (and
        every RK4 run): :data:`brakelib.dynamics.budget.MAX_STEPS`.
    rtol_ref : float, optional
        The reference rtol of that bound; None: the system's.

    See Also
    --------
    resolve

    Examples
    --------
    >>> SolverDefaults(rtol=1e-7, step_bound=True).first_step
    'system'
    """

    method: str | None = None
    rtol: float | None = None
    scale_atol: bool = True
    first_step: str = "system"
    hmin_floor: float = 1e-300
    step_bound: bool = False
    rtol_ref: float | None = None


@dataclass(frozen=True)
class ResolvedSolver:
    """The scalars a compiled kernel gets, from :func:`resolve`.

    Parameters
    ----------
    method : str
        "rk4" or "dopri5".
    code : int
        Its kernel code (:data:`brakelib.dynamics.integrate.RK4` or ``DOPRI5``).
    h : float
        The fixed (RK4) or first (DOPRI5) step.
    rtol, atol : float
        The tolerances.
    hmin : float
        The minimum DOPRI5 step.
    max_steps : int
        The step bound.

    See Also
    --------
    resolve

    Examples
    --------
    >>> from brakelib.dynamics import systems
    >>> r = resolve(SolverOptions(dt=0.01), systems.stuart_landau_system(), 10.0)
    >>> r.kernel_args()
    (0.01, 0, 1e-06, 1e-09, 1e-13)
    """

    method: str
    code: int
    h: float
    rtol: float
    atol: float
    hmin: float
    max_steps: int

    def kernel_args(self) -> tuple:
        """(h, code, rtol, atol, hmin), in the order the integrating kernels take them.

        Returns
        -------
        tuple
            Plain Python scalars (numba kernels get no objects).
        """
        return self.h, self.code, self.rtol, self.atol, self.hmin

    def options(self) -> SolverOptions:
        """The record that reproduces this method, step, tolerances and step bound in an
        engine that sets its own minimum step from its own horizon.

        Returns
        -------
        SolverOptions
            ``min_step`` None, every other field set.
        """
        return SolverOptions(method=self.method, dt=self.h, rtol=self.rtol, atol=self.atol,
                             max_steps=self.max_steps)


def _first_step(o: SolverOptions, rules: SolverDefaults, system, code: int, horizon: float, rtol, atol) -> float:
    if o.dt is not None:
        return float(o.dt)
    if rules.first_step == "estimate":
        return _int.initial_step(system.rhs, np.asarray(system.y0, dtype=float), system.p, horizon, rtol, atol)
    if rules.first_step == "time_scale" and code != _int.RK4:
        return system.time_scale * 1e-3
    return float(system.dt)


def resolve(options: SolverOptions | None, system, horizon: float,
            rules: SolverDefaults = SolverDefaults()) -> ResolvedSolver:
    """The kernel scalars of ``options`` for ``system`` over ``horizon``: the one place
    that decides the method, the default tolerances, the atol rescaling, the first
    step, the minimum step and the step bound.

    Parameters
    ----------
    options : SolverOptions or None
        The caller's settings (None: every default).
    system : System
        Supplies the defaults: :attr:`~System.dt`, :attr:`~System.rtol`,
        :attr:`~System.atol`, :attr:`~System.time_scale` (and ``rhs``, ``y0``, ``p``
        for an estimated first step).
    horizon : float
        The run's time span (the system's unit; infinite: no adaptive step bound).
    rules : SolverDefaults
        The call site's rule for the fields ``options`` leaves None.

    Returns
    -------
    ResolvedSolver
        Method and code, step, tolerances, minimum step and step bound.

    Raises
    ------
    ValueError
        The tolerances that result are out of range.

    See Also
    --------
    SolverOptions, SolverDefaults, take_options

    Examples
    --------
    >>> from brakelib.dynamics import systems
    >>> sl = systems.stuart_landau_system()
    >>> r = resolve(SolverOptions(rtol=1e-6), sl, 100.0)
    >>> r.method, r.h == sl.dt, r.atol == sl.atol * 1e-6 / sl.rtol, r.hmin
    ('dopri5', True, True, 1e-12)
    >>> resolve(SolverOptions(dt=0.01), sl, 100.0).method
    'rk4'
    """
    o = SolverOptions() if options is None else options
    method = o.method or rules.method or ("rk4" if o.dt is not None else "dopri5")
    code = _int.method_code(method)
    rtol = o.rtol if o.rtol is not None else (system.rtol if rules.rtol is None else rules.rtol)
    atol = o.atol
    if atol is None:
        atol = system.atol * rtol / system.rtol if rules.scale_atol and system.rtol > 0 else system.atol
    _int.check_tolerances(rtol, atol)
    h = _first_step(o, rules, system, code, horizon, rtol, atol)
    hmin = HMIN_FACTOR * max(horizon, rules.hmin_floor) if o.min_step is None else float(o.min_step)
    max_steps = o.max_steps
    if max_steps is None:
        max_steps = budget.MAX_STEPS
        if rules.step_bound and code != _int.RK4:
            ref = system.rtol if rules.rtol_ref is None else rules.rtol_ref
            max_steps = budget.adaptive_step_bound(horizon, system.dt, rtol, rtol_ref=ref)
    return ResolvedSolver(method=method, code=code, h=h, rtol=float(rtol), atol=float(atol), hmin=hmin,
                          max_steps=int(max_steps))


def _merge(where: str, cls, given, base, shortcuts: Mapping[str, Any]):
    if given is None:
        return replace(base, **shortcuts) if shortcuts else base
    if not isinstance(given, cls):
        raise TypeError(f"{where}(): {type(given).__name__} given where a {cls.__name__} is expected")
    defaults = {f.name: f.default for f in fields(cls)}
    both = sorted(k for k in shortcuts if getattr(given, k) != defaults[k])
    if both:
        raise ValueError(f"{where}(): {both[0]}= given both in the {cls.__name__} and as a keyword; give it once")
    return replace(given, **shortcuts) if shortcuts else given


def take_options(where: str, options: Mapping[str, Any], solver: SolverOptions | None = None, *,
                 records: Mapping[str, Any] | None = None, plain: Mapping[str, Any] | None = None,
                 solver_fields: Iterable[str] | None = None):
    """A function's ``solver`` record and its other records, merged with the keyword
    shortcuts in ``options`` (the function's ``**options``): the one helper every
    integrating function uses.

    Parameters
    ----------
    where : str
        The function's name, for the messages.
    options : mapping
        The keywords given; each is a field of :class:`SolverOptions`, a record's name,
        a field of a record, or a name of ``plain``. A shortcut given as None counts
        as not given.
    solver : SolverOptions, optional
        The record given as ``solver=``.
    records : mapping, optional
        Record name -> its default instance (a frozen dataclass): the record may be
        given by that name in ``options``, its fields as shortcuts.
    plain : mapping, optional
        Other accepted keywords -> their defaults.
    solver_fields : iterable of str, optional
        The :class:`SolverOptions` fields the function uses (None: all); another
        one set, in the record or as a shortcut, is an unknown keyword.

    Returns
    -------
    solver : SolverOptions
        The merged solver record.
    rest : dict
        Each record's name -> the merged record, each plain name -> its value.

    Raises
    ------
    TypeError
        A keyword none of these accepts (named; a solver field outside
        ``solver_fields`` too), or a record of the wrong type.
    ValueError
        A field given both in its record (differing from the field's default) and
        as a shortcut.

    See Also
    --------
    SolverOptions

    Examples
    --------
    >>> s, rest = take_options("f", {"rtol": 1e-8, "label": "x"}, plain={"label": "system"})
    >>> s.rtol, rest
    (1e-08, {'label': 'x'})
    >>> for bad in ({"rtol": 1e-8}, {"rtl": 1e-8}):
    ...     try:
    ...         take_options("f", bad, SolverOptions(rtol=1e-9))
    ...     except (TypeError, ValueError) as e:
    ...         print(type(e).__name__, e)
    ValueError f(): rtol= given both in the SolverOptions and as a keyword; give it once
    TypeError f() got an unexpected keyword argument 'rtl'
    """
    left = dict(options)
    groups = {"solver": (SolverOptions, solver, SolverOptions())}
    for name, base in (records or {}).items():
        groups[name] = (type(base), left.pop(name, None), base)
    rest = {}
    for name, (cls, given, base) in groups.items():
        names = {f.name for f in fields(cls)}
        shortcuts = {k: left.pop(k) for k in list(left) if k in names}
        rest[name] = _merge(where, cls, given, base, {k: v for k, v in shortcuts.items() if v is not None})
    for name, default in (plain or {}).items():
        rest[name] = left.pop(name, default)
    if solver_fields is not None:
        left.update({f.name: getattr(rest["solver"], f.name) for f in fields(SolverOptions)
                     if f.name not in solver_fields and getattr(rest["solver"], f.name) is not None})
    if left:
        raise TypeError(f"{where}() got an unexpected keyword argument {sorted(left)[0]!r}")
    return rest.pop("solver"), rest
