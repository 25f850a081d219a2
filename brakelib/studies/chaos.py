"""The chaos outcome of sampled brakes: lambda_1 of each by
:func:`brakelib.dynamics.lyapunov.lyapunov_batch` (adaptive, one tangent vector, one
parallel batch call per chunk of samples), its verdict the engine's own
(:func:`~brakelib.dynamics.lyapunov.chaos_test`: lambda_1 > 2 stderr over the record
and over its second half).

Chunks and resume. The samples are computed in chunks of ``chunk`` points. With
``store=PATH.zarr`` every chunk is written, as it finishes, to a
:class:`brakelib.dynamics.store.SweepStore` over one axis, ``sample`` (0 .. n-1), with
the variables of :data:`CHAOS_VARIABLES`; the store's identity records the brake, the
scatter, the sampler, seed, number of samples, matrix and horizons. An interrupted run
(Ctrl-C, a killed process) keeps its finished chunks; ``resume=True`` computes only
the samples still missing or failed. Every sample's lambda_1 is deterministic and does
not depend on which other samples share its batch (``lyapunov_batch`` gives each point
the same arithmetic as a serial call), so the resumed store holds the same values, bit
for bit, as an uninterrupted run's. (The store API is that of the maps; only the loop
differs: the maps run one point per task through the sweep pool, here a chunk runs as
one batch call.)

Where the chunks run (``backend``): by default in this process, each chunk one batch
call parallel over its samples (one thread a core: ``numba.get_num_threads()``). With ``n_workers`` (a
local pool of processes) or ``backend="dask"`` (a Dask cluster: ``client``, a
``distributed.Client`` or a scheduler address, or a temporary ``LocalCluster`` of
``n_workers`` processes) the chunks are the tasks of :func:`brakelib.dynamics.sweep.sweep`,
each run on one thread of its worker; a lost worker's chunk is rerun. Every backend gives
the same values, bit for bit (each sample's arithmetic is its own).

A sample whose trajectory escapes to infinity is ``unbounded``; one that fails (a step
below the minimum) is ``failed``, its one-line error in the store's ``message``. Both
have no verdict and are left out of the occurrence; a chunk whose task fails as a whole
(its worker lost too often) marks each of its samples failed with that message.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Callable

import numpy as np

from brakelib.dynamics.lyapunov import lyapunov_batch
from brakelib.dynamics.solver import SolverOptions, take_options
from brakelib.dynamics.store import STATUS_CODES, SweepStore, Variable, open_store
from brakelib.dynamics.sweep import FAILED, OK, UNBOUNDED, Outcome, one_line, sweep
from brakelib.dynamics.system import Periods

__all__ = ["CHAOS_VARIABLES", "ChaosResult", "chaos_outcomes", "DEFAULT_TRANSIENT", "DEFAULT_TOTAL"]

#: Default horizons: squeal periods of each sample (as the maps' defaults).
DEFAULT_TRANSIENT, DEFAULT_TOTAL = Periods(150), Periods(500)

CHAOS_VARIABLES = (
    Variable("lambda1", "float64", "1/s", "largest Lyapunov exponent"),
    Variable("stderr", "float64", "1/s", "standard error of lambda1"),
    Variable("chaotic", "bool", "", "the engine's chaos verdict (lyapunov.chaos_test: lambda1 > 2 stderr over the record and its second half)"),
    Variable("unbounded", "bool", "", "the trajectory escaped to infinity"),
)


@dataclass(frozen=True)
class ChaosResult:
    """Per sample: ``lambda1``, ``stderr`` (1/s; NaN without a result), ``chaotic``,
    ``status`` ("ok", "unbounded", "failed", "missing"); ``computed`` samples this
    run, ``seconds`` its wall time, ``store`` the path or None."""

    lambda1: np.ndarray
    stderr: np.ndarray
    chaotic: np.ndarray
    status: np.ndarray
    computed: int
    seconds: float
    store: str | None = None

    @property
    def defined(self) -> np.ndarray:
        return self.status == OK


def _point(spec) -> dict:
    if spec is None:
        return {"lambda1": 0.0, "stderr": 0.0, "chaotic": False, "unbounded": True}
    return {"lambda1": spec.lambda1, "stderr": float(spec.stderr[0]), "chaotic": bool(spec.chaotic),
            "unbounded": False}


def _run_chunk(params, idx, kw) -> list[Outcome]:
    try:
        specs = lyapunov_batch(params, **kw)
    except (RuntimeError, ValueError, ArithmeticError) as e:
        if len(params) == 1:
            return [Outcome(int(idx[0]), FAILED, None, one_line(e))]
        return [o for p, i in zip(params, idx) for o in _run_chunk([p], [i], kw)]
    return [Outcome(int(i), UNBOUNDED if s is None else OK, _point(s)) for i, s in zip(idx, specs)]


def _chunk_task(items, kw, threads: int | None = None) -> list[Outcome]:
    """One chunk, ``items`` its (index, Params) pairs, as a task of a process pool or a
    Dask worker: the batch call on ``threads`` numba threads (None: numba's default)."""
    if threads is not None:
        import numba

        numba.set_num_threads(min(int(threads), numba.config.NUMBA_NUM_THREADS))
    return _run_chunk([p for _, p in items], [i for i, _ in items], kw)


@dataclass
class _ChunkRun:
    """The samples of one :func:`chaos_outcomes` call, run chunk by chunk in this process,
    on a process pool or on Dask (:func:`brakelib.dynamics.sweep.sweep`), with the
    outcome of each sample handed to a recorder."""

    samples: Any
    kw: dict
    chunk: int
    on_chunk: Callable[[int, int, float], None] | None
    backend: str
    client: Any
    n_workers: int | None
    t0: float = field(default_factory=time.perf_counter)

    def chunks(self, todo, record, done) -> list:
        """``todo`` in chunks of (index, Params); a sample whose Params are invalid is
        recorded as failed at once."""
        chunks = []
        for a in range(0, len(todo), self.chunk):
            items = []
            for i in todo[a:a + self.chunk]:
                try:
                    items.append((int(i), self.samples.params(int(i))))
                except ValueError as e:
                    record(Outcome(int(i), FAILED, None, one_line(e)))
                    done[0] += 1
            if items:
                chunks.append(items)
        return chunks

    def run(self, todo, record) -> int:
        """Compute the samples ``todo``, each outcome to ``record``; the count computed."""
        done = [0]
        chunks = self.chunks(todo, record, done)

        def finished(items, outs):
            for o in outs:
                record(o)
            done[0] += len(items)
            if self.on_chunk is not None:
                self.on_chunk(done[0], len(todo), time.perf_counter() - self.t0)

        if self.backend == "local" and self.n_workers is None:
            for items in chunks:
                finished(items, _chunk_task(items, self.kw))
        else:
            def unpack(out: Outcome):
                items = chunks[out.index]
                outs = out.value if out.status == OK else [Outcome(i, FAILED, None, out.message) for i, _ in items]
                finished(items, outs)

            sweep(partial(_chunk_task, kw=self.kw, threads=1), chunks, backend=self.backend, client=self.client,
                  n_workers=self.n_workers, on_outcome=unpack)
        return done[0]

    def in_memory(self) -> ChaosResult:
        n = self.samples.n
        lam, se = np.full(n, np.nan), np.full(n, np.nan)
        chaotic, status = np.zeros(n, bool), np.array([FAILED] * n, dtype=object)

        def record(o: Outcome):
            status[o.index] = o.status
            if o.status == OK:
                lam[o.index], se[o.index], chaotic[o.index] = o.value["lambda1"], o.value["stderr"], o.value["chaotic"]

        computed = self.run(list(range(n)), record)
        return ChaosResult(lam, se, chaotic, status.astype(str), computed, time.perf_counter() - self.t0)

    def in_store(self, store, ident: dict, resume: bool) -> ChaosResult:
        n = self.samples.n
        with SweepStore(store, {"sample": np.arange(n, dtype=float)}, CHAOS_VARIABLES, ident, resume=resume,
                        attrs={"title": "brakelib propensity: chaos outcome of each sample"},
                        chunk_points=self.chunk, flush_seconds=5.0) as st:
            todo = st.pending()
            st.expect(todo)
            computed = self.run(todo, st.record)
        ds = open_store(store)
        names = {v: k for k, v in STATUS_CODES.items()}
        status = np.array([names[int(c)] for c in np.asarray(ds["status"].values)])
        return ChaosResult(np.asarray(ds["lambda1"].values, float), np.asarray(ds["stderr"].values, float),
                           np.asarray(ds["chaotic"].values, bool) & (status == OK), status, computed,
                           time.perf_counter() - self.t0, str(store))


#: :func:`chaos_outcomes`' keyword shortcuts and their defaults (besides ``rtol``)
_OUTCOMES_PLAIN = {"resume": False, "identity": None, "on_chunk": None, "backend": "local", "client": None,
                   "n_workers": None}


def chaos_outcomes(samples, t_transient=DEFAULT_TRANSIENT, t_total=DEFAULT_TOTAL, *, chunk: int = 16,
                   store=None, solver: SolverOptions | None = None, **options) -> ChaosResult:
    """lambda_1 and the chaos verdict of every sample (see the module docstring).

    Parameters
    ----------
    samples : Samples
        The samples (:class:`~brakelib.studies.scatter.Samples`).
    t_transient, t_total : float or Periods
        The horizons, s or :class:`~brakelib.dynamics.system.Periods`.
    chunk : int
        Samples per batch call.
    store : str or path, optional
        The resumable store.
    solver : SolverOptions, optional
        ``rtol`` only: the adaptive engine's tolerance (default its own).
    **options
        Shortcut ``rtol`` (the field of ``solver``); ``resume`` and ``identity``
        (what makes the run, recorded and compared on resume) of the store;
        ``on_chunk(done, total, seconds)`` after each chunk (progress; an exception
        there stops the run, the store keeps what is done); ``backend`` "local" or
        "dask", ``client`` and ``n_workers`` where the chunks run (module
        docstring).

    Returns
    -------
    ChaosResult
        lambda_1, its standard error, the verdict and the status of every sample.

    Raises
    ------
    ValueError
        An unknown backend or ``n_workers`` < 1.
    TypeError
        An unknown keyword (a solver field other than ``rtol`` too).
    """
    solver, kw = take_options("chaos_outcomes", options, solver, plain=_OUTCOMES_PLAIN, solver_fields=("rtol",))
    rtol, backend, client, n_workers = solver.rtol, kw["backend"], kw["client"], kw["n_workers"]
    if backend not in ("local", "dask"):
        raise ValueError(f"backend={backend!r}: must be 'local' or 'dask'")
    if n_workers is not None and int(n_workers) < 1:
        raise ValueError(f"n_workers={n_workers!r}: must be >= 1")
    run = _ChunkRun(samples, dict(t_transient=t_transient, t_total=t_total, rtol=rtol), max(1, int(chunk)),
                    kw["on_chunk"], backend, client, n_workers)
    if store is None:
        return run.in_memory()
    ident = {"function": f"{__name__}.chaos_outcomes", **(kw["identity"] or {}),
             "settings": {"t_transient": str(t_transient), "t_total": str(t_total), "rtol": rtol}}
    return run.in_store(store, ident, kw["resume"])
