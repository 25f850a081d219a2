"""One report for any brake: the book's analyses, run for one parameter set, as a
standalone HTML page with its figures and data files in its own folder.

:func:`brake_report` runs, for a :class:`~brakelib.model.params.Params`:

1. the closed-form criteria, eqs. (8)-(21): zeta_c, k_mu1, k_mu2, the squeal
   frequency, mu_crit by stiffness coupling (eq. 19) and negative sliding (eq. 21);
2. the Lyapunov spectrum at the brake's mu_s (1/s) with its standard errors;
3. a Poincare section on y_b (the preset's plane, else the equilibrium's y_b, m);
4. a bifurcation diagram over mu_s (section points against mu_s);
5. the chaos onset in mu_s (lambda_1 > 2 standard errors);
6. the suppression table (Table 2 for this brake: the change of each parameter
   that lifts mu_crit above ``target``);
7. the branch diagram over mu_s by numerical continuation
   (:func:`brakelib.dynamics.continuation.analyse`): the equilibrium with its Hopf
   points, the cycle born at each, its folds, period doublings and Neimark-Sacker
   points (stable solid, unstable dashed), over the bifurcation diagram of 4;
8. with a scatter file (``scatter=``), how often it squeals
   (:func:`brakelib.studies.propensity.propensity`): the occurrence of instability,
   stiffness coupling and negative sliding with 95% Wilson intervals (over the
   file's operating matrix if it has one), their convergence, the Sobol indices of
   the smooth outputs and the robust suppression table.

Horizons are counted in sprag-mode periods 2 pi sqrt(m_a / k_a), so the same
options serve a 1 Hz and a 3 kHz brake. The folder holds ``index.html``, one PNG
and one data file (CSV/NPZ) per figure, and ``summary.json`` (every number shown).
"""
from __future__ import annotations

import html
import json
import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from brakelib.studies.verdict import motion_at, reconcile, section_plane
from brakelib.model.params import Params

__all__ = ["ReportSettings", "ReportResult", "brake_report"]


@dataclass(frozen=True)
class ReportSettings:
    """Horizons (in sprag-mode periods) and sizes of the report's computations.

    ``mu_range`` is the mu_s interval of the bifurcation diagram and the onset
    search (None: 0.7 to 1.1 times the brake's mu_s); ``dt`` the RK4 step in s
    (None: the library default for the brake); ``suppression_parameters`` the rows
    of the suppression table (None: all of Table 2's); ``branch_points`` the most
    points per continued branch (0: no branch diagram) and ``branch_doublings`` the
    period doublings followed by branch switching.
    """

    transient_periods: float = 300.0
    lyapunov_periods: float = 1500.0
    section_points: int = 256
    bifurcation_steps: int = 21
    bifurcation_points: int = 64
    onset_tol: float = 0.01
    mu_range: tuple[float, float] | None = None
    target: float = 1.0
    dt: float | None = None
    suppression_parameters: tuple[str, ...] | None = None
    branch_points: int = 400
    branch_doublings: int = 1
    propensity_samples: int = 10_000

    def __post_init__(self):
        for name in ("transient_periods", "lyapunov_periods", "onset_tol", "target"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r}: must be a finite number > 0")
        for name, lo, hi in (("section_points", 8, 100_000), ("bifurcation_steps", 2, 100_000),
                             ("bifurcation_points", 8, 100_000), ("branch_points", 0, 100_000),
                             ("branch_doublings", 0, 100_000), ("propensity_samples", 16, 10_000_000)):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or not lo <= v <= hi:
                raise ValueError(f"{name}={v!r}: must be an integer in [{lo}, {hi}]")
        if self.mu_range is not None:
            lo, hi = self.mu_range
            if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
                raise ValueError(f"mu_range={self.mu_range!r}: must be two finite numbers 0 < lo < hi")
        if self.dt is not None and not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt={self.dt!r}: must be a finite number > 0 (s)")

    def quick(self) -> "ReportSettings":
        """A quarter of every horizon and size (a first look in seconds)."""
        from dataclasses import replace

        return replace(self, transient_periods=self.transient_periods / 4, lyapunov_periods=self.lyapunov_periods / 4,
                       section_points=max(64, self.section_points // 4), bifurcation_steps=max(6, self.bifurcation_steps // 2),
                       onset_tol=max(self.onset_tol, 0.02), branch_points=min(self.branch_points, 200),
                       branch_doublings=0, propensity_samples=max(1024, self.propensity_samples // 4))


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
    from brakelib.book.report import fmt

    return fmt(v, digits)


def _sound(params, name: str, figure) -> str:
    """One second of the squeal as a player (data-URI WAV, offline) with its
    spectrogram (:func:`brakelib.model.sound.squeal_audio`), or why there is none."""
    from brakelib.book import plotting
    from brakelib.dynamics import audio
    from brakelib.model.sound import squeal_audio

    try:
        snd = squeal_audio(params, 1.0)
    except ValueError as e:
        return f"<p>no sound: {html.escape(str(e))}</p>"
    spec = audio.spectrogram(snd)
    figure(plotting.squeal_spectrogram(spec, f"{name}: {snd.transpose_text}"), "spectrogram",
           "Spectrogram of the sound: a few sharp lines for periodic squeal, a broad smear for chaos.",
           {"f_hz": spec.f, "t_s": spec.t, "power_db": spec.Sxx})
    return audio.audio_html(snd, snd.caption())


def _propensity_section(params: Params, scatter, n: int, figure, table) -> tuple[str, dict]:
    """Section 8's HTML (figures through ``figure``) and its summary: the closed-form
    outcomes of ``n`` samples of ``scatter`` (over its matrix, if any), Sobol indices
    and robust suppression (instability at the brake's own mu_s)."""
    from brakelib.book import plotting
    from brakelib.studies.propensity import CLOSED_FORM, propensity

    matrix = bool(scatter.matrix.axes)
    res = propensity(params, scatter, n, CLOSED_FORM, matrix=matrix, sobol=bool(scatter.names), robust=True)
    parts = [f"<p>{n} brakes drawn from the scatter file ({html.escape(', '.join(scatter.names) or 'no parameter')}"
             + (f"; over its operating matrix of {scatter.matrix.n_cells} cells" if matrix else "")
             + ") by scrambled Sobol sampling (seed 0); 95% Wilson intervals.</p>",
             table([(o.replace("_", " "), f"{100 * r.occurrence:.1f}% [{100 * r.ci_low:.1f}, {100 * r.ci_high:.1f}] "
                     f"of {r.n}") for o, r in res.outcomes.items()])]
    figure(plotting.propensity_convergence([res], [""]), "propensity_convergence",
           "Running estimate of each occurrence against the number of samples, with its 95% Wilson band.",
           {f"{k}_{c}": getattr(v, c) for k, v in res.convergence.items() for c in ("n", "estimate", "low", "high")})
    axes = list(scatter.matrix.axes)
    if matrix:
        pair = tuple(axes[:2]) if len(axes) >= 2 else (axes[0],)
        t = res.by_matrix("instability", pair)
        if len(pair) == 2:
            figure(plotting.occurrence_over_matrix([t], [""]), "propensity_matrix",
                   f"Occurrence of instability against {pair[0]}, one line per {pair[1]} (pooled over the other "
                   "matrix axes), with 95% Wilson intervals.",
                   {"x": np.repeat(t.values[0], t.values[1].size), "line": np.tile(t.values[1], t.values[0].size),
                    "occurrence": t.occurrence.ravel(), "ci_low": t.ci_low.ravel(), "ci_high": t.ci_high.ravel()})
        else:
            parts.append(table([(f"instability at {pair[0]} = {v:g}", f"{100 * o:.1f}% [{100 * lo:.1f}, {100 * hi:.1f}]")
                                for v, o, lo, hi in zip(t.values[0], t.occurrence, t.ci_low, t.ci_high)]))
    if res.sobol is not None:
        parts.append("<p>Sobol indices (first order S1, total ST, 95% bootstrap half-widths), ranked by ST:</p>"
                     f"<pre>{html.escape(res.sobol.text())}</pre>")
    if res.robust:
        parts.append(f"<p>Robust suppression: the change of each parameter's mean that keeps instability below "
                     f"{100 * res.robust[0].target:g}% at 95% confidence, beside eq. (19)'s deterministic change:</p>"
                     f"<pre>{html.escape(chr(10).join(r.text() for r in res.robust))}</pre>")
    return "".join(parts), {"computed": True, **res.as_dict(), "scatter": scatter.with_means(params).as_dict()}


def brake_report(params: Params, folder: str | Path, settings: ReportSettings = ReportSettings(),
                 title: str | None = None, progress=None, scatter=None) -> ReportResult:
    """Run the analyses listed in the module docstring for ``params`` and write
    ``folder/index.html`` with its figures, data files and ``summary.json``;
    ``scatter`` (a :class:`~brakelib.studies.scatter.Scatter`) adds section 8."""
    import matplotlib.pyplot as plt

    from brakelib.book import plotting
    from brakelib.design import suppression
    from brakelib.dynamics import bifurcation, lyapunov, onset
    from brakelib.dynamics import continuation as cont
    from brakelib.model import criteria, equations, friction, stability

    say = progress or (lambda msg: None)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    plotting.use_style()
    name = title or params.name
    period = equations.natural_period(params)
    t_tr = settings.transient_periods * period
    t_ly = settings.lyapunov_periods * period
    plane = section_plane(params)
    mu_lo, mu_hi = settings.mu_range or (0.7 * params.mu_s, 1.1 * params.mu_s)
    res = ReportResult(folder=folder, index=folder / "index.html")
    sections: list[str] = []
    figures: list[tuple[str, str, str]] = []

    def figure(fig, stem: str, caption: str, data: dict) -> None:
        fig.savefig(folder / f"{stem}.png", bbox_inches="tight", dpi=110)
        plt.close(fig)
        data_file = plotting._write_data(folder, stem, data)
        figures.append((stem, caption, data_file))
        sections.append(f'<figure><img src="{stem}.png" alt="{html.escape(caption)}">'
                        f'<figcaption>{html.escape(caption)} Data: <a href="{data_file}">{data_file}</a>.</figcaption></figure>')

    def table(rows) -> str:
        body = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
        return f"<table>{body}</table>"

    # 1. criteria ---------------------------------------------------------
    t0 = time.perf_counter()
    say("criteria")
    s19, s21 = criteria.mu_crit_stiffness(params), criteria.mu_crit_negative_sliding(params)
    ma = stability.modal_analysis(params)
    crit = {"zeta_c": friction.zeta_c(params), "k_mu1": friction.k_mu1(params), "k_mu2": friction.k_mu2(params),
            "squeal_frequency_hz": float(np.max(np.abs(np.asarray(ma.roots).imag))) / (2 * math.pi),
            "growth_rate_1_s": ma.sigma, "mu_crit_stiffness": s19.value, "mu_crit_stiffness_reason": s19.reason,
            "mu_crit_negative_sliding": s21.value, "mu_crit_negative_sliding_reason": s21.reason}
    lowest, lowest_eq = min([(v, e) for v, e in ((s19.value, "eq. 19"), (s21.value, "eq. 21")) if v is not None],
                            default=(None, None))
    verdict = ("no criterion gives a critical friction: chaotic squeal not predicted" if lowest is None else
               f"mu_s = {_fmt(params.mu_s)} {'above' if params.mu_s > lowest else 'below'} mu_crit = {_fmt(lowest)}: "
               + ("chaotic squeal possible" if params.mu_s > lowest else "chaotic squeal not predicted"))
    sections.append("<h2>1. Closed-form criteria (eqs. 8-21)</h2>" + table([
        ("critical sliding ratio zeta_c (eq. 10)", _fmt(crit["zeta_c"])),
        ("stick slope k_mu1, sliding slope k_mu2 (eq. 22)", f"{_fmt(crit['k_mu1'])}, {_fmt(crit['k_mu2'])}"),
        ("squeal frequency at mu_s (Hz)", _fmt(crit["squeal_frequency_hz"])),
        ("growth rate at mu_s, structural damping (1/s)", _fmt(crit["growth_rate_1_s"])),
        ("mu_crit, stiffness coupling (eq. 19)", _fmt(s19.value) + (f" ({s19.reason})" if s19.reason else "")),
        ("mu_crit, negative sliding (eq. 21)", _fmt(s21.value) + (f" ({s21.reason})" if s21.reason else "")),
        ("verdict", verdict)]))
    mus = np.linspace(0.0 if params.mu_s < 1 else 0.5 * params.mu_s, max(1.0, 1.2 * params.mu_s), 121)[1:]
    scan = stability.eigen_scan(params, mus)
    figure(plotting.eigen_loci(scan, name), "eigen_loci",
           "Growth rate, frequency, discriminant and modal damping against friction.",
           {"mu": scan.mu, "growth_closed_1_s": scan.sigma_closed, "omega_closed_rad_s": scan.omega_closed,
            "Delta": scan.Delta, "c_si_N_s_m": scan.c_si, "c_eff_N_s_m": scan.c_eff})
    res.seconds["criteria"] = time.perf_counter() - t0

    # 2. spectrum -----------------------------------------------------------
    t0 = time.perf_counter()
    say(f"Lyapunov spectrum ({settings.lyapunov_periods:g} periods)")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not converged")  # its own row below
        spec = lyapunov.lyapunov_spectrum(params, t_transient=t_tr, t_total=t_ly, dt=settings.dt, check=True)
    sections.append("<h2>2. Lyapunov spectrum at mu_s</h2>" + table([
        ("exponents (1/s)", ", ".join(_fmt(e) for e in spec.exponents)),
        ("standard errors (1/s)", ", ".join(_fmt(e, 2) for e in spec.stderr)),
        ("Kaplan-Yorke dimension", _fmt(spec.kaplan_yorke_dimension)),
        ("chaotic (lambda_1 beyond 2 s.e. and the zero exponent, over the record and its second half)",
         f"{bool(spec.chaotic)} (lambda_1 {_fmt(spec.lambda1)} against {_fmt(spec.chaos_threshold)} 1/s)"),
        ("sustained to the end of the record", str(bool(spec.sustained))),
        ("converged", f"{spec.converged}: {spec.convergence.text()}"),
        ("horizons", f"{_fmt(t_tr)} s transient, {_fmt(t_ly)} s averaged, dt = {_fmt(spec.dt)} s")]))
    figure(plotting.lyapunov_convergence([spec], [f"{name}, mu_s = {_fmt(params.mu_s)}"]), "lyapunov_convergence",
           "Running estimates of the Lyapunov exponents.",
           {"t_s": spec.running_times, **{f"lambda{i + 1}_1_s": spec.running[:, i] for i in range(spec.running.shape[1])}})
    res.seconds["spectrum"] = time.perf_counter() - t0

    # 2b. the squeal as sound ----------------------------------------------------
    t0 = time.perf_counter()
    say("sound")
    sections.append("<h2>2b. The squeal as sound</h2>" + _sound(params, name, figure))
    res.seconds["sound"] = time.perf_counter() - t0

    # 3. Poincare section -------------------------------------------------------
    t0 = time.perf_counter()
    say("Poincare section")
    motion, sec = motion_at(params, spec, t_tr, settings.section_points, plane, settings.dt)
    one = reconcile(params.mu_s, lowest, lowest_eq, motion)
    figure(plotting.poincare_maps([sec], [f"y_b = {plane:.4g} m"], ncols=1), "poincare_section",
           f"Poincare section on y_b = {plane:.4g} m (both crossing directions), {len(sec.points)} points.",
           {"points": sec.points})
    res.seconds["section"] = time.perf_counter() - t0

    # 4. bifurcation diagram over mu_s -------------------------------------------
    t0 = time.perf_counter()
    say(f"bifurcation diagram ({settings.bifurcation_steps} values of mu_s)")
    values = np.linspace(mu_hi, mu_lo, settings.bifurcation_steps)
    diag = bifurcation.bifurcation_diagram(params, "mu_s", values, plane="y_b", plane_value=plane, direction=0,
                                           t_transient=t_tr, n_points=settings.bifurcation_points, dt=settings.dt,
                                           continuation=True)
    xs, ys = diag.scatter(2)
    figure(plotting.bifurcation(diag, "v_a", title=f"{name}: Poincare points on y_b = {plane:.4g} m"), "bifurcation",
           f"Bifurcation diagram over mu_s = {_fmt(mu_lo)}..{_fmt(mu_hi)}, swept downwards with continuation.",
           {"mu_s": xs, "v_a_m_s": ys})
    periods = {f"{v:.4g}": int(p) for v, p in zip(diag.values, diag.periods)}
    res.seconds["bifurcation"] = time.perf_counter() - t0

    # 5. onset ---------------------------------------------------------------
    t0 = time.perf_counter()
    say("chaos onset")
    on = onset.chaos_onset(params, "mu_s", mu_lo, mu_hi, n_coarse=4, tol=settings.onset_tol, t_transient=t_tr,
                           t_total=t_ly / 2, dt=settings.dt)
    onset_text = (f"mu_s = {_fmt(on.value)} +- {_fmt(on.tolerance / 2, 2)}" if on.found else f"not found: {on.reason}")
    sections.append("<h2>4-5. Periods and chaos onset in mu_s</h2>" + table([
        ("lambda_1 onset (lambda_1 > 2 s.e. over the record and its second half)", onset_text),
        ("periods on the section (0 = aperiodic)", ", ".join(f"{k}: {v}" for k, v in periods.items()))]))
    res.seconds["onset"] = time.perf_counter() - t0

    # 6. suppression ------------------------------------------------------------
    t0 = time.perf_counter()
    say("suppression table")
    criterion = "negative-sliding" if s21.value is not None else "stiffness"
    rows = {} if settings.suppression_parameters is None else {"parameters": tuple(settings.suppression_parameters)}
    tab = suppression.suppression_table(params, target=settings.target, criterion=criterion, **rows)
    sections.append(f"<h2>6. Suppression: the change of each parameter that lifts mu_crit to {_fmt(settings.target)}</h2>"
                    f"<p>criterion: {html.escape(criterion)}</p>" + plotting.suppression_html(tab, paper=False, params=params))
    res.seconds["suppression"] = time.perf_counter() - t0

    # 7. branches by continuation ------------------------------------------------
    branch_summary: dict[str, Any] = {"computed": False}
    if settings.branch_points > 0:
        t0 = time.perf_counter()
        say("branches by continuation over mu_s")
        b_lo, b_hi = 0.5 * mu_lo, mu_hi
        st = cont.ContinuationSettings(max_points=settings.branch_points)
        try:
            an = cont.analyse(params, "mu_s", (b_lo, b_hi), start="hopf", max_doublings=settings.branch_doublings,
                              settings=st)
        except (RuntimeError, ValueError) as e:
            an, why = None, str(e)
        if an is not None:
            fig = plotting.continuation_branches(an.branches, special=an.special,
                                                 title=f"{name}: branches over mu_s (continuation)")
            fig.axes[0].set_xlim(b_lo, b_hi)
            periodic = [b for b in an.branches if b.kind == "periodic"]
            data = {f"branch{i}_{k}": v for i, b in enumerate(periodic)
                    for k, v in (("mu_s", b.values), ("stable", b.stable.astype(float)),
                                 ("y_a_m", np.array([p.orbit.points[0][0] for p in b.points])))}
            figure(fig, "branches", f"Equilibrium (grey) and periodic branches continued in mu_s = {_fmt(b_lo)}.."
                   f"{_fmt(b_hi)} from each Hopf point: stable solid, unstable dashed; section points y_a on "
                   "the plane v_a = 0.", data or {"mu_s": an.branches[0].values})
            rows = [(f"{sp.type} at mu_s", _fmt(sp.value, 6) + (
                f" (l1 = {_fmt(sp.lyapunov_coefficient)}: "
                f"{'supercritical' if sp.lyapunov_coefficient < 0 else 'subcritical'})"
                if sp.type == "HB" and sp.lyapunov_coefficient is not None else "")) for sp in an.special]
            sections.append("<h2>7. Branches by continuation</h2>" + (table(rows) if rows else
                            "<p>no Hopf, fold, period-doubling or Neimark-Sacker point in the range</p>"))
            branch_summary = {"computed": True, "range": [b_lo, b_hi],
                              "special": [{"type": sp.type, "value": sp.value, "accuracy": sp.accuracy,
                                           "lyapunov_coefficient": sp.lyapunov_coefficient} for sp in an.special]}
        else:
            sections.append(f"<h2>7. Branches by continuation</h2><p>continuation failed: {html.escape(why)}</p>")
            branch_summary = {"computed": False, "reason": why}
        res.seconds["branches"] = time.perf_counter() - t0

    propensity_summary: dict[str, Any] = {"computed": False}
    if scatter is not None:
        t0 = time.perf_counter()
        say(f"how often it squeals: {settings.propensity_samples} samples of the scatter")
        mark = len(sections)  # figure() appends to sections: move the section's figures below its text
        body, propensity_summary = _propensity_section(params, scatter, settings.propensity_samples, figure, table)
        figs = sections[mark:]
        del sections[mark:]
        sections.append("<h2>8. How often will it squeal? (propensity under scatter)</h2>" + body + "".join(figs))
        res.seconds["propensity"] = time.perf_counter() - t0

    res.summary = _finite({
        "name": name, "params": {k: getattr(params, k) for k in params.__dataclass_fields__},
        "settings": {k: getattr(settings, k) for k in settings.__dataclass_fields__},
        "criteria": crit, "verdict": one.text, "criteria_verdict": verdict,
        "motion": {"kind": one.motion.kind, "period": one.motion.period, "frequency_hz": one.motion.frequency_hz,
                   "text": one.motion.text, "consistent_with_criteria": one.consistent},
        "spectrum": {"exponents_1_s": list(spec.exponents), "stderr_1_s": list(spec.stderr),
                     "kaplan_yorke_dimension": spec.kaplan_yorke_dimension, "chaotic": bool(spec.chaotic),
                     "sustained": bool(spec.sustained), "chaos_threshold_1_s": spec.chaos_threshold,
                     "converged": bool(spec.converged), "convergence": spec.convergence.as_dict()},
        "section": {"plane_y_b_m": plane, "n_points": int(len(sec.points))},
        "bifurcation": {"periods": periods},
        "onset": {"found": bool(on.found), "value": on.value, "tolerance": on.tolerance, "reason": on.reason},
        "suppression": {"criterion": criterion, "rows": [
            {"parameter": r.parameter, "decrease_pct": r.decrease_pct, "increase_pct": r.increase_pct, "note": r.reason}
            for r in tab.rows]},
        "branches": branch_summary,
        "propensity": propensity_summary,
        "figures": [{"png": f"{s}.png", "caption": c, "data": d} for s, c, d in figures],
        "seconds": res.seconds,
    })
    (folder / "summary.json").write_text(json.dumps(res.summary, indent=2, allow_nan=False) + "\n")
    params_rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(_fmt(v) if isinstance(v, float) else str(v))}</td></tr>"
                          for k, v in res.summary["params"].items())
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>brakelib report: {html.escape(name)}</title>
<style>body{{font-family:sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;line-height:1.45}}
table{{border-collapse:collapse;margin:0.5rem 0 1rem}}td,th{{border:1px solid #ccc;padding:0.25rem 0.5rem;text-align:left;vertical-align:top}}
img{{max-width:100%}}figure{{margin:1rem 0}}figcaption{{font-size:0.92em;color:#333}}</style></head>
<body><h1>brakelib report: {html.escape(name)}</h1>
<p class="verdict"><b>{html.escape(one.text)}</b></p>
<p>Made by <code>brakelib report</code> (the analyses of the book's chapters, for this brake);
every number is in <a href="summary.json">summary.json</a>. Horizons: {settings.transient_periods:g} sprag-mode periods
of transient, {settings.lyapunov_periods:g} averaged (period {_fmt(period)} s).</p>
{''.join(sections)}
<h2>Parameters (SI units, angles in rad)</h2><table>{params_rows}</table>
</body></html>
"""
    res.index.write_text(page, encoding="utf-8")
    return res
