"""Work budgets refuse what cannot finish or fit, naming the input and the estimate."""
import warnings

import pytest

from brakelib.dynamics import budget


def test_step_that_does_not_advance_time_is_refused():
    with pytest.raises(budget.BudgetError, match=r"dt=1e-300.*t \+ dt == t"):
        budget.check_step(1e-300, 1.0)
    budget.check_step(1e-12, 1.0)  # advances: no error


def test_step_longer_than_horizon_is_refused():
    with pytest.raises(budget.BudgetError, match="longer than the horizon"):
        budget.check_step(5.0, 2.0)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1.0, 0.0, "x", None])
def test_step_must_be_finite_positive(bad):
    with pytest.raises(ValueError, match="dt="):
        budget.check_step(bad, 1.0)


def test_step_count_bound_gives_estimate():
    with pytest.raises(budget.BudgetError, match=r"~1e\+30 steps"):
        budget.check_steps(1e10, 1e-20)
    assert budget.check_steps(1.0, 0.25) == 4


def test_output_size_bound():
    with pytest.raises(budget.BudgetError, match=r"n_out=10000000000: needs 298 GiB"):
        budget.check_samples(10_000_000_000, 4)
    assert budget.check_samples(4001, 4) == 4001
    for bad in (0, 2.5, float("nan"), True, "many"):
        with pytest.raises(ValueError, match="n_out"):
            budget.check_samples(bad, 4)


def test_stability_warning_names_stable_step():
    with pytest.warns(RuntimeWarning, match=r"use dt <= 0.00279 s"):
        assert budget.stability_warning(1.0, 1000.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not budget.stability_warning(1e-4, 1000.0)


def test_adaptive_step_bound_is_refused_with_status():
    import numpy as np

    from brakelib.dynamics.lyapunov import lyapunov_spectrum_system
    from brakelib.dynamics.poincare import poincare_section_system
    from brakelib.dynamics.systems import LORENZ_P, lorenz_jac, lorenz_rhs

    with pytest.raises(RuntimeError, match="step count bound"):
        poincare_section_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, index=2, value=27.0,
                                n_points=10, t_total=100.0, max_steps=50)
    with pytest.raises(RuntimeError, match="step count bound"):
        lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, t_transient=50.0, t_total=1.0,
                                 max_steps=50)
    # a fixed step that does not advance time is refused before integrating
    with pytest.raises(budget.BudgetError, match="too small to advance time"):
        lyapunov_spectrum_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, t_transient=0.0, t_total=1.0,
                                 dt=1e-300)
    with pytest.raises(budget.BudgetError, match="too small to advance time"):
        poincare_section_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], np.asarray(LORENZ_P), index=2, value=27.0,
                                n_points=10, t_total=100.0, dt=1e-300)


def test_fixed_step_above_stability_limit_warns_with_stable_step():
    from brakelib import presets
    from brakelib.dynamics.lyapunov import lyapunov_spectrum
    from brakelib.model.equations import default_dt, stick_rate

    p = presets.fundamental()
    dt = 10 * budget.RK4_STABILITY / stick_rate(p)
    with pytest.warns(RuntimeWarning, match=r"use dt <= "):
        try:
            lyapunov_spectrum(p, t_transient=0.0, t_total=5 * dt * 20 * 10, dt=dt, n_blocks=2)
        except RuntimeError:
            pass  # may diverge after warning
    assert default_dt(p) * stick_rate(p) < budget.RK4_STABILITY
