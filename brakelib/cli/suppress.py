"""``brakelib suppress``: Table 2 (section 3.4), the % change of each parameter
needed to push mu_crit above a target."""
from __future__ import annotations

import argparse

from . import UsageError, add_param_options, emit, params_from_args
from .validate import number


def _suppress(args: argparse.Namespace) -> None:
    from brakelib.book.paper import PAPER_TABLE2
    from brakelib.design.suppression import TABLE2_PARAMETERS, smallest_combined_change, suppression_table
    from brakelib.model.presets import is_paper_brake

    target, max_factor = args.target, args.max_factor
    names = TABLE2_PARAMETERS
    if args.parameters:
        names = tuple(n.strip() for n in args.parameters.split(",") if n.strip())
        bad = [n for n in names if n not in TABLE2_PARAMETERS]
        if bad or not names:
            raise UsageError(f"--parameters: unknown parameter {', '.join(map(repr, bad)) or '(none given)'}; "
                             f"valid: {', '.join(TABLE2_PARAMETERS)}")
    combined = None
    if args.combined:
        combined = tuple(n.strip() for n in args.combined.split(",") if n.strip())
        bad = [n for n in combined if n not in TABLE2_PARAMETERS or n == "k_mu2"]
        if bad or not combined:
            raise UsageError(f"--combined: unknown or unsupported parameter {', '.join(map(repr, bad)) or '(none)'}; "
                             f"valid: {', '.join(n for n in TABLE2_PARAMETERS if n != 'k_mu2')}")
    prm = params_from_args(args)
    if args.damping_scale is not None:
        try:
            prm = prm.with_damping(args.damping_scale)
        except ValueError as e:
            raise UsageError(f"--damping-scale: {e}") from None
    try:
        table = suppression_table(prm, target=target, criterion=args.criterion, parameters=names,
                                  hold_k_mu2=not args.vary_k_mu2, max_factor=max_factor,
                                  no_negative_sliding=args.no_negative_sliding)
        comb = None
        if combined:
            comb = smallest_combined_change(prm, combined, target=target, criterion=args.criterion,
                                            hold_k_mu2=not args.vary_k_mu2,
                                            no_negative_sliding=args.no_negative_sliding)
    except ValueError as e:
        raise UsageError(str(e)) from None
    # the paper's Table 2 beside ours only where it is the paper's brake (any mu_s and damping scale)
    reference = PAPER_TABLE2 if is_paper_brake(prm, "real") else None
    payload = table.as_dict(reference)
    payload["preset"] = prm.name
    payload["brake"] = args.brake
    payload["params"] = prm.as_dict()
    if comb is not None:
        payload["combined"] = comb.as_dict()

    def text() -> str:
        out = [f"brake: {args.brake}", table.text(reference), f"(runtime {table.runtime_s:.1f} s)"]
        if comb is not None:
            if comb.feasible:
                ch = ", ".join(f"{k} {v:+.1f}%" for k, v in comb.changes_pct.items())
                out.append(f"smallest combined change: {ch}  (mu_crit = {comb.mu_crit:.4g})")
            else:
                out.append(f"smallest combined change: {comb.message}")
        return "\n".join(out)

    emit(args, payload, text)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("suppress", help="Table 2: %% change of each parameter that lifts mu_crit above a target")
    add_param_options(p)
    p.add_argument("--target", type=number("--target", lo=0, lo_open=True), default=1.0,
                   help="mu_crit to reach (as Table 2)")
    p.add_argument("--criterion", default="negative-sliding", choices=("negative-sliding", "stiffness"),
                   help="negative-sliding (eq. 21, as Table 2) or stiffness (eq. 19)")
    p.add_argument("--parameters", metavar="A,B,...", help="only these rows (default: all of Table 2)")
    p.add_argument("--damping-scale", type=number("--damping-scale", lo=0, lo_open=True), default=None, metavar="S",
                   help="multiply c_a and c_b by S first (the paper's Table 2 uses --preset real --damping-scale 0.1; "
                        "default: 1)")
    p.add_argument("--max-factor", type=number("--max-factor", lo=1, lo_open=True), default=1e4,
                   help="largest scale factor searched")
    p.add_argument("--vary-k-mu2", action="store_true",
                   help="let k_mu2 follow eq. (22) as mu varies (Table 2 holds it constant)")
    p.add_argument("--no-negative-sliding", choices=("suppressed", "not-suppressed"), default="suppressed",
                   help="how to count V_c,o <= zeta_c V (no negative sliding possible)")
    p.add_argument("--combined", metavar="A,B,...",
                   help="also the smallest combined change of these parameters (each within +-50%%); default: none")
    p.set_defaults(func=_suppress)
