"""``brakelib params`` and ``brakelib criteria``: through ``python -m brakelib``
(a few subprocess runs) and in-process through :func:`brakelib.cli.main`."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import pytest

from brakelib import presets
from brakelib.cli import main
from brakelib.model.criteria import criteria_summary
from brakelib.model.presets import FIELDS

CRITERIA_KEYS = {"zeta_c", "k_mu1", "k_mu2", "Delta", "coupling", "c_si", "c_eff", "mu_crit_stiffness",
                 "mu_crit_negative_sliding", "params", "brake", "verdict", "mu_crit", "mu_crit_criterion",
                 "squeal_frequency_hz", "growth_rate", "limit_cycle_velocity_amplitude",
                 "limit_cycle_displacement_amplitude"}


def run_module(*args, cwd=None):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "brakelib", *args], capture_output=True, text=True,
                          timeout=120, env=env, cwd=cwd)


def run_main(capsys, *args):
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


def check_criteria_keys(d):
    keys = set(d)
    extra = keys - CRITERIA_KEYS
    assert CRITERIA_KEYS <= keys, CRITERIA_KEYS - keys
    assert all(k == "limit_cycle_reason" or k.endswith("_reason") and k[: -len("_reason")] in CRITERIA_KEYS
               for k in extra), extra


def assert_one_line_error(rc, out, err, *names):
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert any(n in lines[0] for n in names), (names, lines[0])


# ---------------------------------------------------------------------------
# subprocess: the real entry point
def test_module_params_real_json():
    r = run_module("params", "--preset", "real", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert set(d) == {"preset", "brake", "params", "fields"}
    assert d["preset"] == "real"
    assert list(d["params"]) == list(FIELDS) + ["unilateral"]
    assert d["params"] == presets.real().as_dict()
    assert set(d["fields"]) == set(FIELDS)
    assert all(set(v) == {"symbol", "unit", "description", "allowed"} for v in d["fields"].values())


@pytest.mark.parametrize("name", ["fundamental", "real"])
def test_module_criteria_json(name):
    r = run_module("criteria", "--preset", name, "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    check_criteria_keys(d)
    want = criteria_summary(presets.preset(name))
    for k, v in want.items():
        if isinstance(v, float):
            assert d[k] == pytest.approx(v, rel=1e-14), k
        else:
            assert d[k] == v, k
    assert d["params"] == presets.preset(name).as_dict()
    if name == "real":
        assert d["coupling"] == "stiffness" and d["mu_crit_negative_sliding"] is not None
    else:
        assert d["mu_crit_negative_sliding"] is None and d["mu_crit_negative_sliding_reason"]


def test_module_bad_value_is_not_evaluated():
    r = run_module("criteria", "--set", 'mu_s=__import__("os")')
    assert_one_line_error(r.returncode, r.stdout, r.stderr, "mu_s")
    assert "not a number" in r.stderr


def test_module_text_output():
    r = run_module("criteria", "--preset", "real")
    assert r.returncode == 0, r.stderr
    assert "mu_crit_stiffness" in r.stdout and "stiffness" in r.stdout
    assert "brake: real" in r.stdout


# ---------------------------------------------------------------------------
# in-process
def test_main_params_and_criteria_json(capsys):
    rc, out, err = run_main(capsys, "params", "--preset", "real", "--json")
    assert rc == 0 and err == ""
    assert json.loads(out)["params"] == presets.real().as_dict()
    rc, out, err = run_main(capsys, "criteria", "--preset", "real", "--json")
    assert rc == 0
    d = json.loads(out)
    check_criteria_keys(d)
    assert d["mu_crit_stiffness"] == pytest.approx(0.33119, abs=1e-4)


def test_default_preset_is_fundamental(capsys):
    rc, out, _ = run_main(capsys, "params", "--json")
    assert rc == 0 and json.loads(out)["params"] == presets.fundamental().as_dict()


def test_set_overrides(capsys):
    rc, out, err = run_main(capsys, "params", "--preset", "real", "--json", "--set", "mu_s=0.6",
                            "--set", "theta_deg=20", "--set", "c_a = 1e3", "--set", "unilateral=true")
    assert rc == 0, err
    d = json.loads(out)["params"]
    assert d["mu_s"] == 0.6 and d["c_a"] == 1e3 and d["unilateral"] is True
    assert d["theta"] == pytest.approx(math.radians(20), rel=1e-15)
    # the last --set wins
    rc, out, _ = run_main(capsys, "params", "--json", "--set", "mu_s=0.6", "--set", "mu_s=0.7")
    assert json.loads(out)["params"]["mu_s"] == 0.7
    # brake pressure goes through eq. (29)
    rc, out, _ = run_main(capsys, "params", "--preset", "real", "--json", "--set", "p=40")
    d = json.loads(out)["params"]
    assert d["k_H"] == pytest.approx(1.131e9 * 2, rel=1e-14)
    # the criteria follow the overrides
    rc, out, _ = run_main(capsys, "criteria", "--preset", "real", "--json", "--set", "mu_s=0.3")
    d = json.loads(out)
    assert d["coupling"] == "viscous" and d["params"]["mu_s"] == 0.3
    want = json.loads(json.dumps(criteria_summary(presets.real(mu_s=0.3)) | {"params": d["params"]}))
    assert {k: d[k] for k in want} == want


def test_params_file(tmp_path, capsys):
    f = tmp_path / "brake.toml"
    f.write_text('preset = "real"\nmu_s = 0.5\ntheta_deg = 15.0\nN = 200\nunilateral = true\n')
    rc, out, err = run_main(capsys, "params", "--params", str(f), "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["preset"] == "real"
    p = d["params"]
    assert p["mu_s"] == 0.5 and p["N"] == 200.0 and p["k_a"] == 9.078e8 and p["unilateral"] is True
    assert p["theta"] == pytest.approx(math.radians(15.0), rel=1e-15)
    # --set is applied after the file; --preset wins over the file's preset
    rc, out, _ = run_main(capsys, "params", "--params", str(f), "--set", "mu_s=0.9", "--json")
    assert json.loads(out)["params"]["mu_s"] == 0.9
    rc, out, _ = run_main(capsys, "params", "--params", str(f), "--preset", "fundamental", "--json")
    p = json.loads(out)["params"]
    assert p["k_a"] == 17.93 and p["mu_s"] == 0.5
    # a [params] table is accepted too
    g = tmp_path / "table.toml"
    g.write_text('[params]\npreset = "real"\nmu_s = 0.45\n')
    rc, out, _ = run_main(capsys, "criteria", "--params", str(g), "--json")
    d = json.loads(out)
    assert rc == 0 and d["params"]["mu_s"] == 0.45 and d["params"]["k_a"] == 9.078e8


def test_output_file(tmp_path, capsys):
    o = tmp_path / "out.json"
    rc, out, _ = run_main(capsys, "criteria", "--preset", "real", "-o", str(o))
    assert rc == 0 and "mu_crit_stiffness" in out  # text on stdout
    d = json.loads(o.read_text())
    check_criteria_keys(d)


@pytest.mark.parametrize("setting,names", [
    ("bogus=1", ["bogus"]),
    ("Mu_s=0.5", ["Mu_s"]),
    ("mu_s=-1", ["mu_s"]),
    ("mu_s=0", ["mu_s"]),
    ("mu_k=1", ["mu_k"]),
    ("delta_a=0.5", ["delta_a"]),
    ("c_a=-3", ["c_a"]),
    ("theta=2", ["theta"]),
    ("theta_deg=95", ["theta"]),
    ("theta_A_deg=-1", ["theta_A"]),
    ("p=0", ["p="]),
    ('mu_s=__import__("os")', ["mu_s"]),
    ("k_a=abc", ["k_a"]),
    ("k_a=", ["k_a"]),
    ("k_a=1e", ["k_a"]),
    ("k_a=nan", ["k_a"]),
    ("k_a=inf", ["k_a"]),
    ("unilateral=maybe", ["unilateral"]),
    ("mu_s", ["mu_s"]),  # no '='
])
@pytest.mark.parametrize("command", ["params", "criteria"])
def test_bad_set_exits_2_with_one_line(capsys, command, setting, names):
    rc, out, err = run_main(capsys, command, "--set", setting)
    assert_one_line_error(rc, out, err, *names)
    assert err.startswith(f"brakelib {command}: error:")


@pytest.mark.parametrize("body,names", [
    ("bogus = 1\n", ["bogus"]),
    ('mu_s = "0.5"\n', ["mu_s"]),
    ("mu_s = true\n", ["mu_s"]),
    ("mu_s = -0.5\n", ["mu_s"]),
    ('unilateral = "yes"\n', ["unilateral"]),
    ("mu_s = [0.5]\n", ["mu_s"]),
    ('preset = "nope"\n', ["preset"]),
    ("mu_s = = 1\n", ["TOML", "toml"]),
])
def test_bad_params_file_exits_2_with_one_line(tmp_path, capsys, body, names):
    f = tmp_path / "bad.toml"
    f.write_text(body)
    rc, out, err = run_main(capsys, "criteria", "--params", str(f))
    assert_one_line_error(rc, out, err, *names)


def test_missing_params_file(tmp_path, capsys):
    rc, out, err = run_main(capsys, "params", "--params", str(tmp_path / "missing.toml"))
    assert_one_line_error(rc, out, err, "missing.toml")


def test_bad_preset_is_an_argparse_error(capsys):
    rc, out, err = run_main(capsys, "criteria", "--preset", "nope")
    assert_one_line_error(rc, out, err, "--preset")
    assert "nope" in err


def test_criteria_with_theta_A_zero(capsys):
    rc, out, err = run_main(capsys, "criteria", "--set", "theta_A=0", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["k_mu2"] is None and d["mu_crit_negative_sliding"] is None


# ---------------------------------------------------------------------------
# what the outputs say
def test_criteria_verdict_line(capsys):
    rc, out, _ = run_main(capsys, "criteria", "--preset", "real", "--json")
    d = json.loads(out)
    lowest = min(d["mu_crit_stiffness"], d["mu_crit_negative_sliding"])
    assert d["mu_crit"] == lowest
    assert d["verdict"] == f"mu_s = 0.8 above mu_crit = {lowest:.4g} (eq. 19, stiffness coupling): chaotic squeal possible"
    rc, out, _ = run_main(capsys, "criteria", "--preset", "real")
    assert out.strip().splitlines()[-1] == "verdict: " + d["verdict"]
    rc, out, _ = run_main(capsys, "criteria", "--preset", "real", "--set", "mu_s=0.3", "--json")
    assert json.loads(out)["verdict"].endswith("no chaotic squeal predicted")
    # k_a/m_a < k_b/m_b: eq. (19) has no root; the fundamental nominal case has no eq. (21) root either
    rc, out, _ = run_main(capsys, "criteria", "--set", "k_a=1", "--json")
    d = json.loads(out)
    if d["mu_crit_stiffness"] is None and d["mu_crit_negative_sliding"] is None:
        assert d["mu_crit"] is None and "neither criterion exists" in d["verdict"]


@pytest.mark.parametrize("prm", [presets.real(), presets.real().with_damping(0.1), presets.fundamental(),
                                 presets.fundamental(mu_s=0.85)], ids=["real", "real10", "fund", "fund085"])
def test_squeal_frequency_matches_numerical_eigenvalues(prm):
    """The linear squeal frequency of eq. (13)'s modes against numpy.linalg.eig of the
    4 x 4 system: the eigenvalue with the largest real part."""
    import numpy as np

    from brakelib.cli.core import squeal_prediction
    from brakelib.model.stability import full_eigenvalues

    ev = full_eigenvalues(prm)
    want = abs(ev[np.argmax(ev.real)].imag) / (2 * np.pi)
    assert squeal_prediction(prm)["squeal_frequency_hz"] == pytest.approx(want, rel=0.02)


def test_criteria_text_gives_frequency_and_amplitude(capsys):
    rc, out, _ = run_main(capsys, "criteria", "--json")
    d = json.loads(out)
    rc, text, _ = run_main(capsys, "criteria")
    assert f"{d['squeal_frequency_hz']:.6g} Hz" in text
    assert f"{d['limit_cycle_velocity_amplitude']:.4g} m/s" in text


def test_brake_from_a_file_is_named_by_the_file(tmp_path, capsys):
    f = tmp_path / "my_brake.toml"
    f.write_text('preset = "real"\nc_a = 360.0\nc_b = 1300.0\n')
    for command in ("params", "criteria"):
        rc, out, _ = run_main(capsys, command, "--params", str(f))
        assert rc == 0 and out.splitlines()[0].startswith(f"brake: {f} (from preset real)"), out
        assert "brake: real " not in out
        rc, out, _ = run_main(capsys, command, "--params", str(f), "--json")
        assert json.loads(out)["brake"] == f"{f} (from preset real)"


def test_set_after_file_replaces_the_same_angle(tmp_path, capsys):
    f = tmp_path / "b.toml"
    f.write_text("theta_A = 0.1\n")
    rc, out, err = run_main(capsys, "params", "--params", str(f), "--set", "theta_A_deg=5", "--json")
    assert rc == 0, err
    assert json.loads(out)["params"]["theta_A"] == pytest.approx(math.radians(5), rel=1e-15)


def test_params_text_lists_allowed_ranges(capsys):
    rc, out, _ = run_main(capsys, "params")
    for k, f in FIELDS.items():
        line = next(li for li in out.splitlines() if li.startswith(k + " "))
        assert f.allowed in line


def test_non_finite_results_become_null_with_reason(capsys):
    rc, out, err = run_main(capsys, "criteria", "--set", "V=1e-308", "--json")
    assert rc == 0, err
    d = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-finite {c} in JSON"))
    for k, v in d.items():
        if v is None and not k.endswith("_reason") and not k.startswith("limit_cycle_"):
            assert d.get(f"{k}_reason"), k
    assert "V=1e-308" in err  # the warning names the parameter that overflowed
    rc, out, _ = run_main(capsys, "criteria", "--set", "V=1e-308")
    assert not any(w in out.lower().split() for w in ("nan", "inf", "-inf"))


@pytest.mark.parametrize("text,want", [
    ("x = nan m/s", "x = undefined m/s"), ("(inf)", "(undefined)"), ("-inf", "undefined"), ("NaN", "undefined"),
    ("nan.toml", "nan.toml"), ("a/inf/b", "a/inf/b"), ("infinite", "infinite"), ("value inf.", "value undefined."),
])
def test_scrub_replaces_only_non_finite_numbers(text, want):
    from brakelib.cli import scrub

    assert scrub(text) == want
