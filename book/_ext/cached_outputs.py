"""The executed notebooks, from MyST-NB's cache: waited for, and put in ``jupyter_execute/``.

The book is executed into MyST-NB's cache by ``tests/book_build.py``, and
``execute_notebooks: cache`` renders each page from it.

**Waiting for the chapters.** ``book_build`` starts Sphinx while most chapters still execute,
with ``COCHLEA_BOOK_READY`` naming a folder that holds ``order`` (those chapters, in the
order they are executed), ``go`` once the chapters that time the machine are done (nothing
is read before: Sphinx only starts up beside them) and, for each chapter, ``<page>`` once it
is in the cache or ``<page>.failed``. Then this extension reads the other pages first and
those chapters in that order, and before reading each waits for its file (an
``ExtensionError`` if it failed, or if it has not come within ``WAIT`` seconds). Without the
variable (a plain ``jupyter-book build book``) nothing waits.

**The executed notebooks.** In cache mode MyST-NB 1.4 renders the cached outputs but writes
the notebook it *read* (no outputs) to ``_build/jupyter_execute/<page>.ipynb``, the file
that the ``.ipynb`` download (``ipynb_download``) and the notebook tests use. As each page
is read, this extension rewrites that file as the cached, executed notebook (jupyter-cache's
own match and merge, keyed on the code cells), so they hold what the pages show.
"""

import os
import time
from pathlib import Path

import nbformat
from sphinx.errors import ExtensionError

READY_VAR = "COCHLEA_BOOK_READY"   # as tests/book_build.py sets it
WAIT = 3600.0                      # s, at most, for one chapter to be executed


def _ready() -> Path | None:
    folder = os.environ.get(READY_VAR)
    return Path(folder) if folder else None


def _order(folder: Path) -> list[str]:
    return (folder / "order").read_text(encoding="utf-8").split()


def _wait_for(path: Path, what: str, failed: Path | None = None) -> None:
    """Wait until ``path`` exists; ``ExtensionError`` if ``failed`` does first (with its
    text) or after ``WAIT`` seconds."""
    t0 = time.monotonic()
    while not path.exists():
        if failed is not None and failed.exists():
            raise ExtensionError(f"{what} failed to execute:\n"
                                 + failed.read_text(encoding="utf-8"))
        if time.monotonic() - t0 > WAIT:
            raise ExtensionError(f"{what} did not come within {WAIT:.0f} s")
        time.sleep(0.05)


def _read_in_execution_order(app, env, docnames):
    folder = _ready()
    if folder is None:
        return
    _wait_for(folder / "go", "the end of the chapters that time the machine")
    order = [d for d in _order(folder) if d in docnames]
    rest = [d for d in docnames if d not in order]
    docnames[:] = rest + order


def _wait_for_chapter(app, docname, source):
    folder = _ready()
    if folder is None or docname not in _order(folder):
        return
    _wait_for(folder / docname, f"chapter {docname}", folder / f"{docname}.failed")


def _cache_path(app) -> Path:
    configured = app.env.mystnb_config.execution_cache_path
    return Path(configured) if configured else Path(app.outdir).parent / ".jupyter_cache"


def _merge_outputs(app, doctree):
    """Rewrite the page just read's ``jupyter_execute`` notebook as its cached, executed one
    (as soon as it is read, while the other chapters still execute)."""
    env = app.env
    if env.mystnb_config.execution_mode != "cache":
        return
    path = Path(app.outdir).parent / "jupyter_execute" / f"{env.docname}.ipynb"
    if not path.is_file():
        return                      # not a notebook
    from jupyter_cache import get_cache

    nb = nbformat.read(path, as_version=4)
    try:
        _, merged = get_cache(str(_cache_path(app))).merge_match_into_notebook(nb)
    except KeyError:
        return  # not in the cache: MyST-NB executed it itself and wrote its outputs
    nbformat.write(merged, path)


def setup(app):
    app.connect("env-before-read-docs", _read_in_execution_order)
    app.connect("source-read", _wait_for_chapter)
    app.connect("doctree-read", _merge_outputs)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
