"""brakelib.maps: grid order, agreement with direct calls, onsets, unbounded points."""
import numpy as np
import pytest

from brakelib import maps, presets
from brakelib.dynamics.bifurcation import estimate_period
from brakelib.dynamics.lyapunov import INDICATOR_RTOL, lyapunov_spectrum
from brakelib.dynamics.poincare import poincare_section

T_TR, T_TOT = 0.01, 0.01  # s: short real-brake horizons (~30 squeal periods each)


@pytest.fixture(scope="module")
def small_map():
    base = presets.real().with_damping(0.1)
    return base, maps.lyapunov_map(base, "p", [5.0, 10.0], "mu_s", [0.3, 0.8], t_transient=T_TR, t_total=T_TOT,
                                   n_points=16, n_workers=1)


def test_grid_layout_and_direct_agreement(small_map):
    base, m = small_map
    assert m.lambda1.shape == (2, 2) and m.period.shape == (2, 2)
    # row i = mu_s[i], column j = p[j]: recompute one cell by direct calls
    prm = base.replace(mu_s=0.8, p=5.0)
    sec = poincare_section(prm, "y_b", None, 0, t_transient=T_TR, n_points=16)
    # a map's lambda_1 is an indicator: INDICATOR_RTOL unless the map is given rtol
    spec = lyapunov_spectrum(prm, t_transient=0.0, t_total=T_TOT, y0=sec.final_state, n_vectors=1, rtol=INDICATOR_RTOL)
    assert m.lambda1[1, 0] == spec.exponents[0]
    assert m.stderr[1, 0] == spec.stderr[0]
    assert m.period[1, 0] == estimate_period(sec.points, sec.index, K=8)


def test_parallel_map_is_identical(small_map):
    base, m = small_map
    m2 = maps.lyapunov_map(base, "p", [5.0, 10.0], "mu_s", [0.3, 0.8], t_transient=T_TR, t_total=T_TOT,
                           n_points=16, n_workers=2)
    assert np.array_equal(m.lambda1, m2.lambda1) and np.array_equal(m.period, m2.period)


def test_onsets_follow_masks():
    m = maps.LyapunovMap(x_name="x", x=np.array([1.0, 2.0]), y_name="y", y=np.array([0.1, 0.2, 0.3]),
                         lambda1=np.zeros((3, 2)), stderr=np.zeros((3, 2)),
                         chaotic=np.array([[False, False], [False, True], [True, True]]),
                         unbounded=np.zeros((3, 2), bool), period=np.array([[1, 0], [0, 2], [0, 0]]),
                         sum_rule_ok=np.ones((3, 2), bool), seconds=0.0, t_transient=0.0, t_total=0.0)
    assert m.onsets() == [0.3, 0.2]
    assert m.onsets("section") == [0.2, 0.1]
    assert m.resolution == pytest.approx(0.1)
    with pytest.raises(ValueError, match="by="):
        m.onsets("eyeball")


def test_divergence_is_reported_not_raised(monkeypatch):
    def diverge(*a, **k):
        raise RuntimeError("lyapunov_spectrum(x): diverged after 10 steps")

    monkeypatch.setattr(maps, "lyapunov_spectrum", diverge)
    out = maps.map_point(presets.real(), T_TR, T_TOT, None, 16)
    assert out[3] is True and out[2] is False and out[4] == -1

    def other(*a, **k):
        raise RuntimeError("something else")

    monkeypatch.setattr(maps, "lyapunov_spectrum", other)
    with pytest.raises(RuntimeError, match="something else"):
        maps.map_point(presets.real(), T_TR, T_TOT, None, 16)


def test_prediction_errors():
    from brakelib.model.criteria import CriticalCurve

    c = CriticalCurve(param="p", values=np.array([1.0, 2.0, 3.0]), stiffness=[0.5, None, 0.6],
                      negative_sliding=[0.55, 0.6, None])
    assert maps.prediction_errors(c, [0.5, 0.8, None], "stiffness") == [0.0, None, None]
    e = maps.prediction_errors(c, [0.5, 0.8, 0.6], "negative-sliding")
    assert e[0] == pytest.approx(0.1) and e[1] == pytest.approx(-0.25) and e[2] is None
    assert maps.largest_error(e) == (pytest.approx(0.25), 2)
    assert maps.largest_error([None]) == (None, 0)
    with pytest.raises(ValueError, match="criterion"):
        maps.prediction_errors(c, [0.5, 0.8, 0.6], "negative")


def test_map_figure_leaves_unbounded_and_failed_points_grey():
    import matplotlib

    matplotlib.use("Agg")
    from brakelib.book import plotting

    lam = np.array([[1.0, -2.0, 0.0], [np.nan, 5.0, -0.1]])
    unb = np.array([[False, False, True], [False, False, False]])
    m = maps.LyapunovMap(x_name="p", x=np.array([1.0, 2.0, 3.0]), y_name="mu_s", y=np.array([0.3, 0.4]),
                         lambda1=lam, stderr=np.zeros_like(lam), chaotic=lam > 0.5, unbounded=unb,
                         period=np.zeros(lam.shape, int), sum_rule_ok=np.ones(lam.shape, bool), seconds=0.0,
                         t_transient=1.0, t_total=1.0)
    fig = plotting.lyapunov_map(m, xlabel="p")
    mesh = fig.axes[0].collections[0]
    arr = np.ma.asarray(mesh.get_array()).reshape(lam.shape)
    assert arr.mask.tolist() == [[False, False, True], [True, False, False]]
    assert mesh.norm.vmax == 5.0  # the colour scale ignores the masked points
    assert mesh.cmap.get_bad()[:3] == pytest.approx((0.8, 0.8, 0.8))


@pytest.mark.parametrize("n_points", [2, 3.0])
def test_map_needs_four_section_points(n_points):
    with pytest.raises(ValueError, match=f"n_points={n_points!r}: must be an integer >= 4"):
        maps.lyapunov_map(presets.fundamental(), "theta_deg", [20.0], "mu_s", [0.8], t_transient=1.0, t_total=1.0,
                          n_points=n_points)
