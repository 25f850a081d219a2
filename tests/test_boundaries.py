"""Boundaries from continued curves (brakelib.dynamics.boundaries): Feigenbaum's
extrapolation exact on a geometric cascade, and crossings of two curves where they are
known in closed form."""
from types import SimpleNamespace

import numpy as np
import pytest

from brakelib.dynamics.boundaries import cascade_accumulation, curve_crossings, pieces, value_at
from brakelib.dynamics.continuation import FEIGENBAUM_DELTA, feigenbaum_ratios

D = FEIGENBAUM_DELTA


def _curve(b, a, points=None):
    return SimpleNamespace(b=np.asarray(b, float), a=np.asarray(a, float), points=points)


def test_a_geometric_cascade_is_extrapolated_exactly_at_every_b():
    # mu_k(b) = A(b) - C(b) delta^-k: the accumulation A(b) from any two successive curves
    b = np.linspace(17.0, 25.0, 33)
    A, C = 0.8 + 0.002 * (b - 21.0) ** 2, 0.3 + 0.01 * b
    curves = [_curve(b, A - C * D ** -k) for k in (1, 2, 3)]
    grid = np.linspace(17.5, 24.5, 15)
    acc = cascade_accumulation(curves, grid)
    # the curves are interpolated linearly: exact up to A's curvature between their points
    np.testing.assert_allclose(acc.a, 0.8 + 0.002 * (grid - 21.0) ** 2, atol=2e-5)
    np.testing.assert_allclose(cascade_accumulation(curves[:2], b).a, A, rtol=1e-12)
    assert acc.delta == D and np.all(acc.last > acc.previous)


def test_the_logistic_maps_doublings_extrapolate_to_its_accumulation_point():
    # r_k of the logistic map (Feigenbaum 1978), accumulation r_inf = 3.5699456...
    r = [3.0, 3.449490, 3.544090, 3.564407, 3.568759, 3.569692]
    assert feigenbaum_ratios(r)[-1] == pytest.approx(D, rel=0.01)
    acc = cascade_accumulation([_curve([0, 1], [r[-2]] * 2), _curve([0, 1], [r[-1]] * 2)], [0.5])
    assert acc.a[0] == pytest.approx(3.5699456, abs=2e-6)


def test_crossings_of_two_curves_where_they_are_known():
    b = np.geomspace(2.5, 40.0, 60)
    pts = [SimpleNamespace(b=x) for x in b]
    ns = _curve(b, 0.5 - 0.1 * np.log(b / 10.0), pts)  # crosses a = 0.5 at b = 10
    hopf = _curve(b[::-1], 0.5 + 0 * b)  # another order along its arclength
    (x,) = curve_crossings(ns, hopf)
    bx, ax, near = x.b, x.a, x.point
    assert x.below_after  # the falling curve is below beyond the crossing
    # to the linear interpolation of the curve between its points (5% apart in b)
    assert bx == pytest.approx(10.0, rel=1e-3) and ax == pytest.approx(0.5, abs=1e-5)
    assert near is pts[int(np.argmin(np.abs(b - 10.0)))]
    assert curve_crossings(ns, _curve(b, 2.0 + 0 * b)) == []
    assert curve_crossings(ns, _curve([50.0, 60.0], [0.5, 0.5])) == []  # no common range


def test_bad_inputs_are_refused_naming_them():
    b = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ValueError, match="at least two"):
        cascade_accumulation([_curve(b, b)], b)
    with pytest.raises(ValueError, match="delta"):
        cascade_accumulation([_curve(b, b), _curve(b, b)], b, delta=1.0)
    turning = _curve([0.0, 1.0, 0.5], [0.0, 0.1, 0.2])
    with pytest.raises(ValueError, match="single-valued"):
        cascade_accumulation([turning, turning], b)
    with pytest.raises(ValueError, match="n_grid"):
        curve_crossings(_curve(b, b), _curve(b, b), n_grid=3)


def test_the_fundamental_models_chaos_boundary_follows_its_cascade():
    """The large cycle's first two period doublings continued over theta pass through the
    doublings a one-parameter cascade locates at the base angle, and the accumulation curve
    there is Feigenbaum's extrapolation of those two points."""
    import brakelib
    from brakelib.dynamics.boundaries import chaos_boundary, value_at
    from brakelib.dynamics.continuation import analyse

    base = brakelib.fundamental()
    th0 = float(np.degrees(base.theta))
    cb = chaos_boundary(base, "mu_s", (0.3, 0.95), "theta_deg", (th0 - 1.0, th0 + 1.0), at=0.66, approach_from=0.8)
    ref = analyse(base, "mu_s", (0.3, 0.95), start="orbit", at=0.66, approach_from=0.8, max_doublings=1,
                  downwards=False).cascade
    for curve, pd in zip(cb.pd_curves, ref):
        assert float(value_at(curve, [th0])[0]) == pytest.approx(pd.value, abs=1e-5)
    mid = float(value_at(cb.accumulation, [th0])[0])
    assert mid == pytest.approx(ref[1].value + (ref[1].value - ref[0].value) / (D - 1.0), abs=2e-5)
    assert cb.first is cb.pd_curves[0] and ref[0].value < ref[1].value < mid


def test_a_curve_that_turns_back_is_cut_into_single_valued_pieces():
    """The cusp's fold curve (b, a) = (3 s^2, -2 s^3), s from -1 to 1, turns back in b at
    s = 0: two pieces, on which value_at gives a = -+2 (b / 3)^(3/2) exactly at their points."""
    s = np.linspace(-1.0, 1.0, 41)
    curve = SimpleNamespace(b=3 * s ** 2, a=-2 * s ** 3)
    first, second = pieces(curve)
    assert first.b[-1] == second.b[0] == 0.0 and first.b.size + second.b.size == s.size + 1
    b = 3 * s[25:30] ** 2
    assert np.allclose(value_at(first, b), 2 * (b / 3) ** 1.5) and np.allclose(value_at(second, b), -2 * (b / 3) ** 1.5)
    with pytest.raises(ValueError, match="single-valued"):
        value_at(curve, b)
    flat = SimpleNamespace(b=np.array([0.0, 1.0, 1.0, 2.0]), a=np.zeros(4))  # a flat step is not a turn
    assert len(pieces(flat)) == 1
    assert len(pieces(SimpleNamespace(b=s, a=s))) == 1
    with pytest.raises(ValueError, match="at least two points"):
        pieces(SimpleNamespace(b=np.zeros(1), a=np.zeros(1)))
