"""Equations of motion (eqs. 1-5), their Jacobian, the static equilibrium, the
linearisation and the time integrators behind :func:`brakelib.model.simulate`.

Independent references: the right-hand side is re-typed here from eqs. (2)-(5);
the Jacobian is checked against central differences; the integrators against
``scipy.integrate.solve_ivp(method="DOP853")`` run on the re-typed equations.
Errors are measured in units of the requested tolerance (DOPRI5) or through the
observed order of convergence (RK4).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from brakelib import model, presets
from brakelib.model.friction import dmu_dzeta, zeta_c

EPS = np.finfo(float).eps
PRESETS = ["fundamental", "real"]


# ---------------------------------------------------------------------------
# independent reference of eqs. (2)-(5)
def _sech(x):
    e = math.exp(-abs(x))
    return 2 * e / (1 + e * e)  # no overflow for large |x|


def rhs_ref(p):
    """dy/dt of eqs. (2)-(5) for state [y_a, y_b, v_a, v_b], re-typed from the paper."""
    s, c, d = math.sin(p.theta), math.cos(p.theta), p.delta_a
    z0 = math.sin(p.theta_A)  # V_c,o / V, eq. (1)

    def f(t, y):
        zeta = z0 + d * c * y[2] / p.V  # eq. (2)
        mu = p.mu_s * math.tanh(p.alpha_mu * zeta) * (p.mu_k + (1 - p.mu_k) * _sech(p.beta_mu * zeta))
        FN = p.k_H * (y[0] * s - y[1])  # eq. (4)
        if p.unilateral and p.N + FN < 0:
            FN = -p.N
        Ff = d * mu * (p.N + FN)
        return [y[2], y[3],
                (-p.c_a * y[2] - p.k_a * y[0] - FN * s - Ff * c) / p.m_a,  # eq. (3)
                (-p.c_b * y[3] - p.k_b * y[1] + FN) / p.m_b]

    return f


def K_ref(p, mu):
    """Friction-coupled stiffness of eq. (8), written from eq. (3)-(4)."""
    s, c, d, kh = math.sin(p.theta), math.cos(p.theta), p.delta_a, p.k_H
    f = s * s * (1 + d * mu / math.tan(p.theta))
    return np.array([[p.k_a + kh * f, -kh * (s + d * mu * c)], [-kh * s, p.k_b + kh]])


def mu_ref(z, p):
    return p.mu_s * math.tanh(p.alpha_mu * z) * (p.mu_k + (1 - p.mu_k) / math.cosh(p.beta_mu * z))


def lib_rhs(p, y):
    out = np.empty(4)
    model.rhs(np.asarray(y, dtype=float), model.pack(p), out)
    return out


def lib_jac(p, y):
    J = np.empty((4, 4))
    model.jac(np.asarray(y, dtype=float), model.pack(p), J)
    return J


def random_states(p, rng, n, contact=None):
    """States around the equilibrium covering stick, slip and negative sliding.
    ``contact``: None (anything), True (N + F_N > 0 with margin), False (separated)."""
    eq = model.equilibrium(p).y
    xs = max(abs(eq[0]), abs(eq[1]), p.N / p.k_a)
    zc = zeta_c(p)
    s = math.sin(p.theta)
    out = []
    for _ in range(n):
        zeta = rng.uniform(-3 * zc, 3 * math.sin(p.theta_A) + 3 * zc)
        va = (zeta - math.sin(p.theta_A)) * p.V / (p.delta_a * math.cos(p.theta))
        ya = eq[0] + xs * rng.uniform(-1, 1)
        if contact is None:
            yb = eq[1] + xs * rng.uniform(-1, 1)
        else:
            # N + k_H (y_a s - y_b) = N (1 - r): r < 1 in contact, r > 1 separated
            r = rng.uniform(-2.0, 0.5) if contact else rng.uniform(1.5, 3.0)
            yb = ya * s + r * p.N / p.k_H
        out.append(np.array([ya, yb, va, rng.uniform(-1, 1) * 0.1 * p.V]))
    return out


# ---------------------------------------------------------------------------
# right-hand side and Jacobian
@pytest.mark.parametrize("unilateral", [False, True])
@pytest.mark.parametrize("name", PRESETS)
def test_rhs_matches_eqs_2_to_5(name, unilateral):
    p = presets.preset(name, unilateral=unilateral)
    rng = np.random.default_rng(1)
    f = rhs_ref(p)
    states = random_states(p, rng, 30) + random_states(p, rng, 10, contact=False)
    for y in states:
        got, want = lib_rhs(p, y), np.array(f(0.0, y))
        scale = np.abs(want).max()
        np.testing.assert_allclose(got, want, rtol=0, atol=64 * EPS * scale)


def _fd_jacobian(p, y):
    """Central differences of model.rhs with per-component steps."""
    eq = model.equilibrium(p).y
    xs = max(abs(eq[0]), abs(eq[1]), p.N / p.k_a)
    h = np.array([1e-6 * xs, 1e-6 * xs, 1e-5 * p.V / p.alpha_mu, 1e-6 * p.V])
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h[j]
        J[:, j] = (lib_rhs(p, y + e) - lib_rhs(p, y - e)) / (2 * h[j])
    fscale = np.abs(lib_rhs(p, y)).max() + np.abs(lib_rhs(p, y + h)).max()
    return J, h, fscale


def _check_jac(p, y):
    J = lib_jac(p, y)
    Jfd, h, fscale = _fd_jacobian(p, y)
    for j in range(4):
        colscale = np.abs(Jfd[:, j]).max()
        # truncation of the central difference (relative ~ (h alpha / V)^2 ~ 1e-10
        # in the velocity column, zero in the linear ones) + rounding eps |f| / h
        tol = 1e-7 * colscale + 100 * EPS * fscale / h[j]
        err = np.abs(J[:, j] - Jfd[:, j]).max()
        assert err <= tol, (j, err, tol, J[:, j], Jfd[:, j])


@pytest.mark.parametrize("name", PRESETS)
def test_jac_against_finite_differences(name):
    p = presets.preset(name)
    for y in random_states(p, np.random.default_rng(2), 25):
        _check_jac(p, y)


@pytest.mark.parametrize("name", PRESETS)
def test_jac_against_finite_differences_unilateral(name):
    p = presets.preset(name, unilateral=True)
    rng = np.random.default_rng(3)
    for y in random_states(p, rng, 15, contact=True):
        _check_jac(p, y)
    for y in random_states(p, rng, 15, contact=False):
        _check_jac(p, y)
        # separated: no contact or friction force, the modes are uncoupled
        J = lib_jac(p, y)
        assert J[2, 0] == -p.k_a / p.m_a and J[2, 1] == 0.0 and J[2, 2] == -p.c_a / p.m_a
        assert J[3, 0] == 0.0 and J[3, 1] == -p.k_b / p.m_b


def test_jac_fixed_entries():
    p = presets.real()
    J = lib_jac(p, model.equilibrium(p).y)
    np.testing.assert_array_equal(J[:2], [[0, 0, 1, 0], [0, 0, 0, 1]])
    assert J[2, 3] == 0.0 and J[3, 2] == 0.0
    assert J[3, 3] == -p.c_b / p.m_b


# ---------------------------------------------------------------------------
# equilibrium and linearisation
@pytest.mark.parametrize("name", PRESETS + ["fundamental_table"])
def test_equilibrium_is_a_zero_of_rhs(name):
    p = presets.fundamental("table") if name == "fundamental_table" else presets.preset(name)
    eq = model.equilibrium(p)
    out = lib_rhs(p, eq.y)
    s = math.sin(p.theta)
    accel = (p.k_a * abs(eq.y[0]) + p.k_H * (abs(eq.y[0]) * s + abs(eq.y[1])) + p.N) / min(p.m_a, p.m_b)
    assert np.all(out[:2] == 0.0)
    assert np.abs(out[2:]).max() <= 16 * EPS * accel
    # independently: K(mu_0) y = [-delta_a mu_0 N cos(theta), 0] (eq. 6's forcing)
    mu0 = mu_ref(math.sin(p.theta_A), p)
    y = np.linalg.solve(K_ref(p, mu0), [-p.delta_a * mu0 * p.N * math.cos(p.theta), 0.0])
    np.testing.assert_allclose(eq.y[:2], y, rtol=1e-13)
    assert eq.y[2] == 0.0 and eq.y[3] == 0.0
    assert eq.zeta0 == math.sin(p.theta_A)
    assert eq.mu0 == pytest.approx(mu0, rel=1e-14)
    assert eq.contact_force == pytest.approx(p.N + p.k_H * (y[0] * s - y[1]), rel=1e-12)


@pytest.mark.parametrize("name", PRESETS)
def test_linearise_matches_eq8_and_jacobian(name):
    p = presets.preset(name)
    eq = model.equilibrium(p)
    lin = model.linearise(p)
    np.testing.assert_array_equal(lin.M, np.diag([p.m_a, p.m_b]))
    np.testing.assert_array_equal(lin.C_structural, np.diag([p.c_a, p.c_b]))
    np.testing.assert_allclose(lin.K, K_ref(p, eq.mu0), rtol=1e-14)
    slope = math.cos(p.theta) ** 2 * eq.contact_force * dmu_dzeta(eq.zeta0, p) / p.V
    assert lin.friction_slope_damping == pytest.approx(slope, rel=1e-14)
    np.testing.assert_allclose(lin.C, np.diag([p.c_a + slope, p.c_b]), rtol=1e-14)
    # the first-order matrix is the Jacobian of rhs at the equilibrium
    J = lib_jac(p, eq.y)
    np.testing.assert_allclose(lin.A, J, rtol=1e-12, atol=1e-12 * np.abs(J).max())
    # mu_value replaces mu_0 in the stiffness only
    lin2 = model.linearise(p, mu_value=0.9)
    np.testing.assert_allclose(lin2.K, K_ref(p, 0.9), rtol=1e-14)
    np.testing.assert_array_equal(lin2.C, lin.C)


def test_equilibrium_singular_stiffness_raises():
    # det K(mu_0) = k_a (k_b + k_H) + k_H k_b f(mu_0): zero for k_a = -k_H k_b f / (k_b + k_H),
    # positive when the equilibrium is spragged (f < 0, the real brake)
    p = presets.real()
    mu0 = mu_ref(math.sin(p.theta_A), p)
    s = math.sin(p.theta)
    f = s * s * (1 + p.delta_a * mu0 / math.tan(p.theta))
    assert f < 0
    ka = -p.k_H * p.k_b * f / (p.k_b + p.k_H)
    assert abs(np.linalg.det(K_ref(p.replace(k_a=ka), mu0))) < 1e-9 * p.k_H**2
    with pytest.raises(ValueError, match="singular"):
        model.equilibrium(p.replace(k_a=ka))
    model.equilibrium(p.replace(k_a=ka * 1.01))  # nearby: regular


def test_helpers_match_eqs():
    p = presets.real()
    v = np.linspace(-0.2, 0.2, 11)
    zeta = (p.V * math.sin(p.theta_A) + p.delta_a * math.cos(p.theta) * v) / p.V
    np.testing.assert_allclose(model.sliding_ratio(p, v), zeta, rtol=1e-15, atol=1e-17)
    np.testing.assert_allclose(model.friction_coefficient(p, v), [mu_ref(z, p) for z in zeta], rtol=1e-14)
    ya, yb = np.array([0.0, 1e-7]), np.array([1e-6, 0.0])
    fc = p.N + p.k_H * (ya * math.sin(p.theta) - yb)
    np.testing.assert_allclose(model.contact_force(p, ya, yb), fc, rtol=1e-15)
    assert fc[0] < 0
    np.testing.assert_allclose(model.contact_force(p.replace(unilateral=True), ya, yb), np.maximum(fc, 0))


def test_initial_state_follows_table1():
    for name, v0 in [("fundamental", 0.01), ("real", 0.001)]:
        p = presets.preset(name)
        y = model.initial_state(p)
        eq = model.equilibrium(p).y
        np.testing.assert_array_equal(y - [0, 0, v0, 0], eq)
        # a modified preset keeps Table 1's initial velocity
        p2 = p.replace(c_a=p.c_a * 2)
        assert model.initial_state(p2)[2] == v0
    p = presets.real().replace(name="custom")
    assert model.initial_state(p)[2] == pytest.approx(0.01 * p.V)
    assert model.initial_state(presets.real(), v_a0=0.5)[2] == 0.5


# ---------------------------------------------------------------------------
# simulate: errors
@pytest.mark.parametrize("kw", [dict(t_end=0.0), dict(t_end=-1.0), dict(t_end=math.nan), dict(t_end=math.inf),
                                dict(dt=0.0), dict(dt=-1e-3), dict(dt=math.nan),
                                dict(method="euler"), dict(t_transient=-0.1), dict(t_transient=2.0),
                                dict(y0=[0.0, 0.0, 0.0]), dict(y0=[0.0, 0.0, math.nan, 0.0]),
                                dict(t_out=[0.5, 0.2]), dict(t_out=[-0.1, 0.5]), dict(t_out=[])])
def test_simulate_rejects_bad_arguments(kw):
    kw = {"t_end": 1.0, **kw}
    t_end = kw.pop("t_end")
    with pytest.raises(ValueError) as ei:
        model.simulate(presets.fundamental(), t_end, **kw)
    key = next(iter(kw)) if kw else "t_end"
    assert key in str(ei.value)


@pytest.mark.parametrize("name,dt", [("fundamental", 1.0), ("real", 1e-3)])
def test_simulate_raises_on_divergence(name, dt):
    # omega * dt beyond RK4's stability limit 2.83: the state blows up
    p = presets.preset(name)
    t_end = 200 * dt
    with pytest.raises(RuntimeError, match="diverged"):
        model.simulate(p, t_end, dt=dt)


def test_simulation_record_is_consistent():
    p = presets.real().with_damping(0.1)
    sim = model.simulate(p, 2e-3, n_out=501, t_transient=1e-3)
    np.testing.assert_array_equal(sim.t, np.linspace(1e-3, 2e-3, 501))
    assert sim.y.shape == (501, 4) and sim.method == "rk4" and sim.dt == model.default_dt(p)
    np.testing.assert_array_equal(sim.v_a, sim.y[:, 2])
    np.testing.assert_allclose(sim.zeta, model.sliding_ratio(p, sim.y[:, 2]), rtol=1e-15)
    np.testing.assert_allclose(sim.mu, model.friction_coefficient(p, sim.y[:, 2]), rtol=1e-15)
    np.testing.assert_allclose(sim.contact_force, model.contact_force(p, sim.y[:, 0], sim.y[:, 1]), rtol=1e-15)
    assert sim.min_contact_force == sim.contact_force.min()
    assert sim.tensile_fraction == np.mean(sim.contact_force < 0)
    assert sim.negative_sliding_fraction == np.mean(sim.zeta < 0)
    assert sim.steps == math.ceil(2e-3 / sim.dt - 1e-9) or sim.steps == math.ceil(2e-3 / sim.dt) + 1
    # t_out = 0 returns the initial state exactly
    sim0 = model.simulate(p, 1e-4, t_out=[0.0, 1e-4])
    np.testing.assert_array_equal(sim0.y[0], model.initial_state(p))


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_sampling_does_not_change_the_steps(method):
    p = presets.real().with_damping(0.1)
    a = model.simulate(p, 1e-3, method=method, n_out=2)
    b = model.simulate(p, 1e-3, method=method, n_out=1001)
    assert a.steps == b.steps
    np.testing.assert_array_equal(a.y[-1], b.y[-1])


# ---------------------------------------------------------------------------
# integrators against scipy DOP853
CASES = {
    # fundamental: mu_s = 0.65, ~6 squeal periods (T ~ 1.4 s) of growth into the limit cycle
    # (theta_A = "kmu2": a smooth growth phase that never sticks within 10 s, so the
    # asymptotic order of the methods is visible at coarse steps)
    "fundamental": (lambda: presets.fundamental(theta_A="kmu2", mu_s=0.65), 10.0),
    # real brake, 10 % damping: ~15 periods (T ~ 0.34 ms), growth and negative sliding
    "real": (lambda: presets.real().with_damping(0.1), 5e-3),
}


@functools.lru_cache(maxsize=None)
def reference(name):
    make, T = CASES[name]
    p = make()
    y0 = model.initial_state(p)
    xs = max(abs(y0[0]), abs(y0[1]), p.N / p.k_a)
    atol = 1e-14 * np.array([xs, xs, p.V, p.V])  # tiny: below every component's accuracy need
    t_out = np.linspace(0.0, T, 11)
    sol = solve_ivp(rhs_ref(p), (0.0, T), y0, method="DOP853", rtol=1e-12, atol=atol, t_eval=t_out)
    assert sol.success
    Y = sol.y.T
    return p, T, t_out, Y, np.abs(Y).max(axis=0)


def _rel_err(sim_y, Y, scale):
    return (np.abs(sim_y - Y) / scale).max()


@pytest.mark.parametrize("name,dts", [("fundamental", [0.01, 0.005, 0.0025]),
                                      ("real", [2.148e-7, 1.074e-7, 5.37e-8])])
def test_rk4_converges_with_order_4(name, dts):
    """Error against DOP853 drops ~16x per halving of dt (order 4 +- 0.5).
    The real brake's steps are below default_dt / 8: the friction reversal at
    zeta = 0 (width 1 / alpha_mu) is crossed in ~0.4 us during negative sliding,
    and only steps below that are in the asymptotic regime."""
    p, T, t_out, Y, scale = reference(name)
    errs = [_rel_err(model.simulate(p, T, dt=dt, method="rk4", t_out=t_out).y, Y, scale) for dt in dts]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 4.0) < 0.5), (errs, orders)
    assert errs[-1] < 1e-7  # and it converges to the reference, not elsewhere


def test_rk4_default_step_fundamental_is_accurate():
    p, T, t_out, Y, scale = reference("fundamental")
    sim = model.simulate(p, T, method="rk4", t_out=t_out)
    assert _rel_err(sim.y, Y, scale) < 1e-8


def test_rk4_default_step_real_is_within_a_few_percent():
    """At default_dt (T/200) the real brake trajectory at 10 % damping is only
    accurate to ~2 % after 5 ms (the friction reversal is under-resolved); pinned
    here so that a change of default_dt is noticed."""
    p, T, t_out, Y, scale = reference("real")
    sim = model.simulate(p, T, method="rk4", t_out=t_out)
    assert _rel_err(sim.y, Y, scale) < 0.05


@pytest.mark.parametrize("name", PRESETS)
@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
def test_dopri5_endpoint_error_in_units_of_rtol(name, rtol):
    """Global error at t_end (a step end: no interpolation) within a modest
    multiple of the requested tolerance, component-wise on each component's scale."""
    p, T, t_out, Y, scale = reference(name)
    atol = 1e-6 * rtol * scale.min()
    sim = model.simulate(p, T, method="dopri5", rtol=rtol, atol=atol, t_out=t_out)
    err = (np.abs(sim.y[-1] - Y[-1]) / scale).max() / rtol
    assert err < 25, err


@pytest.mark.parametrize("name", PRESETS)
def test_dopri5_error_follows_tolerance(name):
    p, T, t_out, Y, scale = reference(name)
    errs = []
    for rtol in (1e-5, 1e-9):
        sim = model.simulate(p, T, method="dopri5", rtol=rtol, atol=1e-6 * rtol * scale.min(), t_out=t_out)
        errs.append(_rel_err(sim.y, Y, scale))
    assert errs[1] < errs[0] / 100, errs
    assert errs[0] < 1e-5 * 1e3


def test_dopri5_sampled_error_in_units_of_rtol():
    p, T, t_out, Y, scale = reference("fundamental")
    rtol = 1e-10
    sim = model.simulate(p, T, method="dopri5", rtol=rtol, atol=1e-6 * rtol * scale.min(), t_out=t_out)
    err = _rel_err(sim.y, Y, scale) / rtol
    assert err < 25, err


def test_rk4_and_dopri5_agree():
    p, T, t_out, Y, scale = reference("fundamental")
    a = model.simulate(p, T, method="rk4", dt=0.0025, t_out=t_out)
    b = model.simulate(p, T, method="dopri5", rtol=1e-10, atol=1e-18, t_out=t_out)
    assert _rel_err(a.y, b.y, scale) < 1e-7


def test_brake_system_scale_and_blowup_limit():
    """The blow-up limit is BLOWUP_FACTOR x the state scale (N / k_a + V), and the
    system carries that scale (finite-difference steps use it, not the limit)."""
    from brakelib import presets
    from brakelib.model import equations as eq

    for p in (presets.fundamental(), presets.real()):
        sys_ = p.as_system()
        assert sys_.scale == pytest.approx(p.N / p.k_a + p.V, rel=1e-15)
        assert sys_.limit == pytest.approx(eq.BLOWUP_FACTOR * sys_.scale, rel=1e-15)
        # every state on the attractor stays far below the limit (Table 1 start, a few periods)
        sim = eq.simulate(p, t_end=20 * sys_.time_scale, n_out=2001)
        assert np.abs(sim.y).max() < 1e-2 * sys_.limit
