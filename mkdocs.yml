site_name: ftgym
site_description: Minimum-time control with a known optimum - the floating-time solver, Gymnasium environments and baselines
docs_dir: docs
site_dir: site
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Getting started: index.md
  - The method: method.md
  - The solver: solver.md
  - Environments:
      - Overview: environments.md
      - SlidingMass-v0: envs/sliding-mass.md
      - TwoLinkLine-v0: envs/two-link-line.md
      - Brachistochrone-v0: envs/brachistochrone.md
      - RobotPath-v0: envs/robot-path.md
  - Training: training.md
  - The evaluation protocol: protocol.md
  - Results: results.md
  - Experiment log: experiment-log.md
  - Implementation notes: method-notes.md
  - API reference: api.md
  - Code layout: layout.md
# results/ is linked in as docs/data for its figures; its Markdown and data files are not pages
exclude_docs: |
  /data/**
  !/data/**/*.png
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            show_source: false
            docstring_style: sphinx
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
