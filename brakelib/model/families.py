"""The brake's named parameters, for the generic tools of :mod:`brakelib.dynamics`.

Continuation, bifurcation diagrams, onsets and sweeps vary a system through one
parameter by name (:meth:`brakelib.dynamics.system.System.vary`); the brake's system
(:func:`brakelib.model.equations.brake_system`) carries :func:`brake_family`, which
knows these names:

- any :class:`~brakelib.model.params.Params` field (Table 1's symbols: "mu_s", "k_a", ...),
  in its unit;
- ``"p"``: the brake pressure, psi, through the pressure law (eq. 29: k_H follows);
- ``"damping"``: both modal dampings scaled together (c_b / c_a kept, as the paper's
  "10% damping" of section 3.2), base value 1;
- ``"theta_deg"``, ``"theta_A_deg"``: the sprag angle and the friction-curve angle in
  degrees.
"""
from __future__ import annotations

from functools import partial

from brakelib.dynamics.system import ParameterFamily
from brakelib.model.params import FIELDS, Params, pack

__all__ = ["NAMED", "set_parameter", "brake_family"]

#: Names beyond the Params fields.
NAMED = ("damping", "theta_deg", "theta_A_deg")


def _check(name: str) -> str:
    name = str(name)
    if name not in FIELDS and name not in NAMED:
        raise ValueError(f"param={name!r}: must be a Params field, theta_deg, theta_A_deg, damping or p")
    return name


def set_parameter(params: Params, name: str, value: float) -> Params:
    """``params`` with the named parameter (module docstring) set to ``value``.

    Parameters
    ----------
    params : Params
        The brake.
    name : str
        A Params field, "p" (psi), "damping" (scale of both dampings) or
        "theta_deg"/"theta_A_deg" (degrees).
    value : float
        The new value, in the parameter's unit.

    Returns
    -------
    Params
        A validated copy with the parameter changed.

    Raises
    ------
    ValueError
        For an unknown name or a value outside the parameter's range.
    """
    name = _check(name)
    if name == "damping":
        return params.with_damping(value)
    if name == "p":
        return params.at_pressure(value)
    return params.replace(**{name: value})


def _p_at(params: Params, name: str, value: float):
    return pack(set_parameter(params, name, float(value)))


def _system_at(params: Params, name: str, value: float):
    return set_parameter(params, name, float(value)).as_system()


def brake_family(params: Params, name: str) -> ParameterFamily:
    """The family of brakes through ``name`` (module docstring) from ``params``.

    Parameters
    ----------
    params : Params
        The brake at the family's base value.
    name : str
        A Params field, "p", "damping", "theta_deg" or "theta_A_deg".

    Returns
    -------
    ParameterFamily
        Its base value (1 for "damping"), the packed parameter vector and the whole
        system (with its own equilibrium, step and squeal period) at any value.

    Raises
    ------
    ValueError
        For an unknown name.
    """
    name = _check(name)
    base = 1.0 if name == "damping" else float(getattr(params, name))
    return ParameterFamily(name, base, partial(_p_at, params, name), partial(_system_at, params, name))
