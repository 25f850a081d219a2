"""Sound of any signal (brakelib.dynamics.audio), of the brake's squeal
(brakelib.model.sound) and ``brakelib simulate --wav``, against independent references:
a sine of known frequency and amplitude, the WAV read back by scipy, base64 decoding,
and plain simulations of the brake sampled at 10 times the audio rate (or crossing
times) for its squeal frequency."""
from __future__ import annotations

import base64
import math

import numpy as np
import pytest
from scipy import signal
from scipy.io import wavfile

import brakelib
from brakelib.cli import main
from brakelib.dynamics import audio
from brakelib.model import sound
from brakelib.model.equations import RTOL, default_atol, simulate

FS = 44100


def sine(f0=1234.5, amp=3.7, seconds=1.0, fs=FS):
    t = np.arange(int(round(seconds * fs))) / fs
    return amp * np.sin(2 * np.pi * f0 * t + 0.3)


@pytest.fixture(scope="module")
def tone():
    x = sine()
    samples, full = audio.render(x, FS, fade=0.01)
    return x, audio.Audio(samples=samples, sample_rate=FS), full


# ---------------------------------------------------------------- generic signal

def test_sine_keeps_its_frequency_and_peaks_at_0_9(tone):
    x, snd, full = tone
    s = snd.samples
    assert s.dtype == np.float32 and s.size == x.size and snd.duration == pytest.approx(1.0)
    assert np.max(np.abs(s)) == pytest.approx(audio.PEAK, abs=1e-6)
    assert full == pytest.approx(3.7 / 0.9, rel=1e-4)  # the sine's amplitude reaches full scale / 0.9
    X = np.abs(np.fft.rfft(s.astype(float)))
    assert abs(np.argmax(X) * FS / s.size - 1234.5) <= FS / s.size  # FFT peak within one bin (1 Hz)
    assert abs(audio.dominant_frequency(s, FS) - 1234.5) <= FS / 4096  # within one bin of its Welch spectrum


def test_fades_are_raised_cosines_zero_at_both_ends(tone):
    x, snd, full = tone
    s = snd.samples.astype(float)
    n = int(0.01 * FS)
    assert s[0] == 0.0 and s[-1] == 0.0
    ramp = 0.5 * (1 - np.cos(np.pi * np.arange(n) / n))
    np.testing.assert_allclose(s[:n], x[:n] * ramp / full, atol=1e-6)
    np.testing.assert_allclose(s[-n:], x[-n:] * ramp[::-1] / full, atol=1e-6)
    np.testing.assert_allclose(s[n:-n], x[n:-n] / full, atol=1e-6)  # untouched between the fades


def test_fixed_gain_states_full_scale_and_refuses_clipping():
    s, full = audio.render(sine(amp=0.5), FS, fade=0.0, gain=2.0)
    assert full == 2.0 and np.max(np.abs(s)) == pytest.approx(0.25, rel=1e-4)
    with pytest.raises(ValueError, match="gain"):
        audio.render(sine(amp=3.0), FS, gain=2.0)


def test_wav_reads_back_with_rate_length_and_dtype(tone, tmp_path):
    _, snd, _ = tone
    path = tmp_path / "tone.wav"
    audio.write_wav(snd, path)
    rate, data = wavfile.read(path)
    assert rate == FS and data.dtype == np.int16 and data.shape == (snd.samples.size,)
    np.testing.assert_array_equal(data, np.round(snd.samples.astype(float) * 32767).astype(np.int16))
    uri = audio.wav_data_uri(snd)
    head = "data:audio/wav;base64,"
    assert uri.startswith(head)
    assert base64.b64decode(uri[len(head):], validate=True) == path.read_bytes()
    page = audio.audio_html(snd, "a <tone> at 1234.5 Hz")
    assert '<audio controls' in page and f'src="{uri}"' in page and "a &lt;tone&gt; at 1234.5 Hz" in page


def test_spectrogram_finds_the_tone_and_plots_with_units(tone):
    _, snd, _ = tone
    spec = audio.spectrogram(snd)
    assert spec.nperseg == 2048 and spec.Sxx.shape == (spec.f.size, spec.t.size)
    assert abs(spec.f[np.argmax(spec.Sxx.mean(axis=1))] - 1234.5) <= FS / 2048
    assert spec.Sxx.max() - spec.Sxx.min() == pytest.approx(spec.floor_db)
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from brakelib.book import plotting

    fig = plotting.squeal_spectrogram(spec, "tone")
    try:
        assert isinstance(fig, Figure)
        ax, cax = fig.axes
        assert "(s)" in ax.get_xlabel() and ax.get_ylabel() == "$f$ (kHz)" and cax.get_ylabel() == "power (dB)"
        assert ax.get_ylim()[1] < FS / 2e3  # zoomed to where the power is
        assert set(fig.brakelib_data) == {"f_hz", "t_s", "power_db"}
    finally:
        plt.close(fig)


@pytest.mark.parametrize("call,name", [
    (lambda: audio.render(np.zeros(1000), FS), "silent"),
    (lambda: audio.render(np.r_[1.0, np.nan, 0.0], FS), "non-finite"),
    (lambda: audio.render(sine(), FS, gain="loud"), "gain"),
    (lambda: audio.render(sine(), FS, gain=-1.0), "gain"),
    (lambda: audio.render(sine(), float("nan")), "sample_rate"),
    (lambda: audio.render(sine(), -FS), "sample_rate"),
    (lambda: audio.render(sine(), 0), "sample_rate"),
    (lambda: audio.render(sine(), FS, fade=float("nan")), "fade"),
    (lambda: audio.render(sine(), FS, fade=-0.01), "fade"),
    (lambda: audio.check_sample_rate(7999), "sample_rate"),
    (lambda: audio.check_sample_rate(192001), "sample_rate"),
    (lambda: audio.check_sample_rate(44100.5), "sample_rate"),
    (lambda: audio.dominant_frequency(np.ones(100), FS), "constant"),
    (lambda: audio.write_wav(audio.Audio(np.array([0.0, 1.5]), FS), "/dev/null"), "[-1, 1]"),
])
def test_generic_bad_inputs(call, name):
    with pytest.raises(ValueError) as ei:
        call()
    assert name in str(ei.value)


# ---------------------------------------------------------------- the brake

def test_transposition_rule():
    assert sound.auto_transpose(2848.0) == 1.0
    assert sound.auto_transpose(0.697) == 1024.0
    for f in (0.01, 0.3, 0.7, 3.0, 25000.0, 1e6):
        k = sound.auto_transpose(f)
        assert math.log2(k) == round(math.log2(k)) and 500 <= k * f <= 2000, (f, k)
    assert sound.in_j2521_band(2788.0) and not sound.in_j2521_band(708.0) and not sound.in_j2521_band(17000.0)


def _welch_peak(x, fs, nperseg):
    f, P = signal.welch(x - x.mean(), fs=fs, nperseg=nperseg)
    return f[np.argmax(P)]


def test_real_brake_at_10_percent_damping_sounds_at_its_squeal_frequency():
    prm = brakelib.real().with_damping(0.1)
    snd = sound.squeal_audio(prm, 1.0)
    assert snd.transpose == 1.0 and snd.sample_rate == FS and snd.samples.size == FS
    assert snd.quantity == "v_b" and snd.unit == "m/s" and snd.gain_mode == "peak"
    assert np.max(np.abs(snd.samples)) == pytest.approx(0.9, abs=1e-6)
    assert snd.gain_text == f"1.0 = {snd.gain:.4g} m/s"
    # reference: a plain simulate of the same brake sampled at 10 x the audio rate
    t0, n = snd.t_start, snd.samples.size
    t_ref = t0 + np.arange(10 * (n - 1) + 1) / (10 * FS)
    ref = simulate(prm, t_ref[-1], method="dopri5", rtol=RTOL, atol=default_atol(prm), t_out=t_ref, t_transient=t0)
    v_b = ref.y[:, 3]
    f_ref = _welch_peak(v_b, 10 * FS, 2 ** 16)  # 6.7 Hz bins
    assert snd.dominant_frequency == pytest.approx(f_ref, rel=0.02)
    assert snd.squeal_frequency == pytest.approx(f_ref, rel=0.02)
    assert snd.j2521_band and "no sound pressure level" in snd.j2521_text
    # the samples are the solution at the sound's own times: every 10th reference sample
    # (not a decimated or re-interpolated record), scaled by the stated gain
    fade = int(0.01 * FS)
    mid = slice(fade, n - fade)
    np.testing.assert_allclose(snd.samples[mid] * snd.gain, v_b[::10][mid], atol=1e-6 * snd.gain)
    # peak normalisation of the faded sound: its peak lies between that of the unfaded middle and the whole
    assert np.max(np.abs(v_b[::10][mid])) <= 0.9 * snd.gain * (1 + 1e-6) <= np.max(np.abs(v_b[::10])) * (1 + 1e-6)


def test_fundamental_model_is_transposed_to_near_1_khz():
    prm = brakelib.fundamental()
    snd = sound.squeal_audio(prm, 0.5, sample_rate=22050)
    assert snd.transpose > 1 and snd.transpose == 1024.0 and snd.t_model == pytest.approx(512.0)
    assert not snd.j2521_band and "below" in snd.j2521_text
    # reference: the period between upward zero crossings of v_b in a plain simulate
    # (the motion is a periodic limit cycle), over the same model-time window
    t = np.linspace(snd.t_start, snd.t_start + snd.t_model, 200001)
    v_b = simulate(prm, t[-1], method="dopri5", rtol=1e-9, atol=1e-12, t_out=t, t_transient=snd.t_start).y[:, 3]
    up = np.nonzero((v_b[:-1] < 0) & (v_b[1:] >= 0))[0]
    tc = t[up] - v_b[up] * (t[up + 1] - t[up]) / (v_b[up + 1] - v_b[up])
    f_model = (tc.size - 1) / (tc[-1] - tc[0])
    assert f_model == pytest.approx(0.69, rel=0.05)
    assert snd.dominant_frequency == pytest.approx(snd.transpose * f_model, rel=0.02)
    assert snd.squeal_frequency == pytest.approx(f_model, rel=0.02)
    assert 500 <= snd.dominant_frequency <= 2000


@pytest.mark.parametrize("kw,name", [
    (dict(sample_rate=7999), "sample_rate"), (dict(sample_rate=192001), "sample_rate"),
    (dict(duration=0.0), "duration"), (dict(duration=-1.0), "duration"), (dict(duration=61.0), "duration"),
    (dict(duration=math.nan), "duration"),
    (dict(transpose=0.0), "transpose"), (dict(transpose=-2.0), "transpose"), (dict(transpose=math.inf), "transpose"),
    (dict(quantity="pressure"), "quantity"), (dict(fade=-0.1), "fade"), (dict(fade=0.3), "fade"),
    (dict(gain=0.0), "gain"),
])
def test_squeal_audio_bad_inputs_name_the_parameter(kw, name):
    kw = {"duration": 0.5, **kw}
    with pytest.raises(ValueError) as ei:
        sound.squeal_audio(brakelib.real(), kw.pop("duration"), **kw)
    assert name in str(ei.value) and "must" in str(ei.value)


def test_silent_brake_says_it_does_not_squeal():
    with pytest.raises(ValueError, match="silent.*does not squeal"):
        sound.squeal_audio(brakelib.preset("real", mu_s=0.1), 0.05)


def test_divergent_simulation_is_a_value_error():
    with pytest.raises(ValueError, match="finite.*diverged"):
        sound.squeal_audio(brakelib.real(), 0.2, method="rk4", dt=1e-3, t_transient=0.0)


# ---------------------------------------------------------------- the command line

def test_cli_simulate_writes_a_readable_wav(tmp_path, capsys):
    path = tmp_path / "squeal.wav"
    rc = main(["simulate", "--preset", "real", "--set", "c_a=360", "--set", "c_b=1300", "--t-end", "0.05",
               "--t-transient", "0.02", "--wav", str(path), "--sample-rate", "48000"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    rate, data = wavfile.read(path)
    assert rate == 48000 and data.dtype == np.int16 and data.size == round(0.03 * 48000)
    (line,) = [ln for ln in out.splitlines() if ln.startswith("wav:")]
    assert str(path) in line and "0.03 s at 48000 Hz" in line and "real time" in line and "J2521" in line
    f = float(line.split("dominant ")[1].split()[0])
    assert f == pytest.approx(2790, rel=0.03)


def test_cli_short_sound_gets_short_fades_and_json(tmp_path, capsys):
    import json

    path = tmp_path / "short.wav"
    rc = main(["simulate", "--preset", "real", "--set", "c_a=360", "--set", "c_b=1300", "--t-end", "0.03",
               "--t-transient", "0.02", "--wav", str(path), "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    wav = json.loads(out)["wav"]
    assert wav["file"] == str(path) and wav["sample_rate"] == FS and wav["transpose"] == 1.0
    assert wav["j2521_band"] is True and wav["quantity"] == "v_b" and wav["gain_unit"] == "m/s per full scale"
    assert wavfile.read(path)[1].size == round(0.01 * FS)


@pytest.mark.parametrize("extra,name", [
    (["--sample-rate", "1000"], "--sample-rate"), (["--sample-rate", "abc"], "--sample-rate"),
    (["--sample-rate", "200000"], "--sample-rate"),
    (["--transpose", "0"], "--transpose"), (["--transpose", "-1"], "--transpose"),
    (["--transpose", "nan"], "--transpose"),
    (["--audio-seconds", "0"], "--audio-seconds"), (["--audio-seconds", "61"], "--audio-seconds"),
])
def test_cli_bad_sound_options_exit_2_in_one_line(tmp_path, capsys, extra, name):
    rc = main(["simulate", "--preset", "real", "--t-end", "0.01", "--wav", str(tmp_path / "s.wav"), *extra])
    out, err = capsys.readouterr()
    assert rc == 2 and not out and len(err.strip().splitlines()) == 1 and name in err and "must" in err
    assert not (tmp_path / "s.wav").exists()


@pytest.mark.parametrize("argv,name", [
    (["--wav", "{tmp}/s.mp3"], "--wav"), (["--wav", "/nonexistent-dir/s.wav"], "--wav"), (["--wav", "{tmp}"], "--wav"),
    (["--transpose", "2"], "--transpose"), (["--wav", "{tmp}/s.wav", "-o", "{tmp}/s.wav"], "--wav"),
    (["--wav", "{tmp}/s.wav", "--t-end", "100"], "--audio-seconds"),
    (["--wav", "{tmp}/s.wav", "--audio-seconds", "1e-4"], "--audio-seconds"),
])
def test_cli_bad_wav_paths_and_lone_options(tmp_path, capsys, argv, name):
    argv = [a.format(tmp=tmp_path) for a in argv]
    rc = main(["simulate", "--preset", "real", "--t-end", "0.01", *argv])
    out, err = capsys.readouterr()
    assert rc == 2 and not out and len(err.strip().splitlines()) == 1 and name in err
