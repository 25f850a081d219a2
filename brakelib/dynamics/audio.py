"""Any sampled signal as sound: fades, normalisation, 16-bit WAV, data-URI players,
dominant frequency and spectrogram.

Nothing here knows about brakes (:mod:`brakelib.model.sound` turns a brake's
simulation into an :class:`Audio`); nothing here imports matplotlib, so the library
makes sound without the book (the spectrogram's figure is
:func:`brakelib.book.plotting.squeal_spectrogram`).

- :func:`render`: a signal (any physical unit) faded in and out with a raised cosine
  and scaled so that its peak is :data:`PEAK` (0.9) of full scale, or by a fixed gain;
  returns float32 samples in [-1, 1] and the physical value of full scale;
- :func:`write_wav`, :func:`wav_bytes`: 16-bit PCM mono WAV (``scipy.io.wavfile``);
- :func:`wav_data_uri`, :func:`audio_html`: a ``data:audio/wav;base64,...`` URI and an
  HTML ``<audio controls>`` element with a caption. On a static page (a book opened
  from files, with no server) only a player whose source is a data URI plays;
- :func:`dominant_frequency`: the peak of the Welch power spectrum, refined by a
  parabola through the log powers of the three bins around it;
- :func:`spectrogram`: ``scipy.signal.spectrogram`` in dB.
"""
from __future__ import annotations

import base64
import html
import io
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Audio", "Spectrogram", "render", "fade_in_out", "check_sample_rate", "check_duration", "check_fade",
           "check_gain", "write_wav", "wav_bytes", "wav_data_uri", "audio_html", "dominant_frequency", "spectrogram",
           "PEAK", "MIN_SAMPLE_RATE", "MAX_SAMPLE_RATE", "MAX_SECONDS"]

#: Peak of a peak-normalised signal, as a fraction of full scale (headroom for the
#: 16-bit rounding and for players that resample).
PEAK = 0.9
#: The sample rates accepted, Hz (8 kHz telephone quality to 192 kHz studio).
MIN_SAMPLE_RATE, MAX_SAMPLE_RATE = 8000, 192000
#: The longest sound made, s (a data-URI player of 60 s at 44.1 kHz is 7 MB of text).
MAX_SECONDS = 60.0


@dataclass(frozen=True)
class Audio:
    """A mono sound: ``samples`` float32 in [-1, 1] (1 = full scale) at
    ``sample_rate`` Hz."""

    samples: np.ndarray
    sample_rate: int

    @property
    def duration(self) -> float:
        """Length, s."""
        return self.samples.size / self.sample_rate


@dataclass(frozen=True)
class Spectrogram:
    """``Sxx`` (shape (f.size, t.size)): power spectral density of the samples in dB
    re 1 (full scale)^2/Hz, floored at :attr:`floor_db` below its maximum; ``f`` in
    Hz, ``t`` the segment centres in s of the sound; ``nperseg`` samples per Hann
    segment (3/4 overlap)."""

    f: np.ndarray
    t: np.ndarray
    Sxx: np.ndarray
    nperseg: int
    sample_rate: int
    floor_db: float


def check_sample_rate(sample_rate) -> int:
    """``sample_rate`` as an int in [:data:`MIN_SAMPLE_RATE`, :data:`MAX_SAMPLE_RATE`]
    Hz, else a ValueError naming it."""
    rule = f"must be an integer in [{MIN_SAMPLE_RATE}, {MAX_SAMPLE_RATE}] (Hz)"
    if isinstance(sample_rate, bool):
        raise ValueError(f"sample_rate={sample_rate!r}: {rule}")
    try:
        v = float(sample_rate)
    except (TypeError, ValueError):
        raise ValueError(f"sample_rate={sample_rate!r}: {rule}") from None
    if not (math.isfinite(v) and v == int(v) and MIN_SAMPLE_RATE <= v <= MAX_SAMPLE_RATE):
        raise ValueError(f"sample_rate={sample_rate!r}: {rule}")
    return int(v)


def check_duration(duration, name: str = "duration") -> float:
    """``duration`` (s of sound) in (0, :data:`MAX_SECONDS`], else a ValueError naming it."""
    try:
        v = float(duration)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={duration!r}: must be a number > 0 and <= {MAX_SECONDS:g} (s of audio)") from None
    if not (math.isfinite(v) and 0 < v <= MAX_SECONDS):
        raise ValueError(f"{name}={duration!r}: must be > 0 and <= {MAX_SECONDS:g} (s of audio)")
    return v


def check_fade(fade, duration: float) -> float:
    """``fade`` (s) >= 0 with two fades shorter than ``duration``, else a ValueError."""
    try:
        v = float(fade)
    except (TypeError, ValueError):
        raise ValueError(f"fade={fade!r}: must be a number >= 0 (s)") from None
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"fade={fade!r}: must be >= 0 (s)")
    if 2 * v >= duration:
        raise ValueError(f"fade={fade!r}: the fade-in and fade-out (2 x {v:g} s) must be shorter than the "
                         f"duration {duration:g} s")
    return v


def check_gain(gain):
    """``"peak"`` or a finite number > 0 (a float), else a ValueError naming ``gain``."""
    rule = "must be 'peak' or a finite number > 0 (the signal's unit per full scale)"
    if isinstance(gain, str):
        if gain != "peak":
            raise ValueError(f"gain={gain!r}: {rule}")
        return gain
    try:
        v = float(gain)
    except (TypeError, ValueError):
        raise ValueError(f"gain={gain!r}: {rule}") from None
    if isinstance(gain, bool) or not (math.isfinite(v) and v > 0):
        raise ValueError(f"gain={gain!r}: {rule}")
    return v


def fade_in_out(x: np.ndarray, sample_rate: float, fade: float) -> np.ndarray:
    """``x`` times a raised-cosine ramp of ``fade`` seconds at each end.

    The first and last samples are 0, so the sound starts and stops without a click.

    Parameters
    ----------
    x : array_like, shape (N,)
        The samples, any unit.
    sample_rate : float
        Samples per second, Hz.
    fade : float
        Length of each ramp, s (at most half the signal is ramped at each end).

    Returns
    -------
    ndarray, shape (N,)
        A faded float64 copy of ``x``.
    """
    x = np.array(x, dtype=float)
    n = min(int(round(fade * sample_rate)), x.size // 2)
    if n > 0:
        ramp = 0.5 * (1.0 - np.cos(np.pi * np.arange(n) / n))  # 0 at the first sample, rising to 1
        x[:n] *= ramp
        x[x.size - n:] *= ramp[::-1]
    return x


def render(signal, sample_rate, *, fade: float = 0.01, gain="peak", name: str = "signal") -> tuple[np.ndarray, float]:
    """Samples for a sound from a physical ``signal`` sampled at ``sample_rate`` Hz.

    The signal is faded in and out (:func:`fade_in_out`, ``fade`` s), then divided by
    the full-scale value: with ``gain="peak"`` the faded peak |x| / :data:`PEAK`, so
    the sound peaks at 0.9 of full scale; with a number, that value (in the signal's
    unit per full scale, e.g. 0.5 for 1.0 = 0.5 m/s), so that sounds made with one
    gain compare in loudness.

    Parameters
    ----------
    signal : array_like, shape (N,)
        The signal (N >= 2, finite), in any physical unit (e.g. m/s).
    sample_rate : int
        Its sampling rate, Hz (:func:`check_sample_rate`: an integer in
        [:data:`MIN_SAMPLE_RATE`, :data:`MAX_SAMPLE_RATE`]).
    fade : float
        Length of the fade-in and fade-out ramps, s (>= 0; at most half the signal is
        ramped at each end).
    gain : "peak" or float
        "peak": normalise the peak to :data:`PEAK` of full scale; a number > 0: the
        signal's value at full scale.
    name : str
        How error messages name the signal.

    Returns
    -------
    samples : ndarray of float32, shape (N,)
        The sound, in [-1, 1] (1 = full scale).
    full_scale : float
        The signal's value at full scale, in the signal's unit.

    Raises
    ------
    ValueError
        A signal that is not 1-D with >= 2 samples, non-finite or silent (all zero),
        a sample rate out of range, a negative or non-finite ``fade``, a bad ``gain``,
        or a fixed gain the signal would clip at.

    See Also
    --------
    brakelib.model.sound.squeal_audio : a brake's simulation as sound.
    write_wav, audio_html

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(8000) / 8000.0
    >>> samples, full = render(2.0 * np.sin(2 * np.pi * 440.0 * t), 8000)
    >>> samples.dtype, round(float(np.abs(samples).max()), 3), round(full, 3)
    (dtype('float32'), 0.9, 2.222)
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"{name}: must be a 1-D array of at least 2 samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name}: holds non-finite values (nan or inf): no sound can be made of it")
    sample_rate = check_sample_rate(sample_rate)
    fade = check_fade(fade, math.inf)  # fade_in_out ramps at most half the signal at each end
    gain = check_gain(gain)
    x = fade_in_out(x, sample_rate, fade)
    peak = float(np.max(np.abs(x)))
    if gain == "peak":
        if peak == 0.0:
            raise ValueError(f"{name}: is silent (zero everywhere): nothing to normalise")
        full = peak / PEAK
    else:
        full = gain
        if peak > full:
            raise ValueError(f"gain={gain!r}: the signal's peak {peak:.4g} exceeds full scale and would clip; "
                             f"use gain >= {peak:.4g} or gain='peak'")
    return np.clip(x / full, -1.0, 1.0).astype(np.float32), full


def _pcm16(audio) -> np.ndarray:
    s = np.asarray(audio.samples, dtype=float)
    if s.ndim != 1 or not np.all(np.isfinite(s)) or np.max(np.abs(s), initial=0.0) > 1.0:
        raise ValueError("audio.samples: must be a 1-D array of finite values in [-1, 1]")
    return np.round(s * 32767.0).astype(np.int16)


def wav_bytes(audio) -> bytes:
    """``audio`` as the bytes of a 16-bit PCM mono WAV file.

    Parameters
    ----------
    audio : Audio
        Anything with ``samples`` (1-D, finite, in [-1, 1]) and ``sample_rate`` (Hz).

    Returns
    -------
    bytes
        The WAV file.

    Raises
    ------
    ValueError
        Samples outside [-1, 1], not finite or not 1-D, or a sample rate out of
        range (:func:`check_sample_rate`).
    """
    from scipy.io import wavfile

    buf = io.BytesIO()
    wavfile.write(buf, check_sample_rate(audio.sample_rate), _pcm16(audio))
    return buf.getvalue()


def write_wav(audio, path) -> None:
    """Write ``audio`` to ``path`` as a 16-bit PCM mono WAV (the bytes of :func:`wav_bytes`).

    Parameters
    ----------
    audio : Audio
        Anything with ``samples`` in [-1, 1] and ``sample_rate`` (Hz).
    path : str or path-like
        The file to write (overwritten).

    Raises
    ------
    ValueError
        As :func:`wav_bytes`.
    """
    data = wav_bytes(audio)
    with open(path, "wb") as fh:
        fh.write(data)


def wav_data_uri(audio) -> str:
    """``data:audio/wav;base64,...``: the WAV of :func:`wav_bytes` as a URI.

    A browser plays it with no server and no file beside the page.

    Parameters
    ----------
    audio : Audio
        Anything with ``samples`` in [-1, 1] and ``sample_rate`` (Hz).

    Returns
    -------
    str
        The data URI.
    """
    return "data:audio/wav;base64," + base64.b64encode(wav_bytes(audio)).decode("ascii")


def audio_html(audio, caption: str) -> str:
    """An HTML player for a static page.

    ``<audio controls src="data:audio/wav;...">`` (the sound inside the page, so it
    plays offline) and below it ``caption`` (escaped), in a
    ``<figure class="brakelib-audio">``.

    Parameters
    ----------
    audio : Audio
        Anything with ``samples`` in [-1, 1] and ``sample_rate`` (Hz).
    caption : str
        The caption text (HTML-escaped).

    Returns
    -------
    str
        The HTML fragment.
    """
    return (f'<figure class="brakelib-audio">\n'
            f'<audio controls preload="metadata" src="{wav_data_uri(audio)}"></audio>\n'
            f'<figcaption>{html.escape(str(caption))}</figcaption>\n</figure>')


def _default_nperseg(sample_rate: float, n: int, resolution: float) -> int:
    """The power of 2 nearest ``sample_rate / resolution`` samples, at most ``n``."""
    k = max(int(round(math.log2(max(sample_rate / resolution, 2.0)))), 1)
    return int(min(2 ** k, n))


def dominant_frequency(x, sample_rate: float, *, nperseg: int | None = None) -> float:
    """The frequency (Hz) of the largest peak of the Welch power spectrum of ``x``
    (mean removed; Hann segments of ``nperseg`` samples, default the power of 2
    nearest ``sample_rate`` / 10 Hz, i.e. 4096 at 44.1 kHz, half overlap), refined by
    a parabola through the log powers of the three bins around the peak.

    Averaging segments sums the power of a line that a chaotic signal spreads over
    neighbouring bins of one long periodogram: on the real brake at 10% damping the
    single-periodogram peak jumps between lines at 2.79 and 3.24 kHz with the run
    (0.4 dB apart), while in the Welch spectrum the 2.79 kHz line leads by 5 dB.

    Parameters
    ----------
    x : array_like, shape (N,)
        The signal (N >= 8), any unit.
    sample_rate : float
        Its sampling rate, Hz.
    nperseg : int, optional
        Samples per Hann segment (at most N).

    Returns
    -------
    float
        The dominant frequency, Hz.

    Raises
    ------
    ValueError
        A constant signal, or one not 1-D of at least 8 samples.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(44100) / 44100.0
    >>> round(dominant_frequency(np.sin(2 * np.pi * 2790.0 * t), 44100))
    2790
    """
    from scipy import signal as _signal

    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 8:
        raise ValueError(f"dominant_frequency: need a 1-D signal of at least 8 samples, got shape {x.shape}")
    x = x - x.mean()
    if not np.any(x):
        raise ValueError("dominant_frequency: the signal is constant (no oscillation)")
    n = _default_nperseg(sample_rate, x.size, 10.0) if nperseg is None else int(min(nperseg, x.size))
    f, P = _signal.welch(x, fs=sample_rate, window="hann", nperseg=n)
    k = int(np.argmax(P[1:])) + 1
    if k >= P.size - 1:
        return float(f[k])
    a, b, c = np.log(P[k - 1:k + 2] + 1e-300)
    den = a - 2 * b + c
    shift = 0.5 * (a - c) / den if den != 0 else 0.0
    return float(f[k] + shift * (f[1] - f[0]))


def spectrogram(audio, *, nperseg: int | None = None, floor_db: float = 100.0) -> Spectrogram:
    """``scipy.signal.spectrogram`` of ``audio.samples``: Hann segments of ``nperseg``
    samples (default the power of 2 nearest ``sample_rate`` / 20 Hz: 2048 at 44.1 kHz,
    46 ms and 21.5 Hz per bin, which separates squeal lines a few tens of Hz apart and
    follows an onset over tens of ms), 3/4 overlap, power spectral density in dB re
    1 (full scale)^2/Hz, floored ``floor_db`` below the maximum.

    Parameters
    ----------
    audio : Audio
        Anything with ``samples`` and ``sample_rate`` (Hz).
    nperseg : int, optional
        Samples per Hann segment (>= 8, at most the number of samples).
    floor_db : float
        The floor, dB below the maximum.

    Returns
    -------
    Spectrogram
        ``f`` (Hz), ``t`` (s, segment centres), ``Sxx`` (dB, shape (f.size, t.size)),
        ``nperseg``, ``sample_rate``, ``floor_db``.

    Raises
    ------
    ValueError
        A sample rate out of range, fewer than 8 samples per segment, or a silent sound.

    See Also
    --------
    brakelib.book.plotting.squeal_spectrogram : its figure.
    """
    from scipy import signal as _signal

    fs = check_sample_rate(audio.sample_rate)
    x = np.asarray(audio.samples, dtype=float)
    n = _default_nperseg(fs, x.size, 20.0) if nperseg is None else int(min(nperseg, x.size))
    if n < 8:
        raise ValueError(f"spectrogram: nperseg={n}: need at least 8 samples per segment")
    f, t, S = _signal.spectrogram(x, fs=fs, window="hann", nperseg=n, noverlap=3 * n // 4, scaling="density",
                                  mode="psd")
    top = float(S.max())
    if top <= 0:
        raise ValueError("spectrogram: the sound is silent")
    db = 10.0 * np.log10(np.maximum(S, top * 10.0 ** (-floor_db / 10.0)))
    return Spectrogram(f=f, t=t, Sxx=db, nperseg=n, sample_rate=fs, floor_db=float(floor_db))
