site_name: roska
site_description: Reward-policy co-evolution for language-instructed robot skill acquisition, in PyTorch
repo_name: roska
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Usage and configuration: usage.md
  - Tasks and your own task: tasks.md
  - The run directory, play and export: run-directory.md
  - Reliability and the security model: reliability.md
  - Performance: performance.md
  - The CPU study: study.md
  - "The pre-registered study (cpu2)": study-cpu2.md
  - Development: development.md
  - API reference: api.md
# docs/results links to the committed results/: only its figures and pre-registrations belong
# to the site
exclude_docs: |
  results/**
  !results/**/*.png
  !results/**/PREREGISTRATION.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
