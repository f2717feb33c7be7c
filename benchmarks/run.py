"""Benchmarks of the paper-sized analyses and their cost growth (``make bench``).

Prints a table of median wall times (and peak memory allocated by numpy, via tracemalloc)
and writes ``benchmarks/results.json`` (with the date and the machine), which is committed:
the book's performance chapter shows those stored results, and times only the floor
(:func:`floor_case`) live. Run with one BLAS thread
(``OMP_NUM_THREADS=1``, as the Makefile sets; the package's hot paths set their own,
:mod:`cochlea.base.blas`); ``benchmarks/threads.py`` times the headline calls in the thread
settings a user has.

The cross-section benchmark (:func:`sections_case`) solves the FE model on refined faces,
8 x 4 up to 64 x 32, in duct modes (``fe.solve(method="modes")``, :mod:`cochlea.solvers.duct_modes`)
and, where it fits in memory and time, by the block elimination (``method="blocks"``), and fits the
growth exponent of the cost against the nodes per face
(:func:`cochlea.paper.quantities.cost_growth`).

Sweeps across processes (:func:`sweeps_case`): the serial sweep against the sum of its
``fe.solve`` calls, and 256 frequencies on a Dask ``LocalCluster`` of 1 and 2 workers
(start-up included), with each worker's peak memory and the scheduler's cost per task
(:func:`cochlea.studies.parallel_scaling.measure`).

The floor of an exact FE solve on the paper's grid (:func:`floor_case`, ``--floor``): its
segments, and the per-face LAPACK kernels of the block elimination (``gesv`` of a face with
its ``n_face + 1`` right-hand sides, one ``n_face``-cube product) against the cheapest exact
dense step a face could have (the inverse of its complex symmetric Schur complement,
``sytrf`` + ``sytri``; every exact elimination along x needs one per face, see
:mod:`cochlea.solvers.duct_modes`), times the ``nx - 1`` faces.

Usage: ``python benchmarks/run.py [--quick] [--sections-only] [--finest NY_BM]
[--sweeps-only] [--floor]``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as spla
from threads import machine  # benchmarks/threads.py (this folder is on sys.path)

from cochlea import (
    BoxModel,
    Mesh,
    blas,
    chambers,
    convergence,
    coupled_plate,
    decomposition,
    duct_modes,
    fe,
    parallel_scaling,
    partition,
    quantities,
    segments,
    statespace,
    wfe,
)
from cochlea.model.parameters import BM_MASS_FE

MODEL = BoxModel(bm_mass=BM_MASS_FE, stiffness_mass=BM_MASS_FE + 0.444)
FREQUENCY = 1000.0


def measure(func, repeat: int = 5, memory: bool = True, warmup: bool = True,
            done=()) -> dict:
    """Median and minimum wall time (s) of ``func()`` over ``repeat`` runs, and (``memory``)
    its peak numpy memory (MiB) in one more run under tracemalloc; ``warmup``: one run
    first, untimed (imports, caches). ``done``: wall times (s) of runs already made, which
    count among the ``repeat``."""
    if warmup:
        func()
    times = list(done)
    for _ in range(repeat - len(times)):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    peak = float("nan")
    if memory:
        tracemalloc.start()
        func()
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
    return {"median_s": statistics.median(times), "min_s": min(times),
            "peak_mib": peak, "repeat": repeat}


def paper_case(repeat: int = 7, warmup: bool = True, beyond: bool = True,
               slow: float | None = None) -> dict[str, dict]:
    """The paper-sized analyses: FE solve, WFE analysis, decompositions.

    ``warmup=False`` skips each item's untimed first run (the book's chapter: with
    ``repeat >= 3`` the median already discards one slow first run). ``beyond=False`` leaves
    out the models beyond the paper (the active partition, the 1D state space, the coupled
    BM), which ``make bench`` times against their issues' targets. ``slow`` (s): an item
    whose first run took longer is not run again: that run is its time (``repeat`` 1) and
    its memory is not measured (NaN) -- the book's reduced set, where a median of three
    is needed only against the noise of the short items."""
    mesh = Mesh()
    seg = segments.segment_stiffness(MODEL, FREQUENCY, mesh)
    res = fe.solve(MODEL, FREQUENCY, mesh)
    t0 = time.perf_counter()
    waves = wfe.analyse(MODEL, FREQUENCY, mesh)
    first = {"wfe.analyse (all 512 segments, tracking)": time.perf_counter() - t0}
    active = MODEL.replace(partition=partition.Zweig(gain=0.1))     # in the stable range
    model_1d = BoxModel(bm_mass=0.3, partition=partition.Zweig(gain=0.1))
    a = fe.system_matrix(seg)          # the same global system, for a general sparse solver
    rhs = np.zeros(a.shape[0], dtype=complex)
    rhs[:mesh.n_face] = segments.stapes_flux(MODEL, FREQUENCY, mesh)
    paper = {
        "segments.segment_stiffness": lambda: segments.segment_stiffness(MODEL, FREQUENCY, mesh),
        "fe.solve (assembly + solve + post-processing)": lambda: fe.solve(MODEL, FREQUENCY, mesh),
        "fe.solve given the segments": lambda: fe.solve(seg),
        "scipy spsolve (SuperLU) of the same system": lambda: spla.spsolve(a, rhs),
        "wfe.analyse (all 512 segments, tracking)": lambda: wfe.analyse(MODEL, FREQUENCY, mesh),
    }
    beyond_paper = {
        "fe.solve, active partition (Zweig, gain 0.1)": lambda: fe.solve(active, FREQUENCY, mesh),
        "wfe.analyse, active partition (Zweig, gain 0.1)":
            lambda: wfe.analyse(active, FREQUENCY, mesh),
        "statespace.growth_rate (1D, 100 cells, Pade 8)":
            lambda: statespace.growth_rate(model_1d, n=100, order=8),
        "coupled_plate.wavenumbers (one section, ratio 0.1)":
            lambda: coupled_plate.wavenumbers(MODEL, FREQUENCY, 25e-3, 0.1, mesh=mesh),
        "coupled FE, joined BM (faces + solve, ratio 1)":
            lambda: coupled_plate.solve(coupled_plate.faces(MODEL, FREQUENCY, 1.0, mesh)),
        "coupled WFE, joined BM (faces + analyse, ratio 1)":
            lambda: coupled_plate.analyse(coupled_plate.faces(MODEL, FREQUENCY, 1.0, mesh)),
    }
    post = {
        "decomposition.decompose": lambda: decomposition.decompose(res, waves),
        "decomposition.decompose_wkb (iterated)": lambda: decomposition.decompose_wkb(
            res, waves, decomposition.wkb_normalise(waves, iterate=True)),
    }
    if beyond:
        joined = coupled_plate.solve(coupled_plate.faces(MODEL, FREQUENCY, 1.0, mesh))
        joined_waves = coupled_plate.analyse(joined.faces)
        beyond_paper["coupled_plate.decompose, joined BM (ratio 1)"] = (
            lambda: coupled_plate.decompose(joined, joined_waves))
    cases = {**paper, **(beyond_paper if beyond else {}), **post}
    out = {}
    for name, func in cases.items():
        if slow is not None and name not in first:
            t0 = time.perf_counter()
            func()
            first[name] = time.perf_counter() - t0
        if slow is not None and first[name] > slow:
            out[name] = measure(func, 1, memory=False, warmup=False, done=[first[name]])
        else:
            done = [first[name]] if slow is not None else []
            out[name] = measure(func, repeat, warmup=warmup, done=done)
    return out


def two_chambers(repeat: int = 5) -> dict[str, dict]:
    """Both chambers on the paper's grid (targets: FE <= 0.3 s, WFE <= 3 s).

    Equal chambers use the exact split into symmetric and antisymmetric fields; the
    unequal case (H_ST = H / 2) eliminates and analyses all ``2 n_face`` pressures a face.
    """
    mesh = Mesh()
    equal = chambers.TwoChamberModel(MODEL)
    unequal = equal.replace(height_st=MODEL.height / 2)
    seg = chambers.two_chamber_segments(equal, FREQUENCY, mesh)
    res, waves = chambers.solve(seg), chambers.analyse(seg)
    return {
        "chambers.two_chamber_segments": measure(
            lambda: chambers.two_chamber_segments(equal, FREQUENCY, mesh), repeat),
        "chambers.solve (equal, stapes + round window)": measure(
            lambda: chambers.solve(equal, FREQUENCY, mesh), repeat),
        "chambers.solve (equal, full elimination)": measure(
            lambda: chambers.solve(seg, split=False), 1, memory=False),
        "chambers.solve (unequal heights)": measure(
            lambda: chambers.solve(unequal, FREQUENCY, mesh), 1, memory=False),
        "chambers.analyse (equal, split)": measure(
            lambda: chambers.analyse(equal, FREQUENCY, mesh), repeat),
        "chambers.analyse (unequal heights, 90 x 90)": measure(
            lambda: chambers.analyse(unequal, FREQUENCY, mesh), 1, memory=False,
            warmup=False),
        "chambers.decompose": measure(lambda: chambers.decompose(res, waves), repeat),
    }


def growth(nxs=(256, 512, 1024, 2048, 4096), sections=((4, 4, 4), (8, 8, 8), (16, 16, 16)),
           section_nx: int = 512, repeat: int = 3, wfe_too: bool = True,
           wfe_nxs=None) -> dict:
    """FE (and WFE) cost against nx (paper cross-section) and against the cross-section.

    ``wfe_nxs``: the segment counts the WFE is timed on (one run each, no memory run);
    default all of ``nxs`` when ``wfe_too``.
    """
    out = {"nx": [], "section": []}
    wfe_nxs = (nxs if wfe_too else ()) if wfe_nxs is None else wfe_nxs
    with warnings.catch_warnings():
        # nx = 256 is coarser than the BM plate's elements are wide (PlateWarning) and has
        # too few segments per wavelength where the slow wave is shortest (AliasingWarning):
        # both are about accuracy, which the timings here do not use (the WFE chapter
        # explains both warnings)
        warnings.simplefilter("ignore", segments.PlateWarning)
        warnings.simplefilter("ignore", wfe.AliasingWarning)
        for nx in nxs:
            mesh = Mesh(nx=nx)
            row = {"nx": nx, "fe": measure(lambda m=mesh: fe.solve(MODEL, FREQUENCY, m), repeat)}
            if nx in wfe_nxs:
                row["wfe"] = measure(lambda m=mesh: wfe.analyse(MODEL, FREQUENCY, m), 1,
                                     memory=False, warmup=False)
            out["nx"].append(row)
        for ny_bm, ny_rest, nz in sections:
            mesh = Mesh(nx=section_nx, ny_bm=ny_bm, ny_rest=ny_rest, nz=nz)
            # the block elimination, whose cube-of-the-face growth the book describes (the
            # duct modes are timed by sections_case)
            row = {"section": f"{ny_bm + ny_rest} x {nz}", "n_face": mesh.n_face, "nx": section_nx,
                   "fe": measure(lambda m=mesh: fe.solve(MODEL, FREQUENCY, m, method="blocks"),
                                 repeat, warmup=False)}
            out["section"].append(row)
    return out


#: The refined cross-sections, (ny_bm, ny_rest, nz): 8 x 4 (the paper's), 16 x 8, 32 x 16, 64 x 32.
SECTIONS = ((4, 4, 4), (8, 8, 8), (16, 16, 16), (32, 32, 32))
#: The block elimination is timed up to this many nodes per face (16 x 8: 153); beyond, it
#: needs ``duct_modes.memory_estimate(mesh, "blocks")`` (7.5 GiB on 32 x 16) and minutes.
BLOCKS_UP_TO = 153


def sections_case(sections=SECTIONS, repeat: int = 3, nx: int = 512) -> list[dict]:
    """``fe.solve`` (segments included) on refined cross-sections, by duct modes and blocks.

    One row per section: nodes per face, wall time (median/min of ``repeat``, one run on
    faces of more than 1000 nodes) and peak numpy memory of each method, the rank the
    duct-mode elimination kept, the largest relative difference between the two methods'
    BM velocities where both ran, and the memory estimates the guard uses.
    """
    rows = []
    for ny_bm, ny_rest, nz in sections:
        mesh = Mesh(nx=nx, ny_bm=ny_bm, ny_rest=ny_rest, nz=nz)
        reps = repeat if mesh.n_face <= 1000 else 1
        row = {"section": f"{ny_bm + ny_rest} x {nz}", "n_face": mesh.n_face, "nx": nx,
               "estimate_mib": {m: duct_modes.memory_estimate(mesh, m) / 2**20
                                for m in ("modes", "blocks")}}
        row["modes"] = measure(lambda m=mesh: fe.solve(MODEL, FREQUENCY, m, method="modes"),
                               reps, warmup=mesh.n_face <= 1000)
        seg = segments.segment_stiffness(MODEL, FREQUENCY, mesh)
        row["rank"] = duct_modes.solve_pressure(duct_modes.duct_segments(seg)).rank
        if mesh.n_face <= BLOCKS_UP_TO:
            row["blocks"] = measure(lambda m=mesh: fe.solve(MODEL, FREQUENCY, m,
                                                            method="blocks"), reps)
            a, b = fe.solve(seg, method="modes").v_bm, fe.solve(seg, method="blocks").v_bm
            row["max_rel_diff_v_bm"] = float(abs(a - b).max() / abs(b).max())
        rows.append(row)
    return rows


def wfe_sections_case(sections=((8, 8, 8), (16, 16, 16)), n_waves: int = 10,
                      nx: int = 512) -> list[dict]:
    """``wfe.analyse(..., n_waves=10)`` (segments included) on refined cross-sections: the
    least attenuated waves by Arnoldi in duct modes, followed along x (one run each; issue
    12's target: 32 x 16 over 512 segments <= 20 s)."""
    rows = []
    for ny_bm, ny_rest, nz in sections:
        mesh = Mesh(nx=nx, ny_bm=ny_bm, ny_rest=ny_rest, nz=nz)
        t0, c0 = time.perf_counter(), time.process_time()
        wfe.analyse(MODEL, FREQUENCY, mesh, n_waves=n_waves)
        rows.append({"section": f"{ny_bm + ny_rest} x {nz}", "n_face": mesh.n_face,
                     "n_waves": n_waves, "wall_s": time.perf_counter() - t0,
                     "cpu_s": time.process_time() - c0})
    return rows


def convergence_case(sections=SECTIONS, nx: int = 512) -> dict:
    """:func:`cochlea.studies.convergence.across_sections` of the book's FE reading on ``sections``
    (the book's convergence chapter stops at 32 x 16; this adds 64 x 32), with its wall
    time."""
    t0 = time.perf_counter()
    c = convergence.across_sections(MODEL, FREQUENCY, sections=sections, nx=nx)
    return {"wall_s": time.perf_counter() - t0, "sections": [list(s) for s in sections],
            "labels": c.labels(), "n_face": c.n_face.tolist(),
            **{name: getattr(c, name).tolist() for name in c.QUANTITIES},
            "added_mass_exact": c.added_mass_exact,
            "orders": {k: v.tolist() for k, v in c.orders.items()},
            "richardson": c.richardson}


def _print_convergence(r: dict) -> None:
    print(f"\nconvergence across the section ({r['wall_s']:.1f} s):")
    print(f"{'section':>8s} {'peak mm':>9s} {'level dB':>9s} {'zeta':>8s} {'added mass':>11s}")
    for i, label in enumerate(r["labels"]):
        print(f"{label:>8s} {r['peak_place'][i] * 1e3:9.3f} {r['peak_level'][i]:9.3f} "
              f"{r['damping_threshold'][i]:8.4f} {r['added_mass'][i]:11.4f}")
    o, rich = r["orders"], r["richardson"]
    for name in ("peak_place", "peak_level", "damping_threshold", "added_mass"):
        print(f"  {name}: orders {[round(v, 2) for v in o[name]]}, Richardson {rich[name]:.6g}")


def sweeps_case(n_frequencies: int = 256, n_serial: int = 16, kind: str = "dask") -> dict:
    """Sweeps on the paper's mesh: the serial overhead, and 1 vs 2 workers of ``kind``.

    ``overhead_ratio``: a serial sweep of ``n_serial`` frequencies over the sum of its
    ``fe.solve`` calls (the fastest of three alternating runs each); ``scaling``:
    :func:`cochlea.studies.parallel_scaling.measure` of ``n_frequencies`` frequencies from 200 Hz to
    10 kHz, as a dict (with ``speedup`` and ``predicted``).
    """
    import dataclasses

    sweep_s, solves_s = parallel_scaling.serial_overhead(MODEL, np.geomspace(200, 1e4, n_serial))
    s = parallel_scaling.measure(MODEL, np.geomspace(200, 1e4, n_frequencies), workers=(1, 2),
                        kind=kind, n_solve=8)
    out = dataclasses.asdict(s)
    out.update(speedup=s.speedup, predicted=[s.predict(i) for i in range(len(s.workers))],
               predicted_had=[s.predict(i, had=True) for i in range(len(s.workers))],
               n_tasks=s.n_tasks)
    return {"serial_sweep_s": sweep_s, "sum_of_solves_s": solves_s,
            "overhead_ratio": sweep_s / solves_s, "n_serial": n_serial, "scaling": out}


def stacked_case(n_frequencies: int = 50, repeat: int = 5) -> list[dict]:
    """``fe.solve_many`` against ``fe.solve`` at each frequency (the fastest of ``repeat``
    alternating runs each), on the click chapter's 512 x (2 x 2) grid, where the
    frequencies are eliminated together, and on the paper's, where they are not."""
    from cochlea import click_response

    model, out = MODEL, []
    freqs = click_response.click_frequencies(20e-3, 10e3)[:n_frequencies]
    for mesh in (Mesh(nx=512, ny_bm=2, ny_rest=2, nz=2), Mesh()):
        one, many = [], []
        for _ in range(repeat):
            t0 = time.perf_counter()
            for f in freqs:
                fe.solve(model, f, mesh)
            t1 = time.perf_counter()
            fe.solve_many(model, freqs, mesh)
            one.append(t1 - t0)
            many.append(time.perf_counter() - t1)
        out.append({"mesh": str(mesh), "n_face": mesh.n_face, "n_frequencies": len(freqs),
                    "stacked": mesh.n_face <= fe.BATCHED_UP_TO, "solve_s": min(one),
                    "solve_many_s": min(many)})
    return out


def _print_stacked(rows: list[dict]) -> None:
    for r in rows:
        print(f"{r['n_frequencies']} frequencies on {r['n_face']} nodes a face "
              f"({'stacked' if r['stacked'] else 'one at a time'}): fe.solve each "
              f"{r['solve_s']:.3f} s, fe.solve_many {r['solve_many_s']:.3f} s "
              f"({r['solve_s'] / r['solve_many_s']:.2f} times as fast)")


def _print_sweeps(r: dict) -> None:
    print(f"\nserial sweep of {r['n_serial']} frequencies: {r['serial_sweep_s']:.2f} s, its "
          f"fe.solve calls {r['sum_of_solves_s']:.2f} s: overhead ratio "
          f"{r['overhead_ratio']:.3f}")
    s = r["scaling"]
    print(f"{s['n_frequencies']} frequencies on a {s['kind']} executor, {s['n_tasks']} tasks "
          f"of {s['chunk_size']}; t_solve {s['t_solve']:.3f} s (CPU); load average {s['load']:.2f} "
          f"on {s['cpus']} CPUs")
    print("(model s: a core for each worker; model had s: on the cores the workers had)")
    print(f"{'workers':>8s} {'wall s':>8s} {'model s':>8s} {'model had s':>12s} "
          f"{'start-up s':>11s} {'task ms':>8s} {'peak MiB':>9s} {'own MiB':>8s} "
          f"{'cores had':>10s} "
          f"{'speed-up':>9s}")
    for i, n in enumerate(s["workers"]):
        print(f"{n:8d} {s['wall'][i]:8.2f} {s['predicted'][i]:8.2f} "
              f"{s['predicted_had'][i]:12.2f} {s['startup'][i]:11.2f} "
              f"{s['task_cost'][i] * 1e3:8.2f} {s['peak_rss'][i]:9.0f} "
              f"{s['unique'][i]:8.0f} {s['cores'][i]:10.2f} "
              f"{s['speedup'][i]:9.2f}")


#: ``fe.solve`` on the paper's grid (segments included) is to take at most this many times the
#: floor: its segments plus one symmetric inverse a face (:func:`floor_case`).
FLOOR_TARGET = 3


def floor_case(repeat: int = 2000, runs: int = 7) -> dict:
    """Seconds of the paper grid's segments and ``fe.solve`` (median of ``runs``), and of each
    per-face kernel (mean of ``repeat`` calls on a 45-node face's random complex symmetric
    block, well conditioned), with the floors they imply for ``nx - 1`` faces."""
    import scipy.linalg as sla

    mesh = Mesh()
    m, faces = mesh.n_face, mesh.nx - 1
    seg_s = measure(lambda: segments.segment_stiffness(MODEL, FREQUENCY, mesh), runs,
                    memory=False)["median_s"]
    seg = segments.segment_stiffness(MODEL, FREQUENCY, mesh)
    solve_s = measure(lambda: fe.solve(seg, method="blocks"), runs, memory=False)["median_s"]
    full_s = measure(lambda: fe.solve(MODEL, FREQUENCY, mesh), runs, memory=False)["median_s"]
    rng = np.random.default_rng(0)
    a = rng.standard_normal((m, m)) + 1j * rng.standard_normal((m, m))
    a = a + a.T + 4 * m * np.eye(m)
    b = np.asfortranarray(rng.standard_normal((m, m + 1)) + 0j)
    gesv = sla.lapack.get_lapack_funcs(("gesv",), dtype=complex)[0]
    sytrf, sytri = sla.lapack.zsytrf, sla.lapack.zsytri
    af = np.asfortranarray(a)

    def inverse():
        ldu, ipiv, _ = sytrf(af.copy(order="F"), lower=1, overwrite_a=1)
        sytri(ldu, ipiv, lower=1, overwrite_a=1)

    def mean(func):
        func()
        t = time.perf_counter()
        for _ in range(repeat):
            func()
        return (time.perf_counter() - t) / repeat

    with blas.limited():     # BLAS on the threads the package's hot paths run with
        kernels = {"gesv (face, n_face + 1 columns)": mean(lambda: gesv(a, b)),
                   "n_face^3 product": mean(lambda: a @ a),
                   "sytrf + sytri (symmetric inverse)": mean(inverse)}
    return {"n_face": m, "faces": faces, "segments_s": seg_s, "fe_solve_given_segments_s":
            solve_s, "fe_solve_s": full_s, "kernels_s": kernels,
            "blocks_kernels_floor_s": faces * (kernels["gesv (face, n_face + 1 columns)"]
                                               + kernels["n_face^3 product"]),
            "exact_dense_floor_s": faces * kernels["sytrf + sytri (symmetric inverse)"]}


def _print_floor(r: dict) -> None:
    print(f"\nexact FE solve on the paper's grid ({r['faces']} faces of {r['n_face']} nodes):")
    print(f"  segment_stiffness                        {r['segments_s'] * 1e3:7.1f} ms")
    solve = r["fe_solve_given_segments_s"]
    print(f"  fe.solve given the segments (blocks)     {solve * 1e3:7.1f} ms")
    for name, sec in r["kernels_s"].items():
        print(f"  one face: {name:34s} {sec * 1e6:6.1f} us")
    print(f"  the block elimination's kernels x faces  {r['blocks_kernels_floor_s'] * 1e3:7.1f} ms")
    print(f"  one symmetric inverse a face x faces     {r['exact_dense_floor_s'] * 1e3:7.1f} ms")
    floor = r["segments_s"] + r["exact_dense_floor_s"]
    print(f"  -> segments + that floor                 {floor * 1e3:7.1f} ms")
    print(f"  fe.solve (segments included)             {r['fe_solve_s'] * 1e3:7.1f} ms"
          f" = {r['fe_solve_s'] / floor:.2f} x the floor")


def write(name: str, results: dict, argv) -> Path:
    """Write ``results`` to ``benchmarks/<name>`` with the date, the command, the machine and
    its load average (1, 5 and 15 minutes) as the run ends: the other work it shared with."""
    out = Path(__file__).with_name(name)
    out.write_text(json.dumps({
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python benchmarks/run.py", *(sys.argv[1:] if argv is None
                                                            else argv)]),
        "machine": machine(), "load_average": [round(v, 2) for v in os.getloadavg()],
        **results}, indent=1) + "\n")
    print(f"\nwritten {out}")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and repeats")
    parser.add_argument("--sections-only", action="store_true",
                        help="only the refined cross-sections (duct modes against blocks)")
    parser.add_argument("--finest", type=int, default=32,
                        help="the finest section's ny_bm (= ny_rest = nz): 4, 8, 16 or 32")
    parser.add_argument("--sweeps-only", action="store_true",
                        help="only the sweeps across processes (results_sweeps.json)")
    parser.add_argument("--floor", action="store_true",
                        help="only the floor of an exact FE solve on the paper's grid")
    parser.add_argument("--stacked", action="store_true",
                        help="only fe.solve_many against fe.solve at each frequency")
    args = parser.parse_args(argv)
    print(f"Python {sys.version.split()[0]}; paper mesh {Mesh()}")
    if args.floor:
        _print_floor(floor_case())
        return 0
    if args.stacked:
        _print_stacked(stacked_case())
        return 0
    if args.sweeps_only:
        r = sweeps_case(64 if args.quick else 256)
        _print_sweeps(r)
        write("results_sweeps.json", {"sweeps": r}, argv)
        return 0
    chosen = tuple(s for s in SECTIONS if s[0] <= (8 if args.quick else args.finest))
    rows = sections_case(chosen, 1 if args.quick else 3)
    print(f"\n{'section':>8s} {'n_face':>7s} {'modes s':>8s} {'MiB':>7s} {'rank':>5s} "
          f"{'blocks s':>9s} {'MiB':>7s} {'max rel diff':>13s}")
    for r in rows:
        b = r.get("blocks", {})
        print(f"{r['section']:>8s} {r['n_face']:7d} {r['modes']['median_s']:8.3f} "
              f"{r['modes']['peak_mib']:7.0f} {r['rank']:5d} "
              f"{b.get('median_s', float('nan')):9.3f} {b.get('peak_mib', float('nan')):7.0f} "
              f"{r.get('max_rel_diff_v_bm', float('nan')):13.1e}")
    n_face = [r["n_face"] for r in rows]
    seconds = [r["modes"]["min_s"] for r in rows]
    exponent = quantities.growth_exponent(n_face, seconds)
    print(f"duct-mode cost ~ n_face^{exponent:.2f} (fitted over n_face = {n_face})")
    fine = wfe_sections_case(tuple(s for s in chosen if s[0] > 4))
    for r in fine:
        print(f"wfe.analyse(n_waves={r['n_waves']}) on {r['section']}: {r['wall_s']:.2f} s "
              f"wall, {r['cpu_s']:.2f} s CPU")
    conv = convergence_case(chosen) if len(chosen) >= 3 else None
    if conv is not None:
        _print_convergence(conv)
    results = {"sections": rows, "sections_fit": {"n_face": n_face, "seconds": seconds,
                                                  "exponent": exponent}, "wfe_sections": fine,
               "convergence": conv}
    if args.sections_only:
        write("results_sections.json", results, argv)
        return 0
    paper = paper_case(3 if args.quick else 7)
    print(f"\n{'paper-sized analysis':48s} {'median s':>9s} {'min s':>8s} {'peak MiB':>9s}")
    for name, r in paper.items():
        print(f"{name:48s} {r['median_s']:9.3f} {r['min_s']:8.3f} {r['peak_mib']:9.1f}")
    both = two_chambers(2 if args.quick else 5)
    print(f"\n{'both chambers, paper grid':48s} {'median s':>9s} {'min s':>8s} {'peak MiB':>9s}")
    for name, r in both.items():
        print(f"{name:48s} {r['median_s']:9.3f} {r['min_s']:8.3f} {r['peak_mib']:9.1f}")
    if args.quick:
        g = growth(nxs=(256, 512, 1024), sections=((4, 4, 4), (8, 8, 8)), section_nx=128,
                   repeat=1)
    else:
        g = growth()
    print(f"\n{'nx':>6s} {'FE median s':>12s} {'FE MiB':>8s} {'WFE s':>8s}")
    for row in g["nx"]:
        wfe_s = row.get("wfe", {}).get("median_s", float("nan"))
        print(f"{row['nx']:6d} {row['fe']['median_s']:12.3f} {row['fe']['peak_mib']:8.1f} "
              f"{wfe_s:8.2f}")
    print(f"\n{'section':>8s} {'n_face':>7s} {'FE median s':>12s} {'FE MiB':>8s}")
    for row in g["section"]:
        print(f"{row['section']:>8s} {row['n_face']:7d} {row['fe']['median_s']:12.3f} "
              f"{row['fe']['peak_mib']:8.1f}")
    sw = sweeps_case(64 if args.quick else 256)
    _print_sweeps(sw)
    stacked = stacked_case(repeat=2 if args.quick else 5)
    _print_stacked(stacked)
    write("results.json", {"paper": paper, "two_chambers": both, "growth": g, **results,
                           "sweeps": sw, "stacked": stacked}, argv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
