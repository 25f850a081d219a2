"""Periodic orbits by orthogonal collocation (brakelib.dynamics.collocation): closed-form
orbits and multipliers of normal forms with decoupled stable directions (a multiplier
of 1e-200 and a complex pair of 1e-109), the superconvergence order h^(2m) of the
period, the brake's orbit against multiple shooting and its stick-zone multiplier
against Liouville's formula integrated by scipy, and bad input."""
import math

import numpy as np
import pytest
from numba import njit

from brakelib.dynamics import collocation as C
from brakelib.dynamics import orbits as O
from brakelib.dynamics.system import System
from brakelib.model.presets import fundamental

MU, OM, A, B = 1.0, 2.0, -1.0, 0.5
T_SL = 2 * math.pi / (OM + B * (-MU / A))  # period of the Stuart-Landau circle r^2 = -mu / a


@njit(cache=True)
def _sl_rhs(y, p, out):
    # Stuart-Landau in (y0, y1) and a decoupled linear stable part in (y2, y3): y2' = -k y2 - nu y3, y3' = nu y2 - k y3
    mu, w, a, b, k, nu = p[0], p[1], p[2], p[3], p[4], p[5]
    r2 = y[0] * y[0] + y[1] * y[1]
    out[0] = mu * y[0] - w * y[1] + (a * y[0] - b * y[1]) * r2
    out[1] = w * y[0] + mu * y[1] + (b * y[0] + a * y[1]) * r2
    for i in range(2, y.shape[0]):
        out[i] = -k * y[i]
    if y.shape[0] == 4:
        out[2] -= nu * y[3]
        out[3] += nu * y[2]


@njit(cache=True)
def _sl_jac(y, p, J):
    mu, w, a, b, k, nu = p[0], p[1], p[2], p[3], p[4], p[5]
    x, v = y[0], y[1]
    r2 = x * x + v * v
    J[:, :] = 0.0
    J[0, 0] = mu + a * r2 + (a * x - b * v) * 2.0 * x
    J[0, 1] = -w - b * r2 + (a * x - b * v) * 2.0 * v
    J[1, 0] = w + b * r2 + (b * x + a * v) * 2.0 * x
    J[1, 1] = mu + a * r2 + (b * x + a * v) * 2.0 * v
    for i in range(2, y.shape[0]):
        J[i, i] = -k
    if y.shape[0] == 4:
        J[2, 3] = -nu
        J[3, 2] = nu


def _sl(n, kappa, nu=0.0):
    p = np.array([MU, OM, A, B, kappa, nu])
    return System(rhs=_sl_rhs, jac=_sl_jac, p=p, y0=np.r_[1.0, 0.0, np.zeros(n - 2)], dt=0.01,
                  state_names=("x", "y", "z", "w")[:n], label=f"Stuart-Landau + {n - 2} linear")


def _circle_guess(n, radius=1.2, period=2.4):
    # a circle of the wrong radius and period: Newton has to find both
    t = np.linspace(0.0, period, 60)
    Y = np.zeros((t.size, n))
    Y[:, 0], Y[:, 1] = radius * np.cos(2 * math.pi * t / period), radius * np.sin(2 * math.pi * t / period)
    return t, Y


def test_a_multiplier_of_1e_minus_200_is_resolved():
    kappa = 200 * math.log(10) / T_SL  # exp(-kappa T) = 1e-200
    s = _sl(3, kappa)
    o = C.collocation_orbit(s, _circle_guess(3), plane="y", value=0.0, settings=C.CollocationSettings(intervals=400))
    assert o.period == pytest.approx(T_SL, rel=1e-10)
    # nontrivial multipliers exp(-2 mu T) (radial) and exp(-kappa T) (the z direction), by decreasing modulus
    np.testing.assert_allclose(o.log_moduli, [-2 * MU * T_SL, -kappa * T_SL], rtol=1e-6)
    assert o.multipliers[0].real == pytest.approx(math.exp(-2 * MU * T_SL), rel=1e-8)
    assert o.multipliers[1].real == pytest.approx(1e-200, rel=1e-4)
    assert abs(o.trivial - 1.0) < 1e-8
    assert o.stable and o.unstable_dimension() == 0
    np.testing.assert_allclose(o.exponents, [-2 * MU, -kappa], rtol=1e-6)
    # the section point and the solution lie on the circle r = 1
    np.testing.assert_allclose(o.points, [[1.0, 0.0, 0.0]], atol=1e-10)
    Y = o(np.linspace(0.0, o.period, 37))
    np.testing.assert_allclose(np.hypot(Y[:, 0], Y[:, 1]), 1.0, atol=1e-9)


def test_an_underflowing_complex_pair_keeps_its_log_modulus_and_angle():
    kappa, nu = 100.0, 3.0  # pair exp((-kappa +- i nu) T): |m| = 1e-109, below any formed monodromy's round-off
    s = _sl(4, kappa, nu)
    o = C.collocation_orbit(s, _circle_guess(4), settings=C.CollocationSettings(intervals=400))
    assert 2 in o.blocks
    np.testing.assert_allclose(o.log_moduli, [-2 * MU * T_SL, -kappa * T_SL, -kappa * T_SL], rtol=1e-7)
    ang = np.angle(o.multipliers[1:])
    np.testing.assert_allclose(sorted(ang), sorted([math.remainder(nu * T_SL, 2 * math.pi),
                                                    -math.remainder(nu * T_SL, 2 * math.pi)]), atol=1e-7)


def test_an_underflowing_multiplier_is_still_represented():
    # exp(-kappa T) = 1e-400: the value underflows to 0, its log-modulus does not
    kappa = 400 * math.log(10) / T_SL
    o = C.collocation_orbit(_sl(3, kappa), _circle_guess(3), settings=C.CollocationSettings(intervals=600))
    assert o.multipliers[1] == 0.0
    # kappa T h = 1.5 per interval: Gauss collocation's (m, m) Pade approximation of the
    # decay errs by ~(kappa T h)^(2m+1) / 2.6e7 per interval in the log
    assert o.log_moduli[1] == pytest.approx(-kappa * T_SL, rel=1e-5)


@pytest.mark.parametrize("m", [2, 4])
def test_the_period_converges_like_h_to_the_2m(m):
    s = _sl(2, 0.0)
    errs = [abs(C.collocation_orbit(s, _circle_guess(2), settings=C.CollocationSettings(
        intervals=N, degree=m, adapt=0)).period - T_SL) for N in (4, 8, 16)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    np.testing.assert_allclose(orders, 2 * m, atol=0.4)


def test_lobatto_nodes_and_the_adapted_mesh_give_the_same_orbit():
    s = _sl(2, 0.0)
    o1 = C.collocation_orbit(s, _circle_guess(2), settings=C.CollocationSettings(intervals=40, nodes="lobatto"))
    o2 = C.collocation_orbit(s, o1, settings=C.CollocationSettings(intervals=40, adapt=2))
    assert o1.period == pytest.approx(T_SL, rel=1e-11) and o2.period == pytest.approx(T_SL, rel=1e-11)
    assert np.all(np.diff(o2.mesh) > 0) and o2.mesh[0] == 0.0 and o2.mesh[-1] == 1.0


def test_periodic_schur_against_the_formed_product():
    rng = np.random.default_rng(3)
    Phi = rng.normal(size=(7, 4, 4))
    M = np.eye(4)
    for P in Phi:
        M = P @ M
    ev = np.linalg.eigvals(M)
    v, lm, _, _ = C.periodic_schur_multipliers(Phi)
    np.testing.assert_allclose(sorted(v, key=lambda z: (abs(z), z.imag)),
                               sorted(ev, key=lambda z: (abs(z), z.imag)), rtol=1e-9)
    np.testing.assert_allclose(lm, np.log(np.abs(v)), rtol=1e-12)


# ---------------------------------------------------------------------------- the brake
@pytest.fixture(scope="module")
def brake():
    s = fundamental(mu_s=0.5).as_system()  # the small cycle born at the Hopf point mu_s ~ 0.3215
    o = O.periodic_orbit(s, [0.98666759, 0.27507338, 0.0, -0.04619557], "v_a", 0.0, 1)
    c = C.collocation_orbit(s, o, plane="v_a", value=0.0)  # 200 intervals of degree 4, one redistribution
    return s, o, c


def test_collocation_agrees_with_shooting_on_the_brake(brake):
    s, o, c = brake
    assert c.period == pytest.approx(o.period, rel=1e-7)
    # the complex pair near the unit circle (the decisive multipliers)
    np.testing.assert_allclose(np.sort_complex(c.multipliers[:2]), np.sort_complex(o.multipliers[:2]), rtol=1e-6)
    assert abs(c.trivial - 1.0) < 1e-8
    assert c.crossings == 1 and c.stable == o.stable
    np.testing.assert_allclose(c.points, o.points, atol=1e-7 * np.abs(o.points).max())


def _liouville(s, y0, T):
    """int_0^T trace J dt along the flow from y0, and the state at T, by scipy's DOP853
    (independent of both methods)."""
    from scipy.integrate import solve_ivp

    out, J = np.empty(s.n), np.empty((s.n, s.n))

    def f(_, y):
        s.rhs(y[:-1], s.p, out)
        s.jac(y[:-1], s.p, J)
        return np.r_[out, np.trace(J)]

    r = solve_ivp(f, (0.0, T), np.r_[y0, 0.0], method="DOP853", rtol=1e-12, atol=1e-13)
    return r.y[-1, -1], r.y[:-1, -1]


def test_the_stick_zone_multiplier_satisfies_liouvilles_formula(brake):
    s, o, c = brake
    trace, end = _liouville(s, c.points[0], c.period)
    np.testing.assert_allclose(end, c.points[0], atol=1e-9)  # one period later, back on the orbit
    # prod of all multipliers = exp(int_0^T trace J dt), in logs
    assert c.floquet_log_moduli.sum() == pytest.approx(trace, rel=1e-8)
    # hence the stick-zone multiplier, ~3e-13: below what one formed monodromy resolves
    stick = trace - c.log_moduli[:2].sum()
    assert c.log_moduli[2] == pytest.approx(stick, rel=1e-8)
    assert c.multipliers[2].real == pytest.approx(math.exp(stick), rel=1e-6) and c.multipliers[2] < 1e-12


def test_collocation_agrees_with_shooting_on_the_real_brake():
    from brakelib.model.presets import real

    s = real().as_system()
    o = O.orbit_from_simulation(s, "v_a", 0.0, 1, n_points=48)
    c = C.collocation_orbit(s, o, plane="v_a", value=0.0)
    assert c.period == pytest.approx(o.period, rel=1e-7)
    np.testing.assert_allclose(c.multipliers[:2], o.multipliers[:2], rtol=1e-6)
    assert abs(c.trivial - 1.0) < 1e-8
    trace, _ = _liouville(s, c.points[0], c.period)
    assert c.floquet_log_moduli.sum() == pytest.approx(trace, rel=1e-6) and c.log_moduli[-1] < -50


def test_periodic_orbit_dispatches_to_collocation(brake):
    s, o, c = brake
    d = O.periodic_orbit(s, o.points[0], "v_a", 0.0, 1, method="collocation")
    assert isinstance(d, C.CollocationOrbit) and d.crossings == 1
    assert d.period == pytest.approx(o.period, rel=1e-7)
    np.testing.assert_allclose(d.log_moduli, c.log_moduli, rtol=1e-4)


# ---------------------------------------------------------------------------- bad input
def test_bad_input_is_rejected():
    s = _sl(2, 0.0)
    for kw in ({"intervals": 1}, {"degree": 0}, {"degree": 8}, {"nodes": "chebyshev"}, {"adapt": -1}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            C.CollocationSettings(**kw)
    with pytest.raises(ValueError, match="method"):
        O.periodic_orbit(s, [1.0, 0.0], "y", 0.0, 1, method="spectral")
    with pytest.raises(ValueError, match="CollocationSettings"):
        O.periodic_orbit(s, [1.0, 0.0], "y", 0.0, 1, method="collocation", settings=O.OrbitSettings())
    with pytest.raises(ValueError, match="OrbitSettings"):
        O.periodic_orbit(s, [1.0, 0.0], "y", 0.0, 1, settings=C.CollocationSettings())
    with pytest.raises(ValueError, match="guess"):
        C.collocation_orbit(s, (np.arange(3.0), np.zeros((3, 2))))
    with pytest.raises(ValueError, match="direction"):
        C.collocation_orbit(s, _circle_guess(2), plane="y", direction=0)
    with pytest.raises(RuntimeError, match="did not converge"):
        C.collocation_orbit(s, _circle_guess(2, radius=3.0, period=1.0), settings=C.CollocationSettings(max_iter=2))


# ---------------------------------------------------------------------------- continuation
def test_bautin_fold_of_cycles_by_collocation_continuation():
    from brakelib.dynamics import continuation as Cn
    from brakelib.dynamics.systems import bautin_system

    beta, omega = 1.0, 1.0
    s = bautin_system(mu=0.2, beta=beta, omega=omega)
    o = C.collocation_orbit(s, _circle_guess(2, 1.1, 2 * math.pi), plane="y", value=0.0,
                            settings=C.CollocationSettings(intervals=20))
    br = Cn.continue_orbits(s, 0, (-0.5, 0.2), o, 0.2, direction=-1, method="collocation")
    lpc = [p for p in br.special if p.type == "LPC"]
    assert len(lpc) == 1 and lpc[0].accuracy < 1e-6
    assert lpc[0].value == pytest.approx(-beta ** 2 / 4, abs=1e-8)  # closed form
    assert lpc[0].state[0] == pytest.approx(math.sqrt(beta / 2), abs=1e-3)
    T = 2 * math.pi / omega
    for p in br.points[::7]:
        r2 = p.state[0] ** 2  # on a cycle: mu + beta r^2 - r^4 = 0; radial multiplier exp(2 r^2 (beta - 2 r^2) T)
        assert p.value + beta * r2 - r2 * r2 == pytest.approx(0.0, abs=1e-8)
        assert p.period == pytest.approx(T, rel=1e-10)
        assert p.orbit.log_moduli[0] == pytest.approx(2 * r2 * (beta - 2 * r2) * T, rel=1e-7, abs=1e-7)
    assert br.points[0].stable and not br.points[-1].stable
    # past the fold the inner cycle shrinks onto the subcritical Hopf point mu = 0
    assert br.stop == "zero amplitude" and abs(br.points[-1].value) < 1e-4


def test_brake_period_doubling_by_collocation_equals_shooting():
    from brakelib.dynamics import continuation as Cn

    base = fundamental()
    s = base.replace(mu_s=0.5).as_system()
    o = O.periodic_orbit(s, [0.98666759, 0.27507338, 0.0, -0.04619557], "v_a", 0.0, 1)
    stop = lambda bp, sp: any(x.type == "PD" for x in sp)  # noqa: E731
    sh = Cn.continue_orbits(base, "mu_s", (0.3, 0.9), o, 0.5, max_points=300, resections=0, stop_test=stop)
    pd_s = [x for x in sh.special if x.type == "PD"][0]
    # start collocation a little before the doubling, from a shooting point of that branch
    start = [p for p in sh.points if p.value < pd_s.value - 0.01][-1]
    co = Cn.continue_orbits(base, "mu_s", (0.3, 0.9), start.orbit, start.value, max_points=60, stop_test=stop,
                            method="collocation")
    pd_c = [x for x in co.special if x.type == "PD"][0]
    assert pd_c.value == pytest.approx(pd_s.value, abs=1e-7)
    assert pd_c.period == pytest.approx(pd_s.period, rel=1e-7)
    m = pd_c.orbit.multipliers
    assert np.min(np.abs(m + 1.0)) < 1e-6
    # the stick zone's contraction there, exp(-211), which shooting puts at round-off
    # (~1e-15): Liouville's formula, with the default mesh (half of it placed by the
    # stiffness), and not with AUTO's monitor alone, which misses the stiff stretch
    sys_pd = base.replace(mu_s=pd_s.value).as_system()
    trace, _ = _liouville(sys_pd, pd_s.orbit.points[0], pd_s.orbit.period)
    c = C.collocation_orbit(sys_pd, pd_s.orbit)
    assert c.floquet_log_moduli.sum() == pytest.approx(trace, rel=2e-5) and trace < -200
    auto = C.collocation_orbit(sys_pd, pd_s.orbit, settings=C.CollocationSettings(stiff_share=0.0))
    assert abs(auto.floquet_log_moduli.sum() - trace) > 0.1 * abs(trace)


def test_cli_continue_by_collocation(capsys):
    import json

    from brakelib.cli import main

    rc = main(["continue", "--preset", "fundamental", "--param", "mu_s", "--range", "0.3", "0.36", "--json",
               "--method", "collocation"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "collocation"
    cyc = [b for b in out["branches"] if b["kind"] == "periodic"]
    assert len(cyc) == 1 and cyc[0]["points"][-1]["value"] >= 0.36 and cyc[0]["points"][0]["stable"]
    assert main(["continue", "--preset", "fundamental", "--param", "mu_s", "--range", "0.3", "0.36",
                 "--method", "collocation", "--normal-forms"]) != 0
