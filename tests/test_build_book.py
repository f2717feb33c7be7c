"""``tools/build_book.py`` on a tiny book: what it executes again, a failing chapter, a build.

The book (in a temporary folder, with a stand-in package under ``cochlea/``) has two notebook
chapters of one code cell each and a plain page.
"""

from __future__ import annotations

import build_book  # tools/build_book.py (tests/conftest.py puts tools/ on sys.path)
import pytest

FRONT = ("---\njupytext:\n  text_representation:\n    format_name: myst\n"
         "kernelspec:\n  name: python3\n  display_name: Python 3\n---\n\n")


def chapter(book, name: str, code: str, prose: str = "") -> None:
    (book / f"{name}.md").write_text(f"{FRONT}# {name}\n{prose}\n```{{code-cell}} ipython3\n"
                                     f"{code}\n```\n")


@pytest.fixture
def book(tmp_path):
    book, package = tmp_path / "book", tmp_path / "cochlea" / "sub"
    book.mkdir()
    package.mkdir(parents=True)
    (package / "model.py").write_text("A = 1\n")
    (book / "_config.yml").write_text("title: tiny\nexecute:\n  execute_notebooks: cache\n"
                                      "  timeout: 60\n")
    (book / "_toc.yml").write_text("format: jb-book\nroot: intro\nchapters:\n  - file: two\n"
                                   "  - file: plain\n")
    chapter(book, "intro", "print(6 * 7)")
    chapter(book, "two", "import os; print(os.getcwd())")
    (book / "plain.md").write_text("# Plain\n\nNo code.\n")
    return book


def executions(book) -> set[str]:
    seconds, failed = build_book.execute(book, book.parent)
    assert not failed
    return set(seconds)


def test_only_what_changed_is_executed_again(book):
    assert executions(book) == {"intro", "two"}
    assert build_book.executed(book / "two.md", book).cells[-1].outputs[0].text.strip() == (
        str(book))                                       # in the book's folder
    assert executions(book) == set()                     # nothing changed
    chapter(book, "intro", "print(6 * 7)", "Prose only.\n")
    assert executions(book) == set()                     # the code cells did not change
    chapter(book, "two", "print(7)")
    assert executions(book) == {"two"}                   # a changed chapter: itself alone
    (book.parent / "cochlea" / "sub" / "model.py").write_text("A = 2\n")
    assert executions(book) == {"intro", "two"}          # a package module (at any depth): all
    assert executions(book) == set()


def test_a_failing_cell_fails_the_build_with_its_traceback(book, capsys):
    chapter(book, "two", "1 / 0")
    assert build_book.build(book, book.parent) == 1
    out, err = capsys.readouterr()
    assert "two: FAILED" in out and "ZeroDivisionError" in out and "1 / 0" in out
    assert "two failed" in err
    assert not (book / "_build" / "html").exists()       # Sphinx did not run
    assert not build_book.current(book, book.parent)


def test_the_book_renders_from_the_cache_and_a_rebuild_does_nothing(book, capfd):
    chapter(book, "two", "print(open('../cochlea/sub/model.py').read())")
    assert build_book.build(book, book.parent) == 0
    out = capfd.readouterr().out
    assert "intro: executed" in out and "two: executed" in out
    assert "Using cached notebook" in out and "Executing notebook" not in out  # not by Sphinx
    assert "42" in (book / "_build" / "html" / "intro.html").read_text()
    assert build_book.current(book, book.parent)
    assert build_book.build(book, book.parent) == 0
    assert "nothing to do" in capfd.readouterr().out
    (book.parent / "cochlea" / "sub" / "model.py").write_text("A = 2\n")   # the package only:
    assert build_book.build(book, book.parent) == 0      # what Sphinx read is kept, but not
    assert "0 added, 2 changed" in capfd.readouterr().out and "A = 2" in (  # the executed
        book / "_build" / "html" / "two.html").read_text()
    (book / "plain.md").write_text("# Plain\n\nEdited.\n")
    assert not build_book.current(book, book.parent)     # any source of the book counts


def test_a_chapter_meets_a_fresh_kernel_but_for_its_imported_modules(book, monkeypatch):
    monkeypatch.setattr(build_book, "WORKERS", 1)        # both chapters in one kernel
    chapter(book, "intro", "import json, warnings, numpy\njson.seen = 1\nname = 2\n"
                           "numpy.set_printoptions(precision=2)\nwarnings.simplefilter('ignore')")
    chapter(book, "two", "import json, warnings, numpy\nprint(getattr(json, 'seen', 0), "
                         "'name' in globals(), numpy.get_printoptions()['precision'], "
                         "warnings.filters[0][:3] == ('ignore', None, Warning))")
    assert executions(book) == {"intro", "two"}
    out = build_book.executed(book / "two.md", book).cells[-1].outputs[0].text.split()
    assert out == ["1", "False", "8", "False"]          # the kernel was reused, and reset
