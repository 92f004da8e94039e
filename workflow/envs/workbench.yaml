# Used only with --use-conda; the default set-up is the project's .venv
# (scripts/setup.sh), which installs the same packages from pyproject.toml.
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - numpy>=1.26
  - numba>=0.59
  - xarray>=2024.1
  - netcdf4>=1.6
  - matplotlib>=3.8
  - pyyaml>=6
  - jsonschema>=4.20
  - meshio>=5.3
  - pip
  - pip:
      - foamlib>=0.9
      - -e ../..
