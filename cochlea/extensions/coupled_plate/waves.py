"""The joined plate's waves: every segment's WFE waves, tracked along x, and the decomposition.

The waves of the segments of :class:`cochlea.extensions.coupled_plate.fe.Faces` (Eqs. 26-32):
a pencil of size ``m + n_odd`` for the face's ``m`` unknowns, ``n_odd`` of them the rotations
``dw/dx`` that change sign under the segment's mirror (:func:`analyse`), tracked along x as
:func:`cochlea.solvers.wfe.analyse` does; :func:`decompose` splits the FE response of
:func:`cochlea.extensions.coupled_plate.fe.solve` into them (Eqs. 33-38). One uniform
segment's waves, :func:`wfe_wavenumbers` (rad/m), converge to the cross-section's
(:func:`cochlea.extensions.coupled_plate.section.wavenumbers`) as ``Delta -> 0``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ...base.blas import limit_threads
from ...base.validation import (
    _check_shapes,
    _freeze,
    _seal,
    check_array,
    check_index,
    check_instance,
    check_integer,
    check_real,
)
from ...model.mesh import Mesh
from ...model.parameters import BoxModel
from ...solvers.decomposition import Decomposition
from ...solvers.wfe import AliasingWarning
from ...solvers.wfe_eigen import _eig, _forward_lambda, _forward_waves, _track
from .fe import Faces, Response, _faces, faces
from .section import _section_inputs

__all__ = ["wfe_wavenumbers", "FaceWaves", "analyse", "decompose"]


@limit_threads
def wfe_wavenumbers(model: BoxModel, frequency: float, x: float, ratio: float, *,
                    mesh: Mesh | None = None, length: float | None = None) -> np.ndarray:
    """Forward WFE wavenumbers of one segment with the joined plate's unknowns on its faces.

    The segment of :func:`cochlea.extensions.coupled_plate.fe.faces` at ``x`` (length
    ``Delta``, the model's section there, taken as uniform), its face unknowns the pressures
    *and* the plate edge's ``w, dw/dx, dw/dy``, its waves those of :func:`analyse` (the
    pencil of ``_pairs``); ``k = i log(lambda) / Delta``, ``|lambda| < 1``, least attenuated
    first. Arguments as :func:`cochlea.extensions.coupled_plate.section.wavenumbers`
    (``ratio > 0``); ``length`` ``Delta`` in m, default ``B / (2 ny_bm)``. As ``Delta -> 0``
    the roots converge to
    :func:`cochlea.extensions.coupled_plate.section.wavenumbers` at second order.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> from cochlea.extensions.coupled_plate import wavenumbers
    >>> m = BoxModel(bm_mass=0.2, stiffness_mass=0.644)
    >>> k = wfe_wavenumbers(m, 1000.0, 10e-3, 0.1)
    >>> bool(abs(k[0] / wavenumbers(m, 1000.0, 10e-3, 0.1)[0] - 1) < 1e-3)
    True
    """
    _, x, e, mesh = _section_inputs(model, frequency, x, ratio, mesh)
    delta = (model.bm_width / (2 * mesh.ny_bm) if length is None
             else check_real("length", length, 0.0, open_low=True))
    k = _pairs(faces(model, frequency, e, mesh, centres=[x], length=delta))[0][0]
    return k[np.argsort(-k.imag, kind="stable")]


@dataclass(frozen=True)
class FaceWaves:
    """The waves of every segment of :class:`~cochlea.extensions.coupled_plate.fe.Faces`.

    Forward waves tracked along x, as :class:`cochlea.solvers.wfe.Waves`, with a face of ``m``
    unknowns; a wave's backward partner has the mirrored shape (``dw/dx`` of opposite sign), so
    both are kept. The ``n`` segments analysed are ``faces``' segments ``index`` (all, or every
    few: :func:`analyse`).

    Attributes
    ----------
    x : ndarray (n,)
        Segment centres, m.
    index : ndarray of int (n,)
        Which of ``faces``' segments these are.
    k : ndarray (n, m)
        Forward wavenumbers (Eq. 32), rad/m; column 0 least attenuated at the base.
    lam : ndarray (n, m)
        ``lambda = exp(-i k Delta)``, ``|lambda| <= 1``.
    phi, phi_backward : ndarray (n, m, m)
        Left-face unknowns of each forward / backward wave (unit 2-norm forward).
    q_forward, q_backward : ndarray (n, m, m)
        Their left-face loads ``(D_LL + lambda^{+-1} D_LR) phi``.
    norm : ndarray (n, m)
        ``q_backward^T phi - phi_backward^T q_forward``: the symplectic normalisation.
    faces : Faces

    The arrays are read-only; their shapes are checked.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> waves = analyse(faces(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)),
    ...                 every=16)
    >>> waves.index[:3].tolist(), waves.k.shape
    ([0, 16, 32], (32, 13))
    >>> odd = waves.faces.odd                      # dw/dx: of opposite sign going back
    >>> bool(np.allclose(waves.phi_backward[:, odd], -waves.phi[:, odd]))
    True
    """

    x: np.ndarray
    index: np.ndarray
    k: np.ndarray
    lam: np.ndarray
    phi: np.ndarray
    phi_backward: np.ndarray
    q_forward: np.ndarray
    q_backward: np.ndarray
    norm: np.ndarray
    faces: Faces

    def __post_init__(self) -> None:
        _faces(self.faces)
        _freeze(self, ("x", "index", "k", "lam", "phi", "phi_backward", "q_forward",
                       "q_backward", "norm"))
        n, m = len(self.index), self.faces.n_unknowns
        _check_shapes(self, (("x", (n,)), ("k", (n, m)), ("lam", (n, m)), ("norm", (n, m)),
                             *((a, (n, m, m)) for a in ("phi", "phi_backward", "q_forward",
                                                        "q_backward"))))

    def amplitudes(self, u: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forward and backward amplitudes ``(n, m)`` of the face states ``[u; f]``
        ``(n, m)`` (Eqs. 34-36), by the closed-form left eigenvectors."""
        shape = self.k.shape
        u = check_array("u", u, shape, dtype=complex, finite=False)
        f = check_array("f", f, shape, dtype=complex, finite=False)
        pu = np.einsum("nkj,nk->nj", self.q_backward, u)
        pf = np.einsum("nkj,nk->nj", self.phi_backward, f)
        qu = np.einsum("nkj,nk->nj", self.q_forward, u)
        qf = np.einsum("nkj,nk->nj", self.phi, f)
        return (pu - pf) / self.norm, (qf - qu) / self.norm

    def bm_velocity(self, which: str = "forward") -> np.ndarray:
        """Modal BM velocity (Eq. 22) of each wave with its unknowns ``phi`` on the left
        face and ``lambda^{+-1} phi`` on the right, ``(n, m)``."""
        if which not in ("forward", "backward"):
            raise ValueError(f"which must be 'forward' or 'backward', got {which!r}")
        phi, lam = ((self.phi, self.lam) if which == "forward"
                    else (self.phi_backward, 1 / self.lam))
        w = self.faces.slice_dofs(phi, phi * lam[:, None, :], self.index)
        return self.faces.modal_velocity(w)

    def share(self, dec: Decomposition, column: int, window) -> float:
        """RMS share of forward wave ``column`` in the FE response over ``window`` (m):
        ``||v_column|| / ||v_total||`` on the segment centres inside it."""
        column = check_index("column", column, self.k.shape[1])
        sel = (dec.x > window[0]) & (dec.x < window[1])
        if not sel.any():
            raise ValueError(f"window must hold at least one segment centre, got {window}")
        return float(np.linalg.norm(dec.forward[sel, column])
                     / np.linalg.norm(dec.total[sel]))


def _pairs(faces: Faces, index=slice(None)):
    """Untracked forward waves of every segment: ``k, lam, phi, phi_b, qf, qb, norm``.

    Without odd unknowns (the locally reacting segments) this is
    :func:`cochlea.solvers.wfe_eigen._forward_waves`, Zhong's half-size problem. With them (``P``
    the mirror, ``-1`` on the odd unknowns), ``D_RR = P D_LL P`` and ``D_RL = P D_LR P``, the
    wave condition divided by ``lambda`` splits into even (E) and odd (O) unknowns,

        [[S_E + mu A, eta B], [eta C, S_O + mu D]] phi = 0,

    ``mu = lambda + 1/lambda = 2 + nu``, ``eta = lambda - 1/lambda``, ``S = D_LL + P D_LL P``
    and ``[[A, B], [C, D]] = D_LR``. With ``phi_O = eta chi`` and ``xi = nu chi`` it is the
    linear pencil of size ``m + n_odd``

        [[2 s_E, 0, 4 B], [C, 2 s_O, 0], [0, 0, I]] z = -nu [[A, 0, B], [0, D, 0], [0, -I, 0]] z,

    (``s = D_LL + D_LR``, formed without cancellation), solved for ``1 / nu`` (LAPACK
    ``zgeev`` on the batch); its ``n_odd`` infinite ``nu`` (the zero ``1 / nu`` of smallest
    modulus) are dropped. The forward wave has ``phi_O = eta chi``, its backward partner
    ``-eta chi``.
    """
    m = faces.n_unknowns
    ll, c = faces.left_blocks(index)
    s = faces.sums(index)
    what = f"the WFE eigenproblem at frequency={faces.frequency} Hz"
    odd = faces.odd
    if odd.size == 0:
        k, lam, phi, qf, qb, norm = _forward_waves(ll, c, s, faces.delta, what)
        return k, lam, phi, phi, qf, qb, norm
    even = np.setdiff1d(np.arange(m), odd)
    ne, no = len(even), len(odd)
    n = len(ll)
    ix = np.ix_
    l0 = np.zeros((n, m + no, m + no), dtype=complex)
    l1 = np.zeros_like(l0)
    e_, o_, x_ = np.arange(ne), ne + np.arange(no), m + np.arange(no)
    l0[(slice(None), *ix(e_, e_))] = 2 * s[(slice(None), *ix(even, even))]
    l0[(slice(None), *ix(e_, x_))] = 4 * c[(slice(None), *ix(even, odd))]
    l0[(slice(None), *ix(o_, e_))] = c[(slice(None), *ix(odd, even))]
    l0[(slice(None), *ix(o_, o_))] = 2 * s[(slice(None), *ix(odd, odd))]
    l0[:, x_, x_] = 1
    l1[(slice(None), *ix(e_, e_))] = c[(slice(None), *ix(even, even))]
    l1[(slice(None), *ix(e_, x_))] = c[(slice(None), *ix(even, odd))]
    l1[(slice(None), *ix(o_, o_))] = c[(slice(None), *ix(odd, odd))]
    l1[:, x_, o_] = -1
    theta, z = _eig(-np.linalg.solve(l0, l1))
    keep = np.sort(np.argsort(-np.abs(theta), axis=1)[:, :m], axis=1)
    theta = np.take_along_axis(theta, keep, axis=1)
    z = np.take_along_axis(z, keep[:, None, :], axis=2)
    lam, log_lam = _forward_lambda(1 / theta)
    eta = (lam - 1 / lam)[:, None, :]
    p_e, p_o = z[:, e_], eta * z[:, o_]
    scale = np.sqrt(np.sum(np.abs(p_e) ** 2, axis=1) + np.sum(np.abs(p_o) ** 2, axis=1))
    p_e, p_o = p_e / scale[:, None, :], p_o / scale[:, None, :]
    phi = np.zeros((n, m, m), dtype=complex)
    phi[:, even] = p_e
    phi_b = phi.copy()
    phi[:, odd], phi_b[:, odd] = p_o, -p_o
    # D phi = D_E phi_E + D_O phi_O and D phi_b = D_E phi_E - D_O phi_O
    ll_e, ll_o = ll[:, :, even] @ p_e, ll[:, :, odd] @ p_o
    c_e, c_o = c[:, :, even] @ p_e, c[:, :, odd] @ p_o
    lam_ = lam[:, None, :]
    qf = ll_e + ll_o + lam_ * (c_e + c_o)
    qb = ll_e - ll_o + (c_e - c_o) / lam_
    norm = np.sum(qb * phi, axis=1) - np.sum(phi_b * qf, axis=1)
    k = 1j * log_lam / faces.delta
    if not np.all(np.isfinite(k)):
        raise ValueError(f"{what} gave non-finite wavenumbers (singular segment matrices?)")
    return k, lam, phi, phi_b, qf, qb, norm


@limit_threads
def analyse(faces: Faces, *, track: bool = True, every: int = 1) -> FaceWaves:
    """Wavenumbers and wave shapes of every segment (Eqs. 26-32), tracked along x.

    The waves of :class:`cochlea.extensions.coupled_plate.fe.Faces` (the pencil of
    ``_pairs``), followed from segment to segment as :func:`cochlea.solvers.wfe.analyse` does
    (its assignment on the left-right eigenvector products), column 0 the least attenuated at
    the base. ``track=False``: each segment's own order by ``Im k``.
    ``every`` (an integer >= 1): analyse the segments ``0, every, 2 every, ...`` only (the
    cost is proportional to their number; each segment's waves are its own, so that
    :func:`decompose` splits the response at those segments exactly; the tracking then
    steps ``every`` segments at a time).

    Warns
    -----
    AliasingWarning
        If a resolved wave (``|lambda| > 1/2``) has ``|Re k| Delta > pi/2``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> joined = faces(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1))
    >>> waves = analyse(joined)
    >>> waves.k.shape, bool(np.all(waves.k.imag <= 0))
    ((512, 13), True)
    """
    _faces(faces)
    if not isinstance(track, bool | np.bool_):
        raise TypeError(f"track must be True or False, got {type(track).__name__} {track!r}")
    every = check_integer("every", every, 1)
    index = np.arange(0, len(faces.x), every)
    k, lam, phi, phi_b, qf, qb, norm = _pairs(faces, index)
    order0 = np.argsort(-k[0].imag, kind="stable")
    order = (_track(phi, qf, qb, norm, order0, phi_b) if track
             else np.argsort(-k.imag, axis=1, kind="stable"))
    take = np.take_along_axis
    cols = order[:, None, :]
    k_t = take(k, order, axis=1)
    resolved = np.abs(take(lam, order, axis=1)) > 0.5
    if np.any(resolved & (np.abs(k_t.real) * faces.delta > np.pi / 2)):
        warnings.warn(
            f"a resolved wave has |Re k| Delta > pi/2 at frequency={faces.frequency} Hz, "
            f"ratio={faces.ratio}: fewer than 4 elements per wavelength (the plate's "
            "flexural wave, whose wavenumber grows as ratio^(-1/4)); refine the mesh (nx)",
            AliasingWarning, stacklevel=2)
    return FaceWaves(x=_seal(faces.x[index]), index=_seal(index),
                     k=_seal(take(k, order, axis=1)),
                     lam=_seal(take(lam, order, axis=1)), phi=_seal(take(phi, cols, axis=2)),
                     phi_backward=_seal(take(phi_b, cols, axis=2)),
                     q_forward=_seal(take(qf, cols, axis=2)),
                     q_backward=_seal(take(qb, cols, axis=2)),
                     norm=_seal(take(norm, order, axis=1)), faces=faces)


@limit_threads
def decompose(res: Response, waves: FaceWaves | None = None) -> Decomposition:
    """The FE response split into its waves (Eqs. 33-38), as
    :func:`cochlea.solvers.decomposition.decompose`: the state ``[u_R; -f_R]`` on each segment's
    right face, its amplitudes, and each wave's modal BM velocity; at the segments
    ``waves`` holds (:attr:`FaceWaves.index`: all, or every few).

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> from cochlea.extensions.coupled_plate import solve
    >>> model = BoxModel(bm_mass=0.2, stiffness_mass=0.644)     # the FE figures' reading
    >>> res = solve(faces(model, 1e3, 1.0, Mesh(nx=512, ny_bm=2, ny_rest=1, nz=1)))
    >>> bool(decompose(res).residual() < 1e-8)
    True
    """
    check_instance("res", res, Response, "the Response of cochlea.coupled_plate.solve")
    if waves is None:
        waves = analyse(res.faces)
    check_instance("waves", waves, FaceWaves, "the FaceWaves of cochlea.coupled_plate.analyse")
    if waves.faces is not res.faces:
        raise ValueError("res and waves must come from the same Faces")
    n = waves.index
    _, f_r = res.face_flux()
    a_f, a_b = waves.amplitudes(res.u[1:][n], -f_r[n])
    v_f = waves.bm_velocity("forward") * a_f / waves.lam
    v_b = waves.bm_velocity("backward") * a_b * waves.lam
    return Decomposition(x=_seal(res.x[n]), forward=_seal(v_f), backward=_seal(v_b),
                         a_forward=_seal(a_f), a_backward=_seal(a_b),
                         total=_seal(res.v_bm[n].copy()))
