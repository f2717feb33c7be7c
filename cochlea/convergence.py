"""How the FE and WFE results converge with the mesh: along x and across the cross-section.

Three numbers of the book's FE reading (:mod:`cochlea.readings`) carry verdicts: the FE
response's peak place and level (:func:`cochlea.fe.peak`) and the damping threshold (the
double eigenvalue of :func:`cochlea.sweeps.exceptional_point`); the cross-section adds a
fourth, the grid's long-wave added mass (:func:`cochlea.segments.added_mass`), whose exact
limit is known (:func:`cochlea.dispersion.added_mass_exact`). :func:`across_sections`
computes them on cross-sections each twice as fine as the one before in y and z, at a fixed
``nx``; :func:`along_x` on meshes each with twice the segments, at a fixed cross-section.
The slow wave's largest ``Re k`` lies where the wave is strongly attenuated, apical of the
peak; :func:`slow_wave_window` follows it there on any mesh from a coarser mesh's wave
(the along-x study of it is :func:`cochlea.quantities.re_k_convergence`).

For a quantity ``q_i`` on the ``i``-th mesh the observed orders are
``log2(|q_i - q_{i-1}| / |q_{i+1} - q_i|)`` and the Richardson estimate of the limit from the
two finest is ``q_f + (q_f - q_c) / (2^p - 1)`` at the linear elements' order ``p = 2``
(an estimate: where the observed order is not 2, it is not the limit's error bound).

Fine faces (more than ``fe.MODES_FROM`` nodes) are solved in duct modes
(:mod:`cochlea.ducts`, equal to the block elimination to round-off) and their waves are the
few least attenuated, by Arnoldi (``wfe.analyse(n_waves=...)``, tested against the dense
path), so that 32 x 16 takes a few seconds.

Examples
--------
>>> x = np.linspace(0.0, 1.0, 11)
>>> [round(v, 6) for v in re_k_maximum(x, 5.0 - (x - 0.43) ** 2 - 1j)]   # exact: a parabola
[0.43, 5.0]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fe, sweeps, wfe
from .dispersion import added_mass_exact
from .mesh import Mesh
from .parameters import BoxModel, _freeze, _seal, check_frequency, check_instance, check_integer
from .segments import added_mass, segment_stiffness

__all__ = ["Convergence", "across_sections", "along_x", "slow_wave_window", "re_k_maximum",
           "WINDOW", "WINDOW_WAVES"]

#: Half-width of the window around the coarser mesh's largest ``Re k`` in which a finer mesh's
#: slow wave is followed, m (the maximum moves by less than 0.2 mm from 8 x 4 to 32 x 16).
WINDOW = 1.5e-3
#: Waves nearest the guide followed in a window on a fine face (the slow wave among them).
WINDOW_WAVES = 3


@dataclass(frozen=True)
class Convergence:
    """Four results of the book's FE reading on a sequence of refined meshes.

    Attributes
    ----------
    meshes : tuple of Mesh
        Coarse to fine.
    refined : str
        ``"section"`` (y and z halved from one mesh to the next) or ``"x"`` (the segments).
    peak_place : ndarray (n,)
        Place of the FE modal BM velocity's peak (:func:`cochlea.fe.peak`), m.
    peak_level : ndarray (n,)
        Its level, dB re 1 m/s per m/s of stapes velocity.
    damping_threshold : ndarray (n,)
        Damping ratio of the double eigenvalue of the slow wave and wave 2
        (:func:`cochlea.sweeps.exceptional_point`, each mesh continued from the one before).
    added_mass : ndarray (n,)
        The grid's long-wave added mass, kg/m² (it does not depend on ``nx``).
    added_mass_exact : float
        The exact 3D series it converges to across the section, kg/m².
    orders : dict
        Per quantity (the names above): the observed orders, ``n - 2`` each.
    richardson : dict
        Per quantity: the order-2 Richardson estimate from the two finest meshes.

    Built by :func:`across_sections` and :func:`along_x`; the arrays are read-only.
    """

    meshes: tuple
    refined: str
    peak_place: np.ndarray
    peak_level: np.ndarray
    damping_threshold: np.ndarray
    added_mass: np.ndarray
    added_mass_exact: float
    orders: dict
    richardson: dict

    QUANTITIES = ("peak_place", "peak_level", "damping_threshold", "added_mass")

    def __post_init__(self) -> None:
        _freeze(self, self.QUANTITIES)

    @property
    def n_face(self) -> np.ndarray:
        """Nodes per face of each mesh."""
        return np.array([m.n_face for m in self.meshes])

    @property
    def nx(self) -> np.ndarray:
        """Segments of each mesh."""
        return np.array([m.nx for m in self.meshes])

    def labels(self) -> list[str]:
        """``"8 × 4"`` (sections) or ``"nx = 512"`` (along x) for each mesh."""
        if self.refined == "section":
            return [f"{m.ny} × {m.nz}" for m in self.meshes]
        return [f"nx = {m.nx}" for m in self.meshes]


def _orders(q: np.ndarray) -> np.ndarray:
    d = np.abs(np.diff(q))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log2(d[:-1] / d[1:])


def re_k_maximum(x, k) -> tuple[float, float]:
    """Place (m) and value (rad/m) of the largest ``Re k`` of a wave ``k`` at ``x``: a
    parabola through the largest sample and its neighbours (``RuntimeError`` at an end).

    Examples
    --------
    >>> re_k_maximum([0.0, 1.0, 2.0, 3.0], [1.0, 3.0, 2.0, 0.0])
    (1.1666666666666667, 3.0416666666666665)
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(k).real
    if x.ndim != 1 or y.shape != x.shape or len(x) < 3:
        raise ValueError(f"x and k must be 1D arrays of one length >= 3, got shapes {x.shape} "
                         f"and {np.shape(k)}")
    i = int(np.argmax(y))
    if i in (0, len(y) - 1):
        raise RuntimeError(f"the largest Re k lies at an end of {x[0]:.4g}-{x[-1]:.4g} m")
    y0, y1, y2 = y[i - 1:i + 2]
    shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    return float(x[i] + shift * (x[i + 1] - x[i])), float(y1 - 0.25 * (y0 - y2) * shift)


def slow_wave_window(model: BoxModel, frequency: float, mesh: Mesh, guide):
    """The slow wave's ``(x, k)`` (m, rad/m) on ``mesh``'s own segments around its largest
    ``Re k``.

    Started :data:`WINDOW` basal of the largest ``Re k`` of ``guide`` (``(x, k)`` of a coarser
    mesh), on the column nearest the guide there, and followed apically in runs of
    ``2 WINDOW`` (each run started from the last one's wavenumber) until the largest ``Re k``
    lies at least three segments inside (or the run reaches the helicotrema): the maximum
    may move by millimetres from one cross-section to the next. On faces of more than
    ``fe.MODES_FROM`` nodes the :data:`WINDOW_WAVES` waves nearest the guide are found by
    Arnoldi (``wfe.analyse(near=...)``), else every wave.
    """
    check_instance("model", model, BoxModel)
    check_instance("mesh", mesh, Mesh)
    try:
        gx, gk = (np.asarray(g) for g in guide)
        if gx.ndim != 1 or gk.shape != gx.shape or len(gx) < 2:
            raise ValueError
    except (TypeError, ValueError):
        raise ValueError("guide must be (x, k): two 1D arrays of one length >= 2 (m, rad/m)") \
            from None
    centres = mesh.x_centres(model)
    i = int(np.searchsorted(centres, gx[int(np.argmax(gk.real))] - WINDOW))
    run = max(4, int(np.count_nonzero(np.abs(centres - centres[i] - WINDOW) <= WINDOW)))
    g = np.interp(centres[i], gx, gk.real) + 1j * np.interp(centres[i], gx, gk.imag)
    xs, ks = [], []
    while True:
        part = centres[i:i + run]
        seg = segment_stiffness(model, frequency, mesh, centres=part)
        if mesh.n_face > fe.MODES_FROM:      # the waves nearest the guide, by Arnoldi
            w = wfe.analyse(seg, n_waves=WINDOW_WAVES, near=g)
        else:
            w = wfe.analyse(seg)
        k = w.k[:, int(np.argmin(np.abs(w.k[0] - g)))]
        xs.append(part)
        ks.append(k)
        i += run
        top = int(np.argmax(np.concatenate(ks).real))
        if top < sum(map(len, ks)) - 3 or i >= len(centres):
            return np.concatenate(xs), np.concatenate(ks)
        g = k[-1]


def _study(model: BoxModel, frequency: float, meshes: list[Mesh], refined: str) -> Convergence:
    peaks, zeta = [], []
    # the double eigenvalue on the coarsest mesh is started where its waves 1 and 2 come
    # closest, each finer mesh's continued from the mesh before
    w = wfe.analyse(model, frequency, meshes[0])
    n = int(np.argmin(np.abs(w.k[:, 0] - w.k[:, 1])))
    start = (float(w.x[n]), model.damping_ratio, complex(w.k[n, 0]), complex(w.k[n, 1]))
    for mesh in meshes:
        res = fe.solve(model, frequency, mesh)
        peaks.append(fe.peak(res.x, res.v_bm))
        ep = sweeps.exceptional_point(model, frequency, mesh, start)
        zeta.append(ep.damping_ratio)
        start = (ep.x, ep.damping_ratio, ep.k * (1 + 1e-3), ep.k * (1 - 1e-3))
    values = {"peak_place": np.array([p[0] for p in peaks]),
              "peak_level": np.array([p[1] for p in peaks]),
              "damping_threshold": np.array(zeta),
              "added_mass": np.array([added_mass(model, m) for m in meshes])}
    return Convergence(
        meshes=tuple(meshes), refined=refined,
        **{name: _seal(v) for name, v in values.items()},
        added_mass_exact=added_mass_exact(model),
        orders={name: _orders(v) for name, v in values.items()},
        richardson={name: float(v[-1] + (v[-1] - v[-2]) / 3) for name, v in values.items()})


def across_sections(model: BoxModel, frequency: float = 1000.0,
                    sections=((4, 4, 4), (8, 8, 8), (16, 16, 16)),
                    nx: int = 512) -> Convergence:
    """:class:`Convergence` across refined cross-sections at ``nx`` segments.

    Parameters
    ----------
    model : BoxModel
        The FE model (the book's FE reading: ``bm_mass = 0.2`` kg/m², the stiffness from
        0.2 plus the paper grid's added mass, held fixed on every section).
    frequency : float
        Hz.
    sections : sequence of (ny_bm, ny_rest, nz)
        At least three, each twice as fine as the one before in y and z (for the orders).
    nx : int
        Segments along x, the same on every section.

    Examples
    --------
    The book's convergence chapter runs it on 8 x 4, 16 x 8 and 32 x 16; the sections must
    refine one another:

    >>> across_sections(BoxModel(bm_mass=0.2), 1000.0, ((4, 4, 4), (8, 8, 8), (12, 12, 12)))
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: sections must each be twice as fine as the one before, got ((4, 4, 4), ...
    """
    check_instance("model", model, BoxModel)
    frequency = check_frequency(frequency)
    nx = check_integer("nx", nx, 2)
    try:
        if len(sections) < 3 or any(len(s) != 3 for s in sections):
            raise ValueError("at least three triples are needed")
        meshes = [Mesh(nx, *s) for s in sections]
    except (TypeError, ValueError) as err:
        raise ValueError(f"sections must be at least three (ny_bm, ny_rest, nz) triples of a "
                         f"valid Mesh, got {sections!r}: {err}") from None
    for a, b in zip(meshes, meshes[1:], strict=False):
        if (b.ny_bm, b.ny_rest, b.nz) != (2 * a.ny_bm, 2 * a.ny_rest, 2 * a.nz):
            raise ValueError(f"sections must each be twice as fine as the one before, got "
                             f"{sections!r}")
    return _study(model, frequency, meshes, "section")


def along_x(model: BoxModel, frequency: float = 1000.0, nxs=(512, 1024, 2048),
            section=(4, 4, 4)) -> Convergence:
    """:class:`Convergence` along x: ``nxs`` segments on one cross-section.

    ``nxs``: at least three, each twice the one before; ``section``: ``(ny_bm, ny_rest,
    nz)``. The added mass is the same on every mesh (its orders are ``nan``).

    Examples
    --------
    >>> along_x(BoxModel(bm_mass=0.2), 1000.0, nxs=(512, 1000, 2048))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: nxs must be at least three integers, each twice the one before, got (512, ...
    """
    check_instance("model", model, BoxModel)
    frequency = check_frequency(frequency)
    nxs = tuple(nxs)
    if len(nxs) < 3 or any(type(n) is not int for n in nxs) or \
            any(b != 2 * a for a, b in zip(nxs, nxs[1:], strict=False)):
        raise ValueError(f"nxs must be at least three integers, each twice the one before, "
                         f"got {nxs!r}")
    try:
        if len(section) != 3:
            raise ValueError("three counts are needed")
        meshes = [Mesh(n, *section) for n in nxs]
    except (TypeError, ValueError) as err:
        raise ValueError(f"section must be an (ny_bm, ny_rest, nz) triple of a valid Mesh, "
                         f"got {section!r}: {err}") from None
    return _study(model, frequency, meshes, "x")
