"""The validation of the solver: both solvers on one grid, scored, reported.

Bottom up, each layer importing only those below it (``tests/test_layout.py``):

- ``gridding``, ``surface``, ``metrics``, ``vocabulary``: what every package stands on: an SPH
  run on the shared grid (``sph.grid``), free surfaces and fronts from gridded fields, the
  reference solutions and norms, the words of each metric kind;
- ``foam/``: the OpenFOAM twin: run a case, sample it on the grid (``python -m validation.foam``);
- ``benchmarks/``: what is particular to one benchmark: its quantities, studies, figures, tables;
- ``scoring/``: every metric of every run, the summary and its baseline, the verdict;
- ``report/``: the figures, the pages and the PDF (its palette and table builder are the
  benchmarks' too).

``reference_data/`` holds the published data with their provenance, ``baselines/`` the
committed summaries.
"""
