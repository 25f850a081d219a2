"""Property-based tests (Hypothesis): arbitrary finite and non-finite values given to
:class:`brakelib.Params` or to the command line never give a traceback or a
non-finite output; a refusal names the input."""
from __future__ import annotations

import contextlib
import io
import json
import math
import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from brakelib.cli import _ArgumentError, build_parser, main
from brakelib.model.params import FIELDS, Params
from brakelib.model.presets import fundamental, real

SETTINGS = settings(max_examples=60, deadline=None, database=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
NONFINITE_WORD = re.compile(r"(?<![A-Za-z0-9_])[-+]?(nan|inf|infinity)(?![A-Za-z0-9_])", re.IGNORECASE)

any_float = st.floats(allow_nan=True, allow_infinity=True) | st.floats(min_value=-1e300, max_value=1e300)
wide_positive = st.floats(min_value=1e-300, max_value=1e300, allow_nan=False, allow_infinity=False)
any_value = (any_float | st.integers(min_value=-10**400, max_value=10**400) | st.booleans() | st.none()
             | st.text(max_size=8) | st.lists(st.floats(), max_size=2))
text_value = (st.text(max_size=12) | st.sampled_from(["nan", "-inf", "inf", "1e400", "-0", "1e-400", "0x10", "1_0",
                                                        "  3 ", "NaN", "Infinity", "1e308", "-1e308"])
              | any_float.map(repr))


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


@SETTINGS
@given(name=st.sampled_from(sorted(FIELDS)), value=any_value, base=st.sampled_from([fundamental, real]))
def test_params_accepts_only_finite_values_in_range(name, value, base):
    fields = base().as_dict()
    fields[name] = value
    try:
        prm = Params(**fields)
    except ValueError as e:
        assert name in str(e) and ("must" in str(e))
        return
    assert all(math.isfinite(getattr(prm, k)) for k in FIELDS)
    assert getattr(prm, name) == float(value)


@SETTINGS
@given(name=st.sampled_from(sorted(FIELDS) + ["theta_deg", "theta_A_deg", "unilateral", "bogus"]), value=any_value)
def test_params_replace_raises_only_value_error(name, value):
    try:
        prm = fundamental().replace(**{name: value})
    except ValueError as e:
        assert name.replace("_deg", "") in str(e) or name in str(e)
        return
    assert all(math.isfinite(getattr(prm, k)) for k in FIELDS)


@SETTINGS
@given(name=st.sampled_from(sorted(FIELDS) + ["theta_deg", "theta_A_deg", "unilateral"]), text=text_value,
       command=st.sampled_from(["params", "criteria"]), preset=st.sampled_from(["fundamental", "real"]))
def test_set_any_text_gives_a_finite_result_or_one_line_error(name, text, command, preset):
    rc, out, err = run([command, "--preset", preset, "--set", f"{name}={text}", "--json"])
    assert "Traceback" not in err
    if rc == 2:
        assert out == "" and len(err.strip().splitlines()) == 1 and name in err
        return
    assert rc == 0, err
    json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(AssertionError(c)))


@settings(SETTINGS, max_examples=20)
@given(values=st.fixed_dictionaries({k: wide_positive for k in ("m_a", "m_b", "k_a", "k_b", "k_H", "N", "V",
                                                                  "alpha_mu", "beta_mu")}),
       mu_s=st.floats(min_value=1e-3, max_value=5.0))
def test_criteria_never_print_non_finite_numbers(values, mu_s):
    sets = [x for k, v in values.items() for x in ("--set", f"{k}={v!r}")] + ["--set", f"mu_s={mu_s!r}"]
    for fmt in ([], ["--json"]):
        rc, out, err = run(["criteria", "--preset", "real", *sets, *fmt])
        assert rc in (0, 2), err
        assert "Traceback" not in err
        if rc == 2:
            assert out == "" and len(err.strip().splitlines()) == 1
            continue
        assert not NONFINITE_WORD.search(out), out
        if fmt:
            d = json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(AssertionError(c)))
            for k, v in d.items():
                if v is None and not k.endswith("_reason") and k not in ("mu_crit", "mu_crit_criterion"):
                    assert f"{k}_reason" in d or k.startswith("limit_cycle_"), k


TYPED_OPTIONS = [("simulate", "--t-end"), ("simulate", "--dt"), ("simulate", "--n-out"), ("simulate", "--t-transient"),
                 ("lyapunov", "--t-total"), ("lyapunov", "--renorm-every"), ("lyapunov", "--n-blocks"),
                 ("poincare", "--value"), ("poincare", "--n-points"), ("bifurcation", "--steps"),
                 ("onset", "--tol"), ("onset", "--n-coarse"), ("suppress", "--target"), ("suppress", "--max-factor")]


@SETTINGS
@given(option=st.sampled_from(TYPED_OPTIONS), text=text_value)
def test_parser_accepts_only_finite_values(option, text):
    command, flag = option
    parser = build_parser()
    try:
        args = parser.parse_args([command, flag, text])
    except _ArgumentError as e:
        assert flag in str(e) and "\n" not in str(e)
        return
    value = getattr(args, flag.lstrip("-").replace("-", "_"))
    assert isinstance(value, (int, float)) and math.isfinite(value)
