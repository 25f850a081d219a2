"""``brakelib continue``: continuation of equilibria and periodic orbits in one
parameter, with Hopf (and its criticality), fold, period-doubling and Neimark-Sacker
points and the Feigenbaum ratios of the cascade (:mod:`brakelib.dynamics.continuation`)."""
from __future__ import annotations

import argparse
import math
import sys

from . import UsageError, add_param_options, emit, params_from_args


def _range(flag, r) -> tuple[float, float]:
    a, b = r
    if not (math.isfinite(a) and math.isfinite(b)) or a >= b:
        raise UsageError(f"{flag} {a:g} {b:g}: must be two finite values A < B")
    return a, b


def _curve(args, prm):
    """``--curve HB``: the Hopf curve in (--param, --param2) and its codimension-two points."""
    from brakelib.dynamics.hopf_curve import continue_hopf_curve

    if args.param2 is None or args.range2 is None:
        raise UsageError(f"--curve {args.curve}: needs --param2 NAME and --range2 C D (the second parameter and "
                         f"its range)")
    if args.curve != "HB":
        return _cycle_curve(args, prm)
    a, b = _range("--range", args.range)
    c, d = _range("--range2", args.range2)

    def progress(msg):
        if not args.json:
            print(msg, file=sys.stderr, flush=True)

    try:
        curve = continue_hopf_curve(prm, args.param, (a, b), args.param2, (c, d), progress=progress)
    except (ValueError, RuntimeError) as e:
        raise UsageError(str(e)) from None
    payload = {"curve": "HB", "param": args.param, "param2": args.param2, **curve.as_dict(),
               "params": prm.as_dict()}

    def text():
        lines = [f"Hopf curve in ({args.param}, {args.param2}) over [{a:g}, {b:g}] x [{c:g}, {d:g}] ({prm.name}): "
                 f"{len(curve.points)} points, ends: {curve.stop[0]}, {curve.stop[1]}",
                 f"{args.param2:>12} {args.param:>12} {'f (Hz)':>10} {'l1':>11}"]
        for p in curve.points:
            f = p.omega / (2 * math.pi)  # nan on a neutral-saddle stretch
            lines.append(f"{p.b:12.6g} {p.a:12.6g} {f:10.5g} {p.l1:11.4g}")
        return "\n".join(lines + _codim2_lines(curve, args))

    emit(args, payload, text)


def _codim2_lines(curve, args) -> list[str]:
    """The text lines of a curve's codimension-two points (Hopf or cycle curve)."""
    if not curve.special:
        return ["codimension-two points: none in the range"]
    return [f"{sp.type} ({sp.name}): {args.param} = {sp.a:.9g}, {args.param2} = {sp.b:.9g} +- {sp.accuracy:.1e}"
            for sp in curve.special]


def _cycle_curve(args, prm):
    """``--curve PD|LPC|NS``: the first such point of the cycles in --range (found as the
    one-parameter run finds it: --from, --at, --approach-from, --plane) continued in
    (--param, --param2), with its codimension-two points (brakelib.dynamics.cycle_curves)."""
    from brakelib.dynamics.cycle_curves import continue_cycle_curve, first_cycle_point

    a, b = _range("--range", args.range)
    c, d = _range("--range2", args.range2)
    at = args.at if args.at is not None else a

    def progress(msg):
        if not args.json:
            print(msg, file=sys.stderr, flush=True)

    try:
        progress(f"locating the first {args.curve} point of {args.param} in [{a:g}, {b:g}]")
        start = first_cycle_point(prm, args.curve, args.param, (a, b), start=args.start, at=at,
                                  approach_from=args.approach_from, plane=args.plane)
        curve = continue_cycle_curve(prm, start, args.param, (a, b), args.param2, (c, d), progress=progress)
    except (ValueError, RuntimeError) as e:
        raise UsageError(str(e)) from None
    payload = {"curve": args.curve, "param": args.param, "param2": args.param2, **curve.as_dict(),
               "params": prm.as_dict()}
    coef = {"PD": "c (PD)", "LPC": "a (LPC)", "NS": "d (NS)"}[args.curve]

    def text():
        lines = [f"{args.curve} curve in ({args.param}, {args.param2}) over [{a:g}, {b:g}] x [{c:g}, {d:g}] "
                 f"({prm.name}), from {args.param} = {start.value:.9g}: {len(curve.points)} points, ends: "
                 f"{curve.stop[0]}, {curve.stop[1]}",
                 f"{args.param2:>12} {args.param:>12} {'period':>10} {coef:>11}"]
        lines += [f"{p.b:12.6g} {p.a:12.8g} {p.period:10.6g} {p.coefficient:11.4g}" for p in curve.points]
        return "\n".join(lines + _codim2_lines(curve, args))

    emit(args, payload, text)


def _continue(args):
    from brakelib.dynamics import continuation as C

    prm = params_from_args(args)
    if args.method == "collocation" and (args.curve is not None or args.normal_forms):
        raise UsageError("--method collocation: one-parameter continuation only, without --curve and "
                         "--normal-forms (those run on the shooting orbits' return maps)")
    if args.curve is not None:
        return _curve(args, prm)
    if args.param2 is not None or args.range2 is not None:
        raise UsageError("--param2/--range2: only with --curve HB|PD|LPC|NS (a curve in two parameters)")
    a, b = _range("--range", args.range)
    if args.max_doublings < 0 or args.max_doublings > 10:
        raise UsageError(f"--max-doublings={args.max_doublings}: must be in 0..10")
    at = args.at if args.at is not None else a
    if args.approach_from is not None and not (a <= args.approach_from <= b):
        raise UsageError(f"--approach-from={args.approach_from:g}: must lie in the range [{a:g}, {b:g}]")
    if not a <= at <= b:
        raise UsageError(f"--at={at:g}: must lie in the range [{a:g}, {b:g}]")

    def progress(msg):
        if not args.json:
            print(msg, file=sys.stderr, flush=True)

    try:
        res = C.analyse(prm, args.param, (a, b), start=args.start, at=at, plane=args.plane,
                        max_doublings=args.max_doublings, approach_from=args.approach_from, progress=progress,
                        settings=C.ContinuationSettings(normal_forms=args.normal_forms), method=args.method)
    except (ValueError, RuntimeError) as e:
        raise UsageError(str(e)) from None
    payload = {**res.as_dict(), "method": args.method, "params": prm.as_dict()}

    def text():
        lines = [f"continuation in {args.param} over [{a:g}, {b:g}] ({prm.name}), from {args.start}"]
        for i, br in enumerate(res.branches):
            lines.append(f"branch {i}: {br.kind}{'' if br.kind == 'equilibrium' else f', {br.crossings} crossing(s)'}"
                         f", {len(br.points)} points, {br.values.min():.6g}..{br.values.max():.6g} ({br.stop})")
        for sp in res.special:
            extra = ""
            if sp.type == "HB":
                kind = "supercritical" if sp.lyapunov_coefficient < 0 else "subcritical"
                extra = f"  l1 = {sp.lyapunov_coefficient:.6g} ({kind})"
            elif sp.normal_form is not None:
                nf = sp.normal_form
                extra = f"  {dict(fold='a', flip='c', ns='d')[nf.kind]} = {nf.coefficient:.6g} +- " \
                        f"{nf.error_estimate:.1e}" + (f" ({nf.criticality})" if nf.criticality else "") + \
                        (f", resonance {nf.resonance}" if nf.resonance else "")
            lines.append(f"{sp.type:<4} {args.param} = {sp.value:.9g} +- {sp.accuracy:.1e}  period {sp.period:.6g}"
                         f"{extra}  [branch {sp.branch}]")
        if res.feigenbaum:
            lines.append("Feigenbaum ratios: " + ", ".join(f"{d:.4g}" for d in res.feigenbaum) +
                         f" (limit {C.FEIGENBAUM_DELTA:.4f})")
        return "\n".join(lines)

    emit(args, payload, text)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("continue", help="continuation: Hopf, fold and period-doubling points, Feigenbaum ratios")
    add_param_options(p)
    p.add_argument("--param", required=True, help="parameter: a Params field, theta_deg, damping or p")
    p.add_argument("--range", nargs=2, type=float, required=True, metavar=("A", "B"), help="parameter range")
    p.add_argument("--from", dest="start", choices=("hopf", "orbit"), default="hopf",
                   help="start periodic orbits at the Hopf point (default) or from a simulated orbit")
    p.add_argument("--at", type=float, default=None, help="parameter value of the simulated orbit (--from orbit)")
    p.add_argument("--approach-from", type=float, default=None, metavar="VALUE",
                   help="with --from orbit: sweep the simulation from VALUE to --at first (reaches the attractor "
                        "a brute-force sweep follows, e.g. the fundamental model's large cycle from 0.8)")
    p.add_argument("--plane", default="v_a", help="section coordinate through the equilibrium (default v_a)")
    p.add_argument("--max-doublings", type=int, default=4,
                   help="branch switchings at period doublings (default 4; each doubles the cost)")
    p.add_argument("--normal-forms", action="store_true",
                   help="the normal-form coefficient and criticality of each LPC, PD and NS point "
                        "(brakelib.dynamics.normal_forms; ~1-2%% more time)")
    p.add_argument("--method", choices=("shooting", "collocation"), default="shooting",
                   help="periodic orbits by multiple shooting on the section (default; with branch switching "
                        "at period doublings) or by orthogonal collocation (brakelib.dynamics.collocation: "
                        "every multiplier resolved, no branch switching)")
    p.add_argument("--curve", choices=("HB", "PD", "LPC", "NS"), default=None,
                   help="continue a curve in two parameters (--param, --param2) as a curve: HB the Hopf curve, "
                        "with its Bogdanov-Takens, Bautin, zero-Hopf and double-Hopf points "
                        "(brakelib.dynamics.hopf_curve); PD, LPC or NS the curve of the first period doubling, fold "
                        "or Neimark-Sacker point of the cycles in --range (found as without --curve: --from, --at, "
                        "--approach-from), PD with its generalised-PD, 1:2 resonance, fold-flip and flip-NS points, LPC "
                        "with its 1:1 resonance, cusp-of-cycles, fold-flip and fold-NS points, NS with its 1:1-1:4 resonances, "
                        "Chenciner, fold-NS and flip-NS points (brakelib.dynamics.cycle_curves)")
    p.add_argument("--param2", default=None, help="with --curve: the second parameter (e.g. theta_deg or p)")
    p.add_argument("--range2", nargs=2, type=float, default=None, metavar=("C", "D"),
                   help="with --curve: its range, containing its base value")
    p.set_defaults(func=_continue)
