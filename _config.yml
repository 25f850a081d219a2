# Jupyter Book configuration.  Notebooks are NOT executed by jupyter-book:
# `make book` runs them with papermill (in place, outputs committed) and
# `make test` re-runs them with nbval; the book is built from the stored outputs.
title: "Prediction and suppression of chaotic instability in brake squeal — an executable reproduction"
author: "brakelib contributors"
copyright: "2025"
only_build_toc_files: true

exclude_patterns:
  - _build
  - .venv
  - benchmarks
  - tests
  - tools
  - results
  - .ci
  - README.md
  - "**/.ipynb_checkpoints"

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  # Offline MathJax 3: copies tex-chtml.js (+ fonts) into _static/mathjax and
  # points mathjax_path at it, so the built book needs no CDN.
  extra_extensions:
    - sphinx-mathjax-offline
  local_extensions:
    # works around duplicated sphinx-thebe <script> (JS error on every page)
    dedupe_scripts: tools/sphinx_ext
  config:
    nb_merge_streams: true
    # render IPython.display.Markdown outputs as MyST (GFM tables, $math$),
    # not plain CommonMark
    nb_render_markdown_format: myst
    html_show_copyright: false
    suppress_warnings:
      - mystnb.unknown_mime_type
