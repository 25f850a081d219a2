"""Table-driven bad inputs across every subcommand, parameter files and notebook
parameters: each must end with exit status 2 and one line on stderr that names
the input, no traceback and nothing on stdout, before any long computation starts.

Run in-process through :func:`brakelib.cli.main` (cheap); a few through
``python -m brakelib`` to cover the real entry point.
"""
from __future__ import annotations

import os
import json
import subprocess
import sys

import pytest

from brakelib.book.notebook import check_parameters
from brakelib.cli import main

RULE_WORDS = ("must", "allowed", "valid", "expected", "choose from", "bound", "use ", "need", "not both",
              "does not exist", "not a", "is a directory", "invalid", "unrecognized", "required", "overflow",
              "empty", "ignored", "twice", "unknown", "not writable", "No such file", "Permission denied",
              "not allowed")

# (argv, text that the one error line must contain)
CLI_CASES = [
    # top level
    (["nope"], "nope"),
    (["--bogus"], "--bogus"),
    (["criteria", "--bogus-flag"], "--bogus-flag"),
    (["criteria", "--preset", "nope"], "--preset"),
    # --set: type, finiteness, range, conflicts, overflow
    (["criteria", "--set", "m_a=nan"], "m_a"),
    (["criteria", "--set", "m_a=nan"], "> 0"),
    (["criteria", "--set", "theta_A=0.1", "--set", "theta_A_deg=5"], "theta_A"),
    (["criteria", "--preset", "real", "--set", "theta_A=0.1", "--set", "theta_A_deg=5"], "theta_A"),
    (["params", "--set", "theta=0.3", "--set", "theta_deg=20"], "theta"),
    (["params", "--set", "k_a=1e999"], "k_a"),
    (["params", "--set", "theta_deg=-5"], "theta_deg"),
    (["params", "--set", "theta_deg=95"], "theta_deg"),
    (["params", "--set", "theta_A_deg=90"], "theta_A_deg"),
    (["params", "--set", "=1"], "--set"),
    (["params", "--set", "unilateral=2"], "unilateral"),
    (["params", "--set", "mu_k=0"], "mu_k"),
    (["params", "--set", "delta_a=2"], "delta_a"),
    (["params", "--set", "N=-1"], "N="),
    (["params", "--set", "V=0"], "V="),
    (["params", "--set", "p=-10"], "p="),
    (["criteria", "--set", "c_b=-inf"], "c_b"),
    (["criteria", "--set", "mu_s=0x10"], "mu_s"),
    (["criteria", "--set", "name=x"], "name"),
    (["criteria", "--set"], "--set"),
    # output paths, checked before any work
    (["criteria", "-o", ""], "-o"),
    (["criteria", "-o", "/nonexistent-dir/x.json"], "-o"),
    (["criteria", "-o", "/dev/null/x.json"], "-o"),
    (["criteria", "-o", "{tmp}"], "-o"),
    (["criteria", "-o", "{file}/x.json"], "-o"),
    (["criteria", "--params", ""], "--params"),
    (["criteria", "--params", "{tmp}/missing.toml"], "missing.toml"),
    (["criteria", "--params", "{tmp}"], "--params"),
    # simulate
    (["simulate", "--n-out", "1e10"], "--n-out"),
    (["simulate", "--n-out", "10000000000"], "--n-out"),
    (["simulate", "--n-out", "1"], "--n-out"),
    (["simulate", "--n-out", "2.5"], "--n-out"),
    (["simulate", "--n-out", "abc"], "--n-out"),
    (["simulate", "--t-end", "0"], "--t-end"),
    (["simulate", "--t-end", "-1"], "--t-end"),
    (["simulate", "--t-end", "nan"], "--t-end"),
    (["simulate", "--t-end", "inf"], "--t-end"),
    (["simulate", "--t-end", "1e300"], "--t-end"),
    (["simulate", "--t-end", "1", "--n-out", "5", "--dt", "1e-300"], "--dt"),
    (["simulate", "--dt", "5", "--t-end", "2"], "--dt"),
    (["simulate", "--dt", "0"], "--dt"),
    (["simulate", "--dt", "-1"], "--dt"),
    (["simulate", "--t-transient", "5", "--t-end", "2"], "--t-transient"),
    (["simulate", "--t-transient", "-1"], "--t-transient"),
    (["simulate", "--method", "euler"], "--method"),
    (["simulate", "--csv", ""], "--csv"),
    (["simulate", "--csv", "/nonexistent-dir/x.csv"], "--csv"),
    (["simulate", "--plot", "out.jpg"], "--plot"),
    (["simulate", "--plot", "/nonexistent-dir/x.png"], "--plot"),
    (["simulate", "-o", "{tmp}/a.csv", "--csv", "{tmp}/a.csv"], "same file"),
    (["simulate", "--t-end"], "--t-end"),
    # lyapunov
    (["lyapunov", "--t-transient", "1e300", "--t-total", "5"], "--t-transient"),
    (["lyapunov", "--t-total", "0"], "--t-total"),
    (["lyapunov", "--t-total", "nan"], "--t-total"),
    (["lyapunov", "--t-total", "1", "--dt", "1e-300"], "--dt"),
    (["lyapunov", "--renorm-every", "0"], "--renorm-every"),
    (["lyapunov", "--n-blocks", "1"], "--n-blocks"),
    (["lyapunov", "--n-blocks", "1e9"], "--n-blocks"),
    (["lyapunov", "--t-total", "0.001", "--n-blocks", "1000", "--renorm-every", "1000"], "--n-blocks"),
    (["lyapunov", "--plot", "x.gif"], "--plot"),
    (["lyapunov", "--csv", "{tmp}"], "--csv"),
    # poincare
    (["poincare", "--value", "nan"], "--value"),
    (["poincare", "--value", "inf"], "--value"),
    (["poincare", "--plane", "z"], "--plane"),
    (["poincare", "--direction", "2"], "--direction"),
    (["poincare", "--n-points", "0"], "--n-points"),
    (["poincare", "--n-points", "1e12"], "--n-points"),
    (["poincare", "--t-transient", "1e300"], "--t-transient"),
    (["poincare", "--dt", "1e-300"], "--dt"),
    (["poincare", "--t-transient", "-5"], "--t-transient"),
    # bifurcation
    (["bifurcation", "--param", "name"], "--param"),
    (["bifurcation", "--param", "delta_a"], "--param"),
    (["bifurcation", "--param", "unilateral"], "--param"),
    (["bifurcation", "--range", "0.9", "0.6"], "--range"),
    (["bifurcation", "--range", "nan", "0.9"], "--range"),
    (["bifurcation", "--range", "0.6"], "--range"),
    (["bifurcation", "--steps", "0"], "--steps"),
    (["bifurcation", "--steps", "1e9"], "--steps"),
    (["bifurcation", "--param", "mu_k", "--range", "0.5", "1.5"], "mu_k"),
    (["bifurcation", "--param", "damping", "--range", "-1", "1"], "damping"),
    (["bifurcation", "--param", "theta_deg", "--range", "10", "95"], "theta_deg"),
    (["bifurcation", "--steps", "100000", "--t-transient", "1e6"], "--steps"),
    (["bifurcation", "--csv", "/nonexistent-dir/a.csv"], "--csv"),
    (["bifurcation", "--value", "nan"], "--value"),
    # onset
    (["onset", "--param", "name"], "--param"),
    (["onset", "--range", "0.9", "0.6"], "--range"),
    (["onset", "--range", "0.6", "0.6"], "--range"),
    (["onset", "--tol", "0"], "--tol"),
    (["onset", "--tol", "nan"], "--tol"),
    (["onset", "--n-coarse", "1"], "--n-coarse"),
    (["onset", "--t-total", "1e300"], "--t-transient + --t-total"),
    (["onset", "--range", "-1", "0.5"], "mu_s"),
    (["onset", "--dt", "1e-300"], "--dt"),
    # suppress
    (["suppress", "--target", "0"], "--target"),
    (["suppress", "--target", "nan"], "--target"),
    (["suppress", "--max-factor", "1"], "--max-factor"),
    (["suppress", "--criterion", "bogus"], "--criterion"),
    (["suppress", "--parameters", "m_a,zz"], "zz"),
    (["suppress", "--combined", "k_mu2"], "k_mu2"),
    (["suppress", "--parameters", ","], "--parameters"),
    (["suppress", "--damping-scale", "-1"], "--damping-scale"),
    (["suppress", "--damping-scale", "nan"], "--damping-scale"),
    (["suppress", "--no-negative-sliding", "maybe"], "--no-negative-sliding"),
]

# (file body, text that the one error line must contain); run as criteria --params FILE
TOML_CASES = [
    ("bogus = 1\n", "bogus"),
    ('mu_s = "0.5"\n', "mu_s"),
    ("mu_s = true\n", "mu_s"),
    ("mu_s = -0.5\n", "mu_s"),
    ('unilateral = "yes"\n', "unilateral"),
    ("mu_s = [0.5]\n", "mu_s"),
    ('preset = "nope"\n', "preset"),
    ("mu_s = = 1\n", "TOML"),
    ("mu_s = nan\n", "mu_s"),
    ("mu_s = inf\n", "mu_s"),
    ("k_a = 1e400\n", "k_a"),
    ("k_a = 1" + "0" * 400 + "\n", "k_a"),
    ("k_a = 1\n[params]\nmu_s = 0.6\n", "k_a"),
    ("[other]\nmu_s = 0.5\n", "other"),
    ("params = 5\n", "params"),
    ("preset = 5\n", "preset"),
    ('preset = "real"\n[params]\npreset = "real"\n', "preset"),
    ("theta_A = 0.1\ntheta_A_deg = 5\n", "theta_A"),
    ("theta = 0.3\ntheta_deg = 20\n", "theta"),
    ("[params]\n[params.sub]\nx = 1\n", "sub"),
    ("mu_s = 0.5\nmu_s = 0.6\n", "TOML"),
    ("mu_s = 1979-05-27\n", "mu_s"),
    ("c_a = -1\n", "c_a"),
    ("theta_deg = 100\n", "theta_deg"),
    ('name = "my brake"\n', "name"),
]


def assert_one_line_error(rc, out, err, name):
    assert rc == 2, (rc, out, err)
    assert out == ""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert name in lines[0], (name, lines[0])
    assert any(w in lines[0] for w in RULE_WORDS), lines[0]
    assert lines[0].startswith("brakelib"), lines[0]


@pytest.fixture()
def paths(tmp_path):
    f = tmp_path / "plain.txt"
    f.write_text("x")
    return {"tmp": str(tmp_path), "file": str(f)}


@pytest.mark.parametrize("argv,name", CLI_CASES, ids=[" ".join(a) for a, _ in CLI_CASES])
def test_bad_command_line(capsys, paths, argv, name):
    argv = [a.format(**paths) for a in argv]
    rc = main(argv)
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, name.format(**paths))


@pytest.mark.parametrize("body,name", TOML_CASES, ids=[b.splitlines()[0][:30] for b, _ in TOML_CASES])
def test_bad_parameter_file(tmp_path, capsys, body, name):
    f = tmp_path / "bad.toml"
    f.write_text(body)
    rc = main(["criteria", "--params", str(f)])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, name)


@pytest.mark.parametrize("raw", [b"\xff\xfe\x00\x01binary", bytes(range(256)), b"mu_s = 0.5\x00\n"])
def test_binary_parameter_file(tmp_path, capsys, raw):
    f = tmp_path / "binary.toml"
    f.write_bytes(raw)
    rc = main(["params", "--params", str(f)])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, "binary.toml")


def test_large_parameter_file(tmp_path, capsys):
    f = tmp_path / "big.toml"
    f.write_text("# padding\n" * 200_000)
    rc = main(["params", "--params", str(f)])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, "big.toml")


def test_unwritable_output_file(tmp_path, capsys):
    """Refused before the work where the permissions show it, else when writing."""
    f = tmp_path / "ro.json"
    f.write_text("{}")
    f.chmod(0o444)
    target = "/proc/version" if os.geteuid() == 0 else str(f)  # root may write a 0444 file, not /proc
    rc = main(["criteria", "-o", target])
    out, err = capsys.readouterr()
    assert rc == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and f"-o {target}" in err


@pytest.mark.parametrize("cell", ["presets = 5\n", "mu_lyap = 0.9\n"])
def test_bad_notebook_parameter(cell):
    """papermill's injected cell defines a name the page does not declare."""
    own = "# Parameters of this page\nmu_s = 0.85\npresets_ = ['fundamental']\n"
    with pytest.raises(ValueError, match=cell.split(" =")[0]):
        check_parameters([own, "# Parameters\n" + cell])


@pytest.mark.parametrize("argv,name", [
    (["simulate", "--t-end", "1", "--n-out", "5", "--dt", "1e-300"], "--dt"),
    (["poincare", "--value", "nan"], "--value"),
    (["bifurcation", "--param", "name"], "--param"),
    (["params", "--set", "k_a=1e999"], "k_a"),
])
def test_bad_input_through_the_entry_point(argv, name):
    r = subprocess.run([sys.executable, "-m", "brakelib", *argv], capture_output=True, text=True, timeout=120)
    assert_one_line_error(r.returncode, r.stdout, r.stderr, name)


@pytest.mark.parametrize("argv,name", [
    (["criteria", "--set", "alpha_mu=1e308"], "alpha_mu"),
    (["criteria", "--set", "k_H=1e308"], "k_H"),
    (["criteria", "--set", "beta_mu=1e-308"], "beta_mu"),
    (["criteria", "--set", "V=1e-308"], "V"),
])
def test_overflow_in_the_closed_forms_is_undefined_with_its_reason(capsys, argv, name):
    """Magnitudes that overflow double precision inside eqs. (8)-(21): each entry that
    cannot be computed says 'undefined' with a reason naming the parameter, nothing
    prints inf or nan, and JSON has null beside the reason."""
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "undefined" in out and f"{name}=" in out, out
    assert not {"nan", "inf", "-inf"} & set(out.lower().replace("(", " ").replace(")", " ").split()), out
    assert main(argv + ["--json"]) == 0
    d = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"non-finite {c} in JSON"))
    undefined = [k for k, v in d.items() if v is None and f"{k}_reason" in d]
    assert undefined and all(name + "=" in d[f"{k}_reason"] for k in undefined), d


def test_unexpected_error_is_one_line_exit_1(capsys, monkeypatch):
    """A bug (not an input error) prints one line and exits 1; --debug adds the traceback."""
    def broken(prm):
        raise TypeError("simulated bug")

    monkeypatch.setattr("brakelib.model.criteria.criteria_summary", broken)
    assert main(["criteria"]) == 1
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and "TypeError: simulated bug" in err
    assert "Traceback" not in err and "--debug" in err
    assert main(["--debug", "criteria"]) == 1
    assert "Traceback" in capsys.readouterr().err
    assert main(["criteria", "--debug"]) == 1
    assert "Traceback" in capsys.readouterr().err


@pytest.mark.parametrize("argv,name", [
    (["params", "--params", "/dev/zero"], "/dev/zero"),
    (["criteria", "-o", "/dev/full"], "-o /dev/full"),
])
def test_special_files(capsys, argv, name):
    """A device is not a parameter file (reading /dev/zero would never end); a full
    disk is reported naming the option."""
    if not os.path.exists(argv[-1]):
        pytest.skip(f"no {argv[-1]}")
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1 and name in err


def test_divergence_names_the_changed_parameter(capsys):
    rc = main(["lyapunov", "--set", "k_H=1e12", "--method", "rk4", "--t-transient", "0", "--t-total", "1"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "diverged" in err and "k_H=" in err
