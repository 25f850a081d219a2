"""Cycle-bifurcation curves continued as curves (brakelib.dynamics.cycle_curves) against
a flow whose Poincare map is known in closed form, and the brake's one-parameter runs."""
import json
import math

import numpy as np
import pytest
from numba import njit

from brakelib.cli import main
from brakelib.dynamics import continuation as C
from brakelib.dynamics.cycle_curves import continue_cycle_curve, first_cycle_point
from brakelib.dynamics.orbits import periodic_orbit
from brakelib.dynamics.system import System

BETA = 0.5  # the eta multiplier is -exp(2 pi (b - BETA)): the 1:2 resonance at b = BETA


# ---------------------------------------------------------------------------- the flip suspension
# A clock (X, Y) with the attracting unit circle, theta' = 1, period 2 pi, and a normal plane
# (rho, z) whose frame (xi, eta) turns by theta / 2 along the circle (a Moebius band):
# rho = c xi - s eta, z = s xi + c eta, c = cos(theta / 2), s = sin(theta / 2), with
#     xi' = g(xi) + eta,  g(xi) = mu xi + b xi^3,   eta' = (b - BETA) eta
# (the coupling makes the double multiplier of the 1:2 resonance a Jordan block, as generically).
# After one turn the frame has flipped, so on the section Y = 0 (X > 0, theta = 0) the
# return map is exactly (rho, z) -> (-phi_2pi(rho), -exp(2 pi (b - BETA)) z), phi the flow
# of xi' = g(xi), at mu = 0 phi_t(xi) = xi / sqrt(1 - 2 b t xi^2): the multipliers are -exp(2 pi mu), -exp(2 pi (b - BETA)) and the clock's
# exp(-4 pi); the PD curve is mu = 0, and since phi_2pi(xi) = xi + 2 pi b xi^3 + O(xi^5) there, the PD coefficient (u -> -u + c u^3, |q| = 1) is c = -2 pi b: the generalised PD
# point is (mu, b) = (0, 0), the 1:2 resonance (0, BETA). The products c g(xi), s g(xi),
# s eta, c eta are even in (c, s), so polynomial in X = cos(theta), Y = sin(theta) on the
# circle: c^2 = (1 + X) / 2, s^2 = (1 - X) / 2, c s = Y / 2. The stored coordinates are
# R = rho + X / 2, Z = z + Y / 2, so that the orbit (cos t, sin t, cos t / 2, sin t / 2)
# has an extent in every coordinate; the map's q = e_R is unchanged by it, and so is c.

@njit(cache=True)
def _old(y, p):
    X, Yc = y[0], y[1]
    R, Z = y[2] - 0.5 * X, y[3] - 0.5 * Yc
    A = 0.5 * ((1 + X) * R + Yc * Z)
    B = 0.5 * (Yc * R + (1 - X) * Z)
    Q = 0.5 * ((1 + X) * R * R + 2 * Yc * R * Z + (1 - X) * Z * Z)
    return X, Yc, R, Z, A, B, Q, p[1] - BETA


@njit(cache=True)
def flip_rhs(y, p, out):
    X, Yc, R, Z, A, B, Q, nu = _old(y, p)
    G = p[0] + p[1] * Q
    r2 = X * X + Yc * Yc
    out[0] = -Yc + X * (1 - r2)
    out[1] = X + Yc * (1 - r2)
    es = 0.5 * (-(1 - X) * R + Yc * Z)
    ec = 0.5 * (-Yc * R + (1 + X) * Z)
    out[2] = -0.5 * Z + A * G + ec - nu * es + 0.5 * out[0]
    out[3] = 0.5 * R + B * G + es + nu * ec + 0.5 * out[1]


@njit(cache=True)
def flip_jac(y, p, J):
    X, Yc, R, Z, A, B, Q, nu = _old(y, p)
    G = p[0] + p[1] * Q
    dG = p[1]
    K = np.zeros((4, 4))  # the derivative in the old coordinates (X, Y, rho, z)
    _clock_jacobian(X, Yc, K)
    dA = (0.5 * R, 0.5 * Z, 0.5 * (1 + X), 0.5 * Yc)
    dB = (-0.5 * Z, 0.5 * R, 0.5 * Yc, 0.5 * (1 - X))
    dQ = (0.5 * (R * R - Z * Z), R * Z, (1 + X) * R + Yc * Z, Yc * R + (1 - X) * Z)
    des = (0.5 * R, 0.5 * Z, -0.5 * (1 - X), 0.5 * Yc)
    dec = (0.5 * Z, -0.5 * R, -0.5 * Yc, 0.5 * (1 + X))
    for v in range(4):
        K[2, v] = dA[v] * G + A * dG * dQ[v] + dec[v] - nu * des[v]
        K[3, v] = dB[v] * G + B * dG * dQ[v] + des[v] + nu * dec[v]
    K[2, 3] -= 0.5
    K[3, 2] += 0.5
    _stored_jacobian(K, J)


@njit(cache=True)
def _clock_jacobian(X, Yc, K):
    r2 = X * X + Yc * Yc
    K[0, 0] = 1 - r2 - 2 * X * X
    K[0, 1] = -1 - 2 * X * Yc
    K[1, 0] = 1 - 2 * X * Yc
    K[1, 1] = 1 - r2 - 2 * Yc * Yc


@njit(cache=True)
def _stored_jacobian(K, J):
    """J = T K T^-1 for the stored coordinates new = T old, T = I + (e_R e_X^T + e_Z e_Y^T) / 2."""
    for i in range(2, 4):
        for v in range(4):
            K[i, v] += 0.5 * K[i - 2, v]
    for i in range(4):
        J[i, 0] = K[i, 0] - 0.5 * K[i, 2]
        J[i, 1] = K[i, 1] - 0.5 * K[i, 3]
        J[i, 2] = K[i, 2]
        J[i, 3] = K[i, 3]


# ---------------------------------------------------------------------------- the fold suspension
# The same clock with, in the stored coordinates R = xi + X / 2, Z = eta + Y / 2,
#     xi' = mu + b xi - xi^2 + eta,   eta' = (b - BETA) eta:
# the cycles (cos t, sin t, xi*, 0) with xi* = (b +- sqrt(b^2 + 4 mu)) / 2 have the
# multipliers exp(2 pi (b - 2 xi*)), exp(2 pi (b - BETA)) (a Jordan block where they meet) and exp(-4 pi); they meet in a
# fold of cycles on the curve mu = -b^2 / 4 (a degenerate 1:1 resonance at b = BETA), and the
# return map there, u -> u - 2 pi u^2 + ... (u = xi - b / 2), has |a| = 2 pi.

@njit(cache=True)
def _suspension_rhs(y, out, dxi, deta):
    """The clock on its unit circle, and the stored R = xi + X / 2, Z = eta + Y / 2 of a
    normal plane whose (xi', eta') are given."""
    X, Yc = y[0], y[1]
    r2 = X * X + Yc * Yc
    out[0] = -Yc + X * (1 - r2)
    out[1] = X + Yc * (1 - r2)
    out[2] = dxi + 0.5 * out[0]
    out[3] = deta + 0.5 * out[1]


@njit(cache=True)
def fold_rhs(y, p, out):
    xi, eta = y[2] - 0.5 * y[0], y[3] - 0.5 * y[1]
    _suspension_rhs(y, out, p[0] + p[1] * xi - xi * xi + eta, (p[1] - BETA) * eta)


@njit(cache=True)
def fold_jac(y, p, J):
    K = np.zeros((4, 4))
    _clock_jacobian(y[0], y[1], K)
    K[2, 2] = p[1] - 2 * (y[2] - 0.5 * y[0])
    K[2, 3] = 1.0
    K[3, 3] = p[1] - BETA
    _stored_jacobian(K, J)


def fold_system(mu=0.2, b=0.25) -> System:
    """The fold suspension at (mu, b), p = [mu, b]."""
    return System(rhs=fold_rhs, jac=fold_jac, p=np.array([mu, b], dtype=float), y0=np.array([1.0, 0.0, 1.0, 0.0]),
                  dt=1e-2, time_scale=2 * np.pi, limit=1e6, state_names=("X", "Y", "R", "Z"), label="fold suspension",
                  rtol=1e-10, atol=1e-12)


def flip_system(mu=-0.2, b=0.25) -> System:
    """The flip suspension at (mu, b), p = [mu, b]."""
    return System(rhs=flip_rhs, jac=flip_jac, p=np.array([mu, b], dtype=float), y0=np.array([1.0, 0.0, 0.5, 0.0]),
                  dt=1e-2, time_scale=2 * np.pi, limit=1e6, state_names=("X", "Y", "R", "Z"), label="flip suspension",
                  rtol=1e-10, atol=1e-12)


def _orbit(sys_, r=0.5):
    return periodic_orbit(sys_, np.array([1.0, 0.0, r, 0.0]), "Y", 0.0, 1, 1)


def _assert_jacobian(rhs, jac, y, p):
    """jac(y, p) against central differences of rhs (step 1e-6)."""
    n = y.size
    J, F = np.empty((n, n)), np.empty((n, n))
    jac(y, p, J)
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1e-6
        fp, fm = np.empty(n), np.empty(n)
        rhs(y + e, p, fp)
        rhs(y - e, p, fm)
        F[:, k] = (fp - fm) / 2e-6
    assert np.allclose(J, F, rtol=1e-7, atol=1e-7)


def test_flip_system_jacobian_and_multipliers():
    sys_ = flip_system(mu=-0.2, b=0.25)
    rng = np.random.default_rng(1)
    for _ in range(3):
        _assert_jacobian(flip_rhs, flip_jac, rng.normal(size=4), sys_.p)
    o = _orbit(sys_)
    assert o.period == pytest.approx(2 * np.pi, rel=1e-9)
    exact = sorted([-math.exp(2 * np.pi * -0.2), -math.exp(2 * np.pi * (0.25 - BETA)), math.exp(-4 * np.pi)])
    assert np.allclose(sorted(o.multipliers.real), exact, atol=1e-8)
    fold = fold_system(mu=0.2, b=0.25)
    _assert_jacobian(fold_rhs, fold_jac, rng.normal(size=4), fold.p)
    xi = (0.25 + math.sqrt(0.25 ** 2 + 0.8)) / 2
    o = _orbit(fold, 1.0)
    assert o.points[0, 2] == pytest.approx(xi + 0.5, abs=1e-9)
    exact = sorted([math.exp(2 * np.pi * (0.25 - 2 * xi)), math.exp(2 * np.pi * (0.25 - BETA)), math.exp(-4 * np.pi)])
    assert np.allclose(sorted(o.multipliers.real), exact, atol=1e-8)


def test_lpc_curve_of_the_fold_suspension_is_exact():
    sys_ = fold_system(mu=0.2, b=0.25)
    br = C.continue_orbits(sys_, 0, (-0.5, 0.5), _orbit(sys_, 1.0), 0.2, direction=-1)
    lpc = [s for s in br.special if s.type == "LPC"][0]
    assert lpc.value == pytest.approx(-0.25 ** 2 / 4, abs=1e-8)
    # b < BETA: the 1:1 resonance of this family is degenerate (its cycles keep eta = 0 for
    # all (mu, b), so the shooting equations alone are singular there)
    c = continue_cycle_curve(sys_, lpc, 0, (-0.5, 0.5), 1, (-0.3, 0.45))
    assert c.kind == "LPC" and c.stop == ("end of range", "end of range")
    assert c.b.min() < -0.25 and c.b.max() > 0.4
    assert np.allclose(c.a, -c.b ** 2 / 4, atol=1e-8)
    for p in c.points:
        assert np.min(np.abs(p.multipliers - 1.0)) < 1e-8
    assert np.allclose(np.abs(c.coefficient), 2 * np.pi, rtol=1e-3)
    assert len(set(np.sign(c.coefficient))) == 1  # q oriented along the curve: no cusp of cycles
    assert c.special == []


# ---------------------------------------------------------------------------- the cusp suspension
# The same clock with, in the stored coordinates R = xi + X / 2, Z = eta + Y / 2,
#     xi' = g(xi) = mu + b xi - xi^3,   eta' = (b - BETA) eta:
# the cycles (cos t, sin t, xi* + cos t / 2, sin t / 2) with g(xi*) = 0 fold where g'(xi*) = 0,
# on the curve (mu, b) = (-2 s^3, 3 s^2), s = xi*; the return map there is the time-2 pi flow of
# xi' = g, u -> u + pi g''(s) u^2 + ... (u = xi - s, q = e_R): a = -6 pi s with q oriented along
# the curve, which changes sign at the cusp of cycles (mu, b) = (0, 0), where three cycles meet.

@njit(cache=True)
def cusp_rhs(y, p, out):
    xi, eta = y[2] - 0.5 * y[0], y[3] - 0.5 * y[1]
    _suspension_rhs(y, out, p[0] + p[1] * xi - xi ** 3, (p[1] - BETA) * eta)


@njit(cache=True)
def cusp_jac(y, p, J):
    K = np.zeros((4, 4))
    _clock_jacobian(y[0], y[1], K)
    K[2, 2] = p[1] - 3 * (y[2] - 0.5 * y[0]) ** 2
    K[3, 3] = p[1] - BETA
    _stored_jacobian(K, J)


def test_cusp_of_cycles_where_the_fold_coefficient_changes_sign():
    sys_ = System(rhs=cusp_rhs, jac=cusp_jac, p=np.array([0.0, 0.12]), y0=np.array([1.0, 0.0, 0.85, 0.0]), dt=1e-2,
                  time_scale=2 * np.pi, limit=1e6, state_names=("X", "Y", "R", "Z"), label="cusp suspension",
                  rtol=1e-10, atol=1e-12)
    _assert_jacobian(cusp_rhs, cusp_jac, np.random.default_rng(5).normal(size=4), np.array([0.1, 0.3]))
    xi = math.sqrt(0.12)  # the upper cycle at mu = 0
    o = _orbit(sys_, xi + 0.5)
    assert o.points[0, 2] == pytest.approx(xi + 0.5, abs=1e-9)
    br = C.continue_orbits(sys_, 0, (-0.5, 0.5), o, 0.0, direction=-1)
    lpc = [s for s in br.special if s.type == "LPC"][0]
    assert lpc.value == pytest.approx(-2 * 0.2 ** 3, abs=1e-8)
    c = continue_cycle_curve(sys_, lpc, 0, (-0.2, 0.2), 1, (-0.05, 0.3))
    assert c.kind == "LPC" and c.stop == ("end of range", "end of range")
    s = np.array([p.orbit.points[0, 2] - 0.5 for p in c.points])  # xi* along the curve
    assert np.allclose(c.a, -2 * s ** 3, atol=1e-8) and np.allclose(c.b, 3 * s ** 2, atol=1e-8)
    assert s.min() < -0.25 and s.max() > 0.25  # through the cusp, both ways
    a = c.coefficient
    far = np.abs(s) > 0.05
    assert np.allclose(np.abs(a[far]), 6 * np.pi * np.abs(s[far]), rtol=1e-4)  # to 2.3e-5
    # oriented along the curve: one sign on each side of the cusp, the opposite on the other
    assert len(set(np.sign(a[far] * s[far]))) == 1
    (cpc,) = [p for p in c.special if p.type == "CPC"]
    # a = -6 pi s vanishes at s = 0: (mu, b) = (-2 s^3, 3 s^2) is located far tighter than s
    assert abs(cpc.a) < 1e-12 and abs(cpc.b) < 1e-8  # located at b = 3.3e-11
    assert cpc.name == "cusp of cycles"


@pytest.fixture(scope="module")
def flip_curve():
    sys_ = flip_system(mu=-0.2, b=0.25)
    br = C.continue_orbits(sys_, 0, (-0.5, 0.5), _orbit(sys_), -0.2)
    pd = [s for s in br.special if s.type == "PD"][0]
    assert abs(pd.value) < 1e-8  # the one-parameter run's PD, at mu = 0
    return continue_cycle_curve(sys_, pd, 0, (-0.5, 0.5), 1, (-0.6, 0.8))


def test_pd_curve_of_the_flip_suspension_is_exact(flip_curve):
    c = flip_curve
    assert c.kind == "PD" and c.stop == ("end of range", "end of range")
    assert c.b.min() < -0.55 and c.b.max() > 0.75
    assert np.max(np.abs(c.a)) < 1e-8  # the curve is mu = 0
    for p in c.points:
        assert np.min(np.abs(p.multipliers + 1.0)) < 1e-8
        assert p.period == pytest.approx(2 * np.pi, rel=1e-9)
    # the PD coefficient c = -2 pi b along the curve, to the normal form's difference error (~3e-4 of
    # c), larger next to the 1:2 resonance, where the critical eigenvector is ill-conditioned
    assert np.all(np.isfinite(c.coefficient))
    far = np.abs(c.b - BETA) > 0.1
    assert np.allclose(c.coefficient[far], -2 * np.pi * c.b[far], rtol=1e-3, atol=1e-4)
    assert np.allclose(c.coefficient, -2 * np.pi * c.b, rtol=1e-2)


def test_generalised_pd_and_resonance_on_the_flip_curve(flip_curve):
    sp = {s.type: s for s in flip_curve.special}
    assert sorted(sp) == ["GPD", "R2"]
    assert abs(sp["GPD"].a) < 1e-8 and abs(sp["GPD"].b) < 1e-7  # c = -2 pi b: b = 0
    assert abs(sp["R2"].a) < 1e-8 and sp["R2"].b == pytest.approx(BETA, abs=1e-7)
    assert sp["GPD"].name == "generalised period doubling"
    d = flip_curve.as_dict()
    assert {s["type"] for s in d["special"]} == {"GPD", "R2"} and len(d["points"]) == len(flip_curve.points)


@pytest.fixture(scope="module")
def brake_pd():
    from brakelib import fundamental

    base = fundamental()
    start = first_cycle_point(base, "PD", "mu_s", (0.05, 1.2), start="orbit", at=0.66, approach_from=0.8)
    return base, start, continue_cycle_curve(base, start, "mu_s", (0.05, 1.2), "theta_deg", (17.0, 25.0))


def test_brake_pd_curve_against_one_parameter_runs(brake_pd):
    """The large cycle's first period doubling in (theta_deg, mu_s), Figure 11's chaos
    boundary: the curve against two_parameter_curve's runs in mu_s at two angles."""
    from scipy.interpolate import CubicSpline

    base, start, c = brake_pd
    assert start.type == "PD" and start.orbit.crossings == 1
    assert c.stop == ("end of range", "end of range") and c.b.min() < 17.2 and c.b.max() > 24.8
    runs = C.two_parameter_curve(base, "theta_deg", [19.0, 23.0], "mu_s", (0.05, 1.2), "PD", start="orbit",
                                 at=0.66, approach_from=0.8)
    o = np.argsort(c.b)
    assert np.allclose(CubicSpline(c.b[o], c.a[o])(runs.outer_values), runs.values, atol=1e-7)
    for p in c.points:  # a multiplier at -1 all along, and a supercritical doubling (c > 0) in this range
        assert np.min(np.abs(p.multipliers + 1.0)) < 1e-7
    assert np.all(c.coefficient > 0) and not c.special


def test_bad_input(brake_pd):
    base, start, _ = brake_pd
    with pytest.raises(ValueError, match="range2"):
        continue_cycle_curve(base, start, "mu_s", (0.05, 1.2), "theta_deg", (25.0, 17.0))
    with pytest.raises(ValueError, match="range2"):
        continue_cycle_curve(base, start, "mu_s", (0.05, 1.2), "theta_deg", (22.0, 25.0))  # misses 21.14
    with pytest.raises(ValueError, match="lam_range"):
        continue_cycle_curve(base, start, "mu_s", (0.8, 1.2), "theta_deg", (17.0, 25.0))
    with pytest.raises(ValueError, match="param2"):
        continue_cycle_curve(base, start, "mu_s", (0.05, 1.2), "mu_s", (0.05, 1.2))
    with pytest.raises(RuntimeError, match="range2"):  # scales beyond floating point: a clear error, as for HB
        continue_cycle_curve(base, start, "mu_s", (0.05, 1.2), "theta_deg", (0.0, 1e308))
    hb = C.SpecialPoint("HB", 0.32, 0.0, 0, 1.5)
    with pytest.raises(ValueError, match="start"):
        continue_cycle_curve(base, hb, "mu_s", (0.05, 1.2), "theta_deg", (17.0, 25.0))
    with pytest.raises(ValueError, match="kind"):
        first_cycle_point(base, "HB", "mu_s", (0.05, 1.2))


def test_cli_pd_curve_json(brake_pd, capsys):
    _, start, c = brake_pd
    rc = main(["continue", "--param", "mu_s", "--range", "0.05", "1.2", "--from", "orbit", "--at", "0.66",
               "--approach-from", "0.8", "--curve", "PD", "--param2", "theta_deg", "--range2", "21", "21.4",
               "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["curve"] == "PD" and out["kind"] == "PD" and out["special"] == []
    assert min(p["b"] for p in out["points"]) < 21.01 and max(p["b"] for p in out["points"]) > 21.39
    base_pt = min(out["points"], key=lambda p: abs(p["b"] - 21.14))
    assert base_pt["b"] == pytest.approx(21.14, abs=1e-9) and base_pt["a"] == pytest.approx(start.value, abs=1e-9)
    assert all(p["coefficient"] > 0 for p in out["points"])


def test_cli_cycle_curve_errors(capsys):
    assert main(["continue", "--param", "mu_s", "--range", "0.2", "0.8", "--curve", "PD", "--param2",
                 "theta_deg"]) == 2
    assert "--range2" in capsys.readouterr().err
    assert main(["continue", "--param", "mu_s", "--range", "0.2", "0.8", "--curve", "LPC", "--param2",
                 "theta_deg", "--range2", "25", "17"]) == 2
    assert "--range2" in capsys.readouterr().err
    assert main(["continue", "--param", "mu_s", "--range", "0.2", "0.8", "--curve", "PD", "--param2",
                 "theta_deg", "--range2", "22", "25"]) == 2  # misses the base angle 21.14
    assert "range2" in capsys.readouterr().err


_AUTO_PD_RUN = """import sys
sys.path.insert(0, "%s/python")
import auto
r = auto.run(e="brake", c="brake")
p = auto.run(r("HB")[0], IPS=2, ICP=[1, 11], NTST=200, NCOL=4, NMX=800, DS=0.001, DSMAX=0.005, ISP=2,
             UZSTOP={1: [0.3, 0.75]})
pd = p("PD")[0]
print("RESULT PD", repr(pd["PAR(1)"]))
# ISW=2 on a PD point: the first run generates the PD system's starting data (it ends at an EP),
# the restart from there continues the curve
c0 = auto.run(pd, ISW=2, ICP=[1, 2, 11], NMX=400, DS=0.01, DSMAX=0.05)
c = auto.run(c0("EP")[-1], ISW=2, ICP=[1, 2, 11], NMX=400, DS=0.01, DSMAX=0.05, UZSTOP={2: [20.5, 21.8]})
for u in c("UZ"):
    print("RESULT UZ", repr(u["PAR(1)"]), repr(u["PAR(2)"]))
"""


def test_auto07p_cross_check_of_a_pd_curve(tmp_path):
    """Points of the small cycle's period-doubling curve in (mu_s, theta_deg) against
    AUTO-07p's PD continuation in two parameters (ISW=2: collocation, an independent
    method), where AUTO-07p and gfortran are installed."""
    import os
    import shutil
    import subprocess

    from scipy.interpolate import CubicSpline
    from test_continuation import _AUTO_C, _AUTO_F90, AUTO_DIR, _fortran

    from brakelib import fundamental
    from brakelib.model.equations import equilibrium, pack

    if not os.path.isdir(os.path.join(AUTO_DIR, "python", "auto")) or shutil.which("gfortran") is None:
        pytest.skip("AUTO-07p or gfortran is not installed (apt-get install auto-07p gfortran)")
    b = fundamental(mu_s=0.3)
    names = ["MA", "MB", "KA", "KB", "CA", "CB", "KH", None, None, "DA", None, "MUK", "AL", "BE", "NN", "VV", "Z0"]
    consts = "\n".join(f"  DOUBLE PRECISION, PARAMETER :: {nm}={_fortran(v)}" for nm, v in zip(names, pack(b)) if nm)
    # theta_deg as PAR(2): only sin and cos of theta depend on it
    consts += "\n  DOUBLE PRECISION ST, CT"
    f90 = _AUTO_F90.replace("  ZETA = Z0", "  ST = SIN(PAR(2)*3.14159265358979324D0/180)\n"
                                           "  CT = COS(PAR(2)*3.14159265358979324D0/180)\n  ZETA = Z0")
    th0 = math.degrees(b.theta)
    f90 = f90.replace("  PAR(1) = {mu0}", "  PAR(1) = {mu0}\n  PAR(2) = " + _fortran(th0))
    y = equilibrium(b).y
    (tmp_path / "brake.f90").write_text(f90.format(consts=consts, mu0=_fortran(0.3), y1=_fortran(y[0]),
                                                   y2=_fortran(y[1])))
    (tmp_path / "c.brake").write_text(_AUTO_C.replace("NPAR = 1", "NPAR = 2"))
    (tmp_path / "run.py").write_text(_AUTO_PD_RUN % AUTO_DIR)
    out = subprocess.run(["python3", "run.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    res = [line.split() for line in out.stdout.splitlines() if line.startswith("RESULT")]
    uz = [(float(r[2]), float(r[3])) for r in res if r[1] == "UZ"]
    assert uz, out.stdout[-2000:] + out.stderr[-2000:]
    base = fundamental()
    start = first_cycle_point(base, "PD", "mu_s", (0.3, 0.9))
    pd_auto = [float(r[2]) for r in res if r[1] == "PD"][0]
    assert start.value == pytest.approx(pd_auto, abs=1e-6)
    c = continue_cycle_curve(base, start, "mu_s", (0.3, 0.9), "theta_deg", (20.4, 21.9))
    o = np.argsort(c.b)
    for mu, th in uz:
        assert CubicSpline(c.b[o], c.a[o])(th) == pytest.approx(mu, abs=1e-6)


# ---------------------------------------------------------------------------- the torus suspension
# The clock with, in R = xi + X / 2, Z = eta + Y / 2, a normal plane turning at the rate omega:
#     xi' = mu xi - omega eta - r^2 xi,   eta' = omega xi + mu eta - r^2 eta,   r^2 = xi^2 + eta^2:
# the cycle (cos t, sin t, cos t / 2, sin t / 2) has the multipliers exp(2 pi (mu +- i omega)) and
# exp(-4 pi): the NS curve is mu = 0, with theta = 2 pi omega, so the 1:4 and 1:3 resonances lie at
# omega = 1/4 and 1/3, and the invariant circle is born stable (d < 0).

@njit(cache=True)
def torus_rhs(y, p, out):
    xi, eta = y[2] - 0.5 * y[0], y[3] - 0.5 * y[1]
    r2 = xi * xi + eta * eta
    _suspension_rhs(y, out, (p[0] - r2) * xi - p[1] * eta, p[1] * xi + (p[0] - r2) * eta)


@njit(cache=True)
def torus_jac(y, p, J):
    xi, eta = y[2] - 0.5 * y[0], y[3] - 0.5 * y[1]
    _rotating_plane_jacobian(y, J, xi, eta, p[1], p[0] - (xi * xi + eta * eta), -2.0)


@njit(cache=True)
def _rotating_plane_jacobian(y, J, xi, eta, omega, f, g):
    """The stored Jacobian (rows and columns X, Y, R, Z) of the clock and a normal plane
    w' = (f(|w|^2) + i omega) w, with f and g = 2 f'(|w|^2) at the point."""
    K = np.zeros((4, 4))
    _clock_jacobian(y[0], y[1], K)
    K[2, 2] = f + g * xi * xi
    K[2, 3] = -omega + g * xi * eta
    K[3, 2] = omega + g * xi * eta
    K[3, 3] = f + g * eta * eta
    _stored_jacobian(K, J)


def test_compound_matrix_eigenvalues_are_the_pair_products():
    from brakelib.dynamics.cycle_curves import compound

    rng = np.random.default_rng(3)
    for n in (2, 3, 4):
        A = rng.normal(size=(n, n))
        ev = np.linalg.eigvals(A)
        got = np.linalg.eigvals(compound(A))
        for pr in [ev[i] * ev[j] for i in range(n) for j in range(i + 1, n)]:
            assert np.min(np.abs(got - pr)) < 1e-10 * max(1.0, abs(pr))
    with pytest.raises(ValueError, match="square"):
        compound(np.zeros((2, 3)))


def test_ns_curve_of_the_torus_suspension_is_exact():
    sys_ = System(rhs=torus_rhs, jac=torus_jac, p=np.array([-0.2, 0.3]), y0=np.array([1.0, 0.0, 0.5, 0.0]), dt=1e-2,
                  time_scale=2 * np.pi, limit=1e6, state_names=("X", "Y", "R", "Z"), label="torus suspension",
                  rtol=1e-10, atol=1e-12)
    _assert_jacobian(torus_rhs, torus_jac, np.random.default_rng(2).normal(size=4), sys_.p)
    br = C.continue_orbits(sys_, 0, (-0.5, 0.5), _orbit(sys_), -0.2)
    ns = [s for s in br.special if s.type == "NS"][0]
    assert abs(ns.value) < 1e-8
    c = continue_cycle_curve(sys_, ns, 0, (-0.5, 0.5), 1, (0.2, 0.4))
    assert c.kind == "NS" and c.stop == ("end of range", "end of range")
    assert np.max(np.abs(c.a)) < 1e-8  # the curve is mu = 0
    for p in c.points:  # the pair on the unit circle at the angle 2 pi omega
        k = int(np.argmax(p.multipliers.imag))
        assert abs(p.multipliers[k] - np.exp(2j * np.pi * p.b)) < 1e-8
    assert np.all(c.coefficient < 0)  # supercritical
    sp = {s.type: s for s in c.special}
    assert sorted(sp) == ["R3", "R4"]
    assert sp["R4"].b == pytest.approx(0.25, abs=1e-8) and sp["R3"].b == pytest.approx(1 / 3, abs=1e-8)
    assert sp["R3"].name == "1:3 resonance"


# ---------------------------------------------------------------------------- the Chenciner suspension
# The torus suspension with a quintic normal plane and a fifth, decoupled direction W:
#     w' = (mu + i omega) w + (c |w|^2 - |w|^4) w   (w = xi + i eta),   W' = beta W - W^3.
# The cycle (cos t, sin t, cos t / 2, sin t / 2, 0) has the multipliers exp(2 pi (mu +- i omega)),
# exp(-4 pi) and exp(2 pi beta): its NS curve is mu = 0; the torus is born stable for c < 0 and
# unstable for c > 0 (the NS coefficient d has the sign of c), so the curve has a Chenciner point
# at c = 0; and at beta = 0 the multiplier of W reaches +1 on it (a fold-NS point of the test).

@njit(cache=True)
def chenciner_rhs(y, p, out):
    xi, eta = y[2] - 0.5 * y[0], y[3] - 0.5 * y[1]
    r2 = xi * xi + eta * eta
    f = p[0] + p[2] * r2 - r2 * r2
    _suspension_rhs(y, out, f * xi - p[1] * eta, p[1] * xi + f * eta)
    out[4] = p[3] * y[4] - y[4] ** 3


@njit(cache=True)
def chenciner_jac(y, p, J):
    xi, eta = y[2] - 0.5 * y[0], y[3] - 0.5 * y[1]
    r2 = xi * xi + eta * eta
    J[:, :] = 0.0
    _rotating_plane_jacobian(y, J, xi, eta, p[1], p[0] + p[2] * r2 - r2 * r2, 2 * (p[2] - 2 * r2))
    J[4, 4] = p[3] - 3 * y[4] ** 2


def _chenciner_ns(c, beta):
    """The system at (mu, omega, c, beta) = (-0.2, 0.3, c, beta) and its NS point in mu."""
    sys_ = System(rhs=chenciner_rhs, jac=chenciner_jac, p=np.array([-0.2, 0.3, c, beta]),
                  y0=np.array([1.0, 0.0, 0.5, 0.0, 0.0]), dt=1e-2, time_scale=2 * np.pi, limit=1e6,
                  state_names=("X", "Y", "R", "Z", "W"), label="Chenciner suspension", rtol=1e-10, atol=1e-12)
    o = periodic_orbit(sys_, np.array([1.0, 0.0, 0.5, 0.0, 0.0]), "Y", 0.0, 1, 1)
    br = C.continue_orbits(sys_, 0, (-0.5, 0.5), o, -0.2)
    return sys_, [s for s in br.special if s.type == "NS"][0]


def test_chenciner_point_where_the_ns_coefficient_changes_sign():
    _assert_jacobian(chenciner_rhs, chenciner_jac, np.random.default_rng(4).normal(size=5),
                     np.array([0.1, 0.3, 0.7, -0.4]))
    sys_, ns = _chenciner_ns(-0.1, -0.1)
    assert abs(ns.value) < 1e-8
    c = continue_cycle_curve(sys_, ns, 0, (-0.5, 0.5), 2, (-0.15, 0.1))
    assert c.kind == "NS" and np.max(np.abs(c.a)) < 1e-8  # the curve is mu = 0
    d = c.coefficient
    assert np.all(d[c.b < -0.02] < 0) and np.all(d[c.b > 0.02] > 0)
    (ch,) = [s for s in c.special if s.type == "CH"]
    # to the finite-difference error of d (the return map's differences at steps of ~5e-3 see the
    # quintic term: a bias of order h^2 in the cubic coefficient; located at 3.1e-5)
    assert ch.b == pytest.approx(0.0, abs=1e-4) and abs(ch.a) < 1e-8
    assert ch.name == "Chenciner (generalised Neimark-Sacker)"


def test_fold_ns_point_where_another_multiplier_reaches_one():
    sys_, ns = _chenciner_ns(-1.0, -0.1)
    c = continue_cycle_curve(sys_, ns, 0, (-0.5, 0.5), 3, (-0.15, 0.1))
    assert np.max(np.abs(c.a)) < 1e-8
    (lpns,) = [s for s in c.special if s.type == "LPNS"]
    assert lpns.b == pytest.approx(0.0, abs=1e-7)  # exp(2 pi beta) = 1
    assert [s.type for s in c.special] == ["LPNS"]  # d < 0 all along: no Chenciner point


def test_real_brake_ns_curve_against_one_parameter_runs():
    """The real brake's (10% damping) Neimark-Sacker curve in (p, mu_s), Figure 11b's
    torus boundary, against two_parameter_curve's runs in mu_s at 5 and 20 psi (to the
    curve's cubic interpolation between points)."""
    from scipy.interpolate import CubicSpline

    from brakelib import real

    rb = real().with_damping(0.1)
    c = continue_cycle_curve(rb, first_cycle_point(rb, "NS", "mu_s", (0.05, 1.2)), "mu_s", (0.05, 1.2), "p",
                             (4.0, 21.0))
    assert c.kind == "NS" and c.stop == ("end of range", "end of range")
    runs = C.two_parameter_curve(rb, "p", [5.0, 20.0], "mu_s", (0.05, 1.2), "NS")
    o = np.argsort(c.b)
    assert np.allclose(CubicSpline(c.b[o], c.a[o])(runs.outer_values), runs.values, atol=2e-6)


def test_real_brake_lpc_curve_through_its_cusp_of_cycles():
    """The real brake (10% damping): both folds of the cycle born at the Hopf point (one
    run in mu_s at 10 psi) continue in (mu_s, p) to one and the same cusp of cycles,
    which lies where the curve turns in pressure (the two fold curves meet there)."""
    from brakelib import real

    rb = real().with_damping(0.1)
    res = C.analyse(rb, "mu_s", (0.2, 0.5), start="hopf", max_doublings=0)
    folds = [s for s in res.special if s.type == "LPC"]
    assert len(folds) == 2
    cusps = []
    for sp in folds:
        c = continue_cycle_curve(rb, sp, "mu_s", (0.2, 0.5), "p", (5.0, 15.0))
        (cpc,) = [s for s in c.special if s.type == "CPC"]
        # the cusp is the curve's least pressure: the sampled points lie above it, the nearest within 0.01 psi
        assert 0 <= c.b.min() - cpc.b < 1e-2
        a = c.coefficient[np.isfinite(c.coefficient)]
        assert a.min() < 0 < a.max()
        cusps.append((cpc.a, cpc.b))
    assert cusps[0] == pytest.approx(cusps[1], abs=1e-8)
