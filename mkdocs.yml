site_name: EMG teleoperation of non-anthropomorphic robot hands
site_description: EMG-driven teleoperation of robot hands through a continuous teleoperation subspace, as zenoh services
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
hooks:
  - docs/hooks/services_and_keys.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Using it:
      - Services in detail: services.md
      - Several machines: deployment.md
      - The live view: foxglove.md
      - Real hardware: hardware.md
      - Recordings: recordings.md
  - Science:
      - Real recordings measured: real_recordings.md
      - Methods: methods.md
      - Offline evaluation: evaluation.md
      - The study: study.md
      - Performance: performance.md
  - Architecture:
      - How it fits: architecture.md
      - Where to add: extending.md
