# Conda environment for cluster users who run snakemake --use-conda.
# It mirrors pyproject.toml's pinned dependencies; locally the rules run in .venv/.
name: pbd
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - pyyaml==6.0.4
      - jsonschema==4.26.0
      - trimesh==5.2.4
      - manifold3d==3.5.4
      - rtree==1.4.1
      - networkx==3.6.1
      - python-fcl==0.7.0.11
      - pybullet==3.2.7
      - pin==4.1.0
      - ompl==2.0.1
      - example-robot-data==6.0.0
      - mcap==1.6.0
      - mcap-ros2-support==0.6.0
      - zstandard==0.26.0
      - scikit-learn==1.9.1
      - threadpoolctl==3.8.0
      - gmr==2.0.3
      - pandas==3.1.2
      - matplotlib==3.11.2
      - pillow==13.0.0
      - tqdm==4.70.1
      - snakemake==9.27.1
