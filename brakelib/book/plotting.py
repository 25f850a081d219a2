"""The book's one matplotlib style and its figure helpers.

Every figure of the book is drawn here so that notebooks stay thin: axes carry the
paper's symbols and SI units. Figures are at most 8.2 in wide and lettered at 10 pt
(legends 9 pt, never less: :func:`legend`), so that at the book's column width (about
820 px at 1280 px) no text is smaller than 9 pt. Every legend goes through
:func:`legend`: one entry per label, at least 9 pt, and below the axes where the data
fill them. :func:`savefig` writes a PNG and the plotted data (CSV or NPZ) under
:func:`figure_dir`, shows the figure and, below it, a caption "Figure N." (numbered per
chapter: :func:`start_chapter`, which :func:`use_style` calls) that names the notebook
and parameters that made it and links its data.
"""
from __future__ import annotations

import html
import math
import os
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

from brakelib.model import friction
from brakelib.model.presets import Params

STYLE = {
    "figure.figsize": (7.0, 4.2),
    "figure.dpi": 100,
    "savefig.dpi": 120,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "font.size": 10,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "xtick.labelsize": 9.5,
    "ytick.labelsize": 9.5,
    "legend.fontsize": 9,
    "legend.frameon": False,
    "lines.linewidth": 1.0,
    "image.cmap": "viridis",
}

LABELS = {
    "t": r"$t$ (s)",
    "y_a": r"$y_a$ (m)",
    "y_b": r"$y_b$ (m)",
    "v_a": r"$\dot y_a$ (m/s)",
    "v_b": r"$\dot y_b$ (m/s)",
    "zeta": r"sliding ratio $\zeta$ (–)",
    "mu": r"friction coefficient $\mu$ (–)",
    "mu_s": r"static friction $\mu_s$ (–)",
    "theta_deg": r"sprag angle $\theta$ (°)",
    "p": r"brake pressure $p$ (psi)",
    "damping": r"damping scale $c/c_\mathrm{nominal}$ (–)",
    "c_a": r"$c_a$ (N s/m)",
    "sliding_velocity": r"sliding velocity $\zeta V$ (m/s)",
}
STATE_NAMES = ("y_a", "y_b", "v_a", "v_b")


#: The smallest legend lettering (pt): the style's ``legend.fontsize``.
MIN_LEGEND_PT = 9.0
#: Written into every caption (``data-brakelib-caption``), so that a test can tell
#: captions written by this edition of :func:`savefig` from older stored outputs.
CAPTION_VERSION = "2"

_CHAPTER: dict = {"name": None, "numbers": {}}


def use_style() -> None:
    """Apply the book's matplotlib style (call once per notebook, in its setup cell);
    also starts the chapter's figure numbering (:func:`start_chapter`)."""
    mpl.rcParams.update(STYLE)
    start_chapter()


def start_chapter(name: str | None = None) -> None:
    """Number the following :func:`savefig` captions from "Figure 1." again.

    Figures are numbered in the order their names are first saved with a caption;
    saving a name again (a cell run twice) keeps its number."""
    _CHAPTER["name"] = name
    _CHAPTER["numbers"] = {}


def figure_number(name: str) -> int:
    """The chapter's number for the figure saved as ``name`` (a new name gets the next)."""
    nums = _CHAPTER["numbers"]
    return nums.setdefault(name, len(nums) + 1)


def label(name: str) -> str:
    """Axis label with symbol and unit for a quantity name."""
    return LABELS.get(name, name)


def figure_dir() -> Path:
    """Where figures and their data go: ``$BRAKELIB_FIG_DIR`` if set (the Makefile
    and ``tools/run_notebooks.py`` set it beside each executed notebook); else,
    under papermill with ``--inject-output-path``, a ``figures/`` folder beside the
    output notebook; else ``figures/`` in the working directory. Never the book's
    own build folder, so a direct run cannot overwrite the book's figures."""
    env = os.environ.get("BRAKELIB_FIG_DIR")
    if env:
        return Path(env)
    import __main__

    out = getattr(__main__, "PAPERMILL_OUTPUT_PATH", None)
    if isinstance(out, str) and out:
        return Path(out).resolve().parent / "figures"
    return Path.cwd() / "figures"


def _write_data(folder: Path, name: str, data: Mapping[str, object]) -> str:
    """``data`` as ``<name>.csv`` (equal-length 1-D columns) or ``<name>.npz``."""
    arrays = {k: np.asarray(v, dtype=float) for k, v in data.items()}
    lengths = {a.shape for a in arrays.values()}
    if len(lengths) == 1 and all(a.ndim == 1 for a in arrays.values()):
        path = folder / f"{name}.csv"
        np.savetxt(path, np.column_stack(list(arrays.values())), delimiter=",", header=",".join(arrays),
                   comments="", fmt="%.10g")
    else:
        path = folder / f"{name}.npz"
        np.savez_compressed(path, **arrays)
    return path.name


def plotted_data(fig) -> dict[str, np.ndarray]:
    """What ``fig`` draws, for a caption's data link when the notebook gives none:
    ``fig.brakelib_data`` if a plotting function set it (e.g. the schematic's
    parameters), else every line's x and y (``ax<i>_<label or line j>_x``/``_y``)."""
    own = getattr(fig, "brakelib_data", None)
    if own:
        return dict(own)
    out: dict[str, np.ndarray] = {}
    for i, ax in enumerate(fig.axes):
        for j, ln in enumerate(ax.get_lines()):
            lab = ln.get_label()
            key = f"ax{i}_" + ("".join(ch if ch.isalnum() else "_" for ch in lab).strip("_")[:40]
                               if lab and not lab.startswith("_") else f"line{j}")
            while key + "_x" in out:
                key += "_"
            out[key + "_x"] = np.asarray(ln.get_xdata(), dtype=float)
            out[key + "_y"] = np.asarray(ln.get_ydata(), dtype=float)
    return out


def savefig(fig, name: str, caption: str | None = None, data: Mapping[str, object] | None = None,
            source: str = "", interactive: bool = False) -> None:
    """Save ``fig`` as ``<figure_dir>/<name>.png`` and its data beside it (``data``:
    column name -> array; without it, :func:`plotted_data`); returns nothing, so a
    cell ending in it shows only the figure.

    Legends are tidied first (:func:`tidy_legends`: a legend a notebook redrew at a
    smaller size or inside full axes is put back where :func:`legend` placed it).
    With ``caption`` the figure is shown at once, followed by "Figure N." (the
    chapter's count, :func:`figure_number`), the caption (say what to look for, not
    only how it was made), the notebook and parameters that made it (``source``,
    e.g. from :func:`brakelib.book.paper.made_by`) and a link to the data file
    (relative to the page: ``data/<file>``, where the book build copies it). With
    ``interactive`` (and a caption), an interactive twin of each axes that holds lines
    or a map follows the caption (:func:`brakelib.book.interactive.twin`: zoom, hover
    read-outs, layers toggled from the legend; the PNG stays the printable figure).
    """
    folder = figure_dir()
    folder.mkdir(parents=True, exist_ok=True)
    tidy_legends(fig)
    fig.savefig(folder / f"{name}.png", bbox_inches="tight")
    if not data and caption is not None:
        data = plotted_data(fig)
    data_file = _write_data(folder, name, data) if data else None
    if caption is None:
        return
    from IPython.display import HTML, display

    twins = []
    if interactive:
        from brakelib.book import interactive as _interactive

        twins = [_interactive.embed(_interactive.twin(ax)) for ax in fig.axes if _interactive.copyable(ax)]
    display(fig)
    plt.close(fig)
    n = figure_number(name)
    parts = [f"<b>Figure {n}.</b> {caption}"]
    if source:
        parts.append(html.escape(source))
    if data_file:
        parts.append(f'Data: <a href="data/{data_file}" download>{data_file}</a>.')
    display(HTML(f'<p class="brakelib-caption" data-brakelib-caption="{CAPTION_VERSION}" '
                 f'id="figure-{html.escape(name)}">{" ".join(parts)}</p>'))
    for t in twins:
        display(HTML(t))


def _legend_size(fontsize=None) -> float:
    size = mpl.font_manager.FontProperties(size=fontsize if fontsize is not None
                                           else mpl.rcParams["legend.fontsize"]).get_size_in_points()
    return max(float(size), MIN_LEGEND_PT)


def legend_entries(axes) -> tuple[list, list[str]]:
    """Handles and labels of ``axes`` (one or several), one entry per label (the
    first artist drawn with it), labels starting with "_" left out."""
    axes = [axes] if isinstance(axes, mpl.axes.Axes) else list(axes)
    seen: dict[str, object] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab and not lab.startswith("_") and lab not in seen:
                seen[lab] = h
    return list(seen.values()), list(seen)


def _renderer(fig):
    get = getattr(fig.canvas, "get_renderer", None)
    return get() if get is not None else fig._get_renderer()


def legend(ax, where: str = "best", ncol: int | None = None, fontsize=None, **kw):
    """The book's legend for ``ax``: one entry per label (:func:`legend_entries`),
    lettered at least :data:`MIN_LEGEND_PT`.

    ``where="best"`` (or any matplotlib ``loc``) puts it inside the axes, for axes with
    a free corner; ``"below"`` puts it under the figure, outside the data, in as many
    columns (at most ``ncol``, default 3) as fit the figure's width, and makes the
    figure taller by the legend's height so that the axes keep their size. Call it
    after ``tight_layout``; :func:`savefig` calls it again if a notebook redrew the
    legend. Returns the legend (None without labelled artists)."""
    fig = ax.figure
    size = _legend_size(fontsize)
    handles, labels = legend_entries(ax)
    old = getattr(fig, "_brakelib_legends", {}).get(ax)
    if old is not None and old[1] is not None and old[1] in fig.legends:
        old[1].remove()
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    if not labels:
        return None
    fig._brakelib_legends = {**getattr(fig, "_brakelib_legends", {}), ax: None}
    if where != "below":
        leg = ax.legend(handles, labels, loc=where, fontsize=size, ncol=ncol or 1, **kw)
        fig._brakelib_legends[ax] = (dict(where=where, ncol=ncol, **kw), leg)
        return leg
    kw.setdefault("frameon", False)
    # undo an earlier call's extra height before measuring again
    base_h = getattr(fig, "_brakelib_base_height", fig.get_figheight())
    fig.set_figheight(base_h)
    fig.tight_layout()
    renderer = _renderer(fig)
    width = fig.bbox.width
    for n in range(min(ncol or 3, len(labels)), 0, -1):
        leg = fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=n, fontsize=size,
                         **kw)
        if n == 1 or leg.get_window_extent(renderer).width <= 0.98 * width:
            break
        leg.remove()
    h_in = leg.get_window_extent(renderer).height / fig.dpi + 0.08
    fig.set_figheight(base_h + h_in)
    fig._brakelib_base_height = base_h
    fig.tight_layout(rect=(0.0, h_in / (base_h + h_in), 1.0, 1.0))
    fig._brakelib_legends[ax] = (dict(where="below", ncol=ncol, **kw), leg)
    return leg


def tidy_legends(fig) -> None:
    """Every legend of ``fig`` through :func:`legend`: an axes legend that a notebook
    drew over one placed by :func:`legend` (e.g. a smaller ``ax.legend()`` after
    adding a curve) is redrawn with all entries where :func:`legend` had put it; any
    other legend gets one entry per label and at least 9 pt."""
    placed = dict(getattr(fig, "_brakelib_legends", {}))
    for ax in fig.axes:
        leg, mine = ax.get_legend(), placed.get(ax)
        if mine is not None:  # again, with the entries added since
            legend(ax, **mine[0])
        elif leg is not None:
            legend(ax, where=getattr(leg, "_loc", "best"), ncol=getattr(leg, "_ncols", 1))
    for leg in fig.legends:
        for txt in leg.get_texts():
            txt.set_fontsize(max(txt.get_fontsize(), MIN_LEGEND_PT))


def _symlog_tick_values(lo: float, hi: float, linthresh: float) -> list[float]:
    """0 and whole decades beyond the linear zone of a symlog scale, at most 7."""
    k0 = int(np.floor(np.log10(linthresh))) + 1
    top = max(abs(lo), abs(hi), 10.0 ** k0)
    decades = 10.0 ** np.arange(k0, int(np.ceil(np.log10(top))) + 1)
    ticks = sorted({0.0, *[d for d in decades if d <= hi], *[-d for d in decades if -d >= lo]})
    if len(ticks) > 7:  # every other decade on long axes
        pos = [t for t in ticks if t > 0][::2]
        neg = [t for t in ticks if t < 0][::-1][::2]
        ticks = sorted({0.0, *pos, *neg})
    return ticks


_DECADE_FORMAT = mpl.ticker.FuncFormatter(lambda v, _: "0" if v == 0 else
                                          ("$-10^{%d}$" if v < 0 else "$10^{%d}$") % round(np.log10(abs(v))))


def symlog_ticks(ax, linthresh: float, axis: str = "y") -> None:
    """Label a symlog axis at 0 and whole decades beyond the linear zone only, so
    that the labels near 0 (+-linthresh) do not overlap."""
    lo, hi = (ax.get_ylim() if axis == "y" else ax.get_xlim())
    (ax.set_yticks if axis == "y" else ax.set_xticks)(_symlog_tick_values(lo, hi, linthresh))
    (ax.yaxis if axis == "y" else ax.xaxis).set_major_formatter(_DECADE_FORMAT)
    (ax.yaxis if axis == "y" else ax.xaxis).set_minor_locator(mpl.ticker.NullLocator())


def log_axis(ax, axis: str = "x") -> None:
    """A log scale on ``axis`` labelled with plain numbers at 1, 2 and 5 per decade
    (2.5, 5, 10, 20, 40 psi rather than 3 x 10^0 ...), no minor labels."""
    a = ax.xaxis if axis == "x" else ax.yaxis
    (ax.set_xscale if axis == "x" else ax.set_yscale)("log")
    a.set_major_locator(mpl.ticker.LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    a.set_major_formatter(mpl.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    a.set_minor_formatter(mpl.ticker.NullFormatter())


def friction_curves(presets: Sequence[Params], v_max: float = 1.0, n: int = 4000):
    """Figure 3: eq. (5) and its bilinear approximation eq. (9) against sliding
    velocity zeta V (m/s) for each parameter set."""
    fig, axes = plt.subplots(1, 2, figsize=(8.2, 3.6))
    for prm, ls in zip(presets, ["-", "--", ":", "-."]):
        v = np.linspace(-0.05 * v_max, v_max, n)
        z = v / prm.V
        law = friction.bilinear_law(prm)
        for ax, vmax in zip(axes, [v_max, 8 * law.zeta_c * prm.V]):
            sel = np.abs(v) <= vmax
            ax.plot(v[sel], friction.mu(z[sel], prm), ls, color="C0", label=f"{prm.name}: eq. (5)")
            zz = z[sel & (z >= -law.zeta_c)]
            ax.plot(zz * prm.V, law(zz), ls, color="C1", label=f"{prm.name}: bilinear eq. (9)")
    axes[0].set_title(r"full range")
    axes[1].set_title(r"near the peak $\zeta_c$")
    for ax in axes:
        ax.set_xlabel(label("sliding_velocity"))
        ax.set_ylabel(label("mu"))
    fig.tight_layout()
    legend(axes[0])
    return fig


def time_histories(sims, titles: Sequence[str]):
    """Figure 4 / 8: sprag mode velocity against time (left) and the friction
    oscillation range mu(zeta) visited, over eq. (5) (right), one row per run."""
    fig, axes = plt.subplots(len(sims), 2, figsize=(8.2, 2.8 * len(sims)), squeeze=False)
    for (ax_t, ax_f), sim, title in zip(axes, sims, titles):
        ax_t.plot(sim.t, sim.v_a, color="C0")
        ax_t.set_xlabel(label("t"))
        ax_t.set_ylabel(label("v_a"))
        ax_t.set_title(title)
        z = np.linspace(min(sim.zeta.min(), 0) - 0.01, max(sim.zeta.max(), 0.05) + 0.01, 2000)
        ax_f.plot(z, friction.mu(z, sim.params), color="0.6", lw=0.8, label="eq. (5)")
        ax_f.plot(sim.zeta, sim.mu, color="C3", lw=1.5, label="visited")
        ax_f.axvline(0, color="k", lw=0.5)
        ax_f.set_xlabel(label("zeta"))
        ax_f.set_ylabel(label("mu"))
        legend(ax_f, "lower right")
    fig.tight_layout()
    return fig


def _state_panels(items, titles: Sequence[str], x: str, y: str, ncols: int, panel: tuple[float, float], draw):
    """A grid of panels, one per item, with state coordinate ``x`` against ``y``;
    ``draw(ax, item, ix, iy)`` plots one item."""
    n = len(items)
    ncols = max(1, min(ncols, n))
    nrows = (n + ncols - 1) // ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(panel[0] * ncols, panel[1] * nrows), squeeze=False)
    ix, iy = STATE_NAMES.index(x), STATE_NAMES.index(y)
    for ax, item, title in zip(axes.flat, items, titles):
        draw(ax, item, ix, iy)
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(y))
        ax.set_title(title)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def phase_portraits(sims, titles: Sequence[str], x: str = "y_a", y: str = "v_a", ncols: int = 2):
    """Figure 5 / 9: phase portraits (default y_a against its velocity)."""
    return _state_panels(sims, titles, x, y, ncols, (4.0, 3.2),
                         lambda ax, sim, i, j: ax.plot(sim.y[:, i], sim.y[:, j], lw=0.5, color="C0"))


def eigen_loci(scan, title: str = ""):
    """Growth rate and frequency against mu: closed form (eq. 13, lines) beside the
    numerical eigenvalues of the 4 x 4 system (dots); Delta and c_si below."""
    fig, axes = plt.subplots(2, 2, figsize=(8.2, 6.0))
    (a1, a2), (a3, a4) = axes
    a1.plot(scan.mu, scan.sigma_closed, color="C0", label="closed form, eq. (13)")
    a1.plot(scan.mu, scan.eig[:, 0].real, ".", ms=3, color="C3", label="numpy.linalg.eig")
    a1.axhline(0, color="k", lw=0.5)
    a1.set_ylabel(r"growth rate $\max\,\mathrm{Re}\,s$ (1/s)")
    a2.plot(scan.mu, scan.omega_closed, color="C0", label="closed form")
    a2.plot(scan.mu, np.abs(scan.eig.imag), ".", ms=3, color="C3", label="numerical (all modes)")
    a2.set_ylabel(r"frequency $|\mathrm{Im}\,s|$ (rad/s)")
    a3.plot(scan.mu, scan.Delta, color="C2")
    a3.axhline(0, color="k", lw=0.5)
    a3.set_ylabel(r"discriminant $\Delta$ (rad$^4$/s$^4$)")
    a4.plot(scan.mu, scan.c_si, color="C4", label=r"$c_{si}$, eq. (13)")
    a4.plot(scan.mu, scan.c_eff, "--", color="C1", label=r"$c_{eff}$ (sliding), eq. (11)")
    a4.axhline(0, color="k", lw=0.5)
    a4.set_ylabel(r"damping (N s/m)")
    for ax in axes.flat:
        ax.set_xlabel(label("mu_s"))
    fig.suptitle(title)
    fig.tight_layout()
    legend(a1)
    legend(a4)
    return fig


def amplitude_comparison(mus, predicted, simulated):
    """Eq. (15) limit-cycle velocity amplitude against simulated amplitudes."""
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    ax.plot(mus, predicted, "o-", label="eq. (15)")
    ax.plot(mus, simulated, "s--", label="simulation (half peak-to-peak)")
    ax.set_xlabel(label("mu_s"))
    ax.set_ylabel(r"velocity amplitude $A_a\omega$ (m/s)")
    fig.tight_layout()
    legend(ax)
    return fig


def critical_friction(curves, labels, markers=None, strict_markers=None, xlabel: str = "theta_deg", title: str = ""):
    """Figure 11: eq. (19) (solid) and eq. (21) (dashed) mu_crit along a parameter for
    each :class:`~brakelib.criteria.CriticalCurve`, with simulated chaos onsets as
    markers: ``markers`` maps a label to (x values, onset mu_s values) (open symbols),
    ``strict_markers`` likewise (filled symbols, e.g. the lambda_1 > 0 onsets)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for i, (c, lab) in enumerate(zip(curves, labels)):
        s, n = c.arrays()
        ax.plot(c.values, s, "-", color=f"C{i}", label=f"{lab}: stiffness coupling, eq. (19)")
        if np.any(np.isfinite(n)):
            ax.plot(c.values, n, "--", color=f"C{i}", label=f"{lab}: negative sliding, eq. (21)")
    for i, (lab, (x, y)) in enumerate((markers or {}).items()):
        y = np.array([np.nan if v is None else v for v in y], dtype=float)
        ax.plot(x, y, ["s", "o", "D"][i % 3], mfc="none", color=f"C{i}", ms=8, label=f"{lab}: aperiodic section")
    for i, (lab, (x, y)) in enumerate((strict_markers or {}).items()):
        y = np.array([np.nan if v is None else v for v in y], dtype=float)
        ax.plot(x, y, ["s", "o", "D"][i % 3], color=f"C{i}", ms=4, label=rf"{lab}: $\lambda_1 > 0$")
    ax.set_xlabel(label(xlabel))
    ax.set_ylabel(r"critical static friction $\mu_{crit}$ (–)")
    ax.set_title(title)
    fig.tight_layout()
    legend(ax, "below", ncol=2)  # curves and markers fill the axes: the legend goes below
    return fig


def _pct3(v) -> str:
    """A signed percentage to three significant figures, never in exponent form
    (+57300%, not +57257.0% or +5.73e+04%)."""
    if v is None:
        return "not possible"
    if v == 0:
        return "0%"
    r = float(f"{v:.3g}")
    return f"{r:+,.0f}%" if abs(r) >= 100 else f"{r:+.3g}%"


def _changed_value(params, name: str, pct) -> str:
    """The parameter's value after a change of ``pct`` %, in its unit (angles in degrees),
    or "" when ``name`` is not a field of ``params`` (a derived quantity)."""
    from brakelib.model.params import FIELDS

    if params is None or pct is None or name not in FIELDS:
        return ""
    v = getattr(params, name) * (1 + pct / 100)
    unit = FIELDS[name].unit
    if unit == "rad":
        return f"{math.degrees(v):.3g} deg"
    return f"{v:.3g}" + ("" if unit == "1" else f" {unit}")


def suppression_html(table, paper: bool = True, params=None, sensitivity=None) -> str:
    """Table 2 as HTML: our decrease/increase (three significant figures) beside the
    paper's (``paper=False``: ours only, for a brake that is not the paper's); with
    the brake's ``params``, the parameter's value each change leads to, in its unit;
    with a :class:`~brakelib.design.suppression.Table2Sensitivity`, the range each
    entry spans when the target and the damping move by its step ("n.p. in a
    variant" where the change is not possible in every one of them)."""
    from brakelib.book.paper import PAPER_TABLE2

    def ppct(v):
        return "—" if v is None else f"{v:+.0f}%"

    def ours(name, v, direction):
        phys = _changed_value(params, name, v)
        cell = f"<td>{_pct3(v)}" + (f"<br><span class='phys'>{html.escape(phys)}</span>" if phys else "")
        if sensitivity is not None:
            lo, hi = sensitivity.spread(name, direction)
            if lo is not None:
                rng = _pct3(lo) if _pct3(lo) == _pct3(hi) else f"{_pct3(lo)} .. {_pct3(hi)}"
                if not sensitivity.possible_everywhere(name, direction):
                    rng += ", n.p. in a variant"
                cell += f"<br><span class='phys'>{html.escape(rng)}</span>"
        return cell + "</td>"

    rows = []
    for r in table.rows:
        pd, pi = PAPER_TABLE2.get(r.parameter, (None, None))
        theirs = f"<td>{ppct(pd)}</td><td>{ppct(pi)}</td>" if paper else ""
        rows.append(f"<tr><td>{r.parameter}</td>{ours(r.parameter, r.decrease_pct, 'decrease')}"
                    f"{ours(r.parameter, r.increase_pct, 'increase')}{theirs}<td>{html.escape(r.reason)}</td></tr>")
    head = "<tr><th>parameter</th><th>ours: decrease</th><th>ours: increase</th>" + \
           ("<th>paper: decrease</th><th>paper: increase</th>" if paper else "") + "<th>note</th></tr>"
    cap = ""
    if sensitivity is not None:
        cap = (f"<caption>Each entry: the change, the value it leads to, and the range of the change when the target "
               f"and both dampings move by &plusmn;{100 * sensitivity.step:.0f}%.</caption>")
    return f"<table class='table2'>{cap}<thead>{head}</thead><tbody>{''.join(rows)}</tbody></table>"


def poincare_maps(sections, titles: Sequence[str], x: str = "y_a", y: str = "v_a", ncols: int = 3):
    """Figure 6b-d / 10b-d: Poincare section points (default y_a against its velocity)."""
    return _state_panels(sections, titles, x, y, ncols, (2.7, 2.7),
                         lambda ax, sec, i, j: ax.plot(sec.points[:, i], sec.points[:, j], ".", ms=2.5, color="C0"))


def bifurcation(diagram, coord: str = "y_a", xlabel: str = "mu_s", title: str = ""):
    """Figure 6a / 10a: Poincare points against the swept parameter, with lambda_1
    below when it was computed."""
    has_l = np.any(np.isfinite(diagram.lambda1))
    fig, axes = plt.subplots(2 if has_l else 1, 1, figsize=(7.0, 5.6 if has_l else 3.8), sharex=True, squeeze=False)
    xs, ys = diagram.scatter(STATE_NAMES.index(coord))
    axes[0, 0].plot(xs, ys, ",", color="k", alpha=0.6)
    axes[0, 0].plot(xs, ys, ".", ms=1.0, color="k", alpha=0.5)
    axes[0, 0].set_ylabel(label(coord) + " on the section")
    axes[0, 0].set_title(title)
    if has_l:
        axes[1, 0].errorbar(diagram.values, diagram.lambda1, yerr=diagram.lambda1_stderr, fmt=".-", ms=3)
        axes[1, 0].axhline(0, color="k", lw=0.5)
        axes[1, 0].set_ylabel(r"$\lambda_1$ (1/s)")
    axes[-1, 0].set_xlabel(label(xlabel))
    fig.tight_layout()
    return fig


def lyapunov_convergence(spectra, titles: Sequence[str]):
    """Running estimate of every exponent against averaging time (convergence of a
    Lyapunov spectrum), one panel per spectrum."""
    fig, axes = plt.subplots(1, len(spectra), figsize=(min(4.6 * len(spectra), 8.2), 3.6), squeeze=False)
    for ax, sp, title in zip(axes[0], spectra, titles):
        for i in range(sp.running.shape[1]):
            ax.plot(sp.running_times, sp.running[:, i], label=fr"$\lambda_{i + 1}$")
        lin = max(abs(sp.exponents[0]), 1e-3)
        ax.set_yscale("symlog", linthresh=lin)
        symlog_ticks(ax, lin)
        ax.set_xlabel(r"averaging time (s)")
        ax.set_ylabel(r"running $\lambda_i$ (1/s)")
        ax.set_title(title)
    fig.tight_layout()
    for ax in axes[0]:
        legend(ax, ncol=2)
    return fig


def lyapunov_map(m, curves=None, xlabel: str = "theta_deg", title: str = ""):
    """lambda_1 over a two-parameter grid (colour, symmetric log scale) with the
    criteria of a :class:`~brakelib.criteria.CriticalCurve` drawn on top. Unbounded
    and failed points carry no exponent: they are left grey (unbounded ones crossed)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    lam = np.ma.masked_invalid(np.where(m.unbounded, np.nan, m.lambda1))
    lim = max(float(np.abs(lam).max()) if lam.count() else 0.0, 1e-12)
    norm = mpl.colors.SymLogNorm(linthresh=lim / 100, vmin=-lim, vmax=lim)
    cmap = mpl.colormaps["RdBu_r"].with_extremes(bad="0.8")
    mesh = ax.pcolormesh(m.x, m.y, lam, shading="nearest", cmap=cmap, norm=norm)
    cb = fig.colorbar(mesh, ax=ax, label=r"$\lambda_1$ (1/s)")
    cb.set_ticks(_symlog_tick_values(-lim, lim, lim / 100))
    cb.ax.yaxis.set_major_formatter(_DECADE_FORMAT)
    cb.ax.yaxis.set_minor_locator(mpl.ticker.NullLocator())
    ms = max(1.0, 60.0 / max(m.x.size, m.y.size))  # markers shrink with the grid (3 pt at 20 x 20)
    yy, xx = np.nonzero(m.chaotic)
    ax.plot(m.x[xx], m.y[yy], "k.", ms=ms, label=r"chaotic ($\lambda_1 > 2\,$s.e.)")
    yy, xx = np.nonzero(m.unbounded)
    if yy.size:
        ax.plot(m.x[xx], m.y[yy], "x", color="0.3", ms=2 * ms, label="unbounded")
    if curves is not None:
        s, n = curves.arrays()
        ax.plot(curves.values, s, "k-", label="eq. (19)")
        if np.any(np.isfinite(n)):
            ax.plot(curves.values, n, "k--", label="eq. (21)")
    ax.set_xlabel(label(xlabel))
    ax.set_ylabel(label(m.y_name))
    ax.set_ylim(m.y.min(), m.y.max())
    ax.set_title(title)
    fig.tight_layout()
    legend(ax, "below", ncol=4)  # a filled map leaves no free corner
    return fig


def _spring(ax, p0, p1, n: int = 8, width: float = 0.06, **kw) -> None:
    """A zigzag spring from ``p0`` to ``p1`` (axes data units)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = np.hypot(*d)
    u, nrm = d / length, np.array([-d[1], d[0]]) / length
    s = np.concatenate([[0, 0.15], np.linspace(0.15, 0.85, 2 * n + 1), [1.0]])
    off = np.zeros_like(s)
    off[2:-2] = width * np.where(np.arange(s.size - 4) % 2 == 0, 1, -1)
    pts = p0 + np.outer(s * length, u) + np.outer(off, nrm)
    ax.plot(pts[:, 0], pts[:, 1], color="k", lw=1.0, **kw)


def _damper(ax, p0, p1, width: float = 0.05) -> None:
    """A dashpot from ``p0`` to ``p1``."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = np.hypot(*d)
    u, nrm = d / length, np.array([-d[1], d[0]]) / length
    a, b = p0 + 0.45 * d, p0 + 0.55 * d
    ax.plot(*np.transpose([p0, a]), color="k", lw=1.0)
    cup = [a + width * nrm + 0.15 * length * u, a + width * nrm, a - width * nrm, a - width * nrm + 0.15 * length * u]
    ax.plot(*np.transpose(cup), color="k", lw=1.0)
    ax.plot(*np.transpose([b - 0.8 * width * nrm, b + 0.8 * width * nrm]), color="k", lw=1.5)
    ax.plot(*np.transpose([b, p1]), color="k", lw=1.0)


def _schematic_mode_a(ax, prm: Params, th: float):
    """Mode a on its strut at the sprag angle, k_H to the disk, k_a and c_a to ground."""
    # contact point, k_H between the pad (mode a) and mode b
    c = np.array([0.0, 0.0])
    u = np.array([-np.cos(th), np.sin(th)])  # mode a's direction: strut at theta to the disk
    a_mass = c + 1.25 * u + np.array([0.0, 0.18])
    pad = c + np.array([0.0, 0.18])
    _spring(ax, c + [0, 0.0], pad, n=4, width=0.05)
    ax.text(0.08, 0.09, rf"$k_H$ = {prm.k_H:.3g} N/m", ha="left", va="center")
    ax.plot(*np.transpose([pad, a_mass - 0.13 * u]), color="k", lw=2.0)
    ax.add_patch(mpl.patches.Circle(a_mass, 0.13, fc="C0", ec="k", alpha=0.8))
    ax.text(*(a_mass + [0.1, 0.42]), rf"mode $a$: $m_a$ = {prm.m_a:.3g} kg", ha="center", va="bottom")
    # k_a, c_a from mass a to ground, along the strut
    g_a = a_mass + 0.75 * u
    _spring(ax, a_mass + 0.13 * u + [0, 0.06], g_a + [0, 0.06], n=5, width=0.04)
    _damper(ax, a_mass + 0.13 * u - [0, 0.06], g_a - [0, 0.06])
    ax.plot(*np.transpose([g_a + 0.18 * np.array([u[1], -u[0]]) * -1, g_a + 0.18 * np.array([u[1], -u[0]])]),
            color="k", lw=2.5)
    ax.text(*(g_a + [0.0, -0.28]), f"$k_a$ = {prm.k_a:.3g} N/m\n$c_a$ = {prm.c_a:.3g} N s/m", ha="center",
            va="top")
    # sprag angle theta between the strut and the disk
    arc = np.linspace(np.pi - th, np.pi, 30)
    ax.plot(0.55 * np.cos(arc), 0.18 + 0.55 * np.sin(arc), color="C3", lw=1.0)
    ax.plot([-0.75, 0.0], [0.18, 0.18], color="C3", lw=0.6, ls=":")
    ax.text(-0.62, 0.27, rf"$\theta$ = {np.degrees(th):.3g}°", color="C3", ha="right", va="center")
    return a_mass, u


def _schematic_mode_b(ax, prm: Params):
    """Mode b below the disk, normal to it, with k_b and c_b."""
    # mode b below the disk, normal to it
    b_mass = np.array([0.0, -0.55])
    ax.add_patch(mpl.patches.Rectangle(b_mass - [0.16, 0.12], 0.32, 0.24, fc="C1", ec="k", alpha=0.8))
    ax.plot([0, 0], [-0.12, b_mass[1] + 0.12], color="k", lw=2.0)
    ax.text(0.22, b_mass[1], rf"mode $b$: $m_b$ = {prm.m_b:.3g} kg", ha="left", va="center")
    g_b = b_mass + [0.0, -0.6]
    _spring(ax, b_mass + [-0.08, -0.12], g_b + [-0.08, 0], n=4, width=0.04)
    _damper(ax, b_mass + [0.08, -0.12], g_b + [0.08, 0])
    ax.plot([-0.22, 0.22], [g_b[1], g_b[1]], color="k", lw=2.5)
    ax.text(0.22, g_b[1] + 0.25, f"$k_b$ = {prm.k_b:.3g} N/m\n$c_b$ = {prm.c_b:.3g} N s/m", ha="left", va="center")
    return b_mass


def _schematic_forces(ax, prm: Params, a_mass, u, b_mass) -> None:
    """The displacements y_a, y_b and the contact forces F_N, F_f (eq. 4)."""
    # displacements and forces at the contact
    ax.annotate("", xy=a_mass - 0.33 * u + [0.12, 0.12], xytext=a_mass + [0.12, 0.12],
                arrowprops=dict(arrowstyle="->", color="C0"))
    ax.text(*(a_mass - 0.2 * u + [0.2, 0.2]), r"$y_a$", color="C0")
    ax.annotate("", xy=b_mass + [-0.35, 0.25], xytext=b_mass + [-0.35, -0.05],
                arrowprops=dict(arrowstyle="->", color="C1"))
    ax.text(*(b_mass + [-0.45, 0.1]), r"$y_b$", color="C1", ha="right")
    ax.annotate("", xy=(0.0, 0.62), xytext=(0.0, 0.2), arrowprops=dict(arrowstyle="->", color="C2", lw=1.5))
    ax.text(0.05, 0.55, r"$F_N = k_H(y_a\sin\theta - y_b)$", color="C2", va="center")
    ax.annotate("", xy=(0.7, 0.22), xytext=(0.08, 0.22), arrowprops=dict(arrowstyle="->", color="C4", lw=1.5))
    ax.text(0.72, 0.3, r"$F_f = \delta_a\,\mu(\zeta)(N + F_N)$", color="C4", va="bottom")
    ax.text(-1.9, 1.55, rf"$N$ = {prm.N:.3g} N, $\delta_a$ = {prm.delta_a:+.0f}, $\mu_s$ = {prm.mu_s:.3g}",
            ha="left", va="top")


def _schematic_inset(ax, prm: Params) -> None:
    """Top view: the sliding velocity at the angle of attack theta_A (eq. 1)."""
    # inset: top view of the sliding velocity at the angle of attack
    ins = ax.inset_axes([0.74, 0.66, 0.25, 0.34])
    ins.set_aspect("equal")
    ins.axis("off")
    tha = float(prm.theta_A)
    shown = max(tha, np.radians(8.0))
    ins.annotate("", xy=(np.cos(shown), np.sin(shown)), xytext=(0, 0), arrowprops=dict(arrowstyle="->", lw=1.2))
    ins.plot([0, 1.1], [0, 0], color="0.5", lw=0.8, ls="--")
    ins.plot([np.cos(shown)] * 2, [0, np.sin(shown)], color="0.5", lw=0.8)
    ins.text(0.55, np.sin(shown) * 0.55 + 0.12, r"$V$", ha="right")
    ins.text(np.cos(shown) + 0.05, np.sin(shown) / 2, r"$V_c$", va="center")
    ins.text(0.35, -0.12, rf"$\theta_A$ = {1e3 * tha:.3g} mrad", va="top", ha="center", fontsize=9)
    ins.set_xlim(-0.1, 1.4)
    ins.set_ylim(-0.45, 0.9)
    ins.set_title("top view (eq. 1)", fontsize=9)


def model_schematic(prm: Params):
    """The two-mode model of the paper's Figures 2 and 7b, drawn for ``prm``: the
    sprag mode a (m_a, k_a, c_a) along a strut at the sprag angle theta to the disk,
    the out-of-plane mode b (m_b, k_b, c_b) normal to it, the contact stiffness k_H
    between them, the normal and friction forces F_N, F_f (eq. 4) and, in the inset,
    the sliding velocity V at the angle of attack theta_A (eq. 1). Values in SI."""
    th = float(prm.theta)
    fig, ax = plt.subplots(figsize=(8.2, 4.6))
    ax.set_aspect("equal")
    ax.axis("off")
    # the disk surface, sliding at V
    ax.fill_between([-1.9, 1.9], -0.12, 0.0, color="0.85")
    ax.annotate("", xy=(1.75, -0.06), xytext=(1.05, -0.06), arrowprops=dict(arrowstyle="->", lw=1.2))
    ax.text(1.4, -0.22, rf"disk, $V$ = {prm.V:.3g} m/s", ha="center", va="top")
    a_mass, u = _schematic_mode_a(ax, prm, th)
    b_mass = _schematic_mode_b(ax, prm)
    _schematic_forces(ax, prm, a_mass, u, b_mass)
    _schematic_inset(ax, prm)
    ax.set_xlim(-1.95, 1.95)
    ax.set_ylim(-1.35, 1.6)
    fig.tight_layout()
    # what the drawing shows, for the caption's data link (savefig): the parameters, SI units
    from brakelib.model.params import FIELDS
    fig.brakelib_data = {k: [float(getattr(prm, k))] for k in FIELDS}
    return fig


def _special_labels(special, values, span: float) -> list[tuple[float, float, str]]:
    """One label per cluster of special points of one type closer than 3% of the
    axis ``span`` (a period-doubling cascade accumulates): ``(x, y, text)`` at the
    cluster's first point, "PD x4" for four doublings."""
    pts = sorted(((sp.value, y, sp.type) for sp, y in zip(special, values)), key=lambda p: (p[2], p[0]))
    out: list[list] = []
    for x, y, typ in pts:
        if out and out[-1][2] == typ and x - out[-1][3] <= 0.03 * span:
            out[-1][4] += 1
            out[-1][3] = x
        else:
            out.append([x, y, typ, x, 1])
    return [(x, y, typ if n == 1 else f"{typ} x{n}") for x, y, typ, _, n in out]


def branch_labels(branches, names=None) -> list[str]:
    """Legend labels of continued branches: ``names`` where given, else "equilibrium"
    or "<k>-crossing cycle", a repeated label numbered ("1-crossing cycle, 2nd
    branch"), so that no two branches share a legend entry."""
    names = list(names or [])
    out, count = [], {}
    for k, br in enumerate(branches):
        lab = names[k] if k < len(names) and names[k] else (
            "equilibrium" if br.kind == "equilibrium" else f"{br.crossings}-crossing cycle")
        count[lab] = count.get(lab, 0) + 1
        n = count[lab]
        out.append(lab if n == 1 else f"{lab}, {n}{'nd' if n == 2 else 'rd' if n == 3 else 'th'} branch")
    return out


def continuation_branches(branches, diagram=None, coord: str = "y_a", xlabel: str = "mu_s", special=(),
                          title: str = "", ax=None, names: Sequence[str] | None = None):
    """Continued branches over a parameter (:mod:`brakelib.dynamics.continuation`):
    each periodic branch's section points (coordinate ``coord``), stable solid,
    unstable dashed, equilibria in grey, over the brute-force Poincare diagram
    ``diagram`` (same plane) if given; ``special`` points marked and labelled (a
    cluster of one type once, e.g. "PD x4"). ``names`` label the branches in the
    legend (:func:`branch_labels`); the legend goes below the axes."""
    i = STATE_NAMES.index(coord)
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.4))
    else:
        fig = ax.figure
    if diagram is not None:
        xs, ys = diagram.scatter(i)
        ax.plot(xs, ys, ".", ms=1.2, color="0.6", alpha=0.6, label="brute force (simulation)")
    labels = branch_labels(branches, names)
    for b_i, br in enumerate(branches):
        v = br.values
        color = "0.3" if br.kind == "equilibrium" else f"C{b_i % 10}"
        S = br.points[0].orbit.points.shape[0] if br.kind == "periodic" else 1
        stab = br.stable
        k0 = br.points[0].orbit.index if br.kind == "periodic" else None
        for s in range(S):
            # points that were moved to another section (orbits.resection) are not on this plane: left out
            y = np.array([p.state[i] if br.kind == "equilibrium" else
                          (p.orbit.points[s, i] if p.orbit.index == k0 and s < p.orbit.points.shape[0] else np.nan)
                          for p in br.points])
            for flag, ls in ((True, "-"), (False, "--")):
                # join each run to its neighbour so that the line is continuous at stability changes
                m = stab == flag
                m2 = m | np.roll(m, 1) | np.roll(m, -1)
                yy = np.where(m2, y, np.nan)
                lab = None
                if s == 0 and flag:
                    lab = labels[b_i]
                ax.plot(v, yy, ls, color=color, lw=1.2 if flag else 0.9, label=lab)
    ys = [sp.state[i] if sp.state is not None else np.nan for sp in special]
    for sp, y in zip(special, ys):
        ax.plot([sp.value], [y], "o", ms=4, mfc="none", color="k")
    lo, hi = ax.get_xlim()
    for x, y, text in _special_labels(special, ys, hi - lo):
        ax.annotate(text, (x, y), textcoords="offset points", xytext=(3, 4), fontsize=9)
    ax.set_xlabel(label(xlabel))
    ax.set_ylabel(label(coord) + " on the section")
    ax.set_title(title)
    fig.tight_layout()
    # the brute-force diagram fills the axes: the legend goes below (inside, for an axes of a larger figure)
    legend(ax, "below" if len(fig.axes) == 1 else "best", ncol=3)
    return fig


def orbits_in_phase_plane(background, orbits, labels, x: str = "y_a", y: str = "v_a", title: str = ""):
    """Periodic orbits (each an (N, 4) state array over one period) drawn over a
    ``background`` trajectory (e.g. the chaotic attractor) in the (x, y) plane."""
    i, j = STATE_NAMES.index(x), STATE_NAMES.index(y)
    fig, ax = plt.subplots(figsize=(6.0, 4.6))
    ax.plot(background[:, i], background[:, j], ",", color="0.6", alpha=0.5)
    for k, (Y, lab) in enumerate(zip(orbits, labels)):
        ax.plot(Y[:, i], Y[:, j], "-", color=f"C{k}", lw=1.4, label=lab)
    ax.set_xlabel(label(x))
    ax.set_ylabel(label(y))
    ax.set_title(title)
    fig.tight_layout()
    legend(ax, "below", ncol=2)  # the attractor fills the plane
    return fig


def exact_boundaries(curve, boundaries, labels, xlabel: str = "theta_deg", title: str = "", points=()):
    """The paper's criteria, eq. (19) (solid) and eq. (21) (dashed), of a
    :class:`~brakelib.criteria.CriticalCurve` beside exact bifurcation curves.

    Each of ``boundaries`` is either a one-parameter run at each outer value
    (:class:`~brakelib.dynamics.continuation.TwoParameterCurve`: markers joined) or a
    curve continued as a curve, ``(outer, inner)`` arrays in arclength order (a line);
    ``points`` are ``(outer, inner, name)`` codimension-two points, marked and named.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    s, n = curve.arrays()
    ax.plot(curve.values, s, "-", color="k", label="stiffness coupling, eq. (19)")
    if np.any(np.isfinite(n)):
        ax.plot(curve.values, n, "--", color="k", label="negative sliding, eq. (21)")
    for i, (b, lab) in enumerate(zip(boundaries, labels)):
        if hasattr(b, "outer_values"):
            ax.plot(b.outer_values, b.values, ["o-", "s-", "D-"][i % 3], color=f"C{i}", ms=4, label=lab)
        else:
            ax.plot(*b, ["-", "-.", ":"][i % 3], color=f"C{i}", label=lab)
    _mark_points(ax, points)
    ax.set_xlabel(label(xlabel))
    ax.set_ylabel(r"static friction $\mu_s$ (–)")
    ax.set_title(title)
    fig.tight_layout()
    legend(ax, "below", ncol=2)
    return fig


def _mark_points(ax, points) -> None:
    """Codimension-two points ``(outer, inner, name)``, each a black star named in the legend."""
    for x, y, name in points:
        ax.plot(x, y, "k*", ms=9, label=name)


#: The name of each kind of curve in two parameters, for legends.
CURVE_NAMES = {"HB": "Hopf curve", "LPC": "fold-of-cycles curve", "PD": "period-doubling curve",
               "NS": "Neimark-Sacker curve"}


def continued_curves(curves, title: str = ""):
    """Curves continued in two parameters (:class:`~brakelib.dynamics.hopf_curve.HopfCurve`,
    :class:`~brakelib.dynamics.cycle_curves.CycleCurve`), the first parameter (e.g.
    mu_s) against the second, each codimension-two point on them marked and named.

    Parameters
    ----------
    curves : sequence of HopfCurve or CycleCurve
        Curves in the same two parameters (``params``), drawn in arclength order.
    title : str
        The axes' title.

    Returns
    -------
    matplotlib.figure.Figure
        One axes: ``params[1]`` on x, ``params[0]`` on y.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for i, c in enumerate(curves):
        ax.plot(c.b, c.a, ["-", "--", "-.", ":"][i % 4], color=f"C{i}",
                label=CURVE_NAMES[c.kind] + " (continued)")
    _mark_points(ax, [(sp.b, sp.a, f"{sp.type}: {sp.name}") for c in curves for sp in c.special])
    a_name, b_name = curves[0].params
    ax.set_xlabel(label(b_name))
    ax.set_ylabel(label(a_name))
    ax.set_title(title)
    fig.tight_layout()
    legend(ax, "below", ncol=2)
    return fig


def hopf_curve_l1(curves, titles):
    """The first Lyapunov coefficient l1 along Hopf curves continued as curves
    (:class:`~brakelib.dynamics.hopf_curve.HopfCurve`), one panel per curve against its
    second parameter, with the zero line (a Bautin point, where the Hopf point turns
    subcritical, lies on it) and each codimension-two point found marked and named. l1
    has Kuznetsov's normalisation (<q, q> = 1 in the state's units): its sign, not its
    size, is what compares between brakes."""
    fig, axes = plt.subplots(1, len(curves), figsize=(3.4 * len(curves), 3.6), squeeze=False)
    for ax, c, title in zip(axes[0], curves, titles):
        ax.axhline(0.0, color="0.6", lw=0.8, label=r"$l_1 = 0$ (Bautin point)")
        ax.plot(c.b, c.l1, "-", color="C0", label=r"$l_1$ along the Hopf curve")
        for sp in c.special:
            ax.plot(sp.b, 0.0 if math.isnan(sp.l1) else sp.l1, "k*", ms=9, label=f"{sp.type}: {sp.name}")
        ax.set_xlabel(label(c.params[1]))
        ax.set_ylabel(r"first Lyapunov coefficient $l_1$ (sign: criticality)")
        ax.set_title(title)
    fig.tight_layout()
    for ax in axes[0]:
        legend(ax, "below")
    return fig


def lambda1_neighbourhood(x, y, lambda1, chaotic, marks=(), xlabel: str = "c_b", ylabel: str = "damping",
                          title: str = ""):
    """lambda_1 (1/s) over a fine two-parameter grid (``lambda1``, ``chaotic``: shape
    (y.size, x.size); NaN where a point diverged), coloured on a linear scale (white at 0),
    with the non-chaotic points circled and ``marks`` ((x, y, text) triples) drawn as
    labelled crosses: the real brake's neighbourhood of its 10% damping point."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    lam = np.asarray(lambda1, dtype=float)
    chaotic = np.asarray(chaotic, dtype=bool)
    if lam.shape != (y.size, x.size) or chaotic.shape != lam.shape:
        raise ValueError(f"lambda1 and chaotic must have shape (y.size, x.size) = {(y.size, x.size)}, "
                         f"got {lam.shape} and {chaotic.shape}")
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    finite = lam[np.isfinite(lam)]
    lo = min(float(finite.min()) if finite.size else 0.0, -1e-12)
    hi = max(float(finite.max()) if finite.size else 0.0, 1e-12)
    norm = mpl.colors.TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi)  # linear, white at 0
    mesh = ax.pcolormesh(x, y, lam, shading="nearest", cmap="RdBu_r", norm=norm)
    fig.colorbar(mesh, ax=ax, label=r"$\lambda_1$ (1/s)")
    yy, xx = np.nonzero(~chaotic)
    ax.plot(x[xx], y[yy], "o", mfc="none", mec="k", ms=4, label=f"not chaotic ({(~chaotic).mean():.0%} of the grid)")
    for k, (mx, my, text) in enumerate(marks):
        ax.plot([mx], [my], "x", color="lime", ms=9, mew=2)
        ax.annotate(text, (mx, my), textcoords="offset points", xytext=(-60 if k % 2 == 0 else 8, 10 if k % 2 == 0 else -18),
                    fontsize=9, color="k", bbox=dict(boxstyle="round,pad=0.2", fc="white", alpha=0.85, lw=0))
    ax.set_xlabel(label(xlabel))
    ax.set_ylabel(label(ylabel))
    ax.set_title(title)
    fig.tight_layout()
    legend(ax, "below")
    return fig


def squeal_spectrogram(spec, title: str = "", range_db: float = 80.0, f_max: float | None = None):
    """A sound's spectrogram (:func:`brakelib.dynamics.audio.spectrogram`): time (s
    of sound) across, frequency (kHz) up to ``f_max`` Hz (default: 1.2 times the
    highest frequency within ``range_db`` of the peak, at most the Nyquist
    frequency), power spectral density in dB re 1 (full scale)^2/Hz as colour over
    the top ``range_db`` dB. For a transposed sound
    (:class:`brakelib.model.sound.SquealAudio`) time and frequency are the sound's:
    say the factor in ``title``. The figure's data link holds f, t and the dB grid."""
    f = np.asarray(spec.f, dtype=float)
    t = np.asarray(spec.t, dtype=float)
    S = np.asarray(spec.Sxx, dtype=float)
    if S.shape != (f.size, t.size):
        raise ValueError(f"spec.Sxx must have shape (f.size, t.size) = {(f.size, t.size)}, got {S.shape}")
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    top = float(S.max())
    if f_max is None:
        loud = np.nonzero(S.max(axis=1) > top - range_db)[0]
        f_max = min(1.2 * f[loud[-1]], f[-1]) if loud.size and f[loud[-1]] > 0 else f[-1]
    mesh = ax.pcolormesh(t, f / 1e3, S, shading="nearest", cmap="magma", vmin=top - range_db, vmax=top,
                         rasterized=True)
    ax.set_ylim(0, f_max / 1e3)
    fig.colorbar(mesh, ax=ax, label="power (dB)")
    ax.set_xlabel(label("t"))
    ax.set_ylabel(r"$f$ (kHz)")
    ax.grid(False)
    ax.set_title(title)
    fig.tight_layout()
    fig.brakelib_data = {"f_hz": f, "t_s": t, "power_db": S}
    return fig


def squeal_player(sound, name: str, title: str, source: str = "") -> None:
    """Show a squeal as a chapter shows it: an offline player (a data-URI ``<audio>``
    element, :func:`brakelib.dynamics.audio.audio_html`, with the sound's caption:
    quantity, gain, transposition, dominant frequency, SAE J2521 band) and under it
    its spectrogram (:func:`squeal_spectrogram`) as a numbered figure with its data.

    Parameters
    ----------
    sound : SquealAudio
        From :func:`brakelib.model.sound.squeal_audio`.
    name : str
        File stem of the spectrogram's PNG and data.
    title : str
        The spectrogram's title (say which brake and setting).
    source : str
        The notebook and parameters that made it (:func:`brakelib.book.paper.made_by`).
    """
    from IPython.display import HTML, display

    from brakelib.dynamics import audio

    display(HTML(audio.audio_html(sound, sound.caption())))
    fig = squeal_spectrogram(audio.spectrogram(sound), title)
    savefig(fig, name, source=source,
            caption=(f"Spectrogram of the sound above ({sound.transpose_text}): look for a few sharp lines, a "
                     "periodic squeal, or a broad smear between them, chaos."))


def contact_comparison(cases, title: str = ""):
    """lambda_1 (+- 2 standard errors) of the bilateral and the unilateral contact at
    each damping scale (:func:`brakelib.studies.contact.compare_contacts`), each point
    labelled with the motion read there."""
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for k, (attr, name, marker) in enumerate((("bilateral", "bilateral contact (the paper's)", "o"),
                                               ("unilateral", "unilateral contact (can open)", "s"))):
        x = np.array([c.damping for c in cases]) * (1.0 + 0.04 * (2 * k - 1))
        runs = [getattr(c, attr) for c in cases]
        lam = np.array([r.spectrum.exponents[0] for r in runs])
        err = np.array([r.spectrum.stderr[0] for r in runs])
        ax.errorbar(x, lam, yerr=2 * err, fmt=marker, ms=6, capsize=3, color=f"C{k}", label=name)
        for xi, li, r in zip(x, lam, runs):
            ax.annotate(r.motion.kind, (xi, li), textcoords="offset points", xytext=(6, 6 - 14 * k), fontsize=9,
                        color=f"C{k}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("damping scale (x nominal, both modal dampings)")
    ax.set_ylabel(r"$\lambda_1$ (1/s), $\pm 2$ standard errors")
    ax.set_title(title)
    legend(ax, "below", ncol=2)
    fig.tight_layout()
    return fig


def propensity_convergence(results, titles: Sequence[str] = ("",)):
    """The running estimate of each outcome's occurrence (%) against the number of
    samples, with its 95% Wilson band, one panel per propensity study
    (:class:`~brakelib.studies.propensity.PropensityResult`): the band narrows like
    1/sqrt(n), and an estimate that still drifts at the right edge needs more samples."""
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    fig, axes = plt.subplots(1, len(results), figsize=(min(8.2, 4.1 * len(results)), 3.8), squeeze=False, sharey=True)
    for k, (ax, res, title) in enumerate(zip(axes[0], results, titles)):
        for j, (name, c) in enumerate(res.convergence.items()):
            if c.n.size == 0:
                continue
            ax.plot(c.n, 100 * c.estimate, lw=1.5, color=f"C{j}", label=name.replace("_", " "))
            ax.fill_between(c.n, 100 * c.low, 100 * c.high, color=f"C{j}", alpha=0.2, lw=0)
        ax.set_xscale("log")
        ax.set_xlabel("number of samples $n$")
        if k == 0:
            ax.set_ylabel("occurrence (%), 95% Wilson band")
        ax.set_ylim(-2, 102)
        ax.set_title(title)
    fig.tight_layout()
    legend(axes[0][0], "below", ncol=2)
    return fig


_MATRIX_UNITS = {"p": " psi", "V": " m/s"}


def occurrence_over_matrix(tables, titles: Sequence[str]):
    """An outcome's occurrence (%) over two axes of the operating matrix
    (:class:`~brakelib.studies.propensity.MatrixOccurrence` with axes (x, lines), pooled
    over the others), one panel per table: the first axis along x, one line per value
    of the second, with 95% Wilson intervals as bars. Read across a panel for how the
    friction level (say) drives the occurrence, down the lines for the pressure."""
    fig, axes = plt.subplots(1, len(tables), figsize=(min(8.2, 4.1 * len(tables)), 3.9), squeeze=False, sharey=True)
    for k, (ax, t, title) in enumerate(zip(axes[0], tables, titles)):
        if len(t.axes) != 2:
            raise ValueError(f"occurrence_over_matrix: needs two axes per table, got {t.axes}")
        x, lines = t.values
        for j, v in enumerate(lines):
            occ = 100 * t.occurrence[:, j]
            err = np.vstack([occ - 100 * t.ci_low[:, j], 100 * t.ci_high[:, j] - occ])
            ax.errorbar(x, occ, yerr=err, fmt="-o", ms=3.5, lw=1.2, capsize=2,
                        color=plt.cm.viridis(0.9 * j / max(1, lines.size - 1)),
                        label=f"{t.axes[1]} = {v:g}{_MATRIX_UNITS.get(t.axes[1], '')}")
        ax.set_xlabel(label(t.axes[0]))
        if k == 0:
            ax.set_ylabel(f"{t.outcome.replace('_', ' ')} (%)")
        ax.set_ylim(-2, 102)
        ax.set_title(title)
    fig.tight_layout()
    legend(axes[0][0], "below", ncol=min(5, len(tables[0].values[1])))
    return fig


def sobol_ranking(table, outputs: Sequence[str], titles: Sequence[str]):
    """First-order (S1) and total (ST) Sobol indices of each output
    (:class:`~brakelib.studies.sensitivity.SobolTable`), one panel per output, the
    parameters ranked by ST (largest on top) with 95% bootstrap intervals: ST much
    above S1 means the parameter acts through interactions."""
    fig, axes = plt.subplots(1, len(outputs), figsize=(min(8.2, 3.9 * len(outputs)), 3.9), squeeze=False)
    for ax, out, title in zip(axes[0], outputs, titles):
        idx = table.indices.get(out)
        if idx is None:
            ax.text(0.5, 0.5, f"undefined:\n{table.reasons.get(out, '')}", ha="center", va="center",
                    transform=ax.transAxes, fontsize=9, wrap=True)
            ax.set_axis_off()
            continue
        names = table.ranking(out)[::-1]
        y = np.arange(len(names))
        for dy, attr, colour, name in ((0.18, "ST", "C0", "total index $S_T$"), (-0.18, "S1", "C1", "first-order index $S_1$")):
            val = np.array([getattr(idx[n], attr) for n in names])
            lo = np.array([getattr(idx[n], attr + "_low") for n in names])
            hi = np.array([getattr(idx[n], attr + "_high") for n in names])
            ax.barh(y + dy, val, height=0.34, color=colour, label=name,
                    xerr=np.vstack([np.clip(val - lo, 0, None), np.clip(hi - val, 0, None)]), capsize=2)
        ax.set_yticks(y, names)
        ax.set_xlim(-0.05, 1.05)
        ax.set_xlabel("Sobol index (–)")
        ax.set_title(title)
    fig.tight_layout()
    legend(axes[0][0], "below", ncol=2)
    return fig
