"""The adaptive variational kernel: exact spectra, Lorenz and Rossler, the brake's
sum rule, tolerance convergence, lambda_1 alone, batch = serial, determinism."""
import numpy as np
import pytest

from brakelib import presets
from brakelib.dynamics import lyapunov as L
from brakelib.dynamics.system import Periods, System
from brakelib.dynamics.systems import (LORENZ_P, ROSSLER_P, diag_jac, diag_rhs, lorenz_jac, lorenz_rhs, osc_jac,
                                       osc_rhs, rossler_jac, rossler_rhs)


def test_adaptive_diagonal_system_exact():
    # y' = diag(a) y: the exponents are a, whatever the tolerance (DOPRI5's relative
    # per-step error on e^{h a} is far below rtol here)
    r = L.lyapunov_spectrum_system(diag_rhs, diag_jac, [1.0, 1.0, 1.0], np.array([-2.0, 0.5, -3.0]),
                                   t_transient=0.0, t_total=10.0, rtol=1e-9, atol=1e-12, renorm_interval=0.1)
    assert r.method == "dopri5"
    np.testing.assert_allclose(r.exponents, [0.5, -2.0, -3.0], atol=1e-7)
    assert abs(r.sum_check) < 1e-7


def test_adaptive_oscillator_both_exponents_minus_zeta_w():
    zeta, w = 0.1, 2.0
    r = L.lyapunov_spectrum_system(osc_rhs, osc_jac, [1.0, 0.0], np.array([zeta, w]), t_transient=0.0,
                                   t_total=400.0, rtol=1e-9, atol=1e-12, renorm_interval=0.5)
    assert r.exponents.sum() == pytest.approx(-2 * zeta * w, abs=1e-7)
    np.testing.assert_allclose(r.exponents, [-zeta * w] * 2, atol=5e-3)


@pytest.fixture(scope="module")
def lorenz():
    return L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, t_transient=50.0,
                                      t_total=2000.0, rtol=1e-7, atol=1e-9, renorm_interval=0.05)


def test_adaptive_lorenz_within_standard_errors(lorenz):
    ref = np.array([0.9056, 0.0, -14.5723])
    lam, se = lorenz.exponents, lorenz.stderr
    # zero exponent: converges like 1/T (bias), bounded by its block scatter
    assert np.all(np.abs(lam - ref) <= 3 * se + 2e-3), (lam, se)
    assert abs(lorenz.sum_check) < 1e-3 and lorenz.chaotic


def test_adaptive_rossler_within_standard_errors():
    r = L.lyapunov_spectrum_system(rossler_rhs, rossler_jac, [1.0, 1.0, 0.0], ROSSLER_P, t_transient=100.0,
                                   t_total=5000.0, rtol=1e-7, atol=1e-9, renorm_interval=0.5)
    ref = np.array([0.0714, 0.0, -5.3943])
    assert np.all(np.abs(r.exponents - ref) <= 3 * r.stderr + 5e-3), (r.exponents, r.stderr)
    assert r.chaotic


def test_tolerance_convergence_lorenz():
    # the same finite-time problem at rtol and rtol / 100: the estimates agree within
    # their standard errors (chaos decorrelates the trajectories; the statistics agree)
    kw = dict(t_transient=10.0, t_total=500.0, atol=1e-10, renorm_interval=0.05)
    a = L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, rtol=1e-6, **kw)
    b = L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, rtol=1e-8, **kw)
    assert np.all(np.abs(a.exponents - b.exponents) <= 2 * np.hypot(a.stderr, b.stderr) + 1e-3)
    assert b.steps > a.steps


def test_brake_adaptive_sum_rule_and_rk4_agreement():
    p = presets.real()
    r = L.lyapunov_spectrum(p, t_transient=Periods(50), t_total=Periods(60))
    assert r.method == "dopri5"
    assert abs(r.sum_check) < 0.01 * abs(r.trace_mean)
    assert abs(r.exponents[r.zero_index]) < 0.01 * abs(r.exponents[-1])
    # the contraction exponent against RK4 at half the default step
    q = L.lyapunov_spectrum(p, t_transient=Periods(50), t_total=Periods(60), dt=r.dt / 2)
    assert q.method == "rk4"
    assert r.exponents[-1] == pytest.approx(q.exponents[-1], rel=0.02)


def test_lambda1_only_matches_full_spectrum_statistically():
    kw = dict(t_transient=10.0, t_total=500.0, rtol=1e-7, atol=1e-9, renorm_interval=0.05)
    full = L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, **kw)
    one = L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, n_vectors=1, **kw)
    assert one.exponents.shape == (1,) and one.n_vectors == 1
    assert abs(one.exponents[0] - full.exponents[0]) <= 2 * np.hypot(one.stderr[0], full.stderr[0])
    d = one.as_dict()
    assert d["sum_check"] is None and "reason" in d
    assert one.steps < full.steps * 1.2


def test_batch_identical_to_serial_and_deterministic():
    sys_ = [System(rhs=lorenz_rhs, jac=lorenz_jac, p=np.array([10.0, r, 8 / 3]), y0=np.array([1.0, 1.0, 1.0]),
                   dt=0.005, time_scale=1.0, rtol=1e-7, atol=1e-9, label=f"lorenz rho={r}") for r in (28.0, 35.0, 60.0)]
    batch = L.lyapunov_batch(sys_, 5.0, 50.0)  # default rtol: INDICATOR_RTOL
    serial = [L.lyapunov_spectrum(s, 5.0, 50.0, n_vectors=1, rtol=L.INDICATOR_RTOL) for s in sys_]
    for b, s in zip(batch, serial):
        assert np.array_equal(b.exponents, s.exponents) and np.array_equal(b.block_estimates, s.block_estimates)
        assert b.steps == s.steps and np.array_equal(b.final_state, s.final_state)
        assert np.array_equal(b.start_state, s.start_state)  # so convergence_check applies to it
    again = L.lyapunov_batch(sys_, 5.0, 50.0)
    assert all(np.array_equal(a.exponents, b.exponents) for a, b in zip(again, batch))


def test_progress_bars_do_not_change_results():
    p = presets.real()
    a = L.lyapunov_spectrum(p, t_transient=Periods(20), t_total=Periods(20))
    b = L.lyapunov_spectrum(p, t_transient=Periods(20), t_total=Periods(20), progress=True)
    assert np.array_equal(a.exponents, b.exponents) and a.steps == b.steps


def test_periods_and_bad_inputs():
    p = presets.real()
    s = p.as_system()
    assert s.seconds(Periods(10)) == pytest.approx(10 * s.time_scale)
    assert s.seconds(0.5) == 0.5
    with pytest.raises(ValueError, match="Periods"):
        Periods(float("nan"))
    with pytest.raises(ValueError, match="t_total"):
        L.lyapunov_spectrum(p, t_transient=0.0, t_total="long")
    with pytest.raises(ValueError, match="rtol"):
        L.lyapunov_spectrum(p, t_transient=0.0, t_total=Periods(5), rtol=2.0)
    with pytest.raises(ValueError, match="n_vectors"):
        L.lyapunov_spectrum(p, t_transient=0.0, t_total=Periods(5), n_vectors=5)
    with pytest.raises(RuntimeError, match="step count bound"):
        L.lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, t_transient=0.0,
                                   t_total=100.0, rtol=1e-8, renorm_interval=0.1, max_steps=100)


def test_squeal_period_is_the_unstable_mode():
    from brakelib.model.equations import linearise, natural_period, squeal_period

    p = presets.fundamental().replace(mu_s=0.85)
    ev = np.linalg.eigvals(linearise(p).A)
    lead = ev[np.argmax(ev.real)]
    assert lead.real > 0
    assert squeal_period(p) == pytest.approx(2 * np.pi / abs(lead.imag))
    assert p.as_system().time_scale == squeal_period(p)
    stable = presets.fundamental().with_damping(50.0)
    assert np.all(np.linalg.eigvals(linearise(stable).A).real < 0)
    assert squeal_period(stable) == natural_period(stable)
