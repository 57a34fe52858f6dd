site_name: moro
site_description: Kinematics and dynamics of serial robot manipulators, symbolic (SymPy) and numeric (Pinocchio).
docs_dir: docs
strict: true

theme:
  name: material
  font: false  # the system fonts: the site needs no font service, online or offline
  features:
    - navigation.tabs
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      primary: indigo
      toggle:
        icon: material/brightness-4
        name: Light mode

exclude_docs: |
  javascripts/vendor/mathjax/README.md
  griffe_sphinx_roles.py

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  - javascripts/vendor/mathjax/tex-svg.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/griffe_sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting Started:
      - Installation: getting-started/installation.md
      - Quick Start: getting-started/quick-start.md
  - User Guide:
      - Robot Modeling: user-guide/robot-modeling.md
      - Transformations: user-guide/transformations.md
      - Forward Kinematics: user-guide/forward-kinematics.md
      - Jacobians: user-guide/jacobians.md
      - Inverse Kinematics: user-guide/inverse-kinematics.md
      - Dynamics: user-guide/dynamics.md
      - Visualization: user-guide/visualization.md
      - URDF Import and Export: user-guide/urdf.md
      - MuJoCo (MJCF) Export: user-guide/mjcf.md
      - Pinocchio Backend and Batches: user-guide/numeric-backend.md
      - Scaling Out: user-guide/scaling-out.md
      - Code Generation: user-guide/code-generation.md
      - Command Line: user-guide/command-line.md
  - Examples:
      - Planar 2R Manipulator: examples/planar-2r.md
      - Anthropomorphic RRR Arm: examples/anthropomorphic-rrr.md
      - Puma 560 Dynamics: examples/puma560-dynamics.md
      - Puma 560 Identification: examples/puma560-identification.md
      - UR5 Inverse Kinematics: examples/ur5-inverse-kinematics.md
      - URDF Round Trip: examples/urdf-round-trip.md
      - Panda in meshcat: examples/panda-meshcat.md
  - Theory:
      - Denavit-Hartenberg Conventions: theory/dh-conventions.md
      - Forward Kinematics: theory/forward-kinematics.md
      - Differential Kinematics: theory/differential-kinematics.md
      - Dynamics: theory/dynamics.md
  - Architecture: architecture.md
  - API Reference:
      - Overview: api/index.md
      - moro: api/moro.md
      - moro.core: api/core.md
      - moro.abc: api/abc.md
      - moro.transformations: api/transformations.md
      - moro.util: api/util.md
      - moro.numeric: api/numeric.md
      - moro.chain: api/chain.md
      - moro.differential_kinematics: api/differential_kinematics.md
      - moro.inverse_kinematics: api/inverse_kinematics.md
      - moro.trajectory: api/trajectory.md
      - moro.dynamics: api/dynamics.md
      - moro.workspace: api/workspace.md
      - moro.robots: api/robots.md
      - moro.urdf: api/urdf.md
      - moro.codegen: api/codegen.md
      - moro.visualization: api/visualization.md
      - moro.cli: api/cli.md
      - moro.errors: api/errors.md
