"""The warm worker as a trust boundary (:mod:`jamshear.cli.worker`).

Its socket lives in a private folder (the worker's uid, mode 0700): a worker asked to
serve anywhere else refuses with one line and exit 2, and a job pointed there runs in
its own process with the same result. A connection whose peer is another uid is closed
unserved even where the folder's protection has been lost, and the client does not
send its environment through a folder that is not private. A client that connects and
sends nothing delays no other job.
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import stat
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
from test_worker import CPU_MARK, env_with, run, same_run, serve, shear_args

from jamshear.cli import worker as W
from processes import JAMSHEAR

NOBODY = 65534


def stop(w: SimpleNamespace) -> None:
    w.proc.terminate()
    w.proc.wait(30)


@pytest.fixture
def private(tmp_path: Path) -> SimpleNamespace:
    """A worker in a fresh private folder of the system's temporary directory (outside
    pytest's own, which only its user may enter: another uid must reach the socket)."""
    d = W.make_socket_dir()
    w = serve(d / W.SOCKET_NAME, tmp_path / "worker.log", idle_exit_s=300)
    w.dir = d
    yield w
    stop(w)
    shutil.rmtree(d, ignore_errors=True)


def test_a_fresh_socket_folder_is_private_and_the_socket_is_users_only(
    private: SimpleNamespace,
) -> None:
    d = W.make_socket_dir()
    try:
        st = os.lstat(d)
        assert stat.S_IMODE(st.st_mode) == 0o700 and st.st_uid == os.getuid()
        assert W.private_dir(d / W.SOCKET_NAME) is None
    finally:
        d.rmdir()
    mode = stat.S_IMODE(os.lstat(private.sock).st_mode)
    assert mode & 0o077 == 0, oct(mode)  # bound with umask 077


@pytest.mark.parametrize("mode", [0o755, 0o770, 0o701])
def test_a_socket_in_a_folder_others_may_enter_is_refused_and_jobs_run_in_process(
    packing: SimpleNamespace, tmp_path: Path, mode: int
) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(mode)
    sock = shared / W.SOCKET_NAME
    r = subprocess.run(
        [*JAMSHEAR, "worker", "serve", str(sock)],
        env=env_with(None), capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{mode:04o}" in lines[0] and "0700" in lines[0], r.stderr
    assert not sock.exists()
    job = run(shear_args(packing.comp, "fallback.h5"), tmp_path, env_with(sock))
    assert job.returncode == 0 and CPU_MARK not in job.stderr, job.stderr
    own = run(shear_args(packing.comp, "own.h5"), tmp_path, env_with(None))
    assert own.returncode == 0, own.stderr
    same_run(tmp_path / "own.h5", tmp_path / "fallback.h5")


@pytest.mark.skipif(os.getuid() != 0, reason="chown to another uid needs root")
def test_a_folder_owned_by_another_user_is_refused(tmp_path: Path) -> None:
    d = tmp_path / "theirs"
    d.mkdir(mode=0o700)
    os.chown(d, NOBODY, NOBODY)
    why = W.private_dir(d / W.SOCKET_NAME)
    assert why is not None and f"uid {NOBODY}" in why
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "private-target", target_is_directory=True)
    (tmp_path / "private-target").mkdir(mode=0o700)
    assert "not a directory" in str(W.private_dir(link / W.SOCKET_NAME))


@pytest.mark.skipif(os.getuid() != 0, reason="dropping to another uid needs root")
def test_a_connection_from_another_uid_is_closed_unserved(private: SimpleNamespace) -> None:
    # the folder's protection lost (as a shared /tmp with a loose umask would have it):
    # the peer-credential check is then what stands between another user and the worker
    private.dir.chmod(0o711)
    private.sock.chmod(0o777)
    pid = os.fork()
    if pid == 0:  # the other user: connect and send a whole request
        code = 3
        try:
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                s.connect(str(private.sock))
            except OSError:
                os._exit(6)  # could not reach the socket: the test proves nothing
            try:
                req = {"argv": ["moduli"], "cwd": "/", "env": {}, "identity": W.identity()}
                W._send(s, req, [0, 1, 2])
                s.settimeout(30)
                code = 0 if s.recv(1) == b"" else 4  # closed without a reply
            except (BrokenPipeError, ConnectionResetError):
                code = 0  # closed before the request was read
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    deadline = time.monotonic() + 30
    while f"refused a connection from uid {NOBODY}" not in private.log.read_text():
        assert time.monotonic() < deadline, private.log.read_text()
        time.sleep(0.05)
    assert not re.search(r"pid \d+: ", private.log.read_text())  # nothing was forked
    # and a client of this user does not send its environment through that folder
    assert W.private_dir(private.sock) is not None
    os.environ[W.ENV_VAR] = str(private.sock)
    try:
        assert W.delegate(["moduli", "--in", "x.h5"]) is None
    finally:
        del os.environ[W.ENV_VAR]


def test_a_silent_client_does_not_delay_a_job(
    packing: SimpleNamespace, private: SimpleNamespace, tmp_path: Path
) -> None:
    silent = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    silent.connect(str(private.sock))
    try:
        job = run(shear_args(packing.comp, "job.h5"), tmp_path, env_with(private.sock))
        assert job.returncode == 0, job.stderr
        assert job.stderr.strip().splitlines()[-1].startswith(CPU_MARK), job.stderr
        # the worker served the job while the silent connection was still pending: it
        # has neither been answered nor closed (a blocking read of it would have held
        # the job back until the silent one timed out, and closed it first)
        silent.setblocking(False)
        with pytest.raises(BlockingIOError):
            silent.recv(1)
    finally:
        silent.close()


def test_one_interpreter_under_two_names_is_one_identity() -> None:
    """A venv's ``python`` and ``python3`` are one interpreter: a job started through one
    and a worker through the other must match (else every job falls back)."""
    import json
    import sys

    here = Path(sys.executable)
    names = [here.parent / n for n in ("python", "python3") if (here.parent / n).exists()]
    if len(names) < 2 or os.path.realpath(names[0]) != os.path.realpath(names[1]):
        pytest.skip("no python / python3 pair of one interpreter here")
    code = "import json; from jamshear.cli.worker import identity; print(json.dumps(identity()))"
    ids = [json.loads(subprocess.run([str(n), "-c", code], capture_output=True, text=True,
                                     check=True).stdout) for n in names]  # fmt: skip
    assert ids[0] == ids[1]
