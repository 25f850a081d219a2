"""Studies of the brake built from the model and the generic dynamics: maps over two
brake parameters, and statistical studies of one brake under part-to-part scatter and
over an operating matrix: how often it squeals, which parameters matter, and how much
a design change must be to keep squeal rare.

- :mod:`~brakelib.studies.maps`: lambda_1 and period maps over two brake parameters,
  and the simulated chaos onsets read off them (Figure 11);
- :mod:`~brakelib.studies.verdict`: the motion at a point read from its spectrum and
  its section, and one statement per brake reconciling it with the criteria;
- :mod:`~brakelib.studies.contact`: the paper's bilateral contact against one that can open;
- :mod:`~brakelib.studies.scatter`: the scatter description (TOML), validation and
  sampling (scrambled Sobol QMC or Monte Carlo, Gaussian copula for correlations);
- :mod:`~brakelib.studies.occurrence`: occurrence estimates with Wilson intervals and
  their convergence;
- :mod:`~brakelib.studies.linear`: the closed-form outcomes vectorised over samples
  (eigenvalues of the linearisation, eqs. 19 and 21);
- :mod:`~brakelib.studies.sensitivity`: Sobol indices of the smooth outputs;
- :mod:`~brakelib.studies.robust`: robust suppression (the change of a parameter's
  mean that makes instability rare at 95% confidence);
- :mod:`~brakelib.studies.chaos`: the chaos outcome (lambda_1) in chunks, streamed to a
  resumable store;
- :mod:`~brakelib.studies.propensity`: the whole study, as ``brakelib propensity`` runs it;
- :mod:`~brakelib.studies.brake_analysis`: the book's analyses of one brake, computed
  (``brakelib report`` renders them).
"""
