site_name: footstep-ltl
site_description: LTL specifications encoded into a mixed-integer footstep planner, cross-checked and benchmarked
docs_dir: docs
theme:
  name: readthedocs
# warnings (a broken link, a missing page or anchor, a stale API reference) fail the build
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
# docs/results links to the repository's results/: only its figures belong to the site
exclude_docs: |
  results/**/*.csv
  results/**/*.md
  results/**/*.pdf
  results/**/*.json
  results/**/*.parquet
  results/archive/
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: false
            members_order: source
            filters: ["!^_"]
nav:
  - Home: index.md
  - Solving a scenario: solving.md
  - Semantics and formulas: semantics.md
  - Scenarios and missions: scenarios.md
  - Model, formulations, encodings: model.md
  - Verification and agreement: verification.md
  - Cross-checks: cross-checks.md
  - Benchmarks:
      - benchmarks.md
      - reference/columns.md
  - The encoding study: encoding-study.md
  - Performance: performance.md
  - Extensions: extensions.md
  - Running on a cluster: cluster.md
  - Python API:
      - api.md
      - reference/dataframes.md
      - reference/api.md
      - reference/agreement.md
      - reference/portfolio.md
      - reference/tolerances.md
      - reference/scenario.md
      - reference/formula.md
      - reference/patterns.md
  - Adding a variant: adding-a-variant.md
  - Solver settings: solver-settings.md
  - Development: development.md
