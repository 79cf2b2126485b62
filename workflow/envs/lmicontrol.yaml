# Conda environment for `snakemake --sdm conda`; the default set-up (README) uses
# a virtualenv with the exact pins of requirements.lock instead.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - cvxpy==1.9.3
      - clarabel==0.11.1
      - scs==3.3.2
      - control==0.10.2
      - slycot==0.7.1
      - matplotlib==3.11.2
      - pyyaml==6.0.4
      - jsonschema==4.26.0
      - threadpoolctl==3.8.0
