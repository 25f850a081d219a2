"""Table 1 presets and the validation of :class:`brakelib.presets.Params`.

References: the numbers are typed in from Table 1 of the paper (not read back
from the library); eq. (29) k_H = k_H0 p^(1/2) is applied by hand.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.special import lambertw

from brakelib import presets
from brakelib.model.presets import FIELDS, Params, PressureModel

# Table 1, typed from the paper.  theta_A of the fundamental model is left out:
# the paper prints 0, the preset uses the 'kmu2' candidate (tested below).
TABLE1 = {
    "fundamental": dict(m_a=1.0, m_b=0.866, k_a=17.93, k_b=2.656, c_a=0.3, c_b=0.26, k_H=20.0,
                        theta_deg=21.14, mu_s=0.5, mu_k=0.83, alpha_mu=300.0, beta_mu=1.0,
                        N=40.0, V=1.047),
    "real": dict(m_a=2.716, m_b=9.815, k_a=9.078e8, k_b=2.442e9, c_a=3.6e3, c_b=1.3e4, k_H=1.131e9,
                 theta_deg=17.35, theta_A=0.100, mu_s=0.8, mu_k=0.83, alpha_mu=1000.0, beta_mu=1.0,
                 N=100.0, V=0.628, p=10.0),
}


def _mu_ref(z, p):
    """Eq. (5), written independently of brakelib.friction."""
    return p.mu_s * np.tanh(p.alpha_mu * z) * (p.mu_k + (1 - p.mu_k) / np.cosh(p.beta_mu * z))


def _zeta_c_ref(p):
    """Eq. (10), written independently."""
    a, b = p.alpha_mu, p.beta_mu
    return lambertw(8 * (a / b) ** 2 / (1 - p.mu_k)).real / (2 * a)


def _kmu2_ref(p):
    """Eq. (22), written independently."""
    t2 = 2 * p.theta_A
    return (_mu_ref(t2, p) - p.mu_s) * _zeta_c_ref(p) / t2


# ---------------------------------------------------------------------------
# Table 1
@pytest.mark.parametrize("name", ["fundamental", "real"])
def test_presets_match_table1(name):
    prm = presets.preset(name)
    for key, want in TABLE1[name].items():
        if key == "theta_deg":
            assert prm.theta == pytest.approx(math.radians(want), rel=1e-15)
            assert prm.theta_deg == pytest.approx(want, rel=1e-14)
        else:
            assert getattr(prm, key) == pytest.approx(want, rel=1e-15), key
    assert prm.delta_a == -1.0  # the documented decision (spragging needs delta_a = -1)
    assert prm.unilateral is False  # the paper's contact is bilateral
    assert prm.name == name


def test_fundamental_theta_A_choices():
    cand = presets.theta_A_candidates()
    assert cand["table"] == 0.0
    assert presets.fundamental("table").theta_A == 0.0
    assert presets.fundamental().theta_A == cand[presets.FUNDAMENTAL_THETA_A]
    assert presets.fundamental(0.05).theta_A == 0.05
    with pytest.raises(KeyError):
        presets.fundamental("nonsense")


def test_theta_A_candidates_invert_the_papers_numbers():
    """Each candidate reproduces the paper's number through eqs. (10), (22)
    evaluated here independently."""
    cand = presets.theta_A_candidates()
    base = presets.fundamental("table")
    zc = _zeta_c_ref(base)
    for key in ("kmu2", "text"):
        assert zc < cand[key] < 0.6
    # Table 1: k_mu2 = -5.62e-5 at mu_s = 0.5
    k2 = _kmu2_ref(base.replace(theta_A=cand["kmu2"]))
    assert k2 == pytest.approx(-5.62e-5, rel=1e-9)
    # Section 3.1: friction-slope damping k_mu2 N / (zeta_c V) = -0.99 N s/m at mu_s = 0.85
    pt = base.replace(theta_A=cand["text"], mu_s=0.85)
    assert _kmu2_ref(pt) * pt.N / (_zeta_c_ref(pt) * pt.V) == pytest.approx(-0.99, rel=1e-9)
    # the documented values (31.5 mrad, 179/190 mrad): coarse, to catch a wrong branch
    assert cand["kmu2"] == pytest.approx(0.0312, abs=5e-4)
    assert 0.15 < cand["text"] < 0.25


def test_preset_by_name_and_unknown_preset():
    assert presets.preset("real", mu_s=0.6).mu_s == 0.6
    assert presets.preset("real", mu_s=0.6).name == "real"
    with pytest.raises(ValueError, match="preset"):
        presets.preset("nope")


def test_V_c_is_eq1():
    prm = presets.real()
    assert prm.V_c == pytest.approx(0.628 * math.sin(0.1), rel=1e-15)


def test_as_dict_roundtrip_and_frozen():
    prm = presets.real()
    d = prm.as_dict()
    assert list(d) == list(FIELDS) + ["unilateral"]
    assert Params(**d) == prm
    with pytest.raises(dataclasses.FrozenInstanceError):
        prm.mu_s = 0.3  # type: ignore[misc]
    rows = prm.table()
    assert [r["name"] for r in rows] == list(FIELDS)
    assert all(r["value"] == getattr(prm, r["name"]) for r in rows)


# ---------------------------------------------------------------------------
# validation: every field, every bound, the field is named in the message
_POSITIVE = ["m_a", "m_b", "k_a", "k_b", "k_H", "N", "V", "alpha_mu", "beta_mu", "mu_s", "p"]
_BAD_ANY = [math.nan, math.inf, -math.inf, "abc", None, True, [1.0]]

_BAD = (
    [(k, v) for k in _POSITIVE for v in (0.0, -1.0, -1e-300)]
    + [(k, -1e-9) for k in ("c_a", "c_b")]
    + [("theta", v) for v in (0.0, -0.1, math.pi / 2, 2.0)]
    + [("theta_A", v) for v in (-1e-6, math.pi / 2, 3.0)]
    + [("mu_k", v) for v in (0.0, 1.0, -0.5, 1.5)]
    + [("delta_a", v) for v in (0.0, 0.5, 2.0, -2.0)]
    + [(k, v) for k in FIELDS for v in _BAD_ANY]
)


@pytest.mark.parametrize("field,value", _BAD, ids=[f"{k}={v!r}" for k, v in _BAD])
def test_every_bound_is_enforced_and_names_the_field(field, value):
    d = presets.real().as_dict()
    d[field] = value
    with pytest.raises(ValueError) as ei:
        Params(**d)
    assert str(ei.value).startswith(f"{field}="), str(ei.value)
    # the same through replace()
    with pytest.raises(ValueError) as ei:
        presets.real().replace(**{field: value})
    assert str(ei.value).startswith(f"{field}="), str(ei.value)


_GOOD_EDGES = [("c_a", 0.0), ("c_b", 0.0), ("theta_A", 0.0), ("delta_a", 1.0), ("delta_a", -1),
               ("mu_k", 1e-12), ("mu_k", 1 - 1e-12), ("theta", 1e-9), ("theta", math.pi / 2 - 1e-9),
               ("mu_s", 5), ("N", 1e-300)]


@pytest.mark.parametrize("field,value", _GOOD_EDGES)
def test_values_on_the_allowed_side_of_each_bound_are_accepted(field, value):
    prm = presets.real().replace(**{field: value})
    assert getattr(prm, field) == float(value)
    assert isinstance(getattr(prm, field), float)


def test_numeric_strings_are_converted_to_float():
    prm = presets.real().replace(mu_s="0.7")
    assert prm.mu_s == 0.7 and isinstance(prm.mu_s, float)


def test_unilateral_must_be_bool():
    assert presets.real(unilateral=True).unilateral is True
    for bad in ("yes", 1, 0.0, None):
        with pytest.raises(ValueError, match="^unilateral="):
            presets.real().replace(unilateral=bad)


def test_degree_conveniences():
    prm = presets.real().replace(theta_deg=20.0, theta_A_deg=3.0)
    assert prm.theta == pytest.approx(math.radians(20.0), rel=1e-15)
    assert prm.theta_A == pytest.approx(math.radians(3.0), rel=1e-15)
    assert prm.theta_deg == pytest.approx(20.0, rel=1e-14)
    assert prm.theta_A_deg == pytest.approx(3.0, rel=1e-14)
    with pytest.raises(ValueError, match="not both"):
        presets.real().replace(theta=0.3, theta_deg=20.0)
    with pytest.raises(ValueError, match="not both"):
        presets.real().replace(theta_A=0.1, theta_A_deg=2.0)
    # out of range in degrees: the message names the angle
    with pytest.raises(ValueError, match="^theta="):
        presets.real().replace(theta_deg=95.0)
    with pytest.raises(ValueError, match="^theta_A="):
        presets.real().replace(theta_A_deg=-1.0)
    with pytest.raises(ValueError, match="theta"):
        presets.real().replace(theta_deg="x")


def test_unknown_names_are_rejected_with_the_valid_list():
    with pytest.raises(ValueError) as ei:
        presets.real().replace(bogus=1.0)
    msg = str(ei.value)
    assert "'bogus'" in msg
    for k in list(FIELDS) + ["theta_deg", "theta_A_deg", "unilateral"]:
        assert k in msg
    with pytest.raises(ValueError, match="'Mu_s'"):  # names are case sensitive
        presets.real().replace(Mu_s=0.5)
    with pytest.raises(TypeError):
        Params(**{**presets.real().as_dict(), "bogus": 1.0})


def test_replace_leaves_other_fields_unchanged():
    a = presets.real()
    b = a.replace(mu_s=0.6)
    for k in FIELDS:
        if k != "mu_s":
            assert getattr(a, k) == getattr(b, k), k
    assert b.mu_s == 0.6
    assert a.mu_s == 0.8  # the original is untouched


# ---------------------------------------------------------------------------
# brake pressure, eq. (29)
@pytest.mark.parametrize("p_new", [2.5, 10.0, 40.0, 123.0])
def test_replace_p_applies_eq29(p_new):
    base = presets.real()
    prm = base.replace(p=p_new)
    assert prm.p == p_new
    assert prm.k_H == pytest.approx(1.131e9 * math.sqrt(p_new / 10.0), rel=1e-14)
    # k_H / p^(1/2) is the constant k_H0 of eq. (29)
    assert prm.k_H / math.sqrt(p_new) == pytest.approx(base.k_H / math.sqrt(base.p), rel=1e-14)
    # default pressure model keeps m_b and k_b (and everything else) fixed
    for k in FIELDS:
        if k not in ("p", "k_H"):
            assert getattr(prm, k) == getattr(base, k), k
    # and it is reversible
    assert prm.replace(p=10.0).k_H == pytest.approx(base.k_H, rel=1e-14)


def test_replace_p_with_explicit_k_H_overrides_eq29():
    prm = presets.real().replace(p=40.0, k_H=2e9)
    assert prm.p == 40.0 and prm.k_H == 2e9


def test_bad_pressure():
    for bad in (0.0, -1.0, math.nan, "x"):
        with pytest.raises(ValueError, match="^p="):
            presets.real().replace(p=bad)
        with pytest.raises(ValueError, match="^p="):
            presets.real().at_pressure(bad)


def test_custom_pressure_model():
    base = presets.real()
    model = PressureModel(k_H_exp=0.5, k_b_exp=1.0, m_b_exp=-0.25)
    prm = base.at_pressure(40.0, model)
    assert prm.k_H == pytest.approx(base.k_H * 4**0.5, rel=1e-14)
    assert prm.k_b == pytest.approx(base.k_b * 4.0, rel=1e-14)
    assert prm.m_b == pytest.approx(base.m_b * 4**-0.25, rel=1e-14)
    assert prm.k_a == base.k_a and prm.m_a == base.m_a


# ---------------------------------------------------------------------------
# damping scale (section 3.2)
@pytest.mark.parametrize("scale", [0.0, 0.1, 0.25, 1.0, 3.0])
def test_with_damping_keeps_ratio(scale):
    base = presets.real()
    prm = base.with_damping(scale)
    assert prm.c_a == pytest.approx(3.6e3 * scale, rel=1e-15)
    assert prm.c_b == pytest.approx(1.3e4 * scale, rel=1e-15)
    if scale > 0:
        assert prm.c_b / prm.c_a == pytest.approx(base.c_b / base.c_a, rel=1e-15)
        # the paper quotes c_b = 3.613 c_a; Table 1 gives 1.3e4 / 3.6e3 = 3.611
        assert prm.c_b / prm.c_a == pytest.approx(3.613, rel=1e-3)
    for k in FIELDS:
        if k not in ("c_a", "c_b"):
            assert getattr(prm, k) == getattr(base, k), k


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_with_damping_rejects_bad_scale(bad):
    with pytest.raises(ValueError, match="damping"):
        presets.real().with_damping(bad)


def test_params_from_mapping():
    base = presets.real()
    assert presets.params_from_mapping(base, {}) is base
    prm = presets.params_from_mapping(base, {"mu_s": 0.4, "theta_deg": 15.0})
    assert prm.mu_s == 0.4 and prm.theta == pytest.approx(math.radians(15.0))
    with pytest.raises(ValueError, match="bogus"):
        presets.params_from_mapping(base, {"bogus": 1})
