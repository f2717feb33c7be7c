"""cochlea: the wave finite element analysis of the passive cochlea.

A reproducible edition of "A Wave Finite Element Analysis of the Passive Cochlea":
Table 1 parameters, the analytic dispersion relation (Sec. II), the 3D box-model finite
element model (Sec. III a), the wave finite element method (Sec. III b) and the
decomposition of the finite element response into waves (Sec. IV).
"""

__version__ = "0.1.0"

from . import (  # noqa: E402  (the public modules)
    blas,
    chambers,
    claims,
    click,
    coupled,
    decomposition,
    dispersion,
    ducts,
    elements,
    fe,
    mesh,
    onedim,
    outlook,
    parameters,
    partition,
    quantities,
    readings,
    safe,
    scaling,
    segments,
    statespace,
    strip,
    study,
    sweeps,
    tuning,
    wfe,
    wkb,
)
from .blas import blas_threads  # noqa: E402
from .mesh import Mesh  # noqa: E402
from .parameters import BoxModel  # noqa: E402
from .readings import Reading  # noqa: E402
from .study import Study  # noqa: E402

__all__ = ["BoxModel", "Mesh", "Reading", "Study", "blas", "blas_threads", "chambers", "claims",
           "click", "coupled", "decomposition", "dispersion", "ducts", "elements", "fe", "mesh",
           "onedim", "outlook",
           "parameters", "partition", "quantities", "readings", "safe", "scaling", "segments",
           "statespace", "strip", "study", "sweeps", "tuning", "wfe", "wkb", "__version__"]
