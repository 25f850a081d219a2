"""Hopf curves continued as curves (brakelib.dynamics.hopf_curve) against exact normal
forms (Bogdanov-Takens, Bautin, fold-Hopf), numpy, and the brake's one-parameter runs."""
import json
import math

import numpy as np
import pytest

from brakelib import fundamental, real
from brakelib.cli import main
from brakelib.dynamics import continuation as C
from brakelib.dynamics import systems
from brakelib.dynamics.hopf_curve import bialternate, continue_hopf_curve


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_bialternate_eigenvalues_are_the_pair_sums(n):
    rng = np.random.default_rng(n)
    A = rng.normal(size=(n, n))
    ev = np.linalg.eigvals(A)
    sums = np.array([ev[i] + ev[j] for i in range(n) for j in range(i + 1, n)])
    got = np.linalg.eigvals(bialternate(A))
    assert got.size == n * (n - 1) // 2
    # every pair sum is an eigenvalue of the bialternate product, and the products agree
    for s in sums:
        assert np.min(np.abs(got - s)) < 1e-10 * max(1.0, abs(s))
    assert np.prod(got) == pytest.approx(np.prod(sums), rel=1e-10)


def test_bialternate_refuses_non_square():
    with pytest.raises(ValueError, match="square"):
        bialternate(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="square"):
        bialternate(np.zeros((1, 1)))


def test_bogdanov_takens_curve_and_point_are_exact():
    c = continue_hopf_curve(systems.bogdanov_takens(b1=-0.5, b2=-1.0), 0, (-1.0, 1.0), 1, (-1.5, 0.5))
    assert c.stop == ("end of range", "end of range")
    assert c.b.min() < -1.4 and c.b.max() > 0.4  # through the BT point onto the neutral-saddle curve
    assert np.max(np.abs(c.a)) < 1e-10  # the curve is b1 = 0
    for p in c.points:  # kappa = omega^2 = -b2 on both stretches
        assert p.kappa == pytest.approx(-p.b, abs=1e-9)
        assert p.hopf == (p.b < 0)
    assert [s.type for s in c.special] == ["BT"]
    bt = c.special[0]
    assert abs(bt.a) < 1e-9 and abs(bt.b) < 1e-7


def test_bautin_point_where_l1_changes_sign():
    # l1 = 2 beta / omega on the Hopf line mu = 0 (systems.bautin_rhs): a vertical curve
    # in mu, so the location bracket must close in beta, not only in mu
    c = continue_hopf_curve(systems.bautin_system(mu=-0.5, beta=-1.0), 0, (-1.0, 1.0), 1, (-1.5, 1.0))
    assert np.max(np.abs(c.a)) < 1e-12
    assert np.allclose(c.l1, 2 * c.b, atol=1e-6)
    assert [s.type for s in c.special] == ["GH"]
    assert abs(c.special[0].b) < 1e-6  # to the finite-difference error of l1
    crit = {p.as_dict()["criticality"] for p in c.points}
    assert crit == {"supercritical", "subcritical"}


def test_fold_hopf_point_on_the_parabola():
    c = continue_hopf_curve(systems.fold_hopf(b1=-0.5, b2=0.5), 0, (-1.0, 0.5), 1, (-1.0, 1.0))
    assert np.max(np.abs(c.a + c.b ** 2)) < 1e-8  # the Hopf curve b1 = -b2^2, through its fold in b1
    assert c.b.min() < -0.9 and c.b.max() > 0.9
    # l1 has a pole at the zero-Hopf point, which is not reported as a Bautin point
    assert [s.type for s in c.special] == ["ZH"]
    zh = c.special[0]
    assert abs(zh.a) < 1e-9 and abs(zh.b) < 1e-7


def test_fundamental_hopf_curve_equals_the_one_parameter_runs():
    c = continue_hopf_curve(fundamental(), "mu_s", (0.2, 1.0), "theta_deg", (17.0, 25.0))
    assert c.params == ("mu_s", "theta_deg")
    assert c.b.min() < 17.0 and c.b.max() > 25.0
    assert np.all(np.diff(c.b) > 0) and np.all(np.diff(c.a) > 0)  # mu_crit grows with the sprag angle
    assert np.all(c.l1 < 0)  # supercritical along the whole curve: no Bautin point
    assert c.special == []
    pick = [3, len(c.points) // 2, len(c.points) - 4]
    ref = C.two_parameter_curve(fundamental(), "theta_deg", c.b[pick], "mu_s", (0.2, 1.0))
    assert np.allclose(ref.values, c.a[pick], atol=1e-7)
    # and each point is a Hopf point: a pair of eigenvalues on the imaginary axis
    for i in pick:
        ev = c.points[i].eigenvalues
        crit = ev[np.argmin(np.abs(ev.real))]
        assert abs(crit.real) < 1e-7 * abs(ev).max() and abs(crit.imag) == pytest.approx(c.points[i].omega,
                                                                                       rel=1e-8)


def test_bad_input():
    fund = fundamental()
    with pytest.raises(ValueError, match="lam_range"):
        continue_hopf_curve(fund, "mu_s", (0.5, 0.5), "theta_deg", (17.0, 25.0))
    with pytest.raises(ValueError, match="range2"):
        continue_hopf_curve(fund, "mu_s", (0.2, 1.0), "theta_deg", (25.0, 17.0))
    with pytest.raises(ValueError, match="range2"):
        continue_hopf_curve(fund, "mu_s", (0.2, 1.0), "theta_deg", (10.0, 15.0))  # base 21.1 deg outside
    with pytest.raises(ValueError, match="range2"):
        continue_hopf_curve(fund, "mu_s", (0.2, 1.0), "theta_deg", (math.nan, 25.0))
    with pytest.raises(RuntimeError, match="range2"):  # scales beyond floating point: a clear error
        continue_hopf_curve(fund, "mu_s", (0.2, 0.8), "p", (0.0, 1e308))
    with pytest.raises(ValueError, match="param2"):
        continue_hopf_curve(fund, "mu_s", (0.2, 1.0), "mu_s", (0.2, 1.0))
    with pytest.raises(ValueError, match="param"):
        continue_hopf_curve(fund, "mu_s", (0.2, 1.0), "bogus", (0.0, 1.0))
    with pytest.raises(RuntimeError, match="no Hopf point"):
        continue_hopf_curve(fund, "mu_s", (0.9, 0.95), "theta_deg", (17.0, 25.0))
    eq = C.continue_equilibria(fund, "mu_s", (0.2, 1.0))
    with pytest.raises(ValueError, match="start"):
        continue_hopf_curve(fund, "mu_s", (0.2, 1.0), "theta_deg", (17.0, 25.0), start=eq.points[0])


def test_cli_curve_json(capsys):
    rc = main(["continue", "--preset", "real", "--set", "c_a=360", "--set", "c_b=1300", "--param", "mu_s",
               "--range", "0.2", "0.8", "--curve", "HB", "--param2", "p", "--range2", "2.5", "40", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["curve"] == "HB" and out["params"]["c_b"] == 1300.0
    pts = out["points"]
    assert min(p["b"] for p in pts) < 2.6 and max(p["b"] for p in pts) > 39.0
    assert all(p["criticality"] == "supercritical" for p in pts)
    assert out["special"] == []
    # the curve passes through the one-parameter Hopf point at the base pressure
    hb = [s for s in C.continue_equilibria(real().with_damping(0.1), "mu_s", (0.2, 0.8)).special
          if s.type == "HB"][0]
    at10 = min(pts, key=lambda p: abs(p["b"] - 10.0))
    assert at10["b"] == pytest.approx(10.0, abs=1e-6) and at10["a"] == pytest.approx(hb.value, abs=1e-7)


def test_cli_curve_refuses_incomplete_options(capsys):
    assert main(["continue", "--param", "mu_s", "--range", "0.2", "0.8", "--curve", "HB", "--param2", "p"]) == 2
    assert "--range2" in capsys.readouterr().err
    assert main(["continue", "--param", "mu_s", "--range", "0.2", "0.8", "--param2", "p",
                 "--range2", "1", "2"]) == 2
    assert "--curve" in capsys.readouterr().err
    assert main(["continue", "--param", "mu_s", "--range", "0.2", "0.8", "--curve", "HB", "--param2", "p",
                 "--range2", "40", "20"]) == 2
    assert "--range2" in capsys.readouterr().err


def test_double_hopf_point_where_the_second_pair_crosses():
    c = continue_hopf_curve(systems.double_hopf(a=-0.5, b=-0.5), 0, (-1.0, 1.0), 1, (-1.0, 1.0))
    assert np.max(np.abs(c.a)) < 1e-12  # the first pair's Hopf curve a = 0
    assert np.allclose(c.omega, 1.0, atol=1e-9)
    assert [s.type for s in c.special] == ["HH"]
    assert abs(c.special[0].b) < 1e-8
