"""Benchmarks of the emission of an irregular BM (``cochlea.extensions.emission``).

Three targets:

1. ``Delta Z`` at one frequency by the full FE route (``emission.fe_emission``: two systems
   eliminated from the helicotrema, shared where their segments are equal) against one
   ``fe.solve``: at most 2 x. Timed for a bump (much of the elimination shared) and for
   random roughness along the whole BM (nothing shared).
2. First-order scattering (Born) over 64 frequencies against the FE route over the same 64:
   Born at most the FE route. Timed for Born's three incident fields: the first two wave
   pairs' field (the default, projected; one WFE per frequency), the WFE's slow wave alone (one WFE)
   and the smooth FE field (one FE solve per frequency).
3. 32 seeds x 64 frequencies on 2 worker processes (``emission_spectrum.born_ensemble``, one
   kernel per frequency shared by the seeds), start-up of the pool included: at most 3 min.

Writes ``benchmarks/results_emission.json`` (the date, the machine, its load average).
Usage: ``python benchmarks/emission.py`` (one BLAS thread, as the Makefile sets).
"""

from __future__ import annotations

import datetime
import json
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from threads import machine  # benchmarks/threads.py (this folder is on sys.path)

from cochlea import BoxModel, Mesh, emission, emission_spectrum, fe, roughness
from cochlea.model.parameters import BM_MASS_FE

#: The model of benchmarks/run.py: the FE figures' reading (plate mass plus the grid's
#: added mass sets the stiffness).
MODEL = BoxModel(bm_mass=BM_MASS_FE, stiffness_mass=BM_MASS_FE + 0.444)
FREQUENCY = 1000.0
FREQUENCIES = np.geomspace(500.0, 4000.0, 64)


def timed(func, repeat: int = 5) -> dict:
    """Median and minimum wall time (s) of ``func()`` over ``repeat`` runs, after one
    untimed run."""
    func()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(times), "min_s": min(times), "repeat": repeat}


def once(func) -> float:
    t0 = time.perf_counter()
    func()
    return time.perf_counter() - t0


def main() -> int:
    model, mesh = MODEL, Mesh()
    bump = roughness.irregular(model, roughness.bump(model, 10e-3), eps=1e-3)
    rough = roughness.irregular(model, roughness.random_roughness(model, seed=0), eps=1e-3)
    out: dict = {}

    solve = timed(lambda: fe.solve(model, FREQUENCY, mesh))
    one = {"fe.solve": solve}
    for name, m in (("bump", bump), ("random roughness", rough)):
        t = timed(lambda m=m: emission.fe_emission(m, FREQUENCY, mesh))
        t["ratio_to_fe_solve"] = t["median_s"] / solve["median_s"]
        one[f"fe_emission, {name}"] = t
    out["one_frequency"] = {**one, "target": "fe_emission <= 2 x fe.solve",
                            "frequency_hz": FREQUENCY}

    many = {}
    for name, m in (("bump", bump), ("random roughness", rough)):
        many[f"fe route, {name}"] = once(
            lambda m=m: [emission.fe_emission(m, f, mesh) for f in FREQUENCIES])
    many["born, wave pairs"] = once(
        lambda: [emission.born_emission(rough, f, mesh) for f in FREQUENCIES])
    many["born, slow wave alone"] = once(
        lambda: [emission.born_emission(rough, f, mesh, incident="slow wave")
                 for f in FREQUENCIES])
    many["born, FE field"] = once(
        lambda: [emission.born_emission(rough, f, mesh, incident="fe") for f in FREQUENCIES])
    out["sixty_four_frequencies_s"] = {**many, "target": "born <= fe route",
                                       "frequencies": len(FREQUENCIES)}

    seeds = [roughness.irregular(model, roughness.random_roughness(model, seed=s), eps=1e-3)
             for s in range(32)]

    def ensemble():
        with ProcessPoolExecutor(2) as pool:
            emission_spectrum.born_ensemble(seeds, FREQUENCIES, mesh, executor=pool)

    out["ensemble_32_seeds_64_frequencies_2_workers_s"] = {
        "born, FE field (pool start-up included)": once(ensemble), "target_s": 180.0}

    path = Path(__file__).with_name("results_emission.json")
    path.write_text(json.dumps({
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python benchmarks/emission.py", *sys.argv[1:]]),
        "machine": machine(), "load_average": [round(v, 2) for v in os.getloadavg()],
        **out}, indent=1) + "\n")
    print(json.dumps(out, indent=1))
    print(f"written {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
