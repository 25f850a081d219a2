# Table of contents.  Chapter order = execution order of `make book`
# (tools/run_notebooks.py).  Entries whose file does not exist yet are
# skipped with a warning by tools/booktoc.py, so the book builds meanwhile.
format: jb-book
root: book/intro
chapters:
  - file: book/model
  - file: book/criteria
  - file: book/fundamental
  - file: book/real_brake
  - file: book/contact
  - file: book/bifurcation_analysis
  - file: book/suppression
  - file: book/propensity
  - file: book/report
  - file: book/api
  - file: book/references
