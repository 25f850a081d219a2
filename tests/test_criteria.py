"""The chaos criteria, eqs. (18)-(21), and the limit cycle of eqs. (15), (20).

Independent references: the discriminant of eq. (8) is rebuilt here as
tr(M^-1 K)^2 - 4 det(M^-1 K) from K written by hand, its first root is found by
a grid scan and ``scipy.optimize.brentq``; eq. (21)'s right side is re-typed, and its
compiled root is checked against ``scipy.optimize.brentq`` on a numpy path (modal
quantities from ``numpy.linalg.eig``). Hostile parameters never give inf or NaN.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from brakelib import criteria as cr
from brakelib.cli import main
from brakelib import limit_cycle as lc
from brakelib import presets
from brakelib import stability as st
from brakelib.model.friction import k_mu1, k_mu2, zeta_c

PRESETS = ["fundamental", "real"]


def delta_ref(p, mu):
    """Discriminant of det(K - lambda^2 M) = 0 in lambda^2: tr^2 - 4 det of M^-1 K."""
    s, c, d, kh = math.sin(p.theta), math.cos(p.theta), p.delta_a, p.k_H
    K = np.array([[p.k_a + kh * (s * s + d * mu * s * c), -kh * (s + d * mu * c)], [-kh * s, p.k_b + kh]])
    A = np.diag([1 / p.m_a, 1 / p.m_b]) @ K
    return np.trace(A) ** 2 - 4 * np.linalg.det(A)


def first_root(fun, mu_max=5.0, n=4001):
    grid = np.linspace(0.0, mu_max, n)
    vals = np.array([fun(m) for m in grid])
    idx = np.nonzero((vals[:-1] > 0) & (vals[1:] <= 0))[0]
    if idx.size == 0:
        return None
    i = idx[0]
    return brentq(fun, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15)


def perturbed(rng, base, n):
    """Random parameter sets around a preset that have a stiffness-coupling onset below 4."""
    out = []
    while len(out) < n:
        f = np.exp(rng.uniform(-0.4, 0.4, 5))
        p = base.replace(m_a=base.m_a * f[0], m_b=base.m_b * f[1], k_a=base.k_a * f[2],
                         k_b=base.k_b * f[3], k_H=base.k_H * f[4], theta_deg=rng.uniform(8, 35))
        c = cr.mu_crit_stiffness(p)
        if c.exists and c.value < 4.0:
            out.append(p)
    return out


# ---------------------------------------------------------------------------
# eqs. (18)-(19)
@pytest.mark.parametrize("name,paper", [("fundamental", 0.52), ("real", 0.33)])
def test_mu_crit_stiffness_presets(name, paper):
    p = presets.preset(name)
    c = cr.mu_crit_stiffness(p)
    assert c.exists and c.reason == ""
    assert c.value == pytest.approx(paper, abs=0.006)  # the values the presets document
    _check_root(p, c.value)


def _check_root(p, mu_c):
    # against the library's numeric root and an independent root of an independent Delta
    num = cr.mu_crit_stiffness_numeric(p)
    assert num.exists
    ref1 = first_root(lambda m: st.discriminant(p, m))
    ref2 = first_root(lambda m: delta_ref(p, m))
    for ref in (num.value, ref1, ref2):
        assert abs(mu_c - ref) <= 1e-9 * mu_c, (mu_c, ref)
    # Delta changes sign there: viscous below, stiffness coupling just above
    for D in (st.discriminant, delta_ref):
        assert D(p, mu_c * (1 - 1e-6)) > 0 > D(p, mu_c * (1 + 1e-6))
    assert st.modal_analysis(p, mu_c * (1 - 1e-6)).coupling == "viscous"
    assert st.modal_analysis(p, mu_c * (1 + 1e-6)).coupling == "stiffness"


def test_mu_crit_stiffness_random_parameters():
    rng = np.random.default_rng(19)
    ps = perturbed(rng, presets.fundamental(), 12) + perturbed(rng, presets.real(), 12)
    for p in ps:
        _check_root(p, cr.mu_crit_stiffness(p).value)


def test_delta_agrees_with_independent_form():
    rng = np.random.default_rng(8)
    for p in perturbed(rng, presets.real(), 5) + [presets.fundamental(), presets.real()]:
        for mu in np.linspace(0, 3, 31):
            ref = delta_ref(p, mu)
            scale = ((p.k_a / p.m_a) + (p.k_b + p.k_H) / p.m_b) ** 2
            assert abs(st.discriminant(p, mu) - ref) <= 1e-12 * scale


@pytest.mark.parametrize("name", PRESETS)
def test_no_positive_root_for_delta_a_plus_one(name):
    """With delta_a = +1, f > 0 for mu > 0 and Delta stays positive."""
    p = presets.preset(name, delta_a=1.0)
    c = cr.mu_crit_stiffness(p)
    assert c.value is None and "delta_a" in c.reason
    assert cr.mu_crit_stiffness_numeric(p).value is None
    assert first_root(lambda m: delta_ref(p, m), n=2001) is None
    assert all(delta_ref(p, m) > 0 for m in np.linspace(0, 5, 501))
    # eq. (19)'s formal value is the negative of the delta_a = -1 root
    assert f"{-cr.mu_crit_stiffness(presets.preset(name)).value:.4g}" in c.reason


def test_no_root_when_sprag_mode_is_below_mode_b():
    p = presets.real(k_a=1e8)  # k_a/m_a < k_b/m_b
    c = cr.mu_crit_stiffness(p)
    assert c.value is None and "k_a/m_a <= k_b/m_b" in c.reason
    assert cr.mu_crit_stiffness_numeric(p).value is None
    assert all(delta_ref(p, m) > 0 for m in np.linspace(0, 5, 501))


def test_criterion_record():
    c = cr.Criterion("x", None, "why")
    assert not c.exists and c.as_dict() == {"criterion": "x", "value": None, "reason": "why"}
    c = cr.Criterion("x", 0.5)
    assert c.exists and c.as_dict() == {"criterion": "x", "value": 0.5, "reason": None}


# ---------------------------------------------------------------------------
# eq. (21)
def balance_ref(p, mu, k2_fixed=None):
    """c_si(mu) minus eq. (21)'s right side, re-typed (c_si, k_F from modal_analysis)."""
    q = p.replace(mu_s=mu)
    ma = st.modal_analysis(q, mu)
    zc = zeta_c(q)
    x = math.acos(1 - zc * q.V / (q.V * math.sin(q.theta_A)))
    k1 = k_mu1(q)
    k2 = k_mu2(q) if k2_fixed is None else k2_fixed
    kF = ma.k_F[ma.unstable_mode].real
    return ma.c_si - kF * q.N * ((math.sin(2 * x) - 2 * x) * (k1 - k2) / (2 * math.pi) - k2) / (zc * q.V)


@pytest.mark.parametrize("hold", [False, True])
@pytest.mark.parametrize("damping", [1.0, 0.5, 0.1])
def test_mu_crit_negative_sliding_real(hold, damping):
    p = presets.real().with_damping(damping)
    c = cr.mu_crit_negative_sliding(p, hold_k_mu2=hold)
    assert c.exists and c.reason == "", c
    mu_c = c.value
    k2 = k_mu2(p) if hold else None
    onset = cr.mu_crit_stiffness(p).value
    assert onset < mu_c < 1.0
    # a zero of the balance, in units of its scale N / (zeta_c V)
    scale = p.N / (zeta_c(p) * p.V)
    assert abs(cr.negative_sliding_balance(p, mu_c, k2)) <= 1e-9 * scale
    assert abs(balance_ref(p, mu_c, k2)) <= 1e-9 * scale
    # it changes sign there, and it is the first sign change above the onset
    assert balance_ref(p, mu_c * (1 - 1e-6), k2) > 0 > balance_ref(p, mu_c * (1 + 1e-6), k2)
    grid = np.linspace(onset * (1 + 1e-6), mu_c * (1 - 1e-6), 60)
    assert all(balance_ref(p, m, k2) > 0 for m in grid)
    # the library's balance is eq. (21) as re-typed here
    for m in np.linspace(onset * 1.01, 1.5, 7):
        assert cr.negative_sliding_balance(p, m, k2) == pytest.approx(balance_ref(p, m, k2), rel=1e-12,
                                                                      abs=1e-12 * scale)


def test_mu_crit_negative_sliding_is_where_limit_cycle_reaches_negative_sliding():
    """At eq. (21)'s root the eq. (15) amplitude equals eq. (20)'s V_c,o / cos(theta)."""
    p = presets.real()
    mu_c = cr.mu_crit_negative_sliding(p).value
    q = p.replace(mu_s=mu_c)
    L = lc.limit_cycle(q)
    assert L.exists
    assert L.velocity_amplitude == pytest.approx(q.V_c / math.cos(q.theta), rel=1e-8)
    assert L.phase == pytest.approx(lc.negative_sliding_phase(q), rel=1e-8)
    assert not lc.limit_cycle(p.replace(mu_s=mu_c * 0.99)).negative_sliding
    assert lc.limit_cycle(p.replace(mu_s=mu_c * 1.01)).negative_sliding


def test_mu_crit_negative_sliding_without_root():
    # fundamental, Table 1: the normal load is too large (section 3.3)
    c = cr.mu_crit_negative_sliding(presets.fundamental())
    assert c.value is None and "never" in c.reason
    p = presets.fundamental()
    onset = cr.mu_crit_stiffness(p).value
    assert all(balance_ref(p, m) > 0 for m in np.linspace(onset * 1.001, cr.MU_MAX, 80))
    # V_c,o <= zeta_c V: the limit cycle cannot reach negative sliding (eq. 20)
    c = cr.mu_crit_negative_sliding(presets.real(theta_A=0.005))
    assert c.value is None and "V_c" in c.reason
    # no stiffness coupling at all
    c = cr.mu_crit_negative_sliding(presets.real(delta_a=1.0))
    assert c.value is None and "stiffness" in c.reason
    c = cr.mu_crit_negative_sliding(presets.fundamental("table"))  # theta_A = 0
    assert c.value is None and c.reason


def test_mu_crit_negative_sliding_satisfied_at_onset():
    """A large angle of attack (x_crit small, eq. 21's right side positive) and no
    structural damping: the balance is negative from the onset of stiffness
    coupling on, and the criterion returns the onset itself."""
    p = presets.real(theta_A=1.4).with_damping(0.0)
    onset = cr.mu_crit_stiffness(p).value
    assert all(balance_ref(p, onset * (1 + e)) < 0 for e in (1e-9, 1e-6, 1e-3, 1e-1))
    c = cr.mu_crit_negative_sliding(p)
    assert c.value == pytest.approx(onset, rel=1e-8)
    assert "onset" in c.reason


# ---------------------------------------------------------------------------
# eq. (15)
def test_phase_from_balance_solves_eq15():
    bs = np.concatenate([-np.pi * np.linspace(0, 1, 101), [-1e-12, -np.pi + 1e-12]])
    xs = []
    for b in bs:
        x = lc.phase_from_balance(float(b))
        assert 0.0 <= x <= math.pi / 2
        assert abs(math.sin(2 * x) - 2 * x - b) <= 1e-14 * math.pi
        xs.append(x)
    order = np.argsort(-bs)
    assert np.all(np.diff(np.array(xs)[order]) >= 0)  # x grows as the balance falls
    assert lc.phase_from_balance(0.0) == 0.0
    assert lc.phase_from_balance(-math.pi) == pytest.approx(math.pi / 2, abs=1e-12)
    # small balances: sin(2x) - 2x ~ -(2x)^3 / 6
    b = -1e-6
    assert lc.phase_from_balance(b) == pytest.approx((6e-6) ** (1 / 3) / 2, rel=1e-4)
    for bad in (1e-9, 0.5, -math.pi - 1e-9, -4.0):
        with pytest.raises(ValueError, match="balance"):
            lc.phase_from_balance(bad)


def test_negative_sliding_phase_eq21():
    p = presets.real()
    x = lc.negative_sliding_phase(p)
    assert x == pytest.approx(math.acos(1 - zeta_c(p) * p.V / p.V_c), rel=1e-15)
    with pytest.raises(ValueError, match="V_c"):
        lc.negative_sliding_phase(presets.real(theta_A=0.005))


@pytest.mark.parametrize("mu", [0.386, 0.39, 0.4, 0.42])
def test_limit_cycle_amplitude_formula(mu):
    p = presets.real(mu_s=mu)
    L = lc.limit_cycle(p)
    ma = st.modal_analysis(p)
    i = ma.unstable_mode
    zc, k1, k2 = zeta_c(p), k_mu1(p), k_mu2(p)
    kF = ma.k_F[i].real
    b = 2 * math.pi * (zc * p.V * ma.c_si / (kF * p.N) + k2) / (k1 - k2)
    assert L.balance == pytest.approx(b, rel=1e-13)
    assert L.exists and -math.pi <= b <= 0
    x = L.phase
    assert abs(math.sin(2 * x) - 2 * x - b) < 1e-13
    amp = (p.V_c - zc * p.V) / (math.cos(p.theta) * math.cos(x))
    assert L.velocity_amplitude == pytest.approx(amp, rel=1e-13)
    assert L.omega == pytest.approx(math.sqrt(abs(ma.lam2[i].real)), rel=1e-14)
    assert L.displacement_amplitude == pytest.approx(amp / L.omega, rel=1e-14)
    # sanity: the cycle reaches past the friction peak (A_a omega cos(theta) > V_c - zeta_c V)
    assert L.velocity_amplitude * math.cos(p.theta) >= p.V_c - zc * p.V
    assert L.negative_sliding == (L.velocity_amplitude >= p.V_c / math.cos(p.theta))


def test_limit_cycle_amplitude_grows_with_friction():
    amps = [lc.limit_cycle(presets.real(mu_s=m)).velocity_amplitude for m in np.linspace(0.386, 0.43, 12)]
    assert np.all(np.diff(amps) > 0)


def test_limit_cycle_absent_cases():
    L = lc.limit_cycle(presets.fundamental(theta_A="kmu2"))  # mu_s = 0.5: positive effective damping
    assert not L.exists and L.balance > 0 and L.velocity_amplitude is None and "positive" in L.reason
    L = lc.limit_cycle(presets.real())  # mu_s = 0.8: too much negative damping for eq. (15)
    assert not L.exists and L.balance < -math.pi and L.negative_sliding and L.phase is None
    L = lc.limit_cycle(presets.fundamental(mu_s=0.65))  # the small limit cycle of Fig. 4a / 5a
    assert L.exists and not L.negative_sliding
    assert 2 * math.pi / L.omega == pytest.approx(1.366, rel=0.01)  # squeal period ~1.37 s


# ---------------------------------------------------------------------------
# summary used by the CLI
@pytest.mark.parametrize("name", PRESETS)
def test_criteria_summary_values(name):
    p = presets.preset(name)
    s = cr.criteria_summary(p)
    keys = {"zeta_c", "k_mu1", "k_mu2", "Delta", "coupling", "c_si", "c_eff", "mu_crit_stiffness",
            "mu_crit_negative_sliding"}
    assert keys <= set(s)
    assert all(k.endswith("_reason") and k[:-7] in keys for k in set(s) - keys), set(s) - keys
    assert {"mu_crit_stiffness_reason", "mu_crit_negative_sliding_reason"} <= set(s)
    ma = st.modal_analysis(p)
    assert s["zeta_c"] == zeta_c(p) and s["k_mu1"] == k_mu1(p) and s["k_mu2"] == k_mu2(p)
    assert s["Delta"] == ma.Delta and s["coupling"] == ma.coupling and s["c_si"] == ma.c_si
    assert s["c_eff"] == st.effective_damping(p).c_eff_sliding
    assert s["mu_crit_stiffness"] == cr.mu_crit_stiffness(p).value
    assert s["mu_crit_negative_sliding"] == cr.mu_crit_negative_sliding(p).value
    assert (s["mu_crit_negative_sliding_reason"] is None) == (s["mu_crit_negative_sliding"] is not None)


def test_criteria_summary_theta_A_zero():
    s = cr.criteria_summary(presets.fundamental("table"))
    assert s["k_mu2"] is None and s["c_eff"] is None
    assert s["mu_crit_stiffness"] == pytest.approx(cr.mu_crit_stiffness(presets.fundamental()).value)


# ---------------------------------------------------------------------------
# the compiled eq. (21) root against scipy's brentq on a numpy path
def balance_numpy(p, mu, k2_fixed=None, normalisation="real"):
    """Eq. (21)'s balance with the modal quantities from numpy matrices (eqs. 7, 12),
    the decoupled roots from numpy.roots and the friction slopes re-typed from eq. (5)."""
    s, c, d, kh = math.sin(p.theta), math.cos(p.theta), p.delta_a, p.k_H
    f = s * s * (1 + d * mu / math.tan(p.theta))
    M, C = np.diag([p.m_a, p.m_b]), np.diag([p.c_a, p.c_b])
    K = np.array([[p.k_a + kh * f, -kh * (s + d * mu * c)], [-kh * s, p.k_b + kh]])
    w, vr = np.linalg.eig(np.linalg.solve(M, K))
    i = int(np.argmin(w.imag)) if abs(w[0].imag) > 0 else int(np.argmax(w.real))  # mode 1: the -sqrt(Delta) root
    x = vr[:, i] / vr[0, i]  # unit y_a component (eq. 7)
    xl = np.array([1.0, (w[i] * p.m_a - K[0, 0]) / K[1, 0]])  # p_L^T K = lambda^2 p_L^T M, first column
    assert np.abs(xl @ K - w[i] * (xl @ M)).max() <= 1e-9 * np.abs(K).max()
    m, k, cc = xl @ M @ x, xl @ K @ x, xl @ C @ x
    sigma = np.roots([m, cc, k]).real.max()
    ms = {"modulus": abs(m), "real": m.real}[normalisation]
    zc = zeta_c(p)
    mu_p = lambda z: mu * np.tanh(p.alpha_mu * z) * (p.mu_k + (1 - p.mu_k) / np.cosh(p.beta_mu * z))  # noqa: E731
    k1 = mu_p(zc)
    k2 = (mu_p(2 * p.theta_A) - mu) * zc / (2 * p.theta_A) if k2_fixed is None else k2_fixed
    xc = math.acos(1 - zc * p.V / p.V_c)
    return -2 * ms * sigma - p.N * ((math.sin(2 * xc) - 2 * xc) * (k1 - k2) / (2 * math.pi) - k2) / (zc * p.V)


@pytest.mark.parametrize("normalisation", ["modulus", "real"])
@pytest.mark.parametrize("damping,hold", [(0.1, True), (0.1, False), (0.5, True), (1.0, False)])
def test_compiled_root_matches_scipy_brentq_on_numpy_path(normalisation, damping, hold):
    p = presets.real().with_damping(damping)
    k2 = k_mu2(p) if hold else None
    c = cr.mu_crit_negative_sliding(p, hold_k_mu2=hold, normalisation=normalisation)
    onset = first_root(lambda m: delta_ref(p, m))
    grid = np.linspace(onset * (1 + 1e-9) + 1e-12, cr.MU_MAX, 400)
    vals = [balance_numpy(p, m, k2, normalisation) for m in grid[:40]]
    j = next(j for j in range(39) if np.sign(vals[j]) != np.sign(vals[j + 1]))
    ref = brentq(lambda m: balance_numpy(p, m, k2, normalisation), grid[j], grid[j + 1], xtol=1e-14, rtol=1e-14)
    assert c.exists and abs(c.value - ref) <= 1e-10 * ref, (c.value, ref)
    # and the library's balance agrees with the numpy path pointwise
    scale = p.N / (zeta_c(p) * p.V)
    for m in (grid[2], ref, 0.9):
        got = cr.negative_sliding_balance(p, m, k2, normalisation=normalisation)
        assert got == pytest.approx(balance_numpy(p, m, k2, normalisation), rel=1e-9, abs=1e-9 * scale)


def test_brent_kernel_is_scipys_brentq():
    """Same bracket, same tolerances: the compiled Brent step sequence gives scipy's root."""
    rng = np.random.default_rng(21)
    for p in perturbed(rng, presets.real(), 6):
        q = cr._eq21_vector(p, zeta_c(p), lc.negative_sliding_phase(p), None, "real") if p.V_c > zeta_c(p) * p.V \
            else None
        s_onset = cr.mu_crit_stiffness_numeric(p).value
        qd = st.structural_vector(p)
        w = np.empty(st.NOUT, complex)
        a, b = s_onset * 0.5, min(s_onset * 1.7, 4.9)
        r, status = cr.brent_kernel(cr.F_DELTA, qd, w, a, b, 1e-14, 4 * np.finfo(float).eps, 100)
        assert status == st.OK
        assert r == brentq(lambda m: st.discriminant_kernel(qd, m), a, b, xtol=1e-14)
        if q is not None and cr.mu_crit_negative_sliding(p).exists:
            m0 = cr.mu_crit_negative_sliding(p).value
            lo, hi = m0 * 0.97, m0 * 1.05
            if (cr.negative_sliding_balance(p, lo) > 0) != (cr.negative_sliding_balance(p, hi) > 0):
                r, status = cr.brent_kernel(cr.F_BALANCE, q, w, lo, hi, 1e-13, 1e-13, 100)
                assert r == brentq(lambda m: cr.negative_sliding_balance(p, m), lo, hi, xtol=1e-13, rtol=1e-13)


# ---------------------------------------------------------------------------
# no non-finite value is ever returned silently
HOSTILE = ["beta_mu=1e-308", "V=1e-308", "alpha_mu=1e308", "k_H=1e308", "m_a=1e-308", "m_b=1e308", "k_a=1e308",
           "N=1e308", "c_a=1e308", "theta_A=1e-308", "mu_s=1e308", "alpha_mu=1e-308", "beta_mu=1e308", "k_b=1e308",
           "c_b=1e308", "m_b=1e-308"]


@pytest.mark.parametrize("setting", HOSTILE)
def test_criteria_summary_has_a_value_or_a_reason(setting):
    k, v = setting.split("=")
    p = presets.real().replace(**{k: float(v)})
    s = cr.criteria_summary(p)
    keys = [k for k in s if not k.endswith("_reason")]
    assert set(s) == set(keys) | {k + "_reason" for k in keys}
    for key in keys:
        val = s[key]
        if val is None:
            assert s[key + "_reason"], key
        elif isinstance(val, float):
            assert math.isfinite(val), (key, val)
    json.dumps(s, allow_nan=False)  # nothing non-finite to write


def test_criteria_summary_reasons_name_the_parameters():
    s = cr.criteria_summary(presets.real().replace(k_H=1e308))
    assert s["Delta"] is None and "k_H=1e+308" in s["Delta_reason"] and "overflow" in s["Delta_reason"]
    s = cr.criteria_summary(presets.real().replace(beta_mu=1e-308))
    assert s["zeta_c"] is None and "beta_mu=1e-308" in s["zeta_c_reason"]
    assert s["k_mu2"] is None and s["c_eff"] is None and s["mu_crit_negative_sliding"] is None
    s = cr.criteria_summary(presets.real().replace(V=1e-308))
    assert s["c_eff"] is None and "V=1e-308" in s["c_eff_reason"]
    assert s["mu_crit_stiffness"] == pytest.approx(0.3312, abs=1e-4)  # unaffected entries stay


@pytest.mark.parametrize("setting", ["beta_mu=1e-308", "V=1e-308", "alpha_mu=1e308", "k_H=1e308"])
def test_cli_criteria_prints_no_non_finite_value(capsys, setting):
    assert main(["criteria", "--preset", "real", "--set", setting]) == 0
    out = capsys.readouterr().out.lower()
    assert " inf" not in out and "nan" not in out and "traceback" not in out
    assert "overflow" in out


def test_eq21_overflow_is_an_error_naming_the_parameters():
    with pytest.raises(ValueError, match="k_a=1e\\+308"):
        cr.negative_sliding_balance(presets.real().replace(k_a=1e308), 0.5)
    with pytest.raises(ValueError, match="m_a=1e-308"):
        cr.mu_crit_stiffness_numeric(presets.real().replace(m_a=1e-308))
