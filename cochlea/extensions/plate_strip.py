"""The BM as an orthotropic plate strip coupled along its length, in vacuo.

The paper's BM is locally reacting: its plate slices are not joined along x. Joined, they
make one orthotropic plate strip of width ``B``, simply supported along ``y = 0`` and
``y = B`` (``w = 0``, free rotation, as the slices are): the model :class:`PlateStrip`,
with the strain energy per area

    U = (D_y / 2) [ e w_xx^2 + w_yy^2 + 2 sqrt(e) w_xy^2 ]

(no Poisson coupling, as the package's plate; ``e = D_x / D_y`` the longitudinal-to-radial
bending stiffness ratio; the twisting term is Huber's ``2 H = 2 sqrt(D_x D_y)``, which is
the isotropic plate's at ``e = 1``; ``e = 0`` leaves the slices uncoupled). A wave
``w = sin(n pi y / B) exp(-i k x)`` then obeys the closed-form dispersion relation

    D_y (sqrt(e) k^2 + q_n^2)^2 = m w^2,     q_n = n pi / B,

so ``k^2 = (+- sqrt(m w^2 / D_y) - q_n^2) / sqrt(e)``: one propagating pair above the
mode's cut-on ``w_n = q_n^2 sqrt(D_y / m)`` and one evanescent pair. :func:`wavenumbers`
computes the same waves with the wave finite element method on the package's ACM plate
elements (a slice of ``n_elements`` across, length ``Delta``, its two edges the WFE faces),
and :func:`closed_form` the relation above. With the fluid the plate's unknowns sit on the
WFE face beside the pressures: :func:`cochlea.extensions.coupled_plate.fe.faces`.

Examples
--------
>>> import numpy as np
>>> from cochlea import plate_strip
>>> strip = plate_strip.PlateStrip(ratio=0.1, bm_width=0.3e-3, mass=0.2, bending=1e-9)
>>> f = 2 * strip.cut_on                                          # Hz, twice the cut-on
>>> k_wfe = plate_strip.wavenumbers(strip, f, n_elements=8, length=strip.bm_width / 16)
>>> k_exact = plate_strip.closed_form(strip, f)[0]
>>> bool(abs(k_wfe[np.argmin(abs(k_wfe - k_exact))] / k_exact - 1) < 1e-2)   # 0.56 %
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..base.blas import limit_threads
from ..base.validation import check_frequency, check_instance, check_integer, check_real
from ..discretisation.elements import acm_shape

__all__ = ["PlateStrip", "orthotropic_plate", "wavenumbers", "closed_form"]


@dataclass(frozen=True)
class PlateStrip:
    """The in-vacuo orthotropic plate strip, simply supported along both edges, SI units.

    Parameters
    ----------
    ratio : float
        ``e = D_x / D_y``, the longitudinal-to-radial bending stiffness ratio, dimensionless,
        finite and > 0 (at 0 the slices are uncoupled: no wave along x).
    bm_width : float
        Strip width ``B``, m, > 0.
    mass : float
        Mass per area ``m``, kg/m², > 0.
    bending : float
        Radial bending stiffness ``D_y``, N m, > 0.

    Examples
    --------
    >>> strip = PlateStrip(ratio=1.0, bm_width=0.3e-3, mass=0.2, bending=1e-9)
    >>> round(strip.cut_on)                     # Hz, the first radial mode's
    1234
    >>> PlateStrip(ratio=0.0, bm_width=0.3e-3, mass=0.2, bending=1e-9)
    Traceback (most recent call last):
    ...
    ValueError: ratio must be > 0.0, got 0.0
    """

    ratio: float
    bm_width: float
    mass: float
    bending: float

    def __post_init__(self) -> None:
        for name in ("ratio", "bm_width", "mass", "bending"):
            object.__setattr__(self, name, check_real(name, getattr(self, name), 0.0,
                                                      open_low=True))

    @property
    def cut_on(self) -> float:
        """The first radial mode's cut-on ``(pi / B)^2 sqrt(D_y / m) / (2 pi)``, Hz."""
        return (math.pi / self.bm_width) ** 2 * math.sqrt(self.bending / self.mass) / (2 * math.pi)


def _ratio(ratio) -> float:
    return check_real("ratio", ratio, 0.0)


def orthotropic_plate(ax: float, by: float, ratio: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness (for ``D_y = 1`` N m) and mass (for 1 kg/m²) of an orthotropic ACM plate.

    ``K = int [e w_xx^2 + w_yy^2 + 2 sqrt(e) w_xy^2] dA``, ``M = int N N^T dA`` (4 x 4
    Gauss points: exact); sides ``ax``, ``by`` in m; ``ratio`` ``e = D_x / D_y`` finite and
    ``>= 0``. At ``e = 1`` it is :func:`cochlea.discretisation.elements.acm_plate` with ``poisson =
    0``.

    Examples
    --------
    >>> from cochlea import elements
    >>> k, m = orthotropic_plate(1e-4, 2e-4, 1.0)
    >>> bool(np.allclose(k, elements.acm_plate(1e-4, 2e-4)[0]))
    True
    """
    ax = check_real("ax", ax, 0.0, open_low=True)
    by = check_real("by", by, 0.0, open_low=True)
    e = _ratio(ratio)
    g, w = np.polynomial.legendre.leggauss(4)
    g, w = (g + 1) / 2, w / 2
    s, t = np.meshgrid(g, g, indexing="ij")
    wt = np.outer(w, w) * ax * by
    n = acm_shape(s, t, ax, by)
    nxx, nyy, nxy = (acm_shape(s, t, ax, by, ds=ds, dt=dt) for ds, dt in ((2, 0), (0, 2), (1, 1)))

    def gram(a, b):
        return np.einsum("ij,ija,ijb->ab", wt, a, b)

    k = e * gram(nxx, nxx) + gram(nyy, nyy) + 2 * math.sqrt(e) * gram(nxy, nxy)
    return k, gram(n, n)


def _slice(length: float, width: float, n_elements: int, ratio: float, scaled: bool = True):
    """The strip slice's K, M on its free DOFs, left-face DOFs first, and the face size.

    The free DOFs are those of :func:`cochlea.discretisation.elements.bm_slice` in its order (node
    ``ix (ny + 1) + iy``, then ``w, dw/dx, dw/dy``), so that its fluid coupling applies;
    ``scaled``: rotations times the element width (conditioning), else as they are.
    """
    ny = n_elements
    ke, me = orthotropic_plate(length, width / ny, ratio)
    n_dof = 3 * 2 * (ny + 1)
    k = np.zeros((n_dof, n_dof))
    m = np.zeros((n_dof, n_dof))
    for e in range(ny):
        nodes = [ix * (ny + 1) + iy for ix, iy in [(0, e), (1, e), (1, e + 1), (0, e + 1)]]
        dofs = np.array([3 * nid + j for nid in nodes for j in range(3)])
        k[np.ix_(dofs, dofs)] += ke
        m[np.ix_(dofs, dofs)] += me
    # simple supports along y = 0 and y = B: w = 0 and dw/dx = 0 at the edge nodes
    fixed = {3 * (ix * (ny + 1) + iy) + j for ix in (0, 1) for iy in (0, ny) for j in (0, 1)}
    free = np.array([i for i in range(n_dof) if i not in fixed])
    # DOFs (w, h dw/dx, h dw/dy) with h the element width: the same units, better conditioned
    scale = np.tile([1.0, width / ny, width / ny] if scaled else [1.0] * 3, 2 * (ny + 1))[free]
    k = k[np.ix_(free, free)] / np.outer(scale, scale)
    m = m[np.ix_(free, free)] / np.outer(scale, scale)
    return k, m, len(free) // 2


@limit_threads
def wavenumbers(strip: PlateStrip, frequency: float, *, n_elements: int = 8,
                length: float | None = None) -> np.ndarray:
    """WFE wavenumbers of the in-vacuo orthotropic strip, forward (``|lambda| <= 1``), rad/m.

    The slice's dynamic stiffness ``D = D_y K - w^2 m M`` joins its left and right faces
    (all its DOFs); a wave ``q_(n+1) = lambda q_n`` satisfies
    ``(D_RL / lambda + D_LL + D_RR + lambda D_LR) q = 0``, a quadratic eigenproblem solved
    in its companion (linearised) form with LAPACK ``zggev``; ``k = i log(lambda) / Delta``,
    least attenuated first, propagating ones with ``Re k > 0``.

    Parameters
    ----------
    strip : PlateStrip
    frequency : float
        Hz.
    n_elements : int
        ACM elements across the width (>= 1).
    length : float, optional
        Slice length ``Delta``, m; default ``B / (2 n_elements)``.
    """
    check_instance("strip", strip, PlateStrip)
    e, b, mass, bending = strip.ratio, strip.bm_width, strip.mass, strip.bending
    omega = 2 * math.pi * check_frequency(frequency)
    ny = check_integer("n_elements", n_elements, 1)
    delta = b / (2 * ny) if length is None else check_real("length", length, 0.0,
                                                            open_low=True)
    k, m, nf = _slice(delta, b, ny, e)
    d = bending * k - omega**2 * mass * m
    dll, dlr, drl, drr = d[:nf, :nf], d[:nf, nf:], d[nf:, :nf], d[nf:, nf:]
    eye, zero = np.eye(nf), np.zeros((nf, nf))
    a = np.block([[zero, eye], [-drl, -(dll + drr)]])
    bmat = np.block([[eye, zero], [zero, dlr]])
    lam = scipy.linalg.eigvals(a, bmat)
    lam = lam[np.isfinite(lam) & (lam != 0)]
    kk = 1j * np.log(lam.astype(complex)) / delta
    # forward: decaying (Im k < 0), or propagating (|lambda| = 1 to the eigenproblem's
    # accuracy, ~1e-9 here) with Re k > 0
    prop = np.abs(np.abs(lam) - 1) < 1e-6
    fwd = np.where(prop, kk.real > 0, np.abs(lam) < 1)
    kk = kk[fwd]
    return kk[np.argsort(-kk.imag, kind="stable")]


def closed_form(strip: PlateStrip, frequency: float, *, n: int = 1) -> np.ndarray:
    """The two forward roots of ``D_y (sqrt(e) k^2 + q_n^2)^2 = m w^2``, rad/m.

    ``[propagating or evanescent, evanescent]``: ``k^2 = (+- sqrt(m w^2 / D_y) - q_n^2) /
    sqrt(e)``, each with ``Im k <= 0`` and ``Re k >= 0``; ``frequency`` in Hz, ``n >= 1``
    the radial order.

    Examples
    --------
    >>> k = closed_form(PlateStrip(ratio=1.0, bm_width=0.3e-3, mass=0.2, bending=1e-9), 1e3)
    >>> bool(k[1].real == 0 and k[1].imag < 0)
    True
    """
    check_instance("strip", strip, PlateStrip)
    e, b, mass, bending = strip.ratio, strip.bm_width, strip.mass, strip.bending
    omega = 2 * math.pi * check_frequency(frequency)
    q2 = (check_integer("n", n, 1) * math.pi / b) ** 2
    root = math.sqrt(mass * omega**2 / bending)
    k2 = np.array([root - q2, -root - q2], dtype=complex) / math.sqrt(e)
    k = np.sqrt(k2)
    k = np.where(k.imag > 0, -k, k)
    return np.where((k.imag == 0) & (k.real < 0), -k, k)
