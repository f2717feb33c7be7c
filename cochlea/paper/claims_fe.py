"""The claims on the full FE model of Sec. III a: the grid's added mass against Sec. II's
(Eq. 8) and the exact 3D value, the place of the response peak, and the response on half the
longitudinal elements (256 segments instead of 512).

Each compute function ``f(study, reading) -> float`` returns its value in the unit of the
sentence it quotes (:data:`cochlea.paper.sentences.SENTENCES`: millimetres, dB, ratios, as
the paper states them); the :func:`~cochlea.paper.claim_registry.claim` decorator enters its
claims in the registry, and :func:`cochlea.paper.claims.check` judges them.
"""

from __future__ import annotations

import warnings

from ..discretisation.segments import PlateWarning
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..solvers.added_mass import added_mass
from . import quantities as q
from .claim_registry import claim

__all__: list[str] = []


@claim(sentence="fe_added_mass", chapter="full_fe",
       meaning="the grid's added mass over Sec. II's as the paper states it (Eq. 8 with its "
               "factor 2, about 0.27 kg/m²)",
       expect={"fe_added_mass_eq8": "not reproduced", "fe_added_mass_eq8@1ch-moving": "reading"})
def _fe_added_vs_eq8(study, reading):
    chambers = study.model(("fe", reading)).chambers
    return study.fe_added_mass(chambers=chambers) / added_mass(BoxModel(), method="eq8")


@claim(sentence="peak_22", chapter="full_fe",
       meaning="the place of the FE response peak",
       expect={"peak": "not reproduced",
               "peak@figures": "not reproduced",
               "peak@1ch-added": "not reproduced"})
def _peak(study, reading):
    return q.peak_place(study, case=reading)


def _on_half_mesh(study, reading, quantity):
    m = study.mesh
    half = Mesh(nx=m.nx // 2, ny_bm=m.ny_bm, ny_rest=m.ny_rest, nz=m.nz)
    with warnings.catch_warnings():
        # On 256 segments the BM slices are longer than the plate elements are wide, and the
        # non-conforming ACM slice has a spurious mode 2% below its radial one (PlateWarning).
        # The stiffness is calibrated on the slice's compliance, that mode's share included
        # (segments.radial_stiffness); the full FE chapter explains this in prose.
        warnings.simplefilter("ignore", PlateWarning)
        return quantity(study, case=reading, mesh=half)


@claim(sentence="nx256_place", chapter="full_fe",
       meaning="|peak place on 256 segments − on 512|",
       expect={"nx256_place": "reproduced", "nx256_place@figures": "reading"})
def _nx256_place(study, reading):
    return abs(q.peak_place(study, case=reading) - _on_half_mesh(study, reading, q.peak_place))


@claim(sentence="nx256_level", chapter="full_fe",
       meaning="|peak level on 256 segments − on 512|",
       expect={"nx256_level": "reproduced", "nx256_level@figures": "reading"})
def _nx256_level(study, reading):
    return abs(q.peak_level(study, case=reading) - _on_half_mesh(study, reading, q.peak_level))
