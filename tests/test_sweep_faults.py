"""Sweeps lose nothing: a raising point, an unbounded point, a killed local worker, a
point that kills its worker, a killed Dask worker."""
import multiprocessing as mp
import os
import signal

import pytest

import _points
from brakelib.dynamics.sweep import FAILED, MISSING, OK, UNBOUNDED, sweep

GRID = {"a": [0, 1, 2, 3, 4], "b": [0.5, 1.5, 2.5, 3.5]}  # 20 points


def values(res):
    """The deterministic part of each result (not the worker's pid)."""
    return [None if r is None else (r["v"], r["k"]) for r in res.results]


@pytest.fixture(scope="module")
def serial():
    return sweep(_points.wave, GRID, n_workers=1)


def test_raising_point_is_recorded_and_retried_alone():
    res = sweep(_points.raises_at, GRID, n_workers=2)
    assert res.counts == {OK: 16, FAILED: 4, UNBOUNDED: 0, MISSING: 0}
    bad = [i for i, g in enumerate(res.grid) if g["a"] == 2]
    assert res.failed == bad
    assert all(res.messages[i] == "ValueError: no answer at a=2" for i in bad)
    assert all(res.results[i] is None for i in bad) and all(res.messages[i] == "" for i in range(20) if i not in bad)
    # the failed points alone, with a function that now succeeds
    seen = []
    fixed = res.retry_failed(_points.wave, n_workers=1, on_outcome=lambda o: seen.append(o.index))
    assert sorted(seen) == bad and fixed.computed == 4
    assert fixed.counts[OK] == 20 and values(fixed) == values(sweep(_points.wave, GRID, n_workers=1))


def test_only_and_unbounded():
    res = sweep(_points.escapes, GRID, n_workers=1, only=[0, 19, 19])
    assert res.computed == 2 and res.status[0] == OK and res.status[19] == UNBOUNDED
    assert res.status.count(MISSING) == 18
    with pytest.raises(ValueError, match="only: index 20"):
        sweep(_points.escapes, GRID, only=[20])
    with pytest.raises(ValueError, match="max_tries"):
        sweep(_points.escapes, GRID, max_tries=0)


def test_killed_local_worker_is_replaced(serial, monkeypatch):
    monkeypatch.setenv("POINT_SLEEP", "0.15")
    killed = []

    def kill_busy_worker(out):
        if len(killed) == 0 and out.index >= 3:
            busy = [p.pid for p in mp.active_children() if p.pid != out.value["pid"]]
            os.kill(busy[0], signal.SIGKILL)  # mid-point: every point sleeps 0.15 s
            killed.append(busy[0])

    res = sweep(_points.wave_sleepy, GRID, n_workers=2, on_outcome=kill_busy_worker)
    assert killed and res.counts[OK] == 20
    assert values(res) == values(serial)
    pids = {r["pid"] for r in res.results}
    assert killed[0] not in pids or len(pids) >= 3  # a replacement worker finished the points


def test_point_that_kills_its_worker_fails_alone(serial):
    res = sweep(_points.dies_at, GRID, n_workers=2, max_tries=2)
    bad = [i for i, g in enumerate(res.grid) if g["a"] == 3]
    assert res.failed == bad and res.counts[OK] == 16
    assert "worker process died (exit code 7)" in res.messages[bad[0]] and "2 times" in res.messages[bad[0]]
    good = [i for i in range(20) if i not in bad]
    assert [values(res)[i] for i in good] == [values(serial)[i] for i in good]


def test_killed_dask_worker_is_rescheduled(serial, monkeypatch):
    distributed = pytest.importorskip("distributed")
    monkeypatch.setenv("POINT_SLEEP", "0.15")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        killed = []

        def kill_busy_worker(out):
            if not killed and out.index >= 3:
                victim = next(p for p in pids if p != out.value["pid"])
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        res = sweep(_points.wave_sleepy, GRID, backend="dask", client=client, on_outcome=kill_busy_worker)
    assert killed and res.counts[OK] == 20
    assert values(res) == values(serial)
