# Jupyter Book 1 configuration. Built from the repository root:
#   jupyter-book build . --toc book/_toc.yml --config book/_config.yml
# (make book runs it through book/build.py, which reads the chapters in parallel)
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
  - workspace
  - workspace/**
  - "**.ipynb_checkpoints"
  - tests
  - benchmarks
  - README.md

execute:
  execute_notebooks: force
  timeout: 600
  allow_errors: false
  show_tb: true  # a failing cell's traceback, or a dead kernel's report, in the build's output
  stderr_output: remove-warn

parse:
  myst_enable_extensions:
    - colon_fence
    - dollarmath
    - amsmath
    - deflist

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  home_page_in_navbar: true

sphinx:
  # book/_ext, relative to this file: chapters read in parallel, dead kernels reported, offline
  # JavaScript, solution toggles, student downloads, an author-year bibliography, GIFs as files
  local_extensions:
    parallel_reading: _ext
    execution: _ext
    offline_assets: _ext
    solutions: _ext
    student_downloads: _ext
    citations: _ext
    image_files: _ext
  config:
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
    bibtex_reference_style: author_year
    bibtex_default_style: author_year  # the reference list's labels too (book/_ext/citations.py)
    # Served from the site itself (fetched by `make setup` into book/_static/offline, with their
    # licences): a reader offline sees rendered math and working widgets. Paths are relative to
    # _static. Not a `_static` folder at the repository root: Jupyter Book would add every .js
    # and .css file in it to every page.
    html_static_path: [book/_static]
    mathjax_path: offline/mathjax/tex-mml-chtml.js
    # code, outputs and widgets that fit the column, widgets in dark mode (see the file)
    html_css_files: [course.css]
    # search results whose snippets read as text, not TeX; named sliders, scrollable tables
    # the keyboard reaches, animations with Pause and Replay (see each file)
    html_js_files: [search_snippets.js, course.js]
    # the theme's page less the Font Awesome script (see the file)
    templates_path: [book/_templates]
    nb_ipywidgets_js:
      offline/html-manager/embed.js: {}
    # the theme's first-visit mode; without it the theme logs "Got invalid theme mode"
    html_context:
      default_mode: auto
    # Jupyter Book's theme options, and an empty header: pydata-sphinx-theme 0.17 (which
    # sphinx-book-theme 1.3 pins) renders a header of its own with a second search field and
    # second, hidden sidebar toggles; both themes bind their click handlers to the first
    # .primary-toggle and .secondary-toggle of the page, the hidden ones, so the visible toggles
    # did nothing (pydata-sphinx-theme issue 2451). With no header items the header is not drawn.
    html_theme_options:
      search_bar_text: Search this book...
      home_page_in_toc: true
      use_repository_button: false
      use_edit_page_button: false
      use_issues_button: false
      navbar_start: []
      navbar_center: []
      navbar_end: []
      navbar_persistent: []
