"""The emission across frequency: ``Delta Z(f)``, ``R(f)``, their delays, ensembles of seeds.

* :func:`emission_sweep` -- route 1 across frequency through :func:`cochlea.studies.sweeps.sweep`
  (the smooth and the irregular model as one parameter sweep: any executor, the Zarr store),
  with ``R(f)`` read from the two input impedances through the stapes face's load, and,
  beside it, route 3 (Born) on the same executor.
* :func:`born_ensemble` -- route 3 for many roughness shapes (seeds): one WFE per frequency,
  shared by all of them.
* :func:`phase_delay` -- the phase-gradient delay ``-d arg R / d omega`` of a spectrum, s;
  :func:`bm_delay` -- the BM's group delay at its peak place, s, from the smooth model's
  sweep (coherent reflection predicts about twice it for ``R``).

Examples
--------
>>> import numpy as np
>>> from cochlea import BoxModel, Mesh, roughness
>>> from cochlea.studies import emission_spectrum
>>> m, mesh = BoxModel(bm_mass=0.2, stiffness_mass=0.644), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
>>> rough = roughness.irregular(m, roughness.bump(m, 10e-3, width=0.5e-3), eps=1e-3)
>>> ds = emission_spectrum.emission_sweep(rough, [3000.0, 3100.0], mesh)
>>> ds.delta_z.dims, bool(np.all(np.abs(ds.reflection_born) > 0))
(('frequency',), True)
"""

from __future__ import annotations

import numpy as np

from ..base.blas import limit_threads, limited
from ..base.validation import check_array, check_instance, check_integer
from ..extensions import emission
from ..model.mesh import Mesh
from ..model.parameters import BoxModel
from ..model.roughness import Irregular, profile, smooth_model
from . import sweeps

__all__ = ["emission_sweep", "born_ensemble", "phase_delay", "bm_delay", "delay_ratio"]


def _born_chunk(smooth, profiles, frequencies, mesh, incident):
    """Worker: route 3 at each frequency for each roughness ``eps g(x_n)`` (rows of
    ``profiles``), one kernel per frequency; with ``incident="fe"`` the smooth model's BM
    velocity as well (and with ``"waves"`` the wave pairs')."""
    dens = np.empty((len(frequencies), len(profiles), mesh.nx), dtype=complex)
    v = np.full((len(frequencies), mesh.nx), np.nan + 0j)
    slope, z0 = np.empty(len(frequencies), complex), np.empty(len(frequencies), complex)
    with limited():
        for i, f in enumerate(frequencies):
            kernel = emission.born_kernel(smooth, f, mesh, incident=incident)
            dens[i] = profiles * (kernel.kernel / kernel.slope)
            slope[i], z0[i] = kernel.slope, kernel.load.impedance(kernel.r0)
            if kernel.response is not None:
                v[i] = kernel.response
    r = dens.sum(axis=2)
    return r, dens, v, r * slope[:, None], z0


def _map(fn, chunks, executor):
    if executor is None:
        return [fn(*c) for c in chunks]
    futures = [executor.submit(fn, *c) for c in chunks]
    return [f.result() for f in futures]


def _chunks(freqs, size):
    return [freqs[s:s + size] for s in range(0, len(freqs), size)]


@limit_threads
def born_ensemble(models, frequencies, mesh: Mesh | None = None, *, executor=None,
                  incident: str = "fe", chunk_size: int = 4):
    """Route 3's ``R`` for several irregular models of one smooth twin, across frequency.

    One kernel per frequency (:func:`cochlea.extensions.emission.born_kernel`), shared by
    every model: an ensemble of seeds costs one FE solve (``incident="fe"``, the exact first
    order) or one WFE per frequency (``"waves"``, the projected wave pairs, whose first order
    is the exact one to a part quadratic in their field's error; ``"slow wave"``).

    Parameters
    ----------
    models : sequence of BoxModel
        Irregular models (:func:`cochlea.model.roughness.irregular`) sharing one smooth twin
        (e.g. one per seed).
    frequencies : iterable of float
        Hz.
    mesh : Mesh, optional
    executor : concurrent.futures.Executor, optional
        Chunks of frequencies run there (default: here).
    incident : str
        As for :func:`cochlea.extensions.emission.born_kernel` (default ``"fe"``).
    chunk_size : int
        Frequencies per task, >= 1.

    Returns
    -------
    xarray.Dataset
        ``reflection`` ``(frequency, member)`` and ``density`` ``(frequency, member, x)``,
        dimensionless; ``delta_z`` ``(frequency, member)`` and the smooth ``z0``, Pa s/m;
        ``v_bm`` ``(frequency, x)``, the smooth model's BM velocity per unit stapes velocity
        (``incident`` ``"fe"`` or ``"waves"``; NaN otherwise); each member's roughness (its
        ``g``'s repr, seed included) as the coordinate ``roughness``.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, roughness
    >>> m, mesh = BoxModel(bm_mass=0.2), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> seeds = [roughness.irregular(m, roughness.random_roughness(m, seed=s), eps=1e-3)
    ...          for s in range(3)]
    >>> born_ensemble(seeds, [1000.0, 1100.0], mesh).reflection.shape
    (2, 3)
    """
    import xarray as xr

    models = [check_instance(f"models[{i}]", m, BoxModel) for i, m in enumerate(models)]
    if not models:
        raise ValueError("models must hold at least one irregular BoxModel, got none")
    if len({smooth_model(m) for m in models}) != 1:
        raise ValueError("models must share one smooth model (differ in roughness only)")
    freqs = sweeps._frequencies(frequencies)
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    chunk_size = check_integer("chunk_size", chunk_size, 1)
    if incident not in emission.INCIDENT:
        raise ValueError(f"incident must be one of {emission.INCIDENT}, got {incident!r}")
    for m in models:
        if isinstance(m.partition, Irregular):
            m.partition.fit(mesh)
    smooth = smooth_model(models[0])
    profiles = np.array([profile(m, mesh.x_centres(m)) for m in models])
    parts = _map(_born_chunk, [(smooth, profiles, c, mesh, incident)
                               for c in _chunks(freqs, chunk_size)], executor)
    r, dens, v, dz, z0 = (np.concatenate([p[k] for p in parts]) for k in range(5))
    names = [repr(m.partition.g) if isinstance(m.partition, Irregular) else "smooth"
             for m in models]
    coords = {"frequency": ("frequency", np.array(freqs), {"units": "Hz"}),
              "x": ("x", mesh.x_centres(models[0]), {"units": "m"}),
              "roughness": ("member", np.array(names, dtype=object))}
    data = {"reflection": (("frequency", "member"), r, {"units": "1"}),
            "density": (("frequency", "member", "x"), dens, {"units": "1"}),
            "delta_z": (("frequency", "member"), dz, {"units": "Pa s/m"}),
            "z0": (("frequency",), z0, {"units": "Pa s/m"}),
            "v_bm": (("frequency", "x"), v, {"units": "1"})}
    return xr.Dataset(data, coords=coords, attrs={"incident": incident, "mesh": repr(mesh)})


@limit_threads
def emission_sweep(model: BoxModel, frequencies, mesh: Mesh | None = None, *,
                   executor=None, store=None, born: bool = True,
                   incident: str = "waves"):
    """``Delta Z(f)`` and ``R(f)`` of an irregular model, as an ``xarray.Dataset``.

    Route 1 runs as one :func:`cochlea.studies.sweeps.sweep` of the smooth and the
    irregular model (so a ``store`` keeps it, and a rerun computes only what is missing);
    ``R`` follows from the two input impedances through the stapes face's load
    (:class:`cochlea.extensions.emission.StapesLoad`, the smooth base region's per
    frequency).
    With ``born`` (default), route 3 is computed beside it on the same executor, scattering
    ``incident`` (:func:`cochlea.extensions.emission.born_kernel`; default the first wave
    pairs' field, no FE).

    Parameters
    ----------
    model : BoxModel
        The irregular model.
    frequencies : iterable of float
        Hz.
    mesh : Mesh, optional
    executor : concurrent.futures.Executor, optional
    store : str or os.PathLike, optional
        The sweep's Zarr store (:func:`cochlea.studies.sweeps.sweep`).
    born : bool
    incident : str

    Returns
    -------
    xarray.Dataset
        ``z0``, ``delta_z`` (Pa s/m), ``reflection`` (route 1), ``reflection_born``,
        ``delta_z_born`` and ``density_born`` (``(frequency, x)``), with the roughness's
        description (``eps``, ``g``'s repr) as attributes.
    """
    import xarray as xr

    check_instance("model", model, BoxModel)
    if not isinstance(model.partition, Irregular):
        raise ValueError("model must be irregular (cochlea.roughness.irregular), got a "
                         "smooth one")
    mesh = Mesh() if mesh is None else check_instance("mesh", mesh, Mesh)
    model.partition.fit(mesh)
    smooth = smooth_model(model)
    ds = sweeps.sweep([smooth, model], frequencies, mesh, executor=executor, store=store)
    freqs = ds.frequency.values
    z0, z = ds.p_stapes.values[0], ds.p_stapes.values[1]
    loads = _map(_loads, [(smooth, c, mesh) for c in _chunks(list(freqs), 8)], executor)
    loads = [ld for part in loads for ld in part]
    refl = np.array([ld.reflection(b) - ld.reflection(a)
                     for ld, a, b in zip(loads, z0, z, strict=True)])
    p = model.partition
    data = {"z0": (("frequency",), z0, {"units": "Pa s/m",
                                        "long_name": "smooth input impedance"}),
            "delta_z": (("frequency",), z - z0, {"units": "Pa s/m",
                                                 "long_name": "emission, full FE"}),
            "reflection": (("frequency",), refl, {"units": "1", "long_name":
                                                  "slow-wave reflection, full FE"})}
    if born:
        b = born_ensemble([model], freqs, mesh, executor=executor, incident=incident)
        data["reflection_born"] = (("frequency",), b.reflection.values[:, 0], {"units": "1"})
        data["delta_z_born"] = (("frequency",), b.delta_z.values[:, 0], {"units": "Pa s/m"})
        data["density_born"] = (("frequency", "x"), b.density.values[:, 0], {"units": "1"})
    attrs = {"eps": p.eps, "g": repr(p) if not callable(p.g) else repr(p.g),
             "base_partition": repr(p.base), "mesh": repr(mesh),
             "description": "stapes emission of an irregular BM (Delta Z = P_rough - "
             "P_smooth per unit stapes velocity)"}
    return xr.Dataset(data, coords={"frequency": ("frequency", freqs, {"units": "Hz"}),
                                    "x": ("x", ds.x.values, {"units": "m"})}, attrs=attrs)


def _loads(smooth, frequencies, mesh):
    with limited():
        return [emission.stapes_load(smooth, f, mesh) for f in frequencies]


def phase_delay(frequencies, values) -> np.ndarray:
    """The phase-gradient delay ``-d arg(values) / d omega``, s, at each frequency.

    The phase is unwrapped along the (increasing) frequencies and differentiated by
    second-order finite differences (``numpy.gradient``).

    Examples
    --------
    >>> f = np.linspace(1e3, 2e3, 11)
    >>> bool(np.allclose(phase_delay(f, np.exp(-2j * np.pi * f * 1e-3)), 1e-3))
    True
    """
    f = check_array("frequencies", frequencies, ndim=1)
    v = check_array("values", values, (len(f),), dtype=complex)
    if len(f) < 3 or np.any(np.diff(f) <= 0):
        raise ValueError("frequencies must be at least 3, strictly increasing")
    phase = np.unwrap(np.angle(v))
    return -np.gradient(phase, 2 * np.pi * f)


def bm_delay(dataset) -> tuple[np.ndarray, np.ndarray]:
    """The BM's group delay at its peak place at each frequency, from a smooth sweep.

    ``dataset``: a :func:`cochlea.studies.sweeps.sweep` result of one model. At each
    frequency the peak place is the largest ``|v_bm|``; the delay is
    ``-d arg v_bm(x_peak, f) / d omega`` at that place (the phase of the place's own
    response, differentiated across the neighbouring frequencies). Returns
    ``(x_peak m, delay s)``.
    """
    v = np.asarray(dataset.v_bm.values)
    f = np.asarray(dataset.frequency.values)
    x = np.asarray(dataset.x.values)
    peaks = np.argmax(np.abs(v), axis=1)
    delays = np.empty(len(f))
    for i, j in enumerate(peaks):
        delays[i] = phase_delay(f, v[:, j])[i]
    return x[peaks], delays


def delay_ratio(ensemble) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each member's phase-gradient delay of ``R`` over the BM's group delay at its peak.

    ``ensemble``: a :func:`born_ensemble` result with ``incident`` ``"fe"`` or ``"waves"`` (it
    holds the smooth model's BM velocity). Returns ``(ratio (member, frequency), tau_R
    (member, frequency) s, tau_BM (frequency,) s)``; coherent reflection predicts a ratio of
    about 2.

    Examples
    --------
    >>> from cochlea import BoxModel, Mesh, roughness
    >>> m, mesh = BoxModel(bm_mass=0.2), Mesh(nx=256, ny_bm=1, ny_rest=1, nz=1)
    >>> ds = born_ensemble([roughness.irregular(m, roughness.bump(m, 0.017), eps=1e-3)],
    ...                    [900.0, 1000.0, 1100.0], mesh)
    >>> delay_ratio(ds)[0].shape
    (1, 3)
    """
    if np.isnan(ensemble.v_bm.values).any():
        raise ValueError("ensemble must come from born_ensemble(..., incident='fe' or "
                         "'waves'), which holds the smooth BM velocity")
    f = ensemble.frequency.values
    r = ensemble.reflection.values
    tau_r = np.array([phase_delay(f, r[:, j]) for j in range(r.shape[1])])
    _, tau_bm = bm_delay(ensemble)
    return tau_r / tau_bm[None, :], tau_r, tau_bm
