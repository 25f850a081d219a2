"""The brake's squeal as sound: :func:`squeal_audio` and :class:`SquealAudio`.

Why here. Which quantity radiates, how the fundamental model's 0.7 Hz is made
audible and what SAE J2521 says about a frequency are statements about the brake
model, so they sit beside :func:`brakelib.model.equations.simulate`, whose dense
output makes the samples; the signal processing (fades, normalisation, WAV, data
URI, spectrum) is generic and lives in :mod:`brakelib.dynamics.audio`. Neither
imports the book (matplotlib), so a script or another tool can make the sound.

The radiating quantity. The sound a brake radiates comes from the out-of-plane
(normal to the disc face) vibration velocity of its surfaces: the acoustic power
of a vibrating plate is rho c sigma S <v_n^2>, proportional to the mean square of
the normal surface velocity. In the two-mode model that is the velocity of mode b,
dy_b/dt (``"v_b"``, m/s), the mode normal to the contact that the contact force
F_N drives; the sprag mode a moves obliquely, in the friction plane. ``quantity``
picks another state coordinate (``"v_a"``, ``"y_a"``, ``"y_b"``) to listen to it.

Sampling. The samples are the integrator's solution at the exact sample times:
:func:`~brakelib.model.equations.simulate` is called with ``t_out`` on the audio
grid in model time, t_model = t_transient + transpose n / sample_rate, and records
each by interpolation inside the step that contains it (DOPRI5: its 4th-order dense
output :func:`brakelib.dynamics.integrate.dopri_dense`; RK4: cubic Hermite). The
step sequence does not depend on the output times, so this is the same trajectory
as any other ``simulate`` of the same brake, method and step (a plain run sampled
at 200 kHz, say), not a decimated or re-interpolated record. With the brake's
tolerance rtol = 1e-6 the sample error is about 120 dB below the signal, under
16-bit quantisation (96 dB).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from brakelib.dynamics import audio as _audio
from brakelib.dynamics.solver import SolverOptions, take_options
from brakelib.model.params import Params

__all__ = ["SquealAudio", "squeal_audio", "auto_transpose", "in_j2521_band", "J2521_BAND", "J2521_NOTE",
           "QUANTITIES", "SILENCE", "DEFAULT_TRANSIENT_PERIODS"]

#: SAE J2521's squeal band, Hz (1.25 to 16 kHz; below it J2521 speaks of groan and moan).
J2521_BAND = (1250.0, 16000.0)
#: What the classification means.
J2521_NOTE = "a frequency classification only: the model gives no sound pressure level"
#: State coordinates one can listen to: (index in y, unit, description).
QUANTITIES = {
    "v_b": (3, "m/s", "out-of-plane velocity of mode b, dy_b/dt"),
    "v_a": (2, "m/s", "sprag mode velocity, dy_a/dt"),
    "y_b": (1, "m", "out-of-plane displacement of mode b"),
    "y_a": (0, "m", "sprag mode displacement"),
}
#: A signal whose peak after the transient is below SILENCE V (the sliding speed V in
#: m/s; SILENCE V / (2 pi f) in m for a displacement) is called silent: the brake
#: does not squeal. A squealing brake's velocities are a sizeable fraction of V
#: (real brake at 10% damping: peak v_b = 0.19 m/s).
SILENCE = 1e-6
#: Default transient before the sound starts, in squeal periods of the brake.
DEFAULT_TRANSIENT_PERIODS = 200
#: Audible range, Hz: a squeal inside it plays at real time.
AUDIBLE = (20.0, 20000.0)


def in_j2521_band(frequency: float | None) -> bool:
    """Whether ``frequency`` (Hz) lies in SAE J2521's squeal band 1.25-16 kHz
    (:data:`J2521_NOTE`: a frequency classification only)."""
    return frequency is not None and math.isfinite(frequency) and J2521_BAND[0] <= frequency <= J2521_BAND[1]


def auto_transpose(frequency: float, sample_rate: int = 44100) -> float:
    """The transposition factor for a squeal at ``frequency`` (Hz, the brake's):
    1 when it is audible (20 Hz to 20 kHz, and below the Nyquist frequency), else the
    power of 2 that puts it nearest 1 kHz, 2^round(log2(1000 / f)), which lands in
    [707, 1414] Hz inside [500, 2000] Hz. Powers of 2 shift by whole octaves, so the
    intervals between the squeal's lines (its harmonics and sidebands) sound as they
    are. The fundamental model's 0.697 Hz gets 1024 (714 Hz)."""
    if not (math.isfinite(frequency) and frequency > 0):
        raise ValueError(f"frequency={frequency!r}: must be > 0 (Hz) to choose a transposition")
    if AUDIBLE[0] <= frequency <= min(AUDIBLE[1], 0.45 * sample_rate):
        return 1.0
    return float(2.0 ** round(math.log2(1000.0 / frequency)))


@dataclass(frozen=True)
class SquealAudio(_audio.Audio):
    """A brake's squeal as sound (:func:`squeal_audio`).

    ``samples`` float32 in [-1, 1] at ``sample_rate`` Hz, ``duration`` s of sound;
    ``transpose``: the factor applied to every frequency (sound time = model time /
    transpose; 1 = real time); ``quantity`` the radiating quantity (``"v_b"``, the
    out-of-plane velocity of mode b, by default) in ``unit``; ``gain``: full scale in
    that unit (``gain_text``: "1.0 = 0.211 m/s"), ``gain_mode`` "peak" (peak at 0.9
    of full scale) or "fixed"; ``dominant_frequency`` (Hz) of the sound, from the
    Welch spectrum of the samples (:func:`brakelib.dynamics.audio.dominant_frequency`);
    ``squeal_frequency`` (Hz) of the model, the same peak in model time
    (dominant_frequency / transpose); ``linear_frequency`` the linear squeal
    frequency of eq. (13) (None with ``linear_frequency_reason`` where undefined);
    ``j2521_band``: whether ``squeal_frequency`` lies in SAE J2521's squeal band
    1.25-16 kHz, a frequency classification only (:data:`J2521_NOTE`: the model gives
    no sound pressure level); ``t_start`` and ``t_model`` (s): the model-time window
    sounded; ``method`` the integrator; ``brake`` the parameters' name.
    """

    transpose: float
    quantity: str
    unit: str
    gain: float
    gain_mode: str
    dominant_frequency: float
    squeal_frequency: float
    linear_frequency: float | None
    linear_frequency_reason: str | None
    j2521_band: bool
    t_start: float
    t_model: float
    method: str
    brake: str

    @property
    def gain_text(self) -> str:
        """The gain in words, e.g. ``1.0 = 0.2113 m/s``."""
        return f"1.0 = {self.gain:.4g} {self.unit}"

    @property
    def j2521_text(self) -> str:
        """The J2521 classification of the squeal frequency in words."""
        lo, hi = J2521_BAND
        where = "in" if self.j2521_band else ("below" if self.squeal_frequency < lo else "above")
        return (f"{where} SAE J2521's squeal band {lo / 1e3:g}-{hi / 1e3:g} kHz ({J2521_NOTE})")

    @property
    def transpose_text(self) -> str:
        """``real time`` or ``transposed x1024 (0.6914 Hz -> 708 Hz)``."""
        if self.transpose == 1:
            return "real time"
        return (f"transposed x{self.transpose:g} ({self.squeal_frequency:.4g} Hz -> {self.dominant_frequency:.4g} Hz; "
                f"{self.t_model:.4g} s of model time)")

    def caption(self) -> str:
        """One line for a player: brake, quantity, length, rate, transposition, gain,
        frequencies and the J2521 classification."""
        _, _, what = QUANTITIES[self.quantity]
        return (f"{self.brake}: {self.quantity} ({what}) from t = {self.t_start:.4g} s, {self.duration:g} s of sound "
                f"at {self.sample_rate} Hz, {self.transpose_text}; {self.gain_text} ({self.gain_mode}); dominant "
                f"{self.dominant_frequency:.5g} Hz; squeal frequency {self.squeal_frequency:.5g} Hz "
                f"{self.j2521_text}")


def _check_transpose(transpose) -> float:
    try:
        transpose = float(transpose)
    except (TypeError, ValueError):
        raise ValueError(f"transpose={transpose!r}: must be a number > 0 (the factor on every frequency)") from None
    if not (math.isfinite(transpose) and transpose > 0):
        raise ValueError(f"transpose={transpose!r}: must be a finite number > 0 (the factor on every frequency)")
    return transpose


def _radiating_signal(params: Params, quantity: str, t_out, t0: float, solver: SolverOptions, y0) -> np.ndarray:
    """``quantity`` of the simulated brake at the sample times ``t_out`` (model time, s),
    checked finite and audible; ``solver`` (its method set) and ``y0`` go to
    :func:`~brakelib.model.equations.simulate`, an adaptive run at the brake's
    tolerances where ``solver`` leaves them None."""
    from brakelib.model.equations import RTOL, default_atol, simulate, squeal_period

    if solver.method == "dopri5":
        rtol = RTOL if solver.rtol is None else solver.rtol
        solver = replace(solver, rtol=rtol, atol=default_atol(params, rtol) if solver.atol is None else solver.atol)
    try:
        sim = simulate(params, float(t_out[-1]), y0=y0, t_out=t_out, t_transient=t0, solver=solver)
    except RuntimeError as e:
        raise ValueError(f"the simulation did not stay finite, no sound can be made: {e}") from None
    index, unit, _ = QUANTITIES[quantity]
    x = sim.y[:, index]
    if not np.all(np.isfinite(x)):
        raise ValueError(f"the simulation of {params.name} is not finite (nan or inf in {quantity}): no sound")
    level = SILENCE * params.V if unit == "m/s" else SILENCE * params.V * squeal_period(params) / (2 * math.pi)
    peak = float(np.max(np.abs(x)))
    if peak <= level:
        raise ValueError(f"{quantity} is silent after the transient (peak {peak:.3g} {unit} <= {level:.3g} {unit}, "
                         f"{SILENCE:g} of the sliding speed V): the brake does not squeal at these parameters "
                         f"(mu_s = {params.mu_s:g})")
    return x


def squeal_audio(params: Params, duration: float, *, sample_rate: int = 44100, transpose: float | None = None,
                 quantity: str = "v_b", t_transient=None, solver: SolverOptions | None = None,
                 **options) -> SquealAudio:
    """The squeal of the brake ``params`` as ``duration`` seconds of sound.

    ``transpose`` (default :func:`auto_transpose` of the brake's linear squeal
    frequency 1/:func:`~brakelib.model.equations.squeal_period`: 1 for the real
    brake's 2.86 kHz, 1024 for the fundamental model's 0.697 Hz) multiplies every
    frequency: the sound covers ``duration * transpose`` s of model time from
    ``t_transient`` (s of model time, or :class:`brakelib.dynamics.system.Periods`;
    default 200 squeal periods, after which the squeal has grown to its attractor).
    ``quantity`` is the radiating quantity, the out-of-plane velocity of mode b
    ``"v_b"`` by default (module docstring: why); ``gain`` "peak" normalises the
    faded sound to 0.9 of full scale, a number fixes full scale in the quantity's
    unit; ``fade`` s of raised-cosine fade at each end. The trajectory is
    :func:`~brakelib.model.equations.simulate` with the ``solver`` record (a
    :class:`~brakelib.dynamics.solver.SolverOptions`: default adaptive "dopri5" at
    the brake's tolerances :data:`~brakelib.model.equations.RTOL` and
    :func:`~brakelib.model.equations.default_atol`; "rk4" with step ``dt``) from
    ``y0`` (default Table 1's start), sampled at the sound's sample times.

    Parameters
    ----------
    params : Params
        The brake.
    duration : float
        Seconds of sound, in (0, 60].
    sample_rate : int
        Hz, in [8000, 192000].
    transpose : float, optional
        The factor on every frequency (default :func:`auto_transpose`).
    quantity : str
        The radiating quantity, one of :data:`QUANTITIES`.
    t_transient : float or Periods, optional
        Model time before the sound starts (default 200 squeal periods).
    solver : SolverOptions, optional
        The integrator's settings (see above).
    **options
        Shortcuts: ``method``, ``dt``, ``rtol``, ``atol``, ``min_step`` (fields of
        ``solver``); and ``fade`` (s of fade at each end, default 0.01), ``gain``
        ("peak" or full scale in the quantity's unit), ``y0`` (start state).

    Returns
    -------
    SquealAudio
        The samples, their frequencies and the settings.

    Raises
    ------
    ValueError
        Naming the input for: ``sample_rate`` outside [8000, 192000] Hz,
        ``duration`` <= 0 or above 60 s of sound, ``transpose`` <= 0, an unknown
        ``quantity``, a bad ``fade`` or ``gain``, a divergent or non-finite
        simulation, a silent brake (the quantity below :data:`SILENCE` V after the
        transient: the brake does not squeal at these parameters), or a field
        given both in ``solver`` and as a shortcut.
    TypeError
        An unknown keyword (``max_steps`` too).
    """
    from brakelib.dynamics import budget
    from brakelib.dynamics.system import Periods
    from brakelib.model.equations import SIMULATE_FIELDS, squeal_period

    solver, kw = take_options("squeal_audio", options, solver, plain={"fade": 0.01, "gain": "peak", "y0": None},
                              solver_fields=SIMULATE_FIELDS)
    solver = replace(solver, method=solver.method or "dopri5")
    fade, gain = kw["fade"], kw["gain"]
    fs = _audio.check_sample_rate(sample_rate)
    duration = _audio.check_duration(duration)
    fade = _audio.check_fade(fade, duration)
    gain = _audio.check_gain(gain)
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity={quantity!r}: must be one of {', '.join(QUANTITIES)}")
    period = squeal_period(params)
    transpose = auto_transpose(1.0 / period, fs) if transpose is None else _check_transpose(transpose)
    if t_transient is None:
        t_transient = Periods(DEFAULT_TRANSIENT_PERIODS)
    t0 = params.as_system().seconds(t_transient, name="t_transient")
    n = int(round(duration * fs))
    if n < 16:
        raise ValueError(f"duration={duration!r}: gives {n} samples at {fs} Hz; need at least 16")
    budget.check_samples(n, 8, name="duration * sample_rate")
    t_out = t0 + transpose * np.arange(n) / fs
    if not np.all(np.diff(t_out) > 0):
        raise ValueError(f"transpose={transpose!r}: too small: the sample times do not advance in model time "
                         f"from t_transient={t0:g} s")
    x = _radiating_signal(params, quantity, t_out, t0, solver, kw["y0"])
    unit = QUANTITIES[quantity][1]
    samples, full = _audio.render(x, fs, fade=fade, gain=gain, name=quantity)
    dom = _audio.dominant_frequency(samples, fs)
    squeal = dom / transpose
    from brakelib.model.stability import squeal_frequency

    lin, why = squeal_frequency(params)
    return SquealAudio(samples=samples, sample_rate=fs, transpose=float(transpose), quantity=quantity, unit=unit,
                       gain=full, gain_mode="peak" if isinstance(gain, str) else "fixed", dominant_frequency=dom,
                       squeal_frequency=squeal, linear_frequency=lin, linear_frequency_reason=why,
                       j2521_band=in_j2521_band(squeal), t_start=t0, t_model=float(duration * transpose),
                       method=solver.method, brake=params.name)
