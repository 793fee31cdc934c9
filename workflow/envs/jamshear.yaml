# Software of every pipeline rule (used with --software-deployment-method conda).
# jamshear itself is installed from this checkout (pip install -e .).
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - numpy>=1.26
  - numba>=0.59
  - h5py>=3.10
  - xarray>=2024.1
  - h5netcdf>=1.3
  - pandas>=2.1
  - matplotlib>=3.8
  - scipy>=1.11
  - pyyaml>=6
  - jsonschema>=4
  - pip
  - pip:
      - -e ../..
