site_name: skinrender
site_description: Offline rendering of skeletal animation in Python
docs_dir: docs
site_dir: site
# Drafts are notes on their way into the pages, not pages.
exclude_docs: |
  drafts/
theme:
  name: material
  font: false            # no web fonts: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: teal
      accent: deep orange
plugins:
  - search
  - offline              # the built site works opened from disk (file://)
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null       # the docstrings are prose, with :: examples
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - tables
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Commands:
      - walk: commands/walk.md
      - play: commands/play.md
      - pose: commands/pose.md
      - export: commands/export.md
      - info: commands/info.md
      - compare: commands/compare.md
      - batch: batch.md
      - Outputs at URLs, shards, Ray without a shared disk: storage.md
      - build-assets: commands/build-assets.md
  - Pictures:
      - Colours, floor, light, smooth edges: looks.md
      - Skinning methods and diagnostic views: views.md
  - Datasets:
      - Depth, masks, joints, flow, normals, parts: datasets.md
      - The COCO keypoint file: formats/coco.md
  - Motion from another file: motion.md
  - Scenes:
      - Several characters in one shot: scenes.md
      - Cameras and crowds: scene-cameras-and-crowds.md
  - Models:
      - The bundled models: models.md
      - "People: --model human": people.md
      - The model folder: formats/folder.md
      - glTF: formats/gltf.md
      - BVH motion capture: formats/bvh.md
      - SMPL bodies and AMASS motions: formats/smpl.md
  - Python:
      - The Python API: python.md
      - API reference: reference.md
  - Errors and guarantees: errors.md
  - Speed: speed.md
  - How it works: how-it-works.md
  - Development: development.md
# A link to a heading that is not there fails the strict build too.
validation:
  anchors: warn
