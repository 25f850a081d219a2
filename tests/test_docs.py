"""The API reference: the entry points' numpydoc sections document every parameter and
the return value (numpydoc's own validator, the checks the API page's tables rely on)."""
import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")

ENTRY_POINTS = [
    "brakelib.model.params.Params",
    "brakelib.dynamics.normal_forms.map_normal_form",
    "brakelib.dynamics.normal_forms.orbit_normal_form",
    "brakelib.dynamics.normal_forms.with_normal_forms",
    "brakelib.book.results.record",
    "brakelib.book.results.recorded",
    "brakelib.book.results.text",
    "brakelib.book.results.format_uncertain",
    "brakelib.book.results.stored_records",
    "brakelib.book.results.agrees_at_printed_precision",
    "brakelib.model.families.set_parameter",
    "brakelib.model.families.brake_family",
    "brakelib.dynamics.system.System.vary",
    "brakelib.dynamics.lyapunov.lyapunov_spectrum",
    "brakelib.dynamics.orbits.periodic_orbit",
    "brakelib.dynamics.collocation.collocation_orbit",
    "brakelib.dynamics.collocation.periodic_schur_multipliers",
    "brakelib.dynamics.continuation.continue_equilibria",
    "brakelib.dynamics.sweep.sweep",
    "brakelib.studies.maps.lyapunov_map",
    "brakelib.studies.contact.contact_loads",
    "brakelib.studies.contact.compare_contacts",
    "brakelib.studies.contact.unilateral_neighbourhood",
    "brakelib.cli.explore_state.analyse",
    "brakelib.cli.explore_state.simulate",
    "brakelib.design.suppression.table2_sensitivity",
    "brakelib.book.table2.table2_normalisations",
    "brakelib.studies.brake_analysis.analyse_brake",
    "brakelib.studies.brake_analysis.closed_form_criteria",
    "brakelib.studies.brake_analysis.scatter_propensity",
    "brakelib.studies.brake_analysis.ReportSettings",
    "brakelib.book.brake_report.brake_report",
    "brakelib.studies.verdict.motion_at",
    "brakelib.dynamics.integrate.flow_and_monodromy",
    "brakelib.dynamics.poincare.poincare_section",
    "brakelib.dynamics.poincare.poincare_section_system",
    "brakelib.dynamics.poincare.default_plane_value",
    "brakelib.dynamics.lyapunov.lyapunov_spectrum_system",
    "brakelib.dynamics.lyapunov.lyapunov_exponent1",
    "brakelib.dynamics.lyapunov.lyapunov_batch",
    "brakelib.dynamics.lyapunov.chaos_test",
    "brakelib.dynamics.lyapunov.tolerance_scan",
    "brakelib.dynamics.lyapunov.convergence_check",
    "brakelib.dynamics.lyapunov.agreement",
    "brakelib.dynamics.lyapunov.kaplan_yorke",
    "brakelib.dynamics.bifurcation.bifurcation_diagram",
    "brakelib.dynamics.bifurcation.bifurcation_point",
    "brakelib.dynamics.bifurcation.estimate_period",
    "brakelib.dynamics.onset.chaos_onset",
    "brakelib.dynamics.continuation.continue_orbits",
    "brakelib.dynamics.continuation.hopf_orbit",
    "brakelib.dynamics.continuation.period_doubling_cascade",
    "brakelib.dynamics.continuation.two_parameter_curve",
    "brakelib.dynamics.hopf_curve.continue_hopf_curve",
    "brakelib.dynamics.hopf_curve.bialternate",
    "brakelib.dynamics.cycle_curves.continue_cycle_curve",
    "brakelib.dynamics.cycle_curves.first_cycle_point",
    "brakelib.dynamics.boundaries.cascade_accumulation",
    "brakelib.dynamics.boundaries.curve_crossings",
    "brakelib.dynamics.continuation.feigenbaum_ratios",
    "brakelib.dynamics.zero_one.zero_one_test",
    "brakelib.dynamics.zero_one.dominant_period",
    "brakelib.dynamics.zero_one.flow_series",
    "brakelib.dynamics.audio.render",
    "brakelib.dynamics.audio.dominant_frequency",
    "brakelib.dynamics.audio.spectrogram",
    "brakelib.dynamics.audio.write_wav",
    "brakelib.model.equations.simulate",
    "brakelib.model.equations.equilibrium",
    "brakelib.model.equations.initial_state",
    "brakelib.model.equations.default_dt",
    "brakelib.model.equations.brake_system",
    "brakelib.model.stability.hopf_mu",
    "brakelib.model.stability.eigen_scan",
]
#: numpydoc's codes for: parameter not documented (PR01), documented but absent (PR02),
#: no Returns section (RT01), return value without description (RT03), no docstring (GL08)
REQUIRED = ("PR01", "PR02", "RT01", "RT03", "GL08")


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_entry_point_documents_every_parameter_and_its_return(name):
    errors = [f"{code}: {msg}" for code, msg in numpydoc_validate.validate(name)["errors"] if code in REQUIRED]
    if name.endswith(".Params"):  # a class documents its constructor, returns nothing
        errors = [e for e in errors if not e.startswith(("RT01", "RT03"))]
    assert not errors, f"{name}: " + "; ".join(errors)


def test_the_check_catches_an_undocumented_parameter():
    import types

    mod = types.ModuleType("brakelib_doc_probe")

    def probe(a, b):
        """One line.

        Parameters
        ----------
        a : int
            Documented.

        Returns
        -------
        int
            The sum.
        """
        return a + b

    mod.probe = probe
    import sys

    sys.modules["brakelib_doc_probe"] = mod
    try:
        codes = [c for c, _ in numpydoc_validate.validate("brakelib_doc_probe.probe")["errors"]]
    finally:
        del sys.modules["brakelib_doc_probe"]
    assert "PR01" in codes


def test_no_docstring_shows_a_traceback():
    """The API page renders every docstring, and the browser test fails a page that shows
    a Python traceback: a doctest of an error prints the message (try/except), not the
    traceback."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "brakelib"
    found = []
    for f in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef)):
                doc = ast.get_docstring(node) or ""
                if "Traceback (most recent call last)" in doc:
                    found.append(f"{f.relative_to(root.parent)}:{getattr(node, 'name', '<module>')}")
    assert not found, f"docstrings that show a traceback on the API page: {found}"
