# Environment for `snakemake --sdm conda` (ignored otherwise). granet itself must be installed
# into it from the repository: `pip install -e .` (see README).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - numpy>=1.26
  - numba>=0.60
  - networkx>=3.2
  - xarray>=2024.1
  - netcdf4>=1.6
  - matplotlib>=3.8
  - pyyaml>=6
  - tqdm>=4.66
  - gudhi>=3.10
