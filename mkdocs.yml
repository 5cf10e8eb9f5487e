# The documentation site: `mkdocs build` (into site/) or `mkdocs serve`; needs the docs extra.
site_name: photoporo
site_description: Photoporomechanics of fluid injection into cohesive granular packs
repo_url: https://github.com/photoporo/photoporo
docs_dir: docs
site_dir: site
exclude_docs: |
  api_pages.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - docs/api_pages.py          # one API reference page per module, from the docstrings
plugins:
  - search
  - mkdocs-jupyter:            # the example notebooks, executed in the build: pages show figures
      # (outputs cached in .cache/mkdocs-jupyter, keyed by the notebook; not committed).
      # PHOTOPORO_DOCS_EXECUTE=false builds without running them (the fast link check).
      execute: !ENV [PHOTOPORO_DOCS_EXECUTE, true]
      allow_errors: false
      include_source: true
      include: ["*.ipynb"]
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_options:
              warnings: false  # the docstrings group parameters ("x_px, y_px: ...")
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
validation:                    # with --strict, a broken link or anchor fails the build
  omitted_files: info            # the API pages are reached from api/index.md, not the nav
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
nav:
  - Home: index.md
  - Guides:
      - Experiment analysis: experiment.md
      - Phase diagrams: phase_diagram.md
      - Parameter sweeps: sweeps.md
      - Fitting a measured trace: fitting.md
      - Finite strain: finite_strain.md
      - The plane model: plane_model.md
      - Design and numerical method: design.md
      - Performance: performance.md
  - Verification:
      - Exact-solution tests: verification.md
      - Derivations: verification_exact.md
      - Reproduction of the paper: reproduction.md
  - Notebooks:
      - A tour of the model: notebooks/model_tour.ipynb
      - A synthetic experiment beside the model: notebooks/experiment_vs_model.ipynb
  - API reference: api/index.md
