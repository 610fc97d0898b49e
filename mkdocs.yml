# The documentation site: `make docs` builds it into site/ (warnings are errors; .ci/run builds it).
site_name: eild-lmp
site_description: Heterogeneous bonded-particle fracture tests on LAMMPS with simulated acoustic emission
repo_url: https://github.com/eild-lmp/eild-lmp
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - Tutorial (from Python): tutorial.ipynb
  - Scene reference: scene.md
  - Architecture: architecture.md
  - EILD from an image: eild.md
  - Bond laws: bond_laws.md
  - Acoustic emission: ae.md
  - The paper's study: study.md
  - Laboratory tests and calibration: labtests.md
  - Reproducibility: reproducibility.md
  - Robustness: robustness.md
  - Performance: performance.md
  - API reference: api.md
plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
markdown_extensions:
  - tables
  - toc:
      permalink: true
