# Table of contents: https://jupyterbook.org/en/stable/structure/toc.html
format: jb-book
root: book/index
chapters:
  - file: book/01_introduction
  - file: book/02_contact_model
  - file: book/03_grasp_stiffness
  - file: book/04_stability
  - file: book/05_dynamic_check
