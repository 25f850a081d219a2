"""``brakelib params`` and ``brakelib criteria``."""
from __future__ import annotations

import argparse

from brakelib.model.presets import FIELDS
from . import add_param_options, emit, params_from_args


def _params(args: argparse.Namespace) -> None:
    prm = params_from_args(args)
    rows = prm.table()

    def text() -> str:
        lines = [f"{'name':<9} {'symbol':<6} {'unit':<6} {'value':>14}  description"]
        lines += [f"{r['name']:<9} {r['symbol']:<6} {r['unit']:<6} {r['value']:>14.6g}  {r['description']}" for r in rows]
        lines.append(f"{'unilateral':<9}                {str(prm.unilateral):>9}  contact may separate (model option)")
        return "\n".join(lines)

    emit(args, {"preset": prm.name, "params": prm.as_dict(),
                "fields": {k: {"symbol": f.symbol, "unit": f.unit, "description": f.description,
                               "allowed": f.allowed} for k, f in FIELDS.items()}}, text)


def _criteria(args: argparse.Namespace) -> None:
    from brakelib.model.criteria import criteria_summary

    prm = params_from_args(args)
    out = criteria_summary(prm)

    def fmt(v):
        return "none" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))

    def text() -> str:
        lines = [f"brake: {prm.name}   mu_s = {prm.mu_s:g}"]
        units = {"c_si": "N s/m", "c_eff": "N s/m", "Delta": "(rad/s)^4"}
        for k in ("zeta_c", "k_mu1", "k_mu2", "Delta", "coupling", "c_si", "c_eff", "mu_crit_stiffness",
                  "mu_crit_negative_sliding"):
            lines.append(f"{k:<26} {fmt(out[k]):>14} {units.get(k, '')}")
            if out.get(k + "_reason"):
                lines.append(f"{'':<26} ({out[k + '_reason']})")
        return "\n".join(lines)

    emit(args, {**out, "params": prm.as_dict()}, text)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("params", help="list every parameter with its symbol, unit and value")
    add_param_options(p)
    p.set_defaults(func=_params)
    p = sub.add_parser("criteria", help="closed-form stability and chaos criteria (eqs. 8-21)")
    add_param_options(p)
    p.set_defaults(func=_criteria)
