"""A sweep's outcomes in a labelled, resumable store: an xarray Dataset on Zarr,
written chunk by chunk as the points finish.

The Dataset has one dimension per grid axis (named after the parameter, its values as
the coordinate, its unit in the coordinate's ``units`` attribute), one variable per
result field (units and description in its attributes), ``status`` (int8, CF flags:
0 missing, 1 ok, 2 failed, 3 unbounded) and ``message`` (the failed points' one-line
errors). Its attributes hold the sweep's identity, ``brakelib_sweep`` (the function,
the parameters, the settings, the axes and the brakelib version), and ``code``
(brakelib version, git commit, numpy, numba and Python versions).

Points finish in any order; each outcome is kept in memory and its chunk is written
when the chunk is complete, or after ``flush_seconds``, or when the sweep ends or is
interrupted (Zarr replaces each chunk file atomically). Reopening the store with
``resume=True`` for the same sweep computes only the points still missing or failed;
because every point is deterministic, the final store holds the same values, bit for
bit, as an uninterrupted run's. A store made by a different sweep (other parameters,
settings, axes or code version) is refused with the first difference, never mixed.

Files: ``PATH.zarr`` (a directory). Read one with :func:`open_store` (or
``xarray.open_zarr``).
"""
from __future__ import annotations

import datetime
import json
import platform
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from brakelib.dynamics.sweep import (FAILED, MISSING, OK, UNBOUNDED, Outcome, SweepResult, _fields, expand_grid,
                                     sweep)

__all__ = ["Variable", "SweepStore", "StoreSummary", "StoreExists", "StoreMismatch", "sweep_to_store",
           "open_store", "summarize", "as_sweep_result", "STATUS_CODES", "code_version"]

#: status name -> code in the ``status`` variable.
STATUS_CODES = {MISSING: 0, OK: 1, FAILED: 2, UNBOUNDED: 3}
_STATUS_NAMES = {v: k for k, v in STATUS_CODES.items()}
_IDENTITY_ATTR = "brakelib_sweep"


class StoreExists(FileExistsError):
    """The store exists and resuming was not asked for."""


class StoreMismatch(ValueError):
    """The store was made by another sweep (the message names the first difference)."""


@dataclass(frozen=True)
class Variable:
    """One result field to store: ``name`` (the result's field), ``dtype``
    ("float64", "int64" or "bool"), ``units`` and ``description`` (attributes).
    ``fill`` (where a point is missing or failed): NaN, -1 or False."""

    name: str
    dtype: str = "float64"
    units: str = ""
    description: str = ""

    def __post_init__(self):
        if np.dtype(self.dtype).kind not in "fib":
            raise ValueError(f"Variable {self.name!r}: dtype={self.dtype!r}: must be a float, int or bool dtype")

    @property
    def fill(self):
        kind = np.dtype(self.dtype).kind
        return np.nan if kind == "f" else (-1 if kind == "i" else False)


@dataclass(frozen=True)
class StoreSummary:
    """Counts of a store after a run: ``points`` in the grid; ``ok``, ``failed``,
    ``unbounded``, ``missing`` by status; ``computed`` the points evaluated by this
    run; ``seconds`` its wall time."""

    store: str
    points: int
    ok: int
    failed: int
    unbounded: int
    missing: int
    computed: int
    seconds: float

    def as_dict(self) -> dict:
        """The command line's JSON summary: store, points, ok, failed, unbounded, seconds."""
        return {"store": self.store, "points": self.points, "ok": self.ok, "failed": self.failed,
                "unbounded": self.unbounded, "seconds": self.seconds}


def code_version() -> dict:
    """brakelib's version, the git commit of its checkout (or "unknown"), and the
    numpy, numba and Python versions."""
    import numba

    from brakelib import __version__

    commit = "unknown"
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=5)
        if out.returncode == 0:
            commit = out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return {"brakelib": __version__, "git_commit": commit, "numpy": np.__version__, "numba": numba.__version__,
            "python": platform.python_version()}


def _jsonable(obj):
    return json.loads(json.dumps(obj, default=lambda o: o.item() if hasattr(o, "item") else str(o)))


def _first_difference(old, new, prefix: str = "") -> str | None:
    if isinstance(old, dict) and isinstance(new, dict):
        for k in list(old) + [k for k in new if k not in old]:
            name = f"{prefix}.{k}" if prefix else str(k)
            if k not in old:
                return f"{name} is new ({new[k]!r})"
            if k not in new:
                return f"{name}={old[k]!r} is not given now"
            d = _first_difference(old[k], new[k], name)
            if d:
                return d
        return None
    if old != new:
        return f"{prefix}={old!r}, this sweep has {prefix}={new!r}"
    return None


def _chunks(shape: tuple[int, ...], chunk_points: int) -> tuple[int, ...]:
    """Chunk shape: the last axes whole while they fit ``chunk_points``, then a slab."""
    out = [1] * len(shape)
    room = max(1, int(chunk_points))
    for ax in range(len(shape) - 1, -1, -1):
        out[ax] = max(1, min(shape[ax], room))
        room = max(1, room // max(shape[ax], 1))
        if out[ax] < shape[ax]:
            break
    return tuple(out)


class SweepStore:
    """The Zarr store of one sweep over the named ``axes`` (name -> values, the
    cartesian grid's order: last axis fastest).

    Parameters
    ----------
    path : str or Path
        The store directory (``.zarr``).
    axes : mapping of str to sequence of float
        Grid axes in order.
    variables : sequence of Variable
        The result fields stored per point.
    identity : dict
        JSON-ready description of the sweep (function, params, settings); a store is
        resumed only by the sweep with the same identity, axes and variables.
    resume : bool
        Continue an existing store (else an existing store raises :class:`StoreExists`).
    attrs : dict, optional
        Further attributes (not part of the identity), e.g. a title.
    axis_units : dict, optional
        Unit of each axis, for the coordinates' ``units`` attributes.
    chunk_points : int
        About how many points a chunk holds.
    flush_seconds : float
        Write the finished points of incomplete chunks at least this often (s).
    """

    def __init__(self, path, axes: Mapping[str, Sequence[float]], variables: Sequence[Variable], identity: dict,
                 *, resume: bool = False, attrs: dict | None = None, axis_units: Mapping[str, str] | None = None,
                 chunk_points: int = 64, flush_seconds: float = 1.0):
        import zarr

        self.path = Path(path)
        self.axes = {k: np.asarray(v, dtype=float) for k, v in axes.items()}
        if not self.axes or any(a.ndim != 1 or a.size < 1 for a in self.axes.values()):
            raise ValueError("axes: need at least one named axis of one or more values")
        self.variables = list(variables)
        names = [v.name for v in self.variables]
        clash = set(names) & ({"status", "message"} | set(self.axes))
        if clash or len(set(names)) != len(names):
            raise ValueError(f"variables: names must be unique and not {sorted(clash) or 'repeated'}")
        self.shape = tuple(a.size for a in self.axes.values())
        self.chunk = _chunks(self.shape, chunk_points)
        self.flush_seconds = float(flush_seconds)
        from brakelib import __version__

        self.identity = _jsonable({**identity, "brakelib_version": __version__, "axes": {k: v.tolist() for k, v in self.axes.items()},
                                   "variables": {v.name: v.dtype for v in self.variables}})
        if self.path.exists():
            if not resume:
                raise StoreExists(f"{self.path} exists: resume it (resume=True, --resume) or remove it")
            self._open_existing(zarr)
        else:
            self._create(attrs or {}, axis_units or {})
        self._group = zarr.open_group(str(self.path), mode="r+")
        self._dirty: set[tuple[int, ...]] = set()
        self._last_flush = time.monotonic()
        self._left: dict[tuple[int, ...], int] = {}

    # -- opening -------------------------------------------------------------
    def _create(self, attrs: dict, axis_units: Mapping[str, str]) -> None:
        import xarray as xr

        dims = tuple(self.axes)
        self._data = {v.name: np.full(self.shape, v.fill, dtype=v.dtype) for v in self.variables}
        self._status = np.zeros(self.shape, dtype=np.int8)
        self._message = np.full(self.shape, "", dtype=object)
        data_vars = {v.name: (dims, self._data[v.name], {"units": v.units, "long_name": v.description})
                     for v in self.variables}
        data_vars["status"] = (dims, self._status, {
            "flag_values": list(STATUS_CODES.values()), "flag_meanings": " ".join(STATUS_CODES),
            "long_name": "how each point ended"})
        data_vars["message"] = (dims, self._message, {"long_name": "one-line error of each failed point"})
        coords = {k: (k, v, {"units": axis_units.get(k, ""), "long_name": k}) for k, v in self.axes.items()}
        all_attrs = {**_jsonable(attrs), _IDENTITY_ATTR: self.identity, "code": code_version(),
                     "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
        ds = xr.Dataset(data_vars, coords=coords, attrs=all_attrs)
        encoding = {name: {"chunks": self.chunk} for name in ds.data_vars}
        ds.to_zarr(str(self.path), mode="w-", encoding=encoding, consolidated=False)

    def _open_existing(self, zarr) -> None:
        try:
            g = zarr.open_group(str(self.path), mode="r")
            old = g.attrs.get(_IDENTITY_ATTR)
        except Exception as e:  # not a Zarr group at all
            raise StoreMismatch(f"{self.path} is not a brakelib sweep store ({e})") from None
        if old is None:
            raise StoreMismatch(f"{self.path} is not a brakelib sweep store (no {_IDENTITY_ATTR!r} attribute)")
        diff = _first_difference(old, self.identity)
        if diff:
            raise StoreMismatch(f"{self.path} was made by another sweep: {diff}; refusing to mix them "
                                f"(use another store, or remove this one)")
        self._data = {v.name: np.asarray(g[v.name][...], dtype=v.dtype) for v in self.variables}
        self._status = np.asarray(g["status"][...], dtype=np.int8)
        self._message = np.asarray(g["message"][...]).astype(object)

    # -- state ---------------------------------------------------------------
    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def pending(self) -> list[int]:
        """Flat indices (grid order) of the points missing or failed."""
        flat = self._status.reshape(-1)
        return np.nonzero((flat == STATUS_CODES[MISSING]) | (flat == STATUS_CODES[FAILED]))[0].tolist()

    def counts(self) -> dict[str, int]:
        """Points per status name."""
        return {name: int(np.count_nonzero(self._status == code)) for name, code in STATUS_CODES.items()}

    def expect(self, indices) -> None:
        """Declare the points this run will compute, so each chunk is written as soon
        as its last expected point arrives."""
        self._left = {}
        for i in indices:
            key = self._chunk_of(np.unravel_index(int(i), self.shape))
            self._left[key] = self._left.get(key, 0) + 1

    def _chunk_of(self, idx) -> tuple[int, ...]:
        return tuple(int(i) // c for i, c in zip(idx, self.chunk))

    # -- writing -------------------------------------------------------------
    def record(self, out: Outcome) -> None:
        """Keep one point's outcome and write its chunk when due."""
        idx = np.unravel_index(int(out.index), self.shape)
        status, message, fields = out.status, out.message, None
        if status in (OK, UNBOUNDED):
            fields = _fields(out.value)
            lost = [v.name for v in self.variables if v.name not in fields]
            if lost:
                status, message = FAILED, f"result has no field {lost[0]!r}"
        for v in self.variables:
            self._data[v.name][idx] = v.fill if status == FAILED else np.asarray(fields[v.name]).astype(v.dtype)
        self._status[idx] = STATUS_CODES[status]
        self._message[idx] = message
        key = self._chunk_of(idx)
        self._dirty.add(key)
        left = self._left.get(key)
        if left is not None:
            self._left[key] = left - 1
        if self._left.get(key) == 0:
            self._write(key)
        if time.monotonic() - self._last_flush >= self.flush_seconds:
            self.flush()

    def _write(self, key) -> None:
        sl = tuple(slice(k * c, min((k + 1) * c, n)) for k, c, n in zip(key, self.chunk, self.shape))
        for v in self.variables:
            self._group[v.name][sl] = self._data[v.name][sl]
        self._group["message"][sl] = self._message[sl]
        self._group["status"][sl] = self._status[sl]  # last: a point counts as done once its values are on disk
        self._dirty.discard(key)

    def flush(self) -> None:
        """Write every chunk holding unwritten outcomes."""
        for key in sorted(self._dirty):
            self._write(key)
        self._last_flush = time.monotonic()

    def close(self) -> None:
        self.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def summary(self, computed: int = 0, seconds: float = 0.0) -> StoreSummary:
        c = self.counts()
        return StoreSummary(store=str(self.path), points=self.size, ok=c[OK], failed=c[FAILED],
                            unbounded=c[UNBOUNDED], missing=c[MISSING], computed=int(computed),
                            seconds=float(seconds))


#: :func:`sweep_to_store`'s keywords for the store (:class:`SweepStore`) and their defaults
_STORE_OPTIONS = {"attrs": None, "axis_units": None, "chunk_points": 64, "flush_seconds": 1.0}


def sweep_to_store(func: Callable, axes: Mapping[str, Sequence[float]], path, variables: Sequence[Variable],
                   identity: dict, *, resume: bool = False, on_outcome: Callable[[Outcome], None] | None = None,
                   **options) -> StoreSummary:
    """Run :func:`brakelib.sweep.sweep` of ``func(**point)`` over the grid ``axes``,
    streaming each outcome to the store at ``path`` (see :class:`SweepStore`).

    With ``resume=True`` and an existing store of the same sweep, only the points
    missing or failed are computed. ``on_outcome`` also receives each outcome (e.g. a
    progress report). ``**options``: the store's ``attrs``, ``axis_units``,
    ``chunk_points``, ``flush_seconds`` (as :class:`SweepStore`), and the sweep's
    backend, client, n_workers, progress, start_method, max_tries, warmup (an
    unknown keyword is a TypeError). Returns the store's counts after the run.
    """
    t0 = time.perf_counter()
    store_kw = {k: options.pop(k, default) for k, default in _STORE_OPTIONS.items()}
    with SweepStore(path, axes, variables, identity, resume=resume, **store_kw) as store:
        todo = store.pending()
        store.expect(todo)

        def record(out: Outcome) -> None:
            store.record(out)
            if on_outcome is not None:
                on_outcome(out)

        res = sweep(func, {k: v for k, v in store.axes.items()}, only=todo, on_outcome=record, **options)
    return store.summary(computed=res.computed, seconds=time.perf_counter() - t0)


def open_store(path):
    """The store at ``path`` as an in-memory ``xarray.Dataset`` (the file is closed)."""
    import xarray as xr

    if not Path(path).exists():
        raise FileNotFoundError(f"{path}: no such store")
    with xr.open_zarr(str(path), consolidated=False) as ds:
        return ds.load()


def summarize(ds) -> dict[str, int]:
    """Points per status name in a store's Dataset."""
    st = np.asarray(ds["status"].values)
    return {name: int(np.count_nonzero(st == code)) for name, code in STATUS_CODES.items()}


def as_sweep_result(ds) -> SweepResult:
    """A store's Dataset as a :class:`~brakelib.sweep.SweepResult` (grid order; each
    result a dict of the stored fields, None where the point failed or is missing),
    for :func:`brakelib.sweep.save_npz` and :func:`~brakelib.sweep.save_csv`."""
    status_var = ds["status"]
    dims = status_var.dims
    items, axes = expand_grid({d: ds[d].values for d in dims})
    names = [v for v in ds.data_vars if v not in ("status", "message")]
    flat = {v: np.asarray(ds[v].transpose(*dims).values).reshape(-1) for v in names}
    codes = np.asarray(status_var.values).reshape(-1)
    status = [_STATUS_NAMES[int(c)] for c in codes]
    messages = [str(m) for m in np.asarray(ds["message"].transpose(*dims).values).reshape(-1)]
    results = [None if s in (FAILED, MISSING) else {v: flat[v][i].item() for v in names}
               for i, s in enumerate(status)]
    return SweepResult(grid=items, results=results, axes=axes, backend="store", status=status, messages=messages)
