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


def test_adaptive_step_bound_formula():
    # factor x fixed steps + 100 000, grown as rtol^(-1/5) below the reference, capped
    assert budget.adaptive_step_bound(10.0, 0.01, 1e-6) == int(budget.ADAPTIVE_STEP_FACTOR * 1000 + 100_000)
    assert budget.adaptive_step_bound(10.0, 0.01, 1e-3) == budget.adaptive_step_bound(10.0, 0.01, 1e-6)
    tight = budget.adaptive_step_bound(10.0, 0.01, 1e-11) - 100_000
    assert tight == pytest.approx(budget.ADAPTIVE_STEP_FACTOR * 1000 * 10.0, rel=1e-6)  # (1e-6 / 1e-11)^(1/5) = 10
    assert budget.adaptive_step_bound(1e300, 1e-300, 1e-6) == budget.MAX_STEPS
    assert budget.adaptive_step_bound(float("inf"), 1.0, 1e-6) == budget.MAX_STEPS


def _lorenz(dt):
    import numpy as np

    from brakelib.dynamics.system import System
    from brakelib.dynamics.systems import LORENZ_P, lorenz_jac, lorenz_rhs

    return System(rhs=lorenz_rhs, jac=lorenz_jac, p=LORENZ_P, y0=np.ones(3), dt=dt, label="Lorenz")


def test_run_that_needs_more_steps_than_the_bound_stops_with_a_clear_error():
    """A system that declares a stable step of 10 time units (Lorenz needs ~60 steps per
    unit) gets a bound of 10 x span / dt + 100 000 steps at the reference tolerance,
    grown as (rtol_ref / rtol)^(1/5) below it: over 10 000 units (plus the 5% tangent
    alignment) the run needs ~6e5 and must stop at the bound, with the message naming
    it; with room it finishes."""
    from brakelib.dynamics.lyapunov import ALIGN_FRACTION, INDICATOR_RTOL, RTOL, lyapunov_spectrum
    from brakelib.dynamics.poincare import poincare_section

    sys_ = _lorenz(10.0)
    assert budget.adaptive_step_bound(10_000.0, sys_.dt, INDICATOR_RTOL, rtol_ref=INDICATOR_RTOL) == 110_000
    span = 5_000.0 + (1 + ALIGN_FRACTION) * 5_000.0
    bound = budget.adaptive_step_bound(span, sys_.dt, RTOL, rtol_ref=INDICATOR_RTOL)
    assert bound == int(10 * (INDICATOR_RTOL / RTOL) ** 0.2 * span / sys_.dt + 100_000)
    with pytest.raises(RuntimeError, match=rf"after {bound} steps.*step count bound"):
        lyapunov_spectrum(sys_, t_transient=5_000.0, t_total=5_000.0)
    with pytest.raises(RuntimeError, match="step count bound"):
        poincare_section(sys_, 2, 1e300, t_transient=0.0, n_points=None, t_total=10_000.0)  # plane never reached
    spec = lyapunov_spectrum(sys_, t_transient=10.0, t_total=100.0)
    assert spec.steps < budget.adaptive_step_bound(110.0, sys_.dt, RTOL, rtol_ref=INDICATOR_RTOL)


def test_bounded_chaos_stays_far_below_the_adaptive_bound():
    from brakelib.dynamics.lyapunov import RTOL, lyapunov_spectrum

    sys_ = _lorenz(0.01)
    spec = lyapunov_spectrum(sys_, t_transient=10.0, t_total=100.0)
    assert spec.steps * 5 < budget.adaptive_step_bound(110.0, sys_.dt, RTOL, rtol_ref=RTOL)


def test_escaping_real_brake_map_point_is_unbounded_not_a_stall():
    """The 24 x 24 real-brake map point that ran for over 4 min (issue 9): its
    velocities grow by ~1.5x per 0.01 s; it must come back as unbounded."""
    from brakelib import presets
    from brakelib.studies.maps import map_point

    pt = map_point(presets.real().with_damping(0.1), 0.05, 0.3, None, 64, None, p=27.861267060200955,
                   mu_s=0.4347826086956522)
    assert pt.unbounded and pt.period == -1
