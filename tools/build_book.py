"""Build the book: execute its chapters into jupyter-cache, then render it with Sphinx.

``python tools/build_book.py`` (``make book``; ``make test`` runs it first) does:

1. **Key the cache on the package.** MyST-NB's jupyter-cache (``book/_build/.jupyter_cache``)
   matches an executed chapter on its code cells only, so a changed package would re-execute
   nothing. So the build keeps, beside the cache (``depends.sha256``), a digest of the files
   the chapters' outputs depend on besides their own code, :data:`DEPENDS` (the package's
   sources at any depth, the benchmarks and stored results the performance chapter imports
   and reads, the pinned toolchain), and empties the cache when that digest changed. So an
   edited package module re-executes every chapter, an edited chapter only itself.
2. **Execute what the cache lacks.** Each notebook chapter of ``_toc.yml``, read as MyST-NB
   reads it, that the cache does not match is executed by nbclient (as MyST-NB itself
   executes it) in the book's folder, :data:`WORKERS` at a time, the longest first (by its
   last execution time, in the cache), and stored in the cache. Each worker keeps one
   kernel for the chapters it runs (starting a kernel and importing the package cost about
   3 s of CPU a chapter) and runs :data:`RESET` in it before each, so that a chapter meets
   what a fresh kernel has but the imported modules. A failing cell prints its traceback
   and fails the build (its kernel is not reused); Sphinx does not run.
3. **Render.** ``jupyter-book build book --warningiserror --keep-going --all`` into an emptied
   ``book/_build/html`` (so no page of a removed source stays behind); with
   ``execute_notebooks: cache`` (``_config.yml``) MyST-NB takes every chapter's outputs from
   the cache. Every page is read again, so that every warning fails the build; but when only
   :data:`DEPENDS` changed, Sphinx keeps what it read (no ``--all``) and reads again the
   chapters just executed (sources touched) and the API pages of changed modules (autodoc's
   dependencies); every page is still written and its references resolved.
4. **Stamp.** A successful build writes ``book/_build/.build-ok``: a digest of the book's
   sources and :data:`DEPENDS`, and one of the sources alone. While the first matches
   (:func:`current`) the build does nothing, and the notebook and browser tests check this
   build instead of making their own.
"""

from __future__ import annotations

import asyncio
import hashlib
import os
import shutil
import subprocess
import sys
import threading
import time
import traceback
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
#: The files, besides a chapter's code, that its outputs depend on (globs under the root).
DEPENDS = ("cochlea/**/*.py", "benchmarks/*.py", "benchmarks/*.json", "requirements/*.txt")
SKIP = {"_build", "__pycache__", ".ipynb_checkpoints"}   # not sources of the book
WORKERS = min(2, os.cpu_count() or 1)                     # chapters executed at once
STAMP = ".build-ok"
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
#: Run in a worker's kernel before each chapter: the kernel as it started, but for the modules
#: it has imported. The user's names go (``%reset``), and so do the figures; matplotlib's
#: settings, the warnings' filters (and with them the record of warnings shown once), NumPy's
#: print options and ``sys.path`` are those the kernel started with; the folder is the book's.
RESET = """\
%reset -f
import os, sys, warnings, numpy, matplotlib, matplotlib.pyplot
start = sys.modules.setdefault("_kernel_start", type(sys)("_kernel_start"))
if not hasattr(start, "state"):
    start.state = list(warnings.filters), numpy.get_printoptions(), list(sys.path)
filters, printing, path = start.state
warnings.resetwarnings()
warnings.filters[:] = filters
numpy.set_printoptions(**printing)
sys.path[:] = path
matplotlib.pyplot.close("all")
matplotlib.rcdefaults()
os.chdir({book!r})
%matplotlib inline
del os, sys, warnings, numpy, matplotlib, start, filters, printing, path
"""


def digest(root: Path, files) -> str:
    """SHA-256 of the files' paths (relative to ``root``) and contents."""
    h = hashlib.sha256()
    for path in sorted(files):
        h.update(f"{path.relative_to(root).as_posix()}\0".encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def dependencies(root: Path = ROOT) -> list[Path]:
    """The files of :data:`DEPENDS` under ``root``."""
    return [p for pattern in DEPENDS for p in root.glob(pattern) if p.is_file()]


def sources(book: Path = BOOK) -> list[Path]:
    """Every source file of the book (all of ``book`` but the build and caches)."""
    return [p for p in book.rglob("*")
            if p.is_file() and not SKIP & set(p.relative_to(book).parts)]


def toc_pages(book: Path = BOOK) -> list[str]:
    """The pages of ``_toc.yml``, in order (document names)."""
    from sphinx_external_toc.parsing import parse_toc_yaml

    return list(parse_toc_yaml(book / "_toc.yml"))


def source(page: str, book: Path = BOOK) -> Path:
    """The source file of a page (``.md`` or ``.ipynb``)."""
    md = book / f"{page}.md"
    return md if md.is_file() else book / f"{page}.ipynb"


def is_notebook(page: str, book: Path = BOOK) -> bool:
    """Whether MyST-NB executes the page (a notebook, or MyST markdown that is one)."""
    from myst_nb.core.read import is_myst_markdown_notebook

    path = source(page, book)
    return path.suffix == ".ipynb" or is_myst_markdown_notebook(path.read_text("utf-8"))


def read(path: Path):
    """A chapter as the notebook MyST-NB reads (so that its cache entry matches)."""
    import nbformat
    from myst_nb.core.read import myst_nb_reader_plugin

    if path.suffix == ".ipynb":
        return nbformat.read(path, as_version=4)
    return myst_nb_reader_plugin(str(path))


def cache(book: Path = BOOK):
    """The book's jupyter-cache (MyST-NB's default place for it)."""
    from jupyter_cache import get_cache

    return get_cache(str(book / "_build" / ".jupyter_cache"))


def executed(path: Path, book: Path = BOOK):
    """The chapter at ``path`` with its outputs from the cache, or None if it has none."""
    try:
        return cache(book).merge_match_into_notebook(read(path))[1]
    except KeyError:
        return None


def current(book: Path = BOOK, root: Path = ROOT) -> bool:
    """Whether ``book/_build`` is a successful build of the current sources."""
    stamp = book / "_build" / STAMP
    return (stamp.is_file() and (book / "_build" / "html").is_dir() and stamp.read_text()
            .split()[0] == digest(root, sources(book) + dependencies(root)))


class _Kernels:
    """One kernel per worker thread and one client of it, kept from chapter to chapter."""

    def __init__(self, book: Path, timeout: int):
        self.book, self.timeout, self.local, self.started = book, timeout, threading.local(), []

    def execute(self, nb):
        """Execute a chapter's notebook; (it, seconds, traceback or None)."""
        from nbclient import NotebookClient
        from nbclient.exceptions import CellExecutionError, CellTimeoutError

        km, kc = self.kernel(nb.metadata.get("kernelspec", {}).get("name", "python3"))
        client = NotebookClient(nb, km=km, timeout=self.timeout, allow_errors=False,
                                record_timing=False,
                                resources={"metadata": {"path": str(self.book)}})
        client.kc = kc                  # this thread's, kept (it does not own the kernel)
        t0, error, reuse = time.monotonic(), None, False
        try:
            client.execute()
            reuse = True
        except (CellExecutionError, CellTimeoutError):
            error = traceback.format_exc()
        finally:        # anything else (the kernel died) is reported by the caller
            if not reuse:               # whatever a failure left in it goes with it
                self.close(km)
        return nb, time.monotonic() - t0, error

    def kernel(self, name: str):
        """This thread's kernel and client (new ones if it has none alive), reset."""
        from jupyter_client.manager import KernelManager

        km = getattr(self.local, "km", None)
        if km is None or not km.is_alive() or km.kernel_name != name:
            km = self.local.km = KernelManager(kernel_name=name)
            km.start_kernel(cwd=str(self.book))
            kc = self.local.kc = km.client()
            self.started.append((km, kc, asyncio.get_event_loop_policy().get_event_loop()))
            kc.start_channels()
            kc.wait_for_ready(timeout=60)
        reply = self.local.kc.execute_interactive(RESET.format(book=str(self.book)), timeout=60,
                                                  store_history=False, output_hook=lambda m: None)
        if reply["content"]["status"] != "ok":
            raise RuntimeError(f"resetting the kernel failed: {reply['content']}")
        return km, self.local.kc

    def close(self, which=None) -> None:
        """Shut down kernel ``which`` (default all), its client and its thread's loop."""
        for km, kc, loop in [k for k in self.started if which is None or k[0] is which]:
            self.started.remove((km, kc, loop))
            kc.stop_channels()
            if km.is_alive():
                km.shutdown_kernel(now=True)
            loop.close()            # a next kernel in its thread opens a new one


def execute(book: Path = BOOK, root: Path = ROOT) -> tuple[dict[str, float], dict[str, str]]:
    """Execute the chapters the cache lacks (see the module's docstring, steps 1 and 2).

    Returns
    -------
    seconds : dict
        Each executed chapter's execution time, s.
    failed : dict
        Each failed chapter's traceback (printed too).
    """
    import yaml
    from jupyter_cache.base import CacheBundleIn

    store, key = cache(book), digest(root, dependencies(root))
    marker = store.path / "depends.sha256"
    last = {r.uri: r.data.get("execution_seconds", 0.0) for r in store.list_cache_records()}
    if not marker.is_file() or marker.read_text() != key:
        store.clear_cache()     # outputs of other sources (or of unknown ones)
        store.path.mkdir(parents=True, exist_ok=True)
        marker.write_text(key)
    todo = {}
    for page in toc_pages(book):
        if is_notebook(page, book):
            nb = read(source(page, book))
            try:
                store.match_cache_notebook(nb)
            except KeyError:
                todo[page] = nb
    config = yaml.safe_load((book / "_config.yml").read_text("utf-8")) or {}
    timeout = (config.get("execute") or {}).get("timeout", 30)
    seconds, failed = {}, {}
    kernels = _Kernels(book, timeout)
    try:
        with ThreadPoolExecutor(WORKERS) as pool:   # threads: the kernels are the processes
            futures = {pool.submit(kernels.execute, todo[page]): page for page in
                       sorted(todo, key=lambda p: -last.get(str(source(p, book)), float("inf")))}
            for future in as_completed(futures):   # the unknown first, then the longest
                page = futures[future]
                try:
                    nb, took, error = future.result()
                except Exception as err:   # e.g. the kernel died
                    took, error = 0.0, "".join(traceback.format_exception(err))
                if error:
                    failed[page] = error
                    print(f"{page}: FAILED\n{error}", flush=True)
                    continue
                store.cache_notebook_bundle(
                    CacheBundleIn(nb, str(source(page, book)), data={"execution_seconds": took}),
                    check_validity=False, overwrite=True)
                seconds[page] = took
                print(f"{page}: executed in {took:.1f} s", flush=True)
    finally:
        kernels.close()
    return seconds, failed


def build(book: Path = BOOK, root: Path = ROOT) -> int:
    """Build the book (steps 1-4 of the module's docstring) unless it is :func:`current`.

    Returns
    -------
    int
        The exit status: 0 after a successful build (or none needed).
    """
    if current(book, root):
        print(f"{book.relative_to(root)}/_build is a build of the current sources: "
              "nothing to do")
        return 0
    t0 = time.monotonic()
    stamp = book / "_build" / STAMP
    last = stamp.read_text().split() if stamp.is_file() else []
    stamp.unlink(missing_ok=True)
    inputs = [digest(root, sources(book) + dependencies(root)), digest(root, sources(book))]
    bin_dir = Path(sys.executable).parent               # the kernels: this Python's
    os.environ["PATH"] = f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"
    os.environ.setdefault("JUPYTER_PREFER_ENV_PATH", "1")
    for var in THREAD_VARS:     # many small matrices: threaded BLAS would only oversubscribe
        os.environ.setdefault(var, "1")
    seconds, failed = execute(book, root)
    if failed:
        print(f"error: {', '.join(failed)} failed (tracebacks above); not rendering the book",
              file=sys.stderr)
        return 1
    print(f"executed {len(seconds)} chapter(s) in {time.monotonic() - t0:.1f} s")
    # Every page is rendered again, so the old site goes first: no page of a removed or
    # renamed source is left behind for a reader (or the browser test) to find.
    shutil.rmtree(book / "_build" / "html", ignore_errors=True)
    for page in seconds:        # read again by Sphinx (it does not look into the cache)
        os.utime(source(page, book))
    command = [str(bin_dir / "jupyter-book"), "build", str(book.relative_to(root)),
               "--warningiserror", "--keep-going"] + (["--all"] if last[1:] != inputs[1:] else [])
    status = subprocess.run(command, cwd=root).returncode
    if status == 0:
        stamp.write_text(" ".join(inputs))
    print(f"book: {'built' if status == 0 else 'FAILED'} in {time.monotonic() - t0:.0f} s",
          file=sys.stdout if status == 0 else sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(build())
