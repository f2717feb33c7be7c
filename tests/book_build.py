"""The book build that ``make book``, ``make test`` and the tests share, and its freshness.

One build, run by :func:`build`, in two overlapping steps:

1. :func:`execute_chapters` executes every notebook chapter afresh into MyST-NB's cache
   (``book/_build/.jupyter_cache``, emptied first): first the chapters in :data:`ALONE`
   (they time the machine) with nothing else running, then the others two at a time (one
   per core; each kernel with one BLAS thread; the same two worker processes for both runs,
   the second started beside the timing chapter), longest first by the last build's timings
   (on a fresh clone by the typical ones, ``tests/chapter_seconds.json``). The others'
   kernels are forked from one process that has imported their libraries
   (:mod:`kernel_server`, started beside the timing chapter): each is still a fresh process.
   A failing cell stops the build, with its traceback.
2. ``jupyter-book build book --warningiserror --keep-going --all`` renders them. It starts
   at once (its start-up on one core while the timing chapter's kernel starts) and reads no
   page before the :data:`ALONE` chapters are done (:data:`GO_NAME`); then Sphinx reads the
   plain pages and every chapter as it arrives while the others execute: the book's
   ``cached_outputs`` extension reads the chapters in the order they are executed and waits
   for each in the folder that :data:`READY_VAR` names.
   ``_config.yml`` sets ``execute_notebooks: cache``, so MyST-NB takes each chapter's
   outputs from that cache. A chapter that MyST-NB executes again instead (its notebook did
   not match the cache) fails the build: every chapter is executed exactly once.
 After a *successful full* (``--all``) build it writes the stamp
``book/_build/.build-ok`` (JSON: when the build started, how long each chapter took to
execute); it removes the stamp before every build, so a failed build, which with
``--keep-going`` may still leave HTML behind, never counts as up to date.

:func:`stale_reason` says why the build in ``book/_build`` cannot be used as it is, or
returns None when it is up to date: the stamp exists, no source (every ``book/*.md``,
``_toc.yml``, ``_config.yml``, ``references.bib``, ``book/_ext/*.py``, the files under
``book/_static/``, ``cochlea/**/*.py``)
changed since that build started, every page of ``_toc.yml`` has its HTML (and every
notebook chapter its executed notebook, ``book/_build/jupyter_execute/<page>.ipynb``), and
no other build rewrote them afterwards. ``tests/test_notebooks.py`` then checks the
executed notebooks instead of running the chapters again, and ``tests/test_browser.py``
opens the pages without building. So ``make test`` executes every chapter once.

Also a command (the Makefile's)::

    python tests/book_build.py [--if-stale] [--quiet] [JUPYTER-BOOK FLAGS ...]

builds the book (flags default to ``--all``); ``--if-stale`` only when it is not up to
date; ``--quiet`` writes the Sphinx output only to ``book/_build/build.log`` and prints
one line per executed chapter. The exit status is the build's.
"""

from __future__ import annotations

import functools
import json
import multiprocessing
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path

import kernel_server
import yaml

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
BUILD = BOOK / "_build"
STAMP_NAME = ".build-ok"
LOG_NAME = "build.log"
FULL = "--all"
COMMAND = ["build", "book", "--warningiserror", "--keep-going"]  # after jupyter-book
SUFFIXES = (".md", ".ipynb")
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
ANSI = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]")
EXECUTED = re.compile(r"^(?P<path>\S+?)(?:\.md|\.ipynb): Executed notebook in "
                      r"(?P<seconds>[0-9.]+) seconds")
CACHE_NAME = ".jupyter_cache"   # MyST-NB's default cache, book/_build/.jupyter_cache
ALONE = ("performance",)        # chapters that measure timings: no other chapter beside them
WORKERS = 2                     # chapters executed at once (this machine's cores)
# Sphinx and the kernel server (and so every chapter's kernel but the timing chapter's, forked
# from it) run this much nicer than the build: their start-up yields the cores to the worker
# that starts the timing chapter, which starts 0.9 s sooner (measured; they all share this
# niceness afterwards). It orders only the build's own processes: a kernel runs in a session
# of its own, and Linux's autogroup scheduling shares the cores between sessions whatever
# their niceness, so nothing here may run beside the timing chapter's work on the promise
# of being nicer (tried: the API page read beside it took half the cores of its two-worker
# sweep)
NICENESS = 10
READY_VAR = "COCHLEA_BOOK_READY"  # tells book/_ext/cached_outputs.py where READY_NAME is
READY_NAME = ".ready"           # book/_build/.ready: <page> (or <page>.failed) per chapter
ORDER_NAME = "order"            # ... and the order in which the chapters are executed
GO_NAME = "go"                  # ... and, once the ALONE chapters are done, this file
TYPICAL = Path(__file__).with_name("chapter_seconds.json")   # see typical_seconds
SPAWN = multiprocessing.get_context("spawn")  # the chapters' worker processes
# The kernels' options. The inline backend's default, bbox_inches="tight", lays every figure
# out twice (once to find its bounding box); the package's figures use constrained layout,
# which already fits them to their canvas, so the book renders each once (about a tenth of
# a chapter's execution time; the PNGs keep the figure's own size and margins).
KERNEL_ARGUMENTS = ("--InlineBackend.print_figure_kwargs={'bbox_inches': None}",)


# ---- the table of contents ------------------------------------------------------------
def toc_files(toc: dict) -> list[str]:
    """Return the files of a Jupyter Book 1 ``_toc.yml`` (jb-book or jb-article), in order."""
    files: list[str] = []

    def walk(entries):
        for entry in entries or []:
            if "file" in entry:
                files.append(str(entry["file"]))
            for key in ("sections", "chapters", "parts"):
                walk(entry.get(key))

    if "root" in toc:
        files.append(str(toc["root"]))
    for key in ("parts", "chapters", "sections"):
        walk(toc.get(key))
    return files


def toc_pages(book: Path = BOOK) -> list[str]:
    """The pages of ``_toc.yml`` in order (names without suffix)."""
    toc = yaml.safe_load((book / "_toc.yml").read_text(encoding="utf-8"))
    return [re.sub(r"\.(md|ipynb)$", "", f) for f in toc_files(toc)]


def is_notebook(page: str, book: Path = BOOK) -> bool:
    """Whether a page's source is a notebook (a kernelspec in its front matter)."""
    md = book / f"{page}.md"
    if md.is_file():
        text = md.read_text(encoding="utf-8")
        return text.startswith("---") and "kernelspec" in text.split("\n---", 1)[0]
    return (book / f"{page}.ipynb").is_file()


# ---- freshness ------------------------------------------------------------------------
def sources(book: Path = BOOK, package: Path = ROOT / "cochlea") -> list[Path]:
    """Every file whose change makes the built book out of date."""
    return [*sorted(book.glob("*.md")), *sorted(book.glob("*.ipynb")),
            book / "_toc.yml", book / "_config.yml", book / "references.bib",
            *sorted((book / "_ext").glob("*.py")),
            *sorted(p for p in (book / "_static").rglob("*") if p.is_file()),
            *sorted(package.rglob("*.py"))]


def built_files(book: Path = BOOK) -> list[Path]:
    """What a build leaves for each page of the toc: its HTML and its executed notebook."""
    build = book / "_build"
    files = []
    for page in toc_pages(book):
        files.append(build / "html" / f"{page}.html")
        if is_notebook(page, book):
            files.append(build / "jupyter_execute" / f"{page}.ipynb")
    return files


def read_stamp(book: Path = BOOK) -> dict | None:
    """The stamp of the last successful full build, or None."""
    try:
        info = json.loads((book / "_build" / STAMP_NAME).read_text(encoding="utf-8"))
        float(info["started"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return info


def _names(paths: list[Path], root: Path) -> str:
    names = []
    for p in paths[:5]:
        try:
            names.append(str(p.relative_to(root)))
        except ValueError:
            names.append(str(p))
    return ", ".join(names) + (" ..." if len(paths) > 5 else "")


def stale_reason(book: Path = BOOK, package: Path = ROOT / "cochlea") -> str | None:
    """Why ``book/_build`` cannot be used as it is, or None if it is an up-to-date build."""
    root = book.parent
    stamp = book / "_build" / STAMP_NAME
    info = read_stamp(book)
    if info is None:
        return (f"no successful full build ({stamp.relative_to(root)} is missing: "
                "never built, or the last build failed or was not --all)")
    built = built_files(book)
    missing = [p for p in built if not p.is_file()]
    if missing:
        return f"the build lacks {_names(missing, root)}"
    started = float(info["started"])
    changed = [p for p in sources(book, package) if p.is_file() and p.stat().st_mtime >= started]
    if changed:
        return f"{_names(changed, root)} changed since the last build"
    stamped = stamp.stat().st_mtime
    rewritten = [p for p in built if p.stat().st_mtime > stamped]
    if rewritten:
        return f"{_names(rewritten, root)} rewritten by a later build that did not finish"
    return None


# ---- executing the chapters ---------------------------------------------------------
def read_chapter(path: Path):
    """A chapter as the notebook MyST-NB reads (so that its cache matches it)."""
    import nbformat
    from myst_nb.core.read import read_myst_markdown_notebook

    text = path.read_text(encoding="utf-8")
    if path.suffix == ".ipynb":
        return nbformat.reads(text, as_version=4)
    return read_myst_markdown_notebook(text, add_source_map=True, path=str(path))


def _execute_one(path: str, cwd: str, timeout: int, env: dict[str, str] | None = None,
                 ) -> tuple[str, str | None, float, str | None]:
    """Execute one chapter (in a worker process): its path, notebook JSON, seconds, error.
    ``env``: the environment of its kernel (the worker's own, replaced), if given."""
    import nbformat
    from jupyter_cache.executors.utils import single_nb_execution

    if env is not None:
        os.environ.clear()
        os.environ.update(env)
    nb = read_chapter(Path(path))
    # the kernel is stopped at once when the chapter is done ("immediate"): its outputs are
    # all received by then, and a graceful shutdown waits in 0.1 s polls for it to exit
    result = single_nb_execution(nb, cwd=cwd, timeout=timeout, allow_errors=False,
                                 extra_arguments=list(KERNEL_ARGUMENTS),
                                 shutdown_kernel="immediate",
                                 kernel_manager_class=_kernel_manager_class())
    if result.err is not None:
        return path, None, result.time, result.exc_string or repr(result.err)
    return path, nbformat.writes(nb), result.time, None


async def _read_to_idle(iopub, msg_id: str, wait: float = 0.2) -> bool:
    """Read IOPub messages up to the kernel's ``idle`` status for request ``msg_id``: True
    once it came, False if ``wait`` seconds passed without a message first."""
    from queue import Empty

    while True:
        try:
            msg = await iopub.get_msg(timeout=wait)
        except Empty:
            return False
        if (msg["msg_type"] == "status" and msg["content"].get("execution_state") == "idle"
                and msg["parent_header"].get("msg_id") == msg_id):
            return True


@functools.cache
def _kernel_manager_class():
    """jupyter_client's kernel manager, whose client is ready as soon as the kernel is
    (the class is made once in each process).

    jupyter_client's ``wait_for_ready`` sends ``kernel_info`` until a reply comes and one
    IOPub message shows the IOPub channel connected; then it drains IOPub until 0.2 s pass
    without a message, a fixed wait at every kernel start. This client instead reads IOPub
    up to the kernel's ``idle`` status for the request that was answered (the last message
    that request causes), within the same 0.2 s, and starts over as jupyter_client's does if
    it does not come (the channel was not yet connected)."""
    from queue import Empty

    from jupyter_client.asynchronous import AsyncKernelClient
    from jupyter_client.manager import AsyncKernelManager
    from traitlets import default

    class ReadyClient(AsyncKernelClient):
        async def wait_for_ready(self, timeout: float | None = None) -> None:
            deadline = time.monotonic() + (float("inf") if timeout is None else timeout)
            while True:
                self.kernel_info()
                try:
                    msg = await self.shell_channel.get_msg(timeout=1)
                except Empty:
                    msg = None
                if (msg is not None and msg["msg_type"] == "kernel_info_reply"
                        and await _read_to_idle(self.iopub_channel,
                                                msg["parent_header"]["msg_id"])):
                    self._handle_kernel_info_reply(msg)
                    return
                if not await self._async_is_alive():
                    raise RuntimeError("Kernel died before replying to kernel_info")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"Kernel didn't respond in {timeout:.0f} seconds")

    class ReadyKernelManager(AsyncKernelManager):
        @default("client_factory")
        def _client_factory_default(self):
            return ReadyClient

    return ReadyKernelManager


def _warm_up() -> None:
    """Import what :func:`_execute_one` needs (in a worker that has nothing to do yet)."""
    _kernel_manager_class()
    import jupyter_cache.executors.utils  # noqa: F401
    import myst_nb.core.read  # noqa: F401
    import nbformat  # noqa: F401


def _pool(workers: int, env: dict[str, str], stderr: str | None):
    """The chapters' worker processes: spawned, not forked (this process runs threads: the
    log's pump of Sphinx's output, see :func:`build`; a fork taken while one of them holds a
    lock deadlocks the child), each started when a task finds no idle worker."""
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=workers, mp_context=SPAWN, initializer=_set_env,
                               initargs=(env, stderr))


def typical_seconds() -> dict[str, float]:
    """Each chapter's execution time in a build on this project's machine (2 cores, s):
    :data:`TYPICAL`, the order of a fresh clone's first build (there is no last build)."""
    try:
        return {str(k): float(v) for k, v in
                json.loads(TYPICAL.read_text(encoding="utf-8")).items()}
    except (OSError, ValueError, AttributeError):
        return {}


def _execution_order(pages: list[str], last: dict[str, float],
                     paths: dict[str, Path],
                     typical: dict[str, float] | None = None) -> tuple[list[str], list[str]]:
    """(parallel, alone): the first longest first by ``last``, the last build's timings.

    Without timings for every chapter (a fresh clone), by ``typical`` (default
    :func:`typical_seconds`) when it has them all; else by the length of their code: a crude
    estimate (the report's short code computes every claim), but it starts the long
    chapters first, which is what balances the two workers."""
    parallel = [p for p in pages if p not in ALONE]
    typical = typical_seconds() if typical is None else typical
    for seconds in (last, typical):
        if all(p in seconds for p in parallel):
            parallel.sort(key=lambda p: -float(seconds[p]))
            break
    else:
        def code_length(page: str) -> int:
            nb = read_chapter(paths[page])
            return sum(len(c.source) for c in nb.cells if c.cell_type == "code")

        parallel.sort(key=lambda p: -code_length(p))
    return parallel, [p for p in pages if p in ALONE]


@dataclass
class Execution:
    seconds: dict[str, float] = field(default_factory=dict)  # chapter: execution time, s
    errors: dict[str, str] = field(default_factory=dict)     # chapter: traceback
    wall: float = 0.0                                         # s, all chapters


def notebook_paths(book: Path = BOOK) -> dict[str, Path]:
    """The notebook chapters of ``_toc.yml`` in order: page name -> source file."""
    pages = [p for p in toc_pages(book) if is_notebook(p, book)]
    return {p: (book / f"{p}.md") if (book / f"{p}.md").is_file() else book / f"{p}.ipynb"
            for p in pages}


def execute_chapters(book: Path = BOOK, *, workers: int = WORKERS, timeout: int = 600,
                     log=None, progress: bool = False,
                     env: dict[str, str] | None = None,
                     last: dict[str, float] | None = None,
                     only: list[str] | None = None, clear: bool = True,
                     ready: Path | None = None, pool=None) -> Execution:
    """Execute every notebook chapter of ``book`` once and store it in MyST-NB's cache.

    ``last``: each chapter's execution time in the last build (s), to start the longest
    first; default from the stamp of the last successful build. ``only``: these chapters
    only, in this order, ``workers`` at a time (default: all, the :data:`ALONE` ones after
    the others and one at a time). ``clear``: empty the cache first. ``ready``: a folder in
    which each chapter leaves ``<page>`` once it is in the cache, or ``<page>.failed`` (its
    traceback) -- what the book's ``cached_outputs`` extension waits for when Sphinx reads
    the pages while the chapters execute (:func:`build`). ``log`` may be written from
    other threads too: each line is written whole. ``pool``: the worker processes to use
    (:func:`_pool`; ``workers`` is then not used), each chapter executed with ``env`` as its
    environment; default: a pool for each run, with ``env`` added to its environment."""
    from concurrent.futures import as_completed

    import nbformat
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    paths = notebook_paths(book)
    pages = list(paths)
    cache = get_cache(str(book / "_build" / CACHE_NAME))
    if clear:
        cache.clear_cache()
    out, t0 = Execution(), time.monotonic()

    def collect(future) -> None:
        path, text, seconds, error = future.result()
        page = pages[[str(paths[p]) for p in pages].index(path)]
        out.seconds[page] = round(seconds, 2)
        line = (f"{page}: executed in {seconds:.1f} s" if error is None
                else f"{page}: FAILED after {seconds:.1f} s")
        if log is not None:
            log.write(line + "\n" + (error + "\n" if error else ""))
            log.flush()
        if progress:
            print(f"  {line}", flush=True)
        if error is not None:
            out.errors[page] = error
            if ready is not None:
                (ready / f"{page}.failed").write_text(error, encoding="utf-8")
            return
        cache.cache_notebook_bundle(
            CacheBundleIn(nbformat.reads(text, as_version=4), str(paths[page]),
                          data={"execution_seconds": seconds}),
            check_validity=False, overwrite=True)
        if ready is not None:
            (ready / page).touch()

    if only is None:
        if last is None:
            last = (read_stamp(book) or {}).get("executed", {})
        parallel, alone = _execution_order(pages, last, paths)
        runs = [(parallel, workers), (alone, 1)]
    else:
        runs = [(list(only), workers)]
    cwd = str(book)
    stderr = getattr(log, "name", None)
    for run, n in runs:
        if not run:
            continue
        with (nullcontext(pool) if pool is not None
              else _pool(max(1, min(n, len(run))), env or {}, stderr)) as workers_:
            futures = [workers_.submit(_execute_one, str(paths[p]), cwd, timeout,
                                       env if pool is not None else None) for p in run]
            for future in as_completed(futures):
                collect(future)
    out.wall = time.monotonic() - t0
    return out


# ---- the build ------------------------------------------------------------------------
@dataclass
class BuildResult:
    returncode: int
    seconds: float
    log: Path
    executed: dict[str, float] = field(default_factory=dict)  # chapter: execution time, s

    def problems(self, limit: int = 20) -> list[str]:
        """The build log's warning and error lines (not ipykernel's harmless TCP notice)."""
        lines = self.log.read_text(encoding="utf-8", errors="replace").splitlines()
        bad = [ANSI.sub("", ln) for ln in lines
               if ("WARNING" in ln or "ERROR" in ln or "Error" in ln)
               and "Kernel is running over TCP" not in ln]
        return bad[:limit]

    def timings(self) -> str:
        total = sum(self.executed.values())
        if not total:
            return "no chapter was executed"
        parts = [f"{name} {s:.1f} s ({100 * s / total:.0f}%)" for name, s in
                 sorted(self.executed.items(), key=lambda kv: -kv[1])]
        return f"chapters executed in {total:.1f} s: " + ", ".join(parts)


def jupyter_book() -> Path:
    """The jupyter-book of this Python's environment (.venv), else of the repository's."""
    for candidate in (Path(sys.executable).parent / "jupyter-book",
                      ROOT / ".venv" / "bin" / "jupyter-book"):
        if candidate.exists():
            return candidate
    raise FileNotFoundError("jupyter-book is not installed here: run `make book` "
                            "(it creates .venv with the pinned toolchain)")


def _page_name(path: Path, book: Path) -> str:
    try:
        return path.resolve().relative_to(book.resolve()).as_posix()
    except ValueError:
        return path.name


#: Runs jupyter-book's command line in its environment's Python and leaves with its exit
#: status at once (``os._exit``, as mypy does), without the interpreter's teardown: freeing
#: a finished Sphinx build's millions of objects took about 1.2 s, the last step of every
#: build. Sphinx has written and closed every file by then; only stdout needs a flush.
FAST_EXIT = """\
import os, sys
from jupyter_book.cli.main import main
sys.argv[0] = "jupyter-book"
try:
    main()
except SystemExit as e:
    if e.code is None or isinstance(e.code, int):
        code = e.code or 0
    else:                                    # sys.exit("message"): printed, status 1
        print(e.code, file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
"""


def command(flags: list[str] | tuple[str, ...] = (FULL,)) -> list[str]:
    """The build's command line: :data:`FAST_EXIT` in the Python beside :func:`jupyter_book`
    (a console script of that environment), or the script itself when it has no Python
    beside it (the tests' stand-ins)."""
    script = jupyter_book()
    python = script.with_name("python")
    if python.exists():
        return [str(python), "-c", FAST_EXIT, *COMMAND, *flags]
    return [str(script), *COMMAND, *flags]


def _config_timeout(book: Path) -> int:
    config = yaml.safe_load((book / "_config.yml").read_text(encoding="utf-8")) or {}
    return int((config.get("execute") or {}).get("timeout", 600))


def _set_env(env: dict[str, str], stderr: str | None = None) -> None:
    """A worker's environment; its (and its kernels') stderr appended to ``stderr``."""
    os.environ.update(env)
    if stderr is not None:
        fd = os.open(stderr, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
        os.dup2(fd, 2)
        os.close(fd)


def _kernel_server(book: Path, python: Path, env: dict[str, str], log,
                   wait: bool = True) -> kernel_server.Server | None:
    """The chapters' kernel server (:mod:`kernel_server`), its output in the log; None (and
    a line in the log) if it does not start, when each kernel starts on its own.
    ``wait=False``: started, its imports not yet done (see :func:`_ready`)."""
    if not python.name.startswith("python"):
        python = Path(sys.executable)
    try:
        with open(log.name, "a", encoding="utf-8") as stderr:
            server = kernel_server.Server(book, str(python), env=env, stderr=stderr,
                                          wait=False)
    except OSError as err:
        return _without_server(log, err)
    _yield(server.process.pid)
    return _ready(server, log) if wait else server


def _yield(pid: int) -> None:
    """Make process ``pid`` :data:`NICENESS` nicer (where the system allows it)."""
    try:
        os.setpriority(os.PRIO_PROCESS, pid, os.getpriority(os.PRIO_PROCESS, pid) + NICENESS)
    except (AttributeError, OSError):       # no setpriority here, or not allowed
        pass


def _ready(server: kernel_server.Server | None, log) -> kernel_server.Server | None:
    """``server`` once its imports are done, or None (and a line in the log) if it failed."""
    if server is None:
        return None
    try:
        return server.wait()
    except RuntimeError as err:
        return _without_server(log, err)


def _without_server(log, err: Exception) -> None:
    log.write(f"the kernel server did not start ({err}): each chapter's kernel starts on "
              "its own\n")


class _Log:
    """A log file that several threads write whole lines to (the chapters' progress and
    Sphinx's output)."""

    def __init__(self, fh):
        self._fh, self._lock, self.name = fh, threading.Lock(), fh.name

    def write(self, text: str) -> None:
        with self._lock:
            self._fh.write(text)

    def flush(self) -> None:
        with self._lock:
            self._fh.flush()


def build(flags: list[str] | tuple[str, ...] = (FULL,), *, echo: bool = True,
          progress: bool = False, timeout: float | None = None,
          book: Path = BOOK, execute: bool = True) -> BuildResult:
    """Build the book; write the stamp only after a successful full build.

    ``execute`` (default): execute the chapters (:func:`execute_chapters`): the
    :data:`ALONE` ones (they time the machine) first, with only Sphinx's start-up beside
    them (it reads no page until they are done; it and the kernel server run
    :data:`NICENESS` nicer), then the others, :data:`WORKERS` at a time,
    while Sphinx reads the pages,
    longest first; the book's ``cached_outputs`` extension reads them in that order and
    waits for each to be in the cache (``COCHLEA_BOOK_READY``, the folder of
    :data:`READY_NAME`). A failing chapter stops Sphinx and the build. False leaves the
    execution to MyST-NB (the tests' stand-in jupyter-book)."""
    build_dir = book / "_build"
    build_dir.mkdir(parents=True, exist_ok=True)
    stamp, log = build_dir / STAMP_NAME, build_dir / LOG_NAME
    last = (read_stamp(book) or {}).get("executed", {})
    stamp.unlink(missing_ok=True)
    cmd = command(flags)
    args = cmd[cmd.index(COMMAND[0]):]       # jupyter-book's arguments, as the log shows them
    env = dict(os.environ, JUPYTER_PREFER_ENV_PATH="1",
               PATH=f"{Path(cmd[0]).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    for var in THREAD_VARS:
        env.setdefault(var, "1")  # many small matrices: threaded BLAS only oversubscribes
    env.pop(READY_VAR, None)
    started = time.time()
    t0 = time.monotonic()
    executed: dict[str, float] = {}
    seconds_run: dict[str, float] = {}
    timed_out = threading.Event()

    def failed(fh, errors: dict[str, str]) -> BuildResult:
        for page, error in errors.items():
            fh.write(f"ERROR: chapter {page} failed: "
                     f"{error.strip().splitlines()[-1] if error.strip() else ''}\n")
        return BuildResult(1, time.monotonic() - t0, log, seconds_run)

    log.write_text("", encoding="utf-8")
    # appended to, as the kernels' and the kernel server's stderr are (each its own handle
    # on the file): a handle that wrote at its own offset would overwrite their lines
    with open(log, "a", encoding="utf-8") as raw:
        fh = _Log(raw)
        if execute:
            paths = notebook_paths(book)
            parallel, alone = _execution_order(list(paths), last, paths)
            ready = build_dir / READY_NAME
            shutil.rmtree(ready, ignore_errors=True)
            ready.mkdir()
            (ready / ORDER_NAME).write_text("".join(f"{p}\n" for p in parallel),
                                            encoding="utf-8")
            fh.write(f"executing the chapters: {', '.join(alone) or 'none'} alone, then the "
                     f"others {WORKERS} at a time while Sphinx reads the pages\n")
            sphinx_env = dict(env, **{READY_VAR: str(ready)})
            # the kernel server imports on the second core while the timing chapter runs in
            # an ordinary kernel (Sphinx's start-up shares that core): the other chapters'
            # kernels are forked from it
            server = _kernel_server(book, Path(cmd[0]), env, fh, wait=False)
            options = dict(timeout=_config_timeout(book), log=fh, progress=progress or echo)
            # one pool for both runs: its second worker is started, and imports, beside the
            # timing chapter once the kernel server's imports are done
            pool = _pool(WORKERS, env, raw.name)
            warmed: list = []
            warming = threading.Thread(
                target=lambda: warmed.extend([_ready(server, fh), pool.submit(_warm_up)]),
                daemon=True)
        fh.write("$ " + " ".join([str(jupyter_book()), *args]) + "\n")
        with subprocess.Popen(cmd, cwd=book.parent, env=sphinx_env if execute else env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              errors="replace") as proc:
            assert proc.stdout is not None
            if execute:
                _yield(proc.pid)

            def pump():
                for line in proc.stdout:
                    fh.write(line)
                    if echo:
                        sys.stdout.write(line)
                        sys.stdout.flush()
                    m = EXECUTED.match(ANSI.sub("", line))
                    if m:
                        name = _page_name(Path(m["path"]), book)
                        executed[name] = float(m["seconds"])
                        if progress and not execute:
                            print(f"  {name}: executed in {executed[name]:.1f} s", flush=True)

            def kill():
                timed_out.set()
                proc.kill()

            reader = threading.Thread(target=pump, daemon=True)
            reader.start()
            watchdog = threading.Timer(timeout, kill) if timeout is not None else None
            if watchdog is not None:
                watchdog.start()
            try:
                if execute:
                    # Sphinx starts up meanwhile (one core, while the timing chapter's kernel
                    # starts) and waits for GO_NAME before it reads a page
                    warming.start()
                    first = execute_chapters(book, only=alone, clear=True, pool=pool,
                                             env=env, **options)
                    seconds_run.update(first.seconds)
                    warming.join()
                    server = warmed[0]
                    if not first.errors:
                        (ready / GO_NAME).touch()
                        second = execute_chapters(
                            book, only=parallel, clear=False, ready=ready, pool=pool,
                            env=env if server is None else server.env(env), **options)
                        seconds_run.update(second.seconds)
                    # every chapter is done: the workers leave while Sphinx writes the pages
                    pool.shutdown(wait=False)
                    errors = first.errors or second.errors
                    if errors:
                        proc.kill()
                        reader.join()
                        proc.wait()
                        return failed(fh, errors)
                    fh.write(f"chapters executed in {first.wall + second.wall:.1f} s\n")
                reader.join()
            except BaseException:     # a broken worker pool, Ctrl-C: Sphinx would wait on
                proc.kill()           # for the chapters, and this for Sphinx
                raise
            finally:
                returncode = proc.wait()
                if watchdog is not None:
                    watchdog.cancel()
                if execute:
                    pool.shutdown(cancel_futures=True)
                    if server is not None:
                        server.close()
        if timed_out.is_set():
            fh.write(f"\nkilled after {timeout} s\n")
            returncode = returncode or -9
        if execute:
            if executed:  # MyST-NB found no match in the cache: a chapter ran twice
                fh.write("ERROR: MyST-NB executed " + ", ".join(sorted(executed)) + " again: "
                         "its notebook did not match the one executed first (see "
                         "tests/book_build.py, read_chapter)\n")
                returncode = returncode or 1
            executed = seconds_run
    seconds = time.monotonic() - t0
    if returncode == 0 and FULL in flags:
        stamp.write_text(json.dumps({"started": started, "seconds": round(seconds, 1),
                                     "command": args, "executed": executed}, indent=1)
                         + "\n", encoding="utf-8")
    return BuildResult(returncode, seconds, log, executed)


def main(argv: list[str]) -> int:
    if_stale = "--if-stale" in argv
    quiet = "--quiet" in argv
    flags = [a for a in argv if a not in ("--if-stale", "--quiet")]
    if if_stale:
        flags = flags or [FULL]
        reason = stale_reason()
        if reason is None:
            print("book/_build is up to date (a successful build of the current sources): "
                  "not rebuilding it")
            return 0
        print(f"building the book: {reason}")
    rel_log = (BUILD / LOG_NAME).relative_to(ROOT)
    if quiet:
        print(f"  $ jupyter-book {' '.join(COMMAND + flags)}  (output in {rel_log})",
              flush=True)
    try:
        result = build(flags, echo=not quiet, progress=quiet)
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"book: {result.timings()}")
    if result.returncode != 0:
        print(f"error: the book build failed (exit {result.returncode}, "
              f"{result.seconds:.0f} s); the full log is {rel_log}:", file=sys.stderr)
        for line in result.problems():
            print(f"  {line}", file=sys.stderr)
        print("`.venv/bin/python -m pytest tests/test_notebooks.py` runs each chapter on its "
              "own and reports a failing cell in one line.", file=sys.stderr)
        return result.returncode if result.returncode > 0 else 1
    print(f"book: built in {result.seconds:.0f} s; open book/_build/html/index.html")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
