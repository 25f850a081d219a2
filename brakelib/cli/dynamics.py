"""``brakelib simulate``, ``lyapunov``, ``poincare``, ``bifurcation`` and ``onset``."""
from __future__ import annotations

import argparse
import math

import numpy as np

from . import UsageError, add_param_options, emit, params_from_args


def _pos(name: str, v, allow_zero: bool = False):
    if v is None:
        return None
    if not math.isfinite(v) or (v < 0 if allow_zero else v <= 0):
        raise UsageError(f"--{name.replace('_', '-')}={v!r}: must be {'>= 0' if allow_zero else '> 0'}")
    return v


def _run(fn, *a, **k):
    try:
        return fn(*a, **k)
    except ValueError as e:
        raise UsageError(str(e)) from None
    except RuntimeError as e:
        raise UsageError(str(e)) from None


def _simulate(args):
    from brakelib.model.equations import simulate

    prm = params_from_args(args)
    _pos("t_end", args.t_end)
    _pos("dt", args.dt)
    _pos("t_transient", args.t_transient, True)
    if args.n_out < 2:
        raise UsageError(f"--n-out={args.n_out}: must be >= 2")
    sim = _run(simulate, prm, args.t_end, dt=args.dt, method=args.method, n_out=args.n_out,
               t_transient=args.t_transient)
    payload = {"t": sim.t, "y_a": sim.y[:, 0], "y_b": sim.y[:, 1], "v_a": sim.y[:, 2], "v_b": sim.y[:, 3],
               "zeta": sim.zeta, "mu": sim.mu, "steps": sim.steps, "dt": sim.dt, "method": sim.method,
               "min_contact_force": sim.min_contact_force, "tensile_fraction": sim.tensile_fraction,
               "negative_sliding_fraction": sim.negative_sliding_fraction, "params": prm.as_dict()}
    payload = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in payload.items()}

    def text():
        return (f"{prm.name}: {sim.steps} steps of {sim.method} dt={sim.dt:.4g} s to t={args.t_end:g} s\n"
                f"v_a range [{sim.y[:, 2].min():.4g}, {sim.y[:, 2].max():.4g}] m/s, "
                f"negative sliding fraction {sim.negative_sliding_fraction:.3g}")

    emit(args, payload, text)


def _lyapunov(args):
    from brakelib.dynamics.lyapunov import lyapunov_spectrum

    prm = params_from_args(args)
    _pos("t_transient", args.t_transient, True)
    _pos("t_total", args.t_total)
    _pos("dt", args.dt)
    if args.renorm_every < 1 or args.n_blocks < 2:
        raise UsageError("--renorm-every must be >= 1 and --n-blocks >= 2")
    r = _run(lyapunov_spectrum, prm, t_transient=args.t_transient, t_total=args.t_total, dt=args.dt,
             renorm_every=args.renorm_every, n_blocks=args.n_blocks)
    payload = {**r.as_dict(), "params": prm.as_dict()}

    def text():
        lam = " ".join(f"{x:.6g}" for x in r.exponents)
        err = " ".join(f"{x:.2g}" for x in r.stderr)
        return (f"Lyapunov spectrum (1/s): [{lam}]  +- [{err}]\n"
                f"bits/s: [{' '.join(f'{x:.6g}' for x in r.exponents_bits)}]\n"
                f"Kaplan-Yorke dimension {r.kaplan_yorke_dimension:.4g}; sum {r.exponents.sum():.6g} vs "
                f"mean trace {r.trace_mean:.6g}; chaotic: {r.chaotic} (sustained: {r.sustained})")

    emit(args, payload, text)


def _poincare(args):
    from brakelib.dynamics.poincare import poincare_section

    prm = params_from_args(args)
    _pos("t_transient", args.t_transient, True)
    _pos("dt", args.dt)
    if args.n_points < 1:
        raise UsageError(f"--n-points={args.n_points}: must be >= 1")
    sec = _run(poincare_section, prm, args.plane, args.value, args.direction, t_transient=args.t_transient,
               n_points=args.n_points, dt=args.dt)
    from brakelib.dynamics.bifurcation import estimate_period

    per = estimate_period(sec.points, sec.index)
    payload = {"plane": sec.plane, "value": sec.value, "direction": sec.direction, "times": sec.times.tolist(),
               "points": sec.points.tolist(), "n_points": len(sec), "period": per,
               "t_transient": sec.t_transient, "dt": sec.dt, "params": prm.as_dict()}
    emit(args, payload, lambda: f"{len(sec)} crossings of {sec.plane} = {sec.value:g} (direction {sec.direction:+d}); "
                                f"period estimate {per} (0 = aperiodic, -1 = too few points)")


def _bifurcation(args):
    from brakelib.dynamics.bifurcation import bifurcation_diagram

    prm = params_from_args(args)
    lo, hi = args.range
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise UsageError(f"--range {lo} {hi}: need lo <= hi")
    if args.steps < 1:
        raise UsageError(f"--steps={args.steps}: must be >= 1")
    _pos("t_transient", args.t_transient, True)
    values = np.linspace(lo, hi, args.steps)
    d = _run(bifurcation_diagram, prm, args.param, values, plane=args.plane, plane_value=args.value,
             direction=args.direction, t_transient=args.t_transient, n_points=args.n_points, dt=args.dt,
             lyapunov=args.lyapunov, continuation=args.continuation)
    payload = {"param": d.param, "values": d.values.tolist(), "periods": d.periods.tolist(), "labels": d.labels,
               "lambda1": d.lambda1.tolist(), "points": [p.tolist() for p in d.points], "plane": d.plane,
               "plane_value": d.plane_value, "direction": d.direction, "params": prm.as_dict()}

    def text():
        lines = [f"{'value':>10} {'period':>6} {'lambda1':>10}  label"]
        lines += [f"{v:>10.5g} {p:>6d} {l:>10.4g}  {lab}" for v, p, l, lab in zip(d.values, d.periods, d.lambda1, d.labels)]
        return "\n".join(lines)

    emit(args, payload, text)


def _onset(args):
    from brakelib.dynamics.onset import chaos_onset

    prm = params_from_args(args)
    lo, hi = args.range
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
        raise UsageError(f"--range {lo} {hi}: need lo < hi")
    _pos("tol", args.tol)
    if args.n_coarse < 2:
        raise UsageError("--n-coarse must be >= 2")
    above = args.param != "damping" if args.chaos_below is None else not args.chaos_below
    r = _run(chaos_onset, prm, args.param, lo, hi, chaos_above=above, n_coarse=args.n_coarse, tol=args.tol,
             t_transient=args.t_transient, t_total=args.t_total, dt=args.dt)
    emit(args, {**r.as_dict(), "params": prm.as_dict()},
         lambda: (f"chaos onset {r.param} = {r.value:.6g} (bracket {r.bracket[0]:.6g}..{r.bracket[1]:.6g}, tol {r.tolerance:g})"
                  if r.found else f"no onset found: {r.reason}"))


def _section_opts(p):
    p.add_argument("--plane", default="y_b", choices=["y_a", "y_b", "v_a", "v_b"], help="section coordinate")
    p.add_argument("--value", type=float, default=None, help="plane value (default 0.6 fundamental, 0 real for y_b)")
    p.add_argument("--direction", type=int, default=1, choices=[-1, 0, 1], help="crossing direction (0 = both)")
    p.add_argument("--n-points", type=int, default=128, help="section points to collect")
    p.add_argument("--t-transient", type=float, default=300.0, help="discarded time, s")
    p.add_argument("--dt", type=float, default=None, help="RK4 step, s (default model.default_dt)")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="integrate eqs. (1)-(5) and sample the trajectory")
    add_param_options(p)
    p.add_argument("--t-end", type=float, default=50.0, help="end time, s")
    p.add_argument("--t-transient", type=float, default=0.0, help="start of sampling, s")
    p.add_argument("--dt", type=float, default=None, help="step, s")
    p.add_argument("--method", choices=["rk4", "dopri5"], default="rk4")
    p.add_argument("--n-out", type=int, default=2001, help="number of samples")
    p.set_defaults(func=_simulate)

    p = sub.add_parser("lyapunov", help="full Lyapunov spectrum (1/s) and Kaplan-Yorke dimension")
    add_param_options(p)
    p.add_argument("--t-transient", type=float, default=300.0, help="discarded time, s")
    p.add_argument("--t-total", type=float, default=1500.0, help="measured time after the transient, s")
    p.add_argument("--dt", type=float, default=None, help="RK4 step, s")
    p.add_argument("--renorm-every", type=int, default=10, help="steps between Gram-Schmidt")
    p.add_argument("--n-blocks", type=int, default=20, help="blocks for the standard error")
    p.set_defaults(func=_lyapunov)

    p = sub.add_parser("poincare", help="Poincare section points")
    add_param_options(p)
    _section_opts(p)
    p.set_defaults(func=_poincare)

    p = sub.add_parser("bifurcation", help="bifurcation diagram of Poincare points over one parameter")
    add_param_options(p)
    p.add_argument("--param", default="mu_s", help="mu_s, damping, theta, theta_deg, p or any Params field")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"), default=[0.6, 0.9])
    p.add_argument("--steps", type=int, default=11)
    p.add_argument("--lyapunov", action="store_true", help="also compute lambda_1 to label aperiodic motion")
    p.add_argument("--continuation", action="store_true", help="start each value from the previous final state")
    _section_opts(p)
    p.set_defaults(func=_bifurcation)

    p = sub.add_parser("onset", help="chaos onset: parameter where lambda_1 becomes positive")
    add_param_options(p)
    p.add_argument("--param", default="mu_s", help="mu_s, damping, theta_deg, p, ...")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"), default=[0.6, 0.9])
    p.add_argument("--n-coarse", type=int, default=7)
    p.add_argument("--tol", type=float, default=0.005)
    p.add_argument("--chaos-below", action="store_true", default=None,
                   help="chaos below the onset (default: only for --param damping)")
    p.add_argument("--t-transient", type=float, default=300.0)
    p.add_argument("--t-total", type=float, default=1000.0)
    p.add_argument("--dt", type=float, default=None)
    p.set_defaults(func=_onset)
