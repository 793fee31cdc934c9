"""A jamshear command run as a child process the test can signal: start it, wait for
the files it writes, stop it with SIGTERM (tests/engine/test_restart.py,
tests/engine/test_worker.py)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

#: the jamshear command line as a module run by this interpreter
JAMSHEAR = (sys.executable, "-m", "jamshear.cli")


def start(args: list[str], cwd: Path, env: dict[str, str] | None = None) -> subprocess.Popen[str]:
    """``jamshear ARGS`` in ``cwd`` (environment ``env``, default this one's), pipes open."""
    return subprocess.Popen(
        [*JAMSHEAR, *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def wait_for(proc: subprocess.Popen[str], paths: list[Path], timeout: float = 120) -> bool:
    """Poll until every path exists (True) or the process ended first (False); a
    process still running without them after ``timeout`` s is killed (AssertionError)."""
    t0 = time.monotonic()
    while not all(p.exists() for p in paths):
        if proc.poll() is not None:
            return all(p.exists() for p in paths)
        if time.monotonic() - t0 > timeout:
            proc.kill()
            proc.wait()
            raise AssertionError(f"no {[p.name for p in paths]} after {timeout} s")
        time.sleep(0.002)
    return True


def sigterm(proc: subprocess.Popen[str], timeout: float = 120) -> str:
    """Send SIGTERM, wait for the process to end, return its stderr (killed if it has
    not ended by ``timeout`` or the wait fails)."""
    try:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return err
