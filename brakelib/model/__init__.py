"""The paper's physics: the two-mode brake squeal model and its closed forms.

- :mod:`~brakelib.model.params`: the parameter record (Table 1's symbols, validated);
- :mod:`~brakelib.model.presets`: Table 1's two brakes and the ambiguity decisions;
- :mod:`~brakelib.model.friction`: the friction law, eqs. (5), (9), (10), (22);
- :mod:`~brakelib.model.equations`: the equations of motion, eqs. (1)-(4), compiled;
- :mod:`~brakelib.model.stability`: modal analysis, eqs. (6)-(8), (11)-(14);
- :mod:`~brakelib.model.limit_cycle`: the limit-cycle amplitude, eqs. (15), (20);
- :mod:`~brakelib.model.criteria`: the chaos criteria, eqs. (18), (19), (21);
- :mod:`~brakelib.model.compiled`: the brake's disk-cached kernels for the toolkit.

The equations-of-motion API is re-exported here, so ``brakelib.model.simulate`` and
``brakelib.model.rhs`` read as they did.
"""
from brakelib.model.equations import (NSTATE, STATE_NAMES, Equilibrium, Linearisation, Simulation, blowup_limit,
                                      brake_system, contact_force, default_dt, equilibrium, first_order_matrix,
                                      friction_coefficient, initial_state, jac, linearise, natural_period, pack,
                                      rhs, simulate, sliding_ratio, stick_rate)
from brakelib.model.params import FIELDS, Params, PressureModel
from brakelib.model import compiled  # noqa: E402,F401  (registers the brake's cached kernels)

__all__ = ["NSTATE", "STATE_NAMES", "Equilibrium", "Linearisation", "Simulation", "blowup_limit", "brake_system",
           "contact_force", "default_dt", "equilibrium", "first_order_matrix", "friction_coefficient",
           "initial_state", "jac", "linearise", "natural_period", "pack", "rhs", "simulate", "sliding_ratio",
           "stick_rate", "FIELDS", "Params", "PressureModel"]
