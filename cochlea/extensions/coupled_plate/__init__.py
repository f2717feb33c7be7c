"""The BM as an orthotropic plate joined along x: its waves and FE model.

The paper's BM is locally reacting: its plate slices are not joined along x. Here they are
joined into the orthotropic strip of :mod:`cochlea.extensions.plate_strip` (stiffness ratio
``e = D_x / D_y``, Huber's twisting term, simply supported edges). A reader types the public
names from here (``coupled_plate.solve`` is :func:`cochlea.extensions.coupled_plate.fe.solve`);
each is defined once, in the module of its concept:

* :mod:`cochlea.extensions.coupled_plate.section`: a uniform cross-section's waves, the
  semi-analytic (SAFE) eigenproblem in ``k^2`` (the WFE's ``Delta -> 0`` limit), which of
  them propagate, and the in-vacuo plate's flexural wave;
* :mod:`cochlea.extensions.coupled_plate.fe`: the whole, non-uniform cochlea's segments with
  the plate edge's unknowns on their faces (:class:`~cochlea.extensions.coupled_plate.fe.Faces`,
  built by :func:`~cochlea.extensions.coupled_plate.fe.faces`, or by
  :func:`~cochlea.extensions.coupled_plate.fe.faces_of` from the paper's condensed segments),
  their FE response and its power balance;
* :mod:`cochlea.extensions.coupled_plate.waves`: every segment's WFE waves, tracked along x,
  and the FE response split into them.
"""

from . import fe, section, waves
from .fe import Faces, Response, faces, faces_of, power_balance, solve
from .section import (
    beam_matrices,
    flexural_wavenumber,
    propagating,
    propagating_waves,
    wavenumbers,
)
from .waves import FaceWaves, analyse, decompose, wfe_wavenumbers

__all__ = ["beam_matrices", "wavenumbers", "wfe_wavenumbers", "propagating",
           "propagating_waves", "Faces", "faces", "faces_of", "Response", "solve",
           "power_balance", "FaceWaves", "analyse", "decompose", "flexural_wavenumber",
           "fe", "section", "waves"]
