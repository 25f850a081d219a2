"""The integrator core: adaptive DOPRI5 with tangent vectors, flow and monodromy."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from brakelib.dynamics import integrate as I
from brakelib.dynamics.systems import LORENZ_P, lorenz_jac, lorenz_rhs, osc_jac, osc_rhs


def test_monodromy_of_linear_oscillator_is_expm():
    # y' = A y: phi_T(y0) = e^{AT} y0 and Phi(T) = e^{AT} exactly
    zeta, w, T = 0.1, 2.0, 7.3
    A = np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])
    f = I.flow_and_monodromy(osc_rhs, osc_jac, [1.0, 0.5], np.array([zeta, w]), T, rtol=1e-11, atol=1e-13)
    E = expm(A * T)
    np.testing.assert_allclose(f.monodromy, E, atol=1e-9)
    np.testing.assert_allclose(f.y, E @ [1.0, 0.5], atol=1e-9)
    assert f.t == T and f.steps > 0


def test_lorenz_flow_against_solve_ivp_and_finite_differences():
    y0, T = np.array([1.0, 1.0, 20.0]), 1.5
    f = I.flow_and_monodromy(lorenz_rhs, lorenz_jac, y0, LORENZ_P, T, rtol=1e-11, atol=1e-12)

    def g(t, y):
        out = np.empty(3)
        lorenz_rhs(y, LORENZ_P, out)
        return out

    ref = solve_ivp(g, (0, T), y0, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
    np.testing.assert_allclose(f.y, ref, rtol=1e-7, atol=1e-7)
    # Phi = d phi_T / d y0 by central differences of the flow
    eps = 1e-6
    fd = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = eps
        a = solve_ivp(g, (0, T), y0 + e, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
        b = solve_ivp(g, (0, T), y0 - e, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
        fd[:, j] = (a - b) / (2 * eps)
    np.testing.assert_allclose(f.monodromy, fd, rtol=1e-5, atol=1e-5 * np.abs(fd).max())
    # Liouville: det Phi = exp(trace J T), trace = -(sigma + 1 + beta)
    assert np.linalg.det(f.monodromy) == pytest.approx(math.exp(-(10 + 1 + 8 / 3) * T), rel=1e-7)


def test_tangent_error_control_refines_the_step():
    # the tangent columns' error enters the norm: a contracting tangent direction
    # that the state never excites still limits the step (diagonal system, y = 0
    # in the stiff coordinate); with atol = 0 each column is held to rtol relative
    from brakelib.dynamics.systems import diag_jac, diag_rhs

    p = np.array([-1.0, -500.0])
    f = I.flow_and_monodromy(diag_rhs, diag_jac, [1.0, 0.0], p, 0.1, rtol=1e-9, atol=0.0)
    np.testing.assert_allclose(np.diag(f.monodromy), np.exp(0.1 * p), rtol=1e-6)
    state_only = I.flow_and_monodromy(diag_rhs, diag_jac, [1.0, 0.0], np.array([-1.0, -1.0]), 0.1, rtol=1e-9,
                                      atol=0.0)
    assert f.steps > 5 * state_only.steps
    assert f.monodromy[0, 1] == 0.0 and f.monodromy[1, 0] == 0.0


def test_flow_deterministic_and_bad_input():
    a = I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, 2.0)
    b = I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, 2.0)
    assert np.array_equal(a.monodromy, b.monodromy) and np.array_equal(a.y, b.y)
    with pytest.raises(ValueError, match="T="):
        I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, -1.0)
    with pytest.raises(ValueError, match="rtol="):
        I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, 1.0, rtol=0.0)
    with pytest.raises(ValueError, match="y0="):
        I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, math.nan, 1.0], LORENZ_P, 1.0)
    with pytest.raises(RuntimeError, match="step count bound"):
        I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, 100.0, max_steps=10)
    with pytest.raises(TypeError, match="'max_step'"):
        I.flow_and_monodromy(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, 1.0, max_step=10)
