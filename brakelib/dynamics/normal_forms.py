"""Critical normal-form coefficients of the codimension-one bifurcations of a fixed
point of a smooth map, and through the Poincare return map, of a periodic orbit.

For a fixed point x0 of x -> P(x) in R^m with Jacobian A = DP(x0), write

    P(x0 + y) = x0 + A y + 1/2 B(y, y) + 1/6 C(y, y, y) + O(|y|^4),

B and C the second and third derivatives of P at x0 (symmetric multilinear forms).
Kuznetsov, *Elements of Applied Bifurcation Theory* (3rd ed., 2004), sec. 5.4 (the
critical normal forms of maps on their centre manifold), gives the coefficients
below; for a cycle's Poincare map they are the "PRM" normal forms of BifurcationKit.jl
and MatCont (Kuznetsov, Govaerts, Doedel & Dhooge, SIAM J. Numer. Anal. 43, 2005,
use the same signs):

- fold (multiplier +1): A q = q, A^T p = p, <p, q> = 1,

      a = 1/2 <p, B(q, q)>,           normal form u -> u + a u^2 (+ beta);

  non-degenerate where a != 0. A fold has no criticality (a pair of fixed points
  meets and disappears); the sign of a goes with the orientation of q (chosen with
  its largest component positive).
- flip or period doubling (multiplier -1): A q = -q, A^T p = -p,
  <p, q> = 1,

      c = 1/6 <p, C(q, q, q)> - 1/2 <p, B(q, (A - I)^{-1} B(q, q))>,
      normal form u -> -u + c u^3 (+ beta u).

  The second iterate is u -> u - 2 c u^3: for c > 0 the fixed point is stable at
  criticality and a *stable* period-2 orbit is born where it loses stability
  (supercritical); c < 0: an unstable period-2 orbit coexists with the stable fixed
  point and shrinks onto it (subcritical). Check: f(x) = -x + a x^2 + b x^3 gives
  c = a^2 + b (Kuznetsov's Theorem 4.3 for 1-D maps: c = f_xx^2/4 + f_xxx/6; there
  f(f(x)) = x - 2 (a^2 + b) x^3 + ...), and the logistic
  map x -> 3 x (1 - x) at x0 = 2/3 gives c = 9 (supercritical). This is
  BifurcationKit.jl's and MatCont's convention (x -> -x + c x^3, c written there as
  1/6 <p*, C(q,q,q) + 3 B(q, (I - A)^{-1} B(q,q))>).
- Neimark-Sacker (multipliers e^{+-i theta}, 0 < theta < pi):
  A q = e^{i theta} q, A^T p = e^{-i theta} p, <p, q> = conj(p) . q = 1, ::

      d = 1/2 Re{ e^{-i theta} [ <p, C(q, q, conj q)>
                                 + 2 <p, B(q, (I - A)^{-1} B(q, conj q))>
                                 + <p, B(conj q, (e^{2 i theta} I - A)^{-1} B(q, q))> ] },
      normal form z -> e^{i theta} z (1 + d |z|^2) + ... (x = x0 + z q + conj(z q)).

  d < 0: a stable closed invariant curve is born (supercritical); d > 0:
  subcritical. Check: under iteration 1/|z|^2 falls by 2 d per step (the tests
  measure that drift on the delayed logistic map and compare). The formula and the normal form fail at the strong resonances
  e^{i k theta} = 1, k = 1..4 (theta = 0, pi, 2 pi / 3, pi / 2): they are flagged
  ("1:1", "1:2", "1:3", "1:4") where theta lies within ``resonance_tol`` of one.

Normalisation: |q| = 1 (Euclidean) in the map's coordinates, so a and c, d are in
the units of 1/state and 1/state^2 along that q; their signs do not depend on it
(under x = T y, with |T q_y| = s, c and d change by 1/s^2, a by 1/s).

Derivatives. B and C by central finite differences of P along real unit directions
in coordinates scaled by ``scale`` (per coordinate: the step is h * scale):
B(v, v) = (P(+h v) - 2 P(0) + P(-h v)) / h^2,
C(v, v, v) = (P(+2h v) - 2 P(+h v) + 2 P(-h v) - P(-2h v)) / (2 h^3), mixed
arguments by polarisation (B(u, w) = [B(u+w, u+w) - B(u-w, u-w)] / 4; for the
complex q = a + i b of the Neimark-Sacker point the third derivatives along a, b,
a + b, a - b). Both truncation errors are O(h^2): the coefficient is computed at 2h
and h, and the error estimate of coef(h) is |coef(h) - coef(2h)| / 3 (Richardson;
at least a quarter of |coef(2h) - coef(4h)| / 3, against a chance agreement) plus the
round-off of the map's values amplified by the differences (``map_error``
/ h^3, relative to ``scale``; for a Poincare map the integration error). h starts at
``step`` (1e-2 of the scale) and is halved while that estimate falls, and the step
with the least estimate is kept: a return map may be smooth only on a small
neighbourhood (the real brake's cycle at its Neimark-Sacker point grazes its
section ~1e-3 of its extent away, which a step of 1e-2 straddles).

:func:`orbit_normal_form` builds the return map of a located "PD", "NS" or "LPC"
point (:class:`brakelib.dynamics.continuation.SpecialPoint`) from
:func:`brakelib.dynamics.orbits.section_flow` and applies :func:`map_normal_form`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from brakelib.dynamics.orbits import OrbitSettings, reduced_map, section_flow
from brakelib.dynamics.solver import take_options
from brakelib.dynamics.system import as_system

__all__ = ["NormalForm", "map_normal_form", "orbit_normal_form", "with_normal_forms", "RESONANCES", "criticality"]

#: strong resonances of a Neimark-Sacker point: name -> theta (rad)
RESONANCES = {"1:1": 0.0, "1:2": math.pi, "1:3": 2 * math.pi / 3, "1:4": math.pi / 2}

KINDS = {"fold": ("fold", "LPC", "LP"), "flip": ("flip", "PD"), "ns": ("ns", "NS")}


@dataclass(frozen=True)
class NormalForm:
    """The critical normal form of a map's fixed point (module doc for the formulas).

    Attributes
    ----------
    kind : str
        "fold" (multiplier +1), "flip" (-1) or "ns" (e^{+-i theta}).
    coefficient : float
        a (fold), c (flip) or d (Neimark-Sacker), with |q| = 1 in the map's
        coordinates, from the difference step ``step``.
    criticality : str or None
        "supercritical" (flip: c > 0, NS: d < 0; a stable period-2 orbit or invariant
        curve is born), "subcritical" (the opposite sign), None for a fold or where
        the coefficient does not differ from 0 by more than its error estimate.
    error_estimate : float
        Estimated absolute error of ``coefficient``: Richardson's
        max(|coef(h) - coef(2h)|, |coef(2h) - coef(4h)| / 4) / 3 plus the map's
        round-off amplified by 1/h^3 (1/h^2 for a fold).
    coefficient_2h : float
        The same coefficient from twice that step.
    multiplier : complex
        The critical multiplier of A (its distance from +1, -1 or the unit circle is
        the location error of the point).
    theta : float or None
        Argument of the critical multiplier (Neimark-Sacker), in (0, pi).
    resonance : str or None
        "1:1" ... "1:4" where theta is within ``resonance_tol`` of a strong
        resonance (Neimark-Sacker), else None.
    step : float
        The difference step h (relative to ``scale``) that ``coefficient`` comes from.
    q, p : ndarray
        Critical right and adjoint eigenvectors (complex for NS), |q| = 1, <p, q> = 1.
    evaluations : int
        Number of map evaluations.
    """

    kind: str
    coefficient: float
    criticality: str | None
    error_estimate: float
    coefficient_2h: float
    multiplier: complex
    theta: float | None
    resonance: str | None
    step: float
    q: np.ndarray
    p: np.ndarray
    evaluations: int = 0

    @property
    def relative_error(self) -> float:
        """``error_estimate`` / |``coefficient``| (inf for a zero coefficient)."""
        return self.error_estimate / abs(self.coefficient) if self.coefficient else math.inf

    @property
    def degenerate(self) -> bool:
        """The coefficient does not differ from zero by more than its error estimate."""
        return not abs(self.coefficient) > self.error_estimate

    def as_dict(self) -> dict:
        return {"kind": self.kind, "coefficient": float(self.coefficient), "criticality": self.criticality,
                "error_estimate": float(self.error_estimate), "coefficient_2h": float(self.coefficient_2h),
                "multiplier": [float(np.real(self.multiplier)), float(np.imag(self.multiplier))],
                "theta": self.theta, "resonance": self.resonance, "step": self.step}


def criticality(kind: str, coefficient: float, error: float = 0.0) -> str | None:
    """The criticality of a normal form: "supercritical" or "subcritical" from the
    sign of a flip's c (> 0 supercritical) or a Neimark-Sacker d (< 0
    supercritical); None for a fold, or where |coefficient| <= error."""
    if kind == "fold" or not abs(coefficient) > error:
        return None
    if kind == "flip":
        return "supercritical" if coefficient > 0 else "subcritical"
    return "supercritical" if coefficient < 0 else "subcritical"


def _kind(kind) -> str:
    for k, names in KINDS.items():
        if kind in names:
            return k
    raise ValueError(f"kind={kind!r}: must be 'fold' ('LPC'), 'flip' ('PD') or 'ns' ('NS')")


def _resonance(theta: float, tol: float) -> str | None:
    best = min(RESONANCES.items(), key=lambda kv: abs(theta - kv[1]))
    return best[0] if abs(theta - best[1]) <= tol else None


class _Derivatives:
    """Directional derivatives of P at x0 by central differences in scaled
    coordinates (x = x0 + scale * xi), with step h in xi; each evaluation cached."""

    def __init__(self, P, x0, scale, h, cache=None):
        self.P, self.x0, self.s, self.h = P, x0, scale, h
        self.cache = {} if cache is None else cache
        self.P0 = self.G(np.zeros_like(x0), 0.0)

    def G(self, v, t):
        key = (t, v.tobytes())
        if key not in self.cache:
            y = np.asarray(self.P(self.x0 + self.s * (t * v)), dtype=float)
            if y.shape != self.x0.shape or not np.all(np.isfinite(y)):
                raise RuntimeError("the map returned a non-finite value or the wrong shape")
            self.cache[key] = (y - self.x0) / self.s
        return self.cache[key]

    def B2(self, v):
        """B(v, v) for real v (any norm: scaled to unit length for the step)."""
        n = float(np.linalg.norm(v))
        if n == 0.0:
            return np.zeros_like(self.x0)
        u, h = v / n, self.h
        return n * n * (self.G(u, h) - 2 * self.P0 + self.G(u, -h)) / (h * h)

    def C3(self, v):
        """C(v, v, v) for real v."""
        n = float(np.linalg.norm(v))
        if n == 0.0:
            return np.zeros_like(self.x0)
        u, h = v / n, self.h
        return n ** 3 * (self.G(u, 2 * h) - 2 * self.G(u, h) + 2 * self.G(u, -h) - self.G(u, -2 * h)) / (2 * h ** 3)

    def B(self, u, w):
        """B(u, w), complex arguments by bilinearity, mixed real ones by polarisation."""
        u, w = np.asarray(u), np.asarray(w)
        if np.iscomplexobj(u) or np.iscomplexobj(w):
            ur, ui, wr, wi = u.real, np.imag(u), w.real, np.imag(w)
            return (self.B(ur, wr) - self.B(ui, wi)) + 1j * (self.B(ur, wi) + self.B(ui, wr))
        nu, nw = float(np.linalg.norm(u)), float(np.linalg.norm(w))
        if nu == 0.0 or nw == 0.0:
            return np.zeros_like(self.x0)
        a, b = u / nu, w / nw
        if np.allclose(a, b, rtol=0, atol=1e-15):
            return nu * nw * self.B2(a)
        return nu * nw * (self.B2(a + b) - self.B2(a - b)) / 4


def _eig_pair(A, target):
    """Right eigenvector q of A for the eigenvalue nearest ``target`` (|q| = 1) and the
    adjoint p (A^T p = conj(lambda) p) with <p, q> = conj(p) . q = 1."""
    ev, V = np.linalg.eig(A)
    k = int(np.argmin(np.abs(ev - target)))
    lam = ev[k]
    q = V[:, k] / np.linalg.norm(V[:, k])
    evT, W = np.linalg.eig(A.T)
    j = int(np.argmin(np.abs(evT - np.conj(lam))))
    p = W[:, j]
    p = p / np.conj(np.vdot(p, q))
    return lam, q, p


def _ns_target(A) -> complex:
    ev = np.linalg.eigvals(A)
    cand = ev[ev.imag > 0]
    if cand.size == 0:
        raise ValueError("no complex pair of multipliers: not a Neimark-Sacker point")
    return complex(cand[int(np.argmin(np.abs(np.abs(cand) - 1.0)))])


def _coefficient(kind, D: _Derivatives, A, q, p, lam):
    m = A.shape[0]
    I = np.eye(m)
    if kind == "fold":
        return 0.5 * float(np.vdot(p, D.B2(q)).real)
    if kind == "flip":
        Bqq = D.B2(q)
        w = np.linalg.solve(A - I, Bqq)
        return float((np.vdot(p, D.C3(q)) / 6 - 0.5 * np.vdot(p, D.B(q, w))).real)
    a, b = q.real, q.imag
    Ta, Tb, Tp, Tm = D.C3(a), D.C3(b), D.C3(a + b), D.C3(a - b)
    Cqqqb = (2 * Ta / 3 + (Tp + Tm) / 6) + 1j * (2 * Tb / 3 + (Tp - Tm) / 6)
    Baa, Bbb = D.B2(a), D.B2(b)
    Bab = (D.B2(a + b) - D.B2(a - b)) / 4
    Bqqb = Baa + Bbb
    Bqq = Baa - Bbb + 2j * Bab
    w1 = np.linalg.solve(I - A, Bqqb)
    w2 = np.linalg.solve(lam * lam * I - A, Bqq)
    g = np.vdot(p, Cqqqb) + 2 * np.vdot(p, D.B(q, w1)) + np.vdot(p, D.B(np.conj(q), w2))
    th = float(np.angle(lam))
    return float(0.5 * (np.exp(-1j * th) * g).real)


def _linear_part(D1: "_Derivatives", jacobian, s: np.ndarray, step: float) -> np.ndarray:
    """The map's derivative at the fixed point in the scaled coordinates: given, or by
    fourth-order central differences."""
    m = s.size
    if jacobian is not None:
        A = np.asarray(jacobian, dtype=float)
        if A.shape != (m, m):
            raise ValueError(f"jacobian: must have shape ({m}, {m})")
        return A * s[None, :] / s[:, None]
    A = np.empty((m, m))
    for j in range(m):
        e = np.zeros(m)
        e[j] = 1.0
        A[:, j] = (8 * (D1.G(e, step) - D1.G(e, -step)) - (D1.G(e, 2 * step) - D1.G(e, -2 * step))) / (12 * step)
    return A


def _critical_pair(A: np.ndarray, kind):
    """The bifurcation's kind (the critical multiplier nearest 1, -1 or the unit circle
    when ``kind`` is None), its multiplier and its right and left eigenvectors q, p
    with <p, q> = 1 (real for fold and flip, q of unit norm with its largest entry > 0)."""
    if kind is None:
        ev = np.linalg.eigvals(A)
        dist = {"fold": np.min(np.abs(ev - 1.0)), "flip": np.min(np.abs(ev + 1.0)),
                "ns": np.min(np.abs(np.abs(ev[ev.imag > 1e-8]) - 1.0)) if np.any(ev.imag > 1e-8) else np.inf}
        kind = min(dist, key=dist.get)
    else:
        kind = _kind(kind)
    target = {"fold": 1.0, "flip": -1.0}.get(kind)
    if target is None:
        target = _ns_target(A)
    lam, q, p = _eig_pair(A, target)
    if kind != "ns":
        q, p = q.real.copy(), p.real.copy()
        q /= np.linalg.norm(q)
        if q[int(np.argmax(np.abs(q)))] < 0:
            q = -q
        p = p / float(p @ q)
    return kind, lam, q, p


def _richardson(kind: str, D1: "_Derivatives", A, pair, step: float, n_steps: int, noise_scale: float):
    """The coefficient at 4h, 2h, h, h/2, ... (``n_steps`` steps at most): the error
    estimate of each step from the two before (Richardson) plus the round-off
    ``noise_scale`` / h^(power + 1); stops where it converges, is limited by round-off
    or no longer improves. Returns the steps, coefficients and error estimates."""
    q, p, lam = pair
    power = 1 if kind == "fold" else 2
    hs, cs, es = [], [], []
    h = 4.0 * step
    for j in range(n_steps):
        try:
            cj = _coefficient(kind, _Derivatives(D1.P, D1.x0, D1.s, h, cache=D1.cache), A, q, p, lam)
        except RuntimeError:
            cj = math.nan  # a map evaluation failed at this step (e.g. an orbit lost its section)
        hs.append(h)
        cs.append(cj)
        if j >= 2:
            # |c(h) - c(2h)| / 3 is the O(h^2) error of c(h); a quarter of |c(2h) - c(4h)|
            # is what it should be: the larger guards against a chance agreement of c(h)
            # and c(2h) outside the asymptotic range (an h^4 term cancelling the h^2 one)
            noise = noise_scale / h ** (power + 1)
            e = max(abs(cs[-1] - cs[-2]), abs(cs[-2] - cs[-3]) / 4) / 3 + noise
            es.append(e if math.isfinite(e) else math.inf)
            b = int(np.argmin(es))
            if es[b] <= 1e-9 * abs(cs[b + 2]) or noise > 0.5 * es[b] or (b <= len(es) - 3 and es[b] < math.inf):
                break  # converged, limited by round-off from here on, or no longer improving
        h /= 2
    return hs, cs, es


#: :func:`map_normal_form`'s less-used keywords and their defaults
_MAP_NF_PLAIN = {"adaptive": True, "halvings": 10, "map_error": 0.0, "resonance_tol": 1e-2}


def map_normal_form(P: Callable[[np.ndarray], np.ndarray], x0, kind=None, *, jacobian=None, scale=None,
                    step: float = 1e-2, **options) -> NormalForm:
    """The critical normal-form coefficient of the fixed point ``x0`` of ``P``
    (Kuznetsov 2004, sec. 5.4: fold a, flip c, Neimark-Sacker d; module doc).

    Parameters
    ----------
    P : callable
        x (m,) -> P(x) (m,), smooth near ``x0`` (e.g. a Poincare return map in the
        section's free coordinates).
    x0 : array_like
        The fixed point, shape (m,).
    kind : str, optional
        "fold" (or "LPC", "LP"), "flip" (or "PD"), "ns" (or "NS"); default: from the
        critical multiplier of A nearest +1, -1 or the unit circle.
    jacobian : array_like, optional
        A = DP(x0), (m, m) (e.g. from the variational equations); default: fourth-order
        central differences of P with the step below.
    scale : float or array_like, optional
        Typical size of each coordinate near ``x0`` (default 1): difference steps are
        ``step * scale`` along each coordinate, so coordinates in different units are
        differentiated alike.
    step : float
        The first difference step h, relative to ``scale``; the coefficient is also
        computed at 2h and 4h for the error estimate. 1e-2 balances the O(h^2) truncation
        against a map error ~1e-11 (which the third differences amplify by 1/h^3).
    **options
        ``adaptive`` (default True: halve h, at most ``halvings`` times, default 10:
        down to ~1e-5, while the error estimate falls, and keep the step with the
        least: a map that is smooth only on a small neighbourhood, a cycle near
        grazing its section or a steep friction law, needs a smaller step than
        1e-2; False: h, with 2h and 4h for the estimate, only), ``halvings`` (the
        most halvings of h), ``map_error`` (absolute accuracy of P's values
        relative to ``scale``, e.g. an integrator's rtol, for the round-off part of
        ``error_estimate``; default 0), ``resonance_tol`` (angle, rad, within which
        a Neimark-Sacker theta counts as a strong resonance; default 1e-2).

    Returns
    -------
    NormalForm
        Coefficient (at the step kept), the same at twice it, the error estimate,
        criticality, the critical multiplier, theta and resonance (NS), eigenvectors.

    Raises
    ------
    ValueError
        For a bad ``kind``, shapes, or no complex pair at a Neimark-Sacker point.
    TypeError
        An unknown keyword.
    RuntimeError
        Where P fails or returns non-finite values.
    """
    _, kw = take_options("map_normal_form", options, plain=_MAP_NF_PLAIN, solver_fields=())
    adaptive, halvings, map_error, resonance_tol = kw["adaptive"], kw["halvings"], kw["map_error"], kw["resonance_tol"]
    x0 = np.asarray(x0, dtype=float).ravel()
    m = x0.size
    s = np.ones(m) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (m,)).copy()
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise ValueError(f"scale={scale!r}: must be > 0")
    if not (isinstance(step, (int, float)) and 0 < step < 1):
        raise ValueError(f"step={step!r}: must lie in (0, 1)")
    D1 = _Derivatives(P, x0, s, float(step))
    A = _linear_part(D1, jacobian, s, float(step))
    kind, lam, q, p = _critical_pair(A, kind)
    power = 1 if kind == "fold" else 2
    hs, cs, es = _richardson(kind, D1, A, (q, p, lam), float(step), int(halvings) + 3 if adaptive else 3,
                             float(np.linalg.norm(p)) * map_error)
    if not es or not math.isfinite(min(es)):
        raise RuntimeError("normal form: the map could not be differenced at any step "
                           f"from {step:g} down to {hs[-1]:g} (a failed or discontinuous map)")
    b = int(np.argmin(es))
    step = hs[b + 2]
    # back to the map's own coordinates: x - x0 = s * (u q_xi) = u |s q_xi| q_x
    sq = float(np.linalg.norm(s * q))
    err = es[b] / sq ** power
    c, c2 = cs[b + 2] / sq ** power, cs[b + 1] / sq ** power
    q_x = s * q / sq
    p_x = p / s * sq
    theta = float(np.angle(lam)) if kind == "ns" else None
    res = _resonance(theta, resonance_tol) if kind == "ns" else None
    return NormalForm(kind=kind, coefficient=c, criticality=criticality(kind, c, err), error_estimate=err,
                      coefficient_2h=c2, multiplier=complex(lam), theta=theta, resonance=res, step=float(step),
                      q=q_x, p=p_x, evaluations=len(D1.cache))


def orbit_normal_form(system, point, *, settings: OrbitSettings | None = None, step: float = 1e-2,
                      resonance_tol: float = 1e-2, adaptive: bool = True) -> NormalForm:
    """The normal-form coefficient of a located cycle bifurcation: ``point`` a
    :class:`~brakelib.dynamics.continuation.SpecialPoint` of type "PD" (flip), "NS"
    or "LPC" (fold) with its ``orbit``, on the flow of ``system``.

    The map is the orbit's return map in the free coordinates of its section
    (z[orbit.index] = orbit.value, crossed in orbit.direction, orbit.crossings
    crossings: :func:`~brakelib.dynamics.orbits.section_flow`, as the shooting
    equations and :func:`~brakelib.dynamics.orbits.reduced_map` define it), at the
    point's parameter vector (``orbit.parameters``), from the orbit's first shooting
    point; its Jacobian is the reduced monodromy there. B and C come from central
    differences of that map with steps ``step`` times the orbit's extent in each
    coordinate, halved while that improves the estimate (:func:`map_normal_form`):
    third differences amplify the integration error by 1/step^3, so the flows are
    integrated at a tight tolerance (``settings``, default DOPRI5 at rtol 1e-11, the
    orbits' default), which keeps that part of the error near 1e-5 of the coefficient
    at step 1e-2; ``error_estimate`` reports it with the truncation error (Richardson,
    steps h, 2h, 4h). A perturbed orbit whose return time jumps by a quarter of the
    time between crossings has met the section at another crossing (a grazing
    orbit): that step is discarded and a smaller one taken.

    Parameters
    ----------
    system : System or model with ``as_system()``
        The flow (its rhs; the parameters are the orbit's).
    point : SpecialPoint
        A located "PD", "NS" or "LPC" point (``point.orbit`` set).
    settings : OrbitSettings, optional
        Integration of the return map (default ``OrbitSettings(rtol=1e-11)``).
    step, resonance_tol, adaptive
        As in :func:`map_normal_form`.

    Returns
    -------
    NormalForm
        "flip" (c > 0 supercritical, c < 0 subcritical), "ns" (d < 0 supercritical;
        resonances flagged) or "fold"; the coefficients in the section's coordinates
        (state units) with |q| = 1 there.

    Raises
    ------
    ValueError
        For a point of another type or without an orbit.
    RuntimeError
        Where no step gives a smooth return map (every perturbed flow failed or
        returned at another crossing).

    Examples
    --------
    The brake's small cycle at its period doubling (located with
    ``ContinuationSettings(normal_forms=True)``, which sets ``point.normal_form``
    by this function) has c = -6.76 +- 0.004: subcritical.
    """
    kind = _kind(getattr(point, "type", None))
    o = getattr(point, "orbit", None)
    if o is None:
        raise ValueError("the special point carries no periodic orbit")
    sys_ = as_system(system)
    st = settings or OrbitSettings(rtol=1e-11)
    p = np.asarray(o.parameters if o.parameters is not None else sys_.p, dtype=float)
    k = int(o.index)
    keep = [i for i in range(sys_.n) if i != k]
    x_full = np.array(o.points[0], dtype=float)
    x_full[k] = o.value

    def full(x):
        y = x_full.copy()
        y[keep] = x
        return y

    seg = section_flow(sys_, x_full, k, o.value, o.direction, o.crossings, monodromy=True, settings=st, p=p,
                       atol_ref=x_full)

    def P(x):
        s_ = section_flow(sys_, full(x), k, o.value, o.direction, o.crossings, monodromy=False, settings=st,
                          p=p, atol_ref=x_full)
        if abs(s_.time - seg.time) > 0.25 * seg.time / o.crossings:
            # a crossing appeared or vanished (the perturbed orbit grazes the section): not this map
            raise RuntimeError("the perturbed orbit returns to the section at another crossing")
        return s_.end[keep]

    A = reduced_map(seg, k)
    span = (o.extremes[1] - o.extremes[0])[keep]
    span = np.where(span > 0, span, np.maximum(np.abs(x_full[keep]), 1e-300))
    # the integration error, relative to the extent (rtol of the larger of |x| and the extent)
    map_error = st.rtol * float(np.max(np.maximum(np.abs(x_full[keep]), span) / span))
    return map_normal_form(P, x_full[keep], kind, jacobian=A, scale=span, step=step, map_error=map_error,
                           resonance_tol=resonance_tol, adaptive=adaptive)


def with_normal_forms(system, points, **kwargs) -> list:
    """Special points with their normal forms: what
    ``ContinuationSettings(normal_forms=True)`` does during the continuation, after it.

    Parameters
    ----------
    system : System or model with ``as_system()``
        The flow the points were located on.
    points : iterable of SpecialPoint
        E.g. ``Branch.special`` or ``ContinuationResult.special``.
    **kwargs
        Passed to :func:`orbit_normal_form` (``settings``, ``step``, ...).

    Returns
    -------
    list of SpecialPoint
        The points, each "LPC", "PD" and "NS" point that carries an orbit and no
        normal form yet replaced by a copy with ``normal_form`` set (None where
        :func:`orbit_normal_form` fails); other points as they are.
    """
    from dataclasses import replace

    out = []
    for sp in points:
        if getattr(sp, "type", None) in ("LPC", "PD", "NS") and getattr(sp, "orbit", None) is not None \
                and getattr(sp, "normal_form", None) is None:
            try:
                nf = orbit_normal_form(system, sp, **kwargs)
            except (RuntimeError, ValueError, np.linalg.LinAlgError):
                nf = None
            sp = replace(sp, normal_form=nf)
        out.append(sp)
    return out
