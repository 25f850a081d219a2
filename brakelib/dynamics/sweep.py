"""Evaluate any brakelib computation over a parameter grid, serially, on a local process
pool, or on a Dask cluster, with the same results in the same order.

``func`` must be a picklable (module-level) callable. Grid items are passed as
``func(item)``, or as ``func(**item)`` when the grid is given as a dict of axes
(the cartesian product is taken, last axis fastest) or as a list of dicts.
All brakelib kernels are deterministic, so every backend returns bit-identical
results. Worker processes load the compiled kernels from numba's on-disk cache
(``NUMBA_CACHE_DIR``), so they start in about a second.
"""
from __future__ import annotations

import csv
import dataclasses
import itertools
import math
import multiprocessing as mp
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

__all__ = ["SweepResult", "sweep", "expand_grid", "save_npz", "save_csv"]


@dataclass(frozen=True)
class SweepResult:
    """``grid`` (list of the items evaluated, in order), ``results`` (list of func's
    return values, same order), ``axes`` (name -> values when the grid was a dict of
    axes, else empty), ``backend`` used."""

    grid: list
    results: list
    axes: dict
    backend: str

    def __len__(self) -> int:
        return len(self.results)

    def __iter__(self):
        return iter(zip(self.grid, self.results))


def expand_grid(grid) -> tuple[list, dict]:
    """A dict of axes -> (list of dicts of the cartesian product, axes); anything else
    iterable -> (list(grid), {})."""
    if isinstance(grid, Mapping):
        axes = {k: list(np.atleast_1d(v).tolist()) for k, v in grid.items()}
        names = list(axes)
        items = [dict(zip(names, combo)) for combo in itertools.product(*(axes[k] for k in names))]
        return items, axes
    return list(grid), {}


class _Call:
    """Picklable adaptor: func(item) or func(**item)."""

    def __init__(self, func: Callable, star: bool):
        self.func, self.star = func, star

    def __call__(self, item):
        return self.func(**item) if self.star else self.func(item)


def _default_context() -> str:
    return "fork" if "fork" in mp.get_all_start_methods() and os.name == "posix" else "spawn"


def sweep(func: Callable, grid, backend: str = "local", client=None, n_workers: int | None = None,
          progress: bool = False, start_method: str | None = None) -> SweepResult:
    """Evaluate ``func`` at every grid point.

    backend "local": a ``concurrent.futures`` process pool of ``n_workers``
    (default os.cpu_count()), or serial in this process when n_workers == 1;
    ``start_method`` "fork" (default on Linux) or "spawn"/"forkserver".
    backend "dask": ``client`` is a ``distributed.Client`` or a scheduler address;
    if None a temporary ``LocalCluster`` of ``n_workers`` processes is started and
    closed. ``progress`` shows a tqdm bar. Results keep the grid order.
    """
    items, axes = expand_grid(grid)
    star = bool(items) and all(isinstance(it, Mapping) for it in items)
    call = _Call(func, star)
    if backend not in ("local", "dask"):
        raise ValueError(f"backend={backend!r}: must be 'local' or 'dask'")
    if n_workers is not None and int(n_workers) < 1:
        raise ValueError(f"n_workers={n_workers!r}: must be >= 1")
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(items), desc="sweep")
    try:
        if backend == "local":
            results = _local(call, items, n_workers, bar, start_method)
        else:
            results = _dask(call, items, client, n_workers, bar)
    finally:
        if bar is not None:
            bar.close()
    return SweepResult(grid=items, results=results, axes=axes, backend=backend)


def _local(call, items, n_workers, bar, start_method):
    n = (os.cpu_count() or 1) if n_workers is None else int(n_workers)
    n = min(n, max(len(items), 1))
    if n <= 1:
        out = []
        for it in items:
            out.append(call(it))
            if bar is not None:
                bar.update(1)
        return out
    ctx = mp.get_context(start_method or _default_context())
    out = [None] * len(items)
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as ex:
        futs = {ex.submit(call, it): i for i, it in enumerate(items)}
        from concurrent.futures import as_completed

        for f in as_completed(futs):
            out[futs[f]] = f.result()
            if bar is not None:
                bar.update(1)
    return out


def _dask(call, items, client, n_workers, bar):
    from distributed import Client, as_completed

    own = None
    if client is None:
        from distributed import LocalCluster

        cluster = LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        own = (cluster, Client(cluster))
        client = own[1]
    elif isinstance(client, str):
        own = (None, Client(client))
        client = own[1]
    try:
        futs = client.map(call, items, pure=False)
        index = {f.key: i for i, f in enumerate(futs)}
        out = [None] * len(items)
        for f in as_completed(futs):
            out[index[f.key]] = f.result()
            if bar is not None:
                bar.update(1)
        return out
    finally:
        if own is not None:
            own[1].close()
            if own[0] is not None:
                own[0].close()


# ---------------------------------------------------------------------------
def _fields(res) -> dict[str, Any]:
    if dataclasses.is_dataclass(res) and not isinstance(res, type):
        return {f.name: getattr(res, f.name) for f in dataclasses.fields(res)}
    if isinstance(res, Mapping):
        return dict(res)
    return {"value": res}


def _grid_columns(result: SweepResult) -> dict[str, list]:
    if result.grid and all(isinstance(g, Mapping) for g in result.grid):
        names = list(result.grid[0])
        return {k: [g.get(k) for g in result.grid] for k in names}
    return {"grid": list(result.grid)}


def _is_scalar(v) -> bool:
    return isinstance(v, (bool, int, float, np.number, np.bool_, str)) or (isinstance(v, np.ndarray) and v.ndim == 0)


def save_npz(result: SweepResult, path) -> None:
    """Grid columns and every result field whose values stack (scalars, or arrays of
    one shape) into ``path`` (.npz). Ragged fields are stored as object arrays
    only if numeric arrays; others are skipped."""
    out: dict[str, np.ndarray] = {}
    for k, v in _grid_columns(result).items():
        try:
            out[f"grid_{k}"] = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            out[f"grid_{k}"] = np.asarray([str(x) for x in v])
    rows = [_fields(r) for r in result.results]
    if rows:
        for name in rows[0]:
            vals = [r.get(name) for r in rows]
            if any(v is None for v in vals):
                continue
            try:
                arr = np.stack([np.asarray(v) for v in vals])
            except (ValueError, TypeError):
                continue
            if arr.dtype == object:
                continue
            out[name] = arr
    np.savez(path, **out)


def save_csv(result: SweepResult, path) -> None:
    """One row per grid point: the grid columns, then every scalar result field, and
    the first element of 1-D array fields named ``exponents`` etc. expanded as
    name_0, name_1, ... (arrays of up to 8 entries)."""
    cols = _grid_columns(result)
    rows = [_fields(r) for r in result.results]
    header = list(cols)
    body: list[dict] = []
    for i, r in enumerate(rows):
        row = {k: cols[k][i] for k in cols}
        for name, v in r.items():
            if _is_scalar(v):
                row[name] = v.item() if hasattr(v, "item") else v
            elif isinstance(v, np.ndarray) and v.ndim == 1 and v.size <= 8 and v.dtype.kind in "fiub":
                for j, x in enumerate(v):
                    row[f"{name}_{j}"] = x.item()
        body.append(row)
    for row in body:
        for k in row:
            if k not in header:
                header.append(k)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=header)
        w.writeheader()
        for row in body:
            w.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()})
