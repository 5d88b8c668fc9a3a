# Jupyter Book 1 configuration. Built from the repository root:
#   jupyter-book build . --toc book/_toc.yml --config book/_config.yml
title: Learning to Balance
author: The Learning to Balance authors
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - .venv
  - .venv/**
  - _build
  - _build/**
  - "**.ipynb_checkpoints"
  - tests
  - benchmarks
  - README.md

execute:
  execute_notebooks: force
  timeout: 300
  allow_errors: false
  stderr_output: remove-warn

parse:
  myst_enable_extensions:
    - colon_fence
    - dollarmath
    - amsmath
    - deflist

html:
  use_repository_button: false
  home_page_in_navbar: true

sphinx:
  config:
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
