"""``tests/kernel_server.py``: the book build's kernels, forked from one that has imported
their libraries, are ordinary kernels to the chapters and to jupyter_client.

Each test starts a server (about 2 s of imports) and real kernels from it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import book_build
import kernel_server
import nbformat
import pytest
from jupyter_cache.executors.utils import single_nb_execution
from jupyter_client import KernelManager

#: What a chapter could see of its process (printed as JSON by the probe cell).
PROBE = """\
import hashlib, json, os, sys, warnings
import matplotlib
print(json.dumps({
    "path": sys.path, "argv0": sys.argv[0], "cwd": os.getcwd(), "executable": sys.executable,
    "env": dict(os.environ), "backend": matplotlib.get_backend(),
    "rc": hashlib.sha1(repr(sorted(matplotlib.rcParams.items())).encode()).hexdigest(),
    "filters": sorted(map(str, warnings.filters)), "name": __name__,
    "names": sorted(n for n in dir() if not n.startswith("_")),
}))
"""


@pytest.fixture(scope="module")
def server():
    with kernel_server.Server(book_build.BOOK) as s:
        yield s


def _notebook(*sources: str):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.cells = [nbformat.v4.new_code_cell(s) for s in sources]
    return nb


def _run(nb, env=None):
    saved = dict(os.environ)
    try:
        os.environ.update(env or {})
        result = single_nb_execution(nb, cwd=str(book_build.BOOK), timeout=120,
                                     allow_errors=False,
                                     extra_arguments=list(book_build.KERNEL_ARGUMENTS),
                                     shutdown_kernel="immediate")
    finally:
        os.environ.clear()
        os.environ.update(saved)
    assert result.err is None, result.exc_string
    return nb


#: Cells whose outputs the two kinds of kernel must give alike: text, stderr, a PNG, a glue.
OUTPUTS = ("%matplotlib inline\nimport matplotlib.pyplot as plt\nfrom myst_nb import glue",
           "import sys; print('out'); print('err', file=sys.stderr)",
           "fig, ax = plt.subplots(figsize=(2, 1)); ax.plot([0, 1]); fig",
           "glue('x', 2.5)")


@pytest.fixture(scope="module")
def both(server):
    """One notebook, :data:`OUTPUTS` then the :data:`PROBE`, in an ordinary kernel and in a
    forked one: ``(ordinary, forked)``, each ``(outputs of OUTPUTS, the probe's dict)``."""
    # what the chapters import, so that both kernels have run the same module-level code
    # (a module's warning filters, say: the server's are there before a chapter imports it)
    imports = f"import importlib\nfor _m in {kernel_server.PRELOAD!r}:\n" \
              "    importlib.import_module(_m)\ndel importlib, _m"
    runs = []
    for env in (None, server.env({})):
        nb = _run(_notebook(*OUTPUTS, imports, PROBE), env)
        runs.append(([c.outputs for c in nb.cells[:len(OUTPUTS)]],
                     json.loads(nb.cells[-1].outputs[0]["text"])))
    return runs


def test_a_forked_kernel_looks_like_an_ordinary_one(both):
    (_, ordinary), (_, forked) = both
    for key in ordinary:
        if key == "env":
            continue
        assert forked[key] == ordinary[key], key
    assert forked["env"] == ordinary["env"]          # its own JUPYTER_PATH entry removed
    assert forked["names"] == ordinary["names"]      # nothing of the server's in the namespace


def test_its_outputs_are_an_ordinary_kernels(both):
    (ordinary, _), (forked, _) = both
    assert any("image/png" in o.get("data", {}) for o in ordinary[2])
    assert forked == ordinary


def test_each_chapter_gets_a_fresh_process(server):
    cells = ("import os; x = 1; print(os.getpid())", "print('x' in dir())")
    first = _run(_notebook(*cells), server.env({}))
    second = _run(_notebook("print('x' in dir()); import os; print(os.getpid())"),
                  server.env({}))
    assert second.cells[0].outputs[0]["text"].split()[0] == "False"
    assert first.cells[0].outputs[0]["text"] != second.cells[0].outputs[0]["text"].split()[1]


@pytest.fixture
def kernel(server, monkeypatch):
    """A kernel of the server through jupyter_client, and its process id."""
    for key, value in server.env({}).items():
        monkeypatch.setenv(key, value)
    km = KernelManager(kernel_name="python3")
    km.start_kernel(cwd=str(book_build.BOOK))
    kc = km.client()
    kc.start_channels()
    kc.wait_for_ready(timeout=60)
    yield km, kc, _pid(kc)
    kc.stop_channels()
    if km.is_alive():
        km.shutdown_kernel(now=True)


def _pid(kc) -> int:
    """The kernel's process id, as the kernel itself reports it."""
    got: list = []
    reply = kc.execute_interactive("import os; print(os.getpid())", timeout=30,
                                   output_hook=got.append)
    assert reply["content"]["status"] == "ok"
    return int(next(m["content"]["text"] for m in got if m["msg_type"] == "stream"))


def _gone(pid: int, within: float = 10.0) -> bool:
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def test_an_interrupt_reaches_the_kernel(kernel):
    km, kc, pid = kernel
    msg_id = kc.execute("import time; time.sleep(60)")
    time.sleep(0.5)
    km.interrupt_kernel()
    reply = kc.get_shell_msg(timeout=10)
    assert reply["parent_header"]["msg_id"] == msg_id
    assert reply["content"]["status"] == "error"
    assert reply["content"]["ename"] == "KeyboardInterrupt"
    assert km.is_alive()


def test_a_killed_launcher_takes_its_kernel_with_it(kernel):
    km, kc, pid = kernel
    km.shutdown_kernel(now=True)                  # SIGKILL to the launcher
    assert _gone(pid)


def test_a_shut_down_kernel_exits_with_its_launcher(kernel):
    km, kc, pid = kernel
    km.shutdown_kernel(now=False)                 # a shutdown_request, then its exit
    assert _gone(pid)
    assert not km.is_alive()


def test_the_server_stops_its_kernels_when_it_stops(tmp_path):
    with kernel_server.Server(book_build.BOOK) as s:
        env = dict(os.environ, **s.env({}))
        km = KernelManager(kernel_name="python3")
        saved = dict(os.environ)
        os.environ.update(env)
        try:
            km.start_kernel(cwd=str(book_build.BOOK))
        finally:
            os.environ.clear()
            os.environ.update(saved)
        kc = km.client()
        kc.start_channels()
        kc.wait_for_ready(timeout=60)
        pid = _pid(kc)
        kc.stop_channels()
        folder = s.folder
    assert _gone(pid)
    assert not folder.exists()
    km.shutdown_kernel(now=True)


def test_a_server_that_does_not_start_leaves_ordinary_kernels(tmp_path):
    broken = tmp_path / "python"
    broken.write_text("#!/bin/sh\necho 'no such module' >&2\nexit 3\n")
    broken.chmod(0o755)
    with open(tmp_path / "log", "a", encoding="utf-8") as fh:
        log = book_build._Log(fh)
        assert book_build._kernel_server(book_build.BOOK, broken, dict(os.environ),
                                         log) is None
    text = (tmp_path / "log").read_text()
    assert "the kernel server did not start (exit status 3" in text
    assert "no such module" in text


def test_the_server_refuses_to_fork_while_it_runs_threads(tmp_path):
    sock = tmp_path / "s.sock"
    code = ("import sys, threading, time\n"
            f"sys.path.insert(0, {str(book_build.ROOT / 'tests')!r})\n"
            "import kernel_server\n"
            "threading.Thread(target=time.sleep, args=(60,), daemon=True).start()\n"
            "kernel_server.serve(sys.argv[1], preload=())\n")
    server = subprocess.Popen([sys.executable, "-c", code, str(sock)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert server.stdout.readline().strip() == "ready"
    launcher = subprocess.run([sys.executable, "-I", "-S", "-c", kernel_server.LAUNCHER,
                               str(sock), str(tmp_path / "kernel.json")], timeout=30)
    assert launcher.returncode == 1                 # no kernel: the server closed on it
    _, stderr = server.communicate(timeout=30)
    assert server.returncode != 0
    assert "must not fork" in stderr
