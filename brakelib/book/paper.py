"""The paper's numbers, as printed, for the "paper" column of the reproduction report.

Nothing here is used to compute anything: these values are only set beside
brakelib's results in the book. Each entry: key -> (value, description, where).
Lists are Lyapunov spectra as printed (units discussed in :mod:`brakelib.dynamics.lyapunov`).

The helpers at the end let a chapter tell whether it runs on one of the paper's
brakes (:func:`brakelib.model.presets.is_paper_brake`): only then does it set the paper's values beside
its own; otherwise it shows :func:`not_paper_banner` and omits the comparison.
"""
from __future__ import annotations

import html
from typing import Any

from brakelib.model.params import Params
from brakelib.model.presets import changed_fields, is_paper_brake, preset  # noqa: F401 (the chapters call paper.is_paper_brake)

PAPER: dict[str, tuple[object, str, str]] = {
    # Table 1, derived friction values
    "zeta_c_fundamental": (0.021, "critical sliding ratio, fundamental", "Table 1"),
    "zeta_c_real": (0.00748, "critical sliding ratio, real brake", "Table 1"),
    "k_mu1_fundamental": (0.5, "stick slope k_mu1, fundamental (mu_s = 0.5)", "Table 1"),
    "k_mu1_real": (0.8, "stick slope k_mu1, real brake", "Table 1"),
    "k_mu2_fundamental": (-5.62e-5, "sliding slope k_mu2, fundamental (mu_s = 0.5)", "Table 1"),
    "k_mu2_real": (-1.0e-4, "sliding slope k_mu2, real brake", "Table 1"),
    # Section 3.1 text, fundamental model
    "mu_coupling_fundamental": (0.453, "onset of stiffness mode coupling, fundamental", "sec. 3.1"),
    "mu_hopf_fundamental": (0.47, "Hopf bifurcation (c_si = 0), fundamental", "sec. 3.1"),
    "growth_time_fundamental": (7.0, "time of exponential growth at mu_s = 0.65 (s)", "sec. 3.1, Fig. 4a"),
    "c_si_fundamental": (-0.11, "structural modal damping c_si at mu_s = 0.85 (N s/m)", "sec. 3.1"),
    "slope_stick_fundamental": (1532.0, "stick friction-slope damping at mu_s = 0.85 (N s/m)", "sec. 3.1"),
    "slope_sliding_fundamental": (-0.99, "sliding friction-slope damping at mu_s = 0.85 (N s/m)", "sec. 3.1"),
    "period_low_fundamental": (4, "Poincare period at low mu_s", "sec. 3.1, Fig. 6a"),
    "period_075_fundamental": (8, "Poincare period at mu_s = 0.75", "sec. 3.1, Fig. 6b"),
    "period_080_fundamental": (16, "Poincare period at mu_s = 0.8", "sec. 3.1, Fig. 6c"),
    "chaos_onset_fundamental": (0.82, "onset of chaos in mu_s", "sec. 3.1, Fig. 6a"),
    "window_fundamental": (0.883, "periodic window in mu_s (~12 points)", "sec. 3.1"),
    "window_period_fundamental": (12, "points in the periodic window at mu_s = 0.883", "sec. 3.1"),
    "lyapunov_fundamental": ([0.142, 0.0, -0.167], "Lyapunov exponents 1-3 at mu_s = 0.85 (1/s)", "sec. 3.1"),
    "lyapunov4_fundamental": (-454.0, "fourth Lyapunov exponent at mu_s = 0.85 (1/s)", "sec. 3.1"),
    "dimension_fundamental": (2.85, "Lyapunov dimension at mu_s = 0.85", "sec. 3.1"),
    # Section 3.2, real brake
    "period_nominal_real": (2, "Poincare period at nominal damping", "sec. 3.2, Fig. 10b"),
    "period_50_real": (16, "Poincare period at 50% damping", "sec. 3.2, Fig. 10c"),
    "lyapunov_real": ([71.0, 0.0, -1062.0, -1.61e5], "Lyapunov spectrum at 10% damping", "sec. 3.2"),
    "dimension_real": (2.07, "Lyapunov dimension at 10% damping", "sec. 3.2"),
    # Section 3.3
    "fig11a_error_negative_sliding": (15.0, "max error of eq. (21) vs simulated onset, 30% damping, 0.8% N (%)",
                                      "sec. 3.3, Fig. 11a"),
    "fig11b_error": (25.0, "max error of the criteria vs simulated onset over pressure (%)", "sec. 3.3, Fig. 11b"),
}


#: Table 2 of the paper, (decrease %, increase %); None where the paper gives no entry
#: in that direction. Single entries are mapped to the direction the text states:
#: k_b "+31%" (increase only); c_a, c_b "+6000%, +7160%" (">+73x" increases);
#: zeta_c "Not Possible" (both None); k_mu2 "-789700%" = factor -7896, "an extremely
#: large increase in magnitude (>7898x) and change in sign": with pct = 100 (factor - 1)
#: that is a *decrease* (negative pct); theta_A "-95%", V "-99%" ("large decreases");
#: N "+6100%" (">62x increases").
PAPER_TABLE2: dict[str, tuple[float | None, float | None]] = {
    "m_a": (-62.0, 29.0),
    "m_b": (-23.0, 166.0),
    "k_a": (-24.0, 88.0),
    "k_b": (None, 31.0),
    "c_a": (None, 6000.0),
    "c_b": (None, 7160.0),
    "k_H": (-77.0, 2300.0),
    "p": (-72.0, 346.0),
    "theta": (-98.0, 158.0),
    "zeta_c": (None, None),
    "k_mu2": (-789700.0, None),
    "theta_A": (-95.0, None),
    "V": (-99.0, None),
    "N": (None, 6100.0),
}


#: The static friction at which each Poincare period of section 3.1 is read.
PERIOD_MU_FUNDAMENTAL: dict[str, float] = {
    "period_low_fundamental": 0.65, "period_075_fundamental": 0.75, "period_080_fundamental": 0.8,
}
#: The static friction of the growth time quoted in section 3.1 (Fig. 4a).
GROWTH_MU_FUNDAMENTAL = 0.65
#: The real brake's motion the paper reports at each damping scale (section 3.2, Figs. 8-10).
MOTIONS_REAL: dict[float, str] = {1.0: "a limit cycle (periodic squeal)", 0.5: "complex periodic motion",
                                  0.1: "chaos"}
#: The damping scales at which the real brake's periods are read (section 3.2).
PERIOD_SCALE_REAL: dict[str, float] = {"period_nominal_real": 1.0, "period_50_real": 0.5}


def paper_value(key: str):
    """The paper's value for ``key`` (raises KeyError with the known keys)."""
    try:
        return PAPER[key][0]
    except KeyError:
        raise KeyError(f"no paper value {key!r}; known: {', '.join(PAPER)}") from None


def describe(params: Params, name: str) -> str:
    """"the fundamental model (Table 1)" or "the fundamental model with k_H = 3e+07, ..."."""
    changed = changed_fields(params, name)
    base = {"fundamental": "the fundamental model", "real": "the real brake"}.get(name, name)
    if not changed:
        return f"{base} (Table 1)"
    return f"{base} with " + ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                                      for k, v in changed.items())


def made_by(notebook: str, params: Params, name: str, **settings: Any) -> str:
    """Provenance line of a figure caption: notebook, brake and settings."""
    extra = ", ".join(f"{k} = {v}" for k, v in settings.items())
    return f"Made by {notebook} for {describe(params, name)}" + (f"; {extra}" if extra else "") + "."


def not_paper_banner(params: Params, name: str):
    """An HTML banner saying the brake is not the paper's, so the paper's values are
    not set beside ours on this page (returns an ``IPython.display.HTML``)."""
    from IPython.display import HTML

    changed = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                        for k, v in changed_fields(params, name).items()
                        if k not in ("mu_s",))
    return HTML('<div class="brakelib-banner"><b>Not the paper\'s brake.</b> This page runs '
                f"{html.escape(describe(params, name))} (changed: {html.escape(changed)}). The paper's "
                "values, the claims and the reproduction status are omitted; every number, label "
                "and sentence below is computed for these parameters.</div>")
