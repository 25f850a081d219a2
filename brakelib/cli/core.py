"""``brakelib params`` and ``brakelib criteria``."""
from __future__ import annotations

import argparse
import math

from brakelib.model.presets import FIELDS, Params
from . import add_param_options, emit, fmt, params_from_args


def _params(args: argparse.Namespace) -> None:
    prm = params_from_args(args)
    rows = prm.table()

    def text() -> str:
        lines = [f"brake: {args.brake}",
                 f"{'name':<9} {'symbol':<6} {'unit':<6} {'value':>14}  {'allowed':<18} description"]
        lines += [f"{r['name']:<9} {r['symbol']:<6} {r['unit']:<6} {r['value']:>14.6g}  "
                  f"{FIELDS[r['name']].allowed:<18} {r['description']}" for r in rows]
        lines.append(f"{'unilateral':<9}                {str(prm.unilateral):>9}  {'true or false':<18} "
                     "contact may separate (model option)")
        return "\n".join(lines)

    emit(args, {"preset": prm.name, "brake": args.brake, "params": prm.as_dict(),
                "fields": {k: {"symbol": f.symbol, "unit": f.unit, "description": f.description,
                               "allowed": f.allowed} for k, f in FIELDS.items()}}, text)


def verdict(mu_s: float, out: dict) -> tuple[str, float | None, str | None]:
    """The criteria's verdict on chaotic squeal at ``mu_s``: (sentence, the lowest
    existing mu_crit, the equation giving it). Both criteria are necessary
    conditions (eqs. 18-21): chaos is possible once mu_s exceeds either."""
    from brakelib.model.criteria import MECHANISMS, lowest_mu_crit

    value, eq = lowest_mu_crit(out.get("mu_crit_stiffness"), out.get("mu_crit_negative_sliding"))
    if value is None:
        return (f"mu_s = {mu_s:.4g}: neither criterion exists for this brake (see the reasons above): "
                "chaotic squeal not predicted by eqs. (18)-(21)"), None, None
    eq = f"{eq}, {MECHANISMS[eq]}"
    if mu_s > value:
        return f"mu_s = {mu_s:.4g} above mu_crit = {value:.4g} ({eq}): chaotic squeal possible", value, eq
    return f"mu_s = {mu_s:.4g} below mu_crit = {value:.4g} ({eq}): no chaotic squeal predicted", value, eq


def squeal_prediction(prm: Params) -> dict:
    """Linear squeal frequency (Hz) of the least stable mode (eqs. 7-13) and the
    limit-cycle amplitude of eq. (15), each None with a reason where undefined."""
    from brakelib.model.limit_cycle import limit_cycle
    from brakelib.model.stability import modal_analysis

    out: dict = {"squeal_frequency_hz": None, "squeal_frequency_hz_reason": None, "growth_rate": None,
                 "growth_rate_reason": None,
                 "limit_cycle_velocity_amplitude": None, "limit_cycle_displacement_amplitude": None,
                 "limit_cycle_reason": None}
    try:
        ma = modal_analysis(prm)
        out["squeal_frequency_hz"] = ma.frequency_hz
        out["growth_rate"] = ma.sigma  # a non-finite value becomes null with a reason in the output
    except (ValueError, ArithmeticError) as e:
        out["squeal_frequency_hz_reason"] = out["growth_rate_reason"] = str(e)
    try:
        lc = limit_cycle(prm)
        if lc.exists:
            out["limit_cycle_velocity_amplitude"] = lc.velocity_amplitude
            out["limit_cycle_displacement_amplitude"] = lc.displacement_amplitude
        else:
            out["limit_cycle_reason"] = lc.reason
    except (ValueError, ArithmeticError) as e:
        out["limit_cycle_reason"] = str(e)
    return out


def _criteria(args: argparse.Namespace) -> None:
    from brakelib.model.criteria import criteria_summary

    prm = params_from_args(args)
    out = criteria_summary(prm)
    squeal = squeal_prediction(prm)
    sentence, mu_crit, eq = verdict(prm.mu_s, out)

    def text() -> str:
        lines = [f"brake: {args.brake}   mu_s = {prm.mu_s:g}"]
        units = {"c_si": "N s/m", "c_eff": "N s/m", "Delta": "(rad/s)^4"}
        for k in ("zeta_c", "k_mu1", "k_mu2", "Delta", "coupling", "c_si", "c_eff", "mu_crit_stiffness",
                  "mu_crit_negative_sliding"):
            v = out[k]
            lines.append(f"{k:<26} {fmt(v) if v is not None else 'undefined':>14} {units.get(k, '') if v is not None else ''}"
                         .rstrip())
            if out.get(k + "_reason"):
                lines.append(f"{'':<26} ({out[k + '_reason']})")
        f = squeal["squeal_frequency_hz"]
        lines.append(f"{'squeal frequency':<26} {fmt(f, '.6g'):>14} Hz (linear, eq. 13)" if f is not None and
                     math.isfinite(f) else
                     f"{'squeal frequency':<26} {'undefined':>14} ({squeal['squeal_frequency_hz_reason'] or 'not finite'})")
        a = squeal["limit_cycle_velocity_amplitude"]
        if a is not None:
            lines.append(f"{'squeal amplitude':<26} {fmt(a, '.4g'):>14} m/s sprag velocity, "
                         f"{fmt(squeal['limit_cycle_displacement_amplitude'], '.4g')} m (eq. 15)")
        else:
            lines.append(f"{'squeal amplitude':<26} {'undefined':>14} ({squeal['limit_cycle_reason']})")
        lines.append(f"verdict: {sentence}")
        return "\n".join(lines)

    emit(args, {**out, **squeal, "verdict": sentence, "mu_crit": mu_crit, "mu_crit_criterion": eq,
                "brake": args.brake, "params": prm.as_dict()}, text)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("params", help="list every parameter with its symbol, unit, value and allowed range")
    add_param_options(p)
    p.set_defaults(func=_params)
    p = sub.add_parser("criteria", help="closed-form stability and chaos criteria (eqs. 8-21) and a verdict")
    add_param_options(p)
    p.set_defaults(func=_criteria)
