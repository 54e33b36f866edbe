# Jupyter Book 1 configuration: https://jupyterbook.org/en/stable/customize/config.html
title: "Contact geometry and grasp stability: an executable companion"
author: the graspnb team
copyright: "2026"
only_build_toc_files: true
# only_build_toc_files does not skip hidden folders, so list them.
exclude_patterns:
  - ".venv"
  - ".venv/**"
  - "_build/**"
  - ".chapters/**"
  - "**/.ipynb_checkpoints"
  - ".pytest_cache/**"
  - ".ruff_cache/**"
  - ".git/**"
  - "tests/**"
  - "benchmarks/**"
  - "README.md"
  - "LICENSE"

execute:
  # A plain `jupyter-book build .` runs every chapter: jupyter-book's own cache
  # would not notice a change inside graspnb. `make book` and `make test` turn this
  # to "cache", with a cache named after a checksum of the package, the examples,
  # _ext and the lock (the Makefile's STATE), and start Sphinx without its saved
  # environment (--all), so no page is ever served from an earlier state of the code.
  execute_notebooks: force
  timeout: 300
  allow_errors: false

# The bibliography (sphinxcontrib-bibtex), built offline from this file.
bibtex_bibfiles:
  - book/references.bib
bibtex_reference_style: author_year

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  extra_extensions:
    - sphinx.ext.autodoc
    - numpydoc
  local_extensions:
    offline_mathjax: _ext
    paper_equations: _ext
    api_aliases: _ext
    figure_alt: _ext
    quiet_console: _ext
    appendix_letters: _ext
    source_archive: _ext
    lean_static: _ext
  config:
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    # Consecutive prints of a cell come out in one output box.
    nb_merge_streams: true
    # Markdown outputs (tables with math) are rendered as MyST, not bare CommonMark.
    nb_render_markdown_format: myst
    html_show_sourcelink: false
    # A figure drawn at twice its shown size (width from its output) stays an image, not a link
    # to its file.
    html_scaled_image_link: false
    myst_heading_anchors: 3
    # Book figures and tables are numbered by chapter ("Figure 2.1"), so they never
    # read like the paper's "Fig. 2"; the paper's equations keep its numbers (1)-(9)
    # through _ext/paper_equations.py.
    numfig: true
    # The numbered part "Appendix" of _toc.yml, lettered A, B, ... (_ext/appendix_letters.py).
    appendices:
      - book/appendix_numerics
    numfig_secnum_depth: 1
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
      section: "Section %s"
    math_numfig: true
    math_eqref_format: "({number})"
    bibtex_default_style: alpha
    # The API page (book/api.md): numpydoc docstrings through numpydoc, types as text.
    autodoc_member_order: bysource
    autodoc_typehints: none
    autodoc_default_options:
      members: true
    numpydoc_show_class_members: false
    numpydoc_class_members_toctree: false
    numpydoc_xref_param_type: false
    html_theme_options:
      navigation_with_keys: false
