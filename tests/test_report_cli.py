"""brakelib report: the book's analyses for a brake that is not the paper's, in one page."""
import json
import re

import numpy as np
import pytest

import brakelib
from brakelib.book.brake_report import ReportSettings, brake_report
from brakelib.cli import main
from brakelib.model import criteria, stability

TINY = ReportSettings(transient_periods=20, lyapunov_periods=60, section_points=16, bifurcation_steps=3,
                      bifurcation_points=8, onset_tol=0.05, suppression_parameters=("m_a",))


def test_report_for_a_brake_that_is_not_the_papers(tmp_path):
    prm = brakelib.real(k_H=3.0e8).with_damping(0.1)
    res = brake_report(prm, tmp_path / "mine", TINY, title="mine")
    page = res.index.read_text()
    assert res.summary["verdict"] in page and "brakelib report: mine" in page
    summary = json.loads((tmp_path / "mine" / "summary.json").read_text())  # strict JSON: no NaN/inf
    # the numbers shown are the library's, computed independently here
    assert summary["criteria"]["mu_crit_stiffness"] == pytest.approx(criteria.mu_crit_stiffness(prm).value)
    assert summary["criteria"]["mu_crit_negative_sliding"] == pytest.approx(
        criteria.mu_crit_negative_sliding(prm).value)
    for fig in summary["figures"]:
        assert (tmp_path / "mine" / fig["png"]).is_file() and (tmp_path / "mine" / fig["data"]).is_file()
        assert f'src="{fig["png"]}"' in page and f'href="{fig["data"]}"' in page
    data = np.genfromtxt(tmp_path / "mine" / "eigen_loci.csv", delimiter=",", names=True)
    scan = stability.eigen_scan(prm, data["mu"])
    assert np.allclose(data["Delta"], scan.Delta, rtol=1e-8, atol=1e-8 * np.abs(scan.Delta).max())  # CSV: 10 digits
    assert [r["parameter"] for r in summary["suppression"]["rows"]] == ["m_a"]
    assert len(summary["spectrum"]["exponents_1_s"]) == 4
    # one section per analysis, in order, each figure below its own heading
    heads = re.findall(r"<h2>([0-9][0-9b-]*)\. ", page)
    assert heads == ["1", "2", "2b", "3", "4-5", "6", "7", "7b"], heads
    where = {h: page.index(f"<h2>{h}. ") for h in heads}
    for fig, head in (("eigen_loci", "1"), ("lyapunov_convergence", "2"), ("poincare_section", "3"),
                      ("bifurcation", "4-5"), ("branches", "7")):
        at = page.index(f'src="{fig}.png"')
        assert [h for h in heads if where[h] < at][-1] == head, (fig, head)


@pytest.mark.parametrize("argv, message", [
    (["report", "--params", "no/such/file.toml"], "--params no/such/file.toml"),
    (["report", "--preset", "real", "--lyapunov-periods", "-5"], "lyapunov_periods=-5.0: must be a finite number > 0"),
    (["report", "--preset", "real", "--section-points", "many"], "--section-points 'many': not an integer"),
    (["report", "--preset", "real", "--mu-range", "0.9", "0.5"], "mu_range=(0.9, 0.5)"),
    (["report", "--preset", "real", "--samples", "100"], "--samples: the propensity section's samples; add --scatter"),
    (["report", "--preset", "real", "--scatter", "no/such/scatter.toml"], "--scatter no/such/scatter.toml"),
    (["report", "--preset", "real", "--scatter", "SCATTER", "--samples", "3"], "propensity_samples=3"),
    (["report", "--preset", "real", "--curve-param", "nope"], "--curve-param 'nope': not a parameter of the brake"),
    (["report", "--preset", "real", "--curve-param", "mu_s"], "curve_param='mu_s': must be the name of a parameter"),
    (["report", "--preset", "real", "--curve-range", "20", "30"], "--curve-range (20, 30): must contain the brake's p"),
    (["report", "--preset", "real", "--curve-range", "30", "20"], "curve_range=(30.0, 20.0): must be two finite"),
])
def test_report_bad_options_exit_2_naming_them(argv, message, capsys, tmp_path):
    scatter = tmp_path / "scatter.toml"
    scatter.write_text("[k_H]\ndistribution = 'lognormal'\ncov = 0.2\n")
    argv = [str(scatter) if a == "SCATTER" else a for a in argv]
    assert main(argv + ["--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_report_branch_diagram_locates_the_hopf_point(tmp_path):
    """Section 7: the Hopf point continuation reports is where the full Jacobian's
    eigenvalues (numpy, independently) cross the imaginary axis."""
    from dataclasses import replace

    from brakelib.model import equations

    prm = brakelib.fundamental()
    res = brake_report(prm, tmp_path / "f", replace(TINY, mu_range=(0.4, 0.6), branch_doublings=0), title="f")
    hb = [s["value"] for s in res.summary["branches"]["special"] if s["type"] == "HB"]
    assert len(hb) == 1

    def growth(mu):
        p = prm.replace(mu_s=mu)
        J = np.zeros((4, 4))
        equations.jac(equations.equilibrium(p).y, equations.pack(p), J)
        return np.linalg.eigvals(J).real.max()

    assert growth(hb[0] - 1e-5) < 0 < growth(hb[0] + 1e-5)
    assert (tmp_path / "f" / "branches.png").is_file() and "7. Branches by continuation" in res.index.read_text()


def test_report_propensity_section_matches_the_study(tmp_path):
    """Section 8 (``report --scatter``): the occurrences it shows and stores are those of
    ``brakelib.studies.propensity.propensity`` for the same scatter and samples, with
    its figures written and linked."""
    from brakelib.book.brake_report import _Page, _propensity_html
    from brakelib.studies.brake_analysis import scatter_propensity
    from brakelib.studies.propensity import CLOSED_FORM, propensity
    from brakelib.studies.scatter import scatter_from_mapping

    brake = brakelib.real()
    sc = scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.3},
                               "matrix": {"mu_s": [0.3, 0.5, 0.8], "p": [5.0, 20.0]}}, brake)
    page = _Page(tmp_path)
    summary = _propensity_html(page, scatter_propensity(brake, sc, 512), sc, brake, 512)
    body = "".join(page.sections)
    stems = [stem for stem, _, _ in page.figures]
    ref = propensity(brake, sc, 512, CLOSED_FORM, matrix=True)
    for o in CLOSED_FORM:
        r = ref.outcomes[o]
        assert summary["outcomes"][o]["k"] == r.k and summary["outcomes"][o]["n"] == 512
        assert (f"<th>{o.replace('_', ' ')}</th><td>{100 * r.occurrence:.1f}% [{100 * r.ci_low:.1f}, "
                f"{100 * r.ci_high:.1f}] of 512</td>") in body
    assert stems == ["propensity_convergence", "propensity_matrix"]
    assert summary["computed"] and summary["robust_suppression"] and "k_H" in summary["sobol"]["mu_crit_19"]


def test_report_curves_section_lists_the_codimension_two_points(tmp_path):
    """Section 7b: the curves in (mu_s, p) start from section 7's points and carry the
    codimension-two points the library finds on them, here the real brake's cusp of
    cycles (10% damping) and the Chenciner point of its Neimark-Sacker curve."""
    from dataclasses import replace

    from brakelib.dynamics import continuation as cont
    from brakelib.dynamics.cycle_curves import continue_cycle_curve

    prm = brakelib.real().with_damping(0.1)
    res = brake_report(prm, tmp_path / "r", replace(TINY, mu_range=(0.6, 0.7), branch_doublings=0), title="r")
    cv = res.summary["curves"]
    assert cv["computed"] and cv["param"] == "p" and cv["range"] == [5.0, 20.0] and cv["failed"] == []
    kinds = {c["kind"]: c for c in cv["curves"]}
    assert sorted(kinds) == ["HB", "LPC", "NS"]
    (cpc,) = [s for s in kinds["LPC"]["special"] if s["type"] == "CPC"]
    (ch,) = [s for s in kinds["NS"]["special"] if s["type"] == "CH"]
    # the same as the library's own curve from the first fold of the same run
    an = cont.analyse(prm, "mu_s", (0.3, 0.7), start="hopf", max_doublings=0,
                      settings=cont.ContinuationSettings(max_points=TINY.branch_points))
    lpc = [s for s in an.special if s.type == "LPC"][0]
    direct = [s for s in continue_cycle_curve(prm, lpc, "mu_s", (0.3, 0.7), "p", (5.0, 20.0)).special
              if s.type == "CPC"][0]
    assert (cpc["a"], cpc["b"]) == pytest.approx((direct.a, direct.b), abs=1e-9)
    assert 9.0 < ch["b"] < 9.6  # the bifurcation chapter's 9.289 psi, on a curve over 5..20 psi
    page = res.index.read_text()
    at = page.index("<h2>7b. ")
    assert "cusp of cycles" in page[at:] and page.index('src="curves.png"') > at
    assert (tmp_path / "r" / "curves.csv").is_file() or any(f["png"] == "curves.png" for f in res.summary["figures"])
