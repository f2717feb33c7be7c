r"""Both chambers explicitly: the fast wave, the round window, and what the mirror hides.

The rest of the package models one chamber and its mirror image (``BoxModel.chambers``).
Here the scala vestibuli (SV, ``0 <= z <= H_SV``) and the scala tympani (ST,
``-H_ST <= z <= 0``) are both meshed, and the BM is loaded by ``p_SV - p_ST``. For equal
chambers the antisymmetric fields (``p_ST = -p_SV``) are the mirrored model's exactly and the
symmetric ones a rigid duct's, whatever the BM does: the fast wave.

A reader types the public names from here (``chambers.solve`` is
:func:`cochlea.extensions.chambers.fe.solve`); each is defined once, in the module of its
concept:

* :mod:`cochlea.extensions.chambers.model`: the model (heights, round window, helicotrema:
  :class:`~cochlea.extensions.chambers.model.TwoChamberModel`), its mirrored counterpart,
  and the condensed segments of both chambers (Eq. 25,
  :func:`~cochlea.extensions.chambers.model.two_chamber_segments`);
* :mod:`cochlea.extensions.chambers.fe`: the FE response (Eqs. 18-22,
  :func:`~cochlea.extensions.chambers.fe.solve`: the symmetric and antisymmetric fields
  eliminated apart, or one elimination of both chambers' faces), its power balance, and the
  round window's stiffness swept;
* :mod:`cochlea.extensions.chambers.waves`: the WFE waves of every segment (Eqs. 26-32,
  :func:`~cochlea.extensions.chambers.waves.analyse`), the FE response split into them
  (Eqs. 33-38, :func:`~cochlea.extensions.chambers.waves.decompose`), and their match to
  sets of reference waves;
* :mod:`cochlea.extensions.chambers.analytic`: the closed forms: the fast (plane) wave and
  the rigid duct's waves on the grid, the long-wave two-duct model's fast and slow waves,
  and the factor by which the fluid's compression scales the mirrored response.
"""

from . import analytic, fe, model, waves
from .analytic import (
    compression_factor,
    long_wave_wavenumbers,
    plane_wavenumber,
    rigid_duct_wavenumbers,
)
from .fe import TwoChamberResult, power_balance, round_window_sweep, solve
from .model import TwoChamberModel, TwoChamberSegments, mirrored, two_chamber_segments
from .waves import TwoChamberWaves, analyse, decompose, wave_set_mismatch

__all__ = ["TwoChamberModel", "TwoChamberSegments", "TwoChamberResult", "TwoChamberWaves",
           "two_chamber_segments", "solve", "analyse", "decompose", "plane_wavenumber",
           "rigid_duct_wavenumbers", "long_wave_wavenumbers", "mirrored", "power_balance",
           "compression_factor", "round_window_sweep", "wave_set_mismatch",
           "analytic", "fe", "model", "waves"]
