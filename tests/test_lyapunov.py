"""Lyapunov spectra: exactly known systems, Lorenz, the brake model's sum rule."""
import dataclasses
import math

import numpy as np
import pytest

from brakelib.dynamics.systems import LORENZ_P, diag_jac, diag_rhs, lorenz_jac, lorenz_rhs, osc_jac, osc_rhs
from brakelib import lyapunov as L
from brakelib import presets


def test_diagonal_linear_system_exact():
    # exponents of y' = diag(a) y are the a_i; RK4's per-step error in log|R(h a)|/h
    # is ~ (h a)^5 / 120 / h < 1e-12 for h = 1e-3, |a| <= 3.
    r = L.lyapunov_spectrum_system(diag_rhs, diag_jac, [1.0, 1.0, 1.0], np.array([-2.0, 0.5, -3.0]),
                                   t_transient=0.0, t_total=10.0, dt=1e-3)
    np.testing.assert_allclose(r.exponents, [0.5, -2.0, -3.0], atol=1e-9)
    assert r.trace_mean == pytest.approx(-4.5, abs=1e-12)
    assert abs(r.sum_check) < 1e-9
    assert r.kaplan_yorke_dimension == pytest.approx(1 + 0.5 / 2.0)


def test_damped_oscillator_both_exponents_minus_zeta_w():
    zeta, w = 0.1, 2.0
    r = L.lyapunov_spectrum_system(osc_rhs, osc_jac, [1.0, 0.0], np.array([zeta, w]), t_transient=0.0,
                                   t_total=400.0, dt=1e-3)
    # the sum equals the (constant) trace -2 zeta w up to RK4 error; each exponent
    # converges to -zeta w with an O(log(cond)/T) bounded oscillation: 2/T = 5e-3
    assert r.exponents.sum() == pytest.approx(-2 * zeta * w, abs=1e-8)
    np.testing.assert_allclose(r.exponents, [-zeta * w] * 2, atol=5e-3)
    assert not r.chaotic
    assert r.kaplan_yorke_dimension == 0.0


@pytest.fixture(scope="module")
def lorenz():
    return L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, t_transient=50.0,
                                      t_total=1000.0, dt=0.005, renorm_every=5)


def test_lorenz_spectrum(lorenz):
    # reference (Sprott, long runs): 0.9056, 0, -14.5723 1/s. The statistical error of
    # lambda_1 over T = 1000 is ~0.01 (stderr below); tolerance 0.03 = 3 sigma.
    lam = lorenz.exponents
    assert lam[0] == pytest.approx(0.9056, abs=0.03)
    assert lam[1] == pytest.approx(0.0, abs=0.01)
    assert lam[2] == pytest.approx(-14.5723, abs=0.03)
    # trace is exactly -(sigma + 1 + beta) everywhere
    assert lam.sum() == pytest.approx(-(10 + 1 + 8 / 3), abs=1e-3)
    assert abs(lorenz.sum_check) < 1e-3
    assert lorenz.zero_index == 1
    assert lorenz.chaotic and lorenz.sustained
    assert lorenz.kaplan_yorke_dimension == pytest.approx(2.062, abs=0.005)
    assert np.all(lorenz.stderr > 0) and lorenz.stderr[0] < 0.03
    np.testing.assert_allclose(lorenz.exponents_bits, lam / math.log(2))


def test_running_and_blocks(lorenz):
    assert lorenz.block_estimates.shape == (20, 3)
    assert lorenz.running.shape[1] == 3 and np.all(np.diff(lorenz.running_times) > 0)
    np.testing.assert_allclose(lorenz.running[-1], lorenz.exponents, atol=1e-12)
    assert lorenz.running_times[-1] == pytest.approx(lorenz.t_total)
    np.testing.assert_allclose(lorenz.block_estimates.mean(axis=0), lorenz.exponents, atol=1e-10)


def test_brake_sum_rule_and_zero_exponent():
    from brakelib.model.equations import default_dt

    p = presets.real()
    r = L.lyapunov_spectrum(p, t_transient=0.02, t_total=0.03)  # default_dt: T / 1600
    # Liouville: sum of exponents = time-averaged trace of J (same time grid)
    assert abs(r.sum_check) < 1e-3 * abs(r.trace_mean)
    # a bounded non-stationary flow has one zero exponent
    assert abs(r.exponents[r.zero_index]) < 0.01 * abs(r.exponents[-1])
    # at the paper's coarser T / 200 the friction reversal is under-resolved: warned
    with pytest.warns(RuntimeWarning, match="reduce dt"):
        L.lyapunov_spectrum(p, t_transient=0.02, t_total=0.005, dt=8 * default_dt(p))
    assert list(r.exponents) == sorted(r.exponents, reverse=True)


def test_determinism():
    p = presets.real()
    a = L.lyapunov_spectrum(p, t_transient=0.01, t_total=0.01)
    b = L.lyapunov_spectrum(p, t_transient=0.01, t_total=0.01)
    assert np.array_equal(a.exponents, b.exponents) and np.array_equal(a.block_estimates, b.block_estimates)
    assert a.trace_mean == b.trace_mean


def test_divergence_raises():
    # anti-damped linear system: blows past the limit
    with pytest.raises(RuntimeError, match="diverged"):
        L.lyapunov_spectrum_system(diag_rhs, diag_jac, [1.0], np.array([50.0]), t_transient=0.0, t_total=10.0,
                                   dt=1e-3, limit=1e6)


def test_bad_input():
    with pytest.raises(ValueError):
        L.lyapunov_spectrum_system(diag_rhs, diag_jac, [1.0], np.array([-1.0]), t_transient=0.0, t_total=1.0,
                                   dt=-1.0)
    with pytest.raises(ValueError):
        L.lyapunov_spectrum(presets.real(), t_transient=0.0, t_total=0.001, n_blocks=1)


def test_kaplan_yorke():
    assert L.kaplan_yorke([0.142, 0.0, -0.167, -454]) == pytest.approx(2.85, abs=0.005)
    assert L.kaplan_yorke([71, 0.0, -1062, -1.61e5]) == pytest.approx(2.07, abs=0.005)
    assert L.kaplan_yorke([-1, -2]) == 0.0
    assert L.kaplan_yorke([1, 0.5]) == 2.0


def _lorenz_system():
    from brakelib.dynamics.system import System

    return System(rhs=lorenz_rhs, jac=lorenz_jac, p=LORENZ_P, y0=np.ones(3), dt=0.01, label="Lorenz")


def test_tolerance_scan_converges_on_lorenz_and_tightens_the_sum_rule():
    scan = L.tolerance_scan(_lorenz_system(), rtols=(1e-4, 1e-6, 1e-8), t_transient=20.0, t_total=300.0)
    assert [s.rtol for s in scan.spectra] == [1e-4, 1e-6, 1e-8]
    steps = [s.steps for s in scan.spectra]
    assert steps[0] < steps[1] < steps[2]  # tighter tolerance, more steps
    # Lorenz's trace is exactly -(sigma + 1 + beta): the sum-rule error shrinks with rtol
    errs = [abs(s.sum_check) for s in scan.spectra]
    assert errs[2] < errs[0] and errs[2] < 1e-4
    # every tolerance agrees with Sprott's values within 3 standard errors, so the scan is converged at its loosest
    for s in scan.spectra:
        assert np.all(np.abs(s.exponents - [0.9056, 0.0, -14.5723]) <= 3 * s.stderr + 0.01)
    assert scan.converged_rtol == 1e-4
    assert len(scan.text().splitlines()) == 3 and "rtol   1e-04" in scan.text()


def test_tolerance_scan_of_an_exactly_regular_system_is_converged():
    """diag(-1, -2): standard errors of 1e-9 1/s, below the integration error (1e-5
    relative at rtol 1e-5); the scan still finds the loosest tolerance converged, and a
    real disagreement (1e-3 relative) is still one."""
    from brakelib.dynamics import systems
    from brakelib.dynamics.system import System

    diag = System(rhs=systems.diag_rhs, jac=systems.diag_jac, p=np.array([-1.0, -2.0]), y0=np.ones(2), dt=0.01)
    scan = L.tolerance_scan(diag, (1e-5, 1e-7), t_transient=1.0, t_total=20.0)
    assert np.all(scan.spectra[0].stderr < 1e-6) and scan.converged_rtol == 1e-5
    off = dataclasses.replace(scan.spectra[1], exponents=scan.spectra[1].exponents * (1 + 1e-3))
    assert L.ToleranceScan(rtols=scan.rtols, spectra=(scan.spectra[0], off), seconds=(0, 0)).converged_rtol is None


def test_tolerance_scan_reports_no_converged_tolerance_when_the_tightest_disagree():
    scan = L.tolerance_scan(_lorenz_system(), rtols=(1e-4, 1e-6), t_transient=5.0, t_total=50.0)
    fake = L.ToleranceScan(rtols=scan.rtols, spectra=(scan.spectra[0], dataclasses.replace(
        scan.spectra[1], exponents=scan.spectra[1].exponents + 10 * scan.spectra[1].stderr.max())), seconds=(0, 0))
    assert not fake.agrees(0, 1) and fake.converged_rtol is None


@pytest.mark.parametrize("bad", [(1e-4,), (1e-6, 1e-4), (1e-4, float("nan")), (1e-4, 0.0)])
def test_tolerance_scan_bad_tolerances(bad):
    with pytest.raises(ValueError, match="rtols="):
        L.tolerance_scan(_lorenz_system(), rtols=bad, t_transient=1.0, t_total=1.0)
