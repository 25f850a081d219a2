"""Hopf curves continued as curves in two parameters, and the codimension-two points on
them: Bogdanov-Takens, Bautin (generalised Hopf), zero-Hopf and double Hopf.

Method (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., sec. 10.2.2 and
10.3; the "H" curves of MatCont). A Hopf point of dx/dt = f(x; a, b) is a zero of the
minimally augmented system

    f(x; a, b) = 0,    g(x; a, b) = det(2 J(x; a, b) (.) I) = prod_(i<j) (l_i + l_j) = 0,

where ``2 J (.) I`` is the bialternate product of the Jacobian with the identity
(:func:`bialternate`, dimension n (n - 1) / 2), whose eigenvalues are the sums
l_i + l_j of pairs of eigenvalues of J: it is singular exactly when a pair sums to
zero, at a Hopf point (+-i omega) or at a neutral saddle (+-k). g is a polynomial in
the entries of J, so the curve is smooth through a Bogdanov-Takens point, where the
Hopf curve turns into a neutral-saddle curve. The unknowns (x, b) and the parameter
a are continued by the pseudo-arclength engine of
:mod:`brakelib.dynamics.continuation` (its step control, Newton corrector and
Illinois location), with f_x analytical and the derivatives of g and of f in the
parameters by central differences.

Codimension-two points are zeros of test functions evaluated at every curve point
from the eigenvalues l of J, the critical pair being the pair (i, j) with the smallest
|l_i + l_j| (Kuznetsov sec. 10.3.1):

- ``BT`` Bogdanov-Takens: kappa = l_i l_j (= omega^2 on a Hopf curve, -k^2 on a neutral
  saddle curve) changes sign;
- ``GH`` Bautin (generalised Hopf): the first Lyapunov coefficient l1
  (:func:`~brakelib.dynamics.continuation.first_lyapunov_coefficient`) changes sign:
  the Hopf point turns from super- to subcritical and a fold-of-cycles curve starts;
- ``ZH`` zero-Hopf (fold-Hopf): the product of the other n - 2 eigenvalues changes sign
  (a real eigenvalue crosses zero: the curve meets a fold curve);
- ``HH`` double Hopf: the product of the other pair sums changes sign (a second pair
  crosses the imaginary axis).

GH, ZH and HH are tested only where kappa > 0 (a Hopf point, not a neutral saddle).
Each is located on the curve to ``locate_tol`` in both parameters.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, ClassVar

import numpy as np

from brakelib.dynamics.continuation import BranchPoint, ContinuationSettings, SpecialPoint, _Engine, \
    _state_scale, continue_equilibria, family, first_lyapunov_coefficient
from brakelib.dynamics.system import as_system

__all__ = ["bialternate", "CurvePoint", "Codim2Point", "HopfCurve", "continue_hopf_curve", "CODIM2_TYPES"]

#: The codimension-two points detected on a Hopf curve (module docstring).
CODIM2_TYPES = {"BT": "Bogdanov-Takens", "GH": "Bautin (generalised Hopf)", "ZH": "zero-Hopf (fold-Hopf)",
                "HH": "double Hopf"}


def bialternate(A) -> np.ndarray:
    """The bialternate product 2A (.) I of an n x n matrix with the identity.

    Its n (n - 1) / 2 eigenvalues are the sums l_i + l_j (i < j) of pairs of
    eigenvalues of A (Govaerts, *Numerical Methods for Bifurcations of Dynamical
    Equilibria*, 2000, sec. 4.4; Kuznetsov 2004, sec. 10.2.2), so its determinant
    vanishes at a Hopf point and at a neutral saddle.

    Parameters
    ----------
    A : array_like, shape (n, n)
        A real square matrix, n >= 2.

    Returns
    -------
    ndarray, shape (n (n - 1) / 2, n (n - 1) / 2)
        Rows and columns indexed by the pairs (p, q), p > q, in lexicographic order.

    Raises
    ------
    ValueError
        If ``A`` is not square with n >= 2.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.diag([1.0, 2.0, 4.0])
    >>> [float(v) for v in sorted(np.linalg.eigvals(bialternate(A)).real)]
    [3.0, 5.0, 6.0]
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] < 2:
        raise ValueError(f"A: must be a square matrix of size >= 2, got shape {A.shape}")
    n = A.shape[0]
    pairs = [(p, q) for p in range(1, n) for q in range(p)]
    m = len(pairs)
    B = np.zeros((m, m))
    for i, (p, q) in enumerate(pairs):
        for j, (r, s) in enumerate(pairs):
            if r == q:
                B[i, j] = -A[p, s]
            elif r != p and s == q:
                B[i, j] = A[p, r]
            elif r == p and s == q:
                B[i, j] = A[p, p] + A[q, q]
            elif r == p and s != q:
                B[i, j] = A[q, s]
            elif s == p:
                B[i, j] = -A[q, r]
    return B


@dataclass(frozen=True)
class CurvePoint:
    """One point of a :class:`HopfCurve`: the two parameter values ``a`` and ``b``,
    the equilibrium ``state``, ``kappa`` (omega^2 of the critical pair; < 0 on a
    neutral-saddle stretch), ``omega`` (sqrt(kappa), NaN where kappa <= 0), the first
    Lyapunov coefficient ``l1`` (NaN where kappa <= 0) and the ``eigenvalues`` of
    the Jacobian (sorted by decreasing real part)."""

    a: float
    b: float
    state: np.ndarray
    kappa: float
    omega: float
    l1: float
    eigenvalues: np.ndarray = field(repr=False)

    @property
    def hopf(self) -> bool:
        """True on a Hopf point (kappa > 0), False on a neutral saddle."""
        return self.kappa > 0

    def as_dict(self) -> dict:
        return {"a": self.a, "b": self.b, "kappa": self.kappa,
                "omega": self.omega if math.isfinite(self.omega) else None,
                "l1": self.l1 if math.isfinite(self.l1) else None,
                "criticality": None if not math.isfinite(self.l1) else
                ("supercritical" if self.l1 < 0 else "subcritical")}


@dataclass(frozen=True)
class Codim2Point:
    """A located codimension-two point: ``type`` (a key of :data:`CODIM2_TYPES`), the
    parameters ``a`` and ``b``, ``accuracy`` (the final bracket, the larger of its
    widths in a and in b, in their units), the equilibrium ``state``, ``kappa`` and
    ``l1`` there (as in :class:`CurvePoint`)."""

    type: str
    a: float
    b: float
    accuracy: float
    state: np.ndarray = field(repr=False)
    kappa: float = math.nan
    l1: float = math.nan

    @property
    def name(self) -> str:
        """The point's name in words (:data:`CODIM2_TYPES`)."""
        return CODIM2_TYPES[self.type]

    def as_dict(self) -> dict:
        return {"type": self.type, "name": self.name, "a": self.a, "b": self.b, "accuracy": self.accuracy,
                "kappa": self.kappa, "l1": self.l1 if math.isfinite(self.l1) else None}


@dataclass
class HopfCurve:
    """A Hopf curve in the plane (``params[0]`` = a, ``params[1]`` = b): its
    ``points`` in arclength order (:class:`CurvePoint`), the codimension-two points
    found on it (``special``, :class:`Codim2Point`) and why each end stopped
    (``stop``: "end of range", "max_points", "no convergence", "stalled"); ``a``,
    ``b``, ``omega``, ``l1`` as arrays; ``kind`` "HB", as a
    :class:`~brakelib.dynamics.cycle_curves.CycleCurve` names its own."""

    kind: ClassVar[str] = "HB"
    params: tuple[str, str]
    points: list[CurvePoint]
    special: list[Codim2Point]
    stop: tuple[str, str]

    def column(self, field_name: str) -> np.ndarray:
        """One :class:`CurvePoint` field over the curve, in arclength order."""
        return np.array([getattr(p, field_name) for p in self.points])

    a = property(lambda self: self.column("a"), doc="The first parameter along the curve.")
    b = property(lambda self: self.column("b"), doc="The second parameter along the curve.")
    omega = property(lambda self: self.column("omega"), doc="The Hopf frequency (NaN on neutral saddles).")
    l1 = property(lambda self: self.column("l1"), doc="The first Lyapunov coefficient (NaN on neutral saddles).")

    def as_dict(self) -> dict:
        return {"params": list(self.params), "stop": list(self.stop), "points": [p.as_dict() for p in self.points],
                "special": [s.as_dict() for s in self.special]}


def _critical(ev: np.ndarray) -> tuple[int, int]:
    """The pair (i, j) of eigenvalues whose sum is closest to zero."""
    n = ev.size
    best, pair = math.inf, (0, 1)
    for i in range(n):
        for j in range(i + 1, n):
            s = abs(ev[i] + ev[j])
            if s < best:
                best, pair = s, (i, j)
    return pair


class _HopfCurveProblem:
    """The minimally augmented Hopf system in the unknowns u = (x, b) and the engine's
    parameter a (module docstring)."""

    rate_residual = True
    parameter_scaled = True

    def __init__(self, base, a, b, fd_step: float):
        self.base = as_system(base)
        self.a, self.b = a, b
        self.a_name, self.b_name = self.base.vary(a).name, self.base.vary(b).name
        self.n = self.base.n
        self.fl = fd_step
        self.x_scale = 1.0  # the state's scale for finite differences (set from the start point)
        self._cache: dict[float, object] = {}

    def system(self, a: float, b: float):
        """The system at (a, b): b set on the member at a (b is the inner family)."""
        fam_a = self._cache.get(a)
        if fam_a is None:
            fam_a = family(self.base.vary(self.a).system_at(a), self.b)
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[a] = fam_a
        return fam_a

    def p(self, a: float, b: float) -> np.ndarray:
        return self.system(a, b).p_at(b)

    def _jac(self, x, p) -> np.ndarray:
        J = np.empty((self.n, self.n))
        self.base.jac(np.ascontiguousarray(x, dtype=float), p, J)
        return J

    def _rhs(self, x, p) -> np.ndarray:
        R = np.empty(self.n)
        self.base.rhs(np.ascontiguousarray(x, dtype=float), p, R)
        return R

    def _g(self, x, p) -> float:
        return float(np.linalg.det(bialternate(self._jac(x, p))))

    def evaluate(self, u, a, need_jac=True):
        n = self.n
        x, b = u[:n], float(u[n])
        p = self.p(a, b)
        J = self._jac(x, p)
        R = np.append(self._rhs(x, p), self._g(x, p))
        full = np.zeros((n + 1, n + 1))
        full[:n, :n] = J
        hx = self.fl * self.x_scale
        for k in range(n):
            e = np.zeros(n)
            e[k] = hx
            full[n, k] = (self._g(x + e, p) - self._g(x - e, p)) / (2 * hx)
        hb = self.fl * max(abs(b), 1.0)
        pb, pm = self.p(a, b + hb), self.p(a, b - hb)
        full[:n, n] = (self._rhs(x, pb) - self._rhs(x, pm)) / (2 * hb)
        full[n, n] = (self._g(x, pb) - self._g(x, pm)) / (2 * hb)
        ha = self.fl * max(abs(a), 1.0)
        pa, qa = self.p(a + ha, b), self.p(a - ha, b)
        Ja = np.append(self._rhs(x, pa) - self._rhs(x, qa), self._g(x, pa) - self._g(x, qa)) / (2 * ha)
        return R, full, Ja, (J, p)

    def at(self, u, a) -> BranchPoint:
        """The curve's point at the unknowns u = (x, b) and a."""
        return self.point(u, a, (self._jac(u[:self.n], self.p(a, float(u[self.n]))), None))

    def point(self, u, a, info) -> BranchPoint:
        J, _ = info
        ev = np.linalg.eigvals(J)
        ev = ev[np.argsort(-ev.real)]
        return BranchPoint(value=float(a), state=u.copy(), period=math.nan, amplitude=np.zeros(self.n),
                           multipliers=ev, stable=bool(np.all(ev.real < 0)))

    def curve_point(self, bp: BranchPoint) -> CurvePoint:
        ev = bp.multipliers
        i, j = _critical(ev)
        kappa = float((ev[i] * ev[j]).real)
        x, b = bp.state[:self.n], float(bp.state[self.n])
        l1 = math.nan
        if kappa > 0:
            try:
                l1 = first_lyapunov_coefficient(self.system(bp.value, b).at(b), x)
            except ValueError:
                l1 = math.nan
        return CurvePoint(bp.value, b, x.copy(), kappa, math.sqrt(kappa) if kappa > 0 else math.nan, l1, ev)

    def tests(self, bp: BranchPoint) -> dict[str, float]:
        ev = bp.multipliers
        i, j = _critical(ev)
        kappa = float((ev[i] * ev[j]).real)
        out = {"BT": kappa, "GH": math.nan, "ZH": math.nan, "HH": math.nan}
        if kappa > 0:
            others = np.delete(ev, [i, j])
            out["ZH"] = float(np.prod(others).real) if others.size else math.nan
            hh = 1.0 + 0j
            for k in range(ev.size):
                for m in range(k + 1, ev.size):
                    if (k, m) != (i, j):
                        hh *= ev[k] + ev[m]
            out["HH"] = float(hh.real) if others.size >= 2 else math.nan
            out["GH"] = self.curve_point(bp).l1
        return out

    def gap(self, pa, pb) -> float:
        """The distance of two curve points (``value`` = a, ``state`` = (x, b)): the larger
        of the distances in a and in b."""
        return max(abs(pa.value - pb.value), abs(float(pa.state[self.n]) - float(pb.state[self.n])))


class _CurveEngine(_Engine):
    """The continuation engine with codimension-two points in place of HB/LP."""

    def classify(self, name, bp, w, Js, acc, index):
        cp = self.pb.curve_point(bp)
        if name in ("GH", "ZH", "HH") and not cp.kappa > 0:
            return None
        if name == "GH":
            others = np.delete(cp.eigenvalues, _critical(cp.eigenvalues))
            if others.size and np.min(np.abs(others)) < 1e-6 * np.max(np.abs(cp.eigenvalues)):
                return None  # l1 has a pole, not a zero, at a zero-Hopf point (A^-1 B(q, q*) in eq. 3.20)
        return SpecialPoint(name, bp.value, acc, index, math.nan, 0, bp.state.copy())


def _start(base, a_name, a_range, b_name, start) -> tuple[float, float, np.ndarray]:
    """(a, b, x) of the first Hopf point: the given HB SpecialPoint, else the first HB
    of a in ``a_range`` at the base value of b."""
    sys_ = as_system(base)
    b0 = float(sys_.vary(b_name).base_value)
    if start is None:
        eq = continue_equilibria(sys_, a_name, a_range)
        hb = [s for s in eq.special if s.type == "HB"]
        if not hb:
            raise RuntimeError(f"continue_hopf_curve: no Hopf point of {a_name} in [{a_range[0]:g}, {a_range[1]:g}] "
                               f"at {b_name} = {b0:g}; give another range or start=")
        start = hb[0]
    if isinstance(start, SpecialPoint):
        if start.type != "HB" or start.state is None:
            raise ValueError(f"start: must be a located Hopf point (type 'HB'), got {start.type!r}")
        return float(start.value), b0, np.asarray(start.state, dtype=float)
    raise ValueError("start: must be None or a SpecialPoint of type 'HB' (from continue_equilibria)")


def _check_range(name, r) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in r)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={r!r}: must be two finite values A < B") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"{name}={r!r}: must be two finite values A < B")
    return lo, hi


def _both_ways(eng, w0, t0, pb, b_index: int, name: str, start, box, progress, caller: str):
    """Follow a curve in two parameters from ``w0`` along ``t0`` and ``-t0`` until it
    leaves ``box`` = (a_lo, a_hi, b_lo, b_hi) (b is entry ``b_index`` of the state):
    the curve's points (``pb.curve_point``) in arclength order, the special points found
    (both directions, unlocated duplicates included) and why each end stopped
    (backward, forward). Linear algebra that fails (scales out of floating-point range,
    e.g. an absurd range) is a RuntimeError naming the ranges and the start."""
    a_lo, a_hi, b_lo, b_hi = box

    def outside(bp, special):
        return not b_lo <= float(bp.state[b_index]) <= b_hi

    halves, stops, specials = [], [], []
    for sign in (1.0, -1.0):
        if progress:
            progress(f"{name} curve in ({pb.a_name}, {pb.b_name}) from ({start[0]:.6g}, {start[1]:.6g}), "
                     f"direction {sign:+.0f}")
        try:
            pts, special, stop, _, _ = eng.run(w0, sign * t0, f"{name.lower()} curve", 0, stop_test=outside)
        except np.linalg.LinAlgError as e:
            raise RuntimeError(f"{caller}: the continuation's linear algebra failed ({e}) from "
                               f"({start[0]:g}, {start[1]:g}) with lam_range=({a_lo:g}, {a_hi:g}), range2=({b_lo:g}, "
                               f"{b_hi:g}); give ranges of the size of the curve") from None
        halves.append([pb.curve_point(bp) for bp in pts])
        stops.append("end of range" if stop == "stop test" else stop)
        specials.extend(special)
    return halves[1][::-1] + halves[0][1:], specials, (stops[1], stops[0])


def _distinct(specials, b_index: int, locate_tol: float, build) -> list:
    """``build(sp)`` for each special point of ``specials`` that is not the same point as
    one already kept (the same type within 10 ``locate_tol`` or twice its accuracy in
    both parameters: found from both directions)."""
    found = []
    for sp in specials:
        b = float(sp.state[b_index])
        if any(f.type == sp.type and max(abs(f.a - sp.value), abs(f.b - b)) <= max(10 * locate_tol, 2 * f.accuracy)
               for f in found):
            continue
        found.append(build(sp))
    return found


def continue_hopf_curve(base, param, lam_range, param2, range2, *, start: SpecialPoint | None = None,
                        settings: ContinuationSettings | None = None,
                        progress: Callable[[str], None] | None = None) -> HopfCurve:
    """Continue a Hopf point of ``base`` as a curve in (``param``, ``param2``), with its
    Bogdanov-Takens, Bautin, zero-Hopf and double-Hopf points.

    The curve is followed both ways from its start point by pseudo-arclength
    continuation of the minimally augmented system (module docstring) until it leaves
    ``lam_range`` x ``range2``, stalls or stops converging; codimension-two points are
    located to ``settings.locate_tol`` in both parameters.

    Parameters
    ----------
    base : System or Params
        The system at its base parameters.
    param : str or int
        The first parameter a (e.g. "mu_s"): a name the system defines or an index
        into its parameter vector.
    lam_range : (float, float)
        Its range (A < B), in its unit.
    param2 : str or int
        The second parameter b (e.g. "theta_deg", deg, or "p", psi).
    range2 : (float, float)
        Its range (C < D), in its unit; its base value is the start's.
    start : SpecialPoint, optional
        A located Hopf point at the base value of ``param2`` (from
        :func:`~brakelib.dynamics.continuation.continue_equilibria`); default: the
        first Hopf point of ``param`` in ``lam_range`` there.
    settings : ContinuationSettings, optional
        Step control (``ds``, ``ds_max`` as fractions of the scaled arclength),
        Newton and location tolerances.
    progress : callable, optional
        Called with a message at the start of each direction.

    Returns
    -------
    HopfCurve
        The curve's points (a, b, state, omega, l1) in arclength order and its
        codimension-two points.

    Raises
    ------
    ValueError
        A range that is not two finite values A < B, an unknown parameter, the two
        parameters equal, or a ``start`` that is not a Hopf point.
    RuntimeError
        No Hopf point to start from, or the start did not converge.

    See Also
    --------
    brakelib.dynamics.continuation.two_parameter_curve : the same curve by a
        one-parameter continuation at each value of the outer parameter.
    bialternate : the matrix whose determinant defines the curve.

    Examples
    --------
    The Bogdanov-Takens normal form x' = y, y' = b1 + b2 x + x^2 - x y has the Hopf
    curve b1 = 0, b2 < 0, ending at the Bogdanov-Takens point (0, 0):

    >>> from brakelib.dynamics import systems
    >>> bt = systems.bogdanov_takens(b1=-0.5, b2=-1.0)
    >>> curve = continue_hopf_curve(bt, 0, (-1.0, 1.0), 1, (-1.0, 0.5))
    >>> [(s.type, round(s.a, 6) + 0.0, round(s.b, 6) + 0.0) for s in curve.special]
    [('BT', 0.0, 0.0)]
    """
    st = settings or ContinuationSettings()
    a_lo, a_hi = _check_range("lam_range", lam_range)
    b_lo, b_hi = _check_range("range2", range2)
    if param == param2:
        raise ValueError(f"param2={param2!r}: must differ from param")
    sys_ = as_system(base)
    b0 = float(sys_.vary(param2).base_value)
    if not b_lo <= b0 <= b_hi:
        raise ValueError(f"range2={range2!r}: must contain the base value of {param2!r}, {b0:g}")
    a0, b0, x0 = _start(sys_, param, (a_lo, a_hi), param2, start)
    pb = _HopfCurveProblem(sys_, param, param2, st.fd_step)
    scale = max(float(np.max(np.abs(x0))), 1e-300) if np.any(x0) else (sys_.scale or 1.0)
    pb.x_scale = scale
    su = np.append(_state_scale(x0, 1e-3 * scale), b_hi - b_lo)
    eng = _CurveEngine(pb, su, a_hi - a_lo, st, (a_lo, a_hi))
    w0 = eng.wvec(np.append(x0, b0), a0)
    R, J, Ja, _ = pb.evaluate(np.append(x0, b0), a0)
    t0 = eng.tangent(eng.scaled_jac(J, Ja, eng.row_scale(J, Ja)))

    points, specials, stops = _both_ways(eng, w0, t0, pb, pb.n, "Hopf", (a0, b0), (a_lo, a_hi, b_lo, b_hi), progress,
                                         "continue_hopf_curve")

    def codim2(sp):
        cp = pb.curve_point(pb.at(sp.state, sp.value))
        return Codim2Point(sp.type, cp.a, cp.b, float(sp.accuracy), cp.state, cp.kappa, cp.l1)

    found = _distinct(specials, pb.n, st.locate_tol, codim2)
    return HopfCurve((pb.a_name, pb.b_name), points, found, stops)
