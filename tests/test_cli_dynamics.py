"""CLI: simulate, lyapunov, poincare, bifurcation, onset."""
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
