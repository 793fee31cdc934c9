"""One writer per output: an exclusive lock held while an engine command makes a file.

A run restarted at once after a kill (``snakemake --rerun-incomplete`` right after
SIGKILL of Snakemake's process group) can start a job again while the old one still
runs: a child of the warm worker lives in the worker's session and ends only when the
worker notices its parent has gone (it then sends the child SIGTERM, and a shear run
writes its restart file). :func:`output_lock` makes the second process wait until the
first has ended, so the two never write one run's restart or output files at once; the
second then resumes from the restart file the first left, or redoes a finished run bit
for bit.

The lock is ``flock`` on ``<output>.lock`` (released by the kernel when its holder dies,
however it dies). The holder removes the lock file before it lets go; a waiter that
then wins the lock on the removed file tries again on a fresh one, so no two processes
ever hold a lock on the same path at once.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

__all__ = ["LOCK_SUFFIX", "holder", "output_lock"]

#: the lock file beside an output
LOCK_SUFFIX = ".lock"


def _lock_path(out: str | os.PathLike[str]) -> Path:
    p = Path(out)
    return p.with_name(p.name + LOCK_SUFFIX)


def holder(out: str | os.PathLike[str]) -> int | None:
    """The pid written in the output's lock file, None where there is none."""
    try:
        return int(_lock_path(out).read_text().strip() or "0") or None
    except (OSError, ValueError):
        return None


@contextlib.contextmanager
def output_lock(out: str | os.PathLike[str], say: object = None) -> Iterator[None]:
    """Hold the exclusive lock of output ``out`` for the block (waiting, with one line
    through ``say`` (a callable of a string) if another process holds it)."""
    path = _lock_path(out)
    made = [d for d in (path.parent, *path.parent.parents) if not d.exists()]
    path.parent.mkdir(parents=True, exist_ok=True)
    told = False
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if not told and callable(say):
                say(f"{out}: pid {holder(out) or '?'} is still writing it; waiting for it to end")
                told = True
            fcntl.flock(fd, fcntl.LOCK_EX)
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # the holder removed the file as it let go: lock a fresh one
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
        os.close(fd)
        for d in made:  # folders made for the lock alone go with it (a failed command)
            with contextlib.suppress(OSError):
                d.rmdir()
