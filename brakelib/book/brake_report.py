"""One report for any brake: the book's analyses, run for one parameter set, as a
standalone HTML page with its figures and data files in its own folder.

:func:`brake_report` renders what :func:`brakelib.studies.brake_analysis.analyse_brake`
computes for a :class:`~brakelib.model.params.Params` (the list of analyses is in that
module's docstring), one section per analysis, each heading followed by its table and
then its figures:

1. the closed-form criteria, eqs. (8)-(21), and the eigen loci over mu_s;
2. the Lyapunov spectrum at the brake's mu_s (1/s) with its standard errors and its
   convergence check; 2b. the squeal as sound, with its spectrogram;
3. the Poincare section on y_b;
4-5. the periods on the section over mu_s (the bifurcation diagram) and the chaos onset;
6. the suppression table (Table 2 for this brake);
7. the branches over mu_s by numerical continuation, with their special points, and
   (7b) the Hopf curve and the first cycle curves in (mu_s, p) with their
   codimension-two points;
8. with a scatter file, how often it squeals: the occurrences with 95% Wilson
   intervals, their convergence, the Sobol indices and the robust suppression table.

Horizons are counted in sprag-mode periods 2 pi sqrt(m_a / k_a), so the same
options serve a 1 Hz and a 3 kHz brake. The folder holds ``index.html``, one PNG
and one data file (CSV/NPZ) per figure, and ``summary.json`` (every number shown).
"""
from __future__ import annotations

import html
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from brakelib.book import plotting
from brakelib.book.report import fmt
from brakelib.model.params import Params
from brakelib.studies.brake_analysis import BrakeAnalysis, ReportSettings, analyse_brake

__all__ = ["ReportSettings", "ReportResult", "brake_report"]


@dataclass
class ReportResult:
    """Where the report went (``folder``, ``index``), how long each part took (s)
    and every number in it (``summary``)."""

    folder: Path
    index: Path
    seconds: dict[str, float] = field(default_factory=dict)
    summary: dict[str, Any] = field(default_factory=dict)


def _finite(v):
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_finite(x) for x in v]
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, np.integer):
        return int(v)
    return v


def _fmt(v, digits: int = 4) -> str:
    return fmt(v, digits)


class _Page:
    """The report page being written: its folder, its HTML sections in order and the
    figures saved so far (stem, caption, data file)."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.sections: list[str] = []
        self.figures: list[tuple[str, str, str]] = []

    def add(self, text: str) -> None:
        self.sections.append(text)

    def figure(self, fig, stem: str, caption: str, data: dict) -> None:
        """Save ``fig`` as ``stem.png`` with its data file and add it to the page."""
        fig.savefig(self.folder / f"{stem}.png", bbox_inches="tight", dpi=110)
        plt.close(fig)
        data_file = plotting._write_data(self.folder, stem, data)
        self.figures.append((stem, caption, data_file))
        self.add(f'<figure><img src="{stem}.png" alt="{html.escape(caption)}">'
                 f'<figcaption>{html.escape(caption)} Data: <a href="{data_file}">{data_file}</a>.</figcaption></figure>')

    @staticmethod
    def table(rows) -> str:
        body = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
        return f"<table>{body}</table>"


def criteria_text(a: BrakeAnalysis) -> str:
    """The closed-form criteria's verdict at the brake's mu_s, in words."""
    c = a.criteria
    if c.lowest is None:
        return "no criterion gives a critical friction: chaotic squeal not predicted"
    return (f"mu_s = {_fmt(a.params.mu_s)} {'above' if c.predicted else 'below'} mu_crit = {_fmt(c.lowest)}: "
            + ("chaotic squeal possible" if c.predicted else "chaotic squeal not predicted"))


def _criteria_html(page: _Page, a: BrakeAnalysis, name: str) -> None:
    c, v = a.criteria, a.criteria.values
    s19, s21 = c.stiffness, c.negative_sliding
    page.add("<h2>1. Closed-form criteria (eqs. 8-21)</h2>" + page.table([
        ("critical sliding ratio zeta_c (eq. 10)", _fmt(v["zeta_c"])),
        ("stick slope k_mu1, sliding slope k_mu2 (eq. 22)", f"{_fmt(v['k_mu1'])}, {_fmt(v['k_mu2'])}"),
        ("squeal frequency at mu_s (Hz, linear, eq. 13)", _fmt(v["squeal_frequency_hz"])),
        ("growth rate at mu_s, structural damping (1/s)", _fmt(v["growth_rate_1_s"])),
        ("mu_crit, stiffness coupling (eq. 19)", _fmt(s19.value) + (f" ({s19.reason})" if s19.reason else "")),
        ("mu_crit, negative sliding (eq. 21)", _fmt(s21.value) + (f" ({s21.reason})" if s21.reason else "")),
        ("verdict", criteria_text(a))]))
    scan = c.scan
    page.figure(plotting.eigen_loci(scan, name), "eigen_loci",
                "Growth rate, frequency, discriminant and modal damping against friction.",
                {"mu": scan.mu, "growth_closed_1_s": scan.sigma_closed, "omega_closed_rad_s": scan.omega_closed,
                 "Delta": scan.Delta, "c_si_N_s_m": scan.c_si, "c_eff_N_s_m": scan.c_eff})


def _spectrum_html(page: _Page, a: BrakeAnalysis, name: str) -> None:
    spec = a.spectrum
    page.add("<h2>2. Lyapunov spectrum at mu_s</h2>" + page.table([
        ("exponents (1/s)", ", ".join(_fmt(e) for e in spec.exponents)),
        ("standard errors (1/s)", ", ".join(_fmt(e, 2) for e in spec.stderr)),
        ("Kaplan-Yorke dimension", _fmt(spec.kaplan_yorke_dimension)),
        ("chaotic (lambda_1 beyond 2 s.e. and the zero exponent, over the record and its second half)",
         f"{bool(spec.chaotic)} (lambda_1 {_fmt(spec.lambda1)} against {_fmt(spec.chaos_threshold)} 1/s)"),
        ("sustained to the end of the record", str(bool(spec.sustained))),
        ("converged", f"{spec.converged}: {spec.convergence.text()}"),
        ("horizons", f"{_fmt(a.t_transient)} s transient, {_fmt(a.t_lyapunov)} s averaged, dt = {_fmt(spec.dt)} s")]))
    page.figure(plotting.lyapunov_convergence([spec], [f"{name}, mu_s = {_fmt(a.params.mu_s)}"]),
                "lyapunov_convergence", "Running estimates of the Lyapunov exponents.",
                {"t_s": spec.running_times,
                 **{f"lambda{i + 1}_1_s": spec.running[:, i] for i in range(spec.running.shape[1])}})


def _sound_html(page: _Page, a: BrakeAnalysis, name: str) -> None:
    """One second of the squeal as a player (data-URI WAV, offline) with its
    spectrogram, or why there is none."""
    from brakelib.dynamics import audio

    if a.sound is None:
        page.add(f"<h2>2b. The squeal as sound</h2><p>no sound: {html.escape(a.sound_reason)}</p>")
        return
    page.add("<h2>2b. The squeal as sound</h2>" + audio.audio_html(a.sound, a.sound.caption()))
    spec = a.spectrogram
    page.figure(plotting.squeal_spectrogram(spec, f"{name}: {a.sound.transpose_text}"), "spectrogram",
                "Spectrogram of the sound: a few sharp lines for periodic squeal, a broad smear for chaos.",
                {"f_hz": spec.f, "t_s": spec.t, "power_db": spec.Sxx})


def _section_html(page: _Page, a: BrakeAnalysis) -> None:
    sec = a.section
    page.add(f"<h2>3. Poincare section</h2><p>{html.escape(a.verdict.motion.text)}</p>")
    page.figure(plotting.poincare_maps([sec], [f"y_b = {a.plane:.4g} m"], ncols=1), "poincare_section",
                f"Poincare section on y_b = {a.plane:.4g} m (both crossing directions), {len(sec.points)} points.",
                {"points": sec.points})


def _periods_html(page: _Page, a: BrakeAnalysis, name: str) -> None:
    on = a.onset
    onset_text = (f"mu_s = {_fmt(on.value)} +- {_fmt(on.tolerance / 2, 2)}" if on.found else f"not found: {on.reason}")
    page.add("<h2>4-5. Periods and chaos onset in mu_s</h2>" + page.table([
        ("lambda_1 onset (lambda_1 > 2 s.e. over the record and its second half)", onset_text),
        ("periods on the section (0 = aperiodic)", ", ".join(f"{k}: {v}" for k, v in a.periods.items()))]))
    xs, ys = a.diagram.scatter(2)
    mu_lo, mu_hi = a.mu_range
    page.figure(plotting.bifurcation(a.diagram, "v_a", title=f"{name}: Poincare points on y_b = {a.plane:.4g} m"),
                "bifurcation", f"Bifurcation diagram over mu_s = {_fmt(mu_lo)}..{_fmt(mu_hi)}, swept downwards "
                "with continuation.", {"mu_s": xs, "v_a_m_s": ys})


def _suppression_html(page: _Page, a: BrakeAnalysis) -> None:
    page.add(f"<h2>6. Suppression: the change of each parameter that lifts mu_crit to {_fmt(a.settings.target)}</h2>"
             f"<p>criterion: {html.escape(a.criterion)}</p>"
             + plotting.suppression_html(a.suppression, paper=False, params=a.params))


def _branches_html(page: _Page, a: BrakeAnalysis, name: str) -> dict:
    """Section 7 and its summary."""
    an, (b_lo, b_hi) = a.branches, a.branch_range
    if an is None:
        page.add(f"<h2>7. Branches by continuation</h2><p>continuation failed: {html.escape(a.branches_reason)}</p>")
        return {"computed": False, "reason": a.branches_reason}
    rows = [(f"{sp.type} at mu_s", _fmt(sp.value, 6) + (
        f" (l1 = {_fmt(sp.lyapunov_coefficient)}: "
        f"{'supercritical' if sp.lyapunov_coefficient < 0 else 'subcritical'})"
        if sp.type == "HB" and sp.lyapunov_coefficient is not None else "")) for sp in an.special]
    page.add("<h2>7. Branches by continuation</h2>" + (page.table(rows) if rows else
             "<p>no Hopf, fold, period-doubling or Neimark-Sacker point in the range</p>"))
    fig = plotting.continuation_branches(an.branches, special=an.special, title=f"{name}: branches over mu_s (continuation)")
    fig.axes[0].set_xlim(b_lo, b_hi)
    periodic = [b for b in an.branches if b.kind == "periodic"]
    data = {f"branch{i}_{k}": v for i, b in enumerate(periodic)
            for k, v in (("mu_s", b.values), ("stable", b.stable.astype(float)),
                         ("y_a_m", np.array([p.orbit.points[0][0] for p in b.points])))}
    page.figure(fig, "branches", f"Equilibrium (grey) and periodic branches continued in mu_s = {_fmt(b_lo)}.."
                f"{_fmt(b_hi)} from each Hopf point: stable solid, unstable dashed; section points y_a on "
                "the plane v_a = 0.", data or {"mu_s": an.branches[0].values})
    return {"computed": True, "range": [b_lo, b_hi],
            "special": [{"type": sp.type, "value": sp.value, "accuracy": sp.accuracy,
                         "lyapunov_coefficient": sp.lyapunov_coefficient} for sp in an.special]}


def _curves_html(page: _Page, a: BrakeAnalysis, name: str) -> dict:
    """Section 7b and its summary: the curves in (mu_s, curve_param), their
    codimension-two points, and the curves that could not be continued."""
    param, (lo, hi) = a.settings.curve_param, a.curve_range
    head = f"<h2>7b. Curves in (mu_s, {html.escape(param)}) and their codimension-two points</h2>"
    rows = []
    for c in a.curves:
        found = "; ".join(f"{sp.type} ({sp.name}) at mu_s = {_fmt(sp.a, 6)}, {param} = {_fmt(sp.b)}"
                          for sp in c.special) or "none"
        rows.append((f"{plotting.CURVE_NAMES[c.kind]} ({len(c.points)} points, {param} {_fmt(c.b.min())}.."
                     f"{_fmt(c.b.max())}; ends: {c.stop[0]}, {c.stop[1]})", found))
    rows += [("not continued", why) for why in a.curves_failed]
    page.add(head + (page.table(rows) if rows else "<p>no curve: no special point to start from</p>"))
    if a.curves:
        fig = plotting.continued_curves(a.curves, title=f"{name}: curves in (mu_s, {param})")
        fig.axes[0].set_xlim(lo, hi)
        data = {f"{c.kind.lower()}_{k}": v for c in a.curves for k, v in ((param, c.b), ("mu_s", c.a))}
        page.figure(fig, "curves", f"The Hopf curve and the first fold-of-cycles, period-doubling and "
                    f"Neimark-Sacker curves of the cycles in section 7, continued in mu_s and {param} = "
                    f"{_fmt(lo)}..{_fmt(hi)}: look for the stars, the codimension-two points where a curve's "
                    "bifurcation changes character or meets another.", data)
    return {"computed": True, "param": param, "range": [lo, hi], "failed": list(a.curves_failed),
            "curves": [{"kind": c.kind, "n_points": len(c.points), "stop": list(c.stop),
                        "special": [sp.as_dict() for sp in c.special]} for c in a.curves]}


def _matrix_html(page: _Page, res, scatter) -> None:
    """Instability over the first two axes of the operating matrix (a figure), or over
    its one axis (a table)."""
    axes = list(scatter.matrix.axes)
    pair = tuple(axes[:2]) if len(axes) >= 2 else (axes[0],)
    t = res.by_matrix("instability", pair)
    if len(pair) == 1:
        page.add(page.table([(f"instability at {pair[0]} = {v:g}", f"{100 * o:.1f}% [{100 * lo:.1f}, {100 * hi:.1f}]")
                             for v, o, lo, hi in zip(t.values[0], t.occurrence, t.ci_low, t.ci_high)]))
        return
    page.figure(plotting.occurrence_over_matrix([t], [""]), "propensity_matrix",
                f"Occurrence of instability against {pair[0]}, one line per {pair[1]} (pooled over the other "
                "matrix axes), with 95% Wilson intervals.",
                {"x": np.repeat(t.values[0], t.values[1].size), "line": np.tile(t.values[1], t.values[0].size),
                 "occurrence": t.occurrence.ravel(), "ci_low": t.ci_low.ravel(), "ci_high": t.ci_high.ravel()})


def _propensity_html(page: _Page, res, scatter, params: Params, n: int) -> dict:
    """Section 8 (the occurrences of :func:`~brakelib.studies.brake_analysis.scatter_propensity`'s
    ``res`` for ``n`` samples of ``scatter``) and its summary."""
    matrix = bool(scatter.matrix.axes)
    page.add("<h2>8. How often will it squeal? (propensity under scatter)</h2>"
             f"<p>{n} brakes drawn from the scatter file ({html.escape(', '.join(scatter.names) or 'no parameter')}"
             + (f"; over its operating matrix of {scatter.matrix.n_cells} cells" if matrix else "")
             + ") by scrambled Sobol sampling (seed 0); 95% Wilson intervals.</p>"
             + page.table([(o.replace("_", " "), f"{100 * r.occurrence:.1f}% [{100 * r.ci_low:.1f}, "
                            f"{100 * r.ci_high:.1f}] of {r.n}") for o, r in res.outcomes.items()]))
    if res.sobol is not None:
        page.add("<p>Sobol indices (first order S1, total ST, 95% bootstrap half-widths), ranked by ST:</p>"
                 f"<pre>{html.escape(res.sobol.text())}</pre>")
    if res.robust:
        page.add(f"<p>Robust suppression: the change of each parameter's mean that keeps instability below "
                 f"{100 * res.robust[0].target:g}% at 95% confidence, beside eq. (19)'s deterministic change:</p>"
                 f"<pre>{html.escape(chr(10).join(r.text() for r in res.robust))}</pre>")
    page.figure(plotting.propensity_convergence([res], [""]), "propensity_convergence",
                "Running estimate of each occurrence against the number of samples, with its 95% Wilson band.",
                {f"{k}_{c}": getattr(v, c) for k, v in res.convergence.items() for c in ("n", "estimate", "low", "high")})
    if matrix:
        _matrix_html(page, res, scatter)
    return {"computed": True, **res.as_dict(), "scatter": scatter.with_means(params).as_dict()}


def _summary(a: BrakeAnalysis, name: str, figures, continuation: tuple[dict, dict], propensity: dict) -> dict:
    """Every number the page shows (``summary.json``), NaN and inf as null; ``continuation``
    the summaries of sections 7 and 7b."""
    spec, one, on = a.spectrum, a.verdict, a.onset
    return _finite({
        "name": name, "params": {k: getattr(a.params, k) for k in a.params.__dataclass_fields__},
        "settings": {k: getattr(a.settings, k) for k in a.settings.__dataclass_fields__},
        "criteria": a.criteria.values, "verdict": one.text, "criteria_verdict": criteria_text(a),
        "motion": {"kind": one.motion.kind, "period": one.motion.period, "frequency_hz": one.motion.frequency_hz,
                   "text": one.motion.text, "consistent_with_criteria": one.consistent},
        "spectrum": {"exponents_1_s": list(spec.exponents), "stderr_1_s": list(spec.stderr),
                     "kaplan_yorke_dimension": spec.kaplan_yorke_dimension, "chaotic": bool(spec.chaotic),
                     "sustained": bool(spec.sustained), "chaos_threshold_1_s": spec.chaos_threshold,
                     "converged": bool(spec.converged), "convergence": spec.convergence.as_dict()},
        "section": {"plane_y_b_m": a.plane, "n_points": int(len(a.section.points))},
        "bifurcation": {"periods": a.periods},
        "onset": {"found": bool(on.found), "value": on.value, "tolerance": on.tolerance, "reason": on.reason},
        "suppression": {"criterion": a.criterion, "rows": [
            {"parameter": r.parameter, "decrease_pct": r.decrease_pct, "increase_pct": r.increase_pct, "note": r.reason}
            for r in a.suppression.rows]},
        "branches": continuation[0],
        "curves": continuation[1],
        "propensity": propensity,
        "figures": [{"png": f"{s}.png", "caption": c, "data": d} for s, c, d in figures],
        "seconds": a.seconds,
    })


def _page_html(a: BrakeAnalysis, name: str, summary: dict, sections: list[str]) -> str:
    params_rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(_fmt(v) if isinstance(v, float) else str(v))}</td></tr>"
                          for k, v in summary["params"].items())
    st = a.settings
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>brakelib report: {html.escape(name)}</title>
<style>body{{font-family:sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;line-height:1.45}}
table{{border-collapse:collapse;margin:0.5rem 0 1rem}}td,th{{border:1px solid #ccc;padding:0.25rem 0.5rem;text-align:left;vertical-align:top}}
img{{max-width:100%}}figure{{margin:1rem 0}}figcaption{{font-size:0.92em;color:#333}}</style></head>
<body><h1>brakelib report: {html.escape(name)}</h1>
<p class="verdict"><b>{html.escape(a.verdict.text)}</b></p>
<p>Made by <code>brakelib report</code> (the analyses of the book's chapters, for this brake);
every number is in <a href="summary.json">summary.json</a>. Horizons: {st.transient_periods:g} sprag-mode periods
of transient, {st.lyapunov_periods:g} averaged (period {_fmt(a.period)} s).</p>
{''.join(sections)}
<h2>Parameters (SI units, angles in rad)</h2><table>{params_rows}</table>
</body></html>
"""


def brake_report(params: Params, folder: str | Path, settings: ReportSettings = ReportSettings(),
                 title: str | None = None, progress=None, scatter=None) -> ReportResult:
    """Run the book's analyses for ``params`` and write them as one HTML page.

    Parameters
    ----------
    params : Params
        The brake.
    folder : str or Path
        Output folder (created): ``index.html``, one PNG and one data file per figure,
        and ``summary.json``.
    settings : ReportSettings, optional
        Horizons (sprag-mode periods) and sizes.
    title : str, optional
        The report's name (default: the brake's).
    progress : callable, optional
        Called with the name of each analysis as it starts.
    scatter : Scatter, optional
        Part-to-part scatter (:func:`brakelib.studies.scatter.read_scatter`): adds section 8.

    Returns
    -------
    ReportResult
        Where the page went, the wall time of each analysis and every number shown.

    See Also
    --------
    brakelib.studies.brake_analysis.analyse_brake : the computing half.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    a = analyse_brake(params, settings, scatter=scatter, progress=progress)
    plotting.use_style()
    name = title or params.name
    page = _Page(folder)
    _criteria_html(page, a, name)
    _spectrum_html(page, a, name)
    _sound_html(page, a, name)
    _section_html(page, a)
    _periods_html(page, a, name)
    _suppression_html(page, a)
    branches = _branches_html(page, a, name) if settings.branch_points > 0 else {"computed": False}
    curves = (_curves_html(page, a, name) if a.branches is not None and settings.curve_param is not None
              else {"computed": False})
    propensity = ({"computed": False} if scatter is None else
                  _propensity_html(page, a.propensity, scatter, params, settings.propensity_samples))
    res = ReportResult(folder=folder, index=folder / "index.html", seconds=a.seconds)
    res.summary = _summary(a, name, page.figures, (branches, curves), propensity)
    (folder / "summary.json").write_text(json.dumps(res.summary, indent=2, allow_nan=False) + "\n")
    res.index.write_text(_page_html(a, name, res.summary, page.sections), encoding="utf-8")
    return res
