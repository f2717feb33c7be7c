"""Tests of cochlea.cli's Python entry points (the command line itself: test_cli).

pytest's doctest collection skips ``__main__.py``; its Examples are run here.
"""

import doctest

import pytest

import cochlea.cli as cli


def test_docstring_examples_run():
    result = doctest.testmod(cli, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 4 and result.failed == 0


@pytest.mark.parametrize("argv", ["figures out", [1, 2], ("figures", None)])
def test_main_rejects_argv_that_is_not_a_list_of_strings(argv):
    with pytest.raises(TypeError, match=r"argv must be None or a list of strings"):
        cli.main(argv)


def test_bad_arguments_exit_2(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["figures", "out", "--dpi", "5"])
    assert exit_.value.code == 2
    assert "--dpi: must be between 10 and 2000, got 5" in capsys.readouterr().err
