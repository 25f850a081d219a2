"""The lambda_1 neighbourhood figure: the data it is given is what it draws."""
import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest

from brakelib.book import plotting


def test_neighbourhood_draws_the_grid_and_circles_exactly_the_regular_points():
    x, y = np.linspace(1287.0, 1313.0, 5), np.linspace(0.09, 0.11, 4)
    lam = np.arange(20.0).reshape(4, 5) - 3.0
    chaotic = lam > 10.0
    fig = plotting.lambda1_neighbourhood(x, y, lam, chaotic, marks=[(1300.0, 0.1, "1300.00")])
    ax = fig.axes[0]
    mesh = ax.collections[0]
    assert np.allclose(np.asarray(mesh.get_array()).ravel(), lam.ravel())
    circles = [ln for ln in ax.lines if ln.get_marker() == "o"][0]
    yy, xx = np.nonzero(~chaotic)
    assert np.allclose(circles.get_xdata(), x[xx]) and np.allclose(circles.get_ydata(), y[yy])
    assert f"{(~chaotic).mean():.0%}" in circles.get_label()
    assert [t.get_text() for t in ax.texts] == ["1300.00"]


def test_neighbourhood_rejects_a_grid_of_the_wrong_shape():
    with pytest.raises(ValueError, match="shape"):
        plotting.lambda1_neighbourhood(np.arange(3.0), np.arange(2.0), np.zeros((3, 2)), np.zeros((3, 2), bool))
