"""Interactive twins of the book's line figures, for the static site: zoom, pan, hover
read-outs and layers toggled from the legend, with no server and no internet.

:func:`twin` rebuilds a finished matplotlib axes (the one :func:`brakelib.book.plotting`
drew and saved as PNG, which stays the printable figure and the one nbval sees) as a
Bokeh figure from the very same artists: each line's data, colour, dash and marker, its
legend label, the axis labels and limits. Lines drawn in one colour form one layer,
named after the labelled line among them (the continuation diagrams draw a branch's
stable and unstable stretches and every section point as separate lines), so a click
on a legend entry hides or shows the whole branch; hovering a point shows both
coordinates under the axis names. :func:`embed` returns the HTML (Bokeh's
``components``: a div and the script that fills it); the page needs BokehJS, which the
book ships itself (``tools/sphinx_ext/bokeh_offline.py`` copies the installed
``bokeh.min.js`` into ``_static``), so the figure works offline.
"""
from __future__ import annotations

import re

import matplotlib as mpl
import numpy as np

__all__ = ["twin", "embed", "plain_label", "copyable"]

_DASH = {"-": "solid", "--": "dashed", ":": "dotted", "-.": "dashdot"}
_MARKER = {"o": "circle", ".": "dot", "s": "square", "D": "diamond", "*": "star", "^": "triangle",
           "v": "inverted_triangle", "x": "x", "+": "cross"}


def plain_label(text: str) -> str:
    """An axis label without TeX markup: ``r"static friction $\\mu_s$ (–)"`` ->
    ``"static friction mu_s (–)"`` (Bokeh draws plain text)."""
    t = re.sub(r"\\[,;:! ]", " ", text)  # TeX spaces
    t = re.sub(r"\$([^$]*)\$", r"\1", t)
    t = re.sub(r"\\(mathrm|mathit|text)\{([^}]*)\}", r"\2", t)
    t = t.replace("\\", "").replace("{", "").replace("}", "")
    return re.sub(r"\s+", " ", t).strip()


def _layers(ax):
    """[(name, [Line2D, ...])]: the axes' lines as legend layers. A labelled line starts
    the layer of its label (or joins it); an unlabelled one joins the latest layer of its
    colour (a branch's other stretches and section points), else a "marks" layer of
    that colour."""
    layers: list[tuple[str, str, list]] = []  # (name, colour, lines)
    for line in ax.get_lines():
        x = np.asarray(line.get_xdata(), dtype=float)
        if x.size == 0 or not line.get_visible():
            continue
        color = mpl.colors.to_hex(line.get_color())
        lab = line.get_label()
        if lab and not lab.startswith("_"):
            name = plain_label(lab)
            layer = next((ly for ly in layers if ly[0] == name), None)
            if layer is None:
                layers.append((name, color, [line]))
            else:
                layer[2].append(line)
            continue
        layer = next((ly for ly in reversed(layers) if ly[1] == color), None)
        if layer is None:
            layers.append((None, color, [line]))
        else:
            layer[2].append(line)
    unnamed = [ly for ly in layers if ly[0] is None]
    return [(ly[0] if ly[0] is not None else "marks" if len(unnamed) == 1 else f"marks {unnamed.index(ly) + 1}",
             ly[2]) for ly in layers]


def _meshes(ax) -> list:
    """The axes' pcolormesh artists (maps)."""
    return [c for c in ax.collections if isinstance(c, mpl.collections.QuadMesh) and c.get_visible()]


def _without_pixel_copies(lines):
    """A layer's lines less those drawn with the pixel marker "," over the same points
    as another of its lines (a PNG rendering trick: the points twice)."""
    def same(a, b):
        xa, xb = np.asarray(a.get_xdata(), dtype=float), np.asarray(b.get_xdata(), dtype=float)
        return xa.shape == xb.shape and np.array_equal(xa, xb, equal_nan=True)

    return [ln for ln in lines if not (ln.get_marker() == "," and any(o is not ln and same(o, ln) for o in lines))]


def copyable(ax) -> bool:
    """Whether :func:`twin` has something to copy from ``ax`` (a line or a map; not a
    colour bar, whose scale the map's hover already reads)."""
    if getattr(ax, "_colorbar", None) is not None:
        return False
    return bool(ax.get_lines()) or bool(_meshes(ax))


def _centers(edges: np.ndarray) -> np.ndarray:
    """The grid values behind the cell edges of a pcolormesh: with ``shading="nearest"``
    matplotlib puts each inner edge halfway between two values and the outer edges half
    a spacing out (e_0 = c_0 - (c_1 - c_0) / 2), so c_0 = (e_0 + e_1) / 2 and
    c_i = 2 e_i - c_(i-1); where that does not reproduce the edges (a mesh given by
    its edges), the cells' midpoints."""
    e = np.asarray(edges, dtype=float)
    mid = 0.5 * (e[:-1] + e[1:])
    if e.size < 3:
        return mid
    c = np.empty(e.size - 1)
    c[0] = mid[0]
    for i in range(1, c.size):
        c[i] = 2.0 * e[i] - c[i - 1]
    d = np.diff(c) / 2.0
    rebuilt = np.concatenate([[c[0] - d[0]], c[:-1] + d, [c[-1] + d[-1]]])
    return c if np.allclose(rebuilt, e, rtol=1e-9, atol=0.0) and np.all(np.diff(c) * np.diff(e)[0] > 0) else mid


def _mesh_renderer(p, mesh):
    """One quad per cell of a pcolormesh, in the PNG's own colours, its value on hover."""
    from bokeh.models import ColumnDataSource

    V = np.asarray(mesh.get_coordinates(), dtype=float)  # (ny + 1, nx + 1, 2) cell corners
    Z = np.ma.filled(np.ma.asarray(mesh.get_array(), dtype=float), np.nan).reshape(V.shape[0] - 1, V.shape[1] - 1)
    rgba = mesh.to_rgba(Z)
    colors = [mpl.colors.to_hex(c) for c in rgba.reshape(-1, 4)]
    x0, x1 = V[:-1, :-1, 0], V[1:, 1:, 0]
    y0, y1 = V[:-1, :-1, 1], V[1:, 1:, 1]
    cx, cy = np.meshgrid(_centers(V[0, :, 0]), _centers(V[:, 0, 1]))  # a rectilinear grid, as the book draws
    src = ColumnDataSource({"left": np.minimum(x0, x1).ravel(), "right": np.maximum(x0, x1).ravel(),
                            "bottom": np.minimum(y0, y1).ravel(), "top": np.maximum(y0, y1).ravel(),
                            "x": cx.ravel(), "y": cy.ravel(), "value": Z.ravel(), "color": colors})
    return p.quad(left="left", right="right", bottom="bottom", top="top", source=src, fill_color="color",
                  line_color=None)


def twin(ax, height: int = 420, width: int = 760):
    """A Bokeh figure with the lines and markers of the matplotlib axes ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        A finished axes: its lines (``ax.plot``), its maps (``ax.pcolormesh``, one
        quad per cell in the PNG's colours, the value on hover, named after the
        colour bar's label), annotations in data coordinates, title, axis labels and
        limits are copied.
    height, width : int
        The figure's size in CSS pixels (it stretches to the page's width).

    Returns
    -------
    bokeh.plotting.figure
        With pan, box and wheel zoom, reset, save and a hover tool reading both
        coordinates, and a legend whose entries toggle their layer.

    Raises
    ------
    ValueError
        If the axes holds no line or map to copy.

    See Also
    --------
    embed : its HTML for a notebook output cell.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> _ = ax.plot([0, 1], [0, 1], "-", label="a line")
    >>> _ = ax.set_xlabel(r"static friction $\\mu_s$ (–)")
    >>> p = twin(ax)
    >>> p.xaxis.axis_label, [it.label.value for it in p.legend.items]
    ('static friction mu_s (–)', ['a line'])
    """
    from bokeh.models import ColumnDataSource, HoverTool, Label, Legend, LegendItem
    from bokeh.plotting import figure

    layers = _layers(ax)
    meshes = _meshes(ax)
    if not layers and not meshes:
        raise ValueError("ax: holds no line or map to copy")
    xl, yl = plain_label(ax.get_xlabel()), plain_label(ax.get_ylabel())
    p = figure(height=height, width=width, sizing_mode="stretch_width", title=plain_label(ax.get_title()),
               x_axis_label=xl, y_axis_label=yl, x_range=tuple(ax.get_xlim()), y_range=tuple(ax.get_ylim()),
               tools="pan,box_zoom,wheel_zoom,reset,save", x_axis_type="log" if ax.get_xscale() == "log" else "linear",
               y_axis_type="log" if ax.get_yscale() == "log" else "linear")
    items = []
    layers = [(name, _without_pixel_copies(lines)) for name, lines in layers]
    value_name = ""
    for mesh in meshes:
        cb = getattr(mesh, "colorbar", None)
        value_name = (plain_label(cb.ax.get_ylabel()) if cb is not None else "") or "value"
        items.append(LegendItem(label=f"map: {value_name}", renderers=[_mesh_renderer(p, mesh)]))
    for name, lines in layers:
        rends = []
        for line in lines:
            x = np.asarray(line.get_xdata(), dtype=float)
            y = np.asarray(line.get_ydata(), dtype=float)
            src = ColumnDataSource({"x": x, "y": y})
            color = mpl.colors.to_hex(line.get_color())
            alpha = line.get_alpha() if line.get_alpha() is not None else 1.0
            ls, marker = line.get_linestyle(), line.get_marker()
            if ls not in ("None", "", " ", None):
                rends.append(p.line("x", "y", source=src, color=color, alpha=alpha, line_width=line.get_linewidth(),
                                    line_dash=_DASH.get(ls, "solid")))
            if marker not in ("None", "", " ", None):
                kind = _MARKER.get(str(marker), "circle")
                size = max(float(line.get_markersize()), 2.0)
                filled = line.get_markerfacecolor() not in ("none", "None")
                rends.append(p.scatter("x", "y", source=src, marker=kind, size=size * (2.0 if kind == "dot" else 1.0),
                                       line_color=color, fill_color=color if filled else None, alpha=alpha))
        if rends:
            items.append(LegendItem(label=name, renderers=rends))
    for t in ax.texts:  # annotations in data coordinates (special points' names)
        xy = getattr(t, "xy", None) or t.get_position()
        if t.get_text() and (getattr(t, "xycoords", "data") == "data"):
            p.add_layout(Label(x=float(xy[0]), y=float(xy[1]), text=t.get_text(), text_font_size="9pt",
                               x_offset=3, y_offset=4))
    tips = [(xl or "x", "@x{0.00000}"), (yl or "y", "@y{0.00000}")]
    if meshes:
        p.add_tools(HoverTool(renderers=[it.renderers[0] for it in items[:len(meshes)]],
                              tooltips=tips + [(value_name, "@value{0.0000}")]))
    p.add_tools(HoverTool(renderers=[r for it in items[len(meshes):] for r in it.renderers], tooltips=tips))
    few = len(items) <= 3  # a short legend in a row below the plot, a longer one in a column beside it
    p.add_layout(Legend(items=items, click_policy="hide", label_text_font_size="10pt" if few else "9pt",
                        orientation="horizontal" if few else "vertical"), "below" if few else "right")
    return p


def embed(p, note: str = "interactive: drag to pan, scroll or box to zoom, hover to read values, "
                          "click a legend entry to hide or show it") -> str:
    """The HTML of a Bokeh figure (``bokeh.embed.components``: a div and the script
    that fills it, without BokehJS itself, which the book's pages load from
    ``_static``), inside a ``<div class="brakelib-interactive">`` with a one-line
    ``note`` on how to use it.

    Parameters
    ----------
    p : bokeh.plotting.figure
        The figure (e.g. from :func:`twin`).
    note : str
        The line shown above it.

    Returns
    -------
    str
        HTML for an output cell (``IPython.display.HTML``).
    """
    import html

    from bokeh.embed import components

    script, div = components(p)
    return (f'<div class="brakelib-interactive"><p class="brakelib-interactive-note">{html.escape(note)}</p>'
            f"{div}{script}</div>")
