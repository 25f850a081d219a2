"""brakelib.notebook: papermill parameters are checked against the parameters cell."""
import pytest

from brakelib.book.notebook import assigned_names, check_parameters

OWN = "# Parameters of this page (papermill: -p NAME VALUE)\nmu_s = 0.85\nt_total, dt = 10.0, None\nx: int = 3\n"


def test_assigned_names():
    assert assigned_names(OWN) == ["mu_s", "t_total", "dt", "x"]


def test_known_injected_names_pass():
    assert check_parameters(["import x", OWN, "# Parameters\nmu_s = 0.9\n", "print(1)"]) == ["mu_s"]
    assert check_parameters([OWN]) == []


def test_typo_fails_naming_it_and_the_valid_names():
    with pytest.raises(ValueError, match=r"'mu_ss'.*parameters are: mu_s, t_total, dt, x"):
        check_parameters([OWN, "# Parameters\nmu_ss = 0.9\n"])


def test_no_history_checks_nothing():
    # nbval runs cells without storing history; papermill, which injects, stores it
    assert check_parameters([]) == []
    assert check_parameters(["print(1)"]) == []


# ---- typed parameters: the value's kind comes from the default (or an annotation)
TYPED = ('# Parameters of this page\npresets = ["fundamental", "real"]\nv_max = 1.0\n'
         'mu_min, mu_max, n_mu = 0.3, 1.0, 141\ntheta_A: str | float = "text"\noverrides = {}\n'
         'bif = (1.0, 0.1, 46)\n')


def _check(injected: str) -> dict:
    ns: dict = {}
    exec(injected, ns)
    check_parameters([TYPED, "# Parameters\n" + injected], ns)
    return {k: v for k, v in ns.items() if k != "__builtins__"}


@pytest.mark.parametrize("injected, message", [
    ("presets = 5", r"presets = 5: expected a list of strings"),
    ("presets = ['real', 3]", r"presets\[1\] = 3: expected a string"),
    ("v_max = 'fast'", r"v_max = 'fast': expected a finite number \(default 1.0\)"),
    ("v_max = float('inf')", r"v_max = inf: expected a finite number"),
    ("n_mu = 3.5", r"n_mu = 3.5: expected an integer \(default 141\)"),
    ("n_mu = True", r"n_mu = True: expected an integer"),
    ("bif = [1.0, 0.1]", r"bif = \[1.0, 0.1\]: expected a sequence of 3 values"),
    ("overrides = 'k_H=3'", r"overrides = 'k_H=3': expected a mapping"),
    ("theta_A = [0.1]", r"theta_A = \[0.1\]: expected str or float"),
])
def test_mistyped_parameter_fails_naming_it(injected, message):
    with pytest.raises(ValueError, match=message):
        _check(injected)


def test_numbers_written_as_strings_are_read_as_numbers():
    # YAML 1.1 (papermill -y) reads 3.0e7 as a string
    out = _check("v_max = '3.0e7'\noverrides = {'k_H': '3.0e7', 'name': 'mine'}\nn_mu = 21.0\nbif = [1, 0.5, 3]")
    assert out["v_max"] == 3.0e7 and isinstance(out["v_max"], float)
    assert out["overrides"] == {"k_H": 3.0e7, "name": "mine"}
    assert out["n_mu"] == 21 and isinstance(out["n_mu"], int)
    assert out["bif"] == (1.0, 0.5, 3)
    assert _check("theta_A = 0.2")["theta_A"] == 0.2 and _check("theta_A = 'kmu2'")["theta_A"] == "kmu2"


def test_papermill_path_parameters_are_accepted():
    assert check_parameters([TYPED, "# Parameters\nPAPERMILL_OUTPUT_PATH = 'x.ipynb'\n"], {}) == []


# ---- the runner: YAML 1.2 numbers, runs never clobber, builds never write the clone
def _tools():
    import importlib
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
    return importlib.import_module("run_notebooks"), importlib.import_module("stage_book")


def test_yaml_and_p_values_read_as_numbers():
    run, _ = _tools()
    assert run.read_yaml("overrides: {k_H: 3.0e7, p: 20, q: 1e-3, s: .5, name: abc}") == \
        {"overrides": {"k_H": 3.0e7, "p": 20, "q": 1e-3, "s": 0.5, "name": "abc"}}
    assert run.read_value("3.0e7") == 3.0e7 and run.read_value("5") == 5 and run.read_value("None") is None
    assert run.read_value("text") == "text" and run.read_value("True") is True
    with pytest.raises(SystemExit, match="expected a mapping"):
        run.read_yaml("[1, 2]")


def test_run_folders_are_new_each_time(tmp_path, monkeypatch):
    run, _ = _tools()
    monkeypatch.setattr(run, "RUNS", tmp_path)
    folders = {run.run_folder("model") for _ in range(3)}
    assert len(folders) == 3 and all(f.is_dir() and f.parent == tmp_path for f in folders)


def test_staging_refuses_the_clone_itself():
    _, stage = _tools()
    with pytest.raises(SystemExit, match="refusing"):
        stage.stage(stage.ROOT / "book")


# ---- figures: where they go, their data, legible ticks
def test_savefig_without_env_writes_beside_the_working_directory(tmp_path, monkeypatch):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from brakelib.book import plotting

    monkeypatch.delenv("BRAKELIB_FIG_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    fig, ax = plt.subplots()
    x = np.linspace(0, 1, 5)
    plotting.savefig(fig, "f1", data={"x": x, "y": x ** 2})
    plotting.savefig(fig, "f2", data={"points": np.ones((3, 4)), "x": x})
    assert (tmp_path / "figures" / "f1.png").is_file()
    table = np.loadtxt(tmp_path / "figures" / "f1.csv", delimiter=",", skiprows=1)
    assert np.allclose(table[:, 1], x ** 2)
    assert np.load(tmp_path / "figures" / "f2.npz")["points"].shape == (3, 4)
    plt.close(fig)


def test_symlog_ticks_leave_the_linear_zone_unlabelled():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brakelib.book import plotting

    fig, ax = plt.subplots()
    ax.plot([0, 1], [-830.0, 0.15])
    ax.set_yscale("symlog", linthresh=0.15)
    plotting.symlog_ticks(ax, 0.15)
    ticks = [t for t in ax.get_yticks() if t != 0]
    assert 0 in ax.get_yticks()
    assert min(abs(t) for t in ticks) >= 1.0  # the first label is a decade beyond linthresh
    assert len(ax.get_yticks()) <= 7
    plt.close(fig)


def test_parallel_runs_start_longest_first_forward_the_arguments_and_stop_on_failure(tmp_path, monkeypatch):
    import json
    import subprocess
    import threading
    from pathlib import Path
    from types import SimpleNamespace

    run, _ = _tools()
    nbs = [Path(f"/book/{n}.ipynb") for n in ("a", "b", "c", "d")]
    monkeypatch.setattr(run, "TIMES", tmp_path / "times.json")
    calls, lock = [], threading.Lock()

    def fake(cmd, capture_output, text, fail=()):
        with lock:
            calls.append(cmd[2:])
        return SimpleNamespace(returncode=1 if cmd[3] in fail else 0, stdout="", stderr="")

    monkeypatch.setattr(subprocess, "run", fake)
    args = SimpleNamespace(jobs=1)
    argv = ["--output-dir", "/x", "--jobs", "2", "--only", "a", "-p", "n", "3"]
    assert run.run_parallel(nbs, args, argv) == 0
    # no recorded times: the book's order reversed; --only/--jobs dropped, the rest forwarded
    assert [c[1] for c in calls] == ["d", "c", "b", "a"]
    assert all(c[0] == "--only" and c[2:] == ["--output-dir", "/x", "-p", "n", "3"] for c in calls)
    assert set(json.loads((tmp_path / "times.json").read_text())) == {"a", "b", "c", "d"}
    (tmp_path / "times.json").write_text(json.dumps({"a": 9.0, "b": 1.0, "c": 5.0, "d": 2.0}))
    calls.clear()
    assert run.run_parallel(nbs, args, []) == 0
    assert [c[1] for c in calls] == ["a", "c", "d", "b"]  # longest first
    (tmp_path / "times.json").write_text(json.dumps({"a": 9.0, "b": 1.0, "c": 5.0, "d": 2.0}))
    calls.clear()
    monkeypatch.setattr(subprocess, "run", lambda cmd, **kw: fake(cmd, **kw, fail=("c",)))
    assert run.run_parallel(nbs, args, []) == 1
    assert [c[1] for c in calls] == ["a", "c"]  # one job at a time: nothing starts after the failure
    # a failed run leaves the recorded times as they were
    assert json.loads((tmp_path / "times.json").read_text()) == {"a": 9.0, "b": 1.0, "c": 5.0, "d": 2.0}


@pytest.mark.parametrize("bad", ["0", "-2", "two"])
def test_jobs_must_be_a_positive_count(bad, capsys):
    run, _ = _tools()
    with pytest.raises(SystemExit):
        run.parse(["--jobs", bad])
    assert "--jobs" in capsys.readouterr().err


def test_heaviest_first_orders_by_recorded_durations(tmp_path):
    import json
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
    import booktoc

    def nb(name, durations):
        p = tmp_path / f"{name}.ipynb"
        cells = [{"cell_type": "code", "metadata": {"papermill": {"duration": d}}} for d in durations]
        p.write_text(json.dumps({"cells": cells}))
        return p

    a, b, c, d = nb("a", [1.0, 2.0]), nb("b", [10.0]), nb("c", []), nb("d", [0.5, None, 5.0])
    assert booktoc.recorded_seconds(d) == pytest.approx(5.5)
    assert booktoc.heaviest_first([a, b, c, d]) == [b, d, a, c]
    # measured seconds win over the recorded ones; ties fall back to the reversed book order
    assert booktoc.heaviest_first([a, b, c, d], {"c": 100.0}) == [c, b, d, a]
    e = nb("e", [])
    assert booktoc.heaviest_first([c, e]) == [e, c]
