# The documentation site: `make docs` (tools/docs.py adds the experiment pages under nav and builds with --strict).
site_name: discrete-curvature
site_description: Discrete Gaussian- and mean-curvature schemes for triangle meshes (Xu & Xu)
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_signature_annotations: false
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_if_no_docstring: true
nav:
  - Home: index.md
  - Quick start: quickstart.md
  - Library guide: library.md
  - Command line: cli.md
  - Compare your own scheme: own-scheme.md
  # experiments: generated
  - Speed: speed.md
  - Reproducibility: reproducibility.md
  - Architecture: architecture.md
  - API reference: api.md
  - Changelog: changelog.md
  - Citing: citing.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
