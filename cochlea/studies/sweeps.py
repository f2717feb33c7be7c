"""Studies across frequency and parameters, built on the FE and WFE models.

* :func:`damping_threshold` -- the BM damping ratio above which the slow wave's apical
  ``Im k`` is less negative than wave 2's (paper, Sec. III b: about 0.14), by bisection, for
  the WFE waves or for the analytic roots of Eq. (9).
* :func:`peak_places` -- the FE response peak along the cochlea at several frequencies.
* :func:`mesh_study` -- the FE response peak on several meshes (convergence).
* :func:`sweep` -- the FE response across frequency (and models) on any executor, as an
  ``xarray.Dataset``; with ``store=PATH`` each finished chunk is kept in a Zarr store, so a
  lost worker or Ctrl-C loses nothing and a rerun computes only what is missing
  (:class:`SweepError` when chunks fail).

Long loops take ``progress=True`` for a progress bar (tqdm, on stderr).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from ..base.blas import limit_threads, limited
from ..base.validation import check_frequency, check_instance, check_integer, check_real
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..solvers import dispersion, fe, wfe

__all__ = ["Bisection", "bisect", "apical_gap", "damping_threshold", "peak_places", "mesh_study",
           "ExceptionalPoint", "exceptional_point", "sweep", "SweepError",
           "MAX_CHUNK"]


@dataclass(frozen=True)
class Bisection:
    """Result of a bisection: the bracket ``[low, high]`` and its evaluations.

    Examples
    --------
    >>> b = Bisection(0.25, 0.5, ((0.0, -1.0), (1.0, 1.0)))
    >>> b.value
    0.375
    """

    low: float
    high: float
    steps: tuple[tuple[float, float], ...]

    @property
    def value(self) -> float:
        """Midpoint of the final bracket."""
        return 0.5 * (self.low + self.high)


def bisect(g: Callable[[float], float], low: float, high: float, tol: float,
           max_iter: int = 60) -> Bisection:
    """Bisect for the sign change of ``g`` on ``[low, high]`` (``g`` may jump there).

    Parameters
    ----------
    g : callable
        ``g(x) -> float``; its sign must differ at ``low`` and ``high``.
    low, high : float
        The bracket, ``low < high``, finite.
    tol : float
        Width of the final bracket, ``> 0``.
    max_iter : int
        At most this many halvings; ``RuntimeError`` if the bracket is still wider than
        ``tol`` then.

    Examples
    --------
    >>> round(bisect(lambda x: x - 0.3, 0.0, 1.0, 1e-6).value, 6)
    0.3
    >>> bisect(lambda x: x - 0.3, 0.0, 1.0, 1e-6, max_iter=3)
    Traceback (most recent call last):
    ...
    RuntimeError: bisect: the bracket [0.25, 0.375] is still wider than tol=1e-06 after ...
    """
    if not callable(g):
        raise TypeError(f"g must be a callable g(x) -> float, got {type(g).__name__} {g!r}")
    max_iter = check_integer("max_iter", max_iter, 1)
    for name, v in (("low", low), ("high", high), ("tol", tol)):
        if isinstance(v, bool) or not isinstance(v, int | float | np.floating | np.integer) \
                or not np.isfinite(v):
            raise ValueError(f"{name} must be a finite real number, got {v!r}")
    if not low < high:
        raise ValueError(f"the bracket must have low < high, got low={low!r}, high={high!r}")
    if not tol > 0:
        raise ValueError(f"tol must be > 0, got {tol!r}")
    g_low, g_high = g(low), g(high)
    if not (np.isfinite(g_low) and np.isfinite(g_high)):
        raise ValueError(f"g is not finite at the bracket's ends: g({low}) = {g_low}, "
                         f"g({high}) = {g_high}")
    if np.sign(g_low) == np.sign(g_high):
        raise ValueError(f"no sign change on [{low}, {high}]: g = {g_low:.3g}, {g_high:.3g}")
    steps = [(low, g_low), (high, g_high)]
    for _ in range(max_iter):
        if high - low <= tol:
            return Bisection(low, high, tuple(steps))
        mid = 0.5 * (low + high)
        g_mid = g(mid)
        steps.append((mid, g_mid))
        if np.sign(g_mid) == np.sign(g_low):
            low, g_low = mid, g_mid
        else:
            high = mid
    if high - low <= tol:
        return Bisection(low, high, tuple(steps))
    raise RuntimeError(f"bisect: the bracket [{low}, {high}] is still wider than tol={tol} "
                       f"after max_iter={max_iter} halvings")


def apical_gap(model: BoxModel, frequency: float, mesh: Mesh | None = None,
               method: str = "wfe") -> float:
    """``Im k_1 - Im k_2`` at the apex (last segment / ``x = L``), rad/m.

    Positive when the tracked slow wave (wave 1) is less attenuated apically than wave 2,
    as in the paper's analytic Fig. 2; negative as in its WFE Fig. 5. ``method``:
    ``"wfe"`` (``mesh`` is used) or ``"analytic"`` (``mesh`` is ignored).

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> gap = apical_gap(BoxModel(stiffness_mass=0.3), 1000.0, method="analytic")
    >>> round(gap * 1e-3, 2)                         # 1/mm: wave 1 decays faster here
    -31.95
    """
    if method not in ("wfe", "analytic"):
        raise ValueError(f"method must be 'wfe' or 'analytic', got {method!r}")
    check_instance("model", model, BoxModel)
    check_frequency(frequency)
    if method == "wfe":
        k = wfe.analyse(model, frequency, mesh).k[-1]
    elif method == "analytic":
        k = dispersion.wavenumbers_3d(model, frequency, [model.length])[0]
    else:
        raise ValueError(f"method must be 'wfe' or 'analytic', got {method!r}")
    return float(k[0].imag - k[1].imag)


@limit_threads
def damping_threshold(model: BoxModel, frequency: float = 1000.0, mesh: Mesh | None = None,
                      method: str = "wfe", bracket=(0.05, 0.3), tol: float = 2e-3) -> Bisection:
    """The damping ratio at which wave 1's apical ``Im k`` crosses wave 2's, by bisection.

    Parameters
    ----------
    model : BoxModel
        ``damping_ratio`` is varied; everything else is kept.
    frequency : float
        Hz.
    mesh : Mesh, optional
        For ``method="wfe"``.
    method : {"wfe", "analytic"}
        Tracked WFE waves, or the continuously followed roots of Eq. (9).
    bracket : (float, float)
        Damping ratios between which the sign of :func:`apical_gap` changes.
    tol : float
        Width of the final bracket, ``> 0``.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> b = damping_threshold(BoxModel(stiffness_mass=0.3), method="analytic",
    ...                       bracket=(0.05, 0.5), tol=0.01)
    >>> round(b.value, 2)
    0.12
    """
    check_instance("model", model, BoxModel)
    check_frequency(frequency)
    if method not in ("wfe", "analytic"):
        raise ValueError(f"method must be 'wfe' or 'analytic', got {method!r}")
    if not isinstance(bracket, tuple | list) or len(bracket) != 2:
        raise TypeError(f"bracket must be a pair (low, high) of damping ratios, got "
                        f"{bracket!r}")
    low, high = (check_real(f"bracket[{i}]", v, 0.0) for i, v in enumerate(bracket))
    if not low < high:
        raise ValueError(f"bracket must have low < high, got {tuple(bracket)!r}")
    check_real("tol", tol, 0.0, open_low=True)
    def g(zeta: float) -> float:
        return apical_gap(model.replace(damping_ratio=zeta), frequency, mesh, method)

    return bisect(g, bracket[0], bracket[1], tol)


def _progress(items, progress: bool, desc: str):
    if not progress:
        return items
    from tqdm.auto import tqdm

    return tqdm(items, desc=desc)


def _check_progress(progress) -> None:
    if not isinstance(progress, bool | np.bool_):
        raise TypeError(f"progress must be True or False, got {type(progress).__name__} "
                        f"{progress!r}")


def _frequencies(frequencies) -> list[float]:
    if isinstance(frequencies, str | bytes) or not isinstance(frequencies, Iterable):
        raise TypeError(f"frequencies must be an iterable of frequencies in Hz, got "
                        f"{type(frequencies).__name__} {frequencies!r}")
    out = [check_frequency(f, f"frequencies[{i}]") for i, f in enumerate(frequencies)]
    if not out:
        raise ValueError("frequencies must hold at least one frequency, got none")
    return out


@limit_threads
def peak_places(model: BoxModel, frequencies: Iterable[float], mesh: Mesh | None = None,
                progress: bool = False) -> np.ndarray:
    """FE response peak ``(x_peak m, level dB)`` at each frequency, ``(n, 2)``.

    ``frequencies``: a non-empty iterable of frequencies (Hz), all checked before any is
    computed; ``progress``: show a progress bar.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> mesh = Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)   # small and fast
    >>> peaks = peak_places(BoxModel(bm_mass=0.2), [1000.0, 2000.0], mesh)
    >>> peaks.shape, bool(peaks[1, 0] < peaks[0, 0])   # higher frequency, more basal
    ((2, 2), True)
    """
    check_instance("model", model, BoxModel)
    _check_progress(progress)
    frequencies = _frequencies(frequencies)
    out = []
    for f in _progress(frequencies, progress, "FE peak vs frequency"):
        res = fe.solve(model, f, mesh)
        out.append(fe.peak(res.x, res.v_bm))
    return np.array(out)


@limit_threads
def mesh_study(model: BoxModel, frequency: float, meshes: Iterable[Mesh],
               progress: bool = False) -> list[fe.FEResult]:
    """The FE response on each mesh (for convergence studies).

    ``meshes``: a non-empty iterable of :class:`~cochlea.model.mesh.Mesh`, all checked first.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> meshes = [Mesh(nx=n, ny_bm=1, ny_rest=1, nz=1) for n in (256, 512)]
    >>> [r.x.shape for r in mesh_study(BoxModel(bm_mass=0.2), 1000.0, meshes)]
    [(256,), (512,)]
    """
    check_instance("model", model, BoxModel)
    check_frequency(frequency)
    _check_progress(progress)
    if isinstance(meshes, str | bytes) or not isinstance(meshes, Iterable):
        raise TypeError(f"meshes must be an iterable of Mesh, got {type(meshes).__name__}")
    meshes = [check_instance(f"meshes[{i}]", m, Mesh) for i, m in enumerate(meshes)]
    if not meshes:
        raise ValueError("meshes must hold at least one Mesh, got none")
    return [fe.solve(model, frequency, m) for m in _progress(meshes, progress, "meshes")]


@dataclass(frozen=True)
class ExceptionalPoint:
    """Where two forward waves of a segment merge: a double eigenvalue of ``T``.

    Attributes
    ----------
    x : float
        Segment centre, m.
    damping_ratio : float
    k : complex
        The double wavenumber, rad/m.
    residual : float
        ``|k_a - k_b| / |k|`` at the solution.
    """

    x: float
    damping_ratio: float
    k: complex
    residual: float

    def guess(self) -> tuple[float, float, complex, complex]:
        """A start for :func:`exceptional_point` on another mesh: ``(x, zeta, k_a, k_b)``,
        the double wavenumber split by ``1e-3`` either way (the pair must differ).

        Examples
        --------
        >>> x, zeta, k_a, k_b = ExceptionalPoint(0.02, 0.17, 1e3 - 2e3j, 0.0).guess()
        >>> x, zeta, round(abs(k_a - k_b) / abs(1e3 - 2e3j), 12)
        (0.02, 0.17, 0.002)
        """
        return self.x, self.damping_ratio, self.k * (1 + 1e-3), self.k * (1 - 1e-3)


#: Least attenuated waves a segment of a fine face (more than ``fe.MODES_FROM`` nodes) gives
#: the exceptional point's search, by Arnoldi in duct modes (``wfe.analyse(n_waves=...)``):
#: the merging pair are the two least attenuated there (on the paper's grid the six equal the
#: dense solution's first six to round-off, a test).
SEGMENT_WAVES = 6


def _segment_waves(model: BoxModel, frequency: float, mesh: Mesh, x: float,
                   like=None) -> np.ndarray:
    """Forward wavenumbers of one segment of ``mesh`` centred at ``x``, rad/m: all of them,
    or on a face of more than ``fe.MODES_FROM`` nodes the :data:`SEGMENT_WAVES` least
    attenuated. ``like``: a segment of the same mesh and frequency whose fluid part is
    reused (:func:`cochlea.discretisation.segments.with_plate`)."""
    from ..discretisation.segments import segment_stiffness, with_plate

    seg = (segment_stiffness(model, frequency, mesh, centres=[x]) if like is None
           else with_plate(model, like, centres=[x]))
    n_waves = SEGMENT_WAVES if mesh.n_face > fe.MODES_FROM else None
    return wfe.analyse(seg, track=False, n_waves=n_waves).k[0]


@limit_threads
def exceptional_point(model: BoxModel, frequency: float, mesh: Mesh | None = None,
                      guess: tuple[float, float, complex, complex] | None = None,
                      ) -> ExceptionalPoint:
    """The place and damping at which the slow wave and wave 2 merge (one segment).

    The tracked WFE's damping threshold (:func:`damping_threshold`) is where the tracked
    slow wave stops ending on the strongly attenuated branch: as the damping crosses it,
    the two waves' paths along x swap partners, through a point ``(x*, zeta*)`` at which the
    two are one, a double eigenvalue of the segment's transfer matrix. That point is found
    here directly, on a single segment at a continuous position ``x``: the squared
    difference of the two wavenumbers, an analytic function of ``(x, zeta)``, is driven to
    zero (``scipy.optimize.least_squares``, its Jacobian by Broyden's secant updates after
    differences at the start), following the pair from the guess. It is an
    independent route to the threshold (no tracking along 512 segments), and cheap enough
    for refined cross-sections.

    Parameters
    ----------
    model : BoxModel
        Its ``damping_ratio`` is the starting damping when no ``guess`` is given.
    frequency : float
        Hz.
    mesh : Mesh, optional
        The segment's cross-section and length (``L / nx``).
    guess : (x, zeta, k_a, k_b), optional
        Start: position (m), damping ratio, and the two wavenumbers (rad/m) to follow.
        Default: from the tracked WFE waves of ``model``, where waves 1 and 2 come closest.
    """
    from scipy.optimize import least_squares

    from ..discretisation.segments import segment_stiffness

    mesh = Mesh() if mesh is None else mesh
    if guess is None:
        w = wfe.analyse(model, frequency, mesh)
        n = int(np.argmin(np.abs(w.k[:, 0] - w.k[:, 1])))
        guess = (float(w.x[n]), float(model.damping_ratio), complex(w.k[n, 0]),
                 complex(w.k[n, 1]))
    try:
        x0, z0, ka, kb = (float(guess[0]), float(guess[1]), complex(guess[2]),
                          complex(guess[3]))
    except (TypeError, ValueError, IndexError):
        raise ValueError(f"guess must be (x m, damping ratio, k_a, k_b rad/m), got {guess!r}") \
            from None
    if not (0 <= x0 <= model.length and z0 > 0 and ka != kb):
        raise ValueError(f"guess must have 0 <= x <= L, zeta > 0 and k_a != k_b, got {guess!r}")
    scale = abs(ka) + abs(kb)
    state = {"pair": (ka, kb)}
    pairs: dict[tuple[float, float], tuple[complex, complex]] = {}
    # the fluid part of the segment, the same at every place and damping (built once)
    like = segment_stiffness(model, frequency, mesh, centres=[x0])

    def pair_at(p):
        key = (float(p[0]), float(p[1]))
        if key not in pairs:            # each point's segment solved once
            k = _segment_waves(model.replace(damping_ratio=key[1]), frequency, mesh,
                               key[0] * model.length, like)
            i = int(np.argmin(np.abs(k - state["pair"][0])))
            d = np.abs(k - state["pair"][1])
            d[i] = np.inf
            pairs[key] = k[i], k[int(np.argmin(d))]
        return pairs[key]

    def residual(p):
        a, b = pair_at(p)
        state["pair"] = (a, b)
        d = (a - b) ** 2 / scale**2
        return np.array([d.real, d.imag])

    sol = least_squares(residual, [x0 / model.length, z0], jac=_Secant(residual, 2.0),
                        bounds=([0.0, 1e-3], [1.0, 2.0]), xtol=1e-12, ftol=1e-15, gtol=1e-15,
                        max_nfev=200)
    a, b = pair_at(sol.x)
    k = 0.5 * (a + b)
    res = float(abs(a - b) / abs(k))
    if not sol.success or res > 1e-3:
        raise RuntimeError(f"exceptional_point: no double eigenvalue found from the guess "
                           f"(x={x0!r} m, zeta={z0!r}); closest |k_a - k_b|/|k| = {res:.2e}")
    return ExceptionalPoint(float(sol.x[0] * model.length), float(sol.x[1]), complex(k), res)


class _Secant:
    """A Jacobian for ``scipy.optimize.least_squares``: forward differences at the first
    point it is asked for, then Broyden's rank-one update from each point to the next
    (``J += (dr - J dx) dx^T / dx^T dx``), a secant method. Near the solution it converges
    superlinearly, as the differences do, without their ``n`` extra evaluations of ``fun``
    at every step (an evaluation of :func:`exceptional_point` is one segment's waves).
    ``upper``: the largest parameter value, which a forward step must not cross (it steps
    backwards there). Asked again at the same point, it returns the same Jacobian."""

    def __init__(self, fun, upper: float):
        self.fun, self.upper, self.last = fun, upper, None

    def __call__(self, p):
        p = np.asarray(p, dtype=float)
        r = self.fun(p)
        if self.last is None:
            jac = np.empty((len(r), len(p)))
            for j in range(len(p)):
                h = np.sqrt(np.finfo(float).eps) * max(1.0, abs(p[j]))
                h = -h if p[j] + h > self.upper else h
                q = p.copy()
                q[j] += h
                jac[:, j] = (self.fun(q) - r) / h
        else:
            q, s, jac = self.last
            dx, dr = p - q, r - s
            if dx @ dx > 0:             # asked again at the same point: no step, no update
                jac = jac + np.outer(dr - jac @ dx, dx) / (dx @ dx)
        self.last = p.copy(), r, jac
        return jac


# ---- the sweep engine ---------------------------------------------------------------------
#: The default chunk's largest size, frequencies: about 1 s of work on the paper's mesh, so
#: that a lost worker or Ctrl-C costs at most that, while the scheduler's per-task cost
#: (milliseconds, measured in the performance chapter) stays below one percent of it.
MAX_CHUNK = 8

class SweepError(RuntimeError):
    """A sweep whose chunks did not all finish: a lost worker, a broken pool, a failed solve.

    Raised by :func:`sweep` after every chunk that could finish has finished (and, with a
    ``store``, has been written). The first failure is the ``__cause__``.

    Attributes
    ----------
    done, total : int
        Frequencies (over all models) finished and asked for.
    store : str or None
        The Zarr store that holds the finished ones; rerunning the same sweep with it computes
        only the rest.
    """

    def __init__(self, message: str, done: int, total: int, store: str | None):
        super().__init__(message)
        self.done, self.total, self.store = done, total, store


def _solve_chunk(model: BoxModel, frequencies, mesh: Mesh):
    """Worker: the FE response at each frequency, BLAS pinned to one thread.

    Returns ``(v_bm (n, nx) complex, p_stapes (n,) complex)``.
    """
    from ..discretisation.section import cross_section

    area = cross_section(model, mesh).face_area
    v, p = [], []
    with limited():
        for res in fe.solve_many(model, frequencies, mesh):
            v.append(res.v_bm)
            p.append(area @ res.pressure[0] / area.sum())
    return np.array(v), np.array(p)


def _workers(executor) -> int:
    """Workers of an executor: ``_max_workers`` (concurrent.futures), a Dask client's
    threads, or 4 when neither is known."""
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and n > 0:
        return n
    info = getattr(executor, "nthreads", None)          # distributed.Client
    if callable(info):
        try:
            return max(1, sum(info().values()))
        except Exception:  # noqa: BLE001 - a client without workers yet: fall back
            return 4
    return 4


def _models(model) -> tuple[list[BoxModel], bool]:
    if isinstance(model, BoxModel):
        return [model], True
    if isinstance(model, str | bytes) or not isinstance(model, Iterable):
        raise TypeError(f"model must be a BoxModel or a sequence of BoxModel, got "
                        f"{type(model).__name__}")
    models = [check_instance(f"model[{i}]", m, BoxModel) for i, m in enumerate(model)]
    if not models:
        raise ValueError("model must hold at least one BoxModel, got none")
    return models, False


def _fingerprint(models: list[BoxModel], freqs: list[float], mesh: Mesh) -> dict[str, str]:
    """What a stored sweep was computed from, as strings (netCDF/Zarr attributes).

    ``sweep_fingerprint`` hashes all the others: the models' fields, the mesh, the exact
    frequencies (their float64 bytes) and the package version.
    """
    import hashlib
    import json

    from ..base.version import __version__

    parts = {
        # each field as its attribute: a number, "none", or a partition's repr (its class too)
        "sweep_models": json.dumps([{k: _attr(getattr(m, k)) for k in BoxModel.__dataclass_fields__}
                                    for m in models], sort_keys=True),
        "sweep_mesh": json.dumps({k: getattr(mesh, k) for k in Mesh.__dataclass_fields__},
                                 sort_keys=True),
        "sweep_frequencies_sha256": hashlib.sha256(
            np.asarray(freqs, dtype="<f8").tobytes()).hexdigest(),
        "cochlea_version": __version__,
    }
    parts["sweep_fingerprint"] = hashlib.sha256(
        json.dumps(parts, sort_keys=True).encode()).hexdigest()
    return parts


_WHAT = {"sweep_models": "model", "sweep_mesh": "mesh",
         "sweep_frequencies_sha256": "frequency grid", "cochlea_version": "cochlea version"}


def _dataset(models, single, freqs, mesh, v, p, attrs_extra=None, done=None):
    """The sweep's Dataset from its arrays ``v (models, freqs, nx)``, ``p (models, freqs)``."""
    import xarray as xr

    from ..base.version import __version__

    x = mesh.x_centres(models[0])
    coords = {"frequency": ("frequency", np.array(freqs), {"units": "Hz"}),
              "x": ("x", x, {"units": "m", "long_name": "element centre from the stapes"})}
    attrs = {"cochlea_version": __version__, "mesh": repr(mesh),
             "description": "FE modal BM velocity per unit stapes velocity (Eq. 22)"}
    v_attrs = {"units": "1", "long_name": "modal BM velocity per unit stapes velocity"}
    p_attrs = {"units": "Pa s/m", "long_name": "mean stapes-face pressure per unit stapes "
               "velocity"}
    done_attrs = {"units": "1", "long_name": "1 where the frequency has been computed"}
    if single:
        attrs.update({f"model_{k}": _attr(val) for k, val in models[0].__dict__.items()})
        data = {"v_bm": (("frequency", "x"), v[0], v_attrs),
                "p_stapes": (("frequency",), p[0], p_attrs)}
        if done is not None:
            data["done"] = (("frequency",), done[0], done_attrs)
    else:
        for field in BoxModel.__dataclass_fields__:
            vals = [getattr(m, field) for m in models]
            if field == "partition":       # strings of any length: netCDF and Zarr alike
                coords[field] = ("model", np.array([_attr(a) for a in vals], dtype=object))
            else:
                coords[field] = ("model", np.array([np.nan if a is None else a
                                                    for a in vals]))
        data = {"v_bm": (("model", "frequency", "x"), v, v_attrs),
                "p_stapes": (("model", "frequency"), p, p_attrs)}
        if done is not None:
            data["done"] = (("model", "frequency"), done, done_attrs)
    attrs.update(attrs_extra or {})
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _store_path(store):
    import os
    from pathlib import Path

    if isinstance(store, str | os.PathLike) and isinstance(os.fspath(store), str) \
            and os.fspath(store).strip():
        return Path(store)
    raise TypeError(f"store must be the path (str or os.PathLike) of a Zarr store, got "
                    f"{type(store).__name__} {store!r}")


class _Store:
    """A sweep's Zarr store (format 3): ``v_bm``, ``p_stapes`` and ``done`` with one chunk
    per (model, frequency), so that each finished row is its own file, written atomically
    (zarr's local store writes a temporary file and renames it); ``done`` is written after
    the data. ``xarray.open_zarr(path, consolidated=False)`` reads it as a Dataset."""

    def __init__(self, path, models, single, freqs, mesh):
        try:
            import zarr
        except ImportError:  # pragma: no cover - zarr is a declared extra
            raise ImportError("sweep(store=...) needs zarr: pip install 'cochlea-wfe[sweeps]'"
                              ) from None
        self.path, self.single = path, single
        fingerprint = _fingerprint(models, freqs, mesh)
        if not path.exists() or (path.is_dir() and not any(path.iterdir())):
            self._create(models, single, freqs, mesh, fingerprint)
        elif not (path / "zarr.json").is_file():
            raise ValueError(f"store {str(path)!r} exists and is not a sweep's Zarr store "
                             "(no zarr.json): give a new path")
        group = zarr.open_group(path, mode="r+", zarr_format=3)
        held = dict(group.attrs)
        if "sweep_fingerprint" not in held:
            raise ValueError(f"store {str(path)!r} is a Zarr store but not a sweep's (no "
                             "sweep_fingerprint attribute): give a new path")
        if held["sweep_fingerprint"] != fingerprint["sweep_fingerprint"]:
            changed = [what for key, what in _WHAT.items() if held.get(key) != fingerprint[key]]
            raise ValueError(
                f"store {str(path)!r} holds a sweep with a different "
                f"{' and '.join(changed) or 'setup'}: it is refused, not mixed in; give a new "
                f"store path (or delete this one)")
        # opened once: each opening reads the array's metadata
        self.v, self.p, self.flags = group["v_bm"], group["p_stapes"], group["done"]

    def _create(self, models, single, freqs, mesh, fingerprint):
        import os

        nm, nf, nx = len(models), len(freqs), mesh.nx
        v = np.full((nm, nf, nx), np.nan + 1j * np.nan)
        p = np.full((nm, nf), np.nan + 1j * np.nan)
        done = np.zeros((nm, nf), dtype=np.uint8)
        ds = _dataset(models, single, freqs, mesh, v, p, fingerprint, done)
        rows = {"v_bm": (1,) * (ds.v_bm.ndim - 1) + (nx,), "p_stapes": (1,) * ds.p_stapes.ndim,
                "done": (1,) * ds.p_stapes.ndim}
        encoding = {name: {"chunks": c} for name, c in rows.items()}
        partial = self.path.with_name(f".{self.path.name}.partial-{os.getpid()}")
        ds.to_zarr(partial, mode="w", consolidated=False, zarr_format=3, encoding=encoding)
        os.replace(partial, self.path)        # appears whole, or not at all

    def done(self) -> np.ndarray:
        """``(models, frequencies)`` bool: the rows already in the store."""
        d = np.asarray(self.flags[...]).astype(bool)
        return d[None] if self.single else d

    def write(self, i: int, idx, v, p) -> None:
        """Rows ``idx`` (increasing) of model ``i``: the data, then their ``done`` flags,
        one slice per run of consecutive rows (zarr writes a slice's files concurrently)."""
        idx = np.asarray(idx)
        for run in np.split(np.arange(len(idx)), np.flatnonzero(np.diff(idx) != 1) + 1):
            rows = slice(int(idx[run[0]]), int(idx[run[-1]]) + 1)
            key = (rows,) if self.single else (i, rows)
            self.v[key], self.p[key] = v[run], p[run]
            self.flags[key] = 1

    def read(self):
        v, p = np.asarray(self.v[...]), np.asarray(self.p[...])
        return (v[None], p[None]) if self.single else (v, p)


class _Done:
    """Stands in for a future whose result has been taken (cancelling it does nothing)."""

    def cancel(self) -> bool:
        return False


_DONE = _Done()


def _next(finished):
    """The next finished task's number; waits in short steps, so Ctrl-C gets through."""
    import queue

    while True:
        try:
            return finished.get(timeout=0.1)
        except queue.Empty:
            continue


def _run(tasks, models, mesh, executor, record) -> list:
    """Run ``tasks`` ``(model index, frequency indices, frequencies)``; ``record(task, result)``
    is called in this thread as each finishes. Returns the failures ``[(task, exception)]``.

    Serially, the first failure stops the run. On an executor every chunk that can finish
    does; on ``BaseException`` (Ctrl-C) the unfinished ones are cancelled and it propagates.
    """
    import queue

    if executor is None:
        for task in tasks:
            try:
                result = _solve_chunk(models[task[0]], task[2], mesh)
            except Exception as e:  # noqa: BLE001 - reported with the sweep's state
                return [(task, e)]
            record(task, result)
        return []
    failures, futures = [], []
    finished = queue.SimpleQueue()
    try:
        for n, task in enumerate(tasks):
            try:
                fut = executor.submit(_solve_chunk, models[task[0]], task[2], mesh)
            except Exception as e:  # noqa: BLE001 - a pool already broken, a closed client
                failures.extend((t, e) for t in tasks[n:])
                break
            fut.add_done_callback(lambda _f, n=n: finished.put(n))
            futures.append(fut)
        for _ in range(len(futures)):
            n = _next(finished)
            try:
                result = futures[n].result()
            except Exception as e:  # noqa: BLE001 - a lost worker, a failed solve
                failures.append((tasks[n], e))
                continue
            finally:
                futures[n] = _DONE     # released: a cluster frees the result it holds
            record(tasks[n], result)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return failures


def _attr(value):
    """A model field as a netCDF/Zarr attribute: ``"none"``, a number, or a partition's repr."""
    if value is None:
        return "none"
    return value if isinstance(value, int | float) else repr(value)


def sweep(model, frequencies, mesh: Mesh | None = None, *, executor=None,
          progress: bool = False, chunk_size: int | None = None, store=None):
    """The FE response across frequency (and models), as a labelled ``xarray.Dataset``.

    Parameters
    ----------
    model : BoxModel or sequence of BoxModel
        One model, or several (a parameter sweep: a ``"model"`` dimension is added, with
        each model's fields as coordinates along it).
    frequencies : iterable of float
        Hz, all checked before any is computed.
    mesh : Mesh, optional
        Default ``Mesh()``.
    executor : concurrent.futures.Executor, optional
        Where the chunks run: any object with ``submit(fn, *args)`` returning futures with
        ``result()``, ``cancel()`` and ``add_done_callback()`` -- a ``ProcessPoolExecutor``, or a
        Dask ``distributed.Client``. Default: in this process. Workers run BLAS on the hot paths'
        threads (:mod:`cochlea.base.blas`, one by default); the results equal the serial ones to
        round-off. Ctrl-C (``KeyboardInterrupt``) cancels the chunks not yet started and propagates;
        the running ones finish on their workers and are dropped. A terminal's Ctrl-C reaches a
        pool's workers too, and one idle in the queue prints a traceback:
        ``ProcessPoolExecutor(initializer=signal.signal, initargs=(signal.SIGINT, signal.SIG_IGN))``
        leaves it to this process, as ``cochlea sweep`` does.
    progress : bool
        A progress bar (tqdm, on stderr) over the frequencies, updated as each chunk ends.
    chunk_size : int, optional
        Frequencies per task; default about four tasks per worker, at most
        :data:`MAX_CHUNK` (a chunk is what a lost worker or Ctrl-C costs).
    store : str or os.PathLike, optional
        A Zarr store (a directory) that keeps each finished chunk as it completes. If it
        holds this very sweep (same models, mesh, frequencies and package version: a
        fingerprint in its attributes), only the frequencies not yet in it are computed; a
        store of another sweep raises ``ValueError``, never mixed in. Needs ``zarr`` (the
        ``sweeps`` extra). One sweep at a time may write to a store.

    Returns
    -------
    xarray.Dataset
        ``v_bm`` (complex, ``("frequency", "x")``, or ``("model", "frequency", "x")``): the
        modal BM velocity per unit stapes velocity (Eq. 22, as ``FEResult.v_bm``);
        ``p_stapes``: the mean pressure on the stapes face, Pa per m/s; coordinates
        ``frequency`` (Hz) and ``x`` (element centres, m) with units in their attrs; the
        model's fields (one model) and the package version as attrs. Every attribute is a
        string or a number, so ``ds.to_netcdf(path)`` (h5netcdf: complex values as the
        HDF5 compound ``{r, i}`` that netCDF-C 4.9 reads as complex) and
        ``ds.to_zarr(path, consolidated=False)`` store it as it is.

    Raises
    ------
    SweepError
        Some chunks failed (a lost worker, a broken pool); the rest were computed and, with
        a ``store``, kept there.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh
    >>> ds = sweep(BoxModel(bm_mass=0.2), [1000.0, 2000.0], Mesh(nx=256, ny_bm=1, ny_rest=1,
    ...            nz=1))
    >>> ds.v_bm.dims, ds.v_bm.shape
    (('frequency', 'x'), (2, 256))
    """
    models, single = _models(model)
    freqs = _frequencies(frequencies)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    _check_progress(progress)
    if chunk_size is not None:
        chunk_size = check_integer("chunk_size", chunk_size, 1)
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(f"executor must have a submit(fn, *args) method (a "
                        f"concurrent.futures.Executor or a distributed.Client), got "
                        f"{type(executor).__name__}")
    path = None if store is None else _store_path(store)
    for m in models:
        mesh.check_fits(m)
    nm, nf = len(models), len(freqs)
    v = np.empty((nm, nf, mesh.nx), dtype=complex)
    p = np.empty((nm, nf), dtype=complex)
    kept = _Store(path, models, single, freqs, mesh) if path is not None else None
    done = kept.done() if kept is not None else np.zeros((nm, nf), dtype=bool)
    missing = [(i, j) for i in range(nm) for j in range(nf) if not done[i, j]]
    if chunk_size is None:
        workers = 1 if executor is None else _workers(executor)
        chunk_size = min(MAX_CHUNK, max(1, -(-len(missing) // (4 * workers))))
    tasks = []
    for i in range(nm):
        idx = [j for (k, j) in missing if k == i]
        for s in range(0, len(idx), chunk_size):
            tasks.append((i, tuple(idx[s:s + chunk_size]), [freqs[j] for j in
                                                             idx[s:s + chunk_size]]))
    count = {"done": int(done.sum())}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        # every chunk is reported (no time or count throttling)
        bar = tqdm(total=nm * nf, initial=count["done"], desc="FE sweep", unit="frequency",
                   mininterval=0, miniters=1)

    def record(task, result):
        i, idx, _ = task
        rv, rp = result
        v[i, list(idx)], p[i, list(idx)] = rv, rp
        if kept is not None:
            kept.write(i, idx, rv, rp)
        count["done"] += len(idx)
        if bar is not None:
            bar.update(len(idx))

    try:
        failures = _run(tasks, models, mesh, executor, record)
    finally:
        if bar is not None:
            bar.close()
    if failures:
        lost = sum(len(t[1]) for t, _ in failures)
        e = failures[0][1]
        where = (f"the {count['done']} finished are in the store {str(path)!r}: rerun the same "
                 f"sweep with it to compute only the rest" if kept is not None else
                 "nothing is kept: pass store=PATH to keep finished chunks")
        raise SweepError(f"sweep: {lost} of {nm * nf} frequencies failed "
                         f"({type(e).__name__}: {e}); {where}", count["done"], nm * nf,
                         None if path is None else str(path)) from e
    if kept is not None:
        v, p = kept.read()
    return _dataset(models, single, freqs, mesh, v, p)
