"""CLI: simulate, lyapunov, poincare, bifurcation, onset."""
import argparse
import json

import pytest

from brakelib.cli import main

REAL = ["--preset", "real"]


def _json(capsys, argv):
    assert main(argv + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_lyapunov_json_keys(capsys):
    out = _json(capsys, ["lyapunov", *REAL, "--t-transient", "0.01", "--t-total", "0.01"])
    for k in ("exponents", "exponents_bits", "stderr", "kaplan_yorke_dimension", "trace_mean", "chaotic",
              "t_transient", "t_total", "dt"):
        assert k in out
    assert len(out["exponents"]) == 4 and out["exponents"] == sorted(out["exponents"], reverse=True)


def test_simulate_poincare_bifurcation(capsys):
    out = _json(capsys, ["simulate", *REAL, "--t-end", "0.001", "--n-out", "11"])
    assert len(out["t"]) == 11 and "v_a" in out
    out = _json(capsys, ["poincare", *REAL, "--t-transient", "0.02", "--n-points", "10"])
    assert out["n_points"] == 10 and all(abs(p[1]) < 1e-9 for p in out["points"])
    out = _json(capsys, ["bifurcation", *REAL, "--param", "damping", "--range", "0.9", "1.0", "--steps", "2",
                         "--t-transient", "0.03", "--n-points", "20"])
    assert out["values"] == [0.9, 1.0] and len(out["periods"]) == 2


def test_text_output(capsys):
    assert main(["lyapunov", *REAL, "--t-transient", "0", "--t-total", "0.005"]) == 0
    assert "Kaplan-Yorke" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["lyapunov", "--t-total", "-1"],
    ["lyapunov", "--set", "mu_s=-2"],
    ["poincare", "--plane", "y_a"],
    ["bifurcation", "--range", "0.9", "0.6"],
    ["onset", "--range", "0.9", "0.6"],
    ["simulate", "--t-end", "0"],
])
def test_bad_input_exit_2(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "error" in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------------------
import csv  # noqa: E402

import numpy as np  # noqa: E402

from brakelib.cli import build_parser  # noqa: E402
from brakelib.cli.dynamics import oscillation  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"
COMMANDS = ("params", "criteria", "simulate", "lyapunov", "poincare", "bifurcation", "onset", "suppress")


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_oscillation_frequency_of_a_sine():
    t = np.linspace(0.0, 2.0, 20001)
    f, why = oscillation(t, 0.3 + np.sin(2 * np.pi * 37.3 * t + 0.4), fastest_period=0.01)
    assert why is None and f == pytest.approx(37.3, rel=1e-4)
    f, why = oscillation(t[::1000], np.sin(2 * np.pi * 37.3 * t[::1000]), fastest_period=0.01)
    assert f is None and "--n-out" in why
    f, why = oscillation(t, np.ones_like(t), fastest_period=0.01)
    assert f is None and why


def test_simulate_csv_plot_and_summary(tmp_path, capsys):
    c, p = tmp_path / "s.csv", tmp_path / "s.png"
    argv = ["simulate", *REAL, "--t-end", "0.004", "--n-out", "2001"]
    assert main(argv + ["--csv", str(c), "--plot", str(p), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = _rows(c)
    assert rows[0] == ["t", "y_a", "y_b", "v_a", "v_b", "zeta", "mu", "contact_force"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (2001, 8)
    assert np.array_equal(data[:, 0], d["t"]) and np.array_equal(data[:, 3], d["v_a"])
    assert p.read_bytes()[:8] == PNG
    # squeal near the linear modal frequency (numpy eigenvalues: 2862 Hz), amplitude = half peak-to-peak
    assert d["squeal_frequency_hz"] == pytest.approx(2862.0, rel=0.05)
    tail = np.array(d["t"]) >= d["t"][-1] - d["amplitude_window"]
    assert d["velocity_amplitude"] == pytest.approx(0.5 * np.ptp(np.array(d["v_a"])[tail]), rel=1e-12)
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert f"squeal frequency {d['squeal_frequency_hz']:.6g} Hz" in out
    assert f"squeal amplitude {d['velocity_amplitude']:.4g} m/s" in out
    assert (d["tensile_fraction"] > 0) == ("tensile" in err)


def test_tensile_contact_warns_and_unilateral_reports_separation(capsys):
    argv = ["simulate", *REAL, "--t-end", "0.01", "--n-out", "501"]
    assert main(argv + ["--json"]) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert d["min_contact_force"] < 0 and d["tensile_fraction"] > 0
    assert "warning: the contact force N + F_N goes tensile" in err and "unilateral=true" in err
    assert main(argv + ["--set", "unilateral=true"]) == 0
    out, err = capsys.readouterr()
    assert "tensile" not in err and "pad separated from the disc" in out


def test_lyapunov_poincare_bifurcation_csv_and_plot(tmp_path, capsys):
    c, p = tmp_path / "l.csv", tmp_path / "l.png"
    assert main(["lyapunov", *REAL, "--t-transient", "0.01", "--t-total", "0.01", "--csv", str(c), "--plot", str(p),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = _rows(c)
    assert rows[0] == ["time", "lambda_1", "lambda_2", "lambda_3", "lambda_4"]
    assert np.allclose(np.array(rows[-1][1:], dtype=float), d["exponents"], rtol=1e-6, atol=1e-9)
    assert p.read_bytes()[:8] == PNG

    c, p = tmp_path / "p.csv", tmp_path / "p.svg"
    assert main(["poincare", *REAL, "--t-transient", "0.02", "--n-points", "10", "--csv", str(c), "--plot", str(p),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    data = np.array(_rows(c)[1:], dtype=float)
    assert data.shape == (10, 5) and np.allclose(data[:, 2], 0.0, atol=1e-9)
    assert np.array_equal(data[:, 0], d["times"])
    assert d["return_frequency_hz"] == pytest.approx(1 / np.mean(np.diff(d["times"])))
    assert p.read_text().lstrip().startswith("<?xml")

    c, p = tmp_path / "b.csv", tmp_path / "b.png"
    assert main(["bifurcation", *REAL, "--param", "damping", "--range", "0.9", "1.0", "--steps", "2",
                 "--t-transient", "0.03", "--n-points", "20", "--csv", str(c), "--plot", str(p), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = _rows(c)
    assert rows[0][:4] == ["damping", "period", "label", "lambda1"]
    assert len(rows) - 1 == sum(len(pts) for pts in d["points"])
    assert d["lambda1"] is None and "--lyapunov" in d["lambda1_reason"]
    assert p.read_bytes()[:8] == PNG


def test_plain_brakelib_lists_the_commands(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert all(c in out for c in COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_works_and_shows_every_default(capsys, command):
    assert main([command, "--help"]) == 0
    assert "usage: brakelib " + command in capsys.readouterr().out
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    formatter = sub._get_formatter()
    for action in sub._actions:
        if action.option_strings and action.default not in (None, False) and action.dest != "help":
            if action.default is argparse.SUPPRESS:
                continue
            assert "default" in formatter._expand_help(action), (command, action.option_strings)


def test_top_level_help_and_version(capsys):
    assert main(["--help"]) == 0 and "COMMAND" in capsys.readouterr().out
    assert main(["-h"]) == 0
    capsys.readouterr()
    assert main(["--version"]) == 0 and "brakelib" in capsys.readouterr().out


def test_stability_warning_gives_the_stable_step(capsys):
    from brakelib import presets
    from brakelib.model.equations import stick_rate

    dt = 100 * 2.785 / stick_rate(presets.fundamental())
    rc = main(["poincare", "--dt", repr(dt), "--n-points", "1", "--t-transient", "0"])
    err = capsys.readouterr().err
    assert "Traceback" not in err and "RK4 stability limit" in err
    assert f"use --dt <= {2.785 / stick_rate(presets.fundamental()):.3g} s" in err
    assert rc in (0, 2)  # a step 100 times too coarse may diverge: reported, not a traceback
