"""Work budgets: refuse a computation that cannot finish or cannot fit, before it
starts, with the estimate in the message.

Every entry point that integrates or allocates checks its request here first:

- :func:`check_step` -- a step that does not advance time (``t + h == t`` in floating
  point at the end of the horizon) would loop forever;
- :func:`check_steps` -- a horizon of more than :data:`MAX_STEPS` fixed steps (about an
  hour of compiled work for the brake's 4-state tangent system) is refused;
- :func:`check_samples` -- an output array above :data:`MAX_BYTES` is refused;
- :func:`adaptive_step_bound` -- an adaptive run stops (with a clear error) after
  :data:`ADAPTIVE_STEP_FACTOR` times the steps the system's stable fixed step would
  take over the same span: a motion that needs more is growing without bound or the
  tolerance is too tight, and would otherwise run for hours;
- :func:`stability_warning` -- a fixed RK4 step above the stability limit of the
  fastest rate warns with the step that would be stable.

Bounds are module constants, so a user with a bigger machine can raise them
(``brakelib.dynamics.budget.MAX_STEPS = ...``).
"""
from __future__ import annotations

import math
import warnings

__all__ = ["MAX_STEPS", "MAX_BYTES", "RK4_STABILITY", "ADAPTIVE_STEP_FACTOR", "check_step", "check_steps",
           "check_samples", "adaptive_step_bound", "stability_warning", "BudgetError"]

#: Largest number of integrator steps one call may take.
MAX_STEPS = 2_000_000_000
#: Largest output array one call may allocate, bytes (4 GiB).
MAX_BYTES = 4 * 2**30
#: An adaptive run may take this many times the steps of the system's stable fixed
#: step over its span (see :func:`adaptive_step_bound`).
ADAPTIVE_STEP_FACTOR = 10.0
#: |h lambda| bound of classical RK4 on the negative real axis.
RK4_STABILITY = 2.785


class BudgetError(ValueError):
    """A request that would not finish or not fit: its message names the input and
    gives the estimate and the bound."""


def _finite_positive(name: str, value: float, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: must be a number > 0 ({unit})") from None
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name}={value!r}: must be finite and > 0 ({unit})")
    return v


def check_step(dt: float, t_end: float, *, name: str = "dt", unit: str = "s") -> None:
    """Refuse a step ``dt`` that does not advance time at ``t_end`` (t + dt == t) or
    that is longer than the whole horizon."""
    dt = _finite_positive(name, dt, unit)
    t_end = _finite_positive("t_end", t_end, unit)
    if t_end + dt == t_end:
        raise BudgetError(f"{name}={dt:.3g} {unit}: too small to advance time at t = {t_end:.6g} {unit} "
                          f"(t + {name} == t in floating point); use {name} >= {t_end * 2.3e-16:.3g} {unit}")
    if dt > t_end:
        raise BudgetError(f"{name}={dt:.3g} {unit}: longer than the horizon {t_end:.6g} {unit}; use {name} <= "
                          f"{t_end:.6g} {unit}")


def check_steps(t_span: float, dt: float, *, name: str = "t_total", unit: str = "s",
                per_step: int = 1) -> int:
    """The number of steps of size ``dt`` over ``t_span``; refused above
    :data:`MAX_STEPS` (``per_step`` counts e.g. the tangent vectors' extra work)."""
    dt = _finite_positive("dt", dt, unit)
    if not (math.isfinite(t_span) and t_span >= 0):
        raise ValueError(f"{name}={t_span!r}: must be finite and >= 0 ({unit})")
    steps = t_span / dt
    if steps * per_step > MAX_STEPS:
        raise BudgetError(f"{name}={t_span:.6g} {unit} with dt={dt:.3g} {unit} needs ~{steps:.3g} steps, above the "
                          f"bound of {MAX_STEPS:.3g} (brakelib.dynamics.budget.MAX_STEPS); shorten {name} to at most "
                          f"{MAX_STEPS / per_step * dt:.3g} {unit} or enlarge dt")
    return int(steps)


def check_samples(n: int, width: int, *, name: str = "n_out") -> int:
    """Refuse an output of ``n`` rows of ``width`` float64 above :data:`MAX_BYTES`;
    returns ``n`` as an int (>= 1)."""
    if isinstance(n, bool):
        raise ValueError(f"{name}={n!r}: must be an integer >= 1")
    try:
        nf = float(n)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={n!r}: must be an integer >= 1") from None
    if not (math.isfinite(nf) and nf >= 1 and nf == int(nf)):
        raise ValueError(f"{name}={n!r}: must be an integer >= 1")
    need = nf * width * 8
    if need > MAX_BYTES:
        raise BudgetError(f"{name}={int(nf)}: needs {need / 2**30:.3g} GiB of output, above the bound of "
                          f"{MAX_BYTES / 2**30:.3g} GiB (brakelib.dynamics.budget.MAX_BYTES); use {name} <= "
                          f"{int(MAX_BYTES // (width * 8))}")
    return int(nf)


def stability_warning(dt: float, rate: float, *, name: str = "dt", unit: str = "s", what: str = "the stick zone",
                      stacklevel: int = 3) -> bool:
    """Warn (RuntimeWarning) when a fixed RK4 step ``dt`` exceeds the stability limit
    RK4_STABILITY / ``rate`` of the fastest decay ``rate`` (1/unit); returns whether
    it warned. The message gives the stable step."""
    if rate > 0 and dt * rate > RK4_STABILITY:
        warnings.warn(f"{name}={dt:.3g} {unit} is {dt * rate / RK4_STABILITY:.3g} times the RK4 stability limit of "
                      f"{what} ({RK4_STABILITY / rate:.3g} {unit}); use {name} <= {RK4_STABILITY / rate:.3g} {unit} "
                      "or an adaptive method", RuntimeWarning, stacklevel=stacklevel)
        return True
    return False


def adaptive_step_bound(span: float, dt: float, rtol: float, rtol_ref: float = 1e-6) -> int:
    """Largest number of steps an adaptive run over ``span`` (time units) may take, for
    a system whose stable fixed step is ``dt`` (:attr:`brakelib.dynamics.System.dt`;
    for the brake the stick-zone stability limit): :data:`ADAPTIVE_STEP_FACTOR` x
    span / dt, grown by (rtol_ref / rtol)^(1/5) below ``rtol_ref`` (a fifth-order
    pair's step count grows as rtol^(-1/5)), plus 100 000, at most :data:`MAX_STEPS`.

    A resolved bounded motion takes fewer: the adaptive engine takes 7 to 25 times
    fewer steps than the fixed step on the paper's two nominal brakes, and an explicit
    pair held at its stability limit in a stiff zone for the whole span takes about
    span / dt. The most measured is 2.3x, on Figure 11a's fundamental model with 30%
    damping and 0.8% of the normal load, whose fixed step underestimates the stick
    rate (:func:`brakelib.model.equations.default_dt`); hence the factor 10. A motion
    that needs more is growing without bound (the step shrinks as the speed grows: a
    real-brake map point at p = 27.9 psi, mu_s = 0.435 ran past 4 min before this
    bound and the blow-up limit of :func:`brakelib.model.equations.blowup_limit` were
    tightened) or is asked for a tolerance it cannot meet."""
    grow = max(1.0, (rtol_ref / float(rtol)) ** 0.2) if rtol > 0 else 1.0
    steps = ADAPTIVE_STEP_FACTOR * grow * float(span) / float(dt) + 100_000
    return int(min(MAX_STEPS, steps)) if math.isfinite(steps) else MAX_STEPS
