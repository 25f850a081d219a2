"""brakelib.studies (issue 19): the occurrence, interval and Sobol estimators against
independent references, the batched closed forms against the per-brake functions,
reproducibility, the bad scatter inputs of ``brakelib propensity``, its JSON, and the
bit-identical resume of an interrupted chaos run."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

import brakelib
from brakelib.cli import main
from brakelib.model.criteria import mu_crit_negative_sliding, mu_crit_stiffness
from brakelib.model.stability import full_eigenvalues, hopf_mu
from brakelib.studies.linear import eigenvalues, linear_outputs
from brakelib.studies.occurrence import convergence, occurrence, wilson_interval
from brakelib.studies.propensity import propensity
from brakelib.studies.robust import _occ, change_under_scatter, robust_change, robust_suppression
from brakelib.studies.scatter import sample, scatter_from_mapping
from brakelib.studies.sensitivity import sobol_indices

REAL_SCATTER = {"mu_s": {"distribution": "normal", "cov": 0.1}, "k_H": {"distribution": "lognormal", "cov": 0.3},
                "k_a": {"distribution": "truncnormal", "cov": 0.2, "low": 5e8},
                "c_a": {"distribution": "uniform", "low": 2000.0, "high": 6000.0},
                "theta": {"distribution": "normal", "cov": 0.1}, "matrix": {"p": [5.0, 10.0, 20.0]}}


def test_wilson_interval_against_published_values():
    # Wilson (1927) / Newcombe (1998) table: 0 of 10 -> [0, 0.2775], 5 of 10 -> [0.2366, 0.7634]
    lo, hi = wilson_interval(0, 10)
    assert lo == 0 and hi == pytest.approx(0.27753, abs=1e-5)
    assert wilson_interval(2000, 2000)[1] == 1.0 and wilson_interval(0, 7)[0] == 0.0  # exact ends
    lo, hi = wilson_interval(5, 10)
    assert (lo, hi) == (pytest.approx(0.23659, abs=1e-5), pytest.approx(0.76341, abs=1e-5))
    # Newcombe's example 81 of 263: [0.2553, 0.3662]
    lo, hi = wilson_interval(81, 263)
    assert (lo, hi) == (pytest.approx(0.2553, abs=1e-4), pytest.approx(0.3662, abs=1e-4))
    # arrays agree with scalars
    los, his = wilson_interval(np.array([0, 5, 81]), np.array([10, 10, 263]))
    assert his[1] == pytest.approx(0.76341, abs=1e-5) and los[2] == pytest.approx(0.2553, abs=1e-4)


def test_convergence_ends_at_the_estimate():
    v = np.random.default_rng(3).random(5000) < 0.3
    c = convergence("x", v)
    o = occurrence("x", v)
    assert c.n[-1] == 5000 and c.estimate[-1] == o.occurrence and c.high[-1] == o.ci_high
    assert np.all(c.low <= c.estimate) and np.all(c.estimate <= c.high)


def test_sobol_indices_on_ishigami():
    a, b = 7.0, 0.1

    def ishigami(x):
        return (np.sin(x[0]) + a * np.sin(x[1]) ** 2 + b * x[2] ** 4 * np.sin(x[0]))[None, :]

    # analytic (Ishigami & Homma 1990; Saltelli et al. 2008)
    S1 = {"x1": 0.3139, "x2": 0.4424, "x3": 0.0}
    ST = {"x1": 0.5576, "x2": 0.4424, "x3": 0.2437}
    dists = [stats.uniform(-math.pi, 2 * math.pi)] * 3
    t = sobol_indices(ishigami, dists, ["x1", "x2", "x3"], ["f"], n=4096, seed=5, n_resamples=200)
    for k in S1:
        ix = t.indices["f"][k]
        assert abs(ix.S1 - S1[k]) <= max(2 * ix.S1_conf, 0.03), (k, ix)
        assert abs(ix.ST - ST[k]) <= max(2 * ix.ST_conf, 0.03), (k, ix)
        assert ix.S1_conf < 0.1 and ix.ST_conf < 0.1
    assert t.ranking("f") == ["x1", "x2", "x3"]


def test_sobol_intervals_are_reproducible_and_leave_numpys_global_state_alone():
    def f(x):
        return np.vstack([x[0] + 0.5 * x[1] ** 2])

    np.random.seed(11)
    before = np.random.get_state()[1].copy()
    a = sobol_indices(f, [stats.uniform()] * 2, ["a", "b"], ["y"], n=64)
    assert np.array_equal(np.random.get_state()[1], before)
    b = sobol_indices(f, [stats.uniform()] * 2, ["a", "b"], ["y"], n=64)
    assert a.indices == b.indices  # bootstrap intervals included
    c = sobol_indices(f, [stats.uniform()] * 2, ["a", "b"], ["y"], n=64, seed=1)
    assert c.indices["y"]["a"].S1_low != a.indices["y"]["a"].S1_low


def test_sobol_indices_of_one_input_and_two_outputs():
    # y1 = x, y2 = x^2 + 1 depend on their only input alone: S1 = ST = 1 for both (the
    # shapes scipy squeezes for one input must not swap outputs and inputs)
    t = sobol_indices(lambda x: np.vstack([x[0], x[0] ** 2 + 1.0]), [stats.uniform()], ["a"], ["y1", "y2"], n=512)
    for o in ("y1", "y2"):
        assert t.indices[o]["a"].S1 == pytest.approx(1.0, abs=0.02) and t.indices[o]["a"].ST == pytest.approx(1.0, abs=0.02)


def test_lambda1_sobol_is_the_estimator_on_serial_spectra_and_reaches_the_json(tmp_path, capsys):
    # the batched lambda_1 runs behind lambda1_sensitivity against the estimator fed one
    # serial lambda_1 spectrum per point (lyapunov_spectrum, one tangent vector, at the
    # batch's tolerance, the indicator's): the same indices, bit for bit; and the
    # command's JSON carries them
    from brakelib.dynamics.lyapunov import INDICATOR_RTOL, lyapunov_spectrum
    from brakelib.dynamics.system import Periods
    from brakelib.studies.sensitivity import lambda1_sensitivity

    brake = brakelib.real().with_damping(0.1)
    sc = scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.3},
                               "m_a": {"distribution": "normal", "cov": 0.05}}, brake)
    hz = (Periods(20), Periods(40))
    t = lambda1_sensitivity(sc, brake, n=8, t_transient=hz[0], t_total=hz[1])

    def serial(x):
        return np.array([[lyapunov_spectrum(brake.replace(k_H=float(x[0, j]), m_a=float(x[1, j])), *hz,
                                            n_vectors=1, rtol=INDICATOR_RTOL).lambda1 for j in range(x.shape[1])]])

    ref = sobol_indices(serial, [m.frozen() for m in sc.with_means(brake).marginals], ["k_H", "m_a"], ["lambda1"],
                        n=8)
    for k in ("k_H", "m_a"):
        assert t.indices["lambda1"][k] == ref.indices["lambda1"][k], k
    f = tmp_path / "s.toml"
    f.write_text("[k_H]\ndistribution = 'lognormal'\ncov = 0.3\n[m_a]\ndistribution = 'normal'\ncov = 0.05\n")
    rc, out, err = _run(capsys, ["propensity", "--preset", "real", "--set", "c_a=360", "--set", "c_b=1300",
                                 "--scatter", str(f), "--samples", "16", "--sobol-lambda1", "8",
                                 "--transient-periods", "20", "--total-periods", "40", "--json"])
    assert rc == 0, err
    assert json.loads(out)["sobol"]["lambda1"]["k_H"]["S1"] == t.indices["lambda1"]["k_H"].S1


@pytest.mark.parametrize("sampler,n", [("mc", 20000), ("sobol", 8192)])
def test_occurrence_of_instability_against_closed_form_probability(sampler, n):
    # fundamental model: unstable exactly above the Hopf friction of the linearisation
    brake = brakelib.fundamental()
    mu_h = hopf_mu(brake)
    mean, cov = 0.54, 0.1
    p_exact = 1 - stats.norm.cdf((mu_h - mean) / (cov * mean))
    sc = scatter_from_mapping({"mu_s": {"distribution": "normal", "mean": mean, "cov": cov}}, brake)
    res = propensity(brake, sc, n, ("instability",), sampler=sampler, seed=11)
    o = res.outcomes["instability"]
    # a 95% interval misses the truth for 1 seed in 20 by design: Monte Carlo is held to
    # the 99.9% Wilson interval (z = 3.29), QMC (far smaller error) to the 95% one
    lo, hi = wilson_interval(o.k, o.n, z=3.29) if sampler == "mc" else (o.ci_low, o.ci_high)
    assert lo <= p_exact <= hi, (o, p_exact)
    assert abs(o.occurrence - p_exact) < 0.02
    # and sample by sample: unstable exactly where mu_s exceeds the Hopf friction
    s = sample(sc, brake, 2000, sampler, seed=11)
    assert np.array_equal(linear_outputs(s.values, eq21=False).instability, s.values["mu_s"] > mu_h)


def test_same_seed_same_numbers_other_seed_other_numbers():
    brake = brakelib.real()
    sc = scatter_from_mapping({**REAL_SCATTER, "correlation": {"mu_s": {"k_H": 0.5}}}, brake)
    for sampler in ("sobol", "mc"):
        a = sample(sc, brake, 512, sampler, seed=4, matrix=True)
        b = sample(sc, brake, 512, sampler, seed=4, matrix=True)
        c = sample(sc, brake, 512, sampler, seed=5, matrix=True)
        for k in a.values:
            assert np.array_equal(a.values[k], b.values[k])
        assert np.array_equal(a.cell, b.cell)
        assert not np.array_equal(a.values["mu_s"], c.values["mu_s"])
    r1 = propensity(brake, sc, 1000, seed=2, matrix=True).as_dict()
    r2 = propensity(brake, sc, 1000, seed=2, matrix=True).as_dict()
    assert r1["outcomes"] == r2["outcomes"] and r1["cells"] == r2["cells"]


def test_copula_correlation_and_marginals():
    brake = brakelib.real()
    sc = scatter_from_mapping({"mu_s": {"distribution": "normal", "cov": 0.1},
                               "mu_k": {"distribution": "truncnormal", "cov": 0.05},
                               "correlation": {"mu_s": {"mu_k": 0.8}}}, brake)
    s = sample(sc, brake, 8192, "mc", seed=1)
    z = stats.norm.ppf(s.u)
    assert np.corrcoef(z.T)[0, 1] == pytest.approx(0.8, abs=0.02)
    assert s.values["mu_s"].mean() == pytest.approx(brake.mu_s, rel=0.01)
    assert s.values["mu_s"].std() == pytest.approx(0.1 * brake.mu_s, rel=0.03)
    assert s.values["mu_k"].max() < 1


def test_matrix_cells_and_pressure_law():
    brake = brakelib.real()
    sc = scatter_from_mapping({"matrix": {"p": [5.0, 20.0], "V": [0.3, 0.6]}}, brake)
    s = sample(sc, brake, 4000, "sobol", seed=0, matrix=True)
    assert len(s.cells) == 4 and np.all(np.bincount(s.cell, minlength=4) == 1000)
    for j, c in enumerate(s.cells):
        ref = brake.replace(p=c["p"], V=c["V"])  # eq. (29) through Params
        sel = s.cell == j
        assert np.allclose(s.values["k_H"][sel], ref.k_H, rtol=1e-14) and np.all(s.values["V"][sel] == c["V"])


def test_batched_closed_forms_against_per_brake_functions():
    brake = brakelib.real()
    s = sample(scatter_from_mapping(REAL_SCATTER, brake), brake, 64, "mc", seed=9, matrix=True)
    ev = eigenvalues(s.values)
    out = linear_outputs(s.values)
    for i in range(0, 64, 3):
        p = s.params(i)
        ref = full_eigenvalues(p)
        assert np.allclose(np.sort_complex(ev[i]), np.sort_complex(ref), rtol=1e-9, atol=1e-9 * np.abs(ref).max())
        c19 = mu_crit_stiffness(p).value
        assert (c19 is None and np.isnan(out.mu_crit_19[i])) or out.mu_crit_19[i] == pytest.approx(c19, rel=1e-12)
        c21 = mu_crit_negative_sliding(p)
        if c21.value is None:
            assert not out.negative_sliding[i]
        else:
            assert out.mu_crit_21[i] == pytest.approx(c21.value, rel=1e-12)
            assert out.negative_sliding[i] == (p.mu_s > c21.value)
        assert out.instability[i] == (ref[0].real > 0)


def test_robust_change_meets_the_target_and_is_smallest():
    brake = brakelib.real()
    s = sample(scatter_from_mapping(REAL_SCATTER, brake), brake, 1024, "sobol", seed=3)
    pct, occ, _ = robust_change(s, "k_H", "decrease", target=0.01)
    assert pct is not None and pct < 0 and occ.ci_high < 0.01
    assert _occ(s, "k_H", 1 + pct / 100 * 0.99).ci_high >= 0.01  # 1% less change misses the target


def test_robust_change_without_scatter_is_the_deterministic_table2_change():
    # a vanishing scatter (cov 1e-9) leaves every sample the brake itself, so the robust
    # change of the paper's question (eq. 21's mu_crit above 1) must be eq. (21)'s
    # deterministic change, found independently by brakelib.design.suppression
    brake = brakelib.real().with_damping(0.1)
    s = sample(scatter_from_mapping({"k_H": {"distribution": "normal", "cov": 1e-9}}, brake), brake, 512)
    rows = robust_suppression(s, ["m_a", "k_b"], outcome="negative_sliding", mu_s=1.0)
    assert [(r.parameter, r.direction) for r in rows] == [("m_a", "decrease"), ("m_a", "increase"),
                                                          ("k_b", "decrease"), ("k_b", "increase")]
    for r in rows:
        if r.deterministic_pct is None:
            assert r.pct is None, r
        else:
            assert r.pct == pytest.approx(r.deterministic_pct, rel=5e-3), r
            assert r.occurrence.k == 0 and r.criterion == "negative-sliding"
    assert rows[2].pct is None  # k_b decrease: not possible, in the paper and here


def test_combined_change_under_vanishing_scatter_puts_mu_crit_at_its_target():
    # the optimiser's combined change lifts the brake's own eq. (21) mu_crit to 1: its
    # unscattered copies must slide negatively at mu_s = 1.02 and not at 0.98
    from brakelib.design.suppression import smallest_combined_change

    brake = brakelib.real().with_damping(0.1)
    comb = smallest_combined_change(brake)
    assert comb.feasible and comb.mu_crit == pytest.approx(1.0, abs=5e-3)
    s = sample(scatter_from_mapping({"k_H": {"distribution": "normal", "cov": 1e-9}}, brake), brake, 64)
    below = change_under_scatter(s, comb.changes_pct, "negative_sliding", mu_s=0.98)
    above = change_under_scatter(s, comb.changes_pct, "negative_sliding", mu_s=1.02)
    assert (below.k, above.k, above.n) == (0, 64, 64)
    assert change_under_scatter(s, {}, "negative_sliding", mu_s=1.0).k == 64  # as built: mu_crit 0.334
    with pytest.raises(ValueError, match="not a brake parameter"):
        change_under_scatter(s, {"zeta_c": 10.0})
    with pytest.raises(ValueError, match=r"changes_pct\['m_a'\]"):
        change_under_scatter(s, {"m_a": -100.0})


@pytest.mark.parametrize("kw, needle", [({"outcome": "chaos"}, "outcome="), ({"mu_s": -1.0}, "mu_s="),
                                        ({"mu_s": float("nan")}, "mu_s=")])
def test_robust_refuses_bad_outcome_and_friction(kw, needle):
    brake = brakelib.real()
    s = sample(scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.1}}, brake), brake, 16)
    with pytest.raises(ValueError, match=needle):
        robust_suppression(s, ["m_a"], **kw)


def test_occurrence_by_matrix_axis_against_the_samples_themselves():
    brake = brakelib.real()
    sc = scatter_from_mapping({"mu_s": {"distribution": "normal", "cov": 0.1},
                               "matrix": {"p": [5.0, 20.0], "mu_s": [0.4, 0.6, 0.8]}}, brake)
    res = propensity(brake, sc, 3000, ("instability",), matrix=True)
    s = sample(sc, brake, 3000, matrix=True)  # the same seeded samples the study drew
    unstable = eigenvalues(s.values)[:, 0].real > 0
    t = res.by_matrix("instability", ("mu_s",))
    assert t.values[0].tolist() == [0.4, 0.6, 0.8] and t.n.sum() == 3000
    for j, mu in enumerate(t.values[0]):
        sel = np.array([s.cells[c]["mu_s"] == mu for c in s.cell])
        assert t.n[j] == sel.sum() and t.k[j] == unstable[sel].sum()
        assert (t.ci_low[j], t.ci_high[j]) == wilson_interval(t.k[j], t.n[j])
    t2 = res.by_matrix("instability", ("mu_s", "p"))
    assert t2.k.shape == (3, 2) and np.array_equal(t2.k.sum(axis=1), t.k)
    with pytest.raises(ValueError, match="axes"):
        res.by_matrix("instability", ("V",))
    with pytest.raises(ValueError, match="outcome"):
        res.by_matrix("chaos", ("p",))


# ---------------------------------------------------------------------------
# the command
def _run(capsys, argv):
    rc = main(argv)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


BAD = [
    ("[m_a]\ndistribution = 'normal'\ncov = 0.3\n", "m_a"),            # negative masses
    ("[m_a]\ndistribution = 'normal'\ncov = 0.3\n", "lognormal"),      # ... with the way out
    ("[nope]\ndistribution = 'normal'\ncov = 0.1\n", "nope"),
    ("[mu_s]\ndistribution = 'gamma'\ncov = 0.1\n", "distribution"),
    ("[mu_s]\ndistribution = 'normal'\ncov = -0.1\n", "cov"),
    ("[mu_s]\ndistribution = 'normal'\ncov = 5.0\n", "cov"),
    ("[mu_s]\ndistribution = 'normal'\ncov = 'x'\n", "cov"),
    ("[mu_s]\ndistribution = 'normal'\n", "cov"),
    ("[mu_s]\ndistribution = 'normal'\ncov = 0.1\nsd = 3\n", "sd"),
    ("[c_a]\ndistribution = 'uniform'\nlow = 5.0\nhigh = 1.0\n", "low"),
    ("[c_a]\ndistribution = 'uniform'\nlow = -5.0\nhigh = 1.0\n", "c_a"),
    ("[mu_k]\ndistribution = 'normal'\ncov = 0.5\n", "mu_k"),
    ("[theta]\ndistribution = 'uniform'\nlow = 0.1\nhigh = 2.0\n", "theta"),
    ("[mu_s]\ndistribution = 'normal'\ncov = 0.1\n[correlation]\nmu_s.k_H = 0.5\n", "k_H"),
    ("[mu_s]\ndistribution = 'normal'\ncov = 0.1\n[mu_k]\ndistribution = 'normal'\ncov = 0.01\n"
     "[correlation]\nmu_s.mu_k = 1.5\n", "mu_s.mu_k"),
    ("[matrix]\np = [5.0, -1.0]\n", "p"),
    ("[matrix]\nwarp = [1.0]\n", "warp"),
    ("[matrix]\np = 5.0\n", "p"),
    ("mu_s = 0.9\n", "mu_s"),
    ("[mu_s\n", "invalid TOML"),
    ("", "empty"),
]


@pytest.mark.parametrize("text,needle", BAD)
def test_bad_scatter_file_exit_2_one_line(tmp_path, capsys, text, needle):
    f = tmp_path / "scatter.toml"
    f.write_text(text)
    rc, out, err = _run(capsys, ["propensity", "--preset", "real", "--scatter", str(f), "--samples", "10"])
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "--scatter" in lines[0], err


@pytest.mark.parametrize("argv,needle", [
    (["--samples", "0"], "--samples"),
    (["--outcome", "squeal"], "--outcome"),
    (["--matrix"], "--matrix"),
    (["--resume"], "--resume"),
    (["--store", "x.zarr"], "--store"),
    (["--scatter", "/nonexistent.toml"], "nonexistent"),
    (["--outcome", "all", "--workers", "0"], "--workers=0"),
    (["--outcome", "all", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs --backend dask"),
    (["--workers", "2"], "--workers: where the chaos samples run"),
    (["--backend", "dask"], "--backend: where the chaos samples run"),
])
def test_bad_options_exit_2_one_line(tmp_path, capsys, argv, needle):
    f = tmp_path / "s.toml"
    f.write_text("[mu_s]\ndistribution = 'normal'\ncov = 0.1\n")
    rc, out, err = _run(capsys, ["propensity", "--preset", "real", "--scatter", str(f), *argv])
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1 and needle in err, err


def test_cli_json_keys_text_and_plot(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text("[mu_s]\ndistribution = 'normal'\ncov = 0.1\n[k_H]\ndistribution = 'lognormal'\ncov = 0.3\n"
                 "[matrix]\np = [5.0, 10.0]\n")
    rc, out, err = _run(capsys, ["propensity", "--preset", "real", "--scatter", str(f), "--samples", "2000",
                                 "--matrix", "--sobol", "--sobol-samples", "256", "--json", "-o",
                                 str(tmp_path / "r.json"), "--plot", str(tmp_path / "c.png")])
    assert rc == 0, err
    d = json.loads(out)
    assert {"samples", "outcomes", "sobol", "robust_suppression", "seconds"} <= set(d)
    assert d["samples"] == 2000 and set(d["outcomes"]) == {"instability", "stiffness_coupling", "negative_sliding"}
    for o in d["outcomes"].values():
        assert {"occurrence", "ci_low", "ci_high", "n"} <= set(o) and o["ci_low"] <= o["occurrence"] <= o["ci_high"]
    assert set(d["sobol"]["max_real_eigenvalue"]["mu_s"]) == {"S1", "S1_conf", "ST", "ST_conf"}
    assert len(d["cells"]) == 2 and json.loads((tmp_path / "r.json").read_text()) == d
    assert (tmp_path / "c.png").stat().st_size > 0 and "propensity:" in err
    rc, out, _ = _run(capsys, ["propensity", "--preset", "real", "--scatter", str(f), "--samples", "500",
                               "--outcome", "instability"])
    assert rc == 0 and "instability" in out and "of 500 samples" in out


def test_chaos_store_resume_bit_identical(tmp_path):
    from brakelib.dynamics.store import open_store
    from brakelib.dynamics.system import Periods

    brake = brakelib.real().with_damping(0.1)
    sc = scatter_from_mapping({"mu_s": {"distribution": "normal", "cov": 0.1}}, brake)
    kw = {"t_transient": Periods(10), "t_total": Periods(60), "chunk": 2}
    full = propensity(brake, sc, 6, ("chaos",), seed=1, store=str(tmp_path / "a.zarr"), chaos_kw=kw)

    class Stop(Exception):
        pass

    def stop(done, total, secs):
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        propensity(brake, sc, 6, ("chaos",), seed=1, store=str(tmp_path / "b.zarr"), chaos_kw={**kw, "on_chunk": stop})
    part = open_store(tmp_path / "b.zarr")
    assert (part["status"].values == 1).sum() == 2  # the first chunk kept, the rest missing
    resumed = propensity(brake, sc, 6, ("chaos",), seed=1, store=str(tmp_path / "b.zarr"), resume=True, chaos_kw=kw)
    assert resumed.chaos.computed == 4
    a, b = open_store(tmp_path / "a.zarr"), open_store(tmp_path / "b.zarr")
    for v in ("lambda1", "stderr", "chaotic", "unbounded", "status"):
        assert np.array_equal(a[v].values, b[v].values), v
    assert np.array_equal(a["lambda1"].values.view(np.int64), b["lambda1"].values.view(np.int64))
    assert full.outcomes["chaos"] == resumed.outcomes["chaos"]
    # a different run is refused, not mixed
    from brakelib.dynamics.store import StoreMismatch

    with pytest.raises(StoreMismatch):
        propensity(brake, sc, 6, ("chaos",), seed=2, store=str(tmp_path / "b.zarr"), resume=True, chaos_kw=kw)


def test_chaos_on_a_process_pool_and_on_dask_is_bit_identical_to_in_process():
    # the chunks as tasks of 2 local processes and of a 2-worker Dask LocalCluster, one
    # thread each, against one process on every thread: the same values, bit for bit,
    # and one progress call per chunk
    from brakelib.dynamics.system import Periods

    brake = brakelib.real().with_damping(0.1)
    sc = scatter_from_mapping({"mu_s": {"distribution": "normal", "cov": 0.1},
                               "k_H": {"distribution": "lognormal", "cov": 0.2}}, brake)
    kw = {"t_transient": Periods(10), "t_total": Periods(40), "chunk": 2}
    ref = propensity(brake, sc, 5, ("chaos",), seed=4, chaos_kw=kw).chaos
    for extra in ({"n_workers": 2}, {"backend": "dask", "n_workers": 2}):
        calls = []
        got = propensity(brake, sc, 5, ("chaos",), seed=4,
                         chaos_kw={**kw, **extra, "on_chunk": lambda d, t, s: calls.append((d, t))}).chaos
        assert np.array_equal(got.lambda1.view(np.int64), ref.lambda1.view(np.int64)), extra
        assert np.array_equal(got.status, ref.status) and np.array_equal(got.chaotic, ref.chaotic), extra
        assert sorted(calls)[-1] == (5, 5) and len(calls) == 3, (extra, calls)
    with pytest.raises(ValueError, match="backend="):
        propensity(brake, sc, 2, ("chaos",), chaos_kw={**kw, "backend": "slurm"})


def test_simulated_negative_sliding_against_eq21_far_from_its_threshold():
    # far below the Hopf friction (0.2) the equilibrium is stable and the motion decays:
    # steady sliding, zeta > 0; far above eq. (21)'s mu_crit (0.334 at 10% damping) the
    # cycle reaches negative sliding: the simulated verdict must match eq. (21) on both,
    # serially and on a 2-process pool alike
    from brakelib.dynamics.system import Periods
    from brakelib.studies.sliding import simulated_negative_sliding

    brake = brakelib.real().with_damping(0.1)
    for mu, expect in ((0.2, False), (0.8, True)):
        b = brake.replace(mu_s=mu)
        s = sample(scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.05}}, b), b, 4)
        eq21 = linear_outputs(s.values).negative_sliding
        got = simulated_negative_sliding(s, Periods(100), Periods(20))
        assert got.negative.tolist() == [expect] * 4 == eq21.tolist(), (mu, got)
        assert np.all(got.defined) and np.all((got.min_zeta < 0) == expect)
        pool = simulated_negative_sliding(s, Periods(100), Periods(20), n_workers=2)
        assert np.array_equal(pool.fraction, got.fraction)
    with pytest.raises(ValueError, match="samples_per_period"):
        simulated_negative_sliding(s, samples_per_period=2)
    res = propensity(brake, scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.05}}, brake), 3,
                     ("negative_sliding", "negative_sliding_simulated"),
                     sliding_kw={"t_transient": Periods(100), "t_total": Periods(20)})
    assert res.outcomes["negative_sliding_simulated"].k == res.outcomes["negative_sliding"].k == 3


def test_pool_after_a_closed_form_parallel_kernel_survives():
    # eq. (21)'s batch is a parallel kernel; run before a forked pool whose workers run
    # the parallel lambda_1 batch, it killed them under GNU OpenMP (all samples "failed"):
    # the fork-safe layer must be chosen on import, in a fresh process
    import subprocess
    import sys

    code = """
import brakelib
from brakelib.dynamics.system import Periods
from brakelib.studies.chaos import chaos_outcomes
from brakelib.studies.linear import linear_outputs
from brakelib.studies.scatter import sample, scatter_from_mapping
b = brakelib.real().with_damping(0.1)
s = sample(scatter_from_mapping({"k_H": {"distribution": "lognormal", "cov": 0.1}}, b), b, 4)
linear_outputs(s.values)
r = chaos_outcomes(s, Periods(10), Periods(20), chunk=2, n_workers=2)
print(r.status.tolist())
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == str(["ok"] * 4), out.stdout
