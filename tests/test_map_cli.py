"""Maps through the store (lyapunov_map(store=...), LyapunovMap.from_store/to_store) and
the ``brakelib map`` command: JSON summary, resume, refusal, plot, bad input."""
import json

import numpy as np
import pytest

from brakelib import maps, presets
from brakelib.cli import main

T_TR, T_TOT = 0.01, 0.01  # s: short real-brake horizons (~30 squeal periods each)
FIELDS = ("lambda1", "stderr", "chaotic", "unbounded", "period", "sum_rule_ok")
ARGS = ["map", "--preset", "real", "--set", "c_a=360", "--set", "c_b=1300", "--x", "p", "5", "10", "2",
        "--y", "mu_s", "0.3", "0.8", "2", "--t-transient", str(T_TR), "--t-total", str(T_TOT), "--n-points", "16",
        "--workers", "1"]


@pytest.fixture(scope="module")
def base():
    return presets.real(c_a=360.0, c_b=1300.0)


@pytest.fixture(scope="module")
def in_memory(base):
    return maps.lyapunov_map(base, "p", [5.0, 10.0], "mu_s", [0.3, 0.8], t_transient=T_TR, t_total=T_TOT,
                             n_points=16, n_workers=1)


def assert_same_map(a, b):
    assert a.x_name == b.x_name and a.y_name == b.y_name
    assert a.x.tobytes() == b.x.tobytes() and a.y.tobytes() == b.y.tobytes()
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), f


def test_store_map_equals_in_memory_map(base, in_memory, tmp_path):
    m = maps.lyapunov_map(base, "p", [5.0, 10.0], "mu_s", [0.3, 0.8], t_transient=T_TR, t_total=T_TOT,
                          n_points=16, n_workers=1, store=tmp_path / "m.zarr")
    assert_same_map(m, in_memory)
    assert m.counts == in_memory.counts and sum(m.counts.values()) == 4
    back = maps.LyapunovMap.from_store(tmp_path / "m.zarr")
    assert_same_map(back, in_memory)
    assert (back.t_transient, back.t_total) == (T_TR, T_TOT)
    in_memory.to_store(tmp_path / "copy.zarr", base=base, n_points=16)
    assert_same_map(maps.LyapunovMap.from_store(tmp_path / "copy.zarr"), in_memory)


def test_cli_map_json_resume_and_refusal(in_memory, tmp_path, capsys):
    store = str(tmp_path / "cli.zarr")
    assert main(ARGS + ["--store", store, "--json", "--plot", str(tmp_path / "m.png")]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert set(summary) == {"store", "points", "ok", "failed", "unbounded", "seconds"}
    assert (summary["store"], summary["points"], summary["ok"] + summary["unbounded"]) == (store, 4, 4)
    assert (tmp_path / "m.png").stat().st_size > 1000
    assert_same_map(maps.LyapunovMap.from_store(store), in_memory)
    # the store exists: refused without --resume; with it, nothing is left to compute
    assert main(ARGS + ["--store", store]) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(ARGS + ["--store", store, "--resume"]) == 0
    out = capsys.readouterr()
    assert "(0 computed now" in out.out
    # another brake into the same store: refused, naming the difference
    other = [a if a != "c_a=360" else "c_a=400" for a in ARGS]
    assert main(other + ["--store", store, "--resume"]) == 2
    err = capsys.readouterr().err
    assert "params.c_a=360.0, this sweep has params.c_a=400.0" in err and "refusing" in err


def test_cli_map_progress_and_exports(tmp_path, capsys):
    store = str(tmp_path / "p.zarr")
    args = ARGS[:ARGS.index("--x")] + ["--x", "p", "5", "10", "1", "--y", "mu_s", "0.5", "0.5", "1"]
    args += ARGS[ARGS.index("--t-transient"):]
    assert main(args + ["--store", store, "--indicator", "period", "--plot", str(tmp_path / "per.png"),
                        "--csv", str(tmp_path / "m.csv"), "--npz", str(tmp_path / "m.npz")]) == 0
    out = capsys.readouterr()
    assert "map: 1/1 done, 0 failed, 0 unbounded, 0 remaining, ETA" in out.err
    assert "1 points in" in out.out
    assert (tmp_path / "per.png").exists() and np.load(tmp_path / "m.npz")["lambda1"].shape == (1,)
    assert (tmp_path / "m.csv").read_text().splitlines()[0].startswith("mu_s,p,")


@pytest.mark.parametrize("change, message", [
    (["--x", "p", "5", "10", "0"], "N=0 must be >= 1"),
    (["--x", "foo", "5", "10", "2"], "unknown parameter 'foo'"),
    (["--x", "mu_s", "0.3", "0.8", "2"], "two different parameters"),
    (["--y", "mu_s", "-1", "0.8", "2"], "mu_s=-1: mu_s=-1.0: must be > 0"),
    (["--t-total", "0"], "--t-total=0.0: must be > 0"),
    (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs --backend dask"),
])
def test_cli_map_bad_input(change, message, tmp_path, capsys):
    args = list(ARGS)
    flag = change[0]
    if flag in args:
        i = args.index(flag)
        width = 5 if flag in ("--x", "--y") else 2
        args[i:i + width] = change
    else:
        args += change
    assert main(args + ["--store", str(tmp_path / "bad.zarr")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "bad.zarr").exists()
