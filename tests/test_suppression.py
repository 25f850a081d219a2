"""Suppression of chaos (section 3.4, Table 2): root finder, 'not possible' rows, CLI."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from brakelib.cli import main
from brakelib.model.criteria import mu_crit_negative_sliding
from brakelib.model.friction import k_mu2, zeta_c
from brakelib.model.presets import real
from brakelib.book.table2 import PAPER_TABLE2, table2_normalisations
from brakelib.design.suppression import (TABLE2_PARAMETERS, SearchSettings, design_margin, mu_crit_of,
                                         required_change, smallest_combined_change, suppression_table)
from brakelib.model.stability import DEFAULT_NORMALISATION, NORMALISATIONS

NS = "negative-sliding"

# Table 2 (negative sliding, real brake at 10% damping, book settings) recorded from the Python
# implementation of commit 09f5e80, before the compiled kernels; c_si then used |m_i| ("modulus").
RECORDED_TABLE2 = {
    'm_a': (-62.70206745312904, 29.80080582182922, 'root', 'root'),
    'm_b': (-22.923450356574268, 168.9308801376002, 'root', 'root'),
    'k_a': (-24.392188414468468, 90.878254658952, 'root', 'root'),
    'k_b': (None, 32.70352972631878, 'none', 'root'),
    'c_a': (None, 6014.184534804808, 'none', 'root'),
    'c_b': (None, 7204.608890598408, 'none', 'root'),
    'k_H': (-77.76107504975272, 2784.1434033757446, 'root', 'root'),
    'p': (-95.0543021705727, 83082.83171235875, 'root', 'root'),
    'theta': (-97.99939279787868, 157.3653870341945, 'root', 'root'),
    'zeta_c': (None, 1234.5434958091887, 'none', 'vanishes'),
    'k_mu2': (-906990.9456431915, None, 'root', 'none'),
    'theta_A': (-92.51921364006547, None, 'vanishes', 'none'),
    'V': (-98.83597147649678, None, 'jump', 'none'),
    'N': (None, 8490.854775273687, 'none', 'jump'),
}
RECORDED_NOMINAL = 0.3323781274408944


@pytest.fixture(scope="module")
def nominal():
    return real().with_damping(0.1)


@pytest.fixture(scope="module")
def changes(nominal):
    return {name: required_change(nominal, name, 1.0, NS) for name in ("m_a", "k_b", "c_a")}


def test_overrides_keep_default_behaviour(nominal):
    ref = mu_crit_negative_sliding(nominal, hold_k_mu2=True).value
    assert mu_crit_negative_sliding(nominal, zeta_c_fixed=zeta_c(nominal), hold_k_mu2=True).value == \
        pytest.approx(ref, abs=1e-12)
    assert mu_crit_negative_sliding(nominal, k_mu2_fixed=k_mu2(nominal)).value == pytest.approx(ref, abs=1e-12)
    assert mu_crit_of(nominal, {"zeta_c": 1.0, "k_mu2": 1.0})[0] == pytest.approx(ref, abs=1e-12)
    # a larger zeta_c than V_c,o / V: negative sliding impossible, criterion absent
    assert not mu_crit_negative_sliding(nominal, zeta_c_fixed=0.2, hold_k_mu2=True).exists


@pytest.mark.parametrize("name,direction", [("m_a", "decrease"), ("m_a", "increase"), ("k_b", "increase"),
                                            ("c_a", "increase")])
def test_root_hits_target_and_short_of_it_stays_below(nominal, changes, name, direction):
    c = changes[name][direction]
    assert c.kind == "root" and c.pct is not None
    assert (c.pct < 0) == (direction == "decrease")
    v, _ = mu_crit_of(nominal, {name: c.factor}, NS, n_grid=400)
    assert abs(v - 1.0) <= 1e-6
    short = 1.0 + 0.999 * (c.factor - 1.0)
    v_short, _ = mu_crit_of(nominal, {name: short}, NS, n_grid=400)
    assert v_short < 1.0


def test_not_possible_has_no_crossing_on_fine_grid(nominal, changes):
    c = changes["k_b"]["decrease"]
    assert c.pct is None and c.kind == "none"
    lo, hi = c.searched
    pcts = np.concatenate([np.linspace(lo, hi, 100), -100 * (1 - np.geomspace(1e-4, 0.5, 30))])
    vals = [mu_crit_of(nominal, {"k_b": 1 + p / 100}, NS, n_grid=60)[0] for p in pcts if p > -100]
    assert max(vals) < 1.0


def test_stiffness_not_possible_for_parameters_outside_eq19(nominal):
    for name in ("c_a", "N", "V", "zeta_c"):
        ch = required_change(nominal, name, 1.0, "stiffness", max_factor=100)
        assert ch["decrease"].pct is None and ch["increase"].pct is None


def test_k_mu2_needs_change_of_sign(nominal):
    c = required_change(nominal, "k_mu2", 1.0, NS, direction="decrease")
    assert c.kind == "root" and c.pct < -100  # sign change, as Table 2's -789700%
    v, _ = mu_crit_of(nominal, {"k_mu2": c.factor}, NS, n_grid=400)
    assert abs(v - 1.0) <= 1e-6


def test_criterion_vanishing_is_an_edge(nominal):
    c = required_change(nominal, "zeta_c", 1.0, NS, direction="increase", max_factor=100)
    assert c.kind == "vanishes" and math.isinf(c.mu_crit) and c.mu_crit_before < 1.0
    # the edge is where V_c,o = zeta_c V
    assert c.factor * zeta_c(nominal) * nominal.V == pytest.approx(nominal.V_c, rel=1e-9)
    c2 = required_change(nominal, "zeta_c", 1.0, NS, direction="increase", max_factor=100,
                         no_negative_sliding="not-suppressed")
    assert c2.pct is None


def test_stiffness_table_close_to_paper(nominal):
    t = suppression_table(nominal, 1.0, "stiffness")
    d = t.as_dict()
    assert set(d) >= {"target", "criterion", "rows", "mu_crit_nominal", "margin"}
    assert [r["parameter"] for r in d["rows"]] == list(TABLE2_PARAMETERS)
    assert all(set(r) == {"parameter", "decrease_pct", "increase_pct"} for r in d["rows"])
    rows = {r["parameter"]: r for r in d["rows"]}
    for name, key in [("m_a", "decrease_pct"), ("m_a", "increase_pct"), ("m_b", "decrease_pct"),
                      ("k_a", "decrease_pct"), ("k_b", "increase_pct"), ("theta", "decrease_pct"),
                      ("theta", "increase_pct")]:
        paper = PAPER_TABLE2[name][0 if key == "decrease_pct" else 1]
        assert rows[name][key] == pytest.approx(paper, abs=3.0)
    assert d["margin"] == pytest.approx(d["mu_crit_nominal"] - nominal.mu_s)
    assert d["margin"] < 0  # the design as it stands is chaos-prone at mu_s = 0.8


def test_paper_table_covers_table2():
    assert set(PAPER_TABLE2) == set(TABLE2_PARAMETERS)
    assert PAPER_TABLE2["k_mu2"] == (-789700.0, None)
    assert PAPER_TABLE2["zeta_c"] == (None, None)


def test_design_margin(nominal):
    m = design_margin(nominal)
    assert m == pytest.approx(mu_crit_negative_sliding(nominal, hold_k_mu2=True).value - 0.8, abs=1e-9)


def test_bad_inputs_raise(nominal):
    with pytest.raises(ValueError, match="unknown parameter 'foo'"):
        required_change(nominal, "foo")
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="target"):
            required_change(nominal, "m_a", bad)
    with pytest.raises(ValueError, match="criterion"):
        suppression_table(nominal, criterion="nope")
    with pytest.raises(ValueError, match="unknown parameter"):
        suppression_table(nominal, parameters=("m_a", "bogus"))


def test_combined_change(nominal):
    r = smallest_combined_change(nominal, ("m_a", "k_a", "k_b"), criterion="stiffness")
    assert r.feasible and r.mu_crit >= 1.0 - 1e-6
    assert all(-50 <= v <= 50 for v in r.changes_pct.values())
    single = min(abs(math.log1p(c.pct / 100)) for n in ("m_a", "k_a", "k_b")
                 for c in required_change(nominal, n, 1.0, "stiffness").values() if c.pct is not None)
    assert r.norm <= single + 1e-6
    r2 = smallest_combined_change(nominal, ("m_a", "k_a"), bounds=(-1.0, 1.0), criterion="stiffness")
    assert not r2.feasible and "infeasible" in r2.message


def test_cli_json(capsys):
    rc = main(["suppress", "--preset", "real", "--damping-scale", "0.1", "--criterion", "stiffness", "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["target"] == 1.0 and d["criterion"] == "stiffness"
    assert all(set(r) == {"parameter", "decrease_pct", "increase_pct"} for r in d["rows"])
    assert len(d["rows"]) == len(TABLE2_PARAMETERS)


def test_cli_text(capsys):
    rc = main(["suppress", "--preset", "real", "--damping-scale", "0.1", "--criterion", "stiffness",
               "--parameters", "m_a,k_b"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "m_a" in out and "not possible" in out


def test_cli_shows_the_papers_columns_only_for_the_papers_brake(capsys):
    """The paper's Table 2 goes beside ours for the paper's real brake (at any damping
    scale) and not for another brake, in the text and in the JSON."""
    base = ["suppress", "--preset", "real", "--damping-scale", "0.1", "--criterion", "stiffness", "--parameters", "m_a"]
    for extra, shown in (([], True), (["--set", "k_H=5e8"], False)):
        assert main(base + extra) == 0
        assert ("paper dec" in capsys.readouterr().out) is shown
        assert main(base + extra + ["--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        assert ("paper" in d) is shown
        if shown:
            assert d["paper"]["m_a"] == {"decrease_pct": PAPER_TABLE2["m_a"][0], "increase_pct": PAPER_TABLE2["m_a"][1]}


@pytest.mark.parametrize("argv,option", [
    (["--target", "0"], "--target"), (["--target", "-2"], "--target"), (["--target", "nan"], "--target"),
    (["--target", "inf"], "--target"), (["--target", "abc"], "--target"),
    (["--criterion", "bogus"], "--criterion"), (["--parameters", "m_a,zz"], "zz"),
    (["--set", "zz=1"], "zz"),
])
def test_cli_bad_input_exit_2(capsys, argv, option):
    rc = main(["suppress", "--preset", "real", *argv])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0]


# ---------------------------------------------------------------------------
# the compiled path reproduces the former Python implementation
@pytest.fixture(scope="module")
def table_modulus(nominal):
    return suppression_table(nominal, normalisation="modulus")


def test_table2_identical_to_the_recorded_python_implementation(table_modulus):
    t = table_modulus
    assert t.mu_crit_nominal == pytest.approx(RECORDED_NOMINAL, rel=1e-12)
    assert f"{t.mu_crit_nominal:.4f}" == f"{RECORDED_NOMINAL:.4f}"
    assert [r.parameter for r in t.rows] == list(RECORDED_TABLE2)
    for r in t.rows:
        dec, inc, kdec, kinc = RECORDED_TABLE2[r.parameter]
        assert (r.decrease.kind, r.increase.kind) == (kdec, kinc), r.parameter
        for got, want in ((r.decrease_pct, dec), (r.increase_pct, inc)):
            assert (got is None) == (want is None), r.parameter
            if want is not None:
                assert f"{got:+.1f}%" == f"{want:+.1f}%"  # the digits the book prints
                assert got == pytest.approx(want, rel=1e-9), r.parameter
    assert "(c_si: modulus)" in t.text()


def test_normalisations_side_by_side(nominal, table_modulus):
    cmp = table2_normalisations(nominal)
    assert cmp.normalisations == NORMALISATIONS
    assert len(cmp.cells) == 28 and {c.direction for c in cmp.cells} == {"decrease", "increase"}
    for c in cmp.cells:
        assert c.paper == PAPER_TABLE2[c.parameter][0 if c.direction == "decrease" else 1]
        for n in NORMALISATIONS:
            row = next(r for r in cmp.tables[n].rows if r.parameter == c.parameter)
            ours = row.decrease_pct if c.direction == "decrease" else row.increase_pct
            assert c.ours[n] == ours
            if ours is None or c.paper is None:
                assert c.rel_diff[n] is None
            else:
                assert c.rel_diff[n] == pytest.approx(abs(ours - c.paper) / abs(c.paper), rel=1e-12)
    # the "modulus" column is the table computed directly
    assert [r.decrease_pct for r in cmp.tables["modulus"].rows] == [r.decrease_pct for r in table_modulus.rows]
    s = cmp.summary()
    # the notebook's count (cells not blank on both sides, within 10%) under "modulus"
    hits = sum(c.within("modulus") for c in cmp.cells)
    assert s["modulus"]["within_10pct"] == hits and s["modulus"]["compared"] == 20
    # the documented decision: the default is the normalisation with the most cells within 10%
    # and the most cells closest to the paper
    best = max(NORMALISATIONS, key=lambda n: (s[n]["within_10pct"], s[n]["closest"]))
    assert best == DEFAULT_NORMALISATION
    assert "k_H" in cmp.differing_rows() and "theta_A" not in cmp.differing_rows()
    assert all(n in cmp.text() for n in NORMALISATIONS)


def test_search_settings_validate():
    SearchSettings()
    for bad in ({"target": 0}, {"criterion": "x"}, {"no_negative_sliding": "maybe"}, {"normalisation": "abs"},
                {"max_factor": 1.0}, {"min_factor": 0.0}, {"per_decade": 0}, {"n_grid": 1}):
        with pytest.raises(ValueError, match=next(iter(bad)).split("_")[0]):
            SearchSettings(**bad)
    with pytest.raises(ValueError, match="no_negative_sliding"):
        mu_crit_of(real(), None, NS, no_negative_sliding="maybe")


@pytest.fixture(scope="module")
def sensitivity(nominal):
    from brakelib.design.suppression import table2_sensitivity

    return table2_sensitivity(nominal, target=1.0, step=0.1, parameters=("m_a", "k_b", "theta", "theta_A"))


def test_sensitivity_base_is_the_table_and_a_higher_target_needs_a_larger_change(nominal, sensitivity):
    # the smallest change reaching mu_crit >= 1.1 also reaches 1.0, so it is never smaller than 1.0's, and 1.0's
    # never smaller than 0.9's: true of a search that finds the smallest change, false of one that does not
    base = suppression_table(nominal, target=1.0, parameters=("m_a", "k_b", "theta", "theta_A"))
    assert [(r.decrease_pct, r.increase_pct) for r in sensitivity.base.rows] == \
        [(r.decrease_pct, r.increase_pct) for r in base.rows]
    lo, hi = sensitivity.tables["target -10%"], sensitivity.tables["target +10%"]
    compared = 0
    for rl, rb, rh in zip(lo.rows, base.rows, hi.rows):
        for attr in ("decrease_pct", "increase_pct"):
            vals = [getattr(r, attr) for r in (rl, rb, rh)]
            if all(v is not None for v in vals):
                mags = [abs(math.log1p(v / 100)) for v in vals]
                assert mags[0] <= mags[1] + 1e-9 <= mags[2] + 2e-9, (rb.parameter, attr, vals)
                compared += 1
    assert compared >= 4
    for r in base.rows:
        for d, v in (("decrease", r.decrease_pct), ("increase", r.increase_pct)):
            a, b = sensitivity.spread(r.parameter, d)
            assert (a is None) == (v is None) or not sensitivity.possible_everywhere(r.parameter, d)
            if v is not None:
                assert a <= v <= b


def test_more_damping_needs_a_smaller_mass_change(sensitivity):
    # eq. (21): damping adds to the stabilising side, so the m_a increase that reaches the target shrinks
    up = next(r for r in sensitivity.tables["damping +10%"].rows if r.parameter == "m_a").increase_pct
    down = next(r for r in sensitivity.tables["damping -10%"].rows if r.parameter == "m_a").increase_pct
    assert up < down


@pytest.mark.parametrize("step", [0, 1, -0.1, float("nan"), "10%"])
def test_sensitivity_step_is_validated(nominal, step):
    from brakelib.design.suppression import table2_sensitivity

    with pytest.raises(ValueError, match="step="):
        table2_sensitivity(nominal, step=step)


def test_spread_names_bad_arguments(sensitivity):
    with pytest.raises(ValueError, match="direction="):
        sensitivity.spread("m_a", "up")
    with pytest.raises(ValueError, match="parameter="):
        sensitivity.spread("m_b", "increase")


def test_combined_change_applied_moves_exactly_its_parameters(nominal):
    r = smallest_combined_change(nominal, ("m_a", "k_a", "k_b"), criterion="stiffness")
    after = r.applied(nominal)
    for name in ("m_a", "k_a", "k_b"):
        assert getattr(after, name) == pytest.approx(getattr(nominal, name) * (1 + r.changes_pct[name] / 100), rel=1e-12)
    assert after.replace(m_a=nominal.m_a, k_a=nominal.k_a, k_b=nominal.k_b) == nominal
    assert mu_crit_of(after, None, "stiffness")[0] >= 1.0 - 1e-6
    bad = smallest_combined_change(nominal, ("m_a", "k_a"), bounds=(-1.0, 1.0), criterion="stiffness")
    with pytest.raises(ValueError, match="not feasible"):
        bad.applied(nominal)
