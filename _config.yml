# Jupyter Book configuration.  Notebooks are NOT executed by jupyter-book:
# `make book` runs them with papermill into _build/executed and builds from a copy
# of the sources staged in _build/src (tools/stage_book.py), so the clone stays
# clean; `make test` re-runs the committed notebooks with nbval.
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

bibtex_bibfiles:
  - book/references.bib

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
    - sphinx.ext.autodoc
    - sphinx.ext.autosummary
    - sphinx.ext.napoleon
  local_extensions:
    # works around duplicated sphinx-thebe <script> (JS error on every page)
    dedupe_scripts: tools/sphinx_ext
    # equations labelled eqN carry the paper's number N
    paper_equations: tools/sphinx_ext
    # docstrings write |x| for absolute values: not RST substitutions
    plain_docstrings: tools/sphinx_ext
    # {result}`key` and the results-table: the registry's values (brakelib.book.results)
    results: tools/sphinx_ext
    # BokehJS from the installed bokeh, for the interactive figures (brakelib.book.interactive)
    bokeh_offline: tools/sphinx_ext
  config:
    # docstrings name types and short module paths in prose; their cross-references
    # are not checked (every other reference is, under -n)
    nitpick_ignore_regex:
      - ["py:.*", ".*"]
    bibtex_default_style: plain
    math_numfig: false
    math_eqref_format: "({number})"
    autodoc_member_order: bysource
    autodoc_typehints: none
    autosummary_generate: false
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_rtype: false
    nb_merge_streams: true
    # render IPython.display.Markdown outputs as MyST (GFM tables, $math$),
    # not plain CommonMark
    nb_render_markdown_format: myst
    html_show_copyright: false
    suppress_warnings:
      - mystnb.unknown_mime_type
