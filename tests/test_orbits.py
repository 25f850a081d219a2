"""Periodic orbits by shooting: closed-form orbits of the Hopf normal form, quadratic
Newton convergence, the monodromy against finite differences of the flow, Floquet
exponents against the Lyapunov spectrum of the same orbit."""
import math

import numpy as np
import pytest

from brakelib.dynamics import orbits as O
from brakelib.dynamics.lyapunov import lyapunov_spectrum
from brakelib.dynamics.systems import stuart_landau_system
from brakelib.model.presets import fundamental

MU, OM, A, B = 1.0, 2.0, -1.0, 0.5


@pytest.fixture(scope="module")
def sl():
    return stuart_landau_system(mu=MU, omega=OM, a=A, b=B)


def test_stuart_landau_orbit_period_and_multiplier_closed_form(sl):
    r = math.sqrt(-MU / A)
    T = 2 * math.pi / (OM + B * r * r)
    o = O.periodic_orbit(sl, [1.3, 0.2], "y", 0.0, 1)
    np.testing.assert_allclose(o.points[0], [r, 0.0], atol=1e-9)
    assert o.period == pytest.approx(T, rel=1e-9)
    assert o.crossings == 1 and o.multipliers.shape == (1,)
    # radial linearisation mu + 3 a r^2 = -2 mu: m = exp(-2 mu T)
    assert o.multipliers[0].real == pytest.approx(math.exp(-2 * MU * T), rel=1e-6)
    assert o.stable
    # the full monodromy has the trivial multiplier 1 and the same nontrivial one
    np.testing.assert_allclose(sorted(abs(o.floquet)), sorted([1.0, math.exp(-2 * MU * T)]), rtol=1e-6)
    np.testing.assert_allclose(o.exponents, [-2 * MU], rtol=1e-6)
    np.testing.assert_allclose(o.amplitude, [2 * r, 2 * r], rtol=1e-3)


def test_multiple_and_single_shooting_agree(sl):
    o1 = O.periodic_orbit(sl, [1.3, 0.2], "y", 0.0, 1, crossings=3, segments=1)
    o3 = O.periodic_orbit(sl, [1.3, 0.2], "y", 0.0, 1, crossings=3, segments=3)
    assert o3.points.shape == (3, 2) and o1.points.shape == (1, 2)
    assert o1.period == pytest.approx(o3.period, rel=1e-10)
    assert o1.multipliers[0].real == pytest.approx(o3.multipliers[0].real, rel=1e-5)
    T = 2 * math.pi / (OM + B)
    assert o3.period == pytest.approx(3 * T, rel=1e-9)


def test_newton_converges_quadratically(sl):
    # single shooting from a guess 30% off the circle: e_(k+1) <= C e_k^2
    o = O.periodic_orbit(sl, [1.3, 0.0], "y", 0.0, 1, settings=O.OrbitSettings(tol=1e-13))
    e = np.array(o.residuals)
    assert len(e) >= 3
    k = int(np.argmax(e < 1e-2))
    ratios = e[k + 1:][e[k + 1:] > 1e-12] / e[k:][:len(e[k + 1:][e[k + 1:] > 1e-12])] ** 2
    assert ratios.size >= 1 and np.all(ratios < 10.0)
    # and far faster than linear: two steps from 1e-2 reach round-off
    assert e[-1] < 1e-13


def test_monodromy_matches_finite_differences_of_the_flow():
    s = fundamental(mu_s=0.65).as_system()
    y0 = np.array([1.3, 0.35, 0.05, -0.1])
    T = 1.0
    # flow to the first crossing of v_a = 0.05 downwards; compare Phi with central
    # differences of the section map (including the return-time correction)
    seg = O.section_flow(s, y0, 2, 0.05, -1, 1)
    D = O.reduced_map(seg, 2)
    keep = [0, 1, 3]
    fd = np.empty((3, 3))
    for j, c in enumerate(keep):
        h = 1e-6
        yp, ym = y0.copy(), y0.copy()
        yp[c] += h
        ym[c] -= h
        ep = O.section_flow(s, yp, 2, 0.05, -1, 1, monodromy=False, atol_ref=y0).end
        em = O.section_flow(s, ym, 2, 0.05, -1, 1, monodromy=False, atol_ref=y0).end
        fd[:, j] = (ep[keep] - em[keep]) / (2 * h)
    np.testing.assert_allclose(D, fd, atol=1e-4 * np.abs(fd).max())
    assert seg.time > 0 and T > 0


@pytest.fixture(scope="module")
def brake_orbit():
    s = fundamental(mu_s=0.65).as_system()
    return s, O.orbit_from_simulation(s, "v_a", 0.0, 1, t_transient=300.0, n_points=64)


def test_brake_orbit_is_a_fixed_point_and_periodic(brake_orbit):
    s, o = brake_orbit
    assert o.crossings == 1 and o.stable
    seg = O.section_flow(s, o.points[0], 2, 0.0, 1, 1, monodromy=False)
    np.testing.assert_allclose(seg.end, o.points[0], atol=1e-8 * np.abs(o.points).max())
    assert seg.time == pytest.approx(o.period, rel=1e-9)
    # the trivial Floquet multiplier is 1
    assert np.min(np.abs(o.floquet - 1.0)) < 1e-6


def test_floquet_exponents_equal_lyapunov_exponents_of_the_orbit(brake_orbit):
    s, o = brake_orbit
    r = lyapunov_spectrum(s, t_transient=0.0, t_total=300.0, y0=o.points[0], n_blocks=10)
    lam = np.sort(np.concatenate([[0.0], o.exponents]))[::-1]
    # the spectrum of a periodic orbit converges like 1/T (bias ~ log(cond)/T). The
    # fastest multiplier (exp(-69 T) ~ 1e-41) is below round-off of the monodromy and
    # is not resolved (documented in orbits.PeriodicOrbit): only the first three compare
    np.testing.assert_allclose(r.exponents[:3], lam[:3], atol=0.02)
    assert abs(o.multipliers[-1]) < 1e-6


def test_bad_input_is_rejected(sl):
    with pytest.raises(ValueError, match="segments"):
        O.periodic_orbit(sl, [1.0, 0.0], "y", 0.0, 1, crossings=3, segments=2)
    with pytest.raises(ValueError, match="direction"):
        O.periodic_orbit(sl, [1.0, 0.0], "y", 0.0, 0)
    with pytest.raises(ValueError, match="plane"):
        O.periodic_orbit(sl, [1.0, 0.0], "q", 0.0, 1)
    with pytest.raises(ValueError, match="rtol"):
        O.OrbitSettings(rtol=0.5)
    with pytest.raises(RuntimeError, match="does not return"):
        O.section_flow(sl, [1.0, 0.0], 1, 5.0, 1, 1)


def test_resection_gives_the_same_orbit_on_another_plane(brake_orbit):
    s, o = brake_orbit
    o2 = O.resection(s, o)
    assert o2.index != o.index or o2.value != o.value
    # the period and the Floquet multipliers do not depend on the section
    assert o2.period == pytest.approx(o.period, rel=1e-8)
    np.testing.assert_allclose(np.abs(o2.multipliers[:2]), np.abs(o.multipliers[:2]), rtol=1e-5)


def test_orbit_trajectory_closes_and_agrees_with_solve_ivp(brake_orbit):
    from scipy.integrate import solve_ivp

    from brakelib.dynamics import kernels

    s, o = brake_orbit
    assert kernels.registered("sampled", s.rhs, s.jac)  # the brake's disk-cached kernel serves it
    t, Y = O.orbit_trajectory(s, o, n_out=201)
    scale = np.abs(o.points).max()
    assert t[-1] == pytest.approx(o.period) and Y.shape == (201, 4)
    np.testing.assert_allclose(Y[0], o.points[0], atol=1e-14 * scale)
    np.testing.assert_allclose(Y[-1], o.points[0], atol=1e-7 * scale)  # one period later: back at the start

    def f(_, y):
        out = np.empty(4)
        s.rhs(y, s.p, out)
        return out

    ref = solve_ivp(f, (0.0, o.period), o.points[0], method="DOP853", rtol=1e-11, atol=1e-12 * scale,
                    t_eval=t[[50, 100, 150]])
    np.testing.assert_allclose(Y[[50, 100, 150]], ref.y.T, atol=1e-7 * scale)
