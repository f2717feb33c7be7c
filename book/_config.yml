# Jupyter Book 1 configuration (Sphinx underneath). Built by `make book`, with warnings as
# errors; it must build offline: nothing here may point at a web resource.
title: "A Wave Finite Element Analysis of the Passive Cochlea — a reproducible edition"
author: "The cochlea-wfe contributors"
copyright: ""    # no copyright line in the footer
logo: ""

exclude_patterns: [_build, _ext, Thumbs.db, .DS_Store, "**.ipynb_checkpoints", "**/__pycache__"]
only_build_toc_files: true

execute:
  # `make book` (tools/build_book.py) executes the chapters that MyST-NB's cache
  # (book/_build/.jupyter_cache) lacks, two at a time, before Sphinx runs; Sphinx takes the
  # outputs from there. A plain `jupyter-book build book` executes what the cache lacks,
  # one at a time, and does not know when the package changed (the build script does).
  execute_notebooks: cache
  timeout: 600               # seconds per cell
  run_in_temp: false         # cells run with cwd = book/
  allow_errors: false
  show_tb: true              # a failing cell prints its traceback in the build log
  stderr_output: show

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
  myst_url_schemes: [mailto, http, https]

bibtex_bibfiles:
  - references.bib

html:
  favicon: ""
  use_edit_page_button: false
  use_repository_button: false
  use_issues_button: false
  use_multitoc_numbering: true
  extra_footer: ""
  home_page_in_navbar: true
  comments:
    hypothesis: false
    utterances: false
  baseurl: ""
  announcement: ""

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
  deepnote_url: ""

repository:
  url: ""
  path_to_book: ""
  branch: ""

sphinx:
  local_extensions:
    ipynb_download: _ext       # puts book/_ext on sys.path (the extension is listed below)
    paper_role: _ext           # the {paper} role (book/_ext/paper_role.py)
    bib_style: _ext            # the bibliography's author-year labels (book/_ext/bib_style.py)
  config:
    # The complete extension list. It replaces Jupyter Book's default list in order to leave
    # out sphinx_thebe (it writes the web URL of the thebe library and a Binder config into
    # every page) and sphinx.ext.intersphinx (fetches inventories from the web).
    # sphinx_comments stays: Jupyter Book always sets its config; it adds nothing while
    # both comment services are off.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - sphinx_comments
      - myst_nb
      - jupyter_book
      - sphinx_external_toc
      - sphinx_design
      - sphinx_book_theme
      - sphinx.ext.autodoc         # the API chapter
      - sphinx.ext.autosummary     # the API pages' tables of members
      - sphinx.ext.napoleon        # numpy-style docstrings
      - bib_style                  # book/_ext: registers the "authoryear" pybtex style
      - sphinxcontrib.bibtex       # references.bib
      - sphinx-mathjax-offline     # MathJax 3 from the package, copied to _static/mathjax/
      - ipynb_download             # book/_ext: the executed .ipynb next to the .md download
      - paper_role                 # book/_ext: {paper}`...`, the paper's numbers, marked
    # the page contents list sections (one per module on the API page), not every
    # function and class: hundreds of entries cost the API page seconds to build
    toc_object_entries: false
    # Every cross-reference must resolve (the build treats warnings as errors). The only
    # targets let through are the words of numpy-style type lines, which Sphinx links as if
    # they were classes: the type words themselves, array shapes ("ndarray (nx, n_face)"),
    # the values of a choice ({"fe", "wfe"}, {2, 1}) and the few standard-library and
    # matplotlib classes, which have no target offline (no intersphinx).
    nitpicky: true
    nitpick_ignore_regex:
      - [py:class, 'ndarray|array_like|optional|sequence|iterable|callable|shape']
      - [py:class, '(\d+ )?([a-z]{1,2}|[A-Z])(_[a-z0-9]+)*( \+ (\d+|q))?|\d+( \+ q)?']
      - [py:class, '\{?(\d+|"[^"]*")\}?']
      - [py:class, 'concurrent\.futures\.Executor|os\.PathLike|matplotlib\.figure\.Figure']
      - [py:class, 'matplotlib\.animation\.FuncAnimation|matplotlib\.artist\.Artist']
    # Figures and tables numbered across the whole book (no chapter prefix), so that the
    # numbers can match the paper's "Fig. 1" ... "Fig. 7" and "Table 1".
    numfig: true
    numfig_secnum_depth: 0
    numfig_format:
      figure: "Fig. %s"
      table: "Table %s"
      code-block: "Listing %s"
      section: "Section %s"
    math_numfig: true
    # API chapter: numpy-style docstrings only; autosummary tables only (no stub pages).
    autosummary_generate: false
    autodoc_member_order: bysource
    # types from the docstrings' Parameters sections, not the annotations (which would
    # repeat them, at a fifth of the API page's build time)
    autodoc_typehints: none
    autodoc_default_options:
      members: true
      show-inheritance: true
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_rtype: false
    # Citations: author-year, as in the paper, and the list labelled the same way
    # (book/_ext/bib_style.py)
    bibtex_reference_style: author_year
    bibtex_default_style: authoryear
    # Markdown that a cell displays (IPython.display.Markdown) is parsed as MyST, with its
    # tables, not as plain CommonMark (which has none: a table came out as pipe text).
    nb_render_markdown_format: myst
    # No web resources: no ipywidgets/require.js from a CDN.
    nb_ipywidgets_js: {}
    html_show_sourcelink: true
    html_sourcelink_suffix: ""
    # the theme's light/dark mode: set, so a first visit logs no "invalid theme mode" error
    html_context:
      default_mode: auto
    html_theme_options:
      search_bar_text: "Search this book..."
      home_page_in_toc: true
      use_download_button: true
      use_fullscreen_button: true
      use_repository_button: false
      use_edit_page_button: false
      use_issues_button: false
      use_source_button: false
      repository_url: ""
      path_to_docs: ""
      launch_buttons: {}
      icon_links: []
      analytics: {}
      extra_footer: ""
      announcement: ""
