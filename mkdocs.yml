# The fma docs site: make docs (serve on 127.0.0.1:8000), make docs-build (strict, into out/site)
site_name: fma — a simulated Flying Machine Arena on ROS 2 Jazzy
site_description: M. W. Mueller's quadrocopter thesis as ROS 2 nodes in a MuJoCo arena
docs_dir: docs
site_dir: out/site
strict: true
exclude_docs: |
  requirements.txt
  gen_pages.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - search.highlight
    - content.code.copy
  palette:
    primary: indigo
plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src/fma_msgs_py, src/fma_sim, src/fma_estimator, src/fma_planner, src/fma_failsafe]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.highlight
  - pymdownx.inlinehilite
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Running nodes and launch files: running.md
  - Fleets: fleet.md
  - Lockstep sim time: lockstep.md
  - ROS 2 integration: ros.md
  - Architecture: architecture.md
  - The simulated arena: arena.md
  - A realistic arena (profiles): realism.md
  - Seeing the arena (Foxglove): viz.md
  - Bags, scenarios and faults: bags-and-faults.md
  - Hardening: hardening.md
  - Experiment campaigns: campaigns.md
  - Thesis papers:
      - papers/index.md
      - P1 motion primitives and catching: papers/p1-primitives-and-catching.md
      - P2 interception MPC: papers/p2-interception-mpc.md
      - P3 relaxed hover: papers/p3-relaxed-hover.md
      - P4 blind hover: papers/p4-blind-hover.md
      - P5 attitude filters: papers/p5-attitude-filters.md
      - P6 UWB estimation: papers/p6-uwb.md
  - Reference:
      - Nodes and parameters: reference/nodes.md
      - Topics and QoS: reference/topics.md
      - The fma command: reference/cli.md
      - API:
          - api/index.md
          - api/msgs.md
          - api/primitives.md
          - api/catcher.md
          - api/mpc.md
          - api/control.md
          - api/relaxed-hover.md
          - api/blind-hover.md
          - api/attitude.md
          - api/uwb.md
          - api/sim.md
          - api/launch.md
  - Performance and benchmarks: performance.md
  - "The node graph: CPU, real time, lost messages": node-graph-performance.md
  - Tests: tests.md
