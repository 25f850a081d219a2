"""Period estimate, bifurcation diagram, chaos onset."""
import numpy as np
import pytest

from brakelib import presets
from brakelib.dynamics.bifurcation import (bifurcation_diagram, bifurcation_point, estimate_period, section_drift,
                                          param_setter)
from brakelib.dynamics.onset import chaos_onset


def test_estimate_period_synthetic():
    rng = np.random.default_rng(0)
    cyc = rng.normal(size=(3, 4))
    pts = np.tile(cyc, (30, 1)) + 1e-9 * rng.normal(size=(90, 4))
    assert estimate_period(pts, K=60) == 3
    assert estimate_period(rng.normal(size=(100, 4)), K=64) == 0
    assert estimate_period(np.zeros((1, 4))) == -1
    assert estimate_period(np.tile([[1.0, 2.0]], (10, 1))) == 1
    # a decaying spiral's crossings never repeat, but it is a transient, not chaos
    k = np.arange(100)
    spiral = np.column_stack([0.97**k * np.cos(k), 0.97**k * np.sin(k), 0.97**k])
    assert estimate_period(spiral, K=64) == -2
    # stationary noise of the same size stays aperiodic
    assert estimate_period(np.column_stack([np.cos(k), np.sin(k), np.cos(2.1 * k)]), K=64) == 0


def test_param_setter():
    from brakelib.model import equilibrium, families, pack

    base = presets.real()
    # by name, the brake's system at the value: its parameter vector and its own equilibrium
    for name, v, expected in (("damping", 0.5, base.with_damping(0.5)), ("mu_s", 0.7, base.replace(mu_s=0.7)),
                              ("p", 40.0, base.at_pressure(40.0)), ("theta_deg", 25.0, base.replace(theta_deg=25.0))):
        s = param_setter(name)(base, v)
        np.testing.assert_array_equal(s.p, pack(expected))
        np.testing.assert_array_equal(s.equilibrium, equilibrium(expected).y)
    assert families.set_parameter(base, "damping", 0.5).c_a == pytest.approx(1800.0)
    assert families.set_parameter(base, "p", 40.0).k_H == pytest.approx(base.k_H * 2)
    with pytest.raises(ValueError, match="param='k_z'"):
        param_setter("k_z")(base, 1.0)


def test_param_setter_of_a_system_without_names_takes_indices():
    from brakelib.dynamics.system import System
    from brakelib.dynamics.systems import LORENZ_P, lorenz_jac, lorenz_rhs

    lor = System(rhs=lorenz_rhs, jac=lorenz_jac, p=LORENZ_P.copy(), y0=np.ones(3), dt=0.01, label="Lorenz")
    s = param_setter(1)(lor, 30.0)
    assert s.p[1] == 30.0 and s.p[0] == lor.p[0] and lor.p[1] != 30.0
    with pytest.raises(ValueError, match="no named parameters"):
        param_setter("rho")(lor, 30.0)
    with pytest.raises(ValueError, match="index 0..2"):
        param_setter(7)(lor, 30.0)


def test_real_brake_nominal_is_periodic():
    # model.default_dt is too coarse for the real brake's load-dependent stick rate:
    # the section points then jitter by 1e-3; at default_dt / 8 they agree to < 1e-10
    from brakelib.model.equations import default_dt

    p = presets.real()
    bp = bifurcation_point(p, 1.0, plane="y_b", plane_value=0.0, direction=1, t_transient=0.05,
                           n_points=40, K=32, dt=default_dt(p) / 8)
    assert bp.period == 1 and bp.label == "periodic"


def test_diagram_continuation():
    from brakelib.model.equations import default_dt

    d = bifurcation_diagram(presets.real(), "damping", [1.0, 0.98], plane_value=0.0, t_transient=0.04, n_points=40,
                            K=32, continuation=True, t_transient_continued=0.04, dt=default_dt(presets.real()) / 8)
    assert list(d.periods) == [1, 1] and d.param == "damping" and d.plane_value == 0.0
    xs, ys = d.scatter(0)
    assert xs.shape == ys.shape == (80,)


def test_onset_bisection_with_stub():
    # a stub evaluator with a known threshold checks the bracketing logic and tolerance
    ev = lambda v: (v - 0.8237, 0.001, v > 0.8237)  # noqa: E731
    r = chaos_onset(presets.fundamental(), "mu_s", 0.6, 0.9, n_coarse=7, tol=1e-3, evaluate=ev)
    assert r.found and abs(r.value - 0.8237) <= 5e-4 and r.bracket[1] - r.bracket[0] <= 1e-3
    r2 = chaos_onset(presets.real(), "damping", 0.1, 1.0, chaos_above=False, tol=0.01,
                     evaluate=lambda v: (0.3 - v, 0.0, v < 0.3))
    assert r2.found and abs(r2.value - 0.3) <= 0.005
    r3 = chaos_onset(presets.fundamental(), "mu_s", 0.6, 0.9, evaluate=lambda v: (0.0, 0.0, False))
    assert not r3.found and r3.reason == "no chaos in range"


@pytest.mark.parametrize("r", [0.995, -0.995, 0.9, -0.9999])
def test_a_record_still_converging_onto_a_cycle_is_a_transient(r):
    """Return-map multiplier r: the crossings approach the cycle as r^k and never repeat
    to the clustering tolerance; they were read as aperiodic (r = +-0.995: the paper's
    criterion for chaos) or as a spurious period 6 (r = -0.9999)."""
    k = np.arange(128)
    pts = np.c_[np.zeros(128), 1 + 0.3 * r**k, 2 - 0.1 * r**k]
    assert estimate_period(pts, index=0, K=64) == -2
    d = section_drift(pts, index=0)
    assert d.period == 1 and d.approaching and abs(d.ratio - abs(r)) < 1e-6


def test_section_drift_finds_the_cycle_approached_or_left_and_nothing_in_chaos():
    k = np.arange(64)
    two = np.c_[np.zeros(64), np.tile([0.0, 1.0], 32) + 0.1 * 0.99**k, np.tile([3.0, 2.0], 32) - 0.2 * 0.99**k]
    assert section_drift(two, index=0).period == 2
    # leaving an unstable cycle whose multiplier is -1.02 (a flip: the record alternates and spreads)
    away = np.c_[np.zeros(64), 0.5 + 0.01 * (-1.02) ** k, 2.0 - 0.03 * (-1.02) ** k]
    d = section_drift(away, index=0)
    assert d.period == 1 and not d.approaching and abs(d.ratio - 1.02) < 1e-9
    assert estimate_period(away, index=0) == -2
    # settled records are left to clustering
    assert section_drift(np.tile([[1.0, 2.0]], (64, 1))).period == 0
    # the logistic map at r = 3.9 (chaotic) and stationary noise never converge
    x = [0.3]
    for _ in range(200):
        x.append(3.9 * x[-1] * (1 - x[-1]))
    x = np.array(x)
    assert section_drift(np.c_[x[:-1], x[1:]]).period == 0 and estimate_period(np.c_[x[:-1], x[1:]]) == 0
    rng = np.random.default_rng(1)
    assert not any(section_drift(rng.normal(size=(64, 3))).period for _ in range(200))


@pytest.mark.parametrize("kw,name", [({"max_period": 0}, "max_period"), ({"max_period": 2.5}, "max_period"),
                                     ({"max_ratio": 1.0}, "max_ratio"), ({"max_ratio": float("nan")}, "max_ratio")])
def test_section_drift_refuses_bad_settings(kw, name):
    with pytest.raises(ValueError, match=name):
        section_drift(np.zeros((64, 2)), **kw)


@pytest.mark.parametrize("kw, needle", [(dict(K=1), "K=1"), (dict(K=2.5), "K=2.5"), (dict(tol=0.0), "tol=0.0")])
def test_estimate_period_rejects_a_record_length_without_a_period(kw, needle):
    with pytest.raises(ValueError, match=needle):
        estimate_period(np.ones((8, 2)), index=0, **kw)
