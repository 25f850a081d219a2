"""Numerical onset of chaos (section 3.3): the parameter value at which lambda_1 first
becomes positive beyond its error (:attr:`LyapunovSpectrum.chaotic`).

Coarse scan of ``n_coarse`` evenly spaced values in [lo, hi], ordered from the
non-chaotic end (smallest mu_s, or largest damping scale with ``chaos_above=False``)
towards the chaotic end; the first chaotic value and its non-chaotic neighbour
bracket the onset, which is then refined by bisection until the bracket is narrower
than ``tol`` (in the parameter's unit). The result is the midpoint of the final
bracket, so its error is at most tol / 2 *given* a single transition inside the
coarse bracket: periodic windows (e.g. mu_s = 0.883 in the paper) narrower than the
coarse spacing can be missed, and the bisection assumes the chaotic test is monotone
across the bracket. Each evaluation costs one spectrum (t_transient + t_total).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from brakelib.dynamics.bifurcation import param_setter
from brakelib.dynamics.lyapunov import lyapunov_spectrum
from brakelib.dynamics.solver import SolverOptions, take_options
from brakelib.dynamics.system import Periods

__all__ = ["Onset", "chaos_onset"]


@dataclass(frozen=True)
class Onset:
    """``param`` (name), ``value`` (onset estimate, or NaN if no chaos / chaos
    everywhere), ``bracket`` (non-chaotic, chaotic) values, ``tolerance``, ``found``,
    ``reason`` (why not found, else ""), and every evaluation in increasing order of
    value: ``tested`` values, ``lambda1`` (1/s), ``lambda1_stderr``, ``chaotic``."""

    param: str
    value: float
    bracket: tuple[float, float]
    tolerance: float
    found: bool
    reason: str
    tested: np.ndarray
    lambda1: np.ndarray
    lambda1_stderr: np.ndarray
    chaotic: np.ndarray

    def as_dict(self) -> dict:
        return {"param": self.param, "value": self.value, "bracket": list(self.bracket), "tolerance": self.tolerance,
                "found": self.found, "reason": self.reason, "tested": self.tested.tolist(),
                "lambda1": self.lambda1.tolist(), "lambda1_stderr": self.lambda1_stderr.tolist(),
                "chaotic": self.chaotic.tolist()}


#: :func:`chaos_onset`'s keyword shortcuts and their defaults
_ONSET_PLAIN = {"n_coarse": 7, "t_transient": Periods(200), "t_total": Periods(700), "lyap_kwargs": None,
                "evaluate": None, "progress": False}


def chaos_onset(base, param, lo: float, hi: float, *, chaos_above: bool = True, tol: float = 0.005,
                solver: SolverOptions | None = None, **options) -> Onset:
    """Chaos onset in ``param`` over [lo, hi]: coarse scan, then bisection (section 3.3).

    See the module docstring for the search and its limits (a periodic window
    narrower than the coarse spacing can be missed). Each evaluation is lambda_1
    alone (one tangent vector, as
    :func:`brakelib.dynamics.lyapunov.lyapunov_exponent1`) over ``t_transient`` +
    ``t_total``, and its verdict :attr:`LyapunovSpectrum.chaotic
    <brakelib.dynamics.lyapunov.LyapunovSpectrum>`.

    Parameters
    ----------
    base : System or Params
        The system the parameter is varied from.
    param : str, int or callable
        The parameter (see :func:`brakelib.dynamics.bifurcation.param_setter`): a
        name (e.g. "mu_s", "damping"), an index into ``p``, or a callable
        (base, v) -> system.
    lo, hi : float
        The range, lo < hi, in the parameter's unit.
    chaos_above : bool
        True: chaos for values above the onset (mu_s); False: below it (damping
        scale of the real brake: the onset is the largest chaotic scale).
    tol : float
        Bracket width at which the bisection stops (> 0), in the parameter's unit.
    solver : SolverOptions, optional
        Integrator settings as :func:`~brakelib.dynamics.lyapunov.lyapunov_spectrum`.
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step``,
        ``max_steps`` (fields of ``solver``); and ``n_coarse`` (evenly spaced values
        of the coarse scan, >= 2; default 7), ``t_transient`` and ``t_total``
        (discarded and measured time of each evaluation, s or
        :class:`~brakelib.dynamics.system.Periods` of each point's time scale, the
        brake's squeal period; default 200 and 700 periods), ``lyap_kwargs`` (a
        dict of further keywords of
        :func:`~brakelib.dynamics.lyapunov.lyapunov_spectrum`), ``evaluate`` (a
        callable replacing the spectrum: value -> (lambda1, stderr, chaotic)),
        ``progress`` (a tqdm bar of evaluations).

    Returns
    -------
    Onset
        ``value`` (the midpoint of the final bracket, NaN when not ``found``),
        ``bracket`` (non-chaotic, chaotic), ``tolerance``, ``found``, ``reason``,
        and every evaluation (``tested``, ``lambda1``, ``lambda1_stderr``,
        ``chaotic``).

    Raises
    ------
    ValueError
        lo >= hi or not finite, ``n_coarse`` < 2, ``tol`` <= 0, an unknown
        parameter; and what :func:`~brakelib.dynamics.lyapunov.lyapunov_spectrum`
        raises.
    TypeError
        An unknown keyword.
    RuntimeError
        An evaluation whose trajectory diverged or exceeded the step bound.

    See Also
    --------
    brakelib.dynamics.lyapunov.lyapunov_spectrum, brakelib.dynamics.bifurcation.bifurcation_diagram

    Examples
    --------
    With a stand-in for lambda_1 that turns positive at 0.3:

    >>> from brakelib.dynamics import systems
    >>> toy = lambda v: (v - 0.3, 0.01, v > 0.3)
    >>> r = chaos_onset(systems.stuart_landau_system(), 0, 0.0, 1.0, evaluate=toy, tol=1e-3)
    >>> r.found, round(r.value, 3), r.bracket[1] - r.bracket[0] <= 1e-3
    (True, 0.3, True)
    """
    solver, kw = take_options("chaos_onset", options, solver, plain=_ONSET_PLAIN)
    n_coarse, evaluate = kw["n_coarse"], kw["evaluate"]
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"range [{lo}, {hi}]: need lo < hi")
    if n_coarse < 2:
        raise ValueError("n_coarse must be >= 2")
    if not tol > 0:
        raise ValueError("tol must be > 0")
    setter = param_setter(param)
    name = param if isinstance(param, str) else "param"
    log: dict[float, tuple[float, float, bool]] = {}
    bar = None
    if kw["progress"]:
        from tqdm.auto import tqdm

        bar = tqdm(desc=f"onset {name}", unit="point")
    lyap = {"n_vectors": 1, **asdict(solver), **(kw["lyap_kwargs"] or {})}

    def ev(v: float):
        if v not in log:
            if evaluate is not None:
                log[v] = tuple(evaluate(v))
            else:
                r = lyapunov_spectrum(setter(base, v), t_transient=kw["t_transient"], t_total=kw["t_total"], **lyap)
                log[v] = (r.lambda1, float(r.stderr[0]), r.chaotic)
            if bar is not None:
                bar.update(1)
        return log[v][2]

    try:
        return _search(ev, name, lo, hi, n_coarse, chaos_above, tol, log)
    finally:
        if bar is not None:
            bar.close()


def _search(ev, name, lo, hi, n_coarse, chaos_above, tol, log) -> Onset:
    """Coarse scan from the non-chaotic end, then bisection of the first bracket."""

    grid = np.linspace(lo, hi, int(n_coarse))
    if not chaos_above:
        grid = grid[::-1]
    prev = None
    bracket = None
    for v in grid:
        if ev(float(v)):
            bracket = (prev, float(v))
            break
        prev = float(v)
    if bracket is None:
        return _result(name, math.nan, (math.nan, math.nan), tol, False, "no chaos in range", log)
    if bracket[0] is None:
        return _result(name, math.nan, (math.nan, bracket[1]), tol, False, "chaotic at the start of the range", log)
    a, b = bracket  # a regular, b chaotic
    while abs(b - a) > tol:
        mid = 0.5 * (a + b)
        if ev(mid):
            b = mid
        else:
            a = mid
    return _result(name, 0.5 * (a + b), (a, b), tol, True, "", log)


def _result(name, value, bracket, tol, found, reason, log) -> Onset:
    vs = np.array(list(log))
    order = np.argsort(vs)
    vals = [log[v] for v in vs[order]]
    return Onset(param=name, value=float(value), bracket=(float(bracket[0]), float(bracket[1])), tolerance=float(tol),
                 found=found, reason=reason, tested=vs[order],
                 lambda1=np.array([x[0] for x in vals]), lambda1_stderr=np.array([x[1] for x in vals]),
                 chaotic=np.array([bool(x[2]) for x in vals]))
