"""Poincare sections: points on the plane, direction, Hermite crossing accuracy."""
import math

import numpy as np
import pytest

from brakelib.dynamics.systems import LORENZ_P, lorenz_jac, lorenz_rhs, osc_jac, osc_rhs
from brakelib import poincare as P
from brakelib import presets


@pytest.mark.parametrize("direction", [1, -1, 0])
def test_lorenz_points_on_plane_and_direction(direction):
    s = P.poincare_section_system(lorenz_rhs, lorenz_jac, [1.0, 1.0, 1.0], LORENZ_P, index=2, value=27.0,
                                  direction=direction, t_transient=10.0, n_points=50, t_total=200.0, dt=0.005)
    assert len(s) == 50
    assert np.all(np.abs(s.points[:, 2] - 27.0) <= 1e-9)
    assert np.all(np.diff(s.times) > 0) and s.times[0] >= 10.0
    out = np.empty(3)
    signs = []
    for x in s.points:
        lorenz_rhs(x, LORENZ_P, out)
        signs.append(np.sign(out[2]))
    signs = np.array(signs)
    if direction == 1:
        assert np.all(signs > 0)
    elif direction == -1:
        assert np.all(signs < 0)
    else:
        assert np.all(signs[1:] != signs[:-1])  # alternate up / down


def test_harmonic_oscillator_crossings_exact():
    # x'' = -x from (x, v) = (1, 0): x = cos t; upward crossings of x = 0 at t = 3pi/2 + 2 pi k
    # with v = +1. RK4 phase error ~ h^4 t / 120, Hermite interpolation error ~ h^4: 1e-7 is ample.
    s = P.poincare_section_system(osc_rhs, osc_jac, [1.0, 0.0], np.array([0.0, 1.0]), index=0, value=0.0,
                                  direction=1, n_points=10, t_total=100.0, dt=0.01)
    k = np.arange(10)
    np.testing.assert_allclose(s.times, 1.5 * math.pi + 2 * math.pi * k, atol=1e-7)
    np.testing.assert_allclose(s.points[:, 1], 1.0, atol=1e-7)
    assert np.all(s.points[:, 0] == 0.0)


def test_brake_section_fundamental_and_real():
    p = presets.real()
    s = P.poincare_section(p, "y_b", 0.0, +1, t_transient=0.02, n_points=20)
    assert len(s) == 20 and s.plane == "y_b"
    assert np.all(np.abs(s.points[:, 1]) <= 1e-9)
    assert np.all(s.points[:, 3] > 0)  # v_b > 0 when crossing upward
    s2 = P.poincare_section(p, "y_b", None, -1, t_transient=0.02, n_points=5)
    assert s2.value == 0.0 and np.all(s2.points[:, 3] < 0)
    # an unreached plane gives no points (and stops at t_total)
    s3 = P.poincare_section(p, "y_b", 1.0, 1, t_transient=0.0, n_points=5, t_total=0.005)
    assert len(s3) == 0


def test_bad_plane():
    with pytest.raises(ValueError):
        P.poincare_section(presets.real(), "x", 0.0)
    with pytest.raises(ValueError):
        P.poincare_section(presets.real(), "y_b", 0.0, direction=2)
    with pytest.raises(ValueError):
        P.poincare_section(presets.real(), "y_a")  # value needed
