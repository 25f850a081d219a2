"""brakelib.book.cache: a result computed once per run of the chapters, loaded by every
later call with the same inputs, computed by one process when two ask at once, and never
shared without the run's directory."""
import multiprocessing as mp
import pickle

import numpy as np
import pytest

import brakelib
from brakelib.book import cache


def counted(log, x, scale=1.0):
    """x * scale, with one line appended to ``log`` per evaluation."""
    with open(log, "a") as f:
        f.write("1\n")
    import time

    time.sleep(0.3)
    return {"x": np.asarray(x, float) * scale, "brake": brakelib.fundamental(mu_s=float(scale))}


def _calls(log):
    return len(open(log).read().split()) if log.exists() else 0


def test_without_the_run_directory_every_call_computes(tmp_path, monkeypatch):
    monkeypatch.delenv(cache.ENV, raising=False)
    log = tmp_path / "log"
    cache.computed(counted, log, [1.0, 2.0])
    cache.computed(counted, log, [1.0, 2.0])
    assert _calls(log) == 2 and cache.cache_dir() is None


def test_same_inputs_load_the_first_result_bit_for_bit(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "run"))
    log = tmp_path / "log"
    a = cache.computed(counted, log, np.array([0.1, 1 / 3]), scale=0.85)
    b = cache.computed(counted, log, np.array([0.1, 1 / 3]), scale=0.85)
    assert _calls(log) == 1
    assert pickle.dumps(a) == pickle.dumps(b) and b["brake"] == brakelib.fundamental(mu_s=0.85)
    cache.computed(counted, log, np.array([0.1, 1 / 3]), scale=0.86)       # another input: computed
    cache.computed(counted, log, np.array([0.1, 1 / 3 + 1e-16]), scale=0.85)  # the last bit counts
    assert _calls(log) == 3


def test_a_library_edit_is_another_key(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "run"))
    log = tmp_path / "log"
    cache.computed(counted, log, 1.0)
    monkeypatch.setattr(cache, "_source_hash", lambda: "edited")
    cache.computed(counted, log, 1.0)
    assert _calls(log) == 2


def _ask(args):
    run, log = args
    import os

    os.environ[cache.ENV] = run
    return float(cache.computed(counted, log, 2.0, scale=3.0)["x"])


def test_two_processes_asking_at_once_compute_once(tmp_path):
    log = tmp_path / "log"
    with mp.get_context("spawn").Pool(2) as pool:
        out = pool.map(_ask, [(str(tmp_path / "run"), log)] * 2)
    assert out == [6.0, 6.0] and _calls(log) == 1


def test_refuses_what_cannot_be_keyed(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "run"))
    with pytest.raises(TypeError, match="not a module-level function"):
        cache.computed(lambda x: x, 1.0)
    with pytest.raises(TypeError, match=r"computed\(counted\): its arguments do not pickle"):
        cache.computed(counted, tmp_path / "log", lambda: 0)
