"""CLI horizons in squeal periods, the pre-run line, tolerances and the hard-coded
horizon that is gone."""
import json

import pytest

from brakelib.cli import main
from brakelib.dynamics.system import Periods

REAL = ["--preset", "real"]


def test_horizon_in_periods_equals_seconds(capsys):
    from brakelib import presets

    T = presets.real().as_system().time_scale
    assert main(["lyapunov", *REAL, "--t-transient", "20p", "--t-total", "30p", "--json"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert main(["lyapunov", *REAL, "--t-transient", repr(20 * T), "--t-total", repr(30 * T), "--json"]) == 0
    b = json.loads(capsys.readouterr().out)
    assert a["exponents"] == b["exponents"] and a["method"] == "dopri5"
    assert a["t_total"] == pytest.approx(30 * T, rel=1e-3)


def test_rk4_when_dt_given_and_rtol_reported(capsys):
    from brakelib.model.equations import default_dt
    from brakelib import presets

    dt = default_dt(presets.real())
    assert main(["lyapunov", *REAL, "--t-transient", "0", "--t-total", "20p", "--dt", repr(dt), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["method"] == "rk4" and d["rtol"] is None
    assert main(["lyapunov", *REAL, "--t-transient", "0", "--t-total", "20p", "--rtol", "1e-5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rtol"] == 1e-5


def test_long_run_is_announced(capsys):
    assert main(["lyapunov", *REAL, "--t-transient", "150p", "--t-total", "20p"]) == 0
    err = capsys.readouterr().err
    assert "squeal periods" in err and "expected ~" in err and "dopri5 steps" in err


@pytest.mark.parametrize("bad", ["-3p", "p", "nanp", "10q"])
def test_bad_horizon_is_refused(capsys, bad):
    rc = main(["lyapunov", *REAL, "--t-total", bad])
    assert rc == 2
    assert "--t-total" in capsys.readouterr().err


def test_help_shows_period_defaults(capsys):
    try:
        main(["bifurcation", "--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    assert "--lyap-t-total" in out and "700 periods" in out and "--rtol" in out


def test_bifurcation_lyapunov_horizon_can_be_set(capsys):
    assert main(["bifurcation", *REAL, "--param", "mu_s", "--range", "0.8", "0.8", "--steps", "1", "--n-points", "8",
                 "--t-transient", "20p", "--lyapunov", "--lyap-t-total", "20p", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["lambda1"]) == 1 and d["lambda1"][0] is not None


def test_periods_type():
    assert str(Periods(3)) == "3 periods"
    with pytest.raises(ValueError):
        Periods(-1)
