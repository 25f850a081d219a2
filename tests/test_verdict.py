"""brakelib.studies.verdict: one statement per brake from the criteria, the spectrum and the section."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from brakelib.studies.verdict import classify_motion, oscillation_frequency, reconcile


def spec(lam, err, chaotic, converged=True):
    return SimpleNamespace(exponents=np.array(lam, float), stderr=np.array(err, float), chaotic=chaotic,
                           converged=converged)


def test_oscillation_frequency_of_a_loop_crossing_twice():
    t = np.arange(0.0, 1.0, 0.25e-3)  # both directions every 0.25 ms: a 2 kHz loop
    assert oscillation_frequency(t) == pytest.approx(2000.0)
    assert math.isnan(oscillation_frequency([0.0, 1.0]))


@pytest.mark.parametrize("lam, err, chaotic, period, kind", [
    ([56.0, 0.1, -1050.0, -1.6e5], [4.0, 9.0, 17.0, 1e3], True, 0, "chaotic"),
    ([0.001, -20.0, -400.0, -3e5], [0.01, 1.0, 5.0, 1e3], False, 2, "periodic"),
    ([0.001, -0.002, -400.0, -3e5], [0.01, 0.01, 5.0, 1e3], False, 0, "quasi-periodic"),
    ([-5.0, -20.0, -400.0, -3e5], [0.1, 1.0, 5.0, 1e3], False, 0, "decaying"),
    ([5.8, -97.0, -477.0, -3.1e5], [5.0, 13.0, 17.0, 1e3], False, 0, "not settled"),
])
def test_classify_motion(lam, err, chaotic, period, kind):
    m = classify_motion(spec(lam, err, chaotic), period, 980.0)
    assert m.kind == kind and m.period == period
    if kind in ("chaotic", "periodic", "quasi-periodic"):
        assert "980 Hz" in m.text


def test_an_unconverged_chaotic_spectrum_says_so():
    m = classify_motion(spec([56.0, 0.1, -1050.0, -1.6e5], [4.0, 9.0, 17.0, 1e3], True, converged=False), 0, 980.0)
    assert "convergence check failed" in m.text


def test_reconcile_names_both_sides_and_their_agreement():
    periodic = classify_motion(spec([0.0, -20.0, -400.0, -3e5], [0.01, 1.0, 5.0, 1e3], False), 2, 980.0)
    chaotic = classify_motion(spec([56.0, 0.1, -1050.0, -1.6e5], [4.0, 9.0, 17.0, 1e3], True), 0, 2848.0)
    v = reconcile(0.7, 0.378, "eq. 19", periodic)
    assert v.consistent and v.text.startswith("criteria: chaos possible above mu = 0.378 (eq. 19)")
    assert "simulated at mu_s = 0.7: periodic squeal at 980 Hz" in v.text and "necessary conditions" in v.text
    assert reconcile(0.8, 0.331, "eq. 19", chaotic).text.endswith("the two agree.")
    bad = reconcile(0.3, 0.331, "eq. 19", chaotic)
    assert not bad.consistent and "disagree" in bad.text
    none = reconcile(0.3, None, None, periodic)
    assert none.consistent and "no critical friction" in none.text


def test_a_plane_never_crossed_is_said_so():
    m = classify_motion(spec([11.4, 0.8, -233.0, -2.8e5], [13.0, 59.0, 15.0, 7.8e3], False), -1, math.nan)
    assert m.kind == "no section" and "does not reach the section plane" in m.text


def test_section_plane_is_the_papers_for_its_brakes_and_the_equilibrium_otherwise():
    from brakelib.studies.verdict import section_plane
    from brakelib.model import equations, presets

    fund, real = presets.fundamental(), presets.real()
    assert section_plane(fund) == presets.preset_default(presets.preset("fundamental"), "plane_y_b")
    assert section_plane(real) == presets.preset_default(presets.preset("real"), "plane_y_b")
    other = real.replace(k_b=2 * real.k_b)
    assert section_plane(other) == pytest.approx(float(equations.equilibrium(other).y[1]), rel=1e-12)


def test_motion_at_a_brake_whose_equilibrium_is_stable_is_decaying():
    from brakelib.studies.verdict import motion_at
    from brakelib.dynamics import lyapunov
    from brakelib.dynamics.system import Periods
    from brakelib.model import presets, stability

    brake = presets.real(c_a=360, c_b=1300)
    brake = brake.replace(mu_s=0.5 * stability.hopf_mu(brake, friction_slope=True))
    # the independent reference: every eigenvalue of the exact linearisation decays
    assert np.all(stability.full_eigenvalues(brake, friction_slope=True).real < 0)
    spec = lyapunov.lyapunov_spectrum(brake, Periods(50), Periods(300))
    motion, sec = motion_at(brake, spec, brake.as_system().seconds(Periods(50)), n_points=32)
    assert motion.kind == "decaying", motion.text
