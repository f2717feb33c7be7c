"""The headline calls in the thread settings a user has (part of ``make bench``).

Each headline call is timed in a fresh Python process, in these environments:

``OMP_NUM_THREADS=1``
    ``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS`` and ``MKL_NUM_THREADS`` set to 1, as the
    Makefile sets them for the book and the tests;
``default``
    none of them set, nor ``COCHLEA_BLAS_THREADS``: what a user who installs the package and
    calls it from their own Python has (the package limits its own hot paths,
    :mod:`cochlea.base.blas`);
``default, limit off``
    the default environment with ``COCHLEA_BLAS_THREADS=inherit``: the package leaves BLAS
    on the threads the environment gives it (numpy's and scipy's OpenBLAS: one a core);

and the first two again beside one CPU-bound competing process (a pure-Python busy loop),
which this script starts before the timings and stops after them.

Writes ``benchmarks/results_threads.json`` (the machine, the date, the times) for the book's
performance chapter. Usage: ``python benchmarks/threads.py [--quick]``; ``--child`` is the
timed process's own entry point.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

OUT = Path(__file__).with_name("results_threads.json")
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "COCHLEA_BLAS_THREADS")
#: name -> (variables set on top of the caller's environment less THREAD_VARIABLES, busy)
ENVIRONMENTS = {
    "OMP_NUM_THREADS=1": ({"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                           "MKL_NUM_THREADS": "1"}, False),
    "default": ({}, False),
    "default, limit off": ({"COCHLEA_BLAS_THREADS": "inherit"}, False),
    "OMP_NUM_THREADS=1, busy": ({"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                                 "MKL_NUM_THREADS": "1"}, True),
    "default, busy": ({}, True),
}
#: The acceptance ratios: (environment, against, at most).
TARGETS = (("default", "OMP_NUM_THREADS=1", 1.15),
           ("default, busy", "OMP_NUM_THREADS=1, busy", 1.3))
#: Seconds at most in the default environment, by call.
LIMITS_S = {"fe.solve, 32 x 16": 2.0, "fe.solve, 64 x 32": 8.0}


def headline_calls(quick: bool = False) -> dict:
    """name -> (call, repeats): the headline analyses at 1 kHz on the book's FE reading."""
    from cochlea import BoxModel, Mesh, chambers, decomposition, fe, wfe
    from cochlea.model.parameters import BM_MASS_FE

    model = BoxModel(bm_mass=BM_MASS_FE, stiffness_mass=BM_MASS_FE + 0.444)
    f, paper = 1000.0, Mesh()
    res, waves = fe.solve(model, f, paper), wfe.analyse(model, f, paper)
    both = chambers.TwoChamberModel(model)
    calls = {
        "fe.solve, paper grid": (lambda: fe.solve(model, f, paper), 7),
        "wfe.analyse, paper grid": (lambda: wfe.analyse(model, f, paper), 5),
        "decomposition.decompose": (lambda: decomposition.decompose(res, waves), 7),
        "chambers.solve, both chambers": (lambda: chambers.solve(both, f, paper), 5),
        "fe.solve, 32 x 16": (lambda: fe.solve(model, f, Mesh(ny_bm=16, ny_rest=16, nz=16)),
                              3),
    }
    if not quick:
        calls["fe.solve, 64 x 32"] = (
            lambda: fe.solve(model, f, Mesh(ny_bm=32, ny_rest=32, nz=32)), 1)
    return calls


def child(quick: bool) -> dict:
    """Time each headline call here: one untimed run first (but for single runs), then
    ``repeats`` timed runs; median and minimum wall seconds."""
    out = {}
    for name, (call, repeats) in headline_calls(quick).items():
        if repeats > 1:
            call()
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            call()
            times.append(time.perf_counter() - t0)
        out[name] = {"median_s": statistics.median(times), "min_s": min(times),
                     "repeat": repeats}
    return out


def _environment(extra: dict) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    env.update(extra)
    return env


def run(environments=ENVIRONMENTS, quick: bool = False) -> dict:
    """Each environment's times, from a fresh process each (see the module's docstring)."""
    out = {}
    for name, (extra, busy) in environments.items():
        burner = (subprocess.Popen([sys.executable, "-c", "while True: pass"])
                  if busy else None)
        try:
            cmd = [sys.executable, __file__, "--child"] + (["--quick"] if quick else [])
            done = subprocess.run(cmd, env=_environment(extra), check=True,
                                  capture_output=True, text=True)
        finally:
            if burner is not None:
                burner.kill()
                burner.wait()
        out[name] = json.loads(done.stdout)
    return out


def machine() -> dict:
    """The machine the times were measured on."""
    import numpy
    import scipy
    from threadpoolctl import threadpool_info

    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    blas = sorted({f"{i['internal_api']} {i['version']} ("
                   f"{i.get('architecture', '?')})" for i in threadpool_info()
                   if i["user_api"] == "blas"})
    return {"cpu": model or platform.processor(), "cores": os.cpu_count(),
            "system": platform.platform(), "python": platform.python_version(),
            "numpy": numpy.__version__, "scipy": scipy.__version__, "blas": blas}


def ratios(times: dict) -> list[dict]:
    """Each target ratio, call by call: ``{"call", "of", "against", "ratio", "at_most"}``."""
    rows = []
    for of, against, at_most in TARGETS:
        for call, r in times[of].items():
            rows.append({"call": call, "of": of, "against": against, "at_most": at_most,
                         "ratio": r["median_s"] / times[against][call]["median_s"]})
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="leave out 64 x 32")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.quick)))
        return 0
    times = run(quick=args.quick)
    calls = list(times["default"])
    width = max(map(len, calls))
    print(f"{'median wall s':{width}s} " + " ".join(f"{e:>24s}" for e in times))
    for call in calls:
        print(f"{call:{width}s} " + " ".join(f"{times[e][call]['median_s']:24.3f}"
                                             for e in times))
    failed = 0
    for r in ratios(times):
        ok = r["ratio"] <= r["at_most"]
        failed += not ok
        print(f"{r['call']:{width}s} {r['of']} / {r['against']}: {r['ratio']:.2f} "
              f"(at most {r['at_most']}){'' if ok else '  <- over'}")
    for call, limit in LIMITS_S.items():
        if call in times["default"]:
            s = times["default"][call]["median_s"]
            failed += s > limit
            print(f"{call:{width}s} default: {s:.2f} s (at most {limit} s)"
                  f"{'' if s <= limit else '  <- over'}")
    OUT.write_text(json.dumps({
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": "python benchmarks/threads.py" + (" --quick" if args.quick else ""),
        "machine": machine(), "environments": {k: {"variables": v[0], "busy": v[1]}
                                               for k, v in ENVIRONMENTS.items()},
        "times": times, "over_target": failed}, indent=1) + "\n")
    print(f"\nwritten {OUT} ({failed} over target)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
