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
from brakelib.dynamics.integrate import sampled_kernel
from brakelib.dynamics.lyapunov import lyapunov_kernel, transient_kernel
from brakelib.dynamics.orbits import section_flow_kernel
from brakelib.dynamics.poincare import poincare_kernel
from brakelib.model import equations as _eq


@njit(cache=True, nogil=True)
def brake_transient_kernel(y, p, method, rtol, atol, hmin, limit, t_stop, t_end, max_steps, ws, J, acc):
    """:func:`brakelib.dynamics.lyapunov.transient_kernel` for eqs. (1)-(5)."""
    return transient_kernel(_eq.rhs, _eq.jac, 4, y, p, method, rtol, atol, hmin, limit, t_stop, t_end, max_steps,
                            ws, J, acc)


@njit(cache=True, nogil=True)
def brake_lyapunov_kernel(m, z, p, method, rtol, atol, hmin, limit, tau, t_total, n_ren, r_stop, t_stop, n_blocks,
                          max_steps, ws, J, block_sums_out, block_times_out, running_out, running_t_out, logs, acc):
    """:func:`brakelib.dynamics.lyapunov.lyapunov_kernel` for eqs. (1)-(5)."""
    return lyapunov_kernel(_eq.rhs, _eq.jac, 4, m, z, p, method, rtol, atol, hmin, limit, tau, t_total, n_ren,
                           r_stop, t_stop, n_blocks, max_steps, ws, J, block_sums_out, block_times_out, running_out,
                           running_t_out, logs, acc)


@njit(cache=True)
def brake_poincare_kernel(z, p, h, method, rtol, atol, hmin, limit, t_transient, t_max, k, value, direction,
                          max_steps, pts_out, t_out, ws, J):
    """:func:`brakelib.dynamics.poincare.poincare_kernel` for eqs. (1)-(5)."""
    return poincare_kernel(_eq.rhs, _eq.jac, 4, z, p, h, method, rtol, atol, hmin, limit, t_transient, t_max,
                           k, value, direction, max_steps, pts_out, t_out, ws, J)


@njit(cache=True)
def brake_section_flow_kernel(m, z, p, h, method, rtol, atol, hmin, limit, t_max, k, value, direction, n_cross,
                              ws, J, ext):
    """:func:`brakelib.dynamics.orbits.section_flow_kernel` for eqs. (1)-(5)."""
    return section_flow_kernel(_eq.rhs, _eq.jac, 4, m, z, p, h, method, rtol, atol, hmin, limit, t_max, k, value,
                               direction, n_cross, ws, J, ext)


@njit(cache=True)
def brake_sampled_kernel(m, z, p, h, method, rtol, atol, hmin, limit, t_out, Z_out, ws, J):
    """:func:`brakelib.dynamics.integrate.sampled_kernel` for eqs. (1)-(5): every sampled
    trajectory (:func:`brakelib.model.simulate`, :func:`brakelib.dynamics.orbits.orbit_trajectory`)."""
    return sampled_kernel(_eq.rhs, _eq.jac, 4, m, z, p, h, method, rtol, atol, hmin, limit, t_out, Z_out, ws, J)


kernels.register("lyapunov", _eq.rhs, _eq.jac, brake_lyapunov_kernel)
kernels.register("lyapunov_transient", _eq.rhs, _eq.jac, brake_transient_kernel)
kernels.register("poincare", _eq.rhs, _eq.jac, brake_poincare_kernel)
kernels.register("section_flow", _eq.rhs, _eq.jac, brake_section_flow_kernel)
kernels.register("sampled", _eq.rhs, _eq.jac, brake_sampled_kernel)
