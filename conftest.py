"""pytest configuration shared by the tests and the docstring examples (doctests).

Drawing needs no display: the Agg backend is selected before anything imports pyplot, so
no doctest or test opens a window.
"""

import matplotlib

matplotlib.use("Agg")
