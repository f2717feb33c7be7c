"""The book build that ``make book``, ``make test`` and the tests share, and its freshness.

One build command, ``jupyter-book build book --warningiserror --keep-going --all``, run by
:func:`build`. After a *successful full* (``--all``) build it writes the stamp
``book/_build/.build-ok`` (JSON: when the build started, how long each chapter took to
execute); it removes the stamp before every build, so a failed build, which with
``--keep-going`` may still leave HTML behind, never counts as up to date.

:func:`stale_reason` says why the build in ``book/_build`` cannot be used as it is, or
returns None when it is up to date: the stamp exists, no source (every ``book/*.md``,
``_toc.yml``, ``_config.yml``, ``references.bib``, ``book/_ext/*.py``, the files under
``book/_static/``, ``cochlea/*.py``)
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

import json
import os
import re
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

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
            *sorted(package.glob("*.py"))]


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


def command(flags: list[str] | tuple[str, ...] = (FULL,)) -> list[str]:
    return [str(jupyter_book()), *COMMAND, *flags]


def build(flags: list[str] | tuple[str, ...] = (FULL,), *, echo: bool = True,
          progress: bool = False, timeout: float | None = None,
          book: Path = BOOK) -> BuildResult:
    """Build the book; write the stamp only after a successful full build."""
    build_dir = book / "_build"
    build_dir.mkdir(parents=True, exist_ok=True)
    stamp, log = build_dir / STAMP_NAME, build_dir / LOG_NAME
    stamp.unlink(missing_ok=True)
    cmd = command(flags)
    env = dict(os.environ, JUPYTER_PREFER_ENV_PATH="1",
               PATH=f"{Path(cmd[0]).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    for var in THREAD_VARS:
        env.setdefault(var, "1")  # many small matrices: threaded BLAS only oversubscribes
    started = time.time()
    t0 = time.monotonic()
    executed: dict[str, float] = {}
    timed_out = threading.Event()
    with open(log, "w", encoding="utf-8") as fh:
        fh.write("$ " + " ".join(cmd) + "\n")
        with subprocess.Popen(cmd, cwd=book.parent, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, errors="replace") as proc:
            assert proc.stdout is not None

            def kill():
                timed_out.set()
                proc.kill()

            watchdog = threading.Timer(timeout, kill) if timeout is not None else None
            if watchdog is not None:
                watchdog.start()
            try:
                for line in proc.stdout:
                    fh.write(line)
                    if echo:
                        sys.stdout.write(line)
                        sys.stdout.flush()
                    m = EXECUTED.match(ANSI.sub("", line))
                    if m:
                        name = _page_name(Path(m["path"]), book)
                        executed[name] = float(m["seconds"])
                        if progress:
                            print(f"  {name}: executed in {executed[name]:.1f} s", flush=True)
            finally:
                returncode = proc.wait()
                if watchdog is not None:
                    watchdog.cancel()
        if timed_out.is_set():
            fh.write(f"\nkilled after {timeout} s\n")
            returncode = returncode or -9
    seconds = time.monotonic() - t0
    if returncode == 0 and FULL in flags:
        stamp.write_text(json.dumps({"started": started, "seconds": round(seconds, 1),
                                     "command": cmd[1:], "executed": executed}, indent=1)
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
