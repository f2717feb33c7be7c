"""``tests/book_build.py``: when a build of the book counts as up to date, and its stamp.

On a small stand-in book in a temporary directory (no Sphinx run): a fake ``jupyter-book``
that prints MyST-NB's "Executed notebook" lines and exits with a chosen status.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import book_build
import pytest

NOTEBOOK = "---\nkernelspec:\n  name: python3\n  display_name: Python 3\n---\n\n# {}\n"


def _touch(path: Path, when: float) -> None:
    os.utime(path, (when, when))


@pytest.fixture
def book(tmp_path):
    """A book with a notebook chapter (intro) and a plain page (refs), built an hour ago."""
    book, package = tmp_path / "book", tmp_path / "cochlea"
    (book / "_ext").mkdir(parents=True)
    (book / "_static").mkdir()
    (book / "_static" / "style.css").write_text("")
    package.mkdir()
    (book / "_toc.yml").write_text("format: jb-book\nroot: intro\nchapters:\n  - file: refs\n")
    (book / "_config.yml").write_text("title: t\n")
    (book / "references.bib").write_text("")
    (book / "_ext" / "ext.py").write_text("")
    (book / "intro.md").write_text(NOTEBOOK.format("Intro"))
    (book / "refs.md").write_text("# References\n")
    (package / "model.py").write_text("")
    now = time.time()
    for path in [*book.rglob("*"), *package.rglob("*")]:
        _touch(path, now - 7200)
    html, executed = book / "_build" / "html", book / "_build" / "jupyter_execute"
    html.mkdir(parents=True)
    executed.mkdir()
    for path in (html / "intro.html", html / "refs.html", executed / "intro.ipynb"):
        path.write_text("built")
        _touch(path, now - 3000)
    stamp = book / "_build" / book_build.STAMP_NAME
    stamp.write_text(json.dumps({"started": now - 3600}))
    _touch(stamp, now - 2900)
    return book, package


def stale(book_and_package):
    return book_build.stale_reason(*book_and_package)


def test_a_complete_successful_build_is_up_to_date(book):
    assert stale(book) is None


@pytest.mark.parametrize("source", ["intro.md", "refs.md", "_toc.yml", "_config.yml",
                                    "references.bib", "_ext/ext.py", "_static/style.css",
                                    "../cochlea/model.py"])
def test_a_changed_source_makes_it_stale(book, source):
    path = book[0] / source
    _touch(path, time.time())
    reason = stale(book)
    assert reason and "changed since the last build" in reason
    assert path.resolve().name in reason


def test_a_source_changed_during_the_build_makes_it_stale(book):
    started = json.loads((book[0] / "_build" / book_build.STAMP_NAME).read_text())["started"]
    _touch(book[0] / "intro.md", started + 1)  # after the build started, before it ended
    assert "intro.md changed" in stale(book)


def test_no_stamp_means_no_successful_build(book):
    (book[0] / "_build" / book_build.STAMP_NAME).unlink()
    assert "no successful full build" in stale(book)


def test_a_missing_page_or_executed_notebook_makes_it_stale(book):
    (book[0] / "_build" / "jupyter_execute" / "intro.ipynb").unlink()
    assert "lacks book/_build/jupyter_execute/intro.ipynb" in stale(book)


def test_a_later_unfinished_build_makes_it_stale(book):
    _touch(book[0] / "_build" / "html" / "refs.html", time.time())
    assert "rewritten by a later build" in stale(book)


def _fake_jupyter_book(tmp_path: Path, book: Path, status: int) -> Path:
    script = tmp_path / "jupyter-book"
    script.write_text("#!/bin/sh\n"
                      f"echo '{book}/intro.md: Executing notebook using local CWD [mystnb]'\n"
                      f"echo '{book}/intro.md: Executed notebook in 1.25 seconds [mystnb]'\n"
                      f"exit {status}\n")
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return script


@pytest.mark.parametrize("status, flags, stamped", [
    (0, ("--all",), True),
    (1, ("--all",), False),   # a failed build (HTML may be left): not up to date
    (0, (), False),           # an incremental build: not a full build of every chapter
])
def test_the_stamp_is_written_only_after_a_successful_full_build(
        book, tmp_path, monkeypatch, status, flags, stamped):
    monkeypatch.setattr(book_build, "jupyter_book",
                        lambda: _fake_jupyter_book(tmp_path, book[0], status))
    stamp = book[0] / "_build" / book_build.STAMP_NAME
    result = book_build.build(flags, echo=False, book=book[0], execute=False)
    assert result.returncode == status
    assert result.executed == {"intro": 1.25}
    assert stamp.is_file() == stamped
    if stamped:
        info = json.loads(stamp.read_text())
        assert info["executed"] == {"intro": 1.25} and info["command"][-1] == "--all"
        assert "intro 1.2 s (100%)" in result.timings()
        assert stale(book) is None
    else:
        assert "no successful full build" in stale(book)


def _chapter_book(tmp_path: Path, cells: dict[str, str]) -> Path:
    book = tmp_path / "exec_book"
    book.mkdir()
    names = list(cells)
    (book / "_toc.yml").write_text(f"format: jb-book\nroot: {names[0]}\nchapters:\n"
                                   + "".join(f"  - file: {n}\n" for n in names[1:]))
    for name, code in cells.items():
        (book / f"{name}.md").write_text(NOTEBOOK.format(name)
                                         + f"\n```{{code-cell}} ipython3\n{code}\n```\n")
    return book


def test_chapters_are_executed_once_into_the_cache_that_myst_nb_reads(tmp_path):
    """Each chapter executed in a worker; MyST-NB's own lookup finds it in the cache (so
    Sphinx does not execute it again), with its outputs; cwd is the book's directory."""
    from jupyter_cache import get_cache

    book = _chapter_book(tmp_path, {"intro": "import os; print(os.path.basename(os.getcwd()))",
                                    "two": "print(6 * 7)"})
    ex = book_build.execute_chapters(book, workers=2)
    assert not ex.errors and set(ex.seconds) == {"intro", "two"}
    cache = get_cache(str(book / "_build" / book_build.CACHE_NAME))
    for name, text in (("intro", "exec_book"), ("two", "42")):
        record = cache.match_cache_notebook(book_build.read_chapter(book / f"{name}.md"))
        nb = cache.get_cache_bundle(record.pk).nb
        assert nb.cells[-1].outputs[0]["text"].strip() == text


def test_a_failing_chapter_is_reported_with_its_error(tmp_path):
    book = _chapter_book(tmp_path, {"intro": "1 / 0"})
    ex = book_build.execute_chapters(book, workers=1)
    assert list(ex.errors) == ["intro"] and "ZeroDivisionError" in ex.errors["intro"]


def test_longest_chapters_start_first_and_the_timing_chapter_runs_alone(tmp_path):
    book = _chapter_book(tmp_path, {"intro": "x = 1", "long": "\n".join(["y = 2"] * 50),
                                    "performance": "z = 3"})
    paths = {p: book / f"{p}.md" for p in ("intro", "long", "performance")}
    pages = list(paths)
    # without the last build's timings: by the length of the code
    assert book_build._execution_order(pages, {}, paths) == (["long", "intro"], ["performance"])
    timings = {"intro": 9.0, "long": 1.0, "performance": 5.0}
    assert book_build._execution_order(pages, timings, paths) == (["intro", "long"],
                                                                  ["performance"])


@pytest.mark.parametrize("sphinx_executes, returncode", [(False, 0), (True, 1)])
def test_a_chapter_that_sphinx_executes_again_fails_the_build(tmp_path, monkeypatch,
                                                              sphinx_executes, returncode):
    """The build executes the chapters first; if MyST-NB then executes one itself (its
    notebook did not match the cache), every chapter is no longer executed once: an error."""
    book = _chapter_book(tmp_path, {"intro": "x = 1"})
    (book / "_config.yml").write_text("title: t\n")
    script = tmp_path / "jupyter-book"
    line = (f"echo '{book}/intro.md: Executed notebook in 0.50 seconds [mystnb]'\n"
            if sphinx_executes else f"echo '{book}/intro.md: Using cached notebook: ID=1'\n")
    script.write_text("#!/bin/sh\n" + line + "exit 0\n")
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setattr(book_build, "jupyter_book", lambda: script)
    result = book_build.build(echo=False, book=book)
    assert result.returncode == returncode and set(result.executed) == {"intro"}
    log = result.log.read_text()
    assert ("executed intro again" in log) == sphinx_executes


def _fake_waiting_jupyter_book(tmp_path: Path, page: str) -> Path:
    """A jupyter-book that, like the book's cached_outputs extension, waits for ``page`` in
    the folder that COCHLEA_BOOK_READY names (and prints the order it was given)."""
    script = tmp_path / "jupyter-book"
    script.write_text("#!/bin/sh\n"
                      f'cat "${book_build.READY_VAR}/{book_build.ORDER_NAME}"\n'
                      f'while [ ! -e "${book_build.READY_VAR}/{book_build.GO_NAME}" ]; do\n'
                      "  sleep 0.05\ndone\necho go\n"
                      f'while [ ! -e "${book_build.READY_VAR}/{page}" ]; do\n'
                      f'  [ -e "${book_build.READY_VAR}/{page}.failed" ] && exit 3\n'
                      "  sleep 0.05\ndone\necho read\nexit 0\n")
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    return script


def test_sphinx_reads_while_the_chapters_execute_after_the_timing_chapter(tmp_path,
                                                                          monkeypatch):
    """The timing chapter runs first, with only Sphinx's start-up beside it; then Sphinx,
    told the order in which the others execute, reads each once it is in the cache."""
    book = _chapter_book(tmp_path, {"intro": "x = 1", "two": "y = 2", "performance": "z = 3"})
    (book / "_config.yml").write_text("title: t\n")
    monkeypatch.setattr(book_build, "jupyter_book",
                        lambda: _fake_waiting_jupyter_book(tmp_path, "two"))
    result = book_build.build(echo=False, book=book)
    log = result.log.read_text()
    assert result.returncode == 0, log
    assert set(result.executed) == {"intro", "two", "performance"}
    # Sphinx starts at once, reads nothing before the timing chapter is done
    assert log.index("$ ") < log.index("performance: executed") < log.index("\ngo\n")
    assert log.index("\ngo\n") < log.index("\nread\n")
    order = (book / "_build" / book_build.READY_NAME / book_build.ORDER_NAME).read_text()
    assert order.split() == ["intro", "two"] or order.split() == ["two", "intro"]


def test_one_pool_of_workers_executes_the_timing_chapter_and_then_the_others(tmp_path,
                                                                          monkeypatch):
    """Both runs share the build's worker processes, the second started (and warmed up)
    beside the timing chapter, so the others start at once when it is done."""
    book = _chapter_book(tmp_path, {"intro": "x = 1", "two": "y = 2", "performance": "z = 3"})
    (book / "_config.yml").write_text("title: t\n")
    monkeypatch.setattr(book_build, "jupyter_book",
                        lambda: _fake_waiting_jupyter_book(tmp_path, "two"))
    pools, tasks = [], []
    real = book_build._pool

    def counted(*args):
        pool = real(*args)
        submit = pool.submit
        pool.submit = lambda fn, *a: tasks.append(fn.__name__) or submit(fn, *a)
        pools.append(pool)
        return pool

    monkeypatch.setattr(book_build, "_pool", counted)
    result = book_build.build(echo=False, book=book)
    assert result.returncode == 0, result.log.read_text()
    assert len(pools) == 1 and pools[0]._max_workers == book_build.WORKERS
    assert tasks == ["_execute_one", "_warm_up", "_execute_one", "_execute_one"]


def test_sphinx_and_the_forked_kernels_yield_the_cores_to_the_timing_chapter(tmp_path,
                                                                           monkeypatch):
    """Sphinx and the kernel server, and so the other chapters' kernels, run NICENESS nicer
    than the build (at most 19); the timing chapter's kernel does not."""
    from jupyter_cache import get_cache

    show = "import os; print(os.getpriority(os.PRIO_PROCESS, 0))  # {}"  # distinct cells
    book = _chapter_book(tmp_path, {p: show.format(p) for p in ("intro", "performance")})
    (book / "_config.yml").write_text("title: t\n")
    script = _fake_waiting_jupyter_book(tmp_path, "intro")
    text = script.read_text().replace("echo go\n", "echo go\necho nice=$(nice)\n")
    script.write_text(text)
    monkeypatch.setattr(book_build, "jupyter_book", lambda: script)
    result = book_build.build(echo=False, book=book)
    log = result.log.read_text()
    assert result.returncode == 0, log
    base = os.getpriority(os.PRIO_PROCESS, 0)
    nicer = min(base + book_build.NICENESS, 19)
    assert f"\nnice={nicer}\n" in log
    cache = get_cache(str(book / "_build" / book_build.CACHE_NAME))
    for page, niceness in (("intro", nicer), ("performance", base)):
        record = cache.match_cache_notebook(book_build.read_chapter(book / f"{page}.md"))
        nb = cache.get_cache_bundle(record.pk).nb
        assert nb.cells[-1].outputs[0]["text"].strip() == str(niceness), page


def test_a_chapter_failing_while_sphinx_reads_stops_the_build(tmp_path, monkeypatch):
    book = _chapter_book(tmp_path, {"intro": "x = 1", "two": "1 / 0"})
    (book / "_config.yml").write_text("title: t\n")
    monkeypatch.setattr(book_build, "jupyter_book",
                        lambda: _fake_waiting_jupyter_book(tmp_path, "never"))
    result = book_build.build(echo=False, book=book)
    log = result.log.read_text()
    assert result.returncode == 1
    assert "ERROR: chapter two failed: ZeroDivisionError" in book_build.ANSI.sub("", log)
    assert not (book / "_build" / book_build.STAMP_NAME).exists()


# ---- book/_ext/cached_outputs.py: Sphinx waits for each chapter -------------------------
@pytest.fixture
def cached_outputs(monkeypatch, tmp_path):
    import importlib
    import sys

    monkeypatch.syspath_prepend(str(book_build.BOOK / "_ext"))
    sys.modules.pop("cached_outputs", None)
    module = importlib.import_module("cached_outputs")
    ready = tmp_path / "ready"
    ready.mkdir()
    (ready / "order").write_text("wfe\nintro\n")
    (ready / "go").touch()
    monkeypatch.setenv(module.READY_VAR, str(ready))
    assert module.READY_VAR == book_build.READY_VAR
    return module, ready


def test_the_chapters_are_read_in_the_order_they_execute(cached_outputs):
    module, _ = cached_outputs
    docnames = ["api", "intro", "refs", "wfe"]
    module._read_in_execution_order(None, None, docnames)
    assert docnames == ["api", "refs", "wfe", "intro"]


def test_a_chapter_is_read_once_it_is_ready_and_a_failed_one_stops_sphinx(cached_outputs):
    from sphinx.errors import ExtensionError

    module, ready = cached_outputs
    module._wait_for_chapter(None, "api", [""])          # not a chapter: no wait
    (ready / "wfe").touch()
    module._wait_for_chapter(None, "wfe", [""])          # ready: returns
    (ready / "intro.failed").write_text("Traceback ...\nZeroDivisionError")
    with pytest.raises(ExtensionError, match="chapter intro failed to execute"):
        module._wait_for_chapter(None, "intro", [""])


def test_without_the_variable_nothing_waits(cached_outputs, monkeypatch):
    module, _ = cached_outputs
    monkeypatch.delenv(module.READY_VAR)
    docnames = ["wfe", "api", "intro"]
    module._read_in_execution_order(None, None, docnames)
    assert docnames == ["wfe", "api", "intro"]
    module._wait_for_chapter(None, "wfe", [""])


def test_a_fresh_clone_orders_the_chapters_by_their_typical_times(tmp_path):
    """Without a last build, the committed typical times order the chapters (when they cover
    them all), not their code's length; and they cover every chapter of the book."""
    book = _chapter_book(tmp_path, {"intro": "x = 1", "long": "\n".join(["y = 2"] * 50),
                                    "performance": "z = 3"})
    paths = {p: book / f"{p}.md" for p in ("intro", "long", "performance")}
    typical = {"intro": 9.0, "long": 1.0, "performance": 5.0}
    assert book_build._execution_order(list(paths), {}, paths, typical) == (
        ["intro", "long"], ["performance"])
    assert set(book_build.notebook_paths()) <= set(book_build.typical_seconds())


def test_nothing_is_read_before_the_timing_chapters_are_done(cached_outputs, monkeypatch):
    from sphinx.errors import ExtensionError

    module, ready = cached_outputs
    (ready / "go").unlink()
    monkeypatch.setattr(module, "WAIT", 0.2)
    with pytest.raises(ExtensionError, match="the end of the chapters that time the machine "
                                             "did not come within"):
        module._read_in_execution_order(None, None, ["api", "wfe"])


def test_an_error_in_the_build_itself_stops_sphinx_instead_of_waiting(tmp_path, monkeypatch):
    """A broken worker pool (say) while Sphinx waits for the chapters: Sphinx is killed and
    the error raised, rather than both waiting for each other."""
    book = _chapter_book(tmp_path, {"intro": "x = 1", "performance": "z = 3"})
    (book / "_config.yml").write_text("title: t\n")
    monkeypatch.setattr(book_build, "jupyter_book",
                        lambda: _fake_waiting_jupyter_book(tmp_path, "never"))
    real = book_build.execute_chapters

    def broken(*args, only=None, **kwargs):
        if only and "intro" in only:
            raise RuntimeError("a process in the pool was terminated abruptly")
        return real(*args, only=only, **kwargs)

    monkeypatch.setattr(book_build, "execute_chapters", broken)
    started = time.monotonic()
    with pytest.raises(RuntimeError, match="terminated abruptly"):
        book_build.build(echo=False, book=book, timeout=120)
    # not a timing of the build: without the kill, only the 120-s watchdog would end it
    assert time.monotonic() - started < 60


@pytest.mark.parametrize("body, status, stderr", [
    ("pass", 0, ""),                                    # main returned
    ("import sys; sys.exit(0)", 0, ""),
    ("import sys; sys.exit(3)", 3, ""),                 # a failed build's status
    ("import sys; sys.exit('no book here')", 1, "no book here"),
])
def test_the_fast_exit_keeps_the_status_and_the_output(tmp_path, body, status, stderr):
    # a stand-in jupyter_book.cli.main on the path: FAST_EXIT runs it and leaves with its
    # status (os._exit skips only the interpreter's teardown), its output flushed
    cli = tmp_path / "jupyter_book" / "cli"
    cli.mkdir(parents=True)
    (tmp_path / "jupyter_book" / "__init__.py").write_text("")
    (cli / "__init__.py").write_text("")
    (cli / "main.py").write_text(f"def main():\n    print('built', end='')\n    {body}\n")
    r = subprocess.run([sys.executable, "-c", book_build.FAST_EXIT, "build", "book"],
                       capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert (r.returncode, r.stdout, r.stderr.strip()) == (status, "built", stderr)


class _Channel:
    """An IOPub channel that hands out ``messages``, then raises ``Empty`` (no message)."""

    def __init__(self, messages):
        self.messages, self.waits = list(messages), []

    async def get_msg(self, timeout=None):
        from queue import Empty

        self.waits.append(timeout)
        if not self.messages:
            raise Empty
        return self.messages.pop(0)


def _status(state: str, parent: str) -> dict:
    return {"msg_type": "status", "content": {"execution_state": state},
            "parent_header": {"msg_id": parent}}


def test_a_kernel_is_ready_at_the_idle_status_of_the_answered_request():
    """The client reads IOPub up to the idle status of the kernel_info request that was
    answered (an earlier request's status messages before it are passed over), and no
    further; without it (IOPub not yet connected) it reports that, to start over."""
    import asyncio

    messages = [_status("idle", "earlier"), _status("busy", "asked"),
                {"msg_type": "stream", "content": {}, "parent_header": {"msg_id": "asked"}},
                _status("idle", "asked"), _status("busy", "later")]
    channel = _Channel(messages)
    assert asyncio.run(book_build._read_to_idle(channel, "asked"))
    assert channel.messages == [_status("busy", "later")]       # left for the client
    assert channel.waits == [0.2] * 4
    assert not asyncio.run(book_build._read_to_idle(_Channel([_status("busy", "asked")]),
                                                    "asked"))
