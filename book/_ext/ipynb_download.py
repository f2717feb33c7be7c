"""Offer each executed chapter as an ``.ipynb`` download, next to its ``.md`` source.

sphinx-book-theme adds its ".ipynb" download button only while copying notebooks for a
launch provider (Binder, JupyterHub, Colab, Thebe). This book has no launch buttons, since
they link to web services, so this extension does the offline part of that work: it writes
the chapter's executed notebook to ``_sources/`` in the HTML output and tells the theme where
it is. The notebook is the one MyST-NB wrote to ``_build/jupyter_execute/<page>.ipynb``; in
``cache`` mode MyST-NB writes there the notebook it read, without outputs, so the outputs
are merged in from its jupyter-cache (matched on the code cells, as MyST-NB matches them).
"""

from pathlib import Path

import nbformat


def _offer_ipynb(app, pagename, templatename, context, doctree):
    if doctree is None or "kernelspec" not in app.env.metadata.get(pagename, {}):
        return
    executed = Path(app.outdir).parent / "jupyter_execute" / f"{pagename}.ipynb"
    if not executed.is_file():
        return
    nb = nbformat.read(executed, as_version=4)
    if app.config.nb_execution_mode == "cache":
        from jupyter_cache import get_cache

        path = app.config.nb_execution_cache_path or Path(app.outdir).parent / ".jupyter_cache"
        try:
            nb = get_cache(str(path)).merge_match_into_notebook(nb)[1]
        except KeyError:
            pass  # not in the cache: the page shows no outputs either
    target = Path(app.outdir) / "_sources" / f"{pagename}.ipynb"
    target.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, target)
    context["ipynb_source"] = f"{pagename}.ipynb"


def setup(app):
    # Before sphinx-book-theme's header buttons (priority 501) read "ipynb_source".
    app.connect("html-page-context", _offer_ipynb, priority=500)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
