"""Table 1's two brakes (presets) and the decisions the paper leaves open.

Every symbol of Table 1 is a field of one immutable record, :class:`Params`, in SI
units (angles in radians, brake pressure in psi as in the paper). Two presets,
``fundamental`` and ``real``, hold Table 1's columns. Derived quantities that Table 1
also lists (zeta_c, k_mu1, k_mu2) are *not* stored: they are computed from the
friction law (:mod:`brakelib.friction`) so that they cannot disagree with it.

Decisions on the paper's ambiguities (each is a parameter the reader can change;
the book's *model* chapter repeats the evidence):

``delta_a = -1`` (sliding direction)
    The text of eq. (2) says delta_a = +1. With +1, f(mu, theta) = sin^2(theta)
    (1 + mu / tan(theta)) > 0 for every mu > 0, so the discriminant Delta of eq. (8)
    stays positive, stiffness mode coupling never occurs and eq. (19) gives a
    negative mu_crit for both presets (-0.52 fundamental, -0.33 real: the sign of
    delta_a flips the sign of eq. 19). The paper's
    own spragging condition tan(theta) < -delta_a mu can only hold with
    delta_a = -1, and only then do eq. (19) (0.52 and 0.33) and the reported onset
    of coupling near mu = 0.45 exist. Both presets therefore use delta_a = -1.

``theta_A`` of the fundamental model (nominal angle of attack)
    Table 1 gives theta_A = 0, but then the equilibrium sliding ratio is zero,
    mu(0) = 0, eq. (22) is 0/0 and there is no falling-branch oscillation, while
    Table 1 lists k_mu2 = -5.62e-5 and section 3.1 describes oscillation on the
    falling branch. Inverting the paper's own formulas gives two candidates
    (:func:`theta_A_candidates`): eq. (22) = -5.62e-5 at mu_s = 0.5 gives
    theta_A = 31.2 mrad; the text's friction-slope damping
    k_mu2 N / (zeta_c V) = -0.99 Ns/m at mu_s = 0.85 gives 190 mrad. Only the second
    reproduces the route to chaos of section 3.1; the preset uses it. See
    ``FUNDAMENTAL_THETA_A`` for the evidence.

Brake pressure (real brake)
    Eq. (29) gives k_H(p) = k_H0 p^(1/2). The paper says m_b and k_b also depend on
    p "as detailed in [18]" without giving the law. :class:`PressureModel` scales
    k_H, k_b and m_b as powers of p / p_ref; the default keeps m_b and k_b fixed
    (exponents 0), so that only eq. (29) acts. Change the exponents to test other
    laws.

Damping scale (real brake)
    Section 3.2 varies damping keeping c_b = 3.613 c_a; :meth:`Params.with_damping`
    does that.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

from scipy.optimize import brentq

from brakelib.model.friction import k_mu2, zeta_c
from brakelib.model.params import DEFAULT_PRESSURE_MODEL, FIELDS, Params, PressureModel

__all__ = ["FIELDS", "Params", "PressureModel", "DEFAULT_PRESSURE_MODEL", "FUNDAMENTAL_THETA_A", "fundamental",
           "real", "preset", "PRESETS", "PRESET_DEFAULTS", "preset_default", "theta_A_candidates",
           "params_from_mapping", "is_paper_brake", "changed_fields"]

# ---------------------------------------------------------------------------
# The paper's numbers (Table 1 and section 3.1 text) used to pin ambiguities.
PAPER_KMU2_FUNDAMENTAL = -5.62e-5  # Table 1, at V = 1.047 m/s, mu_s = 0.5
PAPER_SLOPE_DAMPING_FUNDAMENTAL = -0.99  # Ns/m, section 3.1, mu_s = 0.85


def _fundamental_table(theta_A: float) -> Params:
    return Params(
        m_a=1.0, m_b=0.866, k_a=17.93, k_b=2.656, c_a=0.3, c_b=0.26, k_H=20.0,
        theta=math.radians(21.14), theta_A=theta_A, delta_a=-1.0,
        mu_s=0.5, mu_k=0.83, alpha_mu=300.0, beta_mu=1.0,
        N=40.0, V=1.047, p=1.0, name="fundamental",
    )


def theta_A_candidates() -> dict[str, float]:
    """Angles of attack (rad) for the fundamental model implied by the paper.

    - ``"table"``: Table 1 as printed, theta_A = 0.
    - ``"kmu2"``: eq. (22) reproduces Table 1's k_mu2 = -5.62e-5 at mu_s = 0.5.
    - ``"text"``: k_mu2 N / (zeta_c V) = -0.99 Ns/m at mu_s = 0.85 (section 3.1),
      with eq. (22)'s k_mu2 and eq. (10)'s zeta_c.

    Each is a root of the paper's own formulas, bracketed on theta_A in
    (zeta_c, 0.6) rad: beyond the friction peak, where the chord of eq. (22) is
    monotonic in theta_A.
    """
    base = _fundamental_table(0.0)

    def kmu2_at(th: float, mu_s: float) -> float:
        return k_mu2(base.replace(theta_A=th, mu_s=mu_s))

    zc = zeta_c(base)
    th_kmu2 = brentq(lambda th: kmu2_at(th, 0.5) - PAPER_KMU2_FUNDAMENTAL, zc, 0.6, xtol=1e-12)

    def slope_damping(th: float) -> float:
        return kmu2_at(th, 0.85) * base.N / (zc * base.V)

    th_text = brentq(lambda th: slope_damping(th) - PAPER_SLOPE_DAMPING_FUNDAMENTAL, zc, 0.6, xtol=1e-12)
    return {"table": 0.0, "kmu2": th_kmu2, "text": th_text}


#: Decision for the fundamental model's angle of attack: which candidate of
#: :func:`theta_A_candidates` the preset uses.
#:
#: Evidence (Poincare sections on y_b = 0.6 and Lyapunov spectra, RK4 at
#: model.default_dt, 300 s transient; the book's *fundamental* chapter recomputes it):
#:
#: - ``"text"`` (0.190 rad) reproduces section 3.1's route to chaos: period doubling
#:   (4, 8, 32 points crossing upwards at mu_s = 0.75, 0.8, 0.82, i.e. the paper's
#:   8 and 16 counting both crossing directions), chaos at 0.85 with spectrum
#:   ~[0.146, 0, -0.173, -830] 1/s and Kaplan-Yorke dimension 2.84 (paper:
#:   [0.142, 0, -0.167, -454], 2.85), a periodic window at 0.883 (6 upward points,
#:   paper ~12), and an eq. (21) root for Figure 11a's 30% damping / 0.8% N case.
#: - ``"kmu2"`` (31 mrad) reproduces Table 1's k_mu2 but its limit cycle stays small
#:   (it never reaches y_b = 0.6 below mu_s = 0.85), lambda_1 ~ 0 at every mu_s,
#:   and eq. (21) has no root for Figure 11a's second case.
#: - ``"table"`` (0) has mu = 0 at rest: no falling-branch squeal at all.
#:
#: So Table 1's k_mu2 = -5.62e-5 is inconsistent with the dynamics the paper reports;
#: we keep the text's value and report Table 1's k_mu2 as not reproduced.
FUNDAMENTAL_THETA_A = "text"


def fundamental(theta_A: str | float | None = None, **changes: Any) -> Params:
    """Table 1, first column: the fundamental two-mode model [21, 28, 18].

    ``theta_A`` is a candidate name of :func:`theta_A_candidates` or a value in rad
    (default :data:`FUNDAMENTAL_THETA_A`); ``theta_A_deg`` may replace it, not join it.
    """
    if theta_A is not None and "theta_A_deg" in changes:
        raise ValueError("give theta_A or theta_A_deg, not both")
    theta_A = FUNDAMENTAL_THETA_A if theta_A is None else theta_A
    th = theta_A_candidates()[theta_A] if isinstance(theta_A, str) else float(theta_A)
    p = _fundamental_table(th)
    return p.replace(name="fundamental", **changes) if changes else p


def real(**changes: Any) -> Params:
    """Table 1, second column: the real floating-caliper brake of Park [15] at 10 psi."""
    p = Params(
        m_a=2.716, m_b=9.815, k_a=9.078e8, k_b=2.442e9, c_a=3.6e3, c_b=1.3e4, k_H=1.131e9,
        theta=math.radians(17.35), theta_A=0.100, delta_a=-1.0,
        mu_s=0.8, mu_k=0.83, alpha_mu=1000.0, beta_mu=1.0,
        N=100.0, V=0.628, p=10.0, name="real",
    )
    return p.replace(name="real", **changes) if changes else p


PRESETS = {"fundamental": fundamental, "real": real}

#: Per-preset settings that are not model parameters: Table 1's initial sprag mode
#: velocity (m/s) and the paper's Poincare plane y_b (m; section 3.1: 0.6, 3.2: 0).
PRESET_DEFAULTS: dict[str, dict[str, float]] = {
    "fundamental": {"v_a0": 0.01, "plane_y_b": 0.6},
    "real": {"v_a0": 0.001, "plane_y_b": 0.0},
}


def preset_default(params: Params, key: str) -> float | None:
    """The :data:`PRESET_DEFAULTS` entry ``key`` for the preset ``params`` was derived
    from (its name, ignoring the ``*`` that marks a changed copy); None otherwise."""
    return PRESET_DEFAULTS.get(params.name.rstrip("*"), {}).get(key)


def preset(name: str, **changes: Any) -> Params:
    """A preset by name (``"fundamental"`` or ``"real"``), with optional changes."""
    try:
        factory = PRESETS[name]
    except KeyError:
        raise ValueError(f"preset={name!r}: must be one of {', '.join(PRESETS)}") from None
    return factory(**changes)


def is_paper_brake(params: Params, name: str) -> bool:
    """True when ``params`` is the paper's preset ``name`` ("fundamental" or "real")
    apart from the friction level mu_s and the damping scale, which the paper
    itself varies (every other field equal to Table 1's value)."""
    ref = preset(name)
    skip = {"name", "mu_s", "c_a", "c_b"}
    for field_name in ref.__dataclass_fields__:
        if field_name in skip:
            continue
        if getattr(params, field_name) != getattr(ref, field_name):
            return False
    # the damping may be scaled, but keeping the paper's ratio c_b / c_a
    return abs(params.c_b / params.c_a - ref.c_b / ref.c_a) <= 1e-9 * ref.c_b / ref.c_a


def changed_fields(params: Params, name: str) -> dict[str, Any]:
    """The fields of ``params`` that differ from the preset ``name``."""
    ref = preset(name)
    return {f: getattr(params, f) for f in ref.__dataclass_fields__
            if f != "name" and getattr(params, f) != getattr(ref, f)}


def params_from_mapping(base: Params, values: Mapping[str, Any]) -> Params:
    """``base`` with the fields of ``values`` (e.g. from a TOML file) applied."""
    return base.replace(**dict(values)) if values else base
