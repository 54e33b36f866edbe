# Table of contents: https://jupyterbook.org/en/stable/structure/toc.html
# Chapters are numbered, so book figures read "Figure 2.1" and never clash with
# the paper's "Fig. 2"; the reference pages at the end are not numbered. The notation page is
# one of them: numbered after the introduction, it would renumber every chapter that the text
# names ("chapter 4"), and a symbol table is looked up, not read in order.
format: jb-book
root: book/index
parts:
  - caption: Chapters
    numbered: true
    chapters:
      - file: book/01_introduction
      - file: book/02_contact_model
      - file: book/03_grasp_stiffness
      - file: book/04_stability
      - file: book/05_dynamic_check
      - file: book/06_tip_radius
      - file: book/07_general_claims
      - file: book/08_contacts_that_stick
      - file: book/09_collision_check
      - file: book/10_beyond_the_plane
      - file: book/11_designing_a_grasp
      - file: book/conclusions
  - caption: Appendix
    numbered: true
    chapters:
      - file: book/appendix_numerics
  - caption: Reference
    chapters:
      - file: book/manual
      - file: book/notation
      - file: book/api
        sections:
          - file: book/api_model
          - file: book/api_model_objects
          - file: book/api_dynamics
          - file: book/api_studies
          - file: book/api_studies_space
          - file: book/api_studies_design
          - file: book/api_grasp_file
          - file: book/api_plotting
      - file: book/bibliography
