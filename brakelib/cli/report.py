"""``brakelib report``: the book's analyses for your brake, as one standalone HTML page."""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from . import UsageError, add_param_options, params_from_args


def _number(option: str, text: str, integer: bool = False):
    try:
        v = int(text) if integer else float(text)
    except ValueError:
        raise UsageError(f"{option} {text!r}: not {'an integer' if integer else 'a number'}") from None
    if not integer and not math.isfinite(v):
        raise UsageError(f"{option} {text!r}: must be finite")
    return v


def _report(args: argparse.Namespace) -> None:
    from brakelib.book.brake_report import ReportSettings, brake_report

    prm = params_from_args(args)
    name = args.name or (Path(args.params).stem if args.params else prm.name.rstrip("*"))
    folder = Path(args.out) if args.out else Path("_build") / "reports" / name
    kw = {}
    for opt, key, integer in (("--transient-periods", "transient_periods", False),
                              ("--lyapunov-periods", "lyapunov_periods", False),
                              ("--section-points", "section_points", True),
                              ("--bifurcation-steps", "bifurcation_steps", True),
                              ("--target", "target", False), ("--dt", "dt", False)):
        text = getattr(args, key)
        if text is not None:
            kw[key] = _number(opt, text, integer)
    if args.samples is not None:
        kw["propensity_samples"] = _number("--samples", args.samples, True)
    if args.mu_range:
        kw["mu_range"] = (_number("--mu-range", args.mu_range[0]), _number("--mu-range", args.mu_range[1]))
    if args.curve_param is not None:
        kw["curve_param"] = None if args.curve_param.lower() == "none" else args.curve_param
    if args.curve_range:
        kw["curve_range"] = (_number("--curve-range", args.curve_range[0]), _number("--curve-range", args.curve_range[1]))
    try:
        settings = ReportSettings(**kw)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.quick:
        settings = settings.quick()
    if settings.curve_param is not None:
        from brakelib.studies.brake_analysis import curve_range

        try:
            curve_range(prm, settings)
        except ValueError as e:
            raise UsageError(str(e).replace("curve_param=", "--curve-param ").replace("curve_range=", "--curve-range ")) \
                from None
    scatter = None
    if args.scatter:
        from brakelib.studies.scatter import read_scatter

        try:
            scatter = read_scatter(args.scatter, prm)
        except ValueError as e:
            raise UsageError(f"--scatter {args.scatter}: {e}") from None
    elif args.samples is not None:
        raise UsageError("--samples: the propensity section's samples; add --scatter FILE")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {folder}: {e.strerror}") from None
    res = brake_report(prm, folder, settings, title=name, scatter=scatter,
                       progress=lambda msg: print(f"report: {msg} ...", file=sys.stderr, flush=True))
    total = sum(res.seconds.values())
    print(f"report: {res.summary['verdict']}")
    print(f"report: {res.index} ({len(res.summary['figures'])} figures with data, summary.json) in {total:.0f} s")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="criteria, spectrum, section, bifurcation, onset and suppression -> one HTML report")
    add_param_options(p, output=False)
    p.add_argument("--name", help="report name (default: the --params file's name, else the preset's)")
    p.add_argument("--out", metavar="DIR", help="output folder (default _build/reports/<name>/)")
    p.add_argument("--quick", action="store_true", help="a quarter of every horizon: a first look")
    p.add_argument("--transient-periods", metavar="N", help="transient discarded, in sprag-mode periods (default 300)")
    p.add_argument("--lyapunov-periods", metavar="N", help="spectrum averaging, in sprag-mode periods (default 1500)")
    p.add_argument("--section-points", metavar="N", help="Poincare section points (default 256)")
    p.add_argument("--bifurcation-steps", metavar="N", help="mu_s values of the bifurcation diagram (default 21)")
    p.add_argument("--mu-range", nargs=2, metavar=("LO", "HI"),
                   help="mu_s range of the diagram and onset search (default 0.7-1.1 x mu_s)")
    p.add_argument("--target", metavar="MU", help="mu_crit the suppression table aims for (default 1.0)")
    p.add_argument("--dt", metavar="S", help="RK4 step in s (default: the library's for the brake)")
    p.add_argument("--scatter", metavar="SCATTER.toml",
                   help="add section 8, how often it squeals under this scatter file (as `brakelib propensity`)")
    p.add_argument("--samples", metavar="N", help="the propensity section's samples (default 10000; with --scatter)")
    p.add_argument("--curve-param", metavar="NAME",
                   help="second parameter of section 7b's curves in two parameters, with mu_s (default p, the "
                        "pressure); 'none': no curves")
    p.add_argument("--curve-range", nargs=2, metavar=("LO", "HI"),
                   help="its range, containing its value (default half to twice it)")
    p.set_defaults(func=_report)
