"""The models and meshes the unit tests share, defined once (``from models import ...``).

pytest puts ``tests/`` on ``sys.path`` (rootdir-relative "prepend" import mode, no
``__init__.py``), so every test module imports these from here; the expensive results built
on them are session fixtures in ``conftest.py``.
"""

import math

from cochlea import BoxModel, Mesh
from cochlea.solvers.added_mass import added_mass

#: The paper's FE plate mass 0.2 kg/m² (Sec. III a), Table 1 otherwise (stiffness from 0.2).
PAPER = BoxModel(bm_mass=0.2)
#: The reading of the book's FE figures: stiffness and damping from 0.2 kg/m² plus the FE
#: grid's own long-wave added mass (cochlea.paper.study's "fe_reading").
FE_READING = BoxModel(bm_mass=0.2,
                      stiffness_mass=0.2 + added_mass(BoxModel(), Mesh()))
#: An effectively rigid BM: natural frequency 1 GHz everywhere (length_scale >> L). Its
#: compliance 2/s adds ~1e-7 of the fluid's compressibility H / (rho c^2): negligible.
RIGID = BoxModel(bm_mass=0.2, omega_base=2 * math.pi * 1e9, length_scale=1e6)
#: A uniform (x-independent) damped guide: w_n = 2 pi 1.3 kHz everywhere, zeta = 0.2.
UNIFORM = BoxModel(bm_mass=0.2, length_scale=1e6, omega_base=2 * math.pi * 1300,
                   damping_ratio=0.2)
#: The paper's mesh, 512 x (8 x 4).
PAPER_MESH = Mesh()
#: A small grid that neither warns (Delta < B / ny_bm) nor aliases at 1 kHz: for input
#: checks and quick structural tests (~20 ms per solve).
SMALL = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
