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

**Trust.** The socket lives in a private directory (:func:`private_dir`: created fresh
by :func:`make_socket_dir`, owned by the worker's user, mode 0700; the worker refuses to
serve in any other, and a client refuses to connect through one), is bound with umask
077, and every connection's peer credentials (SO_PEERCRED) must carry the worker's own
uid, else it is closed and logged; the client checks the worker's uid the same way
before it sends its environment. Connections are read without blocking, so a client
that connects and sends nothing delays no other job (it is closed after
:data:`PENDING_TIMEOUT_S`).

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
#: a connection that has not sent its whole request after this long is closed
PENDING_TIMEOUT_S = 10.0
#: the socket's file name inside its private directory
SOCKET_NAME = "worker.sock"
#: the name prefix of the private directories :func:`make_socket_dir` makes
SOCKET_DIR_PREFIX = "jamshear-worker-"
_UCRED = struct.Struct("3i")


# --------------------------------------------------------------------------- trust


def make_socket_dir() -> Path:
    """A fresh private directory for a worker's socket (mode 0700, in the temporary
    directory); the socket is :data:`SOCKET_NAME` inside it."""
    return Path(tempfile.mkdtemp(prefix=SOCKET_DIR_PREFIX))


def private_dir(sock_path: str | os.PathLike[str]) -> str | None:
    """Why the directory holding ``sock_path`` is not private to this user (a symbolic
    link, another owner, any group or other permission, missing), or None where it is."""
    d = Path(sock_path).parent
    try:
        st = os.lstat(d)
    except OSError as exc:
        return f"{d}: {exc.strerror}"
    import stat

    if not stat.S_ISDIR(st.st_mode):
        return f"{d} is not a directory"
    if st.st_uid != os.getuid():
        return f"{d} is owned by uid {st.st_uid}, not {os.getuid()}"
    if st.st_mode & 0o077:
        return f"{d} has mode {stat.S_IMODE(st.st_mode):04o}; a worker's needs 0700"
    return None


def peer_uid(sock: socket.socket) -> int:
    """The uid of the process at the other end of a Unix socket (SO_PEERCRED)."""
    _pid, uid, _gid = _UCRED.unpack(
        sock.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, _UCRED.size)
    )
    return uid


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
    """What must match between a job and the worker for the fork to run the same code:
    the interpreter (its real path: a venv's ``python`` and ``python3`` are one), the
    environment it runs in (``sys.prefix``: a venv's site-packages, not the base's) and
    the jamshear package's folder."""
    return {
        "python": os.path.realpath(sys.executable),
        "prefix": sys.prefix,
        "package": str(_package_dir()),
    }


# --------------------------------------------------------------------------- client


def delegate(argv: list[str]) -> int | None:
    """Run ``jamshear <argv>`` in the worker named by ``JAMSHEAR_WORKER``; its exit status,
    or None where there is no usable worker (then the caller runs the command itself)."""
    path = os.environ.get(ENV_VAR, "")
    if not path or path == "off" or not argv or argv[0] not in COMMANDS:
        return None
    if any(a in ("-h", "--help") for a in argv):
        return None
    if private_dir(path) is not None:
        return None  # never send the environment through a socket others may serve
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(path)
        if peer_uid(sock) != os.getuid():
            sock.close()
            return None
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


class WorkerRefused(Exception):
    """The worker will not serve on the socket path it was given."""


#: the selector's tag of a connection whose request is still arriving
_PENDING = "pending"


class _Pending:
    """A connection's request as it arrives: bytes, descriptors, when it connected."""

    def __init__(self, since: float) -> None:
        self.since = since
        self.buf = b""
        self.fds: list[int] = []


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
        #: connections whose request is still arriving
        self.pending: dict[socket.socket, _Pending] = {}
        self.listener: socket.socket | None = None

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
        """A new connection: closed at once where its peer is another user, else
        registered to be read without blocking (:meth:`read_pending`)."""
        try:
            conn, _ = listener.accept()
        except BlockingIOError:
            return
        uid = peer_uid(conn)
        if uid != os.getuid():
            self.log(f"refused a connection from uid {uid} (the worker serves uid {os.getuid()})")
            conn.close()
            return
        conn.setblocking(False)
        self.pending[conn] = _Pending(time.monotonic())
        self.sel.register(conn, selectors.EVENT_READ, _PENDING)

    def read_pending(self, conn: socket.socket) -> None:
        """Read what a pending connection has sent; start its job once the request is
        whole (a request is one message, its descriptors sent with its first bytes)."""
        p = self.pending[conn]
        try:
            data, fds, _flags, _addr = socket.recv_fds(conn, 1 << 16, 3)
        except BlockingIOError:
            return
        except OSError as exc:
            self.drop_pending(conn, f"bad request: {exc}")
            return
        p.fds += fds
        if not data:
            self.drop_pending(conn, "bad request: connection closed")
            return
        p.buf += data
        if len(p.buf) < _HEADER.size:
            return
        (size,) = _HEADER.unpack(p.buf[: _HEADER.size])
        if size > _MAX_MESSAGE:
            self.drop_pending(conn, f"bad request: message of {size} bytes")
            return
        if len(p.buf) < _HEADER.size + size:
            return
        try:
            request = json.loads(p.buf[_HEADER.size : _HEADER.size + size])
        except ValueError as exc:
            self.drop_pending(conn, f"bad request: {exc}")
            return
        if not isinstance(request, dict):
            self.drop_pending(conn, "bad request: not a JSON object")
            return
        fds, p.fds = p.fds, []
        self.sel.unregister(conn)
        del self.pending[conn]
        conn.setblocking(True)
        self.start_job(conn, request, fds)

    def drop_pending(self, conn: socket.socket, why: str) -> None:
        p = self.pending.pop(conn)
        for fd in p.fds:
            os.close(fd)
        self.sel.unregister(conn)
        conn.close()
        self.log(why)

    def expire_pending(self) -> None:
        """Close the connections that have not sent a whole request in time."""
        now = time.monotonic()
        for conn in [c for c, p in self.pending.items() if now - p.since > PENDING_TIMEOUT_S]:
            self.drop_pending(conn, f"closed a connection silent for {PENDING_TIMEOUT_S:.0f} s")

    def start_job(self, conn: socket.socket, request: dict, fds: list[int]) -> None:
        """Fork the child of a whole request (or tell the client to run it itself)."""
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
                self.listener.close()
                conn.close()
                for other in [*self.children.values(), *self.pending]:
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
        why = private_dir(self.path)
        if why is not None:
            raise WorkerRefused(f"will not serve on {self.path}: {why}")
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        old = os.umask(0o077)
        try:
            listener.bind(self.path)
        finally:
            os.umask(old)
        listener.listen(64)
        listener.setblocking(False)
        self.listener = listener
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
                    elif key.data is _PENDING:
                        self.read_pending(key.fileobj)  # type: ignore[arg-type]
                    else:
                        self.client_gone(key.fileobj, key.data)  # type: ignore[arg-type]
                self.expire_pending()
                self.reap()
                if self.stopping or not self.parent_alive():
                    break
                idle = time.monotonic() - self.last_busy
                if not self.children and self.idle_exit_s and idle > self.idle_exit_s:
                    self.log(f"idle for {idle:.0f} s; exiting")
                    break
        finally:
            listener.close()
            for conn in list(self.pending):
                self.drop_pending(conn, "stopping: closed a pending connection")
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.path)
            folder = Path(self.path).parent
            if folder.name.startswith(SOCKET_DIR_PREFIX):  # made by make_socket_dir
                with contextlib.suppress(OSError):
                    folder.rmdir()  # gone even where the workflow was killed outright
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
    why = private_dir(a.socket)
    if why is not None:  # before the warm-up: one line, exit 2
        print(f"jamshear worker: error: will not serve on {a.socket}: {why}", file=sys.stderr)
        return 2
    serve(a.socket, entry, a.parent, a.idle_exit)
    return 0
