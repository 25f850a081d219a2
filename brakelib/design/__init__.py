"""Design tools built on the criteria: :mod:`~brakelib.design.suppression` (Table 2:
the parameter changes that lift mu_crit above a target)."""
