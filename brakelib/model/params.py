"""The parameter record of the two-mode brake squeal model (paper Table 1).

Every symbol of Table 1 is a field of one immutable record, :class:`Params`, in SI
units (angles in radians, brake pressure in psi as in the paper), validated on
construction: a bad value raises ``ValueError`` naming the field, the value and the
allowed range (:data:`FIELDS`). Derived quantities that Table 1 also lists (zeta_c,
k_mu1, k_mu2) are not stored: :mod:`brakelib.model.friction` computes them, so they
cannot disagree with the friction law. The presets (Table 1's two columns) and the
decisions on the paper's ambiguities live in :mod:`brakelib.model.presets`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Params -> its System: :func:`brakelib.model.equations.brake_system`, which that module
#: puts here when it is imported (the package brakelib.model imports it before any
#: Params can be made), so that this module, which every other module of the model
#: imports, imports none of them (no import cycle: tests/test_layering.py)
SYSTEM_BUILDER: dict = {}

__all__ = ["FIELDS", "FieldInfo", "Params", "PressureModel", "DEFAULT_PRESSURE_MODEL", "pack", "NPAR"]


@dataclass(frozen=True)
class FieldInfo:
    """Description of one parameter: paper symbol, SI unit, allowed range."""

    name: str
    symbol: str
    unit: str
    description: str
    allowed: str


#: One row per field of :class:`Params`: the paper's symbol, its unit and the
#: range the validator enforces.
FIELDS: dict[str, FieldInfo] = {
    f.name: f
    for f in [
        FieldInfo("m_a", "m_a", "kg", "modal mass of sprag mode a", "> 0"),
        FieldInfo("m_b", "m_b", "kg", "modal mass of mode b", "> 0"),
        FieldInfo("k_a", "k_a", "N/m", "modal stiffness of mode a", "> 0"),
        FieldInfo("k_b", "k_b", "N/m", "modal stiffness of mode b", "> 0"),
        FieldInfo("c_a", "c_a", "N s/m", "modal damping of mode a", ">= 0"),
        FieldInfo("c_b", "c_b", "N s/m", "modal damping of mode b", ">= 0"),
        FieldInfo("k_H", "k_H", "N/m", "contact stiffness", "> 0"),
        FieldInfo("theta", "θ", "rad", "sprag angle", "0 < theta < pi/2"),
        FieldInfo("theta_A", "θ_A", "rad", "nominal pad angle of attack", "0 <= theta_A < pi/2"),
        FieldInfo("delta_a", "δ_a", "1", "sliding direction", "-1 or +1"),
        FieldInfo("mu_s", "μ_s", "1", "static friction coefficient", "> 0"),
        FieldInfo("mu_k", "μ_k", "1", "kinetic friction ratio (of static)", "0 < mu_k < 1"),
        FieldInfo("alpha_mu", "α_μ", "1", "friction curve steepness (eq. 5)", "> 0"),
        FieldInfo("beta_mu", "β_μ", "1", "friction curve decay (eq. 5)", "> 0"),
        FieldInfo("N", "N", "N", "nominal normal load", "> 0"),
        FieldInfo("V", "V", "m/s", "nominal sliding velocity", "> 0"),
        FieldInfo("p", "p", "psi", "brake pressure", "> 0"),
    ]
}

_POSITIVE = ("m_a", "m_b", "k_a", "k_b", "k_H", "N", "V", "alpha_mu", "beta_mu", "mu_s", "p")
_NONNEG = ("c_a", "c_b")


def _rule(name: str) -> str:
    """The allowed range of field ``name`` with its unit, for messages."""
    f = FIELDS[name]
    return f.allowed + ("" if f.unit == "1" else f" ({f.unit})")


def _check_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{name}={value!r}: must be a number, {_rule(name)}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: must be a number, {_rule(name)}") from None
    except OverflowError:
        raise ValueError(f"{name}={value!r}: too large for a float; must be {_rule(name)}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}={value!r}: must be finite, {_rule(name)}")
    return v


@dataclass(frozen=True)
class PressureModel:
    """How brake pressure p (psi) changes the real brake's parameters.

    Each of k_H, k_b and m_b scales as (p / p_ref)^exponent from its value at the
    reference pressure. ``k_H_exp = 0.5`` is eq. (29), k_H = k_H0 p^(1/2). The paper
    leaves the laws for k_b and m_b to its ref. [18]; the default exponents 0 keep
    them fixed. Units: exponents are dimensionless.
    """

    k_H_exp: float = 0.5
    k_b_exp: float = 0.0
    m_b_exp: float = 0.0

    def scale(self, params: "Params", p_new: float) -> dict[str, float]:
        """Changes that move ``params`` from its pressure to ``p_new`` (psi)."""
        r = p_new / params.p
        return {
            "k_H": params.k_H * r**self.k_H_exp,
            "k_b": params.k_b * r**self.k_b_exp,
            "m_b": params.m_b * r**self.m_b_exp,
        }


DEFAULT_PRESSURE_MODEL = PressureModel()


@dataclass(frozen=True)
class Params:
    """Every parameter of eqs. (1)-(5) and Table 1, SI units, angles in radians.

    Construct from a preset (:func:`fundamental`, :func:`real`) and derive variants
    with :meth:`replace`, :meth:`with_damping` or :meth:`at_pressure`. Every field is
    validated on construction; a bad value raises ``ValueError`` naming the field,
    the value and the allowed range (see :data:`FIELDS`).

    ``unilateral`` is a model option, not a paper symbol: when true the contact
    force N + F_N cannot become tensile (the pad separates). The paper's model is
    bilateral (default false).

    Parameters
    ----------
{fields}
    unilateral : bool
        The contact force clamped at zero (the pad separates) instead of the paper's
        bilateral contact. Default False.
    name : str
        A label for messages and reports (not compared). Default "custom".

    Raises
    ------
    ValueError
        For a value outside its field's allowed range, naming the field.

    See Also
    --------
    brakelib.model.presets.fundamental, brakelib.model.presets.real : the paper's two brakes.
    """

    m_a: float
    m_b: float
    k_a: float
    k_b: float
    c_a: float
    c_b: float
    k_H: float
    theta: float
    theta_A: float
    delta_a: float
    mu_s: float
    mu_k: float
    alpha_mu: float
    beta_mu: float
    N: float
    V: float
    p: float
    unilateral: bool = False
    name: str = field(default="custom", compare=False)

    def __post_init__(self) -> None:
        for k in FIELDS:
            object.__setattr__(self, k, _check_float(k, getattr(self, k)))
        ok = {k: getattr(self, k) > 0 for k in _POSITIVE}
        ok.update({k: getattr(self, k) >= 0 for k in _NONNEG})
        ok["theta"] = 0 < self.theta < math.pi / 2
        ok["theta_A"] = 0 <= self.theta_A < math.pi / 2
        ok["mu_k"] = 0 < self.mu_k < 1
        ok["delta_a"] = self.delta_a in (-1.0, 1.0)
        for k in FIELDS:
            if not ok[k]:
                raise ValueError(f"{k}={getattr(self, k)!r}: must be {_rule(k)}")
        if not isinstance(self.unilateral, bool):
            raise ValueError(f"unilateral={self.unilateral!r}: must be true or false")

    # -- derived, read-only -------------------------------------------------
    @property
    def theta_deg(self) -> float:
        """Sprag angle in degrees."""
        return math.degrees(self.theta)

    @property
    def theta_A_deg(self) -> float:
        """Angle of attack in degrees."""
        return math.degrees(self.theta_A)

    @property
    def V_c(self) -> float:
        """Nominal crabbing velocity V_c,o = V sin(theta_A), eq. (1), m/s."""
        return self.V * math.sin(self.theta_A)

    # -- variants -------------------------------------------------------------
    def replace(self, **changes: Any) -> "Params":
        """A copy with some fields changed.

        Accepts ``theta_deg`` and ``theta_A_deg`` (degrees) as conveniences. A change
        of ``p`` alone goes through :meth:`at_pressure` with the default pressure
        model (so k_H follows eq. 29); give ``k_H`` too to override it. Unknown names
        raise ``ValueError`` listing the valid ones.
        """
        changes = dict(changes)
        for deg, rad in (("theta_deg", "theta"), ("theta_A_deg", "theta_A")):
            if deg in changes:
                if rad in changes:
                    raise ValueError(f"give {rad} or {deg}, not both")
                value = changes.pop(deg)
                try:
                    changes[rad] = math.radians(_check_float(rad, value))
                except ValueError:
                    raise ValueError(f"{deg}={value!r}: must be a finite number of degrees, "
                                     f"{FIELDS[rad].allowed.replace(rad, deg).replace('pi/2', '90')}") from None
        allowed = set(FIELDS) | {"unilateral", "name"}
        for k in changes:
            if k not in allowed:
                raise ValueError(
                    f"unknown parameter {k!r}; valid names: {', '.join(sorted(allowed | {'theta_deg', 'theta_A_deg'}))}"
                )
        base = self
        if "p" in changes:
            p_new = changes.pop("p")
            explicit = {k: changes[k] for k in ("k_H", "k_b", "m_b") if k in changes}
            base = self.at_pressure(p_new)
            changes.update(explicit)
        if "name" not in changes:
            changes["name"] = self.name if not changes else f"{self.name}*"
        return dataclasses.replace(base, **changes)

    def at_pressure(self, p: float, model: PressureModel = DEFAULT_PRESSURE_MODEL) -> "Params":
        """The same brake at brake pressure ``p`` (psi), using ``model`` (eq. 29)."""
        p = _check_float("p", p)
        if not p > 0:
            raise ValueError(f"p={p!r}: must be {_rule('p')}")
        return dataclasses.replace(self, p=p, **model.scale(self, p))

    def with_damping(self, scale: float) -> "Params":
        """Both modal dampings multiplied by ``scale`` (so c_b / c_a is kept, e.g.
        3.613 for the real brake as in section 3.2)."""
        try:
            scale = float(scale)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"damping scale={scale!r}: must be a finite number >= 0") from None
        if not (math.isfinite(scale) and scale >= 0):
            raise ValueError(f"damping scale={scale!r}: must be a finite number >= 0")
        return dataclasses.replace(self, c_a=self.c_a * scale, c_b=self.c_b * scale)

    def as_system(self):
        """Eqs. (1)-(5) with these parameters as a compiled system for the tools of
        :mod:`brakelib.dynamics` (:func:`brakelib.model.equations.brake_system`)."""
        return SYSTEM_BUILDER["brake_system"](self)

    def as_dict(self) -> dict[str, Any]:
        """Field name -> value, in Table 1 order (JSON-ready)."""
        d: dict[str, Any] = {k: getattr(self, k) for k in FIELDS}
        d["unilateral"] = self.unilateral
        return d

    def table(self) -> list[dict[str, Any]]:
        """Rows (name, symbol, unit, value, description) for display."""
        return [
            {"name": k, "symbol": f.symbol, "unit": f.unit, "value": getattr(self, k), "description": f.description}
            for k, f in FIELDS.items()
        ]


def _fields_doc() -> str:
    """The Parameters entries of :class:`Params`, one per row of :data:`FIELDS`, so
    that the API reference and the validator share one definition."""
    return "\n".join(f"    {f.name} : float\n        {f.description[0].upper() + f.description[1:]} (Table 1: {f.symbol}), "
                     f"{'dimensionless' if f.unit == '1' else f.unit}; {f.allowed}." for f in FIELDS.values())


if Params.__doc__:  # None under python -OO
    Params.__doc__ = Params.__doc__.replace("{fields}", _fields_doc())


# Layout of the packed parameter vector the compiled kernels read (brakelib.model.equations).
(I_MA, I_MB, I_KA, I_KB, I_CA, I_CB, I_KH, I_ST, I_CT, I_DA, I_MUS, I_MUK, I_AL, I_BE, I_N, I_V,
 I_Z0, I_UNI) = range(18)
NPAR = 18


def pack(params: Params) -> np.ndarray:
    """The float64 parameter vector the compiled kernels read."""
    p = np.empty(NPAR)
    p[I_MA], p[I_MB], p[I_KA], p[I_KB] = params.m_a, params.m_b, params.k_a, params.k_b
    p[I_CA], p[I_CB], p[I_KH] = params.c_a, params.c_b, params.k_H
    p[I_ST], p[I_CT] = math.sin(params.theta), math.cos(params.theta)
    p[I_DA], p[I_MUS], p[I_MUK] = params.delta_a, params.mu_s, params.mu_k
    p[I_AL], p[I_BE], p[I_N], p[I_V] = params.alpha_mu, params.beta_mu, params.N, params.V
    p[I_Z0] = math.sin(params.theta_A)
    p[I_UNI] = 1.0 if params.unilateral else 0.0
    return p
