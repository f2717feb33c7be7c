"""``python -m cochlea figures``: the files it writes, and its one-line errors; and the
``cochlea`` console script, the same command.

The command runs in a subprocess, as a user runs it: one full run at the paper's frequency
(png and pdf, about 7 s), one small run at another frequency, the help, the sweeps and one
argument error; the other argument errors, which fail before anything is computed, run
``main`` in this process.
"""

from __future__ import annotations

import csv
import io
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FIGURES = [f"fig{i}" for i in range(1, 8)]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
MIN_BYTES = 5_000  # a drawn figure, not an empty canvas


def run_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    env.pop("COCHLEA_TRACEBACK", None)
    env["MPLBACKEND"] = "Agg"
    return subprocess.run([sys.executable, "-m", "cochlea", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def check_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, f"{path.name}: not a PNG (starts {data[:8]!r})"
    assert data[12:16] == b"IHDR", f"{path.name}: PNG without an IHDR chunk"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width >= 300 and height >= 200, f"{path.name}: only {width} x {height} pixels"
    assert len(data) > MIN_BYTES, f"{path.name}: only {len(data)} bytes"
    assert data[-8:-4] == b"IEND", f"{path.name}: PNG is truncated (no IEND)"


def check_pdf(path: Path) -> None:
    data = path.read_bytes()
    assert data.startswith(b"%PDF-"), f"{path.name}: not a PDF (starts {data[:8]!r})"
    assert data.rstrip().endswith(b"%%EOF"), f"{path.name}: PDF is truncated (no %%EOF)"
    assert len(data) > MIN_BYTES, f"{path.name}: only {len(data)} bytes"


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    outdir = tmp_path_factory.mktemp("cli") / "figures"  # missing: the command creates it
    result = run_cli("figures", str(outdir), "--format", "png,pdf")
    return outdir, result


def test_full_run_succeeds(full_run):
    outdir, result = full_run
    assert result.returncode == 0, f"exit {result.returncode}; stderr:\n{result.stderr}"
    assert "Traceback" not in result.stderr
    # The progress bar went to stderr, the paths written to stdout.
    assert "8/8" in result.stderr, f"no progress bar on stderr:\n{result.stderr}"
    listed = {Path(line).name for line in result.stdout.split()}
    expected = {f"{f}.{ext}" for f in FIGURES for ext in ("png", "pdf")}
    assert listed == expected | {"table1.csv", "table1.md"}


@pytest.mark.parametrize("name", FIGURES)
def test_figure_files(full_run, name):
    outdir, result = full_run
    assert result.returncode == 0, result.stderr
    for ext, check in (("png", check_png), ("pdf", check_pdf)):
        path = outdir / f"{name}.{ext}"
        assert path.is_file(), f"{path.name} was not written"
        check(path)


def test_table1_files(full_run):
    outdir, result = full_run
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(io.StringIO((outdir / "table1.csv").read_text(encoding="utf-8"))))
    assert rows[0] == ["parameter", "symbol", "value"]
    assert len(rows[1:]) == 12, f"Table 1 has {len(rows) - 1} rows, expected 12"
    assert all(len(row) == 3 for row in rows)
    assert rows[1][0] == "Total length" and rows[1][2] == "35 mm"
    md = (outdir / "table1.md").read_text(encoding="utf-8").splitlines()
    assert md[0].startswith("| Parameter |")
    assert len(md) == 2 + 12


def test_only_and_frequency(tmp_path):
    result = run_cli("figures", str(tmp_path), "--only", "fig2,table1", "--frequency", "2000",
                     "--format", "svg", "--quiet")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""  # --quiet
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig2.svg", "table1.csv",
                                                          "table1.md"]
    assert b"<svg" in (tmp_path / "fig2.svg").read_bytes()[:2000]


def test_help_explains_the_figures():
    top = run_cli("--help")
    assert top.returncode == 0 and "figures" in top.stdout
    sub = run_cli("figures", "--help")
    assert sub.returncode == 0
    for word in [*FIGURES, "table1", "--format", "--frequency", "--only", "OUTDIR",
                 "fe_reading", "analytic_reading"]:
        assert word in sub.stdout, f"'figures --help' does not mention {word}"


def _unwritable_dir(tmp_path: Path) -> Path | None:
    """A directory this process cannot write into (root ignores file modes), or None."""
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    candidates = [locked, Path("/sys"), Path("/proc")]
    for d in candidates:
        try:
            with tempfile.TemporaryFile(dir=d):
                pass
        except OSError:
            return d
    return None


ERRORS = {
    "unknown figure": (["--only", "fig3,fig9"], "fig9"),
    "empty --only": (["--only", ","], "figure"),
    "unknown format": (["--format", "png,jpg"], "jpg"),
    "zero frequency": (["--frequency", "0"], "frequency"),
    "negative frequency": (["--frequency", "-5"], "frequency"),
    "NaN frequency": (["--frequency", "nan"], "frequency"),
    "infinite frequency": (["--frequency", "inf"], "frequency"),
    "not a number": (["--frequency", "1kHz"], "frequency"),
}


def _assert_one_line_error(result: subprocess.CompletedProcess, mentions: str) -> None:
    lines = result.stderr.strip().splitlines()
    assert result.returncode != 0, "exit status 0 for a bad argument"
    assert len(lines) == 1, f"error message is {len(lines)} lines:\n{result.stderr}"
    assert "Traceback" not in result.stderr
    assert "error" in lines[0] and mentions in lines[0], lines[0]


@pytest.mark.parametrize("case", list(ERRORS))
def test_bad_argument(tmp_path, capsys, case):
    """In this process (``main``), as the errors are raised before anything is computed;
    the subprocess's own exit and message: :func:`test_bad_argument_in_a_subprocess`."""
    extra, mentions = ERRORS[case]
    outdir = tmp_path / "out"
    assert _main_error(capsys, ["figures", str(outdir), *extra], mentions) == 2
    assert not outdir.exists(), "OUTDIR was created although the arguments are bad"


def test_bad_argument_in_a_subprocess(tmp_path):
    outdir = tmp_path / "out"
    _assert_one_line_error(run_cli("figures", str(outdir), "--frequency", "1kHz"), "frequency")
    assert not outdir.exists()


def test_missing_outdir_argument(capsys):
    _main_error(capsys, ["figures"], "OUTDIR")


def test_outdir_is_a_file(tmp_path, capsys):
    path = tmp_path / "file.txt"
    path.write_text("not a directory")
    _main_error(capsys, ["figures", str(path)], "not a directory")
    _main_error(capsys, ["figures", str(path / "sub")], "cannot create")
    assert path.read_text() == "not a directory"


def test_outdir_not_writable(tmp_path, capsys):
    target = _unwritable_dir(tmp_path)
    try:
        if target is None:
            pytest.skip("no directory here is unwritable for this user (root, writable /sys)")
        _main_error(capsys, ["figures", str(target)], "cannot write")
        _main_error(capsys, ["figures", str(target / "sub")], "OUTDIR")
    finally:
        (tmp_path / "locked").chmod(0o700)


def test_console_script_help_matches_python_m():
    """The ``cochlea`` console script (``[project.scripts]``) is the same command."""
    script = Path(sys.executable).parent / "cochlea"
    if not script.is_file():
        pytest.fail(f"{script} is missing: reinstall the package (`make venv`, or "
                    "`pip install --no-build-isolation --no-deps -e .`)", pytrace=False)
    env = dict(os.environ, MPLBACKEND="Agg")
    result = subprocess.run([str(script), "--help"], cwd=ROOT, env=env, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    module = run_cli("--help")
    assert module.returncode == 0, module.stderr
    assert result.stdout == module.stdout
    assert "figures" in result.stdout


# ---- cochlea sweep ------------------------------------------------------------------------
SWEEP_MESH = "256,1,1,1"      # tests/models.SMALL: ~20 ms per solve


def _sweep_args(out, *extra, n="12"):
    return ["sweep", str(out), "--place", "10mm,20mm", "--from", "300", "--to", "8000",
            "--n", n, "--mesh", SWEEP_MESH, *extra]


def _library_sweep(frequencies):
    import numpy as np  # noqa: F401
    from models import SMALL

    from cochlea import Study, sweeps

    return sweeps.sweep(Study(mesh=SMALL).model("fe_reading"), frequencies, SMALL)


def test_sweep_writes_the_netcdf_file(tmp_path):
    import numpy as np
    import xarray as xr

    out = tmp_path / "out.nc"
    result = run_cli(*_sweep_args(out, "--workers", "2"))
    assert result.returncode == 0, result.stderr
    assert "12/12" in result.stderr, f"no progress bar on stderr:\n{result.stderr}"
    lines = result.stdout.splitlines()
    assert lines[0].startswith("x = 10 mm: BF ") and lines[1].startswith("x = 20 mm: BF ")
    assert lines[-1] == str(out)
    ds = xr.load_dataset(out)
    assert ds.v_place.dims == ("frequency", "place") and ds.v_place.dtype == complex
    np.testing.assert_allclose(ds.place.values, [0.010, 0.020], rtol=1e-15)
    ref = _library_sweep(np.geomspace(300.0, 8000.0, 12))
    # another process, a pool of two, BLAS on one thread in each: round-off at most
    np.testing.assert_allclose(ds.v_bm.values, ref.v_bm.values, rtol=1e-12, atol=0)
    assert ds.attrs["model_bm_mass"] == 0.2 and ds.frequency.attrs["units"] == "Hz"


SWEEP_ERRORS = {
    "no frequencies": (["--n", "0"], "--n"),
    "negative frequency": (["--from", "-200"], "--from"),
    "NaN frequency": (["--to", "nan"], "--to"),
    "to below from": (["--to", "100"], "--to must be above --from"),
    "place beyond the apex": (["--place", "10mm,36mm"], "0 to 35 mm"),
    "negative place": (["--place", "-1mm"], "--place"),
    "place without unit": (["--place", "10"], "with its unit"),
    "zero workers": (["--workers", "0"], "--workers"),
    "workers and scheduler": (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
                              "not allowed with"),
    "bad mesh": (["--mesh", "256,1,1"], "--mesh"),
    "zero timeout": (["--timeout", "0"], "--timeout"),
    "bad scheduler address": (["--scheduler", "tcp://[::1"], "--scheduler"),
}


def _main_error(capsys, args, mentions: str) -> int:
    """Run ``main(args)`` in this process (argument errors need no subprocess): it must exit
    with a one-line error on stderr; returns the exit status."""
    from cochlea.cli import main

    with pytest.raises(SystemExit) as info:
        main(args)
    captured = capsys.readouterr()
    result = subprocess.CompletedProcess(args, info.value.code, captured.out, captured.err)
    _assert_one_line_error(result, mentions)
    return info.value.code


@pytest.mark.parametrize("case", list(SWEEP_ERRORS))
def test_sweep_bad_argument(tmp_path, capsys, case):
    extra, mentions = SWEEP_ERRORS[case]
    out = tmp_path / "out.nc"
    args = _sweep_args(out)
    for flag, value in zip(extra[::2], extra[1::2], strict=True):   # replace or append
        if flag in args:
            args[args.index(flag) + 1] = value
        else:
            args += [flag, value]
    assert _main_error(capsys, args, mentions) == 2
    assert not out.exists()


def test_sweep_out_in_a_missing_directory(tmp_path, capsys):
    _main_error(capsys, _sweep_args(tmp_path / "missing" / "out.nc"), "does not exist")
    _main_error(capsys, _sweep_args(tmp_path), "is a directory")


def test_sweep_on_a_dask_scheduler(tmp_path):
    import distributed
    import numpy as np
    import xarray as xr

    out = tmp_path / "out.nc"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster:
        result = run_cli(*_sweep_args(out, "--scheduler", cluster.scheduler_address,
                                      "--quiet", n="6"))
        with distributed.Client(cluster, set_as_default=False) as client:
            assert len(client.nthreads()) == 2      # disconnected, the cluster left running
    assert result.returncode == 0, result.stderr
    ref = _library_sweep(np.geomspace(300.0, 8000.0, 6))
    np.testing.assert_allclose(xr.load_dataset(out).v_bm.values, ref.v_bm.values, rtol=1e-12,
                               atol=0)


def test_sweep_scheduler_that_does_not_answer_fails_within_the_timeout(tmp_path):
    import socket
    import time

    with socket.socket() as s:                  # a port on which nothing listens
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t0 = time.monotonic()
    run_cli("--version", timeout=60)            # this machine's start-up, as loaded as it is now
    start_up = time.monotonic() - t0
    t0 = time.monotonic()
    result = run_cli(*_sweep_args(tmp_path / "out.nc", "--scheduler",
                                  f"tcp://127.0.0.1:{port}", "--timeout", "2"), timeout=60)
    elapsed = time.monotonic() - t0
    _assert_one_line_error(result, "no Dask scheduler answered at")
    assert "within --timeout 2 s" in result.stderr and result.returncode == 1
    # the timeout, plus the start-up and Dask's imports (a few start-ups): not the 60 s of a
    # client that waits for ever
    assert elapsed < 2 + 10 + 3 * start_up, f"{elapsed:.1f} s (start-up {start_up:.1f} s)"


_CTRL_C_POOL = """
import argparse, os, signal, sys, threading, time
from cochlea.cli import _executor, _wind_down

def pid_after(t):
    time.sleep(t)
    return os.getpid()

state, chunk = sys.argv[1], float(sys.argv[2])
ex = _executor(argparse.Namespace(workers=2, scheduler=None), None)
pids = {f.result() for f in [ex.submit(pid_after, 0.3) for _ in range(2)]}
assert len(pids) == 2, pids               # both workers initialised
print(*pids, flush=True)
running = [ex.submit(time.sleep, chunk) for _ in range(2)] if state != "idle" else []
time.sleep(0.3)                           # idle: both wait in the pool's queue
try:
    os.killpg(0, signal.SIGINT)           # Ctrl-C: the whole group
    time.sleep(30)
    print("not interrupted")
except KeyboardInterrupt:
    time.sleep(0.5)                       # time for a worker to misbehave, were it to
    if state == "twice":
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    _wind_down(ex, "prog", "prog: stopped")
    print("interrupted", *(f.exception() for f in running))
"""


@pytest.mark.parametrize("state", ["idle", "busy", "twice"])
def test_sweep_pool_workers_leave_ctrl_c_to_the_cli(state):
    # the race behind a flaky CI run: a worker idle in the pool's queue when SIGINT reached
    # the whole group printed a KeyboardInterrupt traceback. The workers now ignore it; at the
    # first Ctrl-C the CLI lets them end their chunks, at the second it kills them
    import signal

    import psutil

    chunk = 60.0 if state == "twice" else 1.0
    result = subprocess.run([sys.executable, "-c", _CTRL_C_POOL, state, str(chunk)], cwd=ROOT,
                            capture_output=True, text=True, timeout=120,
                            env=dict(os.environ, OMP_NUM_THREADS="1"), start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    waiting = ("prog: interrupted; waiting for the running chunks to end (Ctrl-C again stops "
               "them)\n")
    lines = result.stdout.splitlines()
    workers = [psutil.Process(int(pid)) for pid in lines[0].split()
               if psutil.pid_exists(int(pid))]
    _, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, f"worker processes left running: {alive}"
    if state == "twice":                  # killed, within far less than the 60 s chunks
        assert result.returncode == 130, result.stderr
        assert result.stderr == waiting + "prog: stopped\n"
        assert lines[1:] == []
    else:                                 # the running chunks ended normally
        assert result.returncode == 0, result.stderr
        assert result.stderr == waiting
        assert lines[1:] == ["interrupted" + " None" * (state == "busy") * 2]


def test_sweep_ctrl_c_stops_the_workers_and_the_store_resumes(tmp_path, capsys):
    import signal
    import time

    import numpy as np
    import psutil
    import xarray as xr

    out, store = tmp_path / "out.nc", tmp_path / "out.zarr"
    args = _sweep_args(out, "--workers", "2", "--store", str(store), n="64")
    env = dict(os.environ, MPLBACKEND="Agg", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
               MKL_NUM_THREADS="1")
    # its own process group, as a terminal's, with SIGINT's default action (a shell that runs
    # the tests in the background, `cmd &` or nohup, would have it ignored: no Ctrl-C at all)
    proc = subprocess.Popen([sys.executable, "-m", "cochlea", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        end = time.monotonic() + 60
        while not any((store / "done" / "c").glob("*")):   # the first chunk is kept
            assert proc.poll() is None and time.monotonic() < end, proc.communicate()[1]
            time.sleep(0.01)
        workers = psutil.Process(proc.pid).children(recursive=True)
        assert workers, "no worker processes"
        os.killpg(proc.pid, signal.SIGINT)                 # Ctrl-C: the whole group
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert "interrupted; the finished chunks are in" in last, err
    assert "Traceback" not in err, err
    _, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, f"worker processes left running: {alive}"
    kept = int(xr.open_zarr(store, consolidated=False)["done"].sum())
    assert 1 <= kept < 64
    resumed = run_cli(*args, "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    ds = xr.load_dataset(out)
    every = slice(None, None, 8)                  # rows from both runs, against the library
    ref = _library_sweep(ds.frequency.values[every])
    np.testing.assert_allclose(ds.v_bm.values[every], ref.v_bm.values, rtol=1e-12, atol=0)
    assert _main_error(capsys, _sweep_args(out, "--store", str(store), n="65"),
                       "holds a sweep with a different frequency grid") == 2


def test_an_abandoned_write_coroutine_leaves_no_warning_after_the_message(monkeypatch, capfd):
    """Ctrl-C inside a store's write abandons zarr's coroutine; its RuntimeWarning, emitted
    when the interrupted frames are freed, would be the last line instead of the message."""
    from cochlea import cli

    def interrupted(args, parser):
        async def write():                               # stands for zarr's write
            pass

        pending = write()                                # created, never awaited
        del pending
        print("interrupted", file=sys.stderr)
        return 130

    monkeypatch.setattr(cli, "_run_sweep", interrupted)
    assert cli.main(["sweep", "out.nc", "--from", "300", "--to", "8000", "--n", "2"]) == 130
    err = capfd.readouterr().err
    assert err.strip().splitlines()[-1] == "interrupted" and "RuntimeWarning" not in err
