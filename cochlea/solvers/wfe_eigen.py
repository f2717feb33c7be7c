"""The eigen-solutions of the WFE (Sec. III b, Eqs. 30-32): each segment's half-size pencil
solved, and the forward waves followed along x; the machinery of :mod:`cochlea.solvers.wfe`.

Every route solves the half-size pencil of a mirror-symmetric segment (Zhong's reduction,
:mod:`cochlea.solvers.wfe`), shifted by 2 so that long waves keep their accuracy,

    2 s phi = -nu c phi,   s = D~_LL + D~_LR,   c = D~_LR,   nu = lambda + 1/lambda - 2,

and turns each eigen-pair into the forward wave of the pair ``lambda, 1/lambda``: its
wavenumber ``k = i log(lambda) / Delta`` (rad/m, Eq. 32), its flux parts and its symplectic
normalisation. There are three routes to the eigen-pairs:

* **dense**: LAPACK ``zgeev`` on every segment (``O(n_face^3)`` each), the segments split
  over the machine's cores with threads; the reference.
* **continuation** (all the waves, from 8 segments on): ``zgeev`` on the first segment of
  each run of 32, then Rayleigh quotient iteration on all ``n_face`` pairs at once from each
  segment to the next, the runs side by side, in the face's rigid-duct modes
  (:mod:`cochlea.solvers.duct_modes`), where the pencil is diagonal plus rank ``n_bm`` and
  each step costs ``O(n_face^2 n_bm)`` instead of ``zgeev``'s ``O(n_face^3)``. A segment
  whose pairs are not its complete set to round-off (a residual, or two pairs not
  ``D~_LR``-orthogonal, as distinct eigen-pairs of a complex symmetric pencil are) is solved
  by ``zgeev`` instead; so both routes give the same eigen-pairs (tested to 1e-10 and
  better).
* **Arnoldi** (only the ``m`` least attenuated waves, for fine cross-sections): in the
  duct modes ``(2 s + nu c)^-1`` costs ``O(n_face n_bm)`` a product by the Woodbury identity,
  so ARPACK's shift-invert Arnoldi finds them in the first segment without a dense
  eigenproblem of the face, and each is followed along x by Rayleigh quotient iteration
  from its eigen-pair in the segment before (or found afresh in every segment).

Forward waves are followed from segment to segment (``_track``) by the inner products of
one segment's left eigenvectors with the next segment's right eigenvectors (Ni 2012), made
scale-free and solved as an assignment problem (``scipy.optimize.linear_sum_assignment``).

Everything here is private to the package's solvers: :func:`cochlea.solvers.wfe.analyse`
is the public face, and the extensions' waves (both chambers, the coupled plate) reuse the
forward waves of a pencil and the tracking.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..discretisation.segments import Segments

__all__: list[str] = []


def _solve_pairs(s: np.ndarray, c: np.ndarray):
    """Eigen-pairs of ``2 s phi = -nu c phi``, batched: ``nu = mu - 2``, ``s = D~_LL + D~_LR``.

    Equivalent to ``(D~_LL + D~_RR) phi = -mu D~_LR phi`` shifted by 2, so that a long wave's
    small ``nu = -4 sin^2(k Delta / 2)`` is computed without cancellation. ``D~_LR`` is
    dominated by ``-Myz / Delta`` (a mass matrix), so ``c^-1 s`` is formed safely; LAPACK
    ``zgeev`` (with balancing) then runs on the stack of segments, split over the machine's
    cores with threads (the LAPACK calls release the GIL; BLAS threads would only
    oversubscribe on matrices this small). Returns ``nu (nx, m)``, ``phi``.
    """
    mu, phi = _eig(-2 * np.linalg.solve(c, s))
    phi = phi / np.linalg.norm(phi, axis=1, keepdims=True)
    return mu, phi


def _eig(a: np.ndarray):
    """``numpy.linalg.eig`` of a stack of matrices ``a``, split over the machine's cores
    with threads (the LAPACK calls release the GIL; BLAS threads would only oversubscribe
    on matrices this small)."""
    workers = max(1, min(os.cpu_count() or 1, 4, len(a) // 64))
    if workers == 1:
        return np.linalg.eig(a)
    with ThreadPoolExecutor(workers) as pool:
        parts = list(pool.map(np.linalg.eig, np.array_split(a, workers)))
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def _forward_lambda(nu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The root of ``lambda^2 - (2 + nu) lambda + 1 = 0`` with ``|lambda| <= 1``.

    Returns ``(lambda, log lambda)``, the logarithm by ``log1p`` so that ``k`` keeps its
    relative accuracy when ``|k| Delta << 1``.
    """
    s = np.sqrt(nu * (1 + nu / 4) + 0j)
    d1, d2 = nu / 2 - s, nu / 2 + s          # lambda - 1 of the two roots
    first = np.abs(1 + d1) <= np.abs(1 + d2)
    d = np.where(first, d1, d2)
    return 1 + d, np.log1p(d)


def _forward_waves(ll, c, s, delta: float, what: str, marginal: float = 1e-10):
    """The forward waves of segments with blocks ``D~_LL``, ``D~_LR`` and ``s = D~_LL + D~_LR``,
    untracked: ``k`` (rad/m), ``lam``, ``phi``, ``q_forward``, ``q_backward``, ``norm``.

    Of each pair ``lambda, 1/lambda`` the one with ``|lambda| < 1`` is forward; a pair within
    ``marginal`` of ``|lambda| = 1`` is split by its power flow instead (forward: positive).
    ``what`` names the problem in the error raised for non-finite wavenumbers.
    """
    nu, phi = _solve_pairs(s, c)
    return _from_pairs(nu, phi, ll @ phi, c @ phi, delta, what, marginal)


def _from_pairs(nu, phi, ll_phi, c_phi, delta: float, what: str, marginal: float):
    """The forward waves of eigen-pairs ``nu`` (nx, m), ``phi`` (nx, n_face, m), given
    ``D~_LL phi`` and ``D~_LR phi``: as :func:`_forward_waves` returns them."""
    lam, log_lam = _forward_lambda(nu)
    qf = ll_phi + lam[:, None, :] * c_phi
    near = np.abs(np.abs(lam) - 1) < marginal
    if near.any():
        flip = near & (np.einsum("nkj,nkj->nj", phi.conj(), qf).imag < 0)
        lam, log_lam = np.where(flip, 1 / lam, lam), np.where(flip, -log_lam, log_lam)
        qf = ll_phi + lam[:, None, :] * c_phi
    qb = ll_phi + (1 / lam)[:, None, :] * c_phi
    norm = (1 / lam - lam) * np.sum(phi * c_phi, axis=1)
    k = 1j * log_lam / delta
    if not np.all(np.isfinite(k)):
        raise ValueError(f"{what} gave non-finite wavenumbers (singular segment matrices?)")
    return k, lam, phi, qf, qb, norm

def _duct_pencil(seg: Segments):
    """The half-size pencil ``2 s phi = -nu c phi`` of every segment in the face's
    rigid-duct modes (:mod:`cochlea.solvers.duct_modes`): ``(ds, d, lr, e, et)`` with the fluid's
    ``2 s = diag(d)``, ``d = Delta (kappa^2 - k0^2)`` formed directly (``2 (ll + lr)`` would
    cancel for long waves), its ``c = diag(lr)``, and the BM rows ``E`` (``et = E^T``); each
    segment adds ``E^T g E`` to ``2 s`` and ``E^T c_n E`` to ``c`` (:func:`_bm_parts`)."""
    from .duct_modes import duct_segments

    ds = duct_segments(seg)
    e = ds.basis.bm_rows
    k0sq = (seg.omega / seg.model.sound_speed) ** 2
    d = (seg.mesh.spacing(seg.model) * (ds.basis.eigenvalues - k0sq)).astype(complex)
    return ds, d, ds.lr, e, np.ascontiguousarray(e.T)


def _bm_parts(seg: Segments, n: int | slice = slice(None)):
    """Segment ``n``'s BM parts ``(g, c)`` of the duct-mode pencil (``n_bm x n_bm``), or
    every segment's (``(nx, n_bm, n_bm)``, the default)."""
    nb = len(seg.bm_index) // 2
    c = seg.bm[n, :nb, nb:]
    return 2 * (seg.bm[n, :nb, :nb] + c), c


def _pair_rows(e: np.ndarray) -> np.ndarray:
    """The products ``E_i E_k`` of the BM rows ``e`` (n_bm, n_face), as (n_bm^2, n_face):
    every ``E diag(f) E^T`` is then one product (:func:`_continue_pairs`)."""
    return (e[:, None, :] * e[None, :, :]).reshape(len(e) ** 2, e.shape[1])


def _real_times(a: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``a @ p`` for a real matrix ``a`` and complex ``p (..., n, m)``, as one real product
    with ``p``'s real and imaginary parts side by side (``a @ p`` would first copy ``a`` to
    complex: 0.6 GB on a 64 x 32 face)."""
    shape = p.shape
    q = np.moveaxis(p, -2, 0).reshape(shape[-2], -1)          # (n, ... m)
    out = a @ np.concatenate([q.real, q.imag], axis=1)         # one pass over a
    out = out[:, :q.shape[1]] + 1j * out[:, q.shape[1]:]
    return np.moveaxis(out.reshape((a.shape[0],) + shape[:-2] + shape[-1:]), 0, -2)


def _to_nodes(seg: Segments, ds, nu, phi):
    """Eigen-pairs in duct modes ``phi (nx, n_face, m)`` to the nodal ``phi`` (unit 2-norm,
    the largest component real and positive, as ``zgeev`` returns them), ``D~_LL phi`` and
    ``D~_LR phi``, as :func:`_from_pairs` takes them with ``nu``: the nodal vectors once
    (``Phi a``), then the face blocks applied to them as :func:`_forward_waves` does (the
    fluid's, the same on every face, plus the BM's on its nodes)."""
    basis = ds.basis
    n_seg, nf, m = phi.shape
    ny, nz = len(basis.y_eigenvalues), len(basis.z_eigenvalues)
    if nf <= 100:                           # one product with Phi = Phi_y (x) Phi_z
        p = np.kron(basis.y_modes, basis.z_modes) @ phi
    else:                                   # two (O(n (ny + nz)) instead of O(n^2))
        p = phi.reshape(n_seg, ny, nz, m).transpose(0, 1, 3, 2).reshape(-1, nz)
        p = (p @ basis.z_modes.T).reshape(n_seg, ny, m, nz).transpose(0, 2, 3, 1)
        p = (p.reshape(-1, ny) @ basis.y_modes.T).reshape(n_seg, m, nz, ny)
        p = np.ascontiguousarray(p.transpose(0, 3, 2, 1)).reshape(n_seg, nf, m)
    # zgeev's normalisation of the nodal vectors (unit 2-norm, the largest component real
    # and positive), so that the waves' phases along x are as smooth as the dense path's
    top = np.take_along_axis(p, np.argmax(np.abs(p), axis=1)[:, None, :], axis=1)
    p *= top.conj() / np.abs(top) / np.linalg.norm(p, axis=1, keepdims=True)
    nb = len(seg.bm_index) // 2
    node = seg.mesh.bm_face_nodes
    ll_p, c_p = _real_times(seg.fluid[:nf, :nf], p), _real_times(seg.fluid[:nf, nf:], p)
    pb = p[:, node, :]
    ll_p[:, node, :] += seg.bm[:, :nb, :nb] @ pb
    c_p[:, node, :] += seg.bm[:, :nb, nb:] @ pb
    return nu, p, ll_p, c_p

#: Continuation's acceptance of a segment's eigen-pairs: the largest relative residual
#: ``|(2 s + nu c) x| / (|2 s| + |nu| |c|)`` (``|.|`` the largest entry) and the largest
#: normalised ``|x_i^T c x_j|`` (``i != j``) of the computed eigenvectors.
_RESIDUAL, _BIORTHOGONAL = 1e-13, 1e-6
#: ... and the largest relative change of a converged pair's quotient in its last step.
_STILL = 1e-13
#: Rayleigh quotient steps a segment before a pair that has not converged sends it to zgeev.
_STEPS = 6


def _dense_duct(d, lr, e, et, g, c):
    """All eigen-pairs of one segment's duct-mode pencil, by LAPACK ``zgeev``."""
    s2 = np.diag(d) + et @ g @ e
    cm = np.diag(lr.astype(complex)) + et @ c @ e
    nu, x = np.linalg.eig(-np.linalg.solve(cm, s2))
    return nu, x / np.linalg.norm(x, axis=0)


def _continue_pairs(d, lr, e, eo, g, c, x):
    """Rayleigh quotient iteration on every eigen-pair of a batch of segments at once.

    ``g, c (B, n_bm, n_bm)``: the BM parts of ``B`` segments (:func:`_bm_parts`);
    ``x (B, m, n_face)``: the starting vectors (rows, duct modes), the eigenvectors of each
    segment's neighbour, whose quotients on this segment's pencil are the first shifts. Each
    step solves ``(2 s + nu_j c) y_j = c x_j`` by the Woodbury identity on
    ``diag(d + nu_j lr) + E^T (g + nu_j c) E`` (``eo``: the products ``E_i E_k`` of ``E``'s
    rows, so that every ``E diag(.) E^T`` is one product) and takes the quotient
    ``nu_j = -y_j^T 2 s y_j / y_j^T c y_j`` (the pencil is complex symmetric: cubic
    convergence); a pair stops when its residual is within :data:`_RESIDUAL` and its
    quotient moved by at most :data:`_STILL` in the step.
    Returns ``nu``, ``x`` (unit rows) and, per segment, whether its pairs are the complete
    set: all converged within :data:`_STEPS` steps and ``c``-orthogonal to
    :data:`_BIORTHOGONAL` (two pairs converged to one, or a pair near an exceptional point,
    are not)."""
    n_b, m, nf = x.shape
    nb = len(e)
    scale_s = np.abs(d).max() + np.abs(g).max(axis=(1, 2))
    scale_c = np.abs(lr).max() + np.abs(c).max(axis=(1, 2))
    seg = np.repeat(np.arange(n_b), m)                   # the segment of each pair
    x = x.reshape(n_b * m, nf).copy()
    cx = np.empty_like(x)

    def quotient(y, gs, cs, s):
        ey = y @ e.T
        sy = d * y + np.einsum("aij,aj->ai", gs, ey) @ e
        cy = lr * y + np.einsum("aij,aj->ai", cs, ey) @ e
        q = -np.sum(y * sy, axis=1) / np.sum(y * cy, axis=1)
        res = np.linalg.norm(sy + q[:, None] * cy, axis=1) / (scale_s[s] + np.abs(q) * scale_c[s])
        return q, res, cy

    nu, res, cx[:] = quotient(x, g[seg], c[seg], seg)          # the first shifts
    active = np.arange(n_b * m)
    eye = np.eye(nb)
    failed = np.zeros(n_b, dtype=bool)
    for _ in range(_STEPS):
        if not active.size:
            break
        s = seg[active]
        gs, cs, na = g[s], c[s], nu[active]
        dv = 1 / (d + na[:, None] * lr)
        t = dv * cx[active]
        f = (dv @ eo.T).reshape(len(active), nb, nb)       # E diag(dv_j) E^T
        h = gs + na[:, None, None] * cs
        z, singular = _solve_each(eye + h @ f, h @ (t @ e.T)[:, :, None])
        if singular.any():
            # a shift that is an eigenvalue to round-off makes its system singular, the
            # usual end of Rayleigh quotient iteration: that pair stops where it is,
            # converged if its residual says so, and its segment fails otherwise
            stop = active[singular]
            failed[seg[stop[res[stop] > _RESIDUAL]]] = True
            keep = ~singular
            active, s, gs, cs, na = active[keep], s[keep], gs[keep], cs[keep], na[keep]
            dv, t, z = dv[keep], t[keep], z[keep]
            if not active.size:
                break
        y = t - dv * (z @ e)
        y /= np.linalg.norm(y, axis=1, keepdims=True)
        q, r, cy = quotient(y, gs, cs, s)
        x[active], nu[active], cx[active], res[active] = y, q, cy, r
        # converged: a backward-stable pair, whose quotient no longer moves (so that a
        # small nu, a long wave, is accurate relative to itself, not only to |2 s|)
        active = active[~((r <= _RESIDUAL) & (np.abs(q - na) <= _STILL * np.abs(q)))]
    accepted = ~failed
    accepted[seg[active]] = False
    x, nu, cx = x.reshape(n_b, m, nf), nu.reshape(n_b, m), cx.reshape(n_b, m, nf)
    accepted &= np.all(np.isfinite(nu), axis=1) & np.all(np.isfinite(x), axis=(1, 2))
    gram = x @ np.swapaxes(cx, 1, 2)
    diag = np.sqrt(np.abs(np.diagonal(gram, axis1=1, axis2=2)))
    off = np.abs(gram) / (diag[:, :, None] * diag[:, None, :])
    off[:, np.arange(m), np.arange(m)] = 0.0
    accepted &= ~(off.max(axis=(1, 2)) > _BIORTHOGONAL)
    return nu, x, accepted


def _solve_each(a, b):
    """``a^-1 b`` for a batch ``a (B, n, n)``, ``b (B, n, 1)`` -> ``(B, n)``, and which of
    the systems are singular (their rows zero): one batched LU, or one per system when
    one of them is singular."""
    try:
        return np.linalg.solve(a, b)[:, :, 0], np.zeros(len(a), dtype=bool)
    except np.linalg.LinAlgError:
        z, singular = np.zeros(b.shape[:2], dtype=complex), np.zeros(len(a), dtype=bool)
        for i in range(len(a)):
            try:
                z[i] = np.linalg.solve(a[i], b[i])[:, 0]
            except np.linalg.LinAlgError:
                singular[i] = True
        return z, singular


#: Segments a run of continuation covers (from one zgeev at its start); runs go side by side.
_RUN = 32


def _all_by_continuation(seg: Segments):
    """All ``n_face`` eigen-pairs of every segment's half-size pencil, by continuation.

    The pencil of :func:`_solve_pairs`, ``2 s phi = -nu c phi``, is diagonal plus rank
    ``n_bm`` in the face's rigid-duct modes (:func:`_duct_pencil`), and it changes little
    from one segment to the next. The segments are split into runs of :data:`_RUN`; the first
    segment of each run is solved by LAPACK ``zgeev``, and each next segment of all runs at
    once by Rayleigh quotient iteration on all its pairs, started from the segment before
    (:func:`_continue_pairs`, ``O(n_face^2 n_bm)`` a step instead of ``zgeev``'s
    ``O(n_face^3)``). A segment whose pairs fail its tests (not converged, two pairs on one,
    an exceptional point) is solved by ``zgeev`` instead, so that every segment gets the
    complete set of eigen-pairs to round-off, as the dense path does.
    Returns ``nu (nx, n_face)``, the nodal ``phi``, ``D~_LL phi``, ``D~_LR phi``
    (:func:`_to_nodes`) and which segments were solved by ``zgeev`` (``(nx,)`` bool): the
    others' pairs are their neighbour's continued, column by column, so that only the faces
    into a ``zgeev`` segment need :func:`_track`'s matching.
    """
    ds, d, lr, e, et = _duct_pencil(seg)
    nf = len(d)
    eo = _pair_rows(e)
    g_all, c_all = _bm_parts(seg)
    nu = np.empty((seg.n, nf), dtype=complex)
    rows = np.empty((seg.n, nf, nf), dtype=complex)    # eigenvectors as rows
    starts = np.arange(0, seg.n, _RUN)
    for n in starts:
        nu[n], x = _dense_duct(d, lr, e, et, g_all[n], c_all[n])
        rows[n] = x.T
    fresh = np.zeros(seg.n, dtype=bool)
    fresh[starts] = True
    # zgeev's pairs are backward stable, a long wave's small nu only to |2 s|: refined
    a, x, accepted = _continue_pairs(d, lr, e, eo, g_all[starts], c_all[starts],
                                     rows[starts])
    nu[starts[accepted]], rows[starts[accepted]] = a[accepted], x[accepted]
    for step in range(1, _RUN):
        now = starts + step
        now = now[now < seg.n]
        if not now.size:
            break
        a, x, accepted = _continue_pairs(d, lr, e, eo, g_all[now], c_all[now],
                                         rows[now - 1])
        for i in np.flatnonzero(~accepted):
            a[i], xi = _dense_duct(d, lr, e, et, g_all[now[i]], c_all[now[i]])
            x[i] = xi.T
        fresh[now[~accepted]] = True
        nu[now], rows[now] = a, x
    return (*_to_nodes(seg, ds, nu, np.swapaxes(rows, 1, 2)), fresh)


#: Arnoldi restarts at most per segment (ARPACK's maxiter): on 8 x 4 to 32 x 16 the
#: least attenuated waves took 46-89 products (one or two restarts of ``ncv`` = 45-49), the
#: waves nearest a wavenumber 107-162 (five to eight of ``ncv`` = 21).
_ARNOLDI_RESTARTS = 100


def _least_attenuated(seg: Segments, n_waves: int, follow: bool, near: complex | None = None):
    """Eigen-pairs of ``n_waves`` least attenuated waves of every segment, by Arnoldi.

    In the rigid-duct modes of the face (:mod:`cochlea.solvers.duct_modes`), the half-size pencil
    ``2 s phi = -nu c phi`` of :func:`_solve_pairs` is diagonal plus rank ``n_bm``:
    ``2 s = diag(Delta (kappa^2 - k0^2)) + E^T 2 (B_LL + B_LR) E`` and
    ``c = diag(lr) + E^T B_LR E``, so that ``(2 s + nu c)^-1`` costs ``O(n_face n_bm)`` a
    product by the Woodbury identity. ARPACK's implicitly restarted Arnoldi
    (``scipy.sparse.linalg.eigs``, to machine precision) gives the eigenvalues of largest
    modulus of ``(2 s)^-1 c``: the pairs of smallest ``|nu|`` (``nu = -4 sin^2(k Delta/2)``,
    the smallest ``|k|``); of ``2 n_waves + 4`` such candidates the ``n_waves`` of smallest
    ``|Im k|`` are kept and refined by Rayleigh quotient iteration (below).
    ``follow=False``: so in every segment. ``follow=True``: so in the first segment only;
    ``near``: the eigenvalues of largest modulus of ``(2 s + nu0 c)^-1 c`` instead, the pairs
    nearest ``nu0 = -4 sin^2(near Delta/2)`` (``nu = nu0 - 1/theta``), of which the
    ``n_waves`` with ``k`` nearest ``near`` are kept.
    each wave is then followed from segment to segment by Rayleigh quotient iteration,
    started from its eigen-pair in the segment before (:func:`_follow`; the pencil is
    complex symmetric, so its left eigenvectors are the right ones transposed and the
    quotient ``nu = -x^T 2 s x / x^T c x`` converges cubically; a few steps a segment).
    Returns ``nu (nx, m)``, and the nodal ``phi``, ``D~_LL phi``, ``D~_LR phi``
    (``(nx, n_face, m)``, ``phi`` of unit 2-norm) for :func:`_from_pairs`.
    """
    from scipy.sparse.linalg import ArpackNoConvergence, LinearOperator, eigs

    ds, d, lr, e, et = _duct_pencil(seg)
    mesh = seg.mesh
    nf, n_seg = mesh.n_face, seg.n
    delta = mesh.spacing(seg.model)
    n_cand = min(nf - 2, 2 * n_waves + 4)
    ncv = min(nf, max(2 * n_cand + 1, 20))
    nu = np.empty((n_seg, n_waves), dtype=complex)
    phi = np.empty((n_seg, nf, n_waves), dtype=complex)
    v0 = np.ones(nf, dtype=complex)
    dinv = 1 / d
    p_fac = dinv[:, None] * et
    nu0 = None if near is None else -4 * np.sin(near * delta / 2) ** 2
    ep = e @ p_fac
    nb = len(e)
    for n in range(1 if follow else n_seg):
        g, c = _bm_parts(seg, n)
        if near is None:
            mk = np.linalg.solve(np.eye(nb) + g @ ep, g)
            dn, pn, gn = dinv, p_fac, g
        else:                                 # (2 s + nu0 c) = diag(d + nu0 lr) + E^T gn E
            dn = 1 / (d + nu0 * lr)
            pn = dn[:, None] * et
            gn = g + nu0 * c
            mk = np.linalg.solve(np.eye(nb) + gn @ (e @ pn), gn)

        def op(v, c=c, mk=mk, dn=dn, pn=pn):
            t = dn * (lr * v + et @ (c @ (e @ v)))
            return t - pn @ (mk @ (e @ t))

        try:
            theta, vec = eigs(LinearOperator((nf, nf), matvec=op, dtype=complex), k=n_cand,
                              which="LM", v0=v0, ncv=ncv, tol=0, maxiter=_ARNOLDI_RESTARTS)
        except ArpackNoConvergence:
            target = "the least attenuated waves" if near is None else \
                f"the waves nearest near={near!r} rad/m"
            raise RuntimeError(
                f"the Arnoldi iteration for {target} did not converge in {_ARNOLDI_RESTARTS} "
                f"restarts at segment {n} (x = {seg.x[n]!r} m): the candidates may be a "
                "cluster; ask for more waves (n_waves) or use all the waves (n_waves=None)"
            ) from None
        mu = -1 / theta if near is None else nu0 - 1 / theta
        k = 1j * _forward_lambda(mu)[1] / delta
        keep = np.argsort(np.abs(k.imag) if near is None else np.abs(k - near),
                          kind="stable")[:n_waves]
        # Ritz pairs to about 1e-9; a Rayleigh quotient step or two makes them round-off
        nu[n], phi[n] = _rayleigh(d, lr, e, et, g, c, vec[:, keep])
        v0 = vec[:, keep].sum(axis=1)
    if follow:
        _follow(seg, d, lr, e, et, nu, phi)
    return _to_nodes(seg, ds, nu, phi)


#: How far the pairs jump at most when :func:`_follow` tracks them coarsely, m: on the
#: paper's mesh (0.068 mm segments, the FE reading, two waves) jumps of 12 segments (0.82
#: mm) still landed on the neighbour-to-neighbour tracking's pairs at 0.5-16 kHz, jumps of
#: 16 missed at 16 kHz (and were halved).
_JUMP = 0.5e-3


def _follow(seg: Segments, d, lr, e, et, nu, phi, h: int | None = None) -> None:
    """Follow eigen-pairs from the first segment to every next one, in place.

    ``nu (nx, m)``, ``phi (nx, n_face, m)`` (duct modes) hold the pairs of segment 0; each
    pair is followed from one segment to its neighbour by Rayleigh quotient iteration, as if
    segment by segment, but in ``O(sqrt(nx))`` batched steps instead of ``nx`` small ones:
    the pairs first jump ``h`` segments at a time (:func:`_rayleigh`; ``h`` about
    ``sqrt(nx)``, at most :data:`_JUMP` long), then every run of ``h`` segments is followed
    segment by segment from its start, the runs side by side (:func:`_continue_pairs`), one
    segment past its end, where it must land on the jump's pairs (the same ``nu`` and, to a
    phase, the same vectors; the runs' pairs are the ones kept, the jumps' only start the
    runs). From the first run that does not (a jump that landed on other
    pairs) or whose step fails its tests, the tracking is done again with jumps half as long,
    down to one segment at a time (the runs' step on one segment); so the result is the
    neighbour-to-neighbour tracking's in every case.
    """
    n_seg, m = nu.shape
    if h is None:
        h = int(min(np.sqrt(n_seg), _JUMP / seg.mesh.spacing(seg.model)))
    g_all, c_all = _bm_parts(seg)
    eo = _pair_rows(e)
    first = 0                                   # the pairs are right up to this segment
    while h > 1 and first < n_seg - 1:
        starts = np.arange(first, n_seg, h)
        # the jumps: cubic convergence, so a step that moves the quotient by 1e-6 leaves
        # it near round-off (and the runs, not the jumps, give the pairs kept)
        for a, b in zip(starts[:-1], starts[1:], strict=True):
            nu[b], phi[b] = _rayleigh(d, lr, e, et, g_all[b], c_all[b], phi[a], still=1e-6)
        rows = np.swapaxes(phi[starts], 1, 2).copy()        # (runs, m, n_face)
        good = np.ones(len(starts), dtype=bool)
        for step in range(1, h + 1):
            now = starts + step
            live = np.flatnonzero(now < n_seg)
            if not live.size:
                break
            at = now[live]
            a, x, accepted = _continue_pairs(d, lr, e, eo, g_all[at], c_all[at], rows[live])
            if step == h:                                   # at the next run's start
                same = np.abs(np.einsum("rjk,rkj->rj", x, phi[at].conj()))
                accepted &= np.all((np.abs(a - nu[at]) <= 1e-8 * np.abs(a))
                                   & (np.abs(same - 1) <= 1e-8), axis=1)
            nu[at], phi[at] = a, np.swapaxes(x, 1, 2)       # the runs' pairs are kept
            rows[live] = x
            good[live] &= accepted
        if good.all():
            return
        first, h = int(starts[np.argmin(good)]), h // 2
    for n in range(first + 1, n_seg):                   # one segment at a time, as the runs
        a, x, _ = _continue_pairs(d, lr, e, eo, g_all[n:n + 1], c_all[n:n + 1],
                                  np.swapaxes(phi[n - 1:n], 1, 2))
        nu[n], phi[n] = a[0], x[0].T


def _rayleigh(d, lr, e, et, g, c, phi, steps: int = 8, still: float = 1e-14):
    """Rayleigh quotient iteration on ``(diag(d) + E^T g E) x = -nu (diag(lr) + E^T c E) x``
    for all the columns of ``phi`` (duct modes, ``(n_face, m)``) at once, from their
    quotients, until every quotient moves by at most ``still`` (relative) in a step.
    Returns ``nu (m,)`` and the unit columns ``x``."""
    nb = len(g)

    def pencil(y):                                   # 2 s y and c y
        ey = e @ y
        return d[:, None] * y + et @ (g @ ey), lr[:, None] * y + et @ (c @ ey)

    def shifted(rhs, shift):
        # (2 s + shift c) y = rhs, by Woodbury on diag(d + shift lr) + E^T (g + shift c) E
        dinv = 1 / (d[:, None] + lr[:, None] * shift[None, :])       # (n_face, m)
        t = dinv * rhs
        gm = g[None] + shift[:, None, None] * c[None]                # (m, nb, nb)
        k = np.eye(nb) + gm @ ((e[None] * dinv.T[:, None, :]) @ et)
        z = np.linalg.solve(k, (gm @ (e @ t).T[:, :, None]))[:, :, 0]   # (m, nb)
        return t - dinv * (et @ z.T)

    x = phi
    sx, cx = pencil(x)
    nu = -np.sum(x * sx, axis=0) / np.sum(x * cx, axis=0)
    for _ in range(steps):
        try:
            y = shifted(cx, nu)
        except np.linalg.LinAlgError:
            # a quotient that is an eigenvalue to round-off can make the capacitance exactly
            # singular: a shift 1e-13 away gives the same eigenvector (inverse iteration)
            y = shifted(cx, nu * (1 + 1e-13))
        y = y / np.linalg.norm(y, axis=0)
        sy, cy = pencil(y)
        new = -np.sum(y * sy, axis=0) / np.sum(y * cy, axis=0)
        done = np.abs(new - nu) <= still * np.abs(new)
        nu, x, cx = new, y, cy
        if done.all():
            break
    return nu, x


def _track(phi, qf, qb, norm, order0, phi_b=None, match=None):
    """Follow each forward wave from segment to segment; returns the column orders.

    ``phi_b``: the backward waves' face unknowns where they differ from the forward ones'
    (a face with plate rotations, :mod:`cochlea.extensions.coupled_plate`); default ``phi``.
    ``match`` ``(nx - 1,)`` bool: the faces across which the waves are matched (default
    all); across the others, segment ``n + 1``'s columns are segment ``n``'s continued.
    """
    nx, m = norm.shape
    phi_b = phi if phi_b is None else phi_b
    at = np.arange(nx - 1) if match is None else np.flatnonzero(match)
    # y_i(n)^T psi_j(n+1) and y_j(n+1)^T psi_i(n): left eigenvector of one segment with the
    # right eigenvector of the next; their product is independent of eigenvector scaling.
    t = np.swapaxes
    a = (t(qb[at], 1, 2) @ phi[at + 1] - t(phi_b[at], 1, 2) @ qf[at + 1]) / norm[at, :, None]
    bt = (t(phi[at], 1, 2) @ qb[at + 1] - t(qf[at], 1, 2) @ phi_b[at + 1]) / norm[at + 1, None, :]
    sim = np.abs(a * bt)
    links = np.broadcast_to(np.arange(m), (nx - 1, m)).copy()
    for i, n in enumerate(at):
        rows, cols = linear_sum_assignment(sim[i], maximize=True)
        links[n, rows] = cols
    order = np.empty((nx, m), dtype=int)
    order[0] = order0
    for n in range(nx - 1):
        order[n + 1] = links[n, order[n]]
    return order
