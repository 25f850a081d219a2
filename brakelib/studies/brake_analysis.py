"""The book's analyses of one brake, computed (the computing half of ``brakelib report``).

:func:`analyse_brake` runs, for a :class:`~brakelib.model.params.Params`, in order:

1. the closed-form criteria, eqs. (8)-(21): zeta_c (eq. 10), k_mu1 and k_mu2 (eq. 22),
   the squeal frequency (Hz) and growth rate (1/s) of the linearisation, mu_crit by
   stiffness coupling (eq. 19) and by negative sliding (eq. 21), and the growth-rate
   scan over mu_s behind the eigen-loci figure;
2. the Lyapunov spectrum at the brake's mu_s (1/s) with its standard errors and its
   own convergence check (:func:`brakelib.dynamics.lyapunov.lyapunov_spectrum`);
3. one second of the squeal as sound and its spectrogram
   (:func:`brakelib.model.sound.squeal_audio`), or why there is none;
4. a Poincare section on y_b (the preset's plane, else the equilibrium's y_b, m) and
   the motion it and the spectrum show, reconciled with the criteria into one verdict
   (:mod:`brakelib.studies.verdict`);
5. a bifurcation diagram over mu_s (section points, swept downwards with continuation)
   and the period at each value;
6. the chaos onset in mu_s (:func:`brakelib.dynamics.onset.chaos_onset`);
7. the suppression table (Table 2 for this brake: the change of each parameter that
   lifts mu_crit to ``target``), by eq. (21) where it gives a mu_crit, else eq. (19);
8. the branches over mu_s by numerical continuation
   (:func:`brakelib.dynamics.continuation.analyse`) from each Hopf point, and from
   their points the curves in two parameters, mu_s and ``curve_param`` (default the
   pressure p): the Hopf curve (:func:`brakelib.dynamics.hopf_curve.continue_hopf_curve`)
   and the curve of the first fold, period doubling and Neimark-Sacker point of the
   cycles (:func:`brakelib.dynamics.cycle_curves.continue_cycle_curve`), each with its
   codimension-two points;
9. with a scatter, how often it squeals (:func:`brakelib.studies.propensity.propensity`).

Horizons are counted in sprag-mode periods 2 pi sqrt(m_a / k_a)
(:func:`brakelib.model.equations.natural_period`), so the same settings serve a 1 Hz
and a 3 kHz brake. :func:`brakelib.book.brake_report.brake_report` renders the result
as a standalone HTML page.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from brakelib.design import suppression
from brakelib.dynamics import bifurcation, cycle_curves, hopf_curve, lyapunov, onset
from brakelib.dynamics import continuation as cont
from brakelib.dynamics.system import as_system
from brakelib.model import criteria, equations, friction, stability
from brakelib.model.params import Params
from brakelib.studies.verdict import motion_at, reconcile, section_plane

__all__ = ["ReportSettings", "CriteriaVerdict", "BrakeAnalysis", "analyse_brake", "closed_form_criteria",
           "curve_range", "scatter_propensity"]


@dataclass(frozen=True)
class ReportSettings:
    """Horizons (in sprag-mode periods) and sizes of the analyses of one brake.

    Parameters
    ----------
    transient_periods, lyapunov_periods : float
        Transient discarded and spectrum averaging, in sprag-mode periods (> 0).
    section_points : int
        Poincare section points, in [8, 100000].
    bifurcation_steps, bifurcation_points : int
        mu_s values of the bifurcation diagram and section points per value.
    onset_tol : float
        Bracket width of the chaos-onset bisection in mu_s (> 0).
    mu_range : (float, float) or None
        mu_s interval of the bifurcation diagram and the onset search (None: 0.7 to
        1.1 times the brake's mu_s).
    target : float
        mu_crit the suppression table aims for (> 0).
    dt : float or None
        RK4 step in s (None: the library's adaptive default for the brake).
    suppression_parameters : tuple of str or None
        Rows of the suppression table (None: all of Table 2's).
    branch_points : int
        Most points per continued branch (0: no branch diagram).
    branch_doublings : int
        Period doublings followed by branch switching.
    curve_param : str or None
        The second parameter of the curves in two parameters (with mu_s), a name
        :meth:`Params.replace` or the brake's system knows (default "p", the brake
        pressure, psi); None: no curves.
    curve_range : (float, float) or None
        Its range (lo < hi, containing its value); None: half to twice its value.
    propensity_samples : int
        Samples of the scatter (only with a scatter), in [16, 10**7].

    Raises
    ------
    ValueError
        A value outside its range, naming the field.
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
    curve_param: str | None = "p"
    curve_range: tuple[float, float] | None = None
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
        if self.curve_param is not None and (not isinstance(self.curve_param, str) or self.curve_param == "mu_s"):
            raise ValueError(f"curve_param={self.curve_param!r}: must be the name of a parameter other than mu_s, "
                             "or None")
        if self.curve_range is not None:
            lo, hi = self.curve_range
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"curve_range={self.curve_range!r}: must be two finite numbers lo < hi")

    def quick(self) -> "ReportSettings":
        """A quarter of every horizon and size (a first look in seconds).

        Returns
        -------
        ReportSettings
            The same settings with horizons / 4 and smaller sizes.
        """
        return replace(self, transient_periods=self.transient_periods / 4, lyapunov_periods=self.lyapunov_periods / 4,
                       section_points=max(64, self.section_points // 4), bifurcation_steps=max(6, self.bifurcation_steps // 2),
                       onset_tol=max(self.onset_tol, 0.02), branch_points=min(self.branch_points, 200),
                       branch_doublings=0, propensity_samples=max(1024, self.propensity_samples // 4))


@dataclass(frozen=True)
class CriteriaVerdict:
    """The closed-form criteria of one brake (eqs. 8-21) and what they predict.

    Attributes
    ----------
    values : dict
        zeta_c, k_mu1, k_mu2, squeal_frequency_hz, growth_rate_1_s, mu_crit_stiffness
        (eq. 19) and mu_crit_negative_sliding (eq. 21), each with its ``_reason``.
    stiffness, negative_sliding : CriticalFriction
        The results of eqs. (19) and (21).
    lowest : float or None
        The lower of the two mu_crit (None: neither criterion gives one).
    lowest_eq : str or None
        Which equation gives it ("eq. 19" or "eq. 21").
    predicted : bool
        The brake's mu_s lies above ``lowest``: chaotic squeal possible.
    scan : EigenScan
        Growth rate, frequency and discriminant over mu_s (the eigen-loci figure).
    """

    values: dict
    stiffness: Any
    negative_sliding: Any
    lowest: float | None
    lowest_eq: str | None
    predicted: bool
    scan: Any


@dataclass
class BrakeAnalysis:
    """Everything :func:`analyse_brake` computed for one brake (see the module docstring).

    Attributes
    ----------
    params : Params
        The brake.
    settings : ReportSettings
        The horizons and sizes used.
    period : float
        The sprag-mode period 2 pi sqrt(m_a / k_a), s.
    t_transient, t_lyapunov : float
        The horizons in s.
    plane : float
        The Poincare plane y_b, m.
    mu_range : (float, float)
        The mu_s range of the diagram and the onset search.
    criteria : CriteriaVerdict
    spectrum : LyapunovSpectrum
    sound : SquealSound or None
        None when the brake has no sound (``sound_reason`` says why).
    spectrogram : Spectrogram or None
    section : PoincareSection
    verdict : Reconciled
        The motion read from spectrum and section, reconciled with the criteria.
    diagram : BifurcationDiagram
    periods : dict
        Period on the section at each mu_s of the diagram ("%.4g" keys; 0 aperiodic).
    onset : OnsetResult
    criterion : str
        "negative-sliding" or "stiffness": the suppression table's criterion.
    suppression : SuppressionTable
    branches : BranchAnalysis or None
        None when not computed or failed (``branches_reason`` says which).
    curves : list of HopfCurve or CycleCurve
        The curves in (mu_s, ``settings.curve_param``) over ``curve_range``, with
        their codimension-two points; ``curves_failed`` says which could not be
        continued, and why.
    propensity : PropensityResult or None
        With a scatter only.
    seconds : dict
        Wall time of each part, s.
    """

    params: Params
    settings: ReportSettings
    period: float
    t_transient: float
    t_lyapunov: float
    plane: float
    mu_range: tuple[float, float]
    criteria: CriteriaVerdict = None
    spectrum: Any = None
    sound: Any = None
    sound_reason: str = ""
    spectrogram: Any = None
    section: Any = None
    verdict: Any = None
    diagram: Any = None
    periods: dict = field(default_factory=dict)
    onset: Any = None
    criterion: str = ""
    suppression: Any = None
    branches: Any = None
    branches_reason: str = ""
    branch_range: tuple[float, float] = (math.nan, math.nan)
    curves: list = field(default_factory=list)
    curves_failed: list = field(default_factory=list)
    curve_range: tuple[float, float] = (math.nan, math.nan)
    propensity: Any = None
    scatter: Any = None
    seconds: dict = field(default_factory=dict)


def closed_form_criteria(params: Params) -> CriteriaVerdict:
    """The closed-form criteria of one brake, eqs. (8)-(21), and their verdict at its mu_s.

    Parameters
    ----------
    params : Params
        The brake.

    Returns
    -------
    CriteriaVerdict
        The values, the lower mu_crit and whether the brake's mu_s lies above it.

    Examples
    --------
    >>> import brakelib
    >>> from brakelib.studies.brake_analysis import closed_form_criteria
    >>> c = closed_form_criteria(brakelib.real().with_damping(0.1))
    >>> c.lowest_eq, round(c.lowest, 4), c.predicted
    ('eq. 19', 0.3312, True)
    """
    s19, s21 = criteria.mu_crit_stiffness(params), criteria.mu_crit_negative_sliding(params)
    ma = stability.modal_analysis(params)
    values = {"zeta_c": friction.zeta_c(params), "k_mu1": friction.k_mu1(params), "k_mu2": friction.k_mu2(params),
              "squeal_frequency_hz": ma.frequency_hz,
              "growth_rate_1_s": ma.sigma, "mu_crit_stiffness": s19.value, "mu_crit_stiffness_reason": s19.reason,
              "mu_crit_negative_sliding": s21.value, "mu_crit_negative_sliding_reason": s21.reason}
    lowest, lowest_eq = criteria.lowest_mu_crit(s19.value, s21.value)
    mus = np.linspace(0.0 if params.mu_s < 1 else 0.5 * params.mu_s, max(1.0, 1.2 * params.mu_s), 121)[1:]
    return CriteriaVerdict(values=values, stiffness=s19, negative_sliding=s21, lowest=lowest, lowest_eq=lowest_eq,
                           predicted=lowest is not None and params.mu_s > lowest, scan=stability.eigen_scan(params, mus))


def _spectrum(a: BrakeAnalysis) -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not converged")  # reported as its own row
        a.spectrum = lyapunov.lyapunov_spectrum(a.params, t_transient=a.t_transient, t_total=a.t_lyapunov,
                                                dt=a.settings.dt, check=True)


def _sound(a: BrakeAnalysis) -> None:
    from brakelib.dynamics import audio
    from brakelib.model.sound import squeal_audio

    try:
        a.sound = squeal_audio(a.params, 1.0)
    except ValueError as e:
        a.sound_reason = str(e)
        return
    a.spectrogram = audio.spectrogram(a.sound)


def _section(a: BrakeAnalysis) -> None:
    motion, a.section = motion_at(a.params, a.spectrum, a.t_transient, a.settings.section_points, a.plane,
                                  a.settings.dt)
    a.verdict = reconcile(a.params.mu_s, a.criteria.lowest, a.criteria.lowest_eq, motion)


def _bifurcation(a: BrakeAnalysis) -> None:
    mu_lo, mu_hi = a.mu_range
    values = np.linspace(mu_hi, mu_lo, a.settings.bifurcation_steps)
    a.diagram = bifurcation.bifurcation_diagram(a.params, "mu_s", values, plane="y_b", plane_value=a.plane,
                                                direction=0, t_transient=a.t_transient,
                                                n_points=a.settings.bifurcation_points, dt=a.settings.dt,
                                                continuation=True)
    a.periods = {f"{v:.4g}": int(p) for v, p in zip(a.diagram.values, a.diagram.periods)}


def _onset(a: BrakeAnalysis) -> None:
    a.onset = onset.chaos_onset(a.params, "mu_s", *a.mu_range, n_coarse=4, tol=a.settings.onset_tol,
                                t_transient=a.t_transient, t_total=a.t_lyapunov / 2, dt=a.settings.dt)


def _suppression(a: BrakeAnalysis) -> None:
    a.criterion = "negative-sliding" if a.criteria.negative_sliding.value is not None else "stiffness"
    rows = {} if a.settings.suppression_parameters is None else {
        "parameters": tuple(a.settings.suppression_parameters)}
    a.suppression = suppression.suppression_table(a.params, target=a.settings.target, criterion=a.criterion, **rows)


def _branches(a: BrakeAnalysis) -> None:
    a.branch_range = (0.5 * a.mu_range[0], a.mu_range[1])
    st = cont.ContinuationSettings(max_points=a.settings.branch_points)
    try:
        a.branches = cont.analyse(a.params, "mu_s", a.branch_range, start="hopf",
                                  max_doublings=a.settings.branch_doublings, settings=st)
    except (RuntimeError, ValueError) as e:
        a.branches_reason = str(e)


def curve_range(params: Params, settings: ReportSettings) -> tuple[float, float]:
    """The range of the second parameter of the curves in two parameters (analysis 8).

    Parameters
    ----------
    params : Params
        The brake.
    settings : ReportSettings
        Its ``curve_param`` (not None) and ``curve_range``.

    Returns
    -------
    (float, float)
        ``settings.curve_range``, else half to twice the parameter's value, in its unit.

    Raises
    ------
    ValueError
        ``curve_param`` not a parameter of the brake, or a range without its value.
    """
    try:
        v = float(as_system(params).vary(settings.curve_param).base_value)
    except ValueError as e:
        raise ValueError(f"curve_param={settings.curve_param!r}: not a parameter of the brake ({e})") from None
    lo, hi = settings.curve_range or (min(0.5 * v, 2 * v), max(0.5 * v, 2 * v))
    if not lo < v < hi:
        raise ValueError(f"curve_range=({lo:g}, {hi:g}): must contain the brake's {settings.curve_param} = {v:g}"
                         + ("" if settings.curve_range else "; give curve_range (--curve-range) for a parameter "
                            "whose value is 0"))
    return lo, hi


def _curves(a: BrakeAnalysis) -> None:
    """The curves of analysis 8: the Hopf curve and the first LPC, PD and NS curves of the
    cycles its branches found."""
    name, rng = a.settings.curve_param, a.curve_range
    runs = [("HB", lambda: hopf_curve.continue_hopf_curve(a.params, "mu_s", a.branch_range, name, rng))]
    seen = set()
    for sp in a.branches.special:
        if sp.type in ("LPC", "PD", "NS") and sp.orbit is not None and sp.type not in seen:
            seen.add(sp.type)
            runs.append((sp.type, lambda sp=sp: cycle_curves.continue_cycle_curve(a.params, sp, "mu_s",
                                                                                   a.branch_range, name, rng)))
    for kind, run in runs:
        try:
            a.curves.append(run())
        except (RuntimeError, ValueError) as e:
            a.curves_failed.append(f"{kind}: {e}")


def scatter_propensity(params: Params, scatter, n_samples: int):
    """How often the brake squeals under ``scatter``, as the report studies it.

    The closed-form outcomes (:data:`brakelib.studies.propensity.CLOSED_FORM`) of
    ``n_samples`` scrambled-Sobol samples (seed 0), over the scatter's operating matrix
    if it has one, with the Sobol indices of the smooth outputs (when the scatter varies
    a parameter) and the robust suppression table.

    Parameters
    ----------
    params : Params
        The brake (the scatter's means default to its values).
    scatter : Scatter
        The part-to-part scatter (:func:`brakelib.studies.scatter.read_scatter`).
    n_samples : int
        Samples drawn.

    Returns
    -------
    PropensityResult
        The occurrences with their intervals and convergence, the Sobol indices and
        the robust suppression table.

    See Also
    --------
    brakelib.studies.propensity.propensity : the study with every option.
    """
    from brakelib.studies.propensity import CLOSED_FORM, propensity

    return propensity(params, scatter, n_samples, CLOSED_FORM, matrix=bool(scatter.matrix.axes),
                      sobol=bool(scatter.names), robust=True)


def _propensity(a: BrakeAnalysis) -> None:
    a.propensity = scatter_propensity(a.params, a.scatter, a.settings.propensity_samples)


def analyse_brake(params: Params, settings: ReportSettings = ReportSettings(), scatter=None,
                  progress: Callable[[str], None] | None = None) -> BrakeAnalysis:
    """Run the book's analyses for one brake (the module docstring lists them).

    Parameters
    ----------
    params : Params
        The brake.
    settings : ReportSettings, optional
        Horizons (sprag-mode periods) and sizes.
    scatter : Scatter, optional
        Part-to-part scatter (:func:`brakelib.studies.scatter.read_scatter`): adds the
        propensity study.
    progress : callable, optional
        Called with the name of each part as it starts.

    Returns
    -------
    BrakeAnalysis
        Every result, with the wall time of each part.

    Raises
    ------
    ValueError
        ``settings.curve_param`` not a parameter of the brake, or a curve range that
        does not contain its value.

    See Also
    --------
    brakelib.book.brake_report.brake_report : the same, rendered as an HTML page.
    """
    say = progress or (lambda msg: None)
    period = equations.natural_period(params)
    a = BrakeAnalysis(params=params, settings=settings, period=period, t_transient=settings.transient_periods * period,
                      t_lyapunov=settings.lyapunov_periods * period, plane=section_plane(params),
                      mu_range=settings.mu_range or (0.7 * params.mu_s, 1.1 * params.mu_s), scatter=scatter)
    if settings.branch_points > 0 and settings.curve_param is not None:
        a.curve_range = curve_range(params, settings)
    parts = [("criteria", "criteria", lambda a: setattr(a, "criteria", closed_form_criteria(a.params))),
             ("spectrum", f"Lyapunov spectrum ({settings.lyapunov_periods:g} periods)", _spectrum),
             ("sound", "sound", _sound), ("section", "Poincare section", _section),
             ("bifurcation", f"bifurcation diagram ({settings.bifurcation_steps} values of mu_s)", _bifurcation),
             ("onset", "chaos onset", _onset), ("suppression", "suppression table", _suppression)]
    if settings.branch_points > 0:
        parts.append(("branches", "branches by continuation over mu_s", _branches))
        if settings.curve_param is not None:
            parts.append(("curves", f"curves in (mu_s, {settings.curve_param}) and their codimension-two points",
                          lambda a: _curves(a) if a.branches is not None else None))
    if scatter is not None:
        parts.append(("propensity", f"how often it squeals: {settings.propensity_samples} samples of the scatter",
                      _propensity))
    for key, message, run in parts:
        say(message)
        t0 = time.perf_counter()
        run(a)
        a.seconds[key] = time.perf_counter() - t0
    return a
