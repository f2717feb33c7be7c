"""Command line: ``python -m cochlea figures OUTDIR`` regenerates the paper's figures.

The figures come from :func:`cochlea.figures.make` on a :class:`cochlea.Study`, exactly as
in the book, and Table 1 from :func:`cochlea.figures.table1_csv` and
:func:`cochlea.plotting.table1_markdown`; nothing here computes or draws anything itself.
Run ``python -m cochlea figures --help`` for the options.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path

from . import __version__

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
    return parser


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

    from . import figures, plotting
    from .study import Study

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
