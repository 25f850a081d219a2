"""Sweep backends give identical results in grid order."""
import functools

import numpy as np
import pytest

from brakelib import presets
from brakelib.dynamics.lyapunov import lyapunov_spectrum
from brakelib.dynamics.sweep import save_csv, save_npz, sweep

FUNC = functools.partial(lyapunov_spectrum, t_transient=0.005, t_total=0.005)


@pytest.fixture(scope="module")
def grid():
    return [presets.real().with_damping(s) for s in (1.0, 0.5, 0.25)]


@pytest.fixture(scope="module")
def serial(grid):
    return sweep(FUNC, grid, n_workers=1)


def test_local_pool_matches_serial(grid, serial):
    par = sweep(FUNC, grid, backend="local", n_workers=2)
    assert par.grid == serial.grid
    for a, b in zip(serial.results, par.results):
        assert np.array_equal(a.exponents, b.exponents)


def test_dask_matches_serial(grid, serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        res = sweep(FUNC, grid, backend="dask", client=client)
    for a, b in zip(serial.results, res.results):
        assert np.array_equal(a.exponents, b.exponents)


def test_dict_grid_and_save(tmp_path):
    res = sweep(_square_sum, {"a": [1, 2], "b": [10.0, 20.0, 30.0]}, n_workers=1)
    assert res.axes == {"a": [1, 2], "b": [10.0, 20.0, 30.0]}
    assert [r["s"] for r in res.results] == [a * a + b for a in (1, 2) for b in (10.0, 20.0, 30.0)]
    save_npz(res, tmp_path / "r.npz")
    d = np.load(tmp_path / "r.npz")
    np.testing.assert_array_equal(d["s"], [r["s"] for r in res.results])
    np.testing.assert_array_equal(d["grid_a"], [1, 1, 1, 2, 2, 2])
    save_csv(res, tmp_path / "r.csv")
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert lines[0].split(",")[:3] == ["a", "b", "s"] and len(lines) == 7


def test_save_dataclass_results(serial, tmp_path):
    save_csv(serial, tmp_path / "l.csv")
    head = (tmp_path / "l.csv").read_text().splitlines()[0].split(",")
    assert "exponents_0" in head and "kaplan_yorke_dimension" in head
    save_npz(serial, tmp_path / "l.npz")
    assert np.load(tmp_path / "l.npz")["exponents"].shape == (3, 4)


def test_bad_backend():
    with pytest.raises(ValueError):
        sweep(_square_sum, [], backend="mpi")


def _square_sum(a, b):
    return {"s": a * a + b, "v": np.array([a, b])}


def test_warmup_runs_once_in_the_driver_and_forked_workers_inherit_it():
    import os

    import _points

    _points.WARMED["by"] = None
    res = sweep(_points.warmed_by, {"a": [1.0, 2.0, 3.0], "b": [0, 1]}, n_workers=2, warmup=_points.warm_here)
    assert res.status == ["ok"] * 6
    assert {r["warmed_by"] for r in res.results} == {os.getpid()}   # marked here, before the fork
    assert all(r["pid"] != os.getpid() for r in res.results)        # and computed by the workers


@pytest.mark.parametrize("kwargs", [dict(n_workers=1), dict(n_workers=2, start_method="spawn")])
def test_warmup_not_called_where_nothing_inherits_it(kwargs):
    import _points

    _points.WARMED["by"] = None
    res = sweep(_points.warmed_by, {"a": [1.0, 2.0], "b": [0]}, warmup=_points.warm_here, **kwargs)
    assert res.status == ["ok"] * 2 and _points.WARMED["by"] is None
    assert all(r["warmed_by"] is None for r in res.results)


def test_failing_warmup_leaves_the_points_to_report():
    import _points

    res = sweep(_points.warmed_by, {"a": [1.0, 2.0], "b": [0]}, n_workers=2, warmup=_points.warm_fails)
    assert res.status == ["ok"] * 2 and [r["v"] for r in res.results] == [1.0, 2.0]
