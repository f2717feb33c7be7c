"""The package's own infrastructure: validation at the boundary and the hot paths' BLAS
threads.
"""

from . import blas, validation, version

__all__ = ["blas", "validation", "version"]
