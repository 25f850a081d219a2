"""``brakelib map``: a two-parameter map of lambda_1 and the Poincare period, streamed
to a Zarr store point by point, resumable, on a local pool or a Dask cluster."""
from __future__ import annotations

import argparse
import math
import signal
import sys
import time

import numpy as np

from . import UsageError, add_param_options, emit, params_from_args
from .validate import add_backend_options, backend_client


def _axis(flag: str, spec) -> tuple[str, np.ndarray]:
    name, lo, hi, n = spec
    try:
        lo_f, hi_f, n_i = float(lo), float(hi), int(n)
    except ValueError:
        raise UsageError(f"{flag} {name} {lo} {hi} {n}: FROM and TO must be numbers and N an integer") from None
    if not (math.isfinite(lo_f) and math.isfinite(hi_f)):
        raise UsageError(f"{flag} {name}: FROM and TO must be finite")
    if n_i < 1:
        raise UsageError(f"{flag} {name}: N={n_i} must be >= 1")
    return name, np.linspace(lo_f, hi_f, n_i)


def _check_values(base, name: str, values) -> None:
    """Each axis value must make a valid brake (a clear error before any point runs)."""
    for v in (values[0], values[-1]):
        try:
            base.replace(**{name: float(v)})
        except (ValueError, TypeError) as e:
            raise UsageError(f"{name}={v:g}: {e}") from None


class _Progress:
    """Points done, failed, remaining and the estimated time left, on stderr."""

    def __init__(self, total: int, every: float = 2.0, quiet: bool = False):
        self.total, self.every, self.quiet = total, every, quiet
        self.done = self.failed = self.unbounded = 0
        self.t0 = time.monotonic()
        self.last = -math.inf

    def __call__(self, out) -> None:
        self.done += 1
        self.failed += out.status == "failed"
        self.unbounded += out.status == "unbounded"
        now = time.monotonic()
        if now - self.last >= self.every or self.done == self.total:
            self.last = now
            self.show(now)

    def show(self, now: float) -> None:
        if self.quiet:
            return
        left = self.total - self.done
        eta = (now - self.t0) / self.done * left if self.done else math.nan
        eta_s = "?" if not math.isfinite(eta) else (f"{eta:.0f} s" if eta < 120 else f"{eta / 60:.1f} min")
        print(f"map: {self.done}/{self.total} done, {self.failed} failed, {self.unbounded} unbounded, "
              f"{left} remaining, ETA {eta_s}", file=sys.stderr, flush=True)


def _plot(m, indicator: str, path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brakelib.book import plotting

    if indicator == "lambda1":
        fig = plotting.lyapunov_map(m, None, xlabel=m.x_name, title=title)
    else:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        per = np.where(m.status == "ok", m.period, -3).astype(float)
        mesh = ax.pcolormesh(m.x, m.y, per, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="Poincare period (0 aperiodic, <0 none; -3 failed)")
        ax.set_xlabel(plotting.label(m.x_name))
        ax.set_ylabel(plotting.label(m.y_name))
        ax.set_title(title)
        fig.tight_layout()
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def _map_inputs(args):
    """The brake, both axes and the horizons of ``brakelib map``, each option checked."""
    base = params_from_args(args)
    x_name, x = _axis("--x", args.x)
    y_name, y = _axis("--y", args.y)
    if x_name == y_name:
        raise UsageError(f"--x and --y both name {x_name!r}: a map needs two different parameters")
    for name, vals in ((x_name, x), (y_name, y)):
        _check_values(base, name, vals)
    scale = base.as_system().time_scale
    t_tr = 150.0 * scale if args.t_transient is None else args.t_transient
    t_tot = 500.0 * scale if args.t_total is None else args.t_total
    for flag, v, zero_ok in (("--t-transient", t_tr, True), ("--t-total", t_tot, False), ("--dt", args.dt, False)):
        if v is not None and (not math.isfinite(v) or (v < 0 if zero_ok else v <= 0)):
            raise UsageError(f"{flag}={v!r}: must be {'>= 0' if zero_ok else '> 0'} (s)")
    if args.n_points < 4:
        raise UsageError(f"--n-points={args.n_points}: must be >= 4")
    if not str(args.store).rstrip("/").endswith(".zarr"):
        raise UsageError(f"--store {args.store}: must end in .zarr")
    return base, (x_name, x), (y_name, y), t_tr, t_tot


def _map_text(args, m, progress) -> str:
    """What ``brakelib map`` prints: the counts, the indicator's range, how to retry."""
    c = m.counts
    lines = [f"{m.lambda1.size} points in {args.store}: {c['ok']} ok, {c['failed']} failed, "
             f"{c['unbounded']} unbounded, {c['missing']} missing ({progress.done} computed now, "
             f"{m.seconds:.1f} s)"]
    if args.indicator == "lambda1":
        ok = m.status == "ok"
        if ok.any():
            lines.append(f"lambda1 from {np.min(m.lambda1[ok]):.4g} to {np.max(m.lambda1[ok]):.4g} 1/s; "
                         f"chaotic at {int(np.count_nonzero(m.chaotic & ok))} points")
    else:
        lines.append(f"aperiodic (period 0) at {int(np.count_nonzero((m.period == 0) & (m.status == 'ok')))} "
                     "points")
    if c["failed"]:
        lines.append("failed points are retried by rerunning the same command with --resume")
    return "\n".join(lines)


def _map_outputs(args, m, title: str) -> None:
    """The --plot, --npz and --csv files of a finished map."""
    if args.plot:
        _plot(m, args.indicator, args.plot, title)
    if args.npz or args.csv:
        from brakelib.dynamics.store import as_sweep_result, open_store
        from brakelib.dynamics.sweep import save_csv, save_npz

        res = as_sweep_result(open_store(args.store))
        if args.npz:
            save_npz(res, args.npz)
        if args.csv:
            save_csv(res, args.csv)


def _map(args) -> None:
    from brakelib.studies import maps
    from brakelib.dynamics.store import StoreExists, StoreMismatch

    base, (x_name, x), (y_name, y), t_tr, t_tot = _map_inputs(args)
    client = backend_client(args)
    # SIGTERM (a batch system's stop, a closing session) ends like Ctrl-C: what is done stays stored
    signal.signal(signal.SIGTERM, lambda *a: sys.exit(143))
    progress = _Progress(x.size * y.size, quiet=args.json)
    try:
        m = maps.lyapunov_map(base, x_name, x, y_name, y, t_transient=t_tr, t_total=t_tot, dt=args.dt,
                              n_points=args.n_points, backend=args.backend, client=client, n_workers=args.workers,
                              store=args.store, resume=args.resume, on_outcome=progress)
    except (StoreExists, StoreMismatch) as e:
        raise UsageError(str(e)) from None
    except (KeyboardInterrupt, SystemExit) as e:
        code = 130 if isinstance(e, KeyboardInterrupt) else e.code
        print(f"brakelib map: interrupted after {progress.done} points; they are in {args.store}: "
              "rerun the same command with --resume to compute the rest", file=sys.stderr)
        raise SystemExit(code) from None
    finally:
        if client is not None:
            client.close()
    c = m.counts
    summary = {"store": str(args.store), "points": int(x.size * y.size), "ok": c["ok"], "failed": c["failed"],
               "unbounded": c["unbounded"], "seconds": round(m.seconds, 3)}
    _map_outputs(args, m, f"{base.name}: {args.indicator}")
    emit(args, summary, lambda: _map_text(args, m, progress))


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("map", help="two-parameter map of lambda_1 / Poincare period into a resumable Zarr store",
                       description="Map lambda_1 and the Poincare period over two parameters "
                                   "(brakelib.maps.lyapunov_map), writing each point to a Zarr store as it "
                                   "finishes. Rerun with --resume to compute only missing or failed points.")
    add_param_options(p)
    p.add_argument("--x", nargs=4, required=True, metavar=("NAME", "FROM", "TO", "N"),
                   help="column parameter and its N values from FROM to TO, e.g. --x p 2.5 40 16")
    p.add_argument("--y", nargs=4, required=True, metavar=("NAME", "FROM", "TO", "N"),
                   help="row parameter, e.g. --y mu_s 0.2 0.8 25")
    p.add_argument("--indicator", choices=["lambda1", "period"], default="lambda1",
                   help="what the plot and the summary show (both are stored)")
    p.add_argument("--store", required=True, metavar="FILE.zarr", help="the Zarr store the points stream to")
    p.add_argument("--resume", action="store_true",
                   help="continue an existing store of the same map: compute only missing or failed points")
    add_backend_options(p, "the points")
    p.add_argument("--t-transient", type=float, default=None, help="discarded time, s (default 150 periods)")
    p.add_argument("--t-total", type=float, default=None, help="averaging time, s (default 500 periods)")
    p.add_argument("--dt", type=float, default=None, help="RK4 step, s (default each point's default_dt)")
    p.add_argument("--n-points", type=int, default=64, help="Poincare crossings per point")
    p.add_argument("--plot", metavar="FILE.png", help="also draw the map")
    p.add_argument("--npz", metavar="FILE.npz", help="also export the store as .npz")
    p.add_argument("--csv", metavar="FILE.csv", help="also export the store as .csv")
    p.set_defaults(func=_map)
