"""The brake model's disk-cached kernels, registered with
:mod:`brakelib.dynamics.kernels`.

Each wrapper calls a generic kernel of :mod:`brakelib.dynamics` with the brake's
``rhs``/``jac`` named as globals, so that numba's disk cache serves a fresh process
(a kernel that receives them as arguments recompiles in every process). Results are
identical to the generic kernels'; only start-up differs.
"""
from __future__ import annotations

from numba import njit

from brakelib.dynamics import kernels
from brakelib.dynamics.lyapunov import lyapunov_kernel
from brakelib.dynamics.orbits import section_flow_kernel
from brakelib.dynamics.poincare import poincare_kernel
from brakelib.model import equations as _eq


@njit(cache=True)
def brake_lyapunov_kernel(z, p, h, n_transient_steps, n_steps, renorm_every, n_blocks, limit, ws, J,
                          block_sums_out, block_times_out, running_out, running_t_out, logs, trace_out):
    """:func:`brakelib.dynamics.lyapunov.lyapunov_kernel` for eqs. (1)-(5)."""
    return lyapunov_kernel(_eq.rhs, _eq.jac, 4, z, p, h, n_transient_steps, n_steps, renorm_every, n_blocks,
                           limit, ws, J, block_sums_out, block_times_out, running_out, running_t_out, logs,
                           trace_out)


@njit(cache=True)
def brake_poincare_kernel(z, p, h, method, rtol, atol, hmin, limit, t_transient, t_max, k, value, direction,
                          pts_out, t_out, ws, J):
    """:func:`brakelib.dynamics.poincare.poincare_kernel` for eqs. (1)-(5)."""
    return poincare_kernel(_eq.rhs, _eq.jac, 4, z, p, h, method, rtol, atol, hmin, limit, t_transient, t_max,
                           k, value, direction, pts_out, t_out, ws, J)


@njit(cache=True)
def brake_section_flow_kernel(m, z, p, h, method, rtol, atol, hmin, limit, t_max, k, value, direction, n_cross,
                              ws, J, ext):
    """:func:`brakelib.dynamics.orbits.section_flow_kernel` for eqs. (1)-(5)."""
    return section_flow_kernel(_eq.rhs, _eq.jac, 4, m, z, p, h, method, rtol, atol, hmin, limit, t_max, k, value,
                               direction, n_cross, ws, J, ext)


kernels.register("lyapunov", _eq.rhs, _eq.jac, brake_lyapunov_kernel)
kernels.register("poincare", _eq.rhs, _eq.jac, brake_poincare_kernel)
kernels.register("section_flow", _eq.rhs, _eq.jac, brake_section_flow_kernel)
