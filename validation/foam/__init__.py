"""The OpenFOAM twins of the benchmarks: run a case, sample it onto the shared grid.

- ``run``: copy ``foam_cases/<name>/``, set its ``system/caseParameters``, run its ``Allrun``,
  record the run (``foam_run.json``);
- ``read``: sample a finished case on the grid (OpenFOAM's own ``postProcess``), its water
  volume, the surge front and column height of any gridded Dataset;
- ``cli``: ``python -m validation.foam run|sample ...``, the workflow's two OpenFOAM rules.
"""
