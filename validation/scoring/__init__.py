"""Every metric of every run scored, the run's summary against its baseline, the verdict.

- ``compare``: a benchmark's metrics for every run of both solvers (the metric kinds'
  registry), the discretisation error and observed order, the reference's spread and
  published peers (the workflow's ``metrics.json``);
- ``baseline``: the run's ``summary.json`` and its diff against
  ``validation/baselines/<profile>.json`` (``python -m validation.scoring.baseline``);
- ``verdict``: what the report says first, read from the summary alone;
- ``versions``: the commit and the versions that made the results.
"""
