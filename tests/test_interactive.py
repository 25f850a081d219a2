"""Interactive twins of the book's figures (brakelib.book.interactive): the same data as
the PNG, one layer per branch, plain-text labels, and HTML that loads nothing from the
internet."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from brakelib.book import interactive  # noqa: E402


def _branchy_axes():
    fig, ax = plt.subplots()
    x = np.linspace(0.3, 0.9, 50)
    ax.plot(x, np.sin(x), "-", color="C0", label="small cycle")  # stable stretch
    ax.plot(x, np.sin(x) + 1, "--", color="C0")                  # unstable stretch, same branch
    ax.plot(x, np.cos(x), "-", color="C1", label="large cycle")
    ax.plot(x, np.cos(x), ",", color="C1")                       # the same points as pixels: not copied
    ax.plot([0.5], [0.2], "o", color="k", mfc="none")
    ax.annotate("PD", (0.5, 0.2), textcoords="offset points", xytext=(3, 4))
    ax.set_xlabel(r"static friction $\mu_s$ (–)")
    ax.set_ylabel(r"$y_a$ (m) on the section")
    ax.set_title("branches")
    return fig, ax, x


def test_twin_carries_the_axes_data_in_one_layer_per_colour():
    fig, ax, x = _branchy_axes()
    p = interactive.twin(ax)
    items = p.legend[0].items
    assert [it.label.value for it in items] == ["small cycle", "large cycle", "marks"]
    assert len(items[0].renderers) == 2  # both stretches of the branch toggle together
    assert len(items[1].renderers) == 1
    got = items[0].renderers[1].data_source.data
    assert np.array_equal(got["x"], x) and np.array_equal(got["y"], np.sin(x) + 1)
    assert items[0].renderers[1].glyph.line_dash == [6] and items[0].renderers[0].glyph.line_dash == []  # "dashed", "solid"
    assert p.xaxis[0].axis_label == "static friction mu_s (–)" and p.title.text == "branches"
    assert (p.x_range.start, p.x_range.end) == pytest.approx(ax.get_xlim())
    assert p.legend[0].click_policy == "hide"
    assert any(type(t).__name__ == "HoverTool" for t in p.tools)
    assert [lab.text for lab in p.center if type(lab).__name__ == "Label"] == ["PD"]
    plt.close(fig)


def test_embed_is_offline_html():
    fig, ax, _ = _branchy_axes()
    h = interactive.embed(interactive.twin(ax))
    plt.close(fig)
    assert h.startswith('<div class="brakelib-interactive">') and "<script" in h
    assert "http://" not in h and "https://" not in h  # BokehJS comes from the book's _static


def test_twin_refuses_an_axes_without_lines_or_maps():
    fig, ax = plt.subplots()
    ax.imshow(np.zeros((2, 2)))
    assert not interactive.copyable(ax)
    with pytest.raises(ValueError, match="no line or map"):
        interactive.twin(ax)
    plt.close(fig)


@pytest.mark.parametrize("tex, plain", [(r"static friction $\mu_s$ (–)", "static friction mu_s (–)"),
                                        (r"$\mathrm{Re}(m_i)$", "Re(m_i)"),
                                        (r"chaotic ($\lambda_1 > 2\,$s.e.)", "chaotic (lambda_1 > 2 s.e.)"),
                                        ("plain", "plain")])
def test_plain_label(tex, plain):
    assert interactive.plain_label(tex) == plain


def test_a_map_becomes_one_quad_per_cell_in_the_pngs_colours():
    fig, ax = plt.subplots()
    x, y = np.geomspace(1.0, 10.0, 4), np.linspace(0.2, 0.8, 3)  # a log-spaced axis, as Figure 11b's
    Z = np.arange(12.0).reshape(3, 4) - 5.0
    mesh = ax.pcolormesh(x, y, Z, shading="nearest", cmap="RdBu_r")
    fig.colorbar(mesh, ax=ax, label=r"$\lambda_1$ (1/s)")
    ax.plot(x, 0.5 * np.ones(4), "k-", label="criterion")
    p = interactive.twin(ax)
    items = p.legend[0].items
    assert [it.label.value for it in items] == ["map: lambda_1 (1/s)", "criterion"]
    data = items[0].renderers[0].data_source.data
    assert np.array_equal(data["value"], Z.ravel())
    assert np.allclose(data["x"], np.tile(x, 3)) and np.allclose(data["y"], np.repeat(y, 4))
    assert data["color"][0] == matplotlib.colors.to_hex(mesh.to_rgba(Z)[0, 0])
    tips = [t.tooltips for t in p.tools if type(t).__name__ == "HoverTool"]
    assert any(("lambda_1 (1/s)", "@value{0.0000}") in t for t in tips)
    plt.close(fig)


def test_labelled_lines_of_one_colour_are_separate_layers_and_colour_bars_are_skipped():
    fig, ax = plt.subplots()
    x = np.linspace(17.0, 25.0, 5)
    ax.plot(x, 0.5 + 0.01 * x, "-", color="C0", label="nominal: eq. (19)")
    ax.plot(x, 0.6 + 0.01 * x, "--", color="C0", label="nominal: eq. (21)")
    ax.plot(x, 0.8 + 0.0 * x, "s", color="C0", label="nominal: onset")
    ax.plot(x, 0.9 + 0.0 * x, "s", color="C0")  # unlabelled: joins the latest layer of its colour
    mesh = ax.pcolormesh(x, x[:3], np.ones((3, 5)), shading="nearest")
    cb = fig.colorbar(mesh, ax=ax)
    p = interactive.twin(ax)
    items = p.legend[0].items
    assert [it.label.value for it in items] == ["map: value", "nominal: eq. (19)", "nominal: eq. (21)", "nominal: onset"]
    assert len(items[-1].renderers) == 2
    assert not interactive.copyable(cb.ax) and interactive.copyable(ax)
    assert p.right and not p.below[1:]  # four entries: a column beside the plot
    plt.close(fig)
