"""Every figure of the book, drawn on small synthetic data: its lettering is at least
9 pt (legends included, which the browser cannot see inside a PNG), each legend
entry appears once, a legend placed below the axes does not cover them, and
savefig's captions are numbered per chapter and always link data."""
import re
from pathlib import Path
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import brakelib  # noqa: E402
from brakelib.book import plotting  # noqa: E402
from brakelib.studies import maps  # noqa: E402
from brakelib.model import stability  # noqa: E402

SOURCE = Path(plotting.__file__)


@pytest.fixture(autouse=True)
def style():
    plotting.use_style()
    yield
    plt.close("all")


class Curve:
    """A stand-in for :class:`brakelib.model.criteria.CriticalCurve`."""

    def __init__(self, values, offset=0.0):
        self.values = np.asarray(values, dtype=float)
        self.stiffness = 0.5 + offset + 0.01 * (self.values - self.values[0])
        self.negative_sliding = self.stiffness + 0.1

    def arrays(self):
        return self.stiffness, self.negative_sliding


def _branch(kind, crossings, values, y0):
    values = np.asarray(values, dtype=float)
    pts = []
    for k, v in enumerate(values):
        orbit = SimpleNamespace(points=np.array([[y0 + 0.01 * k, 0.0, 0.0, 0.0]]), index=0)
        pts.append(SimpleNamespace(value=v, state=np.array([y0, 0, 0, 0.0]), orbit=orbit, stable=k < len(values) // 2))
    return SimpleNamespace(kind=kind, crossings=crossings, values=values, points=pts,
                           stable=np.array([p.stable for p in pts]))


def _special(typ, value, y):
    return SimpleNamespace(type=typ, value=value, state=np.array([y, 0, 0, 0.0]))


def _map():
    lam = np.array([[1.0, -2.0, 0.0], [np.nan, 5.0, -0.1]])
    return maps.LyapunovMap(x_name="theta_deg", x=np.array([17.0, 21.0, 25.0]), y_name="mu_s", y=np.array([0.6, 0.9]),
                            lambda1=lam, stderr=np.zeros_like(lam), chaotic=lam > 0.5,
                            unbounded=np.zeros(lam.shape, bool), period=np.zeros(lam.shape, int),
                            sum_rule_ok=np.ones(lam.shape, bool), seconds=0.0, t_transient=1.0, t_total=1.0)


def _figures():
    th = np.linspace(17.0, 25.0, 9)
    fund, real = brakelib.fundamental(), brakelib.real()
    t = np.linspace(0, 1, 200)
    sim = SimpleNamespace(t=t, v_a=np.sin(40 * t), zeta=0.02 * np.sin(40 * t), mu=0.5 + 0.01 * np.sin(40 * t),
                          y=np.column_stack([np.cos(40 * t), np.sin(40 * t), np.cos(40 * t), np.sin(40 * t)]),
                          params=fund)
    spec = SimpleNamespace(running_times=t[1:], running=np.column_stack([1 / t[1:] + k for k in (1, -1, -10, -100)]),
                           exponents=np.array([1.0, -1.0, -10.0, -100.0]))
    markers = {"nominal": (th, 0.6 + 0 * th), "30% damping, 0.8% N": (th, 0.7 + 0 * th)}
    strict = {"nominal": (th, 0.65 + 0 * th), "30% damping, 0.8% N": (th, 0.75 + 0 * th)}
    branches = [_branch("equilibrium", 0, [0.3, 0.9], 0.0), _branch("periodic", 1, [0.5, 0.6, 0.7], 0.1),
                _branch("periodic", 2, [0.55, 0.65], 0.2), _branch("periodic", 1, [0.6, 0.9], 0.3),
                _branch("periodic", 1, [0.66, 0.85], 0.4)]
    special = [_special("HB", 0.32, 0.0), _special("LPC", 0.6, 0.3)] + \
        [_special("PD", v, 0.4) for v in (0.80, 0.815, 0.819, 0.8198)]
    diag = SimpleNamespace(scatter=lambda i: (np.repeat(np.linspace(0.6, 0.9, 30), 5), np.random.default_rng(0).
                                              normal(0.3, 0.1, 150)))
    yield "friction_curves", plotting.friction_curves([fund, real])
    yield "time_histories", plotting.time_histories([sim, sim], ["a", "b"])
    yield "phase_portraits", plotting.phase_portraits([sim, sim], ["a", "b"])
    yield "eigen_loci", plotting.eigen_loci(stability.eigen_scan(fund, np.linspace(0.3, 1.0, 8)), "fundamental")
    yield "amplitude_comparison", plotting.amplitude_comparison([0.6, 0.7], [0.1, 0.2], [0.11, 0.19])
    yield "critical_friction", plotting.critical_friction([Curve(th), Curve(th, 0.05)], list(markers), markers,
                                                          strict, title="Figure 11a")
    yield "lyapunov_convergence", plotting.lyapunov_convergence([spec], ["running"])
    yield "lyapunov_map", plotting.lyapunov_map(_map(), Curve(np.array([17.0, 21.0, 25.0])), title="map")
    yield "continuation_branches", plotting.continuation_branches(branches, diag, special=special, title="branches")
    yield "orbits_in_phase_plane", plotting.orbits_in_phase_plane(sim.y, [sim.y[:50], sim.y[50:120]], ["UPO 1", "UPO 2"])
    hb = SimpleNamespace(outer_values=th, values=0.4 + 0 * th)
    pd = SimpleNamespace(outer_values=th, values=0.7 + 0 * th)
    yield "exact_boundaries", plotting.exact_boundaries(Curve(th), [hb, pd], ["Hopf curve (exact)", "first PD (exact)"])
    yield "exact_boundaries_continued", plotting.exact_boundaries(
        Curve(th), [(th, 0.4 + 0 * th), (th, 0.7 + 0.01 * th)], ["Hopf curve (continued)", "PD curve (continued)"],
        points=[(21.0, 0.91, "GPD: generalised period doubling")])
    x, y = np.linspace(1287.0, 1313.0, 5), np.linspace(0.09, 0.11, 4)
    lam = np.arange(20.0).reshape(4, 5) - 3.0
    yield "lambda1_neighbourhood", plotting.lambda1_neighbourhood(x, y, lam, lam > 10, marks=[(1300.0, 0.1, "here")])
    yield "model_schematic", plotting.model_schematic(fund)
    from brakelib.studies.propensity import propensity
    from brakelib.studies.scatter import scatter_from_mapping

    sc = scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.2},
                               "matrix": {"p": [5.0, 20.0], "mu_s": [0.4, 0.8]}}, real)
    res = propensity(real, sc, 256, matrix=True, sobol=True, sobol_n=64)
    yield "propensity_convergence", plotting.propensity_convergence([res, res], ["a", "b"])
    yield "occurrence_over_matrix", plotting.occurrence_over_matrix([res.by_matrix("instability", ("mu_s", "p"))] * 2,
                                                                    ["a", "b"])
    yield "sobol_ranking", plotting.sobol_ranking(res.sobol, ["max_real_eigenvalue", "mu_crit_19"], ["a", "b"])


def _legends(fig):
    return [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)


def _check(name, fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    assert fig.get_figwidth() <= 8.2 + 1e-9, f"{name}: wider than the 8.2 in column"
    small = sorted({(round(t.get_fontsize(), 1), t.get_text()[:30]) for t in fig.findobj(matplotlib.text.Text)
                    if t.get_visible() and t.get_text().strip() and t.get_fontsize() < 9.0})
    assert not small, f"{name}: text below 9 pt: {small[:5]}"
    for leg in _legends(fig):
        labels = [t.get_text() for t in leg.get_texts()]
        assert labels and all(t.get_fontsize() >= plotting.MIN_LEGEND_PT for t in leg.get_texts()), name
        assert len(labels) == len(set(labels)), f"{name}: repeated legend entries {labels}"
        if leg in fig.legends:  # placed below the data: it must not cover any axes
            lb = leg.get_window_extent(renderer)
            for ax in fig.axes:
                if ax.get_visible():
                    ab = ax.get_window_extent(renderer)
                    assert lb.y1 <= ab.y0 + 1 or not lb.overlaps(ab), f"{name}: legend over the axes"


def test_every_figure_letters_at_least_9_pt_with_one_entry_per_label():
    names = []
    for name, fig in _figures():
        _check(name, fig)
        names.append(name)
    assert len(names) == 17


@pytest.mark.parametrize("name", ["critical_friction", "continuation_branches", "exact_boundaries", "lyapunov_map",
                                  "orbits_in_phase_plane", "lambda1_neighbourhood"])
def test_legends_of_full_axes_go_below_the_data(name):
    fig = dict(_figures())[name]
    assert fig.legends and not any(ax.get_legend() for ax in fig.axes), f"{name}: legend inside the axes"


def test_branch_diagram_names_every_branch_once_and_labels_a_pd_cluster_once():
    fig = dict(_figures())["continuation_branches"]
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels.count("1-crossing cycle") == 1
    assert "1-crossing cycle, 2nd branch" in labels and "1-crossing cycle, 3rd branch" in labels
    notes = [t.get_text() for t in fig.axes[0].texts]
    assert notes.count("PD x4") == 1 and "PD" not in notes, notes
    assert plotting.branch_labels([_branch("periodic", 1, [0.5], 0.1)] * 2, ["small", None]) == \
        ["small", "1-crossing cycle"]


def test_savefig_puts_a_notebook_redrawn_legend_back_below_at_9_pt(tmp_path, monkeypatch):
    monkeypatch.setenv("BRAKELIB_FIG_DIR", str(tmp_path))
    th = np.linspace(17.0, 25.0, 5)
    fig = plotting.critical_friction([Curve(th)], ["nominal"], {"nominal": (th, 0.6 + 0 * th)},
                                     {"nominal": (th, 0.65 + 0 * th)})
    fig.axes[0].plot(th, 0.4 + 0 * th, ":", label="nominal: Hopf curve (exact)")
    fig.axes[0].legend(fontsize=7)  # what the suppression chapter does after adding the Hopf curve
    plotting.savefig(fig, "f11")
    assert fig.axes[0].get_legend() is None and len(fig.legends) == 1
    texts = fig.legends[0].get_texts()
    assert "nominal: Hopf curve (exact)" in [t.get_text() for t in texts]
    assert min(t.get_fontsize() for t in texts) >= 9.0
    _check("critical_friction after savefig", fig)


def test_no_fontsize_below_9_in_the_source():
    sizes = [float(v) for v in re.findall(r"fontsize\s*=\s*([0-9.]+)", SOURCE.read_text(encoding="utf-8"))]
    assert all(s >= 9 for s in sizes), sizes


def test_style_sets_legends_at_9_pt():
    assert matplotlib.rcParams["legend.fontsize"] >= 9


def test_captions_are_numbered_per_chapter_and_always_link_data(tmp_path, monkeypatch):
    monkeypatch.setenv("BRAKELIB_FIG_DIR", str(tmp_path))
    shown = []
    import IPython.display

    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: shown.append(obj))

    def caption(fig, name, **kw):
        plotting.savefig(fig, name, caption="What to look for.", **kw)
        return shown[-1].data

    plotting.start_chapter("one")
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 2], label="a line")
    first = caption(fig, "first")  # no data given: the plotted lines are written
    assert first.startswith('<p class="brakelib-caption"') and "<b>Figure 1.</b>" in first
    m = re.search(r'href="data/(first\.(?:csv|npz))"', first)
    assert m and (tmp_path / m.group(1)).is_file()
    assert "ax0_a_line_x" in (tmp_path / "first.csv").read_text().splitlines()[0]
    second = caption(plotting.model_schematic(brakelib.fundamental()), "schematic")
    assert "<b>Figure 2.</b>" in second and 'href="data/schematic.csv"' in second
    header = (tmp_path / "schematic.csv").read_text().splitlines()[0]
    assert "m_a" in header and "k_H" in header
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    again = caption(fig, "first", data={"x": [0, 1]})  # the same figure saved again keeps its number
    assert "<b>Figure 1.</b>" in again and 'href="data/first.csv"' in again
    plotting.use_style()  # the next chapter's setup cell
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    assert "<b>Figure 1.</b>" in caption(fig, "other")
