"""The solver-options record (issue 16): validation naming the field, resolve() against
the rules the call sites used before it, and the shared merge of keyword shortcuts."""
import math

import numpy as np
import pytest

from brakelib.dynamics import budget
from brakelib.dynamics import integrate as _int
from brakelib.dynamics import lyapunov as L
from brakelib.dynamics import systems
from brakelib.dynamics.solver import SolverDefaults, SolverOptions, resolve, take_options


@pytest.fixture(scope="module")
def sl():
    return systems.stuart_landau_system()


@pytest.mark.parametrize("field, value, allowed", [
    ("method", "euler", "must be one of rk4, dopri5"),
    ("dt", 0.0, "must be finite and > 0"),
    ("dt", math.inf, "must be finite and > 0"),
    ("rtol", 1.0, r"must be in \[1e-15, 1\)"),
    ("rtol", 1e-16, r"must be in \[1e-15, 1\)"),
    ("atol", -1e-9, "must be finite and >= 0"),
    ("min_step", 0.0, "must be finite and > 0"),
    ("max_steps", 0, "must be an integer >= 1"),
    ("max_steps", 2.5, "must be an integer >= 1"),
    ("dt", "1e-3", "must be finite and > 0"),
])
def test_a_bad_field_is_named_with_its_range(field, value, allowed):
    with pytest.raises(ValueError, match=f"^{field}=.*: {allowed}"):
        SolverOptions(**{field: value})


def test_dt_given_selects_rk4_else_dopri5(sl):
    assert resolve(SolverOptions(dt=0.01), sl, 10.0).method == "rk4"
    assert resolve(SolverOptions(dt=0.01), sl, 10.0).code == _int.RK4
    assert resolve(None, sl, 10.0).method == "dopri5"
    assert resolve(SolverOptions(dt=0.01, method="dopri5"), sl, 10.0).method == "dopri5"
    assert resolve(None, sl, 10.0, SolverDefaults(method="rk4")).method == "rk4"


def test_the_default_atol_is_the_systems_rescaled_to_the_rtol(sl):
    r = resolve(SolverOptions(rtol=1e-7), sl, 10.0)
    assert r.atol == sl.atol * 1e-7 / sl.rtol  # what lyapunov_spectrum computed itself
    assert resolve(SolverOptions(rtol=1e-7), sl, 10.0, SolverDefaults(scale_atol=False)).atol == sl.atol
    assert resolve(SolverOptions(rtol=1e-7, atol=3e-3), sl, 10.0).atol == 3e-3
    assert resolve(None, sl, 10.0, SolverDefaults(rtol=L.RTOL)).rtol == L.RTOL


def test_the_minimum_step_rule(sl):
    assert resolve(None, sl, 250.0).hmin == 1e-14 * 250.0
    assert resolve(None, sl, 0.5, SolverDefaults(hmin_floor=1.0)).hmin == 1e-14  # the section engine's floor
    assert resolve(SolverOptions(min_step=1e-9), sl, 250.0).hmin == 1e-9


def test_the_first_step_and_the_step_bound(sl):
    assert resolve(None, sl, 10.0).h == sl.dt
    est = resolve(None, sl, 10.0, SolverDefaults(first_step="estimate"))
    assert est.h == _int.initial_step(sl.rhs, np.asarray(sl.y0, dtype=float), sl.p, 10.0, sl.rtol, sl.atol)
    assert resolve(None, sl, 10.0, SolverDefaults(first_step="time_scale")).h == sl.time_scale * 1e-3
    assert resolve(None, sl, 10.0).max_steps == budget.MAX_STEPS
    bound = resolve(None, sl, 10.0, SolverDefaults(step_bound=True, rtol_ref=3e-5)).max_steps
    assert bound == budget.adaptive_step_bound(10.0, sl.dt, sl.rtol, rtol_ref=3e-5)
    assert resolve(SolverOptions(dt=0.01), sl, 10.0, SolverDefaults(step_bound=True)).max_steps == budget.MAX_STEPS


def test_kernel_args_are_plain_scalars(sl):
    args = resolve(SolverOptions(rtol=np.float64(1e-8)), sl, 10.0).kernel_args()
    assert [type(a) for a in args] == [float, int, float, float, float]


def test_a_shortcut_merges_into_the_record():
    s, rest = take_options("f", {"rtol": 1e-8, "dt": None}, SolverOptions(method="dopri5"))
    assert s == SolverOptions(method="dopri5", rtol=1e-8) and rest == {}


def test_a_field_given_twice_is_refused():
    with pytest.raises(ValueError, match=r"f\(\): rtol= given both in the SolverOptions and as a keyword"):
        take_options("f", {"rtol": 1e-8}, SolverOptions(rtol=1e-9))
    with pytest.raises(ValueError, match="n_blocks= given both in the SpectrumOptions"):
        take_options("f", {"n_blocks": 4, "spectrum": L.SpectrumOptions(n_blocks=8)},
                     records={"spectrum": L.SpectrumOptions()})


def test_an_unknown_keyword_is_named():
    with pytest.raises(TypeError, match=r"f\(\) got an unexpected keyword argument 'rtl'"):
        take_options("f", {"rtl": 1e-8})
    with pytest.raises(TypeError, match="unexpected keyword argument 'n_block'"):
        L.lyapunov_spectrum(systems.stuart_landau_system(), 1.0, 1.0, n_block=4)
    with pytest.raises(TypeError, match="SolverOptions is expected"):
        take_options("f", {}, solver={"rtol": 1e-8})


def test_the_record_and_the_shortcuts_give_the_same_spectrum():
    s = systems.stuart_landau_system()
    a = L.lyapunov_spectrum(s, 5.0, 20.0, rtol=1e-8, n_blocks=4)
    b = L.lyapunov_spectrum(s, 5.0, 20.0, solver=SolverOptions(rtol=1e-8), spectrum=L.SpectrumOptions(n_blocks=4))
    assert np.array_equal(a.exponents, b.exponents) and a.steps == b.steps and a.atol == s.atol * 1e-8 / s.rtol
    with pytest.raises(ValueError, match="rtol= given both"):
        L.lyapunov_spectrum(s, 5.0, 20.0, rtol=1e-8, solver=SolverOptions(rtol=1e-9))


def test_a_solver_field_the_function_does_not_use_is_an_unknown_keyword():
    s, _ = take_options("f", {"rtol": 1e-8}, solver_fields=("rtol",))
    assert s.rtol == 1e-8
    with pytest.raises(TypeError, match=r"f\(\) got an unexpected keyword argument 'max_steps'"):
        take_options("f", {"max_steps": 10}, solver_fields=("rtol",))
    with pytest.raises(TypeError, match="unexpected keyword argument 'dt'"):
        take_options("f", {}, SolverOptions(dt=0.1), solver_fields=())


def test_the_sections_take_the_record_and_its_shortcuts_alike():
    from brakelib.dynamics.poincare import poincare_section, poincare_section_system

    s = systems.stuart_landau_system()
    a = poincare_section(s, "y", 0.0, t_transient=20.0, n_points=5, rtol=1e-8)
    b = poincare_section(s, "y", 0.0, t_transient=20.0, n_points=5, solver=SolverOptions(rtol=1e-8))
    assert np.array_equal(a.points, b.points) and a.steps == b.steps
    c = poincare_section_system(s.rhs, s.jac, s.y0, s.p, index=1, value=0.0, n_points=3, t_total=30.0)
    assert c.method == "dopri5" and len(c) == 3
    with pytest.raises(TypeError, match="unexpected keyword argument 'n_point'"):
        poincare_section(s, "y", 0.0, n_point=5)


def test_the_orbits_refuse_the_solver_fields():
    from brakelib.dynamics.orbits import periodic_orbit

    with pytest.raises(TypeError, match="unexpected keyword argument 'rtol'"):
        periodic_orbit(systems.stuart_landau_system(), [1.0, 0.0], "y", rtol=1e-9)


def test_simulate_has_no_step_bound():
    import brakelib
    from brakelib.model.equations import simulate

    with pytest.raises(TypeError, match="unexpected keyword argument 'max_steps'"):
        simulate(brakelib.fundamental(), 1.0, max_steps=10)
