"""A warm worker: engine commands forked from one process that has loaded the kernels.

Every shear job of a run is a process of its own (Snakemake's unit of work: its own
output, log, benchmark and rerun decision), and each such process pays the engine's
start-up again: the interpreter, numpy, h5py, numba and its CPU target, and the cached
step kernel (0.4-1.3 s, ``jamshear bench`` prints it; docs/performance.md). The worker
pays it once. ``jamshear worker serve SOCKET`` imports the engine, runs a tiny shear to load
every compiled function a run calls, and listens on a Unix socket. A ``jamshear``
engine command (:data:`COMMANDS`) started where ``JAMSHEAR_WORKER`` names that socket
(:func:`delegate`, called first by :func:`jamshear.cli.main`) sends its argv, working
directory, environment and its stdin/stdout/stderr (as file descriptors) to the worker,
which forks a child that runs exactly what the command would have run, on the job's
own descriptors. The job's process waits for the child and exits with its status, so
to Snakemake nothing changes: the same job, output, log, exit code and wall time.

What the fork changes and how it is kept honest:

* **Bits.** The child runs the same code on the same input; nothing is carried from one
  child to the next (each is a fresh fork of the warmed parent, which never runs a
  command itself). The smoke and default fingerprints hold (tests/engine/test_worker.py).
* **CPU.** The child is not in the job's process tree, so Snakemake's benchmark of the
  job sees only the waiting client. The worker reports the child's own rusage (from
  ``wait4``) and the client writes it as the job log's last line
  (:data:`jamshear.pipeline.benchmarks.CPU_LINE`, read back by
  :func:`jamshear.pipeline.benchmarks.read_benchmark`).
* **Signals.** SIGTERM, SIGINT and SIGHUP sent to the job are forwarded to the child (a
  shear run then writes its restart file and exits 143, as it would in-process); a job
  killed outright closes the connection, and the worker sends the child SIGTERM.
* **Fallback.** No socket, a refused connection, another interpreter or jamshear
  install, a changed source file since the worker started, or a different value of an
  environment variable read at import time (NUMBA_*, JAMSHEAR_*, OMP_*, MKL_*,
  OPENBLAS_*): the command runs in its own process as before, so the worker can only
  save time, never change what runs.

The workflow starts one worker per Snakemake invocation for local execution only
(:mod:`jamshear.cli.workflow_hooks`); a cluster job never sees one. ``JAMSHEAR_WORKER=off``
in the environment of ``snakemake`` turns it off.
"""

from __future__ import annotations

import array
import contextlib
import json
import os
import selectors
import signal
import socket
import struct
import sys
import tempfile
import time
from pathlib import Path

from jamshear.cli.args import Entry
from jamshear.pipeline.benchmarks import CPU_LINE

#: the environment variable naming the worker's socket (or "off" to disable it)
ENV_VAR = "JAMSHEAR_WORKER"
#: the engine commands a worker runs; analysis and figure commands import other
#: libraries (xarray, matplotlib) and run once per workflow, so they gain nothing
COMMANDS = frozenset({"prepare", "compress", "shear", "run", "moduli", "phi-c-bisect"})
#: environment variables read when a module is imported: a job whose values differ from
#: the worker's runs in its own process
IMPORT_TIME_PREFIXES = ("NUMBA_", "JAMSHEAR_", "OMP_", "MKL_", "OPENBLAS_")
_HEADER = struct.Struct("!I")
_MAX_MESSAGE = 1 << 24


# --------------------------------------------------------------------------- messages


def _send(sock: socket.socket, obj: dict, fds: list[int] | None = None) -> None:
    data = json.dumps(obj).encode()
    msg = _HEADER.pack(len(data)) + data
    if fds:
        sock.sendmsg([msg], [(socket.SOL_SOCKET, socket.SCM_RIGHTS, array.array("i", fds))])
    else:
        sock.sendall(msg)


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = b""
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("connection closed")
        buf += chunk
    return buf


def _recv(sock: socket.socket, with_fds: int = 0) -> tuple[dict, list[int]]:
    """One message (and up to ``with_fds`` descriptors sent with its first byte)."""
    fds: list[int] = []
    if with_fds:
        msg, fds, _flags, _addr = socket.recv_fds(sock, _HEADER.size, with_fds)
        if not msg:
            raise ConnectionError("connection closed")
        head = msg + _recv_exact(sock, _HEADER.size - len(msg))
    else:
        head = _recv_exact(sock, _HEADER.size)
    (size,) = _HEADER.unpack(head)
    if size > _MAX_MESSAGE:
        raise ConnectionError(f"message of {size} bytes")
    return json.loads(_recv_exact(sock, size)), fds


# --------------------------------------------------------------------------- identity


def _import_time_env(env: dict[str, str]) -> dict[str, str]:
    return {k: v for k, v in env.items() if k.startswith(IMPORT_TIME_PREFIXES) and k != ENV_VAR}


def _package_dir() -> Path:
    return Path(__file__).resolve().parents[1]


def source_stamp() -> float:
    """The newest modification time of jamshear's Python files (a worker started before
    an edit must not run the old code)."""
    return max(p.stat().st_mtime for p in _package_dir().rglob("*.py"))


def identity() -> dict:
    """What must match between a job and the worker for the fork to run the same code."""
    return {"python": sys.executable, "package": str(_package_dir())}


# --------------------------------------------------------------------------- client


def delegate(argv: list[str]) -> int | None:
    """Run ``jamshear <argv>`` in the worker named by ``JAMSHEAR_WORKER``; its exit status,
    or None where there is no usable worker (then the caller runs the command itself)."""
    path = os.environ.get(ENV_VAR, "")
    if not path or path == "off" or not argv or argv[0] not in COMMANDS:
        return None
    if any(a in ("-h", "--help") for a in argv):
        return None
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(path)
        from jamshear.engine.startup import since_process_start

        request = {
            "argv": list(argv),
            "cwd": os.getcwd(),
            "env": dict(os.environ),
            "identity": identity(),
            "t0": time.time() - since_process_start(),
        }
        _send(sock, request, [0, 1, 2])
        reply, _ = _recv(sock)
    except (OSError, ConnectionError, ValueError):
        sock.close()
        return None
    if "pid" not in reply:  # {"fallback": reason}
        sock.close()
        return None
    return _wait_for_child(sock, int(reply["pid"]))


def _wait_for_child(sock: socket.socket, pid: int) -> int:
    """Forward signals to the child ``pid`` until the worker reports its end."""

    def forward(signum: int, _frame: object) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signum)

    for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(s, forward)
    while True:
        try:
            reply, _ = _recv(sock)
            break
        except InterruptedError:
            continue
        except (OSError, ConnectionError, ValueError) as exc:
            print(f"jamshear worker: lost the worker running pid {pid}: {exc}", file=sys.stderr)
            return 1
    sock.close()
    print(
        CPU_LINE.format(pid=pid, cpu=reply["cpu_s"], rss_mb=reply["maxrss_kb"] / 1024),
        file=sys.stderr,
    )
    return int(reply["rc"])


# --------------------------------------------------------------------------- server


def _warm_up() -> None:
    """Import the engine and call every compiled function a shear run calls (a 64-disk
    packing sheared for one short period into a temporary folder)."""
    from jamshear import provenance
    from jamshear.engine.bench import make_packing
    from jamshear.engine.protocols import shear

    st = make_packing(64, 0.87, 0.01, 1)
    with tempfile.TemporaryDirectory(prefix="jamshear-worker-") as tmp:
        shear(st, Path(tmp) / "warm.h5", 1e-4, 0.5, 1, None, 8, None, quiet=True)
    # nothing a job records may be the worker's: each child asks git for its own commit
    # (one made while the worker runs is the job's); the engine holds no other state
    # between calls (no global RNG: every generator is seeded from the job's arguments)
    provenance._COMMIT = None


def _run_child(request: dict, fds: list[int], entry: Entry) -> int:
    """In the forked child: become the job (its descriptors, directory, environment,
    start time) and run its command with ``entry``; the exit status."""
    for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGCHLD, signal.SIGPIPE):
        signal.signal(s, signal.SIG_DFL)
    signal.signal(signal.SIGPIPE, signal.SIG_IGN)  # as the interpreter sets it at start
    for target, fd in zip((0, 1, 2), fds, strict=True):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update({k: v for k, v in request["env"].items() if k != ENV_VAR})
    sys.argv = ["jamshear", *request["argv"]]
    from jamshear.engine import startup

    startup.set_origin(float(request["t0"]))
    try:
        rc = entry(request["argv"])
    except SystemExit as exc:
        rc = exc.code if isinstance(exc.code, int) else 1
    except BaseException:  # an uncaught error: report it as the process would
        import traceback

        traceback.print_exc()
        rc = 1
    with contextlib.suppress(Exception):
        sys.stdout.flush()
        sys.stderr.flush()
    return int(rc or 0)


class Worker:
    """The server loop: accept jobs, fork a child each, report each child's end."""

    def __init__(self, path: str, entry: Entry, parent: int | None, idle_exit_s: float) -> None:
        self.path = path
        self.entry = entry
        self.parent = parent
        self.idle_exit_s = idle_exit_s
        self.env = _import_time_env(dict(os.environ))
        self.identity = identity()
        self.stamp = source_stamp()
        #: child pid -> its job's connection (None once the job went away)
        self.children: dict[int, socket.socket | None] = {}
        self.sel = selectors.DefaultSelector()
        self.last_busy = time.monotonic()
        self.stopping = False

    def log(self, msg: str) -> None:
        print(f"[{time.strftime('%H:%M:%S')}] jamshear worker: {msg}", file=sys.stderr, flush=True)

    def refusal(self, request: dict) -> str | None:
        """Why ``request`` must run in its own process, or None."""
        if request.get("identity") != self.identity:
            return f"another interpreter or install ({request.get('identity')})"
        if _import_time_env(request.get("env", {})) != self.env:
            return "import-time environment differs"
        if source_stamp() != self.stamp:
            return "jamshear's source changed since the worker started"
        return None

    def accept(self, listener: socket.socket) -> None:
        conn, _ = listener.accept()
        conn.settimeout(10)
        try:
            request, fds = _recv(conn, with_fds=3)
        except (OSError, ConnectionError, ValueError) as exc:
            self.log(f"bad request: {exc}")
            conn.close()
            return
        why = self.refusal(request)
        if why is not None or len(fds) != 3:
            for fd in fds:
                os.close(fd)
            self.log(f"fallback for {' '.join(request.get('argv', []))}: {why or 'no descriptors'}")
            with contextlib.suppress(OSError):
                _send(conn, {"fallback": why or "no descriptors"})
            conn.close()
            return
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child
            with contextlib.suppress(Exception):
                listener.close()
                conn.close()
                for other in self.children.values():
                    if other is not None:
                        other.close()
                self.sel.close()
            os._exit(_run_child(request, fds, self.entry))
        for fd in fds:
            os.close(fd)
        self.children[pid] = conn
        conn.settimeout(None)
        _send(conn, {"pid": pid})
        self.sel.register(conn, selectors.EVENT_READ, pid)
        self.log(f"pid {pid}: {' '.join(request['argv'][:1])} ({len(self.children)} running)")

    def reap(self) -> None:
        while self.children:
            try:
                pid, status, ru = os.wait4(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            conn = self.children.pop(pid, None)
            rc = os.waitstatus_to_exitcode(status)
            rc = 128 - rc if rc < 0 else rc  # killed by signal N: the shell's 128 + N
            cpu = ru.ru_utime + ru.ru_stime
            self.log(f"pid {pid}: exit {rc}, cpu {cpu:.2f} s")
            if conn is not None:
                self.sel.unregister(conn)
                with contextlib.suppress(OSError):
                    _send(conn, {"rc": rc, "cpu_s": cpu, "maxrss_kb": ru.ru_maxrss})
                conn.close()
            self.last_busy = time.monotonic()

    def client_gone(self, conn: socket.socket, pid: int) -> None:
        """A job's connection closed before its child ended: the job was killed."""
        with contextlib.suppress(OSError):
            if conn.recv(1, socket.MSG_PEEK):
                return
        self.log(f"pid {pid}: its job went away; SIGTERM")
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGTERM)
        self.sel.unregister(conn)
        conn.close()
        self.children[pid] = None  # reaped later, without a reply

    def parent_alive(self) -> bool:
        if self.parent is None:
            return True
        try:
            os.kill(self.parent, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True

    def serve(self) -> None:
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        listener.bind(self.path)
        listener.listen(64)
        self.sel.register(listener, selectors.EVENT_READ, None)

        def stop(_signum: int, _frame: object) -> None:
            self.stopping = True

        signal.signal(signal.SIGTERM, stop)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the jobs, not us
        self.log(f"listening on {self.path} (pid {os.getpid()})")
        try:
            while True:
                for key, _ in self.sel.select(timeout=0.2):
                    if key.data is None:
                        if not self.stopping:
                            self.accept(listener)
                    else:
                        self.client_gone(key.fileobj, key.data)  # type: ignore[arg-type]
                self.reap()
                if self.stopping or not self.parent_alive():
                    break
                idle = time.monotonic() - self.last_busy
                if not self.children and self.idle_exit_s and idle > self.idle_exit_s:
                    self.log(f"idle for {idle:.0f} s; exiting")
                    break
        finally:
            listener.close()
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.path)
            for pid in list(self.children):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGTERM)
            while self.children:
                self.reap()
                time.sleep(0.05)
            self.log("stopped")


def serve(path: str, entry: Entry, parent: int | None = None, idle_exit_s: float = 0.0) -> None:
    """Warm up, then serve jobs on the Unix socket ``path`` (each run by ``entry``) until
    SIGTERM, the death of process ``parent``, or ``idle_exit_s`` seconds without a job
    (0: never)."""
    t = time.perf_counter()
    _warm_up()
    took = time.perf_counter() - t
    print(f"jamshear worker: warmed up in {took:.2f} s", file=sys.stderr, flush=True)
    Worker(path, entry, parent, idle_exit_s).serve()


def main(argv: list[str], entry: Entry) -> int:
    """``jamshear worker serve SOCKET [--parent PID] [--idle-exit S]``; the jobs run with
    ``entry`` (the ``jamshear`` command's own :func:`jamshear.cli.main`)."""
    from jamshear.cli.args import Parser

    ap = Parser(prog="jamshear worker")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=Parser)
    p = sub.add_parser("serve", help="warm up and serve engine commands on a Unix socket")
    p.add_argument("socket")
    p.add_argument("--parent", type=int, default=None, help="exit when this process is gone")
    p.add_argument("--idle-exit", type=float, default=0.0, help="exit after S idle seconds")
    a = ap.parse_args(argv)
    serve(a.socket, entry, a.parent, a.idle_exit)
    return 0
