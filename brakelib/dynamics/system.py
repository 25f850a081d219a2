"""A compiled autonomous system dy/dt = f(y; p): what every tool in
:mod:`brakelib.dynamics` works on.

A system is a pair of numba-compiled functions ``rhs(y, p, out)`` (out = f(y; p)) and
``jac(y, p, J)`` (J = df/dy), a float64 parameter vector ``p`` and the settings a
reader should not have to supply: a start state, a fixed step for RK4, a blow-up
limit, a natural time scale and the names of the state coordinates. Tools take either
a :class:`System` or any object with an ``as_system()`` method (the brake's
:class:`brakelib.Params` is one), so they never need to know which model they run:
this is the seam between the paper's physics (:mod:`brakelib.model`) and the generic
dynamics toolkit (ChaosTools.jl's ``DynamicalSystem`` plays the same part).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Mapping

import numpy as np

__all__ = ["System", "as_system", "Periods", "ParameterFamily"]


@dataclass(frozen=True)
class Periods:
    """A duration counted in periods of a system's :attr:`System.time_scale` (for the
    brake: squeal periods). Every horizon argument of :mod:`brakelib.dynamics`
    accepts either seconds (a plain number, the system's time unit) or
    ``Periods(n)``; :meth:`System.seconds` converts. ``Periods(1000)`` of the
    fundamental model is ~1434 s, of the real brake ~0.35 s."""

    n: float

    def __post_init__(self):
        try:
            v = float(self.n)
        except (TypeError, ValueError):
            raise ValueError(f"Periods({self.n!r}): must be a number >= 0") from None
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"Periods({self.n!r}): must be finite and >= 0")
        object.__setattr__(self, "n", v)

    def __str__(self) -> str:
        return f"{self.n:g} periods"


@dataclass(frozen=True)
class ParameterFamily:
    """A one-parameter family of systems through one named parameter (what
    continuation, bifurcation diagrams, onsets and sweeps vary).

    Attributes
    ----------
    name : str
        The parameter's name (e.g. "mu_s", "damping", "p[2]").
    base_value : float
        Its value in the system the family was taken from.
    p_at : callable
        value -> the parameter vector at that value (cheap: called inside Newton loops).
    system_at : callable
        value -> the whole :class:`System` at that value, with its own defaults (start
        state, step, time scale, equilibrium where the model knows it).
    """

    name: str
    base_value: float
    p_at: Callable[[float], np.ndarray]
    system_at: Callable[[float], "System"]


@dataclass(frozen=True)
class System:
    """A compiled system and its defaults.

    ``rhs``/``jac``: compiled functions (see the module docstring); ``p``: float64
    parameter vector; ``y0``: default start state; ``dt``: default fixed RK4 step (time
    unit of the system); ``time_scale``: a natural period (e.g. the brake's squeal
    period), used to express horizons; ``limit``: |state| above which an integration
    is declared divergent; ``state_names``: one name per coordinate (planes are named
    by them); ``plane_defaults``: default section values by coordinate name;
    ``equilibrium``: a fixed point if known (sections through it), else None;
    ``label``: how messages name the system; ``rtol``/``atol``: default tolerances of
    the adaptive integrator (state units, scaled to the system); ``stiff_rate``: the
    fastest decay rate (1/time unit) if known, else 0: a fixed RK4 step above its
    stability limit warns (:func:`brakelib.dynamics.budget.stability_warning`);
    ``scale``: a typical magnitude of the state if known (finite-difference steps are
    set from it), else None; ``family``: name -> :class:`ParameterFamily` for the
    model's named parameters (the brake's: any Params field, "damping", "p",
    "theta_deg"), else None: then :meth:`vary` takes indices into ``p`` only.
    """

    rhs: Any
    jac: Any
    p: np.ndarray
    y0: np.ndarray
    dt: float
    time_scale: float = 1.0
    limit: float = math.inf
    state_names: tuple[str, ...] = ()
    plane_defaults: Mapping[str, float] = field(default_factory=dict)
    equilibrium: np.ndarray | None = None
    label: str = "system"
    rtol: float = 1e-6
    atol: float = 1e-9
    stiff_rate: float = 0.0
    scale: float | None = None
    family: Callable[[str], ParameterFamily] | None = field(default=None, compare=False, repr=False)

    @property
    def n(self) -> int:
        """Dimension of the state."""
        return int(np.asarray(self.y0).size)

    def seconds(self, value, name: str = "t") -> float:
        """A horizon in the system's time unit: ``value`` seconds as is, or
        :class:`Periods` times :attr:`time_scale`; a clear error otherwise."""
        if isinstance(value, Periods):
            return value.n * float(self.time_scale)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"{name}={value!r}: must be a number of seconds or Periods(n)")
        v = float(value)
        if not math.isfinite(v) or v < 0:
            raise ValueError(f"{name}={value!r}: must be finite and >= 0 (s, or Periods(n))")
        return v

    def check_fixed_step(self, dt: float, stacklevel: int = 4) -> None:
        """Warn when a fixed RK4 step ``dt`` exceeds the stability limit of
        :attr:`stiff_rate`, naming the step that would be stable."""
        if self.stiff_rate > 0:
            from brakelib.dynamics import budget

            budget.stability_warning(dt, self.stiff_rate, stacklevel=stacklevel,
                                     what=f"the fastest decay of {self.label}")

    def vary(self, param) -> ParameterFamily:
        """The family of this system through ``param``: an index into ``p`` (any
        system), or a name the model defines (:attr:`family`).

        Parameters
        ----------
        param : int or str
            An index into :attr:`p`, or a parameter name of the model.

        Returns
        -------
        ParameterFamily
            Its base value, the parameter vector and the whole system at any value.

        Raises
        ------
        ValueError
            For an index out of range, or a name this system does not define.
        """
        if isinstance(param, (int, np.integer)) and not isinstance(param, bool):
            i = int(param)
            if not 0 <= i < self.p.size:
                raise ValueError(f"param={param!r}: must be an index 0..{self.p.size - 1} into {self.label}'s p")
            base = np.array(self.p, dtype=float)

            def p_at(v, _i=i):
                q = base.copy()
                q[_i] = v
                return q

            return ParameterFamily(f"p[{i}]", float(base[i]), p_at,
                                   lambda v: replace(self, p=p_at(v), label=f"{self.label}, p[{i}]={v:.8g}"))
        if self.family is None:
            raise ValueError(f"param={param!r}: {self.label} has no named parameters; give an index "
                             f"0..{self.p.size - 1} into its parameter vector")
        return self.family(str(param))

    def plane_index(self, plane) -> tuple[int, str]:
        """Map a coordinate name or an index to (index, name), with a clear error."""
        if isinstance(plane, str):
            if plane not in self.state_names:
                names = ", ".join(self.state_names) or "none (use an index)"
                raise ValueError(f"plane={plane!r}: must be one of {names} or an index 0..{self.n - 1}")
            return self.state_names.index(plane), plane
        if isinstance(plane, bool) or not isinstance(plane, (int, np.integer)):
            raise ValueError(f"plane={plane!r}: must be a coordinate name or an index 0..{self.n - 1}")
        k = int(plane)
        if not 0 <= k < self.n:
            raise ValueError(f"plane index {plane!r}: must be in 0..{self.n - 1}")
        name = self.state_names[k] if k < len(self.state_names) else f"z[{k}]"
        return k, name


def as_system(obj) -> System:
    """``obj`` as a :class:`System`: a System is returned as is; otherwise its
    ``as_system()`` method is called (e.g. :meth:`brakelib.Params.as_system`)."""
    if isinstance(obj, System):
        return obj
    conv = getattr(obj, "as_system", None)
    if conv is None:
        raise TypeError(f"{type(obj).__name__} is not a dynamical system: pass a brakelib.dynamics.System or an "
                        "object with an as_system() method (e.g. brakelib.Params)")
    return conv()
