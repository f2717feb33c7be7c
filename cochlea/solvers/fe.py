"""Sec. III a: the full 3D finite element model of the box cochlea (Eqs. 15-22).

The segments' condensed dynamic stiffnesses ``D~(n)`` (Eq. 25,
:mod:`cochlea.discretisation.segments`) are joined face to face into one block-tridiagonal system
for the pressures of all ``(nx + 1) n_face`` nodes. The stapes drives the ``x = 0`` face with a
uniform normal fluid velocity ``V_s`` (nodal flux ``q = i w rho V_s int N dS``), the pressure is
zero on the helicotrema face ``x = L``, all other walls are rigid. The system is solved by a
block elimination (below), then the plate displacements are recovered (Eq. 24) and the modal
BM velocity formed (Eq. 22). :func:`solve_many` solves several frequencies at once (a
sweep's chunk), on small faces in stacked LAPACK calls.

The solver is a block-tridiagonal (block Thomas) elimination over the faces, with LAPACK's
partially pivoted LU (``gesv``) on each ``n_face`` square block, each face's blocks assembled
as they are needed: O(nx n_face^3), about 65 ms on the paper's mesh with one BLAS thread
(measured on the book's build machine; one ``gesv`` and one ``zgemm`` of the 45-node face
per face, near their floor), against about 0.35 s for a general sparse LU (SuperLU) of the
same matrix. :func:`system_matrix` gives the assembled sparse matrix for checks.

The same elimination can run in the rigid-duct modes of the face (``method="modes"``,
:mod:`cochlea.solvers.duct_modes`), where the fluid is diagonal and each Schur complement is
diagonal plus low rank, compressed and then refined against the exact operator:
``O(nx n_face r^2)`` with a rank ``r`` well below ``n_face`` on fine cross-sections, equal to
the block elimination to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from ..base.blas import limit_threads
from ..base.validation import _check_shapes, _freeze, _seal, check_array, check_instance
from ..discretisation.elements import assemble_1d
from ..discretisation.section import cross_section
from ..discretisation.segments import Segments, plate_modes, resolve, stapes_flux
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from . import duct_modes

__all__ = ["FEResult", "solve", "solve_many", "system_matrix", "system_blocks",
           "block_tridiagonal_solve", "peak", "power_balance", "MODES_FROM", "BATCHED_UP_TO",
           "BATCH_BYTES"]


@dataclass(frozen=True)
class FEResult:
    """The full FE response at one frequency, for a unit stapes velocity (1 m/s).

    Attributes
    ----------
    x : ndarray (nx,)
        Segment (element) centres, m.
    v_bm : ndarray (nx,)
        Modal BM velocity (Eq. 22) of each slice, m/s per m/s of stapes velocity.
    pressure : ndarray (nx + 1, n_face)
        Nodal pressure in the modelled chamber, Pa per m/s (zero on the last face).
    w : ndarray (nx, n_plate)
        Plate DOFs of each slice (displacements m, rotations rad), per m/s.
    segments : Segments
        The segment matrices the model was built from (shared with the WFE).

    The arrays are read-only (``ValueError`` on writing); writable arrays given by a caller
    are copied first. Their shapes are checked against ``segments.mesh``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> res = fe.solve(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> res.v_bm.shape, res.pressure.shape, res.v_bm.flags.writeable
    ((256,), (257, 6), False)
    """

    x: np.ndarray
    v_bm: np.ndarray
    pressure: np.ndarray
    w: np.ndarray
    segments: Segments

    def __post_init__(self) -> None:
        check_instance("segments", self.segments, Segments,
                       "the Segments of cochlea.segments.segment_stiffness")
        _freeze(self, ("x", "v_bm", "pressure", "w"))
        mesh = self.segments.mesh
        n_plate = self.segments.recovery.shape[1]
        _check_shapes(self, (("x", (mesh.nx,)), ("v_bm", (mesh.nx,)),
                             ("pressure", (mesh.nx + 1, mesh.n_face)), ("w", (mesh.nx, n_plate))),
                      f" for mesh {mesh}")

    @property
    def frequency(self) -> float:
        """Hz."""
        return self.segments.frequency

    def face_flux(self) -> tuple[np.ndarray, np.ndarray]:
        """Nodal fluxes ``(q_L(n), q_R(n))`` of every segment, Eq. (25) (``q = D~ p``).

        Examples
        --------
        >>> from cochlea import BoxModel, Mesh, fe
        >>> res = fe.solve(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1,
        ...                nz=1))
        >>> q_l, q_r = res.face_flux()
        >>> bool(np.allclose(q_r[:-1], -q_l[1:]))   # flux balance at the inner faces
        True
        """
        seg = self.segments
        nf = seg.mesh.n_face
        p = np.concatenate([self.pressure[:-1], self.pressure[1:]], axis=1)   # (nx, 2 nf)
        q = p @ seg.fluid.T
        q[:, seg.bm_index] += np.einsum("nij,nj->ni", seg.bm, p[:, seg.bm_index])
        return q[:, :nf], q[:, nf:]


def _segments(seg) -> Segments:
    return check_instance("seg", seg, Segments,
                          "the Segments of cochlea.segments.segment_stiffness")


def system_matrix(seg: Segments) -> sp.csc_matrix:
    """The global dynamic stiffness of the joined segments, helicotrema face removed.

    The fluid part is ``Kx(x)Myz + Mx(x)(Kyz - k0^2 Myz)`` with the global 1D matrices
    along x (the Kronecker form of joining identical fluid segments); the segments' BM
    blocks are added on their nodes. Complex symmetric, ``nx n_face`` square.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, segments
    >>> seg = segments.segment_stiffness(BoxModel(bm_mass=0.2), 1000.0,
    ...                                  Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> system_matrix(seg).shape
    (1536, 1536)
    """
    _segments(seg)
    mesh, model = seg.mesh, seg.model
    nf, nx = mesh.n_face, mesh.nx
    cs = cross_section(model, mesh)
    kx, mx = assemble_1d(mesh.x_nodes(model))
    k0sq = (seg.omega / model.sound_speed) ** 2
    kx = sp.diags([np.diag(kx, -1), np.diag(kx), np.diag(kx, 1)], [-1, 0, 1])
    mx = sp.diags([np.diag(mx, -1), np.diag(mx), np.diag(mx, 1)], [-1, 0, 1])
    myz = sp.csr_matrix(cs.mass)
    fluid = sp.kron(kx, myz) + sp.kron(mx, sp.csr_matrix(cs.stiffness - k0sq * cs.mass))
    # BM blocks
    base = np.arange(nx)[:, None] * nf + seg.bm_index[None, :]            # (nx, nb)
    rows = np.broadcast_to(base[:, :, None], seg.bm.shape).ravel()
    cols = np.broadcast_to(base[:, None, :], seg.bm.shape).ravel()
    n = (nx + 1) * nf
    bm = sp.coo_matrix((seg.bm.ravel(), (rows, cols)), shape=(n, n))
    a = (fluid.astype(complex) + bm).tocsc()
    keep = nx * nf  # p = 0 on the helicotrema face x = L
    return a[:keep, :keep]


def system_blocks(seg: Segments) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal and upper blocks of the global block-tridiagonal system (helicotrema removed).

    One diagonal block per face: ``diag[i] = D~_RR(i-1) + D~_LL(i)`` and
    ``upper[i] = D~_LR(i)`` (the lower blocks are their transposes, the system being complex
    symmetric). Shapes ``(nx, n_face, n_face)`` and ``(nx - 1, n_face, n_face)``: the
    blocks of :func:`system_matrix`, for :func:`block_tridiagonal_solve`. (One segment's
    own blocks are :func:`cochlea.discretisation.segments.segment_stiffness`'s.)

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, segments
    >>> seg = segments.segment_stiffness(BoxModel(bm_mass=0.2), 1000.0,
    ...                                  Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> [b.shape for b in system_blocks(seg)]
    [(256, 6, 6), (255, 6, 6)]
    """
    _segments(seg)
    nf, nx = seg.mesh.n_face, seg.mesh.nx
    f = seg.fluid.astype(complex)
    nb = len(seg.bm_index) // 2
    node = seg.mesh.bm_face_nodes
    ix = np.ix_(node, node)
    diag = np.broadcast_to(f[:nf, :nf] + f[nf:, nf:], (nx, nf, nf)).copy()
    diag[0] = f[:nf, :nf]
    diag[(slice(None), *ix)] += seg.bm[:, :nb, :nb]
    diag[(slice(1, None), *ix)] += seg.bm[:-1, nb:, nb:]
    upper = np.broadcast_to(f[:nf, nf:], (nx - 1, nf, nf)).copy()
    upper[(slice(None), *ix)] += seg.bm[:-1, :nb, nb:]
    return diag, upper


@limit_threads
def block_tridiagonal_solve(diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve a complex-symmetric block-tridiagonal system by block elimination.

    ``diag`` (N, m, m), ``upper`` (N-1, m, m) with lower blocks ``upper[i].T``, ``rhs``
    (N, m). Each step solves one ``m x (m + 1)`` system with LAPACK ``gesv`` (partial
    pivoting within the block). Only the shapes are checked (the entries are not scanned).

    Examples
    --------
    >>> diag = np.tile(4 * np.eye(2), (3, 1, 1))
    >>> upper = np.tile(np.eye(2), (2, 1, 1))
    >>> x = block_tridiagonal_solve(diag, upper, np.ones((3, 2)))
    >>> bool(np.allclose(4 * x[0] + x[1], 1))
    True
    """
    rhs = check_array("rhs", rhs, ndim=2, dtype=complex, finite=False)
    n, m = rhs.shape
    diag = check_array("diag", diag, (n, m, m), dtype=complex, finite=False)
    upper = check_array("upper", upper, (n - 1, m, m), dtype=complex, finite=False)
    if n < 1 or m < 1:
        raise ValueError(f"rhs must have at least one block row and column, got shape "
                         f"{rhs.shape}")
    g = np.empty((n - 1, m, m), dtype=complex)
    y = np.empty((n, m), dtype=complex)
    b = np.empty((m, m + 1), dtype=complex, order="F")
    a = diag[0].copy()
    r = rhs[0]
    for i in range(n - 1):
        b[:, :m], b[:, m] = upper[i], r
        sol = _gesv(a, b, overwrite_a=True)[2]
        g[i], y[i] = sol[:, :m], sol[:, m]
        lower = upper[i].T
        a = diag[i + 1] - lower @ g[i]
        r = rhs[i + 1] - lower @ y[i]
    return _back_substitute(g, y, a, r)


#: LAPACK's partially pivoted LU solve, called directly (numpy's wrapper costs about as much
#: as the 45 x 45 factorisation itself on the paper's face)
_gesv = scipy.linalg.lapack.get_lapack_funcs(("gesv",), dtype=np.complex128)[0]


def _back_substitute(g, y, a, r):
    """The block Thomas back substitution ``x_i = y_i - G_i x_{i+1}`` (last: ``a x = r``)."""
    x = np.empty((len(y), len(r)), dtype=complex)
    x[-1] = np.linalg.solve(a, r)
    for i in range(len(y) - 2, -1, -1):
        x[i] = y[i] - g[i] @ x[i + 1]
    return x


def _solve_blocks(seg: Segments) -> np.ndarray:
    """The block elimination of :func:`block_tridiagonal_solve` on the joined segments, each
    face's blocks assembled when they are needed (the fluid's, the same on every face, plus
    the BM's on its ``n_bm`` nodes) instead of stacked first: the same operations on the
    same numbers, without writing and reading ``2 nx n_face^2`` stacked entries. Returns the
    nodal pressures ``(nx + 1, n_face)`` for a unit stapes velocity, zero on the last face."""
    mesh = seg.mesh
    nf, nx, nb = mesh.n_face, mesh.nx, mesh.ny_bm + 1
    f = seg.fluid.astype(complex)
    # the BM nodes are every (nz + 1)-th node of a face from 0: a strided view, not a gather
    step = mesh.nz + 1
    nodes = slice(0, (nb - 1) * step + 1, step)
    sub = (nodes, nodes)
    inner, up = f[:nf, :nf] + f[nf:, nf:], f[:nf, nf:]
    bm = seg.bm
    g = np.empty((nx - 1, nf, nf), dtype=complex)
    y = np.empty((nx, nf), dtype=complex)
    b = np.empty((nf, nf + 1), dtype=complex, order="F")
    a = f[:nf, :nf].copy()
    a[sub] += bm[0, :nb, :nb]
    r = stapes_flux(seg.model, seg.frequency, mesh).astype(complex)
    for i in range(nx - 1):
        b[:, :nf] = up
        b[sub] += bm[i, :nb, nb:]                      # upper block of face i
        b[:, nf] = r
        sol = _gesv(a, b, overwrite_a=True)[2]
        g[i], y[i] = sol[:, :nf], sol[:, nf]
        lower = b[:, :nf].T
        a = inner - lower @ g[i]
        a[sub] += bm[i + 1, :nb, :nb] + bm[i, nb:, nb:]
        r = -(lower @ y[i])
    x = _back_substitute(g, y, a, r)
    return np.vstack([x, np.zeros((1, nf), dtype=complex)])


def _solve_blocks_many(segs: list[Segments]) -> np.ndarray:
    """:func:`_solve_blocks` for several frequencies at once, on one model and mesh.

    The same elimination, each face's step one stacked LAPACK ``gesv`` and one stacked
    product over the frequencies (numpy's batched ``solve`` and ``matmul``), with the Python
    work of a face paid once for all of them; equal to :func:`_solve_blocks` to round-off
    (other LAPACK and BLAS calls, the same operations). Returns the pressures
    ``(len(segs), nx + 1, n_face)``."""
    mesh = segs[0].mesh
    nf, nx, nb, n = mesh.n_face, mesh.nx, mesh.ny_bm + 1, len(segs)
    f = np.stack([s.fluid for s in segs])      # (n, 2 n_face, 2 n_face), real
    step = mesh.nz + 1
    nodes = slice(0, (nb - 1) * step + 1, step)
    sub = (slice(None), nodes, nodes)
    inner, up = f[:, :nf, :nf] + f[:, nf:, nf:], f[:, :nf, nf:]
    bm = np.stack([s.bm for s in segs])        # (n, nx, 2 nb, 2 nb)
    g = np.empty((nx - 1, n, nf, nf), dtype=complex)
    y = np.empty((nx, n, nf), dtype=complex)
    b = np.empty((n, nf, nf + 1), dtype=complex)
    a = f[:, :nf, :nf].astype(complex)
    a[sub] += bm[:, 0, :nb, :nb]
    r = np.array([stapes_flux(s.model, s.frequency, mesh) for s in segs], dtype=complex)
    for i in range(nx - 1):
        b[:, :, :nf] = up
        b[sub] += bm[:, i, :nb, nb:]
        b[:, :, nf] = r
        sol = np.linalg.solve(a, b)
        g[i], y[i] = sol[:, :, :nf], sol[:, :, nf]
        lower = b[:, :, :nf].transpose(0, 2, 1)
        a = inner - lower @ g[i]
        a[sub] += bm[:, i + 1, :nb, :nb] + bm[:, i, nb:, nb:]
        r = -(lower @ y[i][:, :, None])[:, :, 0]
    x = np.empty((nx + 1, n, nf), dtype=complex)
    x[-1] = 0.0
    x[-2] = np.linalg.solve(a, r[:, :, None])[:, :, 0]
    for i in range(nx - 2, -1, -1):
        x[i] = y[i] - (g[i] @ x[i + 1][:, :, None])[:, :, 0]
    return x.transpose(1, 0, 2)


#: :func:`solve_many` eliminates the frequencies together on faces of at most this many
#: nodes: the measured crossover (one BLAS thread, 512 segments, 16 frequencies: the stacked
#: elimination 4.2 times as fast on 6 nodes, 1.9 on 15, 1.2 on 21, 0.9 on 28 and 0.75 on the
#: paper's 45, where one ``gesv`` a face already outweighs the Python work around it).
BATCHED_UP_TO = 24

#: Bytes of the stacked Schur solutions ``G`` that one batch of :func:`solve_many` holds
#: (each frequency's: ``16 (nx - 1) n_face^2``, 4.6 MB on 512 segments of 24 nodes).
BATCH_BYTES = 64 * 2**20


@limit_threads
def solve_many(model: BoxModel, frequencies, mesh: Mesh | None = None, *,
               method: str = "auto") -> list[FEResult]:
    """The full FE response at each of ``frequencies``: :func:`~cochlea.solvers.fe.solve` for each,
    faster.

    On faces of at most :data:`BATCHED_UP_TO` nodes, with the block elimination
    (``method="blocks"`` or ``"auto"``), the frequencies are eliminated together, in batches
    whose stacked Schur solutions fit in :data:`BATCH_BYTES`: each face's step is one
    stacked LAPACK call over the batch instead of one call for each frequency (the same
    operations, equal to :func:`solve`'s to round-off). On such small faces the calls' own
    cost outweighs their work, so this is up to several times faster (a sweep's chunk,
    :func:`cochlea.studies.sweeps.sweep`, on a coarse cross-section). Larger faces are solved one
    frequency at a time.

    Parameters
    ----------
    model : BoxModel
    frequencies : sequence of float
        Hz, each finite and positive; at least one.
    mesh : Mesh, optional
        The grid (default ``Mesh()``, the paper's).
    method : str
        As for :func:`solve`.

    Returns
    -------
    list of FEResult
        One for each frequency, in order; each equal to ``solve(model, f, mesh, method)``
        to round-off.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> results = fe.solve_many(BoxModel(bm_mass=0.2), [500.0, 1000.0], mesh)
    >>> [round(fe.peak(r.x, r.v_bm)[0] * 1e3, 1) for r in results]   # peak places, mm
    [22.2, 17.3]
    """
    check_instance("model", model, BoxModel)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    freqs = check_array("frequencies", frequencies, ndim=1)
    if len(freqs) == 0 or np.any(freqs <= 0):
        raise ValueError(f"frequencies must be at least one frequency, each > 0 Hz, got "
                         f"{frequencies!r}")
    if method not in ("auto", "modes", "blocks"):
        raise ValueError(f"method must be 'auto', 'modes' or 'blocks', got {method!r}")
    if _choose(method, mesh) == "modes" or mesh.n_face > BATCHED_UP_TO:
        return [solve(model, float(f), mesh, method=method) for f in freqs]
    duct_modes._check_memory(mesh, "blocks")
    batch = max(1, BATCH_BYTES // (16 * (mesh.nx - 1) * mesh.n_face ** 2))
    out: list[FEResult] = []
    for start in range(0, len(freqs), batch):
        segs = [resolve(model, float(f), mesh, "fe.solve_many")
                for f in freqs[start:start + batch]]
        for seg, pressure in zip(segs, _solve_blocks_many(segs), strict=True):
            out.append(_result(seg, pressure))
    return out


def _result(segments: Segments, pressure: np.ndarray) -> FEResult:
    """The :class:`FEResult` of the nodal pressures of ``segments``' system."""
    if not np.all(np.isfinite(pressure)):
        raise ValueError(
            f"the FE system at frequency={segments.frequency!r} Hz gave a non-finite solution "
            "(singular system?)"
        )
    w = segments.bm_displacement(pressure[:-1], pressure[1:])
    v = segments.modal_velocity(w)
    return FEResult(x=segments.x, v_bm=_seal(v), pressure=_seal(pressure), w=_seal(w),
                    segments=segments)


@limit_threads
def solve(model: BoxModel | Segments, frequency: float | None = None,
          mesh: Mesh | None = None, *, method: str = "auto") -> FEResult:
    """The full FE response to a unit stapes velocity.

    Call it as ``solve(seg)`` with the :class:`~cochlea.discretisation.segments.Segments` of
    :func:`cochlea.discretisation.segments.segment_stiffness` (the object the FE and the WFE share),
    or as ``solve(model, frequency, mesh=None)``, which builds them.

    Parameters
    ----------
    model : BoxModel or Segments
        The box model (the paper's FE uses ``bm_mass = 0.2`` kg/m²), or its segments.
    frequency : float
        Hz, finite and positive; only with a ``BoxModel``.
    mesh : Mesh, optional
        The grid (default ``Mesh()``, the paper's 512 x (8 x 4)); only with a ``BoxModel``.
    method : str
        ``"blocks"``: the block elimination over the faces (below), ``O(nx n_face^3)``;
        ``"modes"``: the same elimination in the rigid-duct modes of the face, each Schur
        complement diagonal plus low rank (:mod:`cochlea.solvers.duct_modes`, compressed, then
        refined to round-off), ``O(nx n_face r^2)``;
        the two agree to round-off. ``"auto"`` (default): ``"modes"`` for faces of more
        than :data:`MODES_FROM` nodes, where it is the faster, else ``"blocks"``.

    Returns
    -------
    FEResult

    Raises
    ------
    TypeError
        For a first argument that is neither, or arguments the segments already fix.
    ValueError
        For bad input, or if the solution is not finite (a singular system).
    MemoryError
        If the solve would need more memory than is available (checked before allocating:
        :func:`cochlea.solvers.duct_modes.memory_estimate` against
        :func:`~cochlea.solvers.duct_modes.available_memory`).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> res = fe.solve(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> x_peak, level = fe.peak(res.x, res.v_bm)
    >>> round(x_peak * 1e3, 1), round(level, 1)   # mm, dB re 1 (a coarse cross-section)
    (17.3, 19.1)
    """
    if method not in ("auto", "modes", "blocks"):
        raise ValueError(f"method must be 'auto', 'modes' or 'blocks', got {method!r}")
    if isinstance(model, BoxModel) and frequency is not None:
        # refuse a mesh too fine for the memory before the segments are built
        grid = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
        duct_modes._check_memory(grid, _choose(method, grid))
    segments = resolve(model, frequency, mesh, "fe.solve")
    if segments.n != segments.mesh.nx:
        raise ValueError(f"fe.solve joins the mesh's nx = {segments.mesh.nx} segments; these "
                         f"segments were built at {segments.n} other centres (centres=...)")
    model, mesh = segments.model, segments.mesh
    method = _choose(method, mesh)
    duct_modes._check_memory(mesh, method)
    if method == "modes":
        pressure = duct_modes.solve_pressure(duct_modes.duct_segments(segments)).pressure
    else:
        pressure = _solve_blocks(segments)
    return _result(segments, pressure)


#: Faces of more nodes than this are solved in duct modes by ``method="auto"`` — the
#: measured crossover (one BLAS thread, 512 segments: on 10 x 5, 66 nodes, the block
#: elimination takes 0.15 s and the duct modes 0.27 s; on 12 x 6, 91 nodes, 0.35 s and
#: 0.31 s; on 16 x 8, 153 nodes, 1.2 s and 0.44 s).
MODES_FROM = 80


def _choose(method: str, mesh: Mesh) -> str:
    if method != "auto":
        return method
    return "modes" if mesh.n_face > MODES_FROM else "blocks"


def peak(x, v) -> tuple[float, float]:
    """Position (m) and level (dB re 1) of the maximum of ``|v|``, parabolic in dB.

    A parabola through the largest sample of ``20 log10 |v|`` and its two neighbours
    places the peak between grid points (error O(Delta^3) for a smooth peak; the grid is
    taken as locally uniform). ``x``: finite, strictly increasing positions (m); ``v``:
    finite values at ``x``, not all zero. A peak at an end sample is returned as it is.

    Examples
    --------
    >>> x = np.linspace(0.0, 1.0, 11)
    >>> x_peak, level = peak(x, 10 ** (1 - (x - 0.43) ** 2))
    >>> round(x_peak, 6), round(level, 6)           # exact for a parabola in dB
    (0.43, 20.0)
    """
    x = check_array("x", x, ndim=1)
    v = check_array("v", v, (len(x),), dtype=complex)
    if len(x) == 0 or not np.any(v):
        raise ValueError("v must hold at least one non-zero value (its level is in dB)")
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must be strictly increasing")
    with np.errstate(divide="ignore"):
        level = 20 * np.log10(np.abs(v))
    i = int(np.argmax(level))
    if i == 0 or i == len(x) - 1 or not np.isfinite(level[i - 1] + level[i + 1]):
        return float(x[i]), float(level[i])
    y0, y1, y2 = level[i - 1:i + 2]
    h = x[i + 1] - x[i]
    denom = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / denom if denom != 0 else 0.0
    return float(x[i] + shift * h), float(y1 - 0.25 * (y0 - y2) * shift)


@limit_threads
def power_balance(res: FEResult) -> tuple[float, float]:
    """Time-averaged power from the stapes and power dissipated in the BM, W.

    The stapes face of the modelled chamber receives ``(1/2) Re(p^H int N V_s dS)``; for
    ``model.chambers = 2`` the mirrored chamber, with pressure ``-p`` and velocity ``-V_s``
    at its window, the same. The plate dissipates ``(w eta / 2) sum_n D(n) w(n)^H K w(n)``
    (hysteretic damping ``K (1 + i eta)``; for another partition, ``eta D(n)`` is the
    imaginary part of its complex bending stiffness, which an active BM makes negative).
    Returns ``(the chambers' input, dissipated)``; the fluid is lossless, so they are
    equal. The balance holds for either chamber count (each is a consistent model): it
    checks that the plate's load and the fluid's source carry the same factor, not which
    chamber count is right.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, fe
    >>> res = fe.solve(BoxModel(bm_mass=0.2), 1000.0, Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1))
    >>> p_in, p_diss = fe.power_balance(res)
    >>> bool(abs(p_in / p_diss - 1) < 1e-8)
    True
    """
    check_instance("res", res, FEResult, "the FEResult of cochlea.fe.solve")
    seg = res.segments
    model, mesh = seg.model, seg.mesh
    area = cross_section(model, mesh).face_area
    p_in = 0.5 * float(np.real(np.conj(res.pressure[0]) @ area))   # unit stapes velocity
    sl = plate_modes(model, mesh)[0]
    energy = np.einsum("ni,ij,nj->n", res.w.conj(), sl.stiffness, res.w).real
    p_diss = 0.5 * seg.omega * float(np.sum(_plate_loss(seg) * energy))
    return model.chambers * p_in, p_diss


def _plate_loss(seg: Segments) -> np.ndarray:
    """``Im`` of each segment's complex bending factor: ``D(n) eta`` for the passive plate,
    whatever its partition's complex stiffness (:func:`cochlea.model.partition.plate_stiffness`)
    for another, negative where an active BM feeds power in. Per unit of ``K``."""
    from ..discretisation.segments import radial_stiffness
    from ..model.partition import plate_stiffness

    sl = plate_modes(seg.model, seg.mesh)[0]
    return np.imag(plate_stiffness(seg.model, seg.frequency, seg.x)) / radial_stiffness(sl)
