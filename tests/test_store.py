"""The labelled Zarr store: labels and attributes, refusal of another sweep's store,
failed points retried on resume, and an interrupted driver resumed to a store
identical, bit for bit, to an uninterrupted run's."""
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import _points
from brakelib.dynamics import store as st
from brakelib.dynamics.sweep import save_csv, save_npz

AXES = {"a": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0], "b": [0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5]}  # 48 points
VARS = [st.Variable("v", "float64", "m/s", "a wave"), st.Variable("k", "int64", "", "an index")]
IDENT = {"function": "tests._points.wave", "params": {"c": 1.0}, "settings": {"t": 2.0}}
TESTS = Path(__file__).resolve().parent


def run(path, func=_points.wave, **kw):
    kw.setdefault("n_workers", 1)
    return st.sweep_to_store(func, AXES, path, VARS, IDENT, axis_units={"a": "s", "b": "kg"}, **kw)


def same_values(p, q):
    a, b = st.open_store(p), st.open_store(q)
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        if x.dtype.kind in "fiub":
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), name
        else:
            assert x.tolist() == y.tolist(), name
    for c in a.coords:
        assert a[c].values.tobytes() == b[c].values.tobytes()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("ref") / "ref.zarr"
    summary = run(path)
    assert (summary.points, summary.ok, summary.computed) == (48, 48, 48)
    return path


def test_labels_units_and_attributes(reference):
    ds = st.open_store(reference)
    assert ds["v"].dims == ("a", "b") and ds["v"].shape == (6, 8)
    assert ds["a"].values.tolist() == AXES["a"] and ds["b"].attrs["units"] == "kg"
    assert ds["v"].attrs["units"] == "m/s" and ds["k"].dtype == np.int64
    assert ds["v"].values[2, 3] == _points.wave(2.0, 3.5)["v"]  # row = a, column = b
    ident = ds.attrs["brakelib_sweep"]
    assert ident["params"] == {"c": 1.0} and ident["settings"] == {"t": 2.0} and ident["brakelib_version"]
    assert {"brakelib", "git_commit", "numpy", "numba"} <= set(ds.attrs["code"])
    assert ds["status"].attrs["flag_meanings"] == "missing ok failed unbounded"
    assert st.summarize(ds) == {"missing": 0, "ok": 48, "failed": 0, "unbounded": 0}


def test_other_sweep_is_refused_with_the_reason(reference):
    with pytest.raises(st.StoreExists, match="resume"):
        run(reference)
    other = {**IDENT, "settings": {"t": 3.0}}
    with pytest.raises(st.StoreMismatch, match=r"settings.t=2.0, this sweep has settings.t=3.0"):
        st.sweep_to_store(_points.wave, AXES, reference, VARS, other, resume=True)
    with pytest.raises(st.StoreMismatch, match=r"axes.b="):
        st.sweep_to_store(_points.wave, {**AXES, "b": AXES["b"][:-1]}, reference, VARS, IDENT, resume=True)
    nothing = run(reference, resume=True)  # the same sweep: nothing left to do
    assert nothing.computed == 0 and nothing.ok == 48


def test_failed_points_are_recorded_then_retried_on_resume(tmp_path, reference, monkeypatch):
    flag = tmp_path / "flag"
    flag.touch()
    monkeypatch.setenv("FLAKY_FILE", str(flag))
    first = run(tmp_path / "f.zarr", func=_points.flaky, n_workers=2)
    assert (first.ok, first.failed) == (40, 8)
    ds = st.open_store(tmp_path / "f.zarr")
    assert set(ds["message"].values[1]) == {"RuntimeError: transient failure"} and np.isnan(ds["v"].values[1]).all()
    flag.unlink()
    seen = []
    again = run(tmp_path / "f.zarr", func=_points.flaky, resume=True, on_outcome=lambda o: seen.append(o.index))
    assert again.computed == 8 and sorted(seen) == list(range(8, 16)) and again.ok == 48
    same_values(tmp_path / "f.zarr", reference)


def test_exports_from_the_store(reference, tmp_path):
    res = st.as_sweep_result(st.open_store(reference))
    assert res.grid[9] == {"a": 1.0, "b": 1.5} and res.results[9]["v"] == _points.wave(1.0, 1.5)["v"]
    save_npz(res, tmp_path / "m.npz")
    assert np.load(tmp_path / "m.npz")["v"].shape == (48,)
    save_csv(res, tmp_path / "m.csv")
    head = (tmp_path / "m.csv").read_text().splitlines()[0].split(",")
    assert head[:2] == ["a", "b"] and head[-2:] == ["status", "message"] and "v" in head


DRIVER = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    import _points, test_store
    from brakelib.dynamics import store
    store.sweep_to_store(_points.wave_sleepy, test_store.AXES, {path!r}, test_store.VARS, test_store.IDENT,
                         axis_units={{"a": "s", "b": "kg"}}, n_workers=2, flush_seconds=0.1)
""")


def test_interrupted_driver_resumes_to_an_identical_store(tmp_path, reference):
    path = tmp_path / "cut.zarr"
    import zarr

    env = {**os.environ, "POINT_SLEEP": "0.1", "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen([sys.executable, "-c", DRIVER.format(tests=str(TESTS), path=str(path))], env=env,
                            start_new_session=True)
    done = 0
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
            if (path / "status" / "zarr.json").exists():
                try:
                    done = int(np.count_nonzero(zarr.open_array(str(path / "status"), mode="r")[...]))
                except Exception:  # caught mid-creation
                    continue
                if done >= 10:
                    break
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its workers, like a lost node
        proc.wait()
    assert 10 <= done < 48, "the driver was not interrupted mid-sweep"
    before = st.summarize(st.open_store(path))
    missing = before["missing"] + before["failed"]
    assert 0 < missing < 48
    seen = []
    after = run(path, resume=True, n_workers=2, on_outcome=lambda o: seen.append(o.index))
    assert after.computed == missing == len(seen) and after.ok == 48
    same_values(path, reference)
