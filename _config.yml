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
  - "**/.ipynb_checkpoints"
  - ".pytest_cache/**"
  - ".ruff_cache/**"
  - ".git/**"
  - "tests/**"
  - "benchmarks/**"
  - "README.md"

execute:
  # "cache" would not notice a change inside graspnb.
  execute_notebooks: force
  timeout: 300
  allow_errors: false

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
  local_extensions:
    offline_mathjax: _ext
  config:
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    # Markdown outputs (tables with math) are rendered as MyST, not bare CommonMark.
    nb_render_markdown_format: myst
    html_show_sourcelink: false
    myst_heading_anchors: 3
    numfig: true
    html_theme_options:
      navigation_with_keys: false
