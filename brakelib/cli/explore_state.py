"""What ``brakelib explore`` computes, free of any user interface.

The explorer (:mod:`brakelib.cli.explore`, a local Bokeh page) shows one brake at a
time and lets its parameters be dragged. Everything it shows comes from here, as
plain Python on :class:`~brakelib.model.params.Params`:

- :class:`State`: the page's settings (preset, the ``--set NAME=VALUE`` changes in
  the order given, the damping scale), with a URL query string round trip
  (:meth:`State.query`, :meth:`State.from_query`) so that a view can be shared;
- :func:`brake`: the brake of a state, built exactly as the command line builds it
  (:func:`brakelib.cli.params_from_args`: preset, then ``--params FILE``, then each
  ``--set``; then the damping scale as ``brakelib suppress --damping-scale``), so a
  bad value is refused with the command line's message (:func:`change`);
- :func:`analyse`: the linearisation's eigenvalues, growth rate and squeal
  frequency, both mu_crit (eqs. 19 and 21, :func:`brakelib.model.criteria.criteria_summary`)
  and the verdict of ``brakelib criteria`` (:func:`brakelib.cli.core.verdict`);
- :func:`simulate`: a short run of the nonlinear model: time history, Poincare
  section, lambda_1 and the squeal as sound;
- :func:`slider_specs`: a slider range for each parameter, from its allowed range
  in the parameter table (:data:`brakelib.model.params.FIELDS`).

The messages are the command line's because the checks are its own
(:mod:`brakelib.cli.validate`): this module imports the CLI's validation and verdict,
never the other way round, and imports no GUI toolkit.
"""
from __future__ import annotations

import argparse
import math
import re
import time
import warnings
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Callable, Mapping

import numpy as np

from brakelib.cli import UsageError, params_from_args
from brakelib.cli.core import verdict
from brakelib.cli.validate import _SAME_FIELD, EXTRA_NAMES, number, parse_set
from brakelib.model.params import FIELDS, Params
from brakelib.model.presets import PRESETS

__all__ = ["State", "Brake", "Analysis", "SimulationResult", "SliderSpec", "DAMPING", "MAIN_SLIDERS",
           "OTHER_SLIDERS", "brake", "change", "parse_entry", "analyse", "simulate", "slider_specs"]

#: The name of the damping scale (both modal dampings multiplied, c_b / c_a kept).
DAMPING = "damping"
#: The damping scale's check: ``brakelib suppress --damping-scale``'s (> 0).
_DAMPING_CHECK = number("--damping-scale", lo=0, lo_open=True)
#: The sliders shown first: friction, damping, sprag angle, pressure, contact stiffness.
MAIN_SLIDERS = ("mu_s", DAMPING, "theta_deg", "p", "k_H")
#: Every other Table 1 symbol (angles in degrees).
OTHER_SLIDERS = tuple(("theta_A_deg" if k == "theta_A" else k) for k in FIELDS
                      if k not in ("theta", "mu_s", "p", "k_H"))
#: The other name of each angle (radians, degrees): setting one drops the other.
_PARTNER = {a: b for pair in _SAME_FIELD for a, b in (pair, pair[::-1])}


def parse_entry(text: str) -> tuple[str, str]:
    """Split an exact entry ``NAME=VALUE`` (the ``--set`` syntax) into its name and text.

    Parameters
    ----------
    text : str
        What was typed, e.g. ``"mu_s=0.85"`` or ``"damping=0.1"``.

    Returns
    -------
    tuple of str
        The name and the value's text (both stripped).

    Raises
    ------
    UsageError
        Without ``=``, with ``--set``'s message.
    """
    if "=" not in str(text):
        parse_set(str(text))  # raises the command line's message
    name, value = str(text).split("=", 1)
    return name.strip(), value.strip()


@dataclass(frozen=True)
class State:
    """The explorer's settings: ``preset`` (None: the ``--params`` file's or
    "fundamental"), ``sets``, the ``--set`` changes as (name, text) pairs in order,
    and ``damping``, the damping scale's text ("1": as the preset)."""

    preset: str | None = None
    sets: tuple[tuple[str, str], ...] = ()
    damping: str = "1"

    @property
    def values(self) -> dict[str, str]:
        """The changes as a dict, name -> text."""
        return dict(self.sets)

    def query(self) -> str:
        """The state as a URL query string, e.g. ``preset=real&damping=0.1&mu_s=0.5``.

        Returns
        -------
        str
            ``name=value`` pairs joined by ``&`` (percent-encoded), without ``?``.
        """
        from urllib.parse import urlencode

        pairs = ([("preset", self.preset)] if self.preset else []) + \
                ([(DAMPING, self.damping)] if self.damping != "1" else []) + list(self.sets)
        return urlencode(pairs)

    @classmethod
    def from_query(cls, arguments: Mapping[str, Any] | str) -> "State":
        """The state a URL query holds (not yet validated: see :func:`brake`).

        Parameters
        ----------
        arguments : mapping or str
            A query string (with or without ``?``) or its parsed form, name -> value
            or list of values (str or bytes, as Tornado's ``request.arguments``);
            of repeated names the last counts.

        Returns
        -------
        State
            ``preset`` and ``damping`` from their names, every other pair as a
            ``--set`` change in the order given.
        """
        from urllib.parse import parse_qsl

        if isinstance(arguments, str):
            pairs = parse_qsl(arguments.lstrip("?"), keep_blank_values=True)
        else:
            pairs = []
            for k, v in arguments.items():
                v = v[-1] if isinstance(v, (list, tuple)) else v
                pairs.append((str(k), v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)))
        preset, damping, sets = None, "1", {}
        for k, v in pairs:
            if k == "preset":
                preset = v
            elif k == DAMPING:
                damping = v
            else:
                sets.pop(k, None)
                sets[k] = v
        return cls(preset=preset, sets=tuple(sets.items()), damping=damping)


@dataclass(frozen=True)
class Brake:
    """The brake of a :class:`State`: ``undamped`` after the preset, file and ``--set``
    changes (the sliders show it), ``params`` after the damping scale as well (what
    is analysed), ``scale`` the damping scale and ``label`` its name in words."""

    undamped: Params
    params: Params
    scale: float
    label: str


def brake(state: State, params_file: str | None = None) -> Brake:
    """Build the brake of ``state`` as the command line does.

    Parameters
    ----------
    state : State
        Preset, ``--set`` changes and damping scale.
    params_file : str, optional
        A TOML parameter file (``--params``), read before the changes.

    Returns
    -------
    Brake
        The brake before and after the damping scale, and its label.

    Raises
    ------
    UsageError
        For an unknown preset or name, or a value outside its allowed range, with
        the message ``brakelib criteria --preset ... --set NAME=VALUE`` (or
        ``brakelib suppress --damping-scale S``) prints for it.
    """
    if state.preset is not None and state.preset not in PRESETS:
        raise UsageError(f"argument --preset: invalid choice: {state.preset!r} (choose from "
                         f"{', '.join(map(repr, sorted(PRESETS)))})")
    args = argparse.Namespace(preset=state.preset, params=params_file,
                              sets=[f"{k}={v}" for k, v in state.sets])
    undamped = params_from_args(args)
    try:
        scale = _DAMPING_CHECK(state.damping)
    except argparse.ArgumentTypeError as e:
        raise UsageError(f"argument --damping-scale: {e}") from None
    try:
        prm = undamped.with_damping(scale)
    except ValueError as e:
        raise UsageError(f"--damping-scale: {e}") from None
    label = args.brake + (f", damping x{scale:g}" if scale != 1 else "")
    return Brake(undamped=undamped, params=prm, scale=scale, label=label)


def change(state: State, name: str, value: Any, params_file: str | None = None) -> State:
    """``state`` with one setting changed, checked as the command line checks it.

    Parameters
    ----------
    state : State
        The current settings.
    name : str
        ``"damping"``, ``"preset"``, a Table 1 symbol, ``theta_deg`` or ``theta_A_deg``
        (setting an angle in one unit drops a setting in the other).
    value : str or float
        The new value (a float is written with its shortest exact repr).
    params_file : str, optional
        The ``--params`` file the brake starts from.

    Returns
    -------
    State
        The new settings (the brake they give is valid).

    Raises
    ------
    UsageError
        With the command line's message for a bad name or value.
    """
    text = repr(float(value)) if isinstance(value, float) else str(value).strip()
    if name == "preset":
        new = State(preset=text, sets=state.sets, damping=state.damping)
    elif name == DAMPING:
        new = State(preset=state.preset, sets=state.sets, damping=text)
    else:
        parse_set(f"{name}={text}")  # the --set message for an unknown name or a non-number
        drop = {name, _PARTNER.get(name)}
        new = State(preset=state.preset, sets=tuple((k, v) for k, v in state.sets if k not in drop) + ((name, text),),
                    damping=state.damping)
    brake(new, params_file)
    return new


# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Analysis:
    """The closed forms at one brake (:func:`analyse`).

    ``eigenvalues`` (1/s, complex, by decreasing real part) of the 4 x 4 linearisation
    M y'' + C y' + K(mu_s) y = 0 (:func:`brakelib.model.stability.full_eigenvalues`),
    ``growth_rate`` their largest real part (1/s), ``squeal_frequency`` the
    magnitude of that eigenvalue's imaginary part over 2 pi (Hz) where its real part
    is positive (else None with
    ``squeal_frequency_reason``), ``mu_crit_stiffness`` (eq. 19) and
    ``mu_crit_negative_sliding`` (eq. 21) with their reasons where undefined,
    ``mu_crit`` the lower with ``mu_crit_criterion``, ``verdict`` the sentence of
    ``brakelib criteria`` and ``chaos_possible`` whether mu_s exceeds that mu_crit (the
    verdict's rule: chaotic squeal possible); ``summary`` every entry of
    :func:`brakelib.model.criteria.criteria_summary`.
    """

    params: Params
    eigenvalues: np.ndarray
    eigenvalues_reason: str | None
    growth_rate: float | None
    squeal_frequency: float | None
    squeal_frequency_reason: str | None
    mu_crit_stiffness: float | None
    mu_crit_stiffness_reason: str | None
    mu_crit_negative_sliding: float | None
    mu_crit_negative_sliding_reason: str | None
    mu_crit: float | None
    mu_crit_criterion: str | None
    verdict: str
    chaos_possible: bool
    summary: dict = field(repr=False)



def analyse(params: Params) -> Analysis:
    """Eigenvalues, growth rate, squeal frequency, both mu_crit and the verdict.

    Parameters
    ----------
    params : Params
        The brake.

    Returns
    -------
    Analysis
        The closed-form results; a quantity that cannot be computed for this brake
        is None with its reason (never inf or NaN).
    """
    from brakelib.model.criteria import criteria_summary
    from brakelib.model.stability import full_eigenvalues

    with np.errstate(all="ignore"):
        summary = criteria_summary(params)
        try:
            ev = full_eigenvalues(params)
            ev_reason = None if np.all(np.isfinite(ev)) else "not finite for these parameters"
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
            ev, ev_reason = np.empty(0, complex), str(e)
    if ev_reason is not None:
        ev = np.empty(0, complex)
    growth = float(ev[0].real) if ev.size else None
    if growth is None:
        freq, freq_reason = None, ev_reason
    elif growth > 0:
        freq, freq_reason = abs(float(ev[0].imag)) / (2 * math.pi), None
        if freq == 0:
            freq, freq_reason = None, "the unstable eigenvalue is real: divergence, not flutter (no squeal tone)"
    else:
        freq, freq_reason = None, "no eigenvalue with a positive real part: the linearisation is stable (no squeal)"
    sentence, mu_crit, eq = verdict(params.mu_s, summary)
    return Analysis(params=params, eigenvalues=ev, eigenvalues_reason=ev_reason, growth_rate=growth,
                    squeal_frequency=freq, squeal_frequency_reason=freq_reason,
                    mu_crit_stiffness=summary["mu_crit_stiffness"],
                    mu_crit_stiffness_reason=summary["mu_crit_stiffness_reason"],
                    mu_crit_negative_sliding=summary["mu_crit_negative_sliding"],
                    mu_crit_negative_sliding_reason=summary["mu_crit_negative_sliding_reason"],
                    mu_crit=mu_crit, mu_crit_criterion=eq, verdict=sentence,
                    chaos_possible=mu_crit is not None and params.mu_s > mu_crit, summary=summary)


# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class SimulationResult:
    """A short run of eqs. (1)-(5) (:func:`simulate`); every part that failed is None
    with its reason in ``reasons`` (keyed "history", "section", "lyapunov", "sound").

    ``t`` (s) and ``y`` (n, 4: y_a, y_b in m, v_a, v_b in m/s): the last
    ``history_periods`` squeal periods before the end of the run; ``section`` the
    Poincare section (:class:`brakelib.dynamics.poincare.PoincareSection`) on the
    preset's plane y_b (the paper's), or on y_b at the equilibrium where the orbit
    does not cross that or there is none (then ``section_note`` says so);
    ``lambda1``, ``lambda1_stderr`` (1/s) and ``chaotic``
    (:func:`brakelib.dynamics.lyapunov.chaos_test`) from lambda_1 alone;
    ``sound`` (:class:`brakelib.model.sound.SquealAudio`) and ``audio_html``, an
    ``<audio>`` player whose source is a ``data:audio/wav;base64`` URI;
    ``period`` the squeal period (s) the horizons count; ``notes`` the warnings the
    library raised; ``seconds`` the wall time.
    """

    params: Params
    period: float
    t: np.ndarray | None
    y: np.ndarray | None
    section: Any
    section_note: str | None
    lambda1: float | None
    lambda1_stderr: float | None
    chaotic: bool | None
    sound: Any
    audio_html: str | None
    reasons: dict
    notes: list
    seconds: float


def _part(say, reasons: dict, key: str, what: str, fn) -> None:
    """Run one part of :func:`simulate`, its failure (a divergent run, a silent brake)
    kept as ``reasons[key]``, its start and end told to ``say``."""
    say(f"{what}...")
    t1 = time.monotonic()
    try:
        with np.errstate(all="ignore"):
            fn()
    except (ValueError, RuntimeError, ArithmeticError) as e:
        reasons[key] = str(e)
        say(f"{what}: failed ({e})")
    else:
        say(f"{what}: done in {time.monotonic() - t1:.1f} s")


def _history(params: Params, T: float, transient_periods: float, history_periods: float, out: dict) -> None:
    from brakelib.model import equations

    t_tr = transient_periods * T
    t_end = t_tr + history_periods * T
    sim = equations.simulate(params, t_end, method="dopri5", rtol=equations.RTOL,
                             atol=equations.default_atol(params), t_transient=t_tr,
                             n_out=max(int(history_periods * 100), 2))
    out["t"], out["y"] = sim.t, sim.y


def _section(params: Params, transient_periods: float, section_points: int, out: dict) -> None:
    from brakelib.dynamics.poincare import poincare_section
    from brakelib.dynamics.system import Periods
    from brakelib.model import equations

    paper = params.as_system().plane_defaults.get("y_b")
    centre = float(equations.equilibrium(params).y[1])
    sec = poincare_section(params, "y_b", paper if paper is not None else centre,
                           t_transient=Periods(transient_periods), n_points=int(section_points))
    if len(sec) < 2 and paper is not None:
        out["section_note"] = (f"the orbit does not cross the paper's plane y_b = {paper:g} m: the section "
                               f"is at the equilibrium's y_b = {centre:.4g} m")
        sec = poincare_section(params, "y_b", centre, t_transient=Periods(transient_periods),
                               n_points=int(section_points))
    out["section"] = sec


def _lambda1(params: Params, transient_periods: float, lyapunov_periods: float, out: dict) -> None:
    from brakelib.dynamics import lyapunov
    from brakelib.dynamics.system import Periods

    spec = lyapunov.lyapunov_spectrum(params, Periods(transient_periods), Periods(lyapunov_periods),
                                      n_vectors=1, rtol=lyapunov.INDICATOR_RTOL)
    out["lambda1"], out["lambda1_stderr"] = float(spec.lambda1), float(spec.stderr[0])
    out["chaotic"] = bool(spec.chaotic)


def _sound(params: Params, transient_periods: float, audio_seconds: float, out: dict) -> None:
    from brakelib.dynamics.audio import audio_html
    from brakelib.dynamics.system import Periods
    from brakelib.model.sound import squeal_audio

    snd = squeal_audio(params, audio_seconds, t_transient=Periods(transient_periods),
                       fade=min(0.01, audio_seconds / 4))
    out["sound"], out["audio_html"] = snd, audio_html(snd, snd.caption())


def simulate(params: Params, *, transient_periods: float = 100, history_periods: float = 30,
             section_points: int = 200, lyapunov_periods: float = 300, audio_seconds: float = 1.0,
             progress: Callable[[str], None] | None = None) -> SimulationResult:
    """A short nonlinear run: time history, Poincare section, lambda_1 and sound.

    Each part starts from Table 1's start state, discards ``transient_periods``
    squeal periods (:func:`brakelib.model.equations.squeal_period`) and is the
    library's own call with the adaptive integrator:
    :func:`brakelib.model.equations.simulate` at the brake's tolerances (the last
    ``history_periods`` periods, 100 samples per period);
    :func:`brakelib.dynamics.poincare.poincare_section` (``section_points`` crossings
    of the preset's plane y_b, the paper's, or of y_b at the equilibrium where the
    orbit does not cross that or there is none);
    :func:`brakelib.dynamics.lyapunov.lyapunov_spectrum` with one tangent vector at
    :data:`brakelib.dynamics.lyapunov.INDICATOR_RTOL` over ``lyapunov_periods``
    periods (as the maps do); and :func:`brakelib.model.sound.squeal_audio`
    (``audio_seconds`` of sound, transposed into hearing where the squeal is not
    audible).

    Parameters
    ----------
    params : Params
        The brake.
    transient_periods : float
        Squeal periods discarded before each part.
    history_periods : float
        Squeal periods of time history returned.
    section_points : int
        Poincare section crossings to collect.
    lyapunov_periods : float
        Squeal periods over which lambda_1 is averaged.
    audio_seconds : float
        Length of the sound, s.
    progress : callable, optional
        Called with a line of text as each part starts and ends.

    Returns
    -------
    SimulationResult
        The parts; a part that failed (a divergent run, a silent brake) is None
        with its reason.
    """
    from brakelib.model import equations

    say = progress or (lambda text: None)
    t0 = time.monotonic()
    T = equations.squeal_period(params)
    reasons: dict[str, str] = {}
    out: dict[str, Any] = {"t": None, "y": None, "section": None, "section_note": None, "lambda1": None,
                           "lambda1_stderr": None,
                           "chaotic": None, "sound": None, "audio_html": None}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for key, what, fn in (
                ("history", "time history", partial(_history, params, T, transient_periods, history_periods, out)),
                ("section", "Poincare section", partial(_section, params, transient_periods, section_points, out)),
                ("lyapunov", "lambda_1", partial(_lambda1, params, transient_periods, lyapunov_periods, out)),
                ("sound", "sound", partial(_sound, params, transient_periods, audio_seconds, out))):
            _part(say, reasons, key, what, fn)
    notes = list(dict.fromkeys(str(w.message) for w in caught))
    return SimulationResult(params=params, period=T, reasons=reasons, notes=notes,
                            seconds=time.monotonic() - t0, **out)


# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class SliderSpec:
    """A slider for parameter ``name``: ``title`` (symbol and unit), ``start``, ``end``,
    ``step`` and ``value`` in the parameter's unit, ``allowed`` its range in words."""

    name: str
    title: str
    start: float
    end: float
    step: float
    value: float
    allowed: str


_BOUNDED = re.compile(r"^(?P<lo>[-+\d.]+) (?P<lop><=?) \w+ (?P<hip><=?) (?P<hi>[-+\d.]+)")
#: Points along a slider.
_STEPS = 400
#: A slider over (0, inf) runs from a quarter to four times the preset's value.
_SPAN = 4.0


def _range(allowed: str, value: float) -> tuple[float, float]:
    """A finite slider range inside ``allowed`` (the parameter table's words) around ``value``."""
    if allowed.startswith("-1 or +1"):
        return -1.0, 1.0
    if allowed.startswith("> 0"):
        return value / _SPAN, value * _SPAN
    if allowed.startswith(">= 0"):
        return 0.0, (value * _SPAN if value > 0 else 1.0)
    m = _BOUNDED.match(allowed)
    if m is None:
        raise ValueError(f"no slider range for allowed range {allowed!r}")
    lo, hi = float(m["lo"]), float(m["hi"])
    inset = (hi - lo) / 200
    return (lo + inset if m["lop"] == "<" else lo), (hi - inset if m["hip"] == "<" else hi)


def slider_specs(b: Brake, base: Brake | None = None) -> dict[str, SliderSpec]:
    """A slider for each of :data:`MAIN_SLIDERS` and :data:`OTHER_SLIDERS`.

    Parameters
    ----------
    b : Brake
        The brake whose values the sliders show (``b.undamped``: before the damping
        scale, which has its own slider).
    base : Brake, optional
        The brake the ranges are built around (default ``b``): a parameter with
        allowed range > 0 runs from a quarter to four times its value there, one
        >= 0 from 0 to four times, a bounded one over its range; the damping scale
        from 0.01 to 2. Each range is widened to hold the current value.

    Returns
    -------
    dict
        Name -> :class:`SliderSpec`, main sliders first.
    """
    base = b if base is None else base
    specs = {}
    for name in MAIN_SLIDERS + OTHER_SLIDERS:
        if name == DAMPING:
            lo, hi, value, allowed, title = 0.01, 2.0, b.scale, "> 0", "damping scale (c_a and c_b x S)"
        else:
            fld = FIELDS.get(name) or FIELDS[name.removesuffix("_deg")]
            allowed = EXTRA_NAMES.get(name) or fld.allowed
            value = float(getattr(b.undamped, name))
            lo, hi = _range(allowed, float(getattr(base.undamped, name)))
            unit = "deg" if name.endswith("_deg") else fld.unit
            title = f"{fld.symbol} ({unit})" if unit != "1" else fld.symbol
            if name in ("c_a", "c_b"):
                title += " before the damping scale"
        lo, hi = min(lo, value), max(hi, value)
        step = 2.0 if allowed.startswith("-1 or +1") else float(f"{(hi - lo) / _STEPS:.2g}")
        specs[name] = SliderSpec(name=name, title=title, start=lo, end=hi, step=step, value=value,
                                 allowed=allowed)
    return specs
