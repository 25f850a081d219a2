"""``brakelib propensity``: how often the brake squeals under a scatter of its
parameters (and over an operating matrix): occurrences with 95% intervals, Sobol
indices, robust suppression (:mod:`brakelib.studies.propensity`)."""
from __future__ import annotations

import argparse
import math
import sys
import time

from . import UsageError, add_param_options, emit, params_from_args
from .validate import add_backend_options, backend_client, check_output_path, integer, number

_CHOICES = ("instability", "stiffness_coupling", "negative_sliding", "chaos", "negative_sliding_simulated",
            "closed-form", "all")
#: Rough cost of the closed-form outcomes on 2 cores, s per sample (for the estimate).
_CLOSED_S_PER_SAMPLE = 3e-5
#: Chaos rate at the default horizons on 2 cores with the kernels compiled, samples/s,
#: rounded down from those measured on 2026-12-18: the README's brake 23 (1000 samples
#: in 43 s), the real brake at 10% damping under the book's scatter 27 (256 in 9.3 s).
_CHAOS_SAMPLES_PER_S = 20.0


def _outcomes(choice: str) -> tuple[str, ...]:
    from brakelib.studies.propensity import CLOSED_FORM, OUTCOMES

    return {"closed-form": CLOSED_FORM, "all": OUTCOMES}.get(choice, (choice,))


def _say(msg: str) -> None:
    print(f"propensity: {msg}", file=sys.stderr, flush=True)


def _plot(result, path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brakelib.book import plotting

    plotting.use_style()
    fig = plotting.propensity_convergence([result], [title])
    try:
        fig.savefig(path, dpi=120, bbox_inches="tight")
    finally:
        plt.close(fig)


def _propensity_inputs(args: argparse.Namespace):
    """The outcomes, the brake and its scatter of ``brakelib propensity``, every option
    checked against the others (exit 2 naming the flag)."""
    from brakelib.studies.scatter import read_scatter

    outcomes = _outcomes(args.outcome)
    if args.resume and not args.store:
        raise UsageError("--resume: needs --store FILE.zarr (the store to resume)")
    if args.store:
        check_output_path("--store", args.store, (".zarr",)) if not args.resume else None
        if "chaos" not in outcomes:
            raise UsageError("--store: the store holds the chaos outcome; add --outcome chaos (or all)")
    prm = params_from_args(args)
    try:
        scatter = read_scatter(args.scatter, prm)
    except ValueError as e:
        raise UsageError(f"--scatter {args.scatter}: {e}") from None
    if args.matrix and not scatter.matrix.axes:
        raise UsageError(f"--matrix: --scatter {args.scatter} has no [matrix] table (e.g. [matrix] p = [5.0, 10.0])")
    for flag, on in (("--sobol", args.sobol), ("--sobol-lambda1", args.sobol_lambda1)):
        if on and not scatter.names:
            raise UsageError(f"{flag}: --scatter {args.scatter} scatters no parameter")
    if (args.backend != "local" or args.workers is not None) and not {"chaos", "negative_sliding_simulated"} & set(outcomes):
        raise UsageError(f"--{'backend' if args.backend != 'local' else 'workers'}: where the chaos samples run; "
                         "add --outcome chaos (or negative_sliding_simulated, or all)")
    return outcomes, prm, scatter


def _chaos_options(args: argparse.Namespace, outcomes, client) -> dict:
    """The chaos samples' horizons and backend, with an estimate of their time and an
    ETA after each chunk on stderr."""
    from brakelib.dynamics.system import Periods

    n = args.samples
    chaos_kw = {"t_transient": Periods(args.transient_periods), "t_total": Periods(args.total_periods),
                "chunk": args.chunk, "backend": args.backend, "client": client, "n_workers": args.workers}
    if "chaos" not in outcomes:
        return chaos_kw
    rate = _CHAOS_SAMPLES_PER_S * 650.0 / (args.transient_periods + args.total_periods)
    _say(f"chaos for {n} samples in chunks of {args.chunk}: about {n / rate:.0f} s on 2 cores (the real "
         f"brake ran {_CHAOS_SAMPLES_PER_S:g} samples/s at 150 + 500 periods, kernels compiled); an ETA follows "
         "each chunk")
    last = [-math.inf]

    def on_chunk(done, total, secs):
        now = time.monotonic()
        if now - last[0] >= 2.0 or done == total:
            last[0] = now
            eta = secs / done * (total - done)
            _say(f"chaos {done}/{total} samples done, ETA {eta:.0f} s")

    chaos_kw["on_chunk"] = on_chunk
    return chaos_kw


def _propensity(args: argparse.Namespace) -> None:
    from brakelib.dynamics.store import StoreExists, StoreMismatch
    from brakelib.dynamics.system import Periods
    from brakelib.studies.propensity import propensity

    outcomes, prm, scatter = _propensity_inputs(args)
    client = backend_client(args)
    n = args.samples
    if any(o != "chaos" for o in outcomes):
        est = n * _CLOSED_S_PER_SAMPLE
        _say(f"{n} samples, closed-form outcomes (about {max(est, 0.1):.1f} s on 2 cores)")
    chaos_kw = _chaos_options(args, outcomes, client)
    try:
        res = propensity(prm, scatter, n, outcomes, sampler=args.sampler, seed=args.seed, matrix=args.matrix,
                         sobol=args.sobol, sobol_n=args.sobol_samples, sobol_lambda1_n=args.sobol_lambda1,
                         robust=args.robust,
                         target=args.target / 100.0, store=args.store, resume=args.resume, chaos_kw=chaos_kw,
                         sliding_kw={"t_transient": Periods(args.transient_periods), "backend": args.backend,
                                     "client": client, "n_workers": args.workers},
                         progress=_say)
    except (StoreExists, StoreMismatch) as e:
        raise UsageError(f"--store {args.store}: {e}") from None
    except ValueError as e:
        raise UsageError(f"--scatter {args.scatter}: {e}") from None
    payload = res.as_dict()
    payload.update({"brake": args.brake, "scatter": scatter.with_means(prm).as_dict(), "matrix": bool(args.matrix)})
    if args.plot:
        _plot(res, args.plot, f"{args.brake}; scatter {args.scatter}")

    def text() -> str:
        head = (f"brake: {args.brake}; scatter: {args.scatter} ({', '.join(scatter.names) or 'none'}"
                f"{'; matrix of ' + str(scatter.matrix.n_cells) + ' cells' if args.matrix else ''}); "
                f"{args.sampler} sampling, seed {args.seed}")
        return "\n".join([head, res.text(), f"({res.seconds:.1f} s)"])

    emit(args, payload, text)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("propensity", help="how often it squeals: occurrence of instability, coupling, negative "
                       "sliding and chaos under parameter scatter, Sobol indices, robust suppression")
    add_param_options(p)
    p.add_argument("--scatter", metavar="SCATTER.toml", required=True,
                   help="the scatter file: per parameter a [NAME] table (distribution normal, lognormal, uniform or "
                        "truncnormal; mean, cov or low, high), optional [correlation] and [matrix]")
    p.add_argument("--matrix", action="store_true", help="spread the samples over the scatter file's [matrix] cells")
    p.add_argument("--samples", type=integer("--samples", lo=1, hi=10_000_000), default=10_000, metavar="N",
                   help="number of sampled brakes")
    p.add_argument("--outcome", choices=_CHOICES, default="closed-form",
                   help="the outcome(s): closed-form = instability, stiffness_coupling, negative_sliding; all adds "
                        "chaos (lambda_1 of every sample: costly) and negative_sliding_simulated (zeta < 0 on each "
                        "sample's simulated motion)")
    p.add_argument("--sampler", choices=("sobol", "mc"), default="sobol",
                   help="scrambled Sobol quasi-Monte Carlo or plain Monte Carlo")
    p.add_argument("--seed", type=integer("--seed", lo=0, hi=2**63 - 1), default=0, help="the sampler's seed")
    p.add_argument("--sobol", action="store_true", help="also the Sobol indices of the smooth outputs")
    p.add_argument("--sobol-samples", type=integer("--sobol-samples", lo=2, hi=1 << 20), default=1024, metavar="N",
                   help="base samples of the Sobol indices (rounded up to a power of 2)")
    p.add_argument("--sobol-lambda1", type=integer("--sobol-lambda1", lo=2, hi=1 << 16), default=0, metavar="N",
                   help="also the Sobol indices of lambda_1, from N base samples: N (d + 2) lambda_1 runs at the "
                        "chaos horizons (costly: 64 samples of the real brake with 9 parameters took about a minute)")
    p.add_argument("--robust", action="store_true",
                   help="also the robust suppression table (m_a, m_b, k_a, k_b, k_H, theta)")
    p.add_argument("--target", type=number("--target", lo=0, hi=100, lo_open=True, hi_open=True), default=1.0,
                   metavar="PCT", help="robust suppression: the occurrence of instability to stay below, %%")
    p.add_argument("--store", metavar="FILE.zarr", help="stream the chaos outcome to this resumable store; "
                   "default: none")
    p.add_argument("--resume", action="store_true", help="continue an interrupted --store run")
    p.add_argument("--transient-periods", type=number("--transient-periods", lo=0), default=150.0,
                   help="chaos: transient, squeal periods of each sample")
    p.add_argument("--total-periods", type=number("--total-periods", lo=0, lo_open=True), default=500.0,
                   help="chaos: averaging time of lambda_1, squeal periods")
    p.add_argument("--chunk", type=integer("--chunk", lo=1, hi=4096), default=16,
                   help="chaos: samples per compiled parallel call (and per store chunk)")
    add_backend_options(p, "the chaos samples' chunks")
    p.add_argument("--plot", metavar="FILE.png", help="draw the convergence of each occurrence with its 95%% band; "
                   "default: none")
    p.set_defaults(func=_propensity)
