"""``brakelib simulate``, ``lyapunov``, ``poincare``, ``bifurcation`` and ``onset``.

Each command validates its options (:mod:`brakelib.cli.validate`) and estimates its
work (:mod:`brakelib.dynamics.budget`) before integrating; simulate, lyapunov,
poincare and bifurcation also write ``--csv FILE`` and draw ``--plot FILE.png``
(with :mod:`brakelib.book.plotting`).
"""
from __future__ import annotations

import argparse
import csv
import math
import warnings

import numpy as np

from brakelib.dynamics import budget
from brakelib.dynamics import lyapunov as lyap
from brakelib.dynamics.system import Periods
from . import ComputationError, UsageError, add_file_options, add_param_options, emit, fmt, params_from_args
from .validate import SWEEPABLE, check_output_path, integer, number

#: Numbers per output sample as JSON text (9 series of ~24 characters): the size
#: bound of :func:`brakelib.dynamics.budget.check_samples` is applied to the text.
_JSON_WIDTH = 9 * 3
#: Upper bound of the section points, sweep steps and onset evaluations one
#: command may ask for (each one integrates at least a natural period).
MAX_COUNT = 10**7


def horizon(option: str, *, lo_open: bool = False):
    """An argparse ``type`` for a horizon: seconds ("300") or a count of the brake's
    squeal periods ("200p"), returned as a float or a
    :class:`brakelib.dynamics.system.Periods`."""
    secs = number(option, lo=0, lo_open=lo_open, unit="s")
    count = number(option, lo=0, lo_open=lo_open, unit="squeal periods")

    def parse(text: str):
        t = text.strip().lower()
        for suffix in ("periods", "period", "p"):
            if t.endswith(suffix) and t[:-len(suffix)].strip():
                return Periods(count(t[:-len(suffix)].strip()))
        return secs(text)

    parse.__name__ = option
    return parse


def _seconds(prm, args, *names) -> float:
    """Turn the Periods among ``args.<names>`` into seconds of this brake (in place);
    returns the brake's squeal period, s."""
    sys_ = prm.as_system()
    for name in names:
        v = getattr(args, name)
        if isinstance(v, Periods):
            setattr(args, name, sys_.seconds(v))
    return float(sys_.time_scale)


def _announce(command: str, prm, span: float, period: float, steps, method: str) -> None:
    """Before a long run (over 100 squeal periods) say on stderr what it will do;
    ``steps()`` estimates the step count (only called for a long run)."""
    import sys

    if span > 100 * period:
        print(f"{command}: {span:.6g} s of model time = {span / period:.4g} squeal periods (T = {period:.4g} s); "
              f"expected ~{steps():.3g} {method} steps", file=sys.stderr)


def _expected_steps(prm, span: float, dt: float, method: str, n_vectors: int | None, rtol) -> float:
    """RK4: span / dt. Adaptive: extrapolated from a probe of 5 squeal periods."""
    if method == "rk4":
        return span / dt
    from brakelib.dynamics.lyapunov import lyapunov_spectrum

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        probe = lyapunov_spectrum(prm, 0.0, Periods(5), n_vectors=n_vectors, rtol=rtol)
    return probe.steps / probe.t_total * span


def _progress(args) -> bool:
    import sys

    return sys.stderr.isatty() if args.progress is None else args.progress


def _run(fn, *a, **k):
    """Call the library; its RuntimeError (a divergent integration) is an input error
    (:func:`brakelib.cli.main` adds the parameters the user changed)."""
    try:
        return fn(*a, **k)
    except RuntimeError as e:
        raise ComputationError(str(e)) from None


def _default_dt(prm, dt):
    from brakelib.model.equations import default_dt

    return default_dt(prm) if dt is None else dt


def _check_horizon(prm, dt: float, t_span: float, *, option: str, user_dt: bool, per_step: int = 1,
                   rk4: bool = True) -> None:
    """Refuse a step that does not advance time or a horizon beyond the step bound
    (naming --dt if the user gave it, else the horizon); warn for a fixed step above
    the RK4 stability limit of the stick zone."""
    from brakelib.model.equations import stick_rate

    checks = [lambda: budget.check_step(dt, t_span, name="--dt")]
    if rk4:
        checks.append(lambda: budget.check_steps(t_span, dt, name=option, per_step=per_step))
    for check in checks if user_dt else checks[::-1]:
        check()
    if rk4:
        budget.stability_warning(dt, stick_rate(prm), name="--dt", stacklevel=2)


def _fastest_period(prm) -> float:
    """Shortest modal period bound 2 pi / sqrt(max((k_a + k_H)/m_a, (k_b + k_H)/m_b)), s."""
    w2 = max((prm.k_a + prm.k_H) / prm.m_a, (prm.k_b + prm.k_H) / prm.m_b)
    return 2 * math.pi / math.sqrt(w2)


def oscillation(t: np.ndarray, v: np.ndarray, fastest_period: float) -> tuple[float | None, str | None]:
    """Dominant frequency (Hz) of the evenly sampled signal ``v(t)`` over the second
    half of the record: the peak of its Hann-windowed, 8 times zero-padded spectrum,
    refined by a parabola through the log magnitudes of the three bins around it. None with a reason when the samples are
    coarser than a quarter of ``fastest_period`` (s; the peak could be an alias),
    the signal is constant, or the half-record holds fewer than 3 periods."""
    if t.size < 8:
        return None, "fewer than 8 samples"
    spacing = (t[-1] - t[0]) / (t.size - 1)
    if spacing > fastest_period / 4:
        need = int(math.ceil(4 * (t[-1] - t[0]) / fastest_period)) + 1
        return None, (f"samples {spacing:.3g} s apart, coarser than a quarter of the fastest modal period "
                      f"{fastest_period:.3g} s; use --n-out >= {need} or a shorter record")
    s = v[t >= t[0] + 0.5 * (t[-1] - t[0])]
    s = s - s.mean()
    if not np.any(s):
        return None, "no oscillation (constant signal)"
    pad = 8  # zero-padding: bins 1/8 of the resolution 1/T apart
    X = np.abs(np.fft.rfft(s * np.hanning(s.size), n=pad * s.size))
    k = int(np.argmax(X[1:])) + 1
    if k < 3 * pad or k >= X.size - 1:
        return None, "fewer than 3 periods in the second half of the record (lengthen --t-end)"
    a, b, c = np.log(X[k - 1:k + 2] + 1e-300)
    shift = 0.5 * (a - c) / (a - 2 * b + c) if a - 2 * b + c != 0 else 0.0
    return float((k + shift) / (pad * s.size * spacing)), None


def _write_csv(path: str | None, header: list[str], rows) -> None:
    """Rows of numbers (or text) as CSV; a non-finite number is an empty field."""
    if path is None:
        return
    try:
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for row in rows:
                w.writerow(["" if isinstance(x, float) and not math.isfinite(x) else
                            (repr(float(x)) if isinstance(x, (float, np.floating)) else x) for x in row])
    except OSError as e:
        raise UsageError(f"--csv {path}: {e.strerror or e}") from None


def _save_plot(path: str | None, draw) -> None:
    """Draw with :mod:`brakelib.book.plotting` (``draw(plotting) -> figure``) into ``path``."""
    if path is None:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brakelib.book import plotting

    plotting.use_style()
    fig = draw(plotting)
    try:
        fig.savefig(path, bbox_inches="tight")
    except OSError as e:
        raise UsageError(f"--plot {path}: {e.strerror or e}") from None
    finally:
        plt.close(fig)


def _wav_opts(p):
    """simulate's --wav FILE.wav and its --audio-seconds, --sample-rate, --transpose."""
    from brakelib.dynamics.audio import MAX_SAMPLE_RATE, MAX_SECONDS, MIN_SAMPLE_RATE

    p.add_argument("--wav", metavar="FILE.wav", help="also write the squeal after --t-transient as sound: a 16-bit "
                   "mono WAV of v_b (the out-of-plane velocity of mode b) from the integrator's dense output, "
                   "faded in and out, peak at 0.9 of full scale; default: none")
    p.add_argument("--audio-seconds", type=number("--audio-seconds", lo=0, lo_open=True, hi=MAX_SECONDS, unit="s"),
                   default=None, help="length of the sound, s (default: the run after --t-transient, divided by "
                   "the transposition; may go past --t-end)")
    p.add_argument("--sample-rate", type=integer("--sample-rate", lo=MIN_SAMPLE_RATE, hi=MAX_SAMPLE_RATE),
                   default=None, help="sample rate of the sound, Hz (default: 44100)")
    p.add_argument("--transpose", type=number("--transpose", lo=0, lo_open=True), default=None,
                   help="factor on every frequency (sound time = model time / factor; default: 1 for an audible "
                        "squeal, else the power of 2 that puts it nearest 1 kHz, e.g. 1024 for the fundamental model)")


def _wav_checks(args) -> None:
    """Before any work: --wav's path, and no sound option without --wav."""
    if args.wav is None:
        given = [o for o, v in (("--audio-seconds", args.audio_seconds), ("--sample-rate", args.sample_rate),
                                ("--transpose", args.transpose)) if v is not None]
        if given:
            raise UsageError(f"{'/'.join(given)}: only used with --wav FILE.wav (the sound); add --wav or drop them")
        return
    check_output_path("--wav", args.wav, (".wav",))
    if args.wav in [x for x in (args.output, args.csv, args.plot) if x]:
        raise UsageError(f"--wav {args.wav}: the same file is also named by -o/--csv/--plot")


def _wav_plan(args, prm, dt: float) -> tuple[int, float, float]:
    """Before the run: the sound's (sample rate, transposition, seconds), refusing a
    default length above the bound and, for rk4, a horizon beyond the step bound."""
    from brakelib.dynamics.audio import MAX_SECONDS
    from brakelib.model.equations import squeal_period
    from brakelib.model.sound import auto_transpose

    rate = 44100 if args.sample_rate is None else args.sample_rate
    factor = auto_transpose(1.0 / squeal_period(prm), rate) if args.transpose is None else args.transpose
    seconds = args.audio_seconds
    if seconds is None:
        seconds = (args.t_end - args.t_transient) / factor
        if seconds > MAX_SECONDS:
            raise UsageError(f"--audio-seconds: the run after --t-transient is {seconds:.4g} s of sound at "
                             f"transposition x{factor:g}, above the bound of {MAX_SECONDS:g} s; give "
                             f"--audio-seconds <= {MAX_SECONDS:g}")
    if seconds * rate < 16:
        raise UsageError(f"--audio-seconds: {seconds:.4g} s of sound is {seconds * rate:.3g} samples at {rate} Hz; "
                         "need at least 16 (give a longer --audio-seconds or --t-end)")
    if args.method == "rk4":
        _check_horizon(prm, dt, args.t_transient + seconds * factor, option="--audio-seconds",
                       user_dt=args.dt is not None)
    return rate, factor, seconds


def _squeal_wav(args, prm, dt: float, plan: tuple[int, float, float]) -> dict:
    """Write --wav: the same brake, method and step as the run, sounded from
    --t-transient (:func:`brakelib.model.sound.squeal_audio`); returns its summary."""
    from brakelib.dynamics.audio import write_wav
    from brakelib.model.sound import squeal_audio

    rate, factor, seconds = plan
    tol = {}
    if args.method == "dopri5":  # the run's tolerances (simulate's defaults), so the sound is the run's trajectory
        from brakelib.model.equations import SIMULATE_ATOL, SIMULATE_RTOL

        tol = {"rtol": SIMULATE_RTOL, "atol": SIMULATE_ATOL}
    try:
        snd = _run(squeal_audio, prm, seconds, sample_rate=rate, transpose=factor, t_transient=args.t_transient,
                   method=args.method, dt=dt, fade=min(0.01, seconds / 4), **tol)
    except ValueError as e:
        raise ComputationError(f"--wav {args.wav}: {e}") from None
    try:
        write_wav(snd, args.wav)
    except OSError as e:
        raise UsageError(f"--wav {args.wav}: {e.strerror or e}") from None
    return {"file": args.wav, "seconds": snd.duration, "sample_rate": snd.sample_rate, "transpose": snd.transpose,
            "quantity": snd.quantity, "gain": snd.gain, "gain_unit": f"{snd.unit} per full scale",
            "dominant_frequency_hz": snd.dominant_frequency, "squeal_frequency_hz": snd.squeal_frequency,
            "j2521_band": snd.j2521_band, "j2521": snd.j2521_text,
            "line": (f"wav: {args.wav}, {snd.duration:g} s at {snd.sample_rate} Hz, {snd.transpose_text}, dominant "
                     f"{snd.dominant_frequency:.5g} Hz; squeal {snd.squeal_frequency:.5g} Hz {snd.j2521_text}; "
                     f"{snd.quantity}, {snd.gain_text}")}


def _simulate(args):
    from brakelib.model.equations import simulate
    from brakelib.model.limit_cycle import simulated_amplitude

    _wav_checks(args)
    prm = params_from_args(args)
    if not args.t_transient < args.t_end:
        raise UsageError(f"--t-transient={args.t_transient:g}: must be < --t-end={args.t_end:g} (s)")
    dt = _default_dt(prm, args.dt)
    _check_horizon(prm, dt, args.t_end, option="--t-end", user_dt=args.dt is not None, rk4=args.method == "rk4")
    budget.check_samples(args.n_out, _JSON_WIDTH, name="--n-out")
    plan = None if args.wav is None else _wav_plan(args, prm, dt)
    sim = _run(simulate, prm, args.t_end, dt=dt, method=args.method, n_out=args.n_out,
               t_transient=args.t_transient)
    freq, freq_reason = oscillation(sim.t, sim.v_a, _fastest_period(prm))
    amp = simulated_amplitude(sim)
    tail = sim.t >= sim.t[-1] - amp.window
    y_amp = 0.5 * float(np.ptp(sim.y[tail, 0]))
    separated = float(np.mean(sim.contact_force <= 0)) if prm.unilateral else 0.0
    if sim.tensile_fraction > 0 and not prm.unilateral:
        warnings.warn(f"the contact force N + F_N goes tensile (min {sim.min_contact_force:.4g} N, "
                      f"{100 * sim.tensile_fraction:.3g}% of the samples): the bilateral model holds the pad on "
                      "the disc; --set unilateral=true lets it separate", RuntimeWarning)
    payload = {"t": sim.t, "y_a": sim.y[:, 0], "y_b": sim.y[:, 1], "v_a": sim.y[:, 2], "v_b": sim.y[:, 3],
               "zeta": sim.zeta, "mu": sim.mu, "contact_force": sim.contact_force, "steps": sim.steps, "dt": sim.dt,
               "method": sim.method, "squeal_frequency_hz": freq, "squeal_frequency_hz_reason": freq_reason,
               "velocity_amplitude": amp.velocity_amplitude, "displacement_amplitude": y_amp,
               "amplitude_window": amp.window, "min_contact_force": sim.min_contact_force,
               "tensile_fraction": sim.tensile_fraction, "separated_fraction": separated,
               "negative_sliding_fraction": sim.negative_sliding_fraction, "brake": args.brake,
               "params": prm.as_dict()}
    _write_csv(args.csv, ["t", "y_a", "y_b", "v_a", "v_b", "zeta", "mu", "contact_force"],
               np.column_stack([sim.t, sim.y, sim.zeta, sim.mu, sim.contact_force]).tolist())
    _save_plot(args.plot, lambda pl: pl.time_histories([sim], [f"{args.brake}, mu_s = {prm.mu_s:g}"]))
    if args.wav is not None:
        payload["wav"] = _squeal_wav(args, prm, dt, plan)

    def text():
        f = f"{freq:.6g} Hz" if freq is not None else f"undefined ({freq_reason})"
        lines = [f"brake: {args.brake}   mu_s = {prm.mu_s:g}",
                 f"{sim.method}: {sim.steps} steps, dt = {sim.dt:.4g} s, to t = {args.t_end:g} s; "
                 f"{sim.t.size} samples from t = {args.t_transient:g} s",
                 f"squeal frequency {f} (dominant, spectral peak of dy_a/dt over the second half)",
                 f"squeal amplitude {amp.velocity_amplitude:.4g} m/s sprag velocity, {y_amp:.4g} m displacement "
                 f"(half peak-to-peak over the last {amp.window:.4g} s)",
                 f"v_a range [{sim.y[:, 2].min():.4g}, {sim.y[:, 2].max():.4g}] m/s, negative sliding fraction "
                 f"{sim.negative_sliding_fraction:.3g}, min contact force {sim.min_contact_force:.4g} N"]
        if prm.unilateral:
            lines.append(f"pad separated from the disc in {100 * separated:.3g}% of the samples (unilateral contact)")
        if args.wav is not None:
            lines.append(payload["wav"]["line"])
        return "\n".join(lines)

    emit(args, payload, text)


def _lyapunov(args):
    from brakelib.dynamics.lyapunov import lyapunov_spectrum

    prm = params_from_args(args)
    period = _seconds(prm, args, "t_transient", "t_total")
    dt = _default_dt(prm, args.dt)
    method = args.method or ("rk4" if args.dt is not None else "dopri5")
    _check_horizon(prm, dt, args.t_transient + args.t_total, option="--t-transient + --t-total",
                   user_dt=args.dt is not None, per_step=5)
    steps = args.t_total / dt
    if args.renorm_every * args.n_blocks > steps:
        raise UsageError(f"--n-blocks={args.n_blocks} blocks of --renorm-every={args.renorm_every} steps need "
                         f"{args.renorm_every * args.n_blocks} steps, more than the {int(steps)} steps of --t-total="
                         f"{args.t_total:g} s with dt={dt:.3g} s; lengthen --t-total or lower them")
    span = args.t_transient + args.t_total
    _announce("lyapunov", prm, span, period, lambda: _expected_steps(prm, span, dt, method, None, args.rtol), method)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not converged")  # said in the output instead
        r = _run(lyapunov_spectrum, prm, t_transient=args.t_transient, t_total=args.t_total,
                 dt=dt if method == "rk4" else None, method=method, rtol=args.rtol, check=args.check,
                 renorm_every=args.renorm_every, n_blocks=args.n_blocks, progress=_progress(args))
    payload = {**r.as_dict(), "lambda1": r.lambda1, "brake": args.brake, "params": prm.as_dict()}
    n = r.exponents.size
    _write_csv(args.csv, ["time"] + [f"lambda_{i + 1}" for i in range(n)],
               np.column_stack([r.running_times, r.running]).tolist())
    _save_plot(args.plot, lambda pl: pl.lyapunov_convergence([r], [f"{args.brake}, mu_s = {prm.mu_s:g}"]))

    def text():
        lam = " ".join(fmt(x) for x in r.exponents)
        err = " ".join(fmt(x, ".2g") for x in r.stderr)
        return (f"brake: {args.brake}   mu_s = {prm.mu_s:g}\n"
                f"Lyapunov spectrum (1/s): [{lam}]  +- [{err}]\n"
                f"bits/s: [{' '.join(fmt(x) for x in r.exponents_bits)}]\n"
                f"Kaplan-Yorke dimension {fmt(r.kaplan_yorke_dimension, '.4g')}; sum {fmt(float(r.exponents.sum()))} "
                f"vs mean trace {fmt(r.trace_mean)}\n"
                f"chaotic: {r.chaotic} (lambda_1 {fmt(r.lambda1)} against threshold {fmt(r.chaos_threshold)}; "
                f"sustained over the second half: {r.sustained})\n" + _convergence_line(r))

    emit(args, payload, text)


def _convergence_line(r) -> str:
    """The convergence check's verdict in words (or why there is none)."""
    if r.convergence is None:
        return "converged: not checked (--no-check)"
    return f"converged: {r.converged}: {r.convergence.text()}"


def _section_budget(prm, args, dt: float, count: int = 1) -> None:
    """Work of ``count`` sections of n_points crossings: the library caps each at
    20 natural periods per point after the transient."""
    from brakelib.model.equations import natural_period

    budget.check_samples(args.n_points, 5, name="--n-points")
    span = args.t_transient + 20.0 * natural_period(prm) * args.n_points
    what = "the section time (--t-transient, --n-points" + (", --steps)" if count > 1 else ")")
    checks = [lambda: budget.check_step(dt, span, name="--dt"),
              lambda: budget.check_steps(span * count, dt, name=what)]
    for check in checks if args.dt is not None else checks[::-1]:
        check()


def _poincare(args):
    from brakelib.dynamics.bifurcation import estimate_period
    from brakelib.dynamics.poincare import poincare_section
    from brakelib.model.equations import stick_rate

    prm = params_from_args(args)
    _seconds(prm, args, "t_transient")
    dt = _default_dt(prm, args.dt)
    _section_budget(prm, args, dt)
    if args.method == "rk4" or args.dt is not None:
        budget.stability_warning(dt, stick_rate(prm), name="--dt", stacklevel=2)
    sec = _run(poincare_section, prm, args.plane, args.value, args.direction, t_transient=args.t_transient,
               n_points=args.n_points, dt=args.dt, method=args.method, rtol=args.rtol)
    per = estimate_period(sec.points, sec.index)
    ret = float(np.mean(np.diff(sec.times))) if len(sec) >= 2 else None
    payload = {"plane": sec.plane, "value": sec.value, "direction": sec.direction, "times": sec.times,
               "points": sec.points, "n_points": len(sec), "period": per, "mean_return_time": ret,
               "return_frequency_hz": None if ret is None else 1.0 / ret,
               "t_transient": sec.t_transient, "t_end": sec.t_end, "dt": sec.dt, "brake": args.brake,
               "params": prm.as_dict()}
    _write_csv(args.csv, ["t", "y_a", "y_b", "v_a", "v_b"], np.column_stack([sec.times, sec.points]).tolist())
    x, y = ("y_a", "v_a") if sec.plane != "y_a" else ("y_b", "v_b")
    _save_plot(args.plot, lambda pl: pl.poincare_maps([sec], [f"{args.brake}: {sec.plane} = {sec.value:g}"], x=x, y=y,
                                                     ncols=1))

    def text():
        lines = [f"brake: {args.brake}   mu_s = {prm.mu_s:g}",
                 f"{len(sec)} crossings of {sec.plane} = {sec.value:g} (direction {sec.direction:+d}) between "
                 f"t = {sec.t_transient:g} and {sec.t_end:.6g} s; period estimate {per} "
                 "(0 = aperiodic, -1 = too few points, -2 = still contracting)"]
        if ret is not None:
            lines.append(f"mean return time {ret:.6g} s ({1 / ret:.6g} Hz)")
        if len(sec) < args.n_points:
            lines.append(f"only {len(sec)} of {args.n_points} crossings within 20 natural periods per point: "
                         "the orbit may not reach this plane")
        return "\n".join(lines)

    emit(args, payload, text)


def _sweep_values(prm, param: str, lo: float, hi: float):
    """Refuse a sweep whose ends are not valid parameter values, before any work."""
    from brakelib.dynamics.bifurcation import param_setter

    setter = param_setter(param)
    for end, v in (("LO", lo), ("HI", hi)):
        try:
            setter(prm, v)
        except ValueError as e:
            raise UsageError(f"--range {end}={v:g} for --param {param}: {e}") from None


def _bifurcation(args):
    from brakelib.dynamics.bifurcation import bifurcation_diagram
    from brakelib.model.equations import stick_rate

    prm = params_from_args(args)
    lo, hi = args.range
    if lo > hi:
        raise UsageError(f"--range {lo:g} {hi:g}: need LO <= HI")
    _sweep_values(prm, args.param, lo, hi)
    _seconds(prm, args, "t_transient")
    dt = _default_dt(prm, args.dt)
    _section_budget(prm, args, dt, count=args.steps)
    if args.method == "rk4" or args.dt is not None:
        budget.stability_warning(dt, stick_rate(prm), name="--dt", stacklevel=2)
    values = np.linspace(lo, hi, args.steps)
    d = _run(bifurcation_diagram, prm, args.param, values, plane=args.plane, plane_value=args.value,
             direction=args.direction, t_transient=args.t_transient, n_points=args.n_points, dt=args.dt,
             lyapunov=args.lyapunov, lyap_t_total=args.lyap_t_total, continuation=args.continuation,
             method=args.method, rtol=args.rtol, progress=_progress(args))
    payload = {"param": d.param, "values": d.values, "periods": d.periods, "labels": d.labels,
               "lambda1": d.lambda1 if args.lyapunov else None,
               "lambda1_reason": None if args.lyapunov else "not computed (use --lyapunov)",
               "points": [p.tolist() for p in d.points], "plane": d.plane, "plane_value": d.plane_value,
               "direction": d.direction, "brake": args.brake, "params": prm.as_dict()}
    _write_csv(args.csv, [d.param, "period", "label", "lambda1", "y_a", "y_b", "v_a", "v_b"],
               ([v, per, lab, lam, *pt] for v, per, lab, lam, pts in zip(d.values.tolist(), d.periods.tolist(),
                                                                         d.labels, d.lambda1.tolist(), d.points)
                for pt in (pts.tolist() or [[math.nan] * 4])))
    coord = "y_a" if d.plane != "y_a" else "y_b"
    _save_plot(args.plot, lambda pl: pl.bifurcation(d, coord=coord, xlabel=d.param,
                                                   title=f"{args.brake}: {d.plane} = {d.plane_value:g}"))

    def text():
        lines = [f"brake: {args.brake}   section {d.plane} = {fmt(d.plane_value, 'g')} (direction {d.direction:+d})",
                 f"{d.param:>10} {'period':>6} {'lambda1':>10}  label"]
        lines += [f"{v:>10.5g} {p:>6d} {(fmt(lam, '.4g') if args.lyapunov else '-'):>10}  {lab}"
                  for v, p, lam, lab in zip(d.values, d.periods, d.lambda1, d.labels)]
        return "\n".join(lines)

    emit(args, payload, text)


def _onset(args):
    from brakelib.dynamics.onset import chaos_onset

    prm = params_from_args(args)
    lo, hi = args.range
    if not lo < hi:
        raise UsageError(f"--range {lo:g} {hi:g}: need LO < HI")
    _sweep_values(prm, args.param, lo, hi)
    period = _seconds(prm, args, "t_transient", "t_total")
    dt = _default_dt(prm, args.dt)
    method = args.method or ("rk4" if args.dt is not None else "dopri5")
    n_eval = args.n_coarse + max(0, math.ceil(math.log2(max((hi - lo) / args.tol, 1.0))))
    _check_horizon(prm, dt, args.t_transient + args.t_total, option="--t-transient + --t-total",
                   user_dt=args.dt is not None, per_step=5)
    budget.check_steps((args.t_transient + args.t_total) * n_eval, dt, per_step=5,
                       name=f"{n_eval} spectra (--n-coarse, --tol) of --t-transient + --t-total")
    above = args.param != "damping" if args.chaos_below is None else not args.chaos_below
    span = (args.t_transient + args.t_total) * n_eval
    _announce(f"onset ({n_eval} evaluations)", prm, span, period,
              lambda: _expected_steps(prm, span, dt, method, 1, args.rtol), method)
    r = _run(chaos_onset, prm, args.param, lo, hi, chaos_above=above, n_coarse=args.n_coarse, tol=args.tol,
             t_transient=args.t_transient, t_total=args.t_total, dt=dt if method == "rk4" else None,
             method=method, rtol=args.rtol, progress=_progress(args))
    payload = {**r.as_dict(), "brake": args.brake, "params": prm.as_dict()}
    if not r.found:
        payload["value_reason"] = r.reason
    emit(args, payload,
         lambda: (f"brake: {args.brake}\nchaos onset {r.param} = {r.value:.6g} (bracket {r.bracket[0]:.6g}.."
                  f"{r.bracket[1]:.6g}, tol {r.tolerance:g})" if r.found else
                  f"brake: {args.brake}\nno onset found: {r.reason}"))


_DT_HELP = ("fixed RK4 step, s (default: the brake's default_dt, min(T/1600, 1/stick rate)); giving it selects "
            "rk4 unless --method says otherwise")
_HORIZON = "; seconds, or squeal periods with a p suffix (e.g. 200p)"


def _engine_opts(p, rtol_help: str):
    p.add_argument("--method", choices=["dopri5", "rk4"], default=None,
                   help="integrator (default: adaptive dopri5, or rk4 when --dt is given)")
    p.add_argument("--rtol", type=number("--rtol", lo=1e-15, hi=1, hi_open=True), default=None,
                   help=f"relative tolerance of dopri5 ({rtol_help})")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="tqdm progress bars on stderr (default: when stderr is a terminal)")


def _section_opts(p):
    p.add_argument("--plane", default="y_b", choices=["y_a", "y_b", "v_a", "v_b"], help="section coordinate")
    p.add_argument("--value", type=number("--value"), default=None,
                   help="plane value, m or m/s (default: the preset's plane, y_b = 0.6 fundamental, 0 real)")
    p.add_argument("--direction", type=int, default=1, choices=[-1, 0, 1], help="crossing direction (0 = both)")
    p.add_argument("--n-points", type=integer("--n-points", lo=1, hi=MAX_COUNT), default=128,
                   help="section points to collect")
    p.add_argument("--t-transient", type=horizon("--t-transient"), default=Periods(200),
                   help="discarded time" + _HORIZON)
    p.add_argument("--dt", type=number("--dt", lo=0, lo_open=True, unit="s"), default=None, help=_DT_HELP)
    _engine_opts(p, "default: the brake's, 1e-6")


def _sweep_param(p, extra: str):
    p.add_argument("--param", default="mu_s", choices=SWEEPABLE, metavar="NAME",
                   help=f"parameter to vary: {', '.join(SWEEPABLE)} ({extra})")


def _register_simulate(sub: argparse._SubParsersAction) -> None:
    pos = number("--t-end", lo=0, lo_open=True, unit="s")
    p = sub.add_parser("simulate", help="integrate eqs. (1)-(5): squeal frequency, amplitude, contact diagnostics")
    add_param_options(p)
    add_file_options(p)
    p.add_argument("--t-end", type=pos, default=50.0, help="end time, s")
    p.add_argument("--t-transient", type=number("--t-transient", lo=0, unit="s"), default=0.0,
                   help="start of sampling, s")
    p.add_argument("--dt", type=number("--dt", lo=0, lo_open=True, unit="s"), default=None,
                   help="step, s (rk4: fixed; dopri5: first try; default: the brake's default_dt)")
    p.add_argument("--method", choices=["rk4", "dopri5"], default="rk4", help="integrator")
    p.add_argument("--n-out", type=integer("--n-out", lo=2), default=2001, help="number of samples")
    _wav_opts(p)
    p.set_defaults(func=_simulate)


def _register_lyapunov(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lyapunov", help="full Lyapunov spectrum (1/s) and Kaplan-Yorke dimension")
    add_param_options(p)
    add_file_options(p)
    p.add_argument("--t-transient", type=horizon("--t-transient"), default=lyap.T_TRANSIENT,
                   help="discarded time" + _HORIZON)
    p.add_argument("--t-total", type=horizon("--t-total", lo_open=True), default=lyap.T_TOTAL,
                   help="measured time after the transient" + _HORIZON)
    p.add_argument("--dt", type=number("--dt", lo=0, lo_open=True, unit="s"), default=None, help=_DT_HELP)
    _engine_opts(p, f"default {lyap.RTOL:g} for spectra")
    p.add_argument("--check", action=argparse.BooleanOptionalAction, default=True,
                   help=f"convergence check: the first {100 * lyap.CHECK_SHARE:.0f}%% of the record measured again at "
                        f"rtol / {lyap.CHECK_FACTOR:g} (rk4: dt / 4); 'converged' says whether every exponent "
                        "agrees within a 5%% family-wise bound of combined standard errors")
    p.add_argument("--renorm-every", type=integer("--renorm-every", lo=1, hi=MAX_COUNT), default=10,
                   help="steps between Gram-Schmidt")
    p.add_argument("--n-blocks", type=integer("--n-blocks", lo=2, hi=MAX_COUNT), default=20,
                   help="blocks for the standard error")
    p.set_defaults(func=_lyapunov)


def _register_poincare(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("poincare", help="Poincare section points and the mean return time")
    add_param_options(p)
    add_file_options(p)
    _section_opts(p)
    p.set_defaults(func=_poincare)


def _register_bifurcation(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bifurcation", help="bifurcation diagram of Poincare points over one parameter")
    add_param_options(p)
    add_file_options(p)
    _sweep_param(p, "damping scales c_a and c_b; p follows eq. 29")
    p.add_argument("--range", type=number("--range"), nargs=2, metavar=("LO", "HI"), default=[0.6, 0.9],
                   help="parameter range")
    p.add_argument("--steps", type=integer("--steps", lo=1, hi=MAX_COUNT), default=11, help="values in the range")
    p.add_argument("--lyapunov", action="store_true", help="also compute lambda_1 to label aperiodic motion")
    p.add_argument("--lyap-t-total", type=horizon("--lyap-t-total", lo_open=True), default=Periods(700),
                   help="time over which --lyapunov averages lambda_1" + _HORIZON)
    p.add_argument("--continuation", action="store_true", help="start each value from the previous final state")
    _section_opts(p)
    p.set_defaults(func=_bifurcation)


def _register_onset(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("onset", help="chaos onset: parameter where lambda_1 becomes positive")
    add_param_options(p)
    _sweep_param(p, "damping scales c_a and c_b")
    p.add_argument("--range", type=number("--range"), nargs=2, metavar=("LO", "HI"), default=[0.6, 0.9],
                   help="bracket searched")
    p.add_argument("--n-coarse", type=integer("--n-coarse", lo=2, hi=MAX_COUNT), default=7,
                   help="evenly spaced values tried first")
    p.add_argument("--tol", type=number("--tol", lo=0, lo_open=True), default=0.005,
                   help="bisection tolerance on the parameter")
    p.add_argument("--chaos-below", action="store_true", default=None,
                   help="chaos below the onset (default: only for --param damping)")
    p.add_argument("--t-transient", type=horizon("--t-transient"), default=Periods(200),
                   help="discarded time per evaluation" + _HORIZON)
    p.add_argument("--t-total", type=horizon("--t-total", lo_open=True), default=Periods(700),
                   help="measured time per evaluation" + _HORIZON)
    p.add_argument("--dt", type=number("--dt", lo=0, lo_open=True, unit="s"), default=None, help=_DT_HELP)
    _engine_opts(p, "default 3e-5 for spectra")
    p.set_defaults(func=_onset)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``simulate``, ``lyapunov``, ``poincare``, ``bifurcation`` and ``onset`` to ``sub``."""
    _register_simulate(sub)
    _register_lyapunov(sub)
    _register_poincare(sub)
    _register_bifurcation(sub)
    _register_onset(sub)
