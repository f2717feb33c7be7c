"""The discretisation: element matrices, a face's fluid matrices and duct modes, the segments'
condensed dynamic stiffness (Eqs. 15-25).
"""

from . import elements, section, segments

__all__ = ["elements", "section", "segments"]
