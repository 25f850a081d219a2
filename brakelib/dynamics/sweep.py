"""Evaluate any brakelib computation over a parameter grid, serially, on a local process
pool, or on a Dask cluster, with the same results in the same order, and lose nothing.

``func`` must be a picklable (module-level) callable. Grid items are passed as
``func(item)``, or as ``func(**item)`` when the grid is given as a dict of axes
(the cartesian product is taken, last axis fastest) or as a list of dicts.
All brakelib kernels are deterministic, so every backend returns bit-identical
results. Worker processes load the compiled kernels from numba's on-disk cache
(``NUMBA_CACHE_DIR``), so they start in about a second.

Every point ends as an :class:`Outcome`: ``"ok"``, ``"failed"`` (func raised; the
error's one-line message is kept and the sweep goes on) or ``"unbounded"`` (func
returned a result whose ``unbounded`` field is true, e.g. a trajectory that escaped to
infinity, see :func:`brakelib.maps.map_point`). A worker process that dies (killed,
out of memory, a crash in compiled code) costs only the point it held: the local pool
starts a replacement and reruns that point, Dask reschedules it on another worker; a
point that kills its worker ``max_tries`` times is recorded as failed. ``on_outcome``
receives each outcome in the driver as it finishes, which is how
:mod:`brakelib.dynamics.store` streams a sweep to disk and resumes it.
"""
from __future__ import annotations

import collections
import csv
import dataclasses
import itertools
import math
import multiprocessing as mp
import os
import signal
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from brakelib.dynamics.solver import take_options

__all__ = ["OK", "FAILED", "UNBOUNDED", "MISSING", "Outcome", "SweepResult", "sweep", "expand_grid",
           "one_line", "save_npz", "save_csv"]

#: Point statuses. MISSING: not evaluated (outside ``only``).
OK, FAILED, UNBOUNDED, MISSING = "ok", "failed", "unbounded", "missing"


@dataclass(frozen=True)
class Outcome:
    """How one grid point ended: ``index`` into the expanded grid, ``status`` (OK,
    FAILED or UNBOUNDED), ``value`` (func's return value; None when failed) and
    ``message`` (the error's one-line message when failed, else "")."""

    index: int
    status: str
    value: Any = None
    message: str = ""


def one_line(exc: BaseException) -> str:
    """``"TypeName: first line of the message"``, at most 300 characters."""
    lines = str(exc).strip().splitlines()
    text = f"{type(exc).__name__}: {lines[0]}" if lines else type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


@dataclass(frozen=True)
class SweepResult:
    """``grid`` (list of the items, in order), ``results`` (func's return value per
    point, None where it failed or was not evaluated), ``axes`` (name -> values when
    the grid was a dict of axes, else empty), ``backend`` used, ``status`` and
    ``messages`` per point (see :class:`Outcome`; MISSING outside ``only``),
    ``computed`` (points evaluated by this call) and ``seconds`` (wall time)."""

    grid: list
    results: list
    axes: dict
    backend: str
    status: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    computed: int = 0
    seconds: float = 0.0

    def __len__(self) -> int:
        return len(self.results)

    def __iter__(self):
        return iter(zip(self.grid, self.results))

    @property
    def counts(self) -> dict[str, int]:
        """Points per status: {"ok", "failed", "unbounded", "missing"}."""
        c = collections.Counter(self.status)
        return {s: c.get(s, 0) for s in (OK, FAILED, UNBOUNDED, MISSING)}

    @property
    def failed(self) -> list[int]:
        """Indices of the failed points (retry them alone with :meth:`retry_failed`)."""
        return [i for i, s in enumerate(self.status) if s == FAILED]

    def retry_failed(self, func: Callable, **kwargs) -> "SweepResult":
        """Evaluate the failed points again (``kwargs`` as for :func:`sweep`) and return
        the merged result; the other points are kept as they are."""
        again = sweep(func, self.grid, only=self.failed, **kwargs)
        results, status, messages = list(self.results), list(self.status), list(self.messages)
        for i in self.failed:
            results[i], status[i], messages[i] = again.results[i], again.status[i], again.messages[i]
        return dataclasses.replace(self, results=results, status=status, messages=messages,
                                   computed=again.computed, seconds=again.seconds, backend=again.backend)


def expand_grid(grid) -> tuple[list, dict]:
    """A dict of axes -> (list of dicts of the cartesian product, axes); anything else
    iterable -> (list(grid), {})."""
    if isinstance(grid, Mapping):
        axes = {k: list(np.atleast_1d(v).tolist()) for k, v in grid.items()}
        names = list(axes)
        items = [dict(zip(names, combo)) for combo in itertools.product(*(axes[k] for k in names))]
        return items, axes
    return list(grid), {}


def _flag(value, name: str) -> bool:
    if isinstance(value, Mapping):
        return bool(value.get(name, False))
    return bool(getattr(value, name, False))


class _Call:
    """Picklable adaptor: (index, item) -> Outcome of func(item) or func(**item)."""

    def __init__(self, func: Callable, star: bool):
        self.func, self.star = func, star

    def __call__(self, job) -> Outcome:
        index, item = job
        try:
            value = self.func(**item) if self.star else self.func(item)
        except Exception as e:  # a failing point never aborts the sweep
            return Outcome(index, FAILED, None, one_line(e))
        return Outcome(index, UNBOUNDED if _flag(value, "unbounded") else OK, value, "")


def _default_context() -> str:
    return "fork" if "fork" in mp.get_all_start_methods() and os.name == "posix" else "spawn"


#: :func:`sweep`'s less-used keywords and their defaults
_SWEEP_PLAIN = {"start_method": None, "only": None, "max_tries": 3, "warmup": None}


def sweep(func: Callable, grid, backend: str = "local", client=None, n_workers: int | None = None,
          progress: bool = False, *, on_outcome: Callable[[Outcome], None] | None = None, **options) -> SweepResult:
    """Evaluate ``func`` at every grid point (or at the indices ``only``).

    Results keep the grid order; a point that raises is recorded as failed with its
    one-line message, not fatal.

    Parameters
    ----------
    func : callable
        Called as ``func(**point)`` for a named grid (picklable: a module-level
        function or a ``functools.partial`` of one), else ``func(item)``.
    grid : mapping or sequence
        name -> values (the product grid, first name slowest), or a sequence of items.
    backend : {"local", "dask"}
        "local": a pool of ``n_workers`` worker processes, or serial in this process
        when n_workers == 1; a worker that dies is replaced and its point rerun.
        "dask": on ``client``; Dask reschedules the points of a lost worker.
    client : distributed.Client or str, optional
        The Dask client or scheduler address (default: a temporary ``LocalCluster`` of
        ``n_workers`` processes, started and closed).
    n_workers : int, optional
        Worker processes, >= 1 (default ``os.cpu_count()``).
    progress : bool
        Show a tqdm bar.
    on_outcome : callable, optional
        Called in this process with each :class:`Outcome` as its point finishes (in
        completion order).
    **options
        ``start_method`` ({"fork", "spawn", "forkserver"}: how local workers start,
        default "fork" on Linux); ``only`` (an iterable of grid indices: evaluate
        only these, the others stay "missing"); ``max_tries`` (how many times a point
        may lose its worker before it is recorded as failed, local pool; on Dask, the
        scheduler's ``allowed-failures``; >= 1, default 3); ``warmup`` (a callable
        called once with no arguments in this process before a local pool of forked
        workers starts, e.g. a short run of ``func`` that compiles its numba
        kernels: every worker then inherits them instead of compiling, or loading,
        them itself, which on a cold cache costs each worker the whole compile time
        at once; an exception it raises is ignored, the points report their own
        errors; not called for a serial, spawned or Dask sweep).

    Returns
    -------
    SweepResult
        Results, statuses ("ok", "failed", "unbounded", "missing") and messages, in
        grid order, with the axes and the wall time.

    Raises
    ------
    ValueError
        For an unknown backend, n_workers or max_tries < 1, or an index of ``only``
        outside the grid.
    TypeError
        An unknown keyword.

    See Also
    --------
    brakelib.dynamics.store.sweep_to_store : the same, streamed to a resumable Zarr store.
    """
    t0 = time.perf_counter()
    _, kw = take_options("sweep", options, plain=_SWEEP_PLAIN, solver_fields=())
    only, max_tries = kw["only"], kw["max_tries"]
    items, axes = expand_grid(grid)
    star = bool(items) and all(isinstance(it, Mapping) for it in items)
    call = _Call(func, star)
    if backend not in ("local", "dask"):
        raise ValueError(f"backend={backend!r}: must be 'local' or 'dask'")
    if n_workers is not None and int(n_workers) < 1:
        raise ValueError(f"n_workers={n_workers!r}: must be >= 1")
    if int(max_tries) < 1:
        raise ValueError(f"max_tries={max_tries!r}: must be >= 1")
    todo = list(range(len(items))) if only is None else sorted(set(int(i) for i in only))
    bad = [i for i in todo if not 0 <= i < len(items)]
    if bad:
        raise ValueError(f"only: index {bad[0]} outside the grid of {len(items)} points")
    jobs = [(i, items[i]) for i in todo]
    results: list = [None] * len(items)
    status = [MISSING] * len(items)
    messages = [""] * len(items)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(jobs), desc="sweep")

    def record(out: Outcome) -> None:
        results[out.index], status[out.index], messages[out.index] = out.value, out.status, out.message
        if bar is not None:
            bar.update(1)
            if out.status != OK:
                n_f = sum(1 for s in status if s == FAILED)
                bar.set_postfix(failed=n_f, unbounded=sum(1 for s in status if s == UNBOUNDED))
        if on_outcome is not None:
            on_outcome(out)

    try:
        if backend == "local":
            _local(call, jobs, n_workers, record, kw["start_method"], int(max_tries), kw["warmup"])
        else:
            _dask(call, jobs, client, n_workers, record)
    finally:
        if bar is not None:
            bar.close()
    return SweepResult(grid=items, results=results, axes=axes, backend=backend, status=status,
                       messages=messages, computed=len(jobs), seconds=time.perf_counter() - t0)


def _local(call, jobs, n_workers, record, start_method, max_tries, warmup=None):
    n = (os.cpu_count() or 1) if n_workers is None else int(n_workers)
    n = min(n, max(len(jobs), 1))
    if n <= 1:
        for job in jobs:
            record(call(job))
        return
    method = start_method or _default_context()
    if warmup is not None and method == "fork":
        try:
            warmup()
        except Exception:  # the points themselves report what is wrong
            pass
    _Pool(call, mp.get_context(method), n, max_tries).run(jobs, record)


def _worker_main(call, conn) -> None:
    """A pool worker: receive (index, item) jobs, send back Outcomes, until None or EOF."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver decides what an interrupt ends
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):  # the driver is gone
            return
        if job is None:
            return
        out = call(job)
        try:
            conn.send(out)
        except Exception as e:  # an unpicklable result fails its point, not the worker
            conn.send(Outcome(out.index, FAILED, None, f"result not picklable: {one_line(e)}"))


class _Pool:
    """Worker processes with one job each at a time over a pipe, so the driver knows
    which point a dead worker held: it starts a replacement and requeues that point
    (recorded as failed after ``max_tries`` deaths)."""

    def __init__(self, call, ctx, n: int, max_tries: int):
        self.call, self.ctx, self.n, self.max_tries = call, ctx, n, max_tries
        self.workers: dict = {}  # conn -> [process, job or None]

    def _start(self):
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker_main, args=(self.call, child), daemon=True)
        proc.start()
        child.close()
        self.workers[parent] = [proc, None]
        return parent

    def _feed(self, conn, queue) -> None:
        job = queue.popleft() if queue else None
        self.workers[conn][1] = job
        if job is not None:
            try:
                conn.send(job)
            except OSError:  # the worker just died: its sentinel reports it and the job is rerun
                pass

    def run(self, jobs, record) -> None:
        from multiprocessing.connection import wait

        queue = collections.deque(jobs)
        deaths: collections.Counter = collections.Counter()
        try:
            for _ in range(min(self.n, len(queue))):
                self._feed(self._start(), queue)
            while True:
                busy = [c for c, w in self.workers.items() if w[1] is not None]
                if not busy:
                    break
                sentinels = {self.workers[c][0].sentinel: c for c in busy}
                ready = wait(busy + list(sentinels))
                for conn in {sentinels.get(r, r) for r in ready}:
                    proc, job = self.workers[conn]
                    out = None
                    try:
                        if conn.poll():
                            out = conn.recv()
                    except (EOFError, OSError):
                        out = None
                    if out is not None:
                        record(out)
                        self._feed(conn, queue)
                        continue
                    if proc.is_alive():
                        continue  # woken by the other handle; its result comes next round
                    # the worker died holding ``job``: replace it, rerun the point
                    conn.close()
                    del self.workers[conn]
                    proc.join()
                    deaths[job[0]] += 1
                    if deaths[job[0]] >= self.max_tries:
                        record(Outcome(job[0], FAILED, None, f"worker process died (exit code {proc.exitcode}) "
                                       f"while computing this point, {deaths[job[0]]} times"))
                    else:
                        queue.appendleft(job)
                    if queue:
                        self._feed(self._start(), queue)
        except BaseException:  # interrupted: stop the workers now, not after their points
            self._close(wait=0.0)
            raise
        self._close()

    def _close(self, wait: float = 5.0) -> None:
        for conn, (proc, _) in self.workers.items():
            try:
                conn.send(None)
            except (OSError, ValueError):
                pass
        deadline = time.monotonic() + wait
        for conn, (proc, _) in self.workers.items():
            proc.join(max(0.0, deadline - time.monotonic()))
            if proc.is_alive():
                proc.terminate()
                proc.join()
            conn.close()
        self.workers.clear()


def _dask(call, jobs, client, n_workers, record):
    from distributed import Client, as_completed

    if not jobs:
        return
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
        futs = client.map(call, jobs, pure=False)
        index = {f.key: job[0] for f, job in zip(futs, jobs)}
        for f in as_completed(futs):
            try:
                out = f.result()
            except Exception as e:  # e.g. KilledWorker: the point killed allowed-failures workers
                out = Outcome(index[f.key], FAILED, None, one_line(e))
            record(out)
            f.release()
    finally:
        if own is not None:
            own[1].close()
            if own[0] is not None:
                own[0].close()


# ---------------------------------------------------------------------------
def _fields(res) -> dict[str, Any]:
    """A result's named fields: a dataclass's, a NamedTuple's, a mapping's, else {"value": res};
    {} for None (a failed or missing point)."""
    if res is None:
        return {}
    if dataclasses.is_dataclass(res) and not isinstance(res, type):
        return {f.name: getattr(res, f.name) for f in dataclasses.fields(res)}
    if isinstance(res, Mapping):
        return dict(res)
    if isinstance(res, tuple) and hasattr(res, "_asdict"):
        return dict(res._asdict())
    return {"value": res}


def _grid_columns(result: SweepResult) -> dict[str, list]:
    if result.grid and all(isinstance(g, Mapping) for g in result.grid):
        names = list(result.grid[0])
        return {k: [g.get(k) for g in result.grid] for k in names}
    return {"grid": list(result.grid)}


def _is_scalar(v) -> bool:
    return isinstance(v, (bool, int, float, np.number, np.bool_, str)) or (isinstance(v, np.ndarray) and v.ndim == 0)


def save_npz(result: SweepResult, path) -> None:
    """Grid columns, ``status`` and ``message`` per point, and every result field
    whose values stack (scalars, or arrays of one shape) into ``path`` (.npz).
    Failed or missing points hold NaN in float fields (other fields with gaps, and
    ragged or non-numeric fields, are skipped)."""
    out: dict[str, np.ndarray] = {}
    for k, v in _grid_columns(result).items():
        try:
            out[f"grid_{k}"] = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            out[f"grid_{k}"] = np.asarray([str(x) for x in v])
    if result.status:
        out["status"] = np.asarray(result.status)
        out["message"] = np.asarray(result.messages)
    rows = [_fields(r) for r in result.results]
    present = [i for i, r in enumerate(rows) if r]
    if present:
        for name in rows[present[0]]:
            vals = [rows[i].get(name) for i in present]
            if any(v is None for v in vals):
                continue
            try:
                arr = np.stack([np.asarray(v) for v in vals])
            except (ValueError, TypeError):
                continue
            if arr.dtype == object:
                continue
            if len(present) < len(rows):
                if arr.dtype.kind != "f":
                    continue
                full = np.full((len(rows),) + arr.shape[1:], np.nan)
                full[present] = arr
                arr = full
            out[name] = arr
    np.savez(path, **out)


def save_csv(result: SweepResult, path) -> None:
    """One row per grid point: the grid columns, then every scalar result field, and
    1-D numeric array fields such as ``exponents`` expanded as name_0, name_1, ...
    (arrays of up to 8 entries), then ``status`` and ``message`` (when known); empty
    cells where a point failed."""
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
    if result.status:
        for row, st, msg in zip(body, result.status, result.messages):
            row["status"], row["message"] = st, msg
    for row in body:
        for k in row:
            if k not in header and k not in ("status", "message"):
                header.append(k)
    if result.status:
        header += ["status", "message"]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=header)
        w.writeheader()
        for row in body:
            w.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()})
