"""The book build's kernels, each forked from one process that has already imported their
libraries: a chapter starts computing about a second sooner (the intro chapter runs in
0.7 s instead of 1.65 s; a kernel's own start, most of it jupyter_client's 0.2 s wait for
late messages, is about 0.4 s either way).

Every chapter still runs in a kernel of its own, a fresh process: :func:`serve` (the
server) imports :data:`PRELOAD` once, with the environment a kernel would have, and then,
for each kernel that jupyter_client launches, forks a child that becomes that kernel
(``ipykernel``'s own start, :func:`ipykernel.kernelapp.launch_new_instance`). A fork of a
process that has only imported modules holds what a new process holds after the same
imports: no chapter sees another's names, figures or state. The chapters are executed as
before (nbclient through jupyter-cache); only the kernelspec differs:
:func:`write_kernelspec` writes a ``python3`` kernelspec, found first through
``JUPYTER_PATH``, whose command is :data:`LAUNCHER`. That small process (standard library
only) sends the server its connection file, working directory, environment and standard
streams (``SCM_RIGHTS``), forwards the signals jupyter_client sends it (an interrupt) to
the kernel, and exits with the kernel's exit status, so jupyter_client sees an ordinary
kernel process. If it is killed, the server kills its kernel.

The server forks only while it runs one thread (it serves every connection from one
``select`` loop), never while another thread could hold a lock, and it exits when its
parent (the build) does. ``python tests/kernel_server.py SOCKET`` runs it; it prints
``ready`` once its imports are done.
"""

from __future__ import annotations

import atexit
import importlib
import importlib.util
import json
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import traceback
from pathlib import Path

#: What every kernel imports as it starts (ipykernel, its debugger's debugpy, the history's
#: sqlite3), what every chapter imports (or its imports import), and the sweeps' xarray and
#: dask (0.7 s in the frequency chapter, imported here while the other core is free).
PRELOAD = ("IPython", "ipykernel.kernelapp", "ipykernel.ipkernel", "ipykernel.debugger",
           "sqlite3", "psutil", "tornado.queues", "numpy", "scipy.linalg", "scipy.sparse",
           "scipy.optimize", "scipy.integrate", "scipy.special", "matplotlib",
           "matplotlib.pyplot", "matplotlib_inline.backend_inline", "myst_nb", "cochlea",
           "cochlea.paper.plotting", "xarray", "dask")

#: The kernelspec's command, run as ``python -I -S -c LAUNCHER SOCKET {connection_file}``
#: (and the options jupyter_client adds, the kernel's: ``KERNEL_ARGUMENTS`` of the build).
LAUNCHER = """\
import json, os, signal, socket, sys
path, arguments = sys.argv[1], sys.argv[2:]     # the connection file, then any options
server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
server.connect(path)
request = {"arguments": arguments, "cwd": os.getcwd(), "env": dict(os.environ)}
socket.send_fds(server, [json.dumps(request).encode() + b"\\n"], [0, 1, 2])
def forward(signum, frame):
    server.sendall(b"%d\\n" % signum)
for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
    signal.signal(signum, forward)
reply = b""
while not reply.endswith(b"\\n"):
    chunk = server.recv(64)
    if not chunk:
        sys.exit(1)
    reply += chunk
sys.exit(int(reply))
"""

#: The environment a kernel sets for itself before matplotlib is imported (ipykernel does
#: this at its start, unless it is set), set in the server before :data:`PRELOAD` for the
#: same defaults.
KERNEL_ENV = {"MPLBACKEND": "module://matplotlib_inline.backend_inline"}


def write_kernelspec(folder: Path, socket_path: Path, python: str = sys.executable) -> Path:
    """Write ``folder/kernels/python3/kernel.json`` (the chapters' kernel name) for kernels
    of the server at ``socket_path``; put ``folder`` first in ``JUPYTER_PATH`` to use it."""
    spec = folder / "kernels" / "python3"
    spec.mkdir(parents=True, exist_ok=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [python, "-I", "-S", "-c", LAUNCHER, str(socket_path), "{connection_file}"],
        "display_name": "Python 3 (ipykernel, forked)",
        "language": "python",
        "interrupt_mode": "signal",
        "metadata": {"debugger": True},
    }, indent=1), encoding="utf-8")
    return spec


def _drop_path(folder: str) -> None:
    """Take the server's kernelspec folder out of ``JUPYTER_PATH`` again (the kernel's
    environment is then the one jupyter_client would have given an ordinary kernel)."""
    paths = [p for p in os.environ.get("JUPYTER_PATH", "").split(os.pathsep) if p]
    kept = [p for p in paths if os.path.abspath(p) != os.path.abspath(folder)]
    if kept:
        os.environ["JUPYTER_PATH"] = os.pathsep.join(kept)
    else:
        os.environ.pop("JUPYTER_PATH", None)


def _child(request: dict, fds: list[int], closing: list[socket.socket], folder: str,
           started: dict[str, str]) -> None:
    """In the forked child: become the kernel that ``request`` asks for; never returns.
    ``started``: the variables the server's imports set (as they would in the kernel)."""
    code = 1
    try:
        for s in closing:
            s.close()
        for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGCHLD):
            signal.signal(signum, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        for target, fd in zip((0, 1, 2), fds, strict=True):
            os.dup2(fd, target)
            os.close(fd)
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        for key, value in started.items():
            os.environ.setdefault(key, value)
        _drop_path(folder)
        # as ``python -m ipykernel_launcher`` leaves it: the working directory is put back
        # on sys.path by IPython's start (InteractiveShellApp.init_path), not this script's
        sys.path[0:1] = []
        # sys.argv[0] of an ordinary kernel (``python -m ipykernel_launcher``)
        launcher = importlib.util.find_spec("ipykernel_launcher")
        connection, *options = request["arguments"]
        sys.argv = [launcher.origin if launcher else "ipykernel_launcher",
                    "-f", connection, *options]
        # read from the environment when ipykernel was imported (in the server): given again
        if os.environ.get("JPY_PARENT_PID"):
            sys.argv.append(f"--IPKernelApp.parent_handle={os.environ['JPY_PARENT_PID']}")
        from ipykernel import kernelapp

        kernelapp.launch_new_instance()
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except BaseException:  # noqa: BLE001 - reported on the kernel's stderr, then exit 1
        import traceback

        traceback.print_exc()
    finally:
        try:
            atexit._run_exitfuncs()
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def _read_request(conn: socket.socket) -> tuple[dict, list[int]]:
    data, fds, _, _ = socket.recv_fds(conn, 1 << 20, 3)
    while not data.endswith(b"\n"):
        chunk = conn.recv(1 << 20)
        if not chunk:
            raise ConnectionError("the launcher closed its connection before its request")
        data += chunk
    return json.loads(data), fds


def serve(socket_path: str, preload=PRELOAD) -> None:
    """Import ``preload``, then fork a kernel for each launcher that connects (see above)."""
    before = dict(os.environ)
    for key, value in KERNEL_ENV.items():
        os.environ.setdefault(key, value)      # as ipykernel does: unless already set
    for name in preload:
        importlib.import_module(name)
    # what the kernel's start and the imports put in the environment (ipykernel's debugger
    # sets PYDEVD_USE_FRAME_EVAL): each kernel's environment gets it as its own start would
    started = {k: v for k, v in os.environ.items() if before.get(k) != v}
    parent = os.getppid()
    signal.signal(signal.SIGTERM, _stop)
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(socket_path)
    listener.listen(16)
    print("ready", flush=True)
    try:
        _loop(listener, parent, started)
    finally:
        listener.close()


def _stop(signum, frame):
    raise SystemExit(0)


def _loop(listener: socket.socket, parent: int, started: dict[str, str]) -> None:
    """Serve until the parent is gone (or SIGTERM); kill the kernels still running then."""
    folder = os.path.dirname(listener.getsockname())
    kernels: dict[socket.socket, int] = {}     # launcher connection: kernel pid
    buffers: dict[socket.socket, bytes] = {}   # a launcher's signals, one per line
    try:
        while os.getppid() == parent:
            readable, _, _ = select.select([listener, *kernels], [], [], 0.02)
            for s in readable:
                if s is listener:
                    conn, _ = listener.accept()
                    request, fds = _read_request(conn)
                    if threading.active_count() != 1:
                        raise RuntimeError("the kernel server runs threads: it must not fork")
                    pid = os.fork()
                    if pid == 0:
                        _child(request, fds, [listener, conn, *kernels], folder, started)
                    for fd in fds:
                        os.close(fd)
                    kernels[conn], buffers[conn] = pid, b""
                    continue
                chunk = s.recv(64)
                if not chunk:                  # the launcher is gone (killed): so is its kernel
                    _kill(kernels[s])
                    continue
                buffers[s] += chunk
                *signals, buffers[s] = buffers[s].split(b"\n")
                for signum in signals:
                    try:
                        os.kill(kernels[s], int(signum))
                    except ProcessLookupError:
                        pass
            for conn, pid in list(kernels.items()):
                done, status = os.waitpid(pid, os.WNOHANG)
                if done:
                    try:
                        conn.sendall(b"%d\n" % os.waitstatus_to_exitcode(status))
                    except OSError:
                        pass
                    conn.close()
                    del kernels[conn], buffers[conn]
    finally:
        for pid in kernels.values():
            _kill(pid)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


class Server:
    """A running server (a context manager), its socket and kernelspec in a temporary folder
    of its own (a short path: a socket's is limited to about 100 characters). ``wait``:
    return once its imports are done (else call :meth:`wait` before its first kernel)."""

    def __init__(self, cwd: Path, python: str = sys.executable,
                 env: dict[str, str] | None = None, stderr=None, wait: bool = True):
        self.folder = Path(tempfile.mkdtemp(prefix="cochlea-kernels-"))
        self.socket = self.folder / "kernels.sock"
        write_kernelspec(self.folder, self.socket, python)
        self.process = subprocess.Popen(
            [python, str(Path(__file__).resolve()), str(self.socket)],
            stdout=subprocess.PIPE, stderr=stderr, text=True, cwd=cwd, env=env)
        self.ready = False
        if wait:
            self.wait()

    def wait(self) -> Server:
        """Wait until the server has done its imports (``RuntimeError`` if it exits first,
        when it is closed)."""
        if not self.ready:
            line = self.process.stdout.readline() if self.process.stdout else ""
            if line.strip() != "ready":
                self.close()
                raise RuntimeError(f"the kernel server did not start (exit status "
                                   f"{self.process.wait()}; its error is in the log)")
            self.ready = True
        return self

    def env(self, base: dict[str, str] | None = None) -> dict[str, str]:
        """``base`` (default ``os.environ``) with the variable that makes jupyter_client
        launch its kernels from this server (``JUPYTER_PATH``)."""
        base = dict(os.environ if base is None else base)
        path = base.get("JUPYTER_PATH")
        base["JUPYTER_PATH"] = str(self.folder) + (os.pathsep + path if path else "")
        return base

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.stdout:
            self.process.stdout.close()
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self) -> Server:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


if __name__ == "__main__":
    # leave without the interpreter's teardown of the preloaded libraries (0.6 s at the end
    # of every build): the kernels are killed and the socket closed by then
    try:
        serve(sys.argv[1])
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except BaseException:
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
