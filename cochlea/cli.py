"""Command line: ``python -m cochlea figures OUTDIR`` regenerates the paper's figures,
``python -m cochlea sweep OUT.nc`` computes a sweep across frequency into a netCDF file, and
``python -m cochlea emission OUT.nc`` the stapes emission of an irregular BM across frequency
(:func:`cochlea.studies.emission_spectrum.emission_sweep`).

The figures come from :func:`cochlea.paper.figures.make` on a
:class:`~cochlea.paper.study.Study`, exactly as in the book, and Table 1 from
:func:`cochlea.paper.figures.table1_csv` and
:func:`cochlea.paper.plotting.box_model.table1_markdown`; the sweep from
:func:`cochlea.studies.sweeps.sweep`; nothing here computes or draws anything itself. Run
``python -m cochlea figures --help`` or ``python -m cochlea sweep --help`` for the options.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import math
import os
import sys
import tempfile
import warnings
from pathlib import Path

from .base.version import __version__

PROG = "python -m cochlea"
FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7")
ITEMS = FIGURES + ("table1",)
#: Output formats (matplotlib backends that need nothing beyond matplotlib itself).
FORMATS = ("png", "pdf", "svg")
#: Metadata that would otherwise stamp the build date into the file (reproducible output).
METADATA = {"pdf": {"CreationDate": None}, "svg": {"Date": None}}

DESCRIPTION = """\
Reproduce the figures and Table 1 of "A Wave Finite Element Analysis of the Passive
Cochlea" without building the book. The same functions draw them in the book."""

FIGURES_HELP = """\
what is written (all at the frequency F, 1 kHz in the paper):
  fig1    the box model: two fluid chambers, the partition with the BM, the stapes
          and the helicotrema (schematic; no computation)
  fig2    Re and Im of the wavenumbers of the two forward waves of the analytic
          3D model (Eq. 9) along x, with the 1D slow-wave root (Eq. 7) dashed
  fig3    amplitude and phase of the modal BM velocity along x: full FE model and
          the WKB response of the slow wave from its WFE wavenumbers
  fig4    one segment of the WFE model with its left and right faces (schematic)
  fig5    Re k and Im k of 5 forward WFE waves along x, and each wave's radial BM
          velocity shape where its Re k is largest
  fig6    the pressure of each of those 5 waves over the cross-section at x = 20 mm
          (both chambers; the lower one is the mirror image, -p)
  fig7    the FE modal BM velocity decomposed into the 5 waves, with the WKB slow
          wave and the full FE response
  table1  Table 1, the model parameters, as table1.csv and table1.md

which reading of the paper they use (the one the book states, see cochlea.study):
  fig2    case "analytic_reading": 3D BM mass 0.03 kg/m^2 moving, stiffness and
          damping set by Table 1's 1D mass 0.3 kg/m^2; roots labelled by attenuation
  fig3, fig5-fig7
          case "fe_reading": FE plate mass 0.2 kg/m^2, stiffness and damping set by
          0.2 kg/m^2 plus the FE grid's own long-wave added mass
  table1  Table 1 read literally (cochlea.BoxModel())
  The FE and WFE models use the paper's mesh, 512 segments of 8 x 4 elements.

files: OUTDIR/fig1.png ... OUTDIR/fig7.png (one file per figure and format),
OUTDIR/table1.csv and OUTDIR/table1.md. OUTDIR is created if it is missing.
A progress bar goes to stderr, the paths written to stdout.

exit status: 0 done; 2 bad arguments or an unusable OUTDIR; 1 a figure that cannot be
computed at F (e.g. fewer than 5 waves to select), or a file that cannot be written.
Errors are one line on stderr; COCHLEA_TRACEBACK=1 shows the traceback of the second kind.

examples:
  python -m cochlea figures out
  python -m cochlea figures out --format png,pdf --only fig3,fig7
  python -m cochlea figures out-2k --frequency 2000"""


EMISSION_HELP = """\
the model: case "fe_reading" (as the sweep's) with its BM stiffness s(x)(1 + EPS g(x)), g a
Gaussian bump (--bump, standard deviation 0.25 mm) or seeded random roughness (--seed,
correlation length 0.1 mm; cochlea.roughness).

what is written: OUT, a netCDF file (h5netcdf) with z0 and delta_z (Pa s/m), reflection
(full FE), reflection_born, delta_z_born and density_born (first-order scattering of the slow
wave), against frequency (Hz) and x (m); the roughness (eps, g with its seed) as attributes.

examples:
  python -m cochlea emission echo.nc --bump 10mm --from 2500 --to 6000 --n 32 --workers 2
  python -m cochlea emission rough.nc --seed 3 --from 500 --to 4000 --n 64 --workers 2"""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (exit status 2)."""

    def error(self, message: str):  # noqa: D401 (argparse's name)
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _csv_choice(value: str, known: tuple[str, ...], what: str) -> list[str]:
    names = [v.strip().lower() for v in value.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"no {what} given; choose from {', '.join(known)}")
    unknown = [n for n in names if n not in known]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown {what} {', '.join(map(repr, unknown))}; choose from {', '.join(known)}")
    return list(dict.fromkeys(names))  # drop repeats, keep the order


def _formats(value: str) -> list[str]:
    return _csv_choice(value, FORMATS, "format")


def _items(value: str) -> list[str]:
    # "3" or "Fig3" are accepted for "fig3".
    names = [v.strip().lower() for v in value.split(",") if v.strip()]
    names = [f"fig{n}" if n.isdigit() else n for n in names]
    return _csv_choice(",".join(names), ITEMS, "figure")


def _frequency(value: str) -> float:
    try:
        f = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None
    if not math.isfinite(f) or f <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number of Hz > 0, got {value!r}")
    return f


def _dpi(value: str) -> int:
    try:
        d = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {value!r}") from None
    if not 10 <= d <= 2000:
        raise argparse.ArgumentTypeError(f"must be between 10 and 2000, got {d}")
    return d


SWEEP_HELP = """\
what is computed: the full FE model (the book's "fe_reading": FE plate mass 0.2 kg/m^2,
stiffness and damping set by 0.2 kg/m^2 plus the grid's long-wave added mass) at N
frequencies from F1 to F2 Hz, spaced evenly in log f (or linearly), on the paper's mesh
512 x (8 x 4) unless --mesh says otherwise: cochlea.sweeps.sweep.

what is written: OUT (netCDF-4, through h5netcdf; complex values as the HDF5 compound
{r, i} that netCDF-C 4.9 reads as complex): v_bm (frequency, x), the modal BM velocity
per unit stapes velocity at every element centre; p_stapes (frequency); v_place
(frequency, place), v_bm at the element nearest each --place; units and the model's
parameters as attributes. Read it with xarray.load_dataset(OUT). The best frequency, Q10
and group delay at each place go to stdout, a progress bar to stderr.

where it runs: in this process; on N local worker processes (--workers); or on a Dask
cluster (--scheduler, needs the 'scale' extra), connected within --timeout seconds or
an error. With --store, every finished chunk is kept in a Zarr store: after a crash, a
lost worker or Ctrl-C, the same command computes only what is missing (a store of
another sweep is refused). At Ctrl-C, the --workers end their running chunks first
(dropped; a second Ctrl-C stops them at once).

exit status: 0 done; 2 bad arguments, an unusable OUT or a store of another sweep;
1 a scheduler that does not answer, or chunks that failed; 130 interrupted (Ctrl-C).
Errors are one line on stderr.

examples:
  cochlea sweep out.nc --place 10mm --from 200 --to 10000 --n 256 --workers 2
  cochlea sweep out.nc --place 10mm,20mm --from 200 --to 10000 --n 256 \\
      --scheduler tcp://127.0.0.1:8786 --store out.zarr"""


def _places(value: str) -> list[float]:
    """``"10mm,0.02m"`` -> positions in m, each within ``[0, L]`` of Table 1."""
    from .model.parameters import BoxModel

    length = BoxModel().length
    out = []
    for item in (v.strip() for v in value.split(",")):
        num, unit = (item[:-2], 1e-3) if item.endswith("mm") else (
            (item[:-1], 1.0) if item.endswith("m") else (item, None))
        if unit is None:
            raise argparse.ArgumentTypeError(
                f"give each place with its unit, as 10mm or 0.01m, got {item!r}")
        try:
            x = float(num) * unit
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a place: {item!r} (e.g. 10mm)") from None
        if not (math.isfinite(x) and 0 <= x <= length):
            raise argparse.ArgumentTypeError(
                f"must lie within the cochlea, 0 to {length * 1e3:g} mm, got {item!r}")
        out.append(x)
    return out


def _finite(value: str) -> float:
    try:
        v = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {value!r}")
    return v


def _integer(minimum: int):
    """An argparse type: an integer >= ``minimum``."""
    def parse(value: str) -> int:
        try:
            n = int(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {value!r}") from None
        if n < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value!r}")
        return n
    return parse


_seed, _count = _integer(0), _integer(1)     # a random seed; a number of things


def _seconds(value: str) -> float:
    try:
        t = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None
    if not math.isfinite(t) or t <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds > 0, got "
                                         f"{value!r}")
    return t


def _mesh(value: str):
    from .model.mesh import Mesh

    parts = [v.strip() for v in value.split(",")]
    try:
        counts = [int(v) for v in parts]
        if len(counts) != 4:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"give four integers NX,NY_BM,NY_REST,NZ (the paper's: 512,4,4,4), got "
            f"{value!r}") from None
    try:
        return Mesh(*counts)
    except (TypeError, ValueError) as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: ``python -m cochlea figures OUTDIR [options]``.

    Examples
    --------
    >>> args = build_parser().parse_args(["figures", "out", "--only", "3,fig7"])
    >>> args.only, args.frequency, args.formats
    (['fig3', 'fig7'], 1000.0, ['png'])
    """
    parser = _Parser(prog=PROG, description=DESCRIPTION,
                     formatter_class=argparse.RawDescriptionHelpFormatter,
                     epilog="Run 'python -m cochlea figures --help' for the figures, the "
                            "readings they use and the options.")
    parser.add_argument("--version", action="version", version=f"cochlea {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                parser_class=_Parser)
    fig = sub.add_parser(
        "figures", formatter_class=argparse.RawDescriptionHelpFormatter,
        help="write Figs. 1-7 and Table 1 of the paper into a directory",
        description="Write Figs. 1-7 and Table 1 of the paper into OUTDIR.",
        epilog=FIGURES_HELP)
    fig.add_argument("outdir", metavar="OUTDIR", type=Path,
                     help="directory to write into (created if missing)")
    fig.add_argument("--format", dest="formats", metavar="FMT[,FMT...]", type=_formats,
                     default=["png"],
                     help=f"image formats, comma-separated, from {', '.join(FORMATS)} "
                          "(default: png)")
    fig.add_argument("--frequency", metavar="F", type=_frequency, default=1000.0,
                     help="frequency in Hz, > 0 (default: 1000, the paper's figures)")
    fig.add_argument("--only", metavar="NAME[,NAME...]", type=_items, default=list(ITEMS),
                     help=f"write only these, comma-separated, from {', '.join(ITEMS)} "
                          "(default: all)")
    fig.add_argument("--dpi", type=_dpi, default=150,
                     help="resolution of the raster formats (png), dots per inch "
                          "(default: 150)")
    fig.add_argument("-q", "--quiet", action="store_true",
                     help="no progress bar and no list of the files written")
    fig.set_defaults(run=_run_figures, parser=fig)

    sw = sub.add_parser(
        "sweep", formatter_class=argparse.RawDescriptionHelpFormatter,
        help="compute the FE response across frequency into a netCDF file",
        description="Compute the FE response at N frequencies from F1 to F2 into OUT.",
        epilog=SWEEP_HELP)
    sw.add_argument("out", metavar="OUT", type=Path, help="netCDF file to write (OUT.nc)")
    sw.add_argument("--place", metavar="X[,X...]", type=_places, default=[],
                    help="places along the cochlea with their unit, e.g. 10mm or 0.01m, "
                         "comma-separated, within 0 to 35 mm")
    sw.add_argument("--from", dest="f_from", metavar="F1", type=_frequency, required=True,
                    help="lowest frequency, Hz > 0")
    sw.add_argument("--to", dest="f_to", metavar="F2", type=_frequency, required=True,
                    help="highest frequency, Hz > F1 (= F1 when N is 1)")
    sw.add_argument("--n", metavar="N", type=_count, required=True,
                    help="number of frequencies, >= 1")
    sw.add_argument("--spacing", choices=("log", "linear"), default="log",
                    help="frequency spacing (default: log)")
    where = sw.add_mutually_exclusive_group()
    where.add_argument("--workers", metavar="N", type=_count,
                       help="run on N local worker processes (default: in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on the Dask cluster whose scheduler is at ADDRESS, e.g. "
                            "tcp://127.0.0.1:8786")
    sw.add_argument("--timeout", metavar="S", type=_seconds, default=10.0,
                    help="seconds to wait for the scheduler to answer (default: 10)")
    sw.add_argument("--store", metavar="PATH", type=Path,
                    help="Zarr store that keeps finished chunks; rerun to resume")
    sw.add_argument("--mesh", metavar="NX,NY_BM,NY_REST,NZ", type=_mesh, default=None,
                    help="FE mesh (default: the paper's, 512,4,4,4)")
    sw.add_argument("-q", "--quiet", action="store_true",
                    help="no progress bar and no summary on stdout")
    sw.set_defaults(run=_run_sweep, parser=sw)

    em = sub.add_parser(
        "emission", formatter_class=argparse.RawDescriptionHelpFormatter,
        help="compute the stapes emission of an irregular BM into a netCDF file",
        description="Compute the emission Delta Z and the reflection R of a rough BM (its "
                    "stiffness s(x)(1 + EPS g(x))) at N frequencies from F1 to F2 into OUT: "
                    "the full FE route and first-order scattering of the first two wave "
                    "pairs' field (no FE).",
        epilog=EMISSION_HELP)
    em.add_argument("out", metavar="OUT", type=Path, help="netCDF file to write (OUT.nc)")
    em.add_argument("--from", dest="f_from", metavar="F1", type=_frequency, required=True,
                    help="lowest frequency, Hz > 0")
    em.add_argument("--to", dest="f_to", metavar="F2", type=_frequency, required=True,
                    help="highest frequency, Hz > F1 (= F1 when N is 1)")
    em.add_argument("--n", metavar="N", type=_count, required=True,
                    help="number of frequencies, >= 1")
    em.add_argument("--spacing", choices=("log", "linear"), default="log",
                    help="frequency spacing (default: log)")
    g = em.add_mutually_exclusive_group(required=True)
    g.add_argument("--bump", metavar="X", type=_places,
                   help="a Gaussian bump at the place X with its unit, e.g. 10mm")
    g.add_argument("--seed", metavar="S", type=_seed,
                   help="random roughness of this seed (an integer >= 0)")
    em.add_argument("--eps", metavar="E", type=_finite, default=1e-3,
                    help="the roughness's size (default: 1e-3)")
    em.add_argument("--workers", metavar="N", type=_count,
                    help="run on N local worker processes (default: in this process)")
    em.add_argument("--store", metavar="PATH", type=Path,
                    help="Zarr store that keeps the FE sweep's finished chunks")
    em.add_argument("--mesh", metavar="NX,NY_BM,NY_REST,NZ", type=_mesh, default=None,
                    help="FE mesh (default: the paper's, 512,4,4,4)")
    em.add_argument("-q", "--quiet", action="store_true", help="no summary on stdout")
    em.set_defaults(run=_run_emission, parser=em, scheduler=None)

    ex = sub.add_parser(
        "export", help="write the FE field at one frequency as a VTK file (.vtu) for ParaView",
        description="Write the full FE model's pressure field at one frequency into OUT.vtu "
                    "(the book's FE reading, per unit stapes velocity): point arrays p_re, "
                    "p_im, p_abs (Pa per m/s) and p_phase (rad), cell array v_bm_abs "
                    "(cochlea.studies.fields.write_vtu).")
    ex.add_argument("out", metavar="OUT.vtu", type=Path, help="VTK unstructured grid to write")
    ex.add_argument("--frequency", metavar="F", type=_frequency, default=1000.0,
                    help="frequency in Hz, > 0 (default: 1000)")
    ex.add_argument("--mesh", metavar="NX,NY_BM,NY_REST,NZ", type=_mesh, default=None,
                    help="FE mesh (default: the paper's, 512,4,4,4)")
    ex.set_defaults(run=_run_export, parser=ex)
    return parser


def _run_export(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.out.suffix != ".vtu":
        parser.error(f"OUT must end in .vtu, got {str(args.out)!r}")
    if not args.out.resolve().parent.is_dir():
        parser.error(f"the directory of OUT {str(args.out)!r} does not exist")
    from .paper.study import Study
    from .studies.fields import write_vtu

    study = Study(frequency=args.frequency, **({} if args.mesh is None else {"mesh": args.mesh}))
    print(write_vtu(study.fe("fe_reading"), args.out))
    return 0


def _prepare_outdir(parser: argparse.ArgumentParser, outdir: Path) -> Path:
    """Create ``outdir`` if missing and check that files can be written into it."""
    if outdir.exists() and not outdir.is_dir():
        parser.error(f"OUTDIR {str(outdir)!r} exists and is not a directory")
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        parser.error(f"cannot create OUTDIR {str(outdir)!r}: {e.strerror or e}")
    try:  # os.access is not enough (root, read-only mounts): try it
        with tempfile.TemporaryFile(dir=outdir, prefix=".cochlea-write-check-"):
            pass
    except OSError as e:
        parser.error(f"cannot write into OUTDIR {str(outdir)!r}: {e.strerror or e}")
    return outdir


def _run_figures(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    outdir = _prepare_outdir(parser, args.outdir)

    import matplotlib

    matplotlib.use("Agg")  # no display needed; the figures are plain Figure objects
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from tqdm import tqdm

    from .paper import figures, plotting
    from .paper.study import Study

    study = Study(frequency=args.frequency)
    items = [name for name in ITEMS if name in args.only]  # the paper's order
    written: list[Path] = []
    bar = tqdm(items, desc="cochlea figures", unit="item", file=sys.stderr,
               disable=args.quiet, dynamic_ncols=True)
    for name in bar:
        bar.set_postfix_str(name)
        if name == "table1":
            for path, text in [(outdir / "table1.csv", figures.table1_csv(study)),
                               (outdir / "table1.md",
                                plotting.table1_markdown(study.model("analytic")) + "\n")]:
                path.write_text(text, encoding="utf-8")
                written.append(path)
            continue
        try:
            fig = figures.make(name, study)
        except (ValueError, ArithmeticError) as e:
            # A frequency at which the paper's wave selection or a model does not apply.
            # Set COCHLEA_TRACEBACK=1 to see where it happened.
            if os.environ.get("COCHLEA_TRACEBACK"):
                raise
            bar.close()
            print(f"{parser.prog}: error: {name} at {args.frequency:g} Hz: "
                  f"{type(e).__name__}: {e}", file=sys.stderr)
            return 1
        FigureCanvasAgg(fig)  # attach the Agg canvas; savefig switches to pdf/svg itself
        for fmt in args.formats:
            path = outdir / f"{name}.{fmt}"
            fig.savefig(path, format=fmt, dpi=args.dpi, metadata=METADATA.get(fmt))
            written.append(path)
    bar.close()
    if not args.quiet:
        for path in written:
            print(path)
    return 0


def _check_out(parser: argparse.ArgumentParser, out: Path) -> None:
    """``out`` can be written: its directory exists and takes files; it is no directory."""
    if out.is_dir():
        parser.error(f"OUT {str(out)!r} is a directory; give a file name such as out.nc")
    folder = out.parent
    if not folder.is_dir():
        parser.error(f"the directory of OUT {str(out)!r} does not exist")
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".cochlea-write-check-"):
            pass
    except OSError as e:
        parser.error(f"cannot write OUT {str(out)!r}: {e.strerror or e}")


def _executor(args: argparse.Namespace, parser: argparse.ArgumentParser):
    """The executor the arguments ask for (a context manager), or ``None``; errors are
    one-line exits."""
    if args.workers is not None:
        import signal
        from concurrent.futures import ProcessPoolExecutor

        # Ctrl-C in a terminal sends SIGINT to the whole process group. The workers ignore it:
        # otherwise one idle in the pool's queue prints a KeyboardInterrupt traceback. The
        # sweep here handles it (_wind_down).
        return ProcessPoolExecutor(args.workers, initializer=signal.signal,
                                   initargs=(signal.SIGINT, signal.SIG_IGN))
    if args.scheduler is None:
        return None
    try:
        import distributed
    except ImportError:
        parser.error("--scheduler needs dask.distributed: pip install 'cochlea-wfe[scale]'")
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port

    try:                                          # checked before a Client exists (no DNS)
        scheme, location = parse_address(args.scheduler)
        if scheme in ("tcp", "tls", "ucx"):
            parse_host_port(location)
    except ValueError as e:                       # an address that is not one
        parser.error(f"--scheduler {args.scheduler!r}: {e}")
    try:
        # not the default scheduler of dask in this process: one that fails would otherwise
        # stay registered, and every later dask computation in the process would wait on it
        return distributed.Client(args.scheduler, timeout=args.timeout, set_as_default=False)
    except (OSError, TimeoutError) as e:          # nothing answers there in time
        print(f"{parser.prog}: error: no Dask scheduler answered at {args.scheduler!r} "
              f"within --timeout {args.timeout:g} s ({e})", file=sys.stderr)
        raise SystemExit(1) from None


def _wind_down(pool, prog: str, message: str) -> None:
    """After Ctrl-C: the pool's workers (which ignore SIGINT) end their running chunks, which
    are dropped, and leave; a second Ctrl-C kills them and exits at once with ``message``.

    Not killed at the first: Python 3.11's pool can hang in ``shutdown`` or raise
    ``InvalidStateError`` in its manager thread when a worker dies while it writes a result
    (terminated at the first Ctrl-C, 4 of 55 interrupted sweeps did on a loaded machine).
    """
    import multiprocessing

    print(f"{prog}: interrupted; waiting for the running chunks to end (Ctrl-C again stops "
          f"them)", file=sys.stderr, flush=True)
    try:
        pool.shutdown(wait=True, cancel_futures=True)
    except KeyboardInterrupt:
        for worker in multiprocessing.active_children():   # the CLI's only children: its pool
            worker.kill()
        print(message, file=sys.stderr, flush=True)
        os._exit(130)             # not through the interpreter's exit, which joins the pool


def _frequencies(args: argparse.Namespace, parser: argparse.ArgumentParser):
    """The checks the two commands that write netCDF share, then their frequencies (Hz)."""
    if args.n > 1 and not args.f_to > args.f_from:
        parser.error(f"--to must be above --from for N > 1, got --from {args.f_from:g} "
                     f"--to {args.f_to:g}")
    _check_out(parser, args.out)
    try:
        import h5netcdf  # noqa: F401 - the netCDF writer
        if args.store is not None:
            import zarr  # noqa: F401
    except ImportError as e:
        parser.error(f"writing needs the 'sweeps' extra ({e.name} is missing): "
                     "pip install 'cochlea-wfe[sweeps]'")
    import numpy as np

    spaced = np.geomspace if args.spacing == "log" else np.linspace
    return spaced(args.f_from, args.f_to, args.n) if args.n > 1 else np.array([args.f_from])


def _write_netcdf(ds, out: Path) -> None:
    """``ds`` into ``out``, whole or not at all (an old file stays untouched)."""
    partial = out.with_name(f".{out.name}.partial-{os.getpid()}")
    try:
        ds.to_netcdf(partial, engine="h5netcdf")
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)


def _run_sweep(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    freqs = _frequencies(args, parser)
    import numpy as np

    from .model.mesh import Mesh
    from .paper.study import Study
    from .studies import sweeps, tuning

    mesh = args.mesh or Mesh()
    model = Study(mesh=mesh).model("fe_reading")
    executor = _executor(args, parser)
    try:
        ds = sweeps.sweep(model, freqs, mesh, executor=executor, progress=not args.quiet,
                          store=args.store)
    except KeyboardInterrupt:
        kept = (f"; the finished chunks are in {str(args.store)!r}: rerun the same command "
                f"to compute the rest" if args.store is not None else "")
        message = f"{parser.prog}: interrupted{kept}"
        if isinstance(executor, concurrent.futures.ProcessPoolExecutor):
            _wind_down(executor, parser.prog, message)
        print(message, file=sys.stderr)
        return 130
    except sweeps.SweepError as e:                   # one line, whatever the cause said
        print(f"{parser.prog}: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 1
    except ValueError as e:                          # a store of another sweep
        parser.error(" ".join(str(e).split()))
    finally:
        if isinstance(executor, concurrent.futures.Executor):   # our own pool
            executor.shutdown(wait=True, cancel_futures=True)
        elif executor is not None:       # a Client: disconnect (Client.shutdown would stop
            executor.close()             # the user's whole cluster)
    x = ds["x"].values
    nearest = [int(np.argmin(np.abs(x - p))) for p in args.place]
    ds["v_place"] = (("frequency", "place"), ds["v_bm"].values[:, nearest],
                     {"units": "1", "long_name": "v_bm at the element nearest each place"})
    ds = ds.assign_coords(place=("place", np.array(args.place, dtype=float), {"units": "m"}),
                          x_place=("place", x[nearest], {"units": "m", "long_name":
                                   "element centre used for each place"}))
    _write_netcdf(ds, args.out)
    if not args.quiet:
        for p in args.place:
            try:
                t = tuning.tuning_at(ds, p)
                text = (f"BF {t.best_frequency:.1f} Hz, peak {t.peak_gain:.1f} dB, "
                        f"Q10 {t.q10:.2f}, group delay {t.group_delay * 1e3:.3f} ms")
            except ValueError as e:               # a peak at the sweep's end, no 10 dB band
                text = f"no tuning inside the sweep ({e})"
            print(f"x = {p * 1e3:g} mm: {text}")
        print(args.out)
    return 0


def _run_emission(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    freqs = _frequencies(args, parser)
    import numpy as np

    from .model import roughness
    from .model.mesh import Mesh
    from .paper.study import Study
    from .studies import emission_spectrum

    mesh = args.mesh or Mesh()
    model = Study(mesh=mesh).model("fe_reading")
    g = (roughness.bump(model, args.bump[0]) if args.bump is not None
         else roughness.random_roughness(model, seed=args.seed))
    rough = roughness.irregular(model, g, eps=args.eps)
    executor = _executor(args, parser)
    try:
        ds = emission_spectrum.emission_sweep(rough, freqs, mesh, executor=executor,
                                              store=args.store)
    except KeyboardInterrupt:
        message = f"{parser.prog}: interrupted"
        if isinstance(executor, concurrent.futures.ProcessPoolExecutor):
            _wind_down(executor, parser.prog, message)
        print(message, file=sys.stderr)
        return 130
    except ValueError as e:                          # a store of another sweep
        parser.error(" ".join(str(e).split()))
    finally:
        if executor is not None:
            executor.shutdown(wait=True, cancel_futures=True)
    _write_netcdf(ds, args.out)
    if not args.quiet:
        rel = np.abs(ds.delta_z.values / ds.z0.values)
        k = int(np.argmax(rel))
        print(f"largest |Delta Z / Z0| {rel[k]:.3g} at {freqs[k]:.1f} Hz, "
              f"|R| {abs(ds.reflection.values[k]):.3g}")
        print(args.out)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status.

    ``argv``: ``None`` or a list (or tuple) of strings; anything else raises ``TypeError``.
    Bad arguments exit with status 2 (``SystemExit``), as argparse does.

    Examples
    --------
    >>> main(["figures", "out", "--frequency", "-5"])   # one line on stderr, then exit 2
    Traceback (most recent call last):
    ...
    SystemExit: 2
    >>> main("figures out")
    Traceback (most recent call last):
    ...
    TypeError: argv must be None or a list of strings, got 'figures out'
    """
    if argv is not None and (not isinstance(argv, list | tuple)
                             or not all(isinstance(a, str) for a in argv)):
        raise TypeError(f"argv must be None or a list of strings, got {argv!r}"[:300])
    parser = build_parser()
    args = parser.parse_args(argv)
    subparser = args.parser
    try:
        with warnings.catch_warnings():
            # Ctrl-C during a store's write abandons zarr's write coroutine (that row stays
            # undone: each row is written whole, its done flag after it); the coroutine's
            # "never awaited" warning would follow the interruption's one-line message
            warnings.filterwarnings("ignore", r"coroutine .* was never awaited", RuntimeWarning)
            return args.run(args, subparser)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except OSError as e:  # a disk that fills up, a file that cannot be replaced, ...
        if os.environ.get("COCHLEA_TRACEBACK"):
            raise
        print(f"{subparser.prog}: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
