# The documentation site: `mkdocs serve`, or `mkdocs build --strict` (tests/test_docs.py
# builds it offline into a temporary folder). The pages are docs/*.md; README.md is the
# front door on GitHub and links to them.
site_name: robosim
site_description: Robots as parametric, inheritable frame programs, compiled to URDF
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  font: false  # no web fonts: the site reads offline
  features:
    - navigation.sections
    - content.code.copy

markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences  # fenced blocks inside list items

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Commands:
      - compile: commands/compile.md
      - check: commands/check.md
      - show: commands/show.md
      - fk: commands/fk.md
      - joints: commands/joints.md
      - robots: commands/robots.md
      - dyn: commands/dyn.md
      - ik: commands/ik.md
      - path: commands/path.md
      - sim: commands/sim.md
      - workspace: commands/workspace.md
      - export: commands/export.md
      - render: commands/render.md
      - view: commands/view.md
      - import: commands/import.md
      - demo: commands/demo.md
  - Reference:
      - The frame language: language.md
      - Robots, joint values and meshes: sources.md
      - Diagnostics: diagnostics.md
  - Design: design.md
  - Speed: speed.md
