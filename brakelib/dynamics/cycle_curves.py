"""Curves of cycle bifurcations in two parameters: period-doubling (PD),
fold-of-cycles (LPC) and Neimark-Sacker (NS) curves of a periodic orbit continued as
curves, with their codimension-two points.

Method (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., sec. 10.3.2;
Govaerts, *Numerical Methods for Bifurcations of Dynamical Equilibria*, 2000, ch. 9;
the PD, LPC and NS curves of MatCont). A cycle bifurcation of dx/dt = f(x; a, b) is
a zero of the system

    R(X; a, b) = 0,    g(X; a, b) = 0,

where R are the multiple-shooting equations of :mod:`brakelib.dynamics.orbits` (the
shooting points X on a Poincare section) and g Govaerts' bordered test function of
the section map's derivative M (the product of the segments' reduced maps):

    [[A, b], [c^T, 0]] [v; g] = [0; 1],   A = M + I (PD), M - I (LPC), M (.) M - I (NS),

g = 0 exactly where A is singular (a multiplier at -1, at +1, or a pair whose product
is 1: e^(+-i theta) at an NS point; M (.) M is the second compound matrix,
:func:`compound`, whose eigenvalues are the products m_i m_j), with b and c the left
and right singular vectors of A for its smallest singular value, renewed at every
point of the curve (the bordered matrix stays regular where A has a one-dimensional
kernel). Unlike det(M + I) = prod (m_i + 1), whose gradient
vanishes where a second multiplier reaches -s, g keeps a simple zero across the 1:2
resonance of a PD curve, where the double multiplier -1 is a Jordan block, so the
curve stays regular through it and the point can be located on it. The
unknowns (X, b) and the parameter a are continued by the pseudo-arclength engine of
:mod:`brakelib.dynamics.continuation` (its step control, Newton corrector and
Illinois location, as :mod:`brakelib.dynamics.hopf_curve` does), with R_X from the
monodromy, and the derivatives of g (in X, a and b) and of R (in a and b) by central
differences of flows with the monodromy (step 1e-5 of each unknown's scale).

Codimension-two points, located on the curve to ``locate_tol`` in both parameters:

- on a PD curve, ``GPD`` (generalised period doubling): the PD normal-form
  coefficient c of :func:`~brakelib.dynamics.normal_forms.orbit_normal_form`
  changes sign (super- to subcritical); ``R2`` (1:2 resonance): a second
  multiplier reaches -1 (prod over the others of (m_j + 1) changes sign);
  ``LPPD`` (fold-flip): another multiplier reaches +1 (prod (m_j - 1)); ``PDNS``
  (flip-Neimark-Sacker): two others reach a product 1 (prod over their pairs of
  (m_i m_j - 1));
- on an LPC curve, ``R1`` (1:1 resonance: a second multiplier at +1), ``LPPD``
  (another at -1) and ``LPNS`` (fold-Neimark-Sacker: two others of product 1), by
  the same products; ``CPC`` (cusp of cycles): the fold coefficient a changes sign.
  a's sign goes with the orientation of the critical eigenvector q (q -> -q turns
  u -> u + a u^2 into u -> u - a u^2), which the normal form fixes point by point
  (largest component positive) and which may flip along a curve; the curve orients q
  continuously instead: each point's q keeps the sign of the nearest point's already
  oriented one (nearest in the shooting coordinates, scaled by the orbit's extent),
  the start's keeping the normal form's, so a changes sign only where it passes
  through zero;
- on an NS curve, the strong resonances ``R1``-``R4`` (e^(i k theta) = 1, k = 1..4):
  kappa = Re(m_i + m_j) / 2 of the critical pair (cos theta) crosses 1, -1, -1/2
  or 0 (1:3 and 1:4 are tested; 1:1 and 1:2 need kappa to pass beyond +-1, onto a
  neutral-saddle stretch of the curve); ``CH`` (Chenciner, the generalised NS
  point): the NS coefficient d changes sign (super- to subcritical torus), whose
  sign, unlike the fold's a, does not depend on how the critical eigenvectors are
  oriented; ``LPNS`` and ``PDNS``: another multiplier reaches +1 or -1.

Each test is a product over the multipliers other than the critical ones, so that it
changes sign, not only touches zero, where one of them crosses +1 or -1 (MatCont's
test functions for the same points are determinants of bordered matrices with the same
zeros).

The normal-form coefficient at each point (:class:`CycleCurvePoint`) is c (PD), a
(LPC, with q oriented along the curve as above) or d (NS, its first Lyapunov
coefficient's analogue: d < 0 supercritical).

Units: the parameters in theirs, periods in the system's time unit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from brakelib.dynamics.continuation import BranchPoint, ContinuationSettings, SpecialPoint, _Engine, analyse
from brakelib.dynamics.hopf_curve import _both_ways, _check_range, _distinct, _HopfCurveProblem
from brakelib.dynamics.orbits import PeriodicOrbit, _Shooting
from brakelib.dynamics.system import as_system

__all__ = ["CYCLE_CODIM2_TYPES", "CycleCurvePoint", "CycleCodim2Point", "CycleCurve", "compound",
           "first_cycle_point", "continue_cycle_curve"]

#: The codimension-two points detected on each kind of cycle curve (module docstring).
CYCLE_CODIM2_TYPES = {
    "PD": {"GPD": "generalised period doubling", "R2": "1:2 resonance", "LPPD": "fold-flip",
           "PDNS": "flip-Neimark-Sacker"},
    "LPC": {"R1": "1:1 resonance", "LPPD": "fold-flip", "LPNS": "fold-Neimark-Sacker", "CPC": "cusp of cycles"},
    "NS": {"R1": "1:1 resonance", "R2": "1:2 resonance", "R3": "1:3 resonance", "R4": "1:4 resonance",
           "CH": "Chenciner (generalised Neimark-Sacker)", "LPNS": "fold-Neimark-Sacker",
           "PDNS": "flip-Neimark-Sacker"},
}
_FD = 1e-5  # central-difference step of g and R in a, b and X, relative to each unknown's scale


@dataclass(frozen=True)
class CycleCurvePoint:
    """One point of a :class:`CycleCurve`: the two parameters ``a`` and ``b``, the
    cycle's ``period`` (time unit of the system), its nontrivial Floquet
    ``multipliers`` (sorted by decreasing modulus), the normal-form ``coefficient``
    of the curve's bifurcation there (PD: c, LPC: a, NS: d; NaN where it could not
    be computed) and the ``orbit``."""

    a: float
    b: float
    period: float
    multipliers: np.ndarray = field(repr=False)
    coefficient: float = math.nan
    orbit: PeriodicOrbit | None = field(default=None, repr=False)

    def as_dict(self) -> dict:
        return {"a": self.a, "b": self.b, "period": self.period,
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "coefficient": self.coefficient if math.isfinite(self.coefficient) else None}


@dataclass(frozen=True)
class CycleCodim2Point:
    """A located codimension-two point of a cycle curve: ``type`` (a key of
    :data:`CYCLE_CODIM2_TYPES` for the curve's ``curve`` kind), the parameters ``a``
    and ``b``, ``accuracy`` (the final bracket, the larger of its widths in a and
    b, in their units), the cycle's ``period``, ``multipliers`` and the normal-form
    ``coefficient`` there."""

    type: str
    curve: str
    a: float
    b: float
    accuracy: float
    period: float
    multipliers: np.ndarray = field(repr=False)
    coefficient: float = math.nan

    @property
    def name(self) -> str:
        """The point's name in words (:data:`CYCLE_CODIM2_TYPES`)."""
        return CYCLE_CODIM2_TYPES[self.curve][self.type]

    def as_dict(self) -> dict:
        return {"type": self.type, "name": self.name, "a": self.a, "b": self.b, "accuracy": self.accuracy,
                "period": self.period, "coefficient": self.coefficient if math.isfinite(self.coefficient) else None}


@dataclass
class CycleCurve:
    """A curve of cycle bifurcations (``kind`` "PD", "LPC" or "NS") in the plane
    (``params[0]`` = a, ``params[1]`` = b): its ``points`` in arclength order
    (:class:`CycleCurvePoint`), the codimension-two points on it (``special``,
    :class:`CycleCodim2Point`) and why each end stopped (``stop``); ``a``, ``b``,
    ``period`` and ``coefficient`` as arrays."""

    kind: str
    params: tuple[str, str]
    points: list[CycleCurvePoint]
    special: list[CycleCodim2Point]
    stop: tuple[str, str]

    def column(self, field_name: str) -> np.ndarray:
        """One :class:`CycleCurvePoint` field over the curve, in arclength order."""
        return np.array([getattr(p, field_name) for p in self.points])

    a = property(lambda self: self.column("a"), doc="The first parameter along the curve.")
    b = property(lambda self: self.column("b"), doc="The second parameter along the curve.")
    period = property(lambda self: self.column("period"), doc="The cycle's period along the curve.")
    coefficient = property(lambda self: self.column("coefficient"), doc="The normal-form coefficient.")

    def as_dict(self) -> dict:
        return {"kind": self.kind, "params": list(self.params), "stop": list(self.stop),
                "points": [p.as_dict() for p in self.points], "special": [s.as_dict() for s in self.special]}


def compound(M) -> np.ndarray:
    """The second compound matrix M (.) M of a square matrix (its 2 x 2 minors).

    Its eigenvalues are the products m_i m_j (i < j) of pairs of eigenvalues of M
    (Govaerts 2000, sec. 4.4, the bialternate product 2 M (.) M / 2), so
    M (.) M - I is singular at a Neimark-Sacker point (m m* = 1) and at a neutral
    saddle of the map (real m_i m_j = 1).

    Parameters
    ----------
    M : array_like, shape (d, d)
        A real square matrix, d >= 2.

    Returns
    -------
    ndarray, shape (d (d - 1) / 2, d (d - 1) / 2)
        Rows and columns indexed by the pairs (p, q), p < q, in lexicographic order.

    Raises
    ------
    ValueError
        If ``M`` is not square with d >= 2.

    Examples
    --------
    >>> import numpy as np
    >>> [float(v) for v in sorted(np.linalg.eigvals(compound(np.diag([1.0, 2.0, 4.0]))).real)]
    [2.0, 4.0, 8.0]
    """
    M = np.asarray(M, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or M.shape[0] < 2:
        raise ValueError(f"M: must be a square matrix of size >= 2, got shape {M.shape}")
    pairs = [(p, q) for p in range(M.shape[0]) for q in range(p + 1, M.shape[0])]
    return np.array([[M[p, r] * M[q, s] - M[p, s] * M[q, r] for r, s in pairs] for p, q in pairs])


def _critical_pair(m: np.ndarray) -> tuple[int, int]:
    """The indices of an NS point's critical pair: the two multipliers whose product is
    closest to 1 (e^(+-i theta) on the curve)."""
    pairs = [(i, j) for i in range(m.size) for j in range(i + 1, m.size)]
    return min(pairs, key=lambda ij: abs(m[ij[0]] * m[ij[1]] - 1.0))


def _ns_resonance_tests(m: np.ndarray) -> dict[str, float]:
    """The strong resonances on an NS curve: with (m_i, m_j) the critical pair
    (:func:`_critical_pair`), kappa = Re(m_i + m_j) / 2 (cos theta;
    beyond 1 in modulus on a neutral-saddle stretch) against cos theta_k of the
    resonance k: 1:1 (1), 1:2 (-1), 1:3 (-1/2), 1:4 (0)."""
    i, j = _critical_pair(m)
    kappa = float((m[i] + m[j]).real) / 2
    return {"R1": kappa - 1.0, "R2": kappa + 1.0, "R3": kappa + 0.5, "R4": kappa}


def _others(m: np.ndarray, kind: str) -> np.ndarray:
    """The multipliers of a ``kind`` curve's point other than its critical ones: the one
    closest to -1 (PD) or +1 (LPC), the pair whose product is closest to 1 (NS)."""
    if kind == "NS":
        return np.delete(m, _critical_pair(m))
    return np.delete(m, int(np.argmin(np.abs(m - (-1.0 if kind == "PD" else 1.0)))))


def _crossing_tests(rest: np.ndarray) -> dict[str, float]:
    """Where one of the other multipliers ``rest`` reaches +1 (``fold``: prod (m_j - 1)),
    -1 (``flip``: prod (m_j + 1)), or two of them a product 1 (``ns``: prod over pairs of
    (m_i m_j - 1)): the real parts, NaN where ``rest`` has too few multipliers."""
    pairs = [rest[i] * rest[j] - 1.0 for i in range(rest.size) for j in range(i + 1, rest.size)]
    return {"fold": float(np.prod(rest - 1.0).real) if rest.size else math.nan,
            "flip": float(np.prod(rest + 1.0).real) if rest.size else math.nan,
            "ns": float(np.prod(pairs).real) if pairs else math.nan}


#: Which crossing of the other multipliers (:func:`_crossing_tests`) is which point.
_CROSSINGS = {"PD": {"R2": "flip", "LPPD": "fold", "PDNS": "ns"},
              "LPC": {"R1": "fold", "LPPD": "flip", "LPNS": "ns"},
              "NS": {"LPNS": "fold", "PDNS": "flip"}}


class _CycleCurveProblem(_HopfCurveProblem):
    """R = 0, g = 0 (module docstring) in the unknowns u = (X, b), X the free
    coordinates of the shooting points, and the engine's parameter a. The parameter
    vector at (a, b), the cache of families and the distance of two points come
    from the Hopf curve's problem."""

    rate_residual = True
    parameter_scaled = True

    def __init__(self, base, a, b, kind: str, orbit: PeriodicOrbit, settings: ContinuationSettings):
        super().__init__(base, a, b, settings.fd_step)
        self.kind = kind
        self.sh = _Shooting(self.base, orbit.index, orbit.value, orbit.direction, orbit.crossings,
                            orbit.points.shape[0], settings.orbit)
        self.atol_ref = orbit.points[0]
        self.nx = self.sh.S * (self.n - 1)
        self.xs = self.sh.scale(orbit.extremes)  # the scales of X (difference steps, arclength)
        self._coef: dict[tuple[float, float], float] = {}
        self._oriented: list[tuple[np.ndarray, np.ndarray]] = []  # (scaled X, oriented q) of LPC points
        self.borders(orbit.return_map)

    def shifted(self, M) -> np.ndarray:
        """The matrix that is singular on the curve: M + I (PD), M - I (LPC),
        M (.) M - I (NS, :func:`compound`)."""
        if self.kind == "NS":
            C2 = compound(M)
            return C2 - np.eye(C2.shape[0])
        return M + (1.0 if self.kind == "PD" else -1.0) * np.eye(M.shape[0])

    def borders(self, M):
        """Renew b and c from the singular vectors of the shifted M (module docstring)."""
        U, _, Vt = np.linalg.svd(self.shifted(M))
        self.bb, self.cc = U[:, -1].copy(), Vt[-1].copy()

    def g(self, M) -> float:
        """The bordered test function of M (module docstring)."""
        A0 = self.shifted(M)
        d = A0.shape[0]
        A = np.zeros((d + 1, d + 1))
        A[:d, :d] = A0
        A[:d, d] = self.bb
        A[d, :d] = self.cc
        return float(np.linalg.solve(A, np.eye(d + 1)[d])[d])

    def _flows(self, x, p):
        segs = self.sh.flows(x, p, monodromy=True, atol_ref=self.atol_ref)
        return segs, self.sh.residual(x, p, segs), self.g(self.sh.return_map(segs))

    def _dparam(self, x, p_of, v) -> np.ndarray:
        h = _FD * max(abs(v), 1.0)
        _, Rp, gp = self._flows(x, p_of(v + h))
        _, Rm, gm = self._flows(x, p_of(v - h))
        return np.append(Rp - Rm, gp - gm) / (2 * h)

    def evaluate(self, u, a, need_jac=True):
        nx = self.nx
        x, b = u[:nx], float(u[nx])
        p = self.p(a, b)
        segs, R, g = self._flows(x, p)
        full = np.zeros((nx + 1, nx + 1))
        full[:nx, :nx] = self.sh.jacobian(segs)
        for k in range(nx):
            e = np.zeros(nx)
            e[k] = _FD * self.xs[k]
            full[nx, k] = (self._flows(x + e, p)[2] - self._flows(x - e, p)[2]) / (2 * e[k])
        full[:, nx] = self._dparam(x, lambda v: self.p(a, v), b)
        Ja = self._dparam(x, lambda v: self.p(v, b), a)
        return np.append(R, g), full, Ja, (x, p, segs, R)

    def point(self, u, a, info) -> BranchPoint:
        x, p, segs, R = info
        o = self.sh.orbit(x, p, segs, float(np.max(np.abs(R))), (), 0)
        self.borders(o.return_map)  # at every converged point: the next corrections use them
        return BranchPoint(value=float(a), state=u.copy(), period=o.period, amplitude=o.amplitude,
                           multipliers=o.multipliers, stable=o.stable, orbit=o)

    def coefficient(self, bp: BranchPoint) -> float:
        """The normal-form coefficient c (PD), a (LPC, q oriented along the curve:
        :meth:`_orientation`) or d (NS) at a curve point, NaN where the return map is
        not smooth enough to give it (cached per point)."""
        from brakelib.dynamics.normal_forms import orbit_normal_form

        key = (float(bp.value), float(bp.state[self.nx]))
        if key not in self._coef:
            sp = SpecialPoint(self.kind, bp.value, 0.0, 0, bp.period, bp.orbit.crossings, orbit=bp.orbit)
            try:
                nf = orbit_normal_form(self.base, sp)
                c = float(nf.coefficient)
                if self.kind == "LPC":
                    c *= self._orientation(bp.state[:self.nx], nf.q)
            except (RuntimeError, ValueError, np.linalg.LinAlgError):
                c = math.nan
            if len(self._coef) > 256:
                self._coef.clear()
            self._coef[key] = c
        return self._coef[key]

    def _orientation(self, x, q) -> float:
        """+1 or -1: the sign that orients the fold's eigenvector ``q`` (in the section's
        free coordinates) like that of the nearest point oriented before, in the
        shooting coordinates ``x`` scaled by the orbit's extent (+1 for the first: the
        normal form's own orientation). The oriented q is kept for the points after."""
        xs = np.asarray(x, dtype=float) / self.xs
        sign = 1.0
        if self._oriented:
            near = min(self._oriented, key=lambda ref: float(np.linalg.norm(ref[0] - xs)))
            sign = -1.0 if float(near[1] @ q) < 0 else 1.0
        self._oriented.append((xs, sign * np.asarray(q, dtype=float)))
        return sign

    def curve_point(self, bp: BranchPoint) -> CycleCurvePoint:
        return CycleCurvePoint(bp.value, float(bp.state[self.nx]), bp.period, bp.multipliers, self.coefficient(bp),
                               bp.orbit)

    def tests(self, bp: BranchPoint) -> dict[str, float]:
        cross = _crossing_tests(_others(bp.multipliers, self.kind))
        out = {name: cross[which] for name, which in _CROSSINGS[self.kind].items()}
        if self.kind == "NS":
            out.update(_ns_resonance_tests(bp.multipliers), CH=self.coefficient(bp))
        elif self.kind == "PD":
            out["GPD"] = self.coefficient(bp)
        else:
            out["CPC"] = self.coefficient(bp)
        return out

    def gap(self, pa, pb) -> float:
        """The larger of the distances of two curve points in a and in b."""
        return max(abs(pa.value - pb.value), abs(float(pa.state[self.nx]) - float(pb.state[self.nx])))


class _CycleCurveEngine(_Engine):
    """The continuation engine with the cycle curves' codimension-two points."""

    def classify(self, name, bp, w, Js, acc, index):
        return SpecialPoint(name, bp.value, acc, index, bp.period, bp.orbit.crossings, bp.state.copy(),
                            orbit=bp.orbit)


def first_cycle_point(base, kind: str, param, lam_range, *, start: str = "hopf", at: float | None = None,
                      approach_from: float | None = None, plane="v_a") -> SpecialPoint:
    """The first ``kind`` point ("PD", "LPC" or "NS") of ``param`` in ``lam_range`` on the
    cycles of ``base``, located by a one-parameter run as
    :func:`~brakelib.dynamics.continuation.two_parameter_curve` finds it
    (:func:`~brakelib.dynamics.continuation.analyse` with no doubling followed; a
    simulated cycle, ``start`` "orbit" at ``at`` approached from ``approach_from``,
    is followed downwards too for "LPC" only): the start of :func:`continue_cycle_curve`.

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    kind : {"PD", "LPC", "NS"}
        The type of point.
    param : str or int
        The continued parameter (a name the system defines or an index).
    lam_range : (float, float)
        Its range (A < B), in its unit.
    start, at, approach_from, plane
        Which cycle is followed, and on which section (see
        :func:`~brakelib.dynamics.continuation.analyse`, whose default step control and
        location tolerances apply).

    Returns
    -------
    SpecialPoint
        The located point, with its orbit.

    Raises
    ------
    ValueError
        An unknown ``kind``, a bad range or parameter.
    RuntimeError
        No such point in the range.
    """
    if kind not in CYCLE_CODIM2_TYPES:
        raise ValueError(f"kind={kind!r}: must be one of {', '.join(CYCLE_CODIM2_TYPES)}")
    lo, hi = _check_range("lam_range", lam_range)
    res = analyse(base, param, (lo, hi), start=start, at=at, approach_from=approach_from, plane=plane,
                  max_doublings=0, downwards=kind == "LPC")
    sp = [s for s in res.special if s.type == kind]
    if not sp:
        raise RuntimeError(f"first_cycle_point: no {kind} point of {param} in [{lo:g}, {hi:g}] on the cycles "
                           f"followed from {start!r}; give another range or start")
    return sp[0]


def continue_cycle_curve(base, start: SpecialPoint, param, lam_range, param2, range2, *,
                         settings: ContinuationSettings | None = None,
                         progress: Callable[[str], None] | None = None) -> CycleCurve:
    """Continue a located PD, LPC or NS point of a cycle as a curve in (``param``,
    ``param2``), with its codimension-two points.

    The curve is followed both ways from ``start`` by pseudo-arclength continuation
    of the shooting equations and the test function (module docstring) until it
    leaves ``lam_range`` x ``range2``, stalls or stops converging; the points of
    :data:`CYCLE_CODIM2_TYPES` are located to ``settings.locate_tol`` in both
    parameters.

    Parameters
    ----------
    base : System or Params
        The system at its base parameters (``param2`` at its base value).
    start : SpecialPoint
        A located "PD", "LPC" or "NS" point with its orbit, at the base value of
        ``param2`` (:func:`first_cycle_point`, or a point of
        :func:`~brakelib.dynamics.continuation.continue_orbits`).
    param : str or int
        The first parameter a, the one ``start`` was located in.
    lam_range : (float, float)
        Its range (A < B), in its unit, containing ``start.value``.
    param2 : str or int
        The second parameter b (e.g. "theta_deg", deg).
    range2 : (float, float)
        Its range (C < D), in its unit, containing its base value.
    settings : ContinuationSettings, optional
        Step control (``ds``, ``ds_max`` in scaled arclength), Newton and location
        tolerances, and the orbits' integration.
    progress : callable, optional
        Called with a message at the start of each direction.

    Returns
    -------
    CycleCurve
        The curve's points (a, b, period, multipliers, normal-form coefficient) in
        arclength order and its codimension-two points.

    Raises
    ------
    ValueError
        A range that is not two finite values A < B or misses the start, an
        unknown parameter, the two parameters equal, or a ``start`` that is not a
        located PD, LPC or NS point with an orbit.
    RuntimeError
        The start did not converge.

    See Also
    --------
    brakelib.dynamics.continuation.two_parameter_curve : the same curve by a
        one-parameter run at each value of the outer parameter.
    brakelib.dynamics.hopf_curve.continue_hopf_curve : Hopf curves.

    Examples
    --------
    A Poincare map that flips its normal coordinate and multiplies it by e^(2 pi
    mu) has the PD curve mu = 0 (see tests/test_cycle_curves.py for such a flow).
    """
    st = settings or ContinuationSettings()
    a_lo, a_hi = _check_range("lam_range", lam_range)
    b_lo, b_hi = _check_range("range2", range2)
    if param == param2:
        raise ValueError(f"param2={param2!r}: must differ from param")
    kind = getattr(start, "type", None)
    if kind not in CYCLE_CODIM2_TYPES or getattr(start, "orbit", None) is None:
        raise ValueError(f"start: must be a located 'PD', 'LPC' or 'NS' point with its orbit, got {kind!r}")
    if not a_lo <= start.value <= a_hi:
        raise ValueError(f"lam_range={lam_range!r}: must contain the start, {start.value:g}")
    sys_ = as_system(base)
    b0 = float(sys_.vary(param2).base_value)
    if not b_lo <= b0 <= b_hi:
        raise ValueError(f"range2={range2!r}: must contain the base value of {param2!r}, {b0:g}")
    pb = _CycleCurveProblem(sys_, param, param2, kind, start.orbit, st)
    eng = _CycleCurveEngine(pb, np.append(pb.xs, b_hi - b_lo), a_hi - a_lo, st, (a_lo, a_hi))
    u0 = np.append(start.orbit.points[:, pb.sh.keep].ravel(), b0)
    _, J, Ja, _ = pb.evaluate(u0, float(start.value))
    t0 = eng.tangent(eng.scaled_jac(J, Ja, eng.row_scale(J, Ja)))
    w0 = eng.wvec(u0, float(start.value))

    points, specials, stops = _both_ways(eng, w0, t0, pb, pb.nx, kind, (float(start.value), b0),
                                         (a_lo, a_hi, b_lo, b_hi), progress, "continue_cycle_curve")

    def codim2(sp):
        cp = pb.curve_point(BranchPoint(sp.value, sp.state, sp.period, sp.orbit.amplitude, sp.orbit.multipliers,
                                        sp.orbit.stable, sp.orbit))
        return CycleCodim2Point(sp.type, kind, cp.a, cp.b, float(sp.accuracy), cp.period, cp.multipliers,
                                cp.coefficient)

    found = _distinct(specials, pb.nx, st.locate_tol, codim2)
    return CycleCurve(kind, (pb.a_name, pb.b_name), points, found, stops)
