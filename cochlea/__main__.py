"""``python -m cochlea``: the command line (:mod:`cochlea.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
